add_subdirectory(cli)
if(PEDUNCLE_BUILD_GUI)
  add_subdirectory(gui)
endif()
