add_executable(peduncle-studio main.cpp)
target_link_libraries(peduncle-studio PRIVATE peduncle_ui peduncle_warnings)
target_compile_definitions(peduncle-studio PRIVATE PEDUNCLE_VERSION="${PROJECT_VERSION}")
