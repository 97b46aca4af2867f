# Fails configuration when Qt or a VTK rendering/GUI module reaches peduncle_core's link graph.
# PCL's libraries may bring VTK's I/O and data-model modules; those are allowed. Also fails when
# pcl_ml does (see below).

function(_peduncle_collect_links target out_var)
  set(seen ${${out_var}})
  set(stack ${target})
  while(stack)
    list(POP_BACK stack current)
    if(current IN_LIST seen)
      continue()
    endif()
    list(APPEND seen ${current})
    if(NOT TARGET ${current})
      continue()
    endif()
    get_target_property(type ${current} TYPE)
    set(links "")
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(direct ${current} LINK_LIBRARIES)
      if(direct)
        list(APPEND links ${direct})
      endif()
    endif()
    get_target_property(iface ${current} INTERFACE_LINK_LIBRARIES)
    if(iface)
      list(APPEND links ${iface})
    endif()
    foreach(link IN LISTS links)
      # Unwrap $<LINK_ONLY:...> and similar one-argument generator expressions.
      string(REGEX REPLACE "^\\$<[A-Z_]+:(.*)>$" "\\1" link "${link}")
      if(link MATCHES "^\\$<")
        continue()
      endif()
      list(APPEND stack ${link})
    endforeach()
  endwhile()
  set(${out_var} ${seen} PARENT_SCOPE)
endfunction()

function(peduncle_check_core_dependencies target)
  set(all "")
  _peduncle_collect_links(${target} all)
  set(forbidden "")
  foreach(dep IN LISTS all)
    if(dep MATCHES "^Qt[0-9]*::" OR dep MATCHES "(^|/)libQt[0-9]"
       OR dep MATCHES "^VTK::(Rendering|GUISupport|Interaction|Views|Charts)"
       OR dep MATCHES "(^|/)libvtk(Rendering|GUISupport|Interaction|Views|Charts)"
       OR dep MATCHES "^pcl_visualization$")
      list(APPEND forbidden ${dep})
    endif()
  endforeach()
  if(forbidden)
    message(FATAL_ERROR "${target} must stay free of Qt and of VTK rendering/GUI modules, "
                        "but its link graph reaches: ${forbidden}")
  endif()
  # libpcl_ml (pulled in by pcl_segmentation, among others) carries its own copy of libsvm:
  # its svm_* symbols would shadow libsvm's and crash training. Instantiate PCL templates from
  # their impl headers instead of linking those libraries.
  set(shadowing "")
  foreach(dep IN LISTS all)
    if(dep MATCHES "^(peduncle_|peduncle::)?pcl_ml$" OR dep MATCHES "(^|/)libpcl_ml")
      list(APPEND shadowing ${dep})
    endif()
  endforeach()
  if(shadowing)
    message(FATAL_ERROR "${target} must not link pcl_ml (its bundled libsvm shadows libsvm), "
                        "but its link graph reaches: ${shadowing}")
  endif()
  message(STATUS "${target}: no Qt or VTK rendering/GUI module in its link graph")
endfunction()
