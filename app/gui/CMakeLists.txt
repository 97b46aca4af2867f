add_executable(peduncle-studio main.cpp)
target_link_libraries(peduncle-studio PRIVATE peduncle_ui peduncle_warnings)
