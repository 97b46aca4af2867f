# Debian's PCLConfig attaches every VTK module PCL knows (including rendering and the Qt GUI
# support) to the interface of pcl_io and friends. peduncle_core must not see those, so we wrap
# each PCL library we use in a target of our own whose interface keeps PCL's own libraries,
# Boost, FLANN, Eigen and VTK's non-rendering modules, and drops the rest.

# In dependency order: each wrapper refers to the wrappers of PCL libraries it depends on.
set(PEDUNCLE_PCL_COMPONENTS common 2d geometry ml io octree kdtree search sample_consensus features filters
                            segmentation)
find_package(PCL 1.13 REQUIRED COMPONENTS ${PEDUNCLE_PCL_COMPONENTS})

function(_peduncle_forbidden_dep dep out_var)
  if(dep MATCHES "^Qt[0-9]*::" OR dep MATCHES "^VTK::(Rendering|GUISupport|Interaction|Views|Charts)"
     OR dep MATCHES "^pcl_visualization$")
    set(${out_var} TRUE PARENT_SCOPE)
  else()
    set(${out_var} FALSE PARENT_SCOPE)
  endif()
endfunction()

foreach(component IN LISTS PEDUNCLE_PCL_COMPONENTS)
  string(TOUPPER "${component}" COMPONENT)
  set(wrapped "peduncle_pcl_${component}")
  add_library(${wrapped} INTERFACE)
  add_library(peduncle::pcl_${component} ALIAS ${wrapped})
  if(PCL_${COMPONENT}_LIBRARY)
    target_link_libraries(${wrapped} INTERFACE "${PCL_${COMPONENT}_LIBRARY}")
  endif()
  target_include_directories(${wrapped} SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
  set(kept "")
  foreach(dep IN LISTS PCL_${COMPONENT}_LINK_LIBRARIES)
    _peduncle_forbidden_dep("${dep}" bad)
    if(bad)
      continue()
    endif()
    if(dep MATCHES "^pcl_(.*)$")
      if(TARGET peduncle_pcl_${CMAKE_MATCH_1})
        set(dep peduncle_pcl_${CMAKE_MATCH_1})
      else()
        message(FATAL_ERROR "PCL library ${dep} (needed by pcl_${component}) has no wrapper; "
                            "add it to PEDUNCLE_PCL_COMPONENTS before ${component}")
      endif()
    endif()
    list(APPEND kept ${dep})
  endforeach()
  if(kept)
    list(REMOVE_DUPLICATES kept)
    target_link_libraries(${wrapped} INTERFACE ${kept})
  endif()
  if(TARGET FLANN::FLANN AND component MATCHES "kdtree|search|features|filters|segmentation")
    target_link_libraries(${wrapped} INTERFACE FLANN::FLANN)
  endif()
endforeach()
