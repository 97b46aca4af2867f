add_executable(peduncle-studio main.cpp)
target_link_libraries(peduncle-studio PRIVATE peduncle_ui peduncle_warnings)
vtk_module_autoinit(TARGETS peduncle-studio MODULES VTK::RenderingOpenGL2 VTK::InteractionStyle)
