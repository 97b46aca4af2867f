# A project of its own that uses an installed Peduncle Studio, as a robotics engineer's would.
cmake_minimum_required(VERSION 3.18)
# CXX only on purpose: the package enables C itself (PCL's VTK needs it).
project(PeduncleConsumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)

find_package(PeduncleStudio 0.2 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE peduncle::core)

# SameMajorVersion: a request for another major version is refused.
function(peduncle_check_major_refused)
  find_package(PeduncleStudio 1.0 QUIET)
  if(PeduncleStudio_FOUND)
    message(FATAL_ERROR "PeduncleStudio ${PeduncleStudio_VERSION} accepted a request for 1.0")
  endif()
endfunction()
peduncle_check_major_refused()
