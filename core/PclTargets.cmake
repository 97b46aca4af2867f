# Debian's PCLConfig attaches every VTK module PCL knows (including rendering and the Qt GUI
# support) to the interface of pcl_io and friends. peduncle_core must not see those, so we wrap
# each PCL library we use in a target of our own, peduncle::pcl_<component>, whose interface
# keeps PCL's own libraries, Boost, FLANN, Eigen and VTK's non-rendering modules, and drops the
# rest.
#
# The wrappers are imported INTERFACE targets, so the build tree and an installed package make
# them the same way: the build includes this file, and the installed PeduncleStudioConfig.cmake
# includes its installed copy (PeduncleStudioPclTargets.cmake) to re-create the targets that the
# static peduncle_core links, from the consumer's own find_package(PCL). Nothing here refers to
# the build tree.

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
  set(wrapped "peduncle::pcl_${component}")
  if(TARGET ${wrapped})
    continue()
  endif()
  add_library(${wrapped} INTERFACE IMPORTED)
  if(PCL_${COMPONENT}_LIBRARY)
    target_link_libraries(${wrapped} INTERFACE "${PCL_${COMPONENT}_LIBRARY}")
  endif()
  # Include directories of imported targets are system includes for their users.
  target_include_directories(${wrapped} INTERFACE ${PCL_INCLUDE_DIRS})
  set(kept "")
  foreach(dep IN LISTS PCL_${COMPONENT}_LINK_LIBRARIES)
    _peduncle_forbidden_dep("${dep}" bad)
    if(bad)
      continue()
    endif()
    if(dep MATCHES "^pcl_(.*)$")
      if(TARGET peduncle::pcl_${CMAKE_MATCH_1})
        set(dep peduncle::pcl_${CMAKE_MATCH_1})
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
