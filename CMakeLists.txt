cmake_minimum_required(VERSION 3.18)
# C is required: VTK 9.1's CMake config references MPI::MPI_C.
project(PeduncleStudio VERSION 0.2.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
include(GNUInstallDirs)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PEDUNCLE_BUILD_TESTS "Build the tests" ON)
option(PEDUNCLE_BUILD_BENCHMARKS "Build the benchmarks in tests/bench" ON)
option(PEDUNCLE_WARNINGS_AS_ERRORS "Treat warnings in our code as errors" OFF)
option(PEDUNCLE_BUILD_PYTHON "Build the peduncle Python module (when pybind11 is found)" ON)
option(PEDUNCLE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PEDUNCLE_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; ASan + UBSan)" OFF)

# Warnings for our own targets only; third-party headers come in as system includes.
add_library(peduncle_warnings INTERFACE)
target_compile_options(peduncle_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                   -Wnon-virtual-dtor -Wno-unused-parameter)
if(PEDUNCLE_WARNINGS_AS_ERRORS)
  target_compile_options(peduncle_warnings INTERFACE -Werror)
endif()
if(PEDUNCLE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Eigen stops trusting glibc's malloc alignment under ASan, but Debian's PCL was built without
  # it; keep both sides' allocators the same or Eigen frees PCL's memory the wrong way.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  set(PEDUNCLE_TEST_PROPERTIES ENVIRONMENT
      "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp")
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(liblzf REQUIRED)  # binary_compressed PCD
# PCL through wrapper targets peduncle::pcl_<component> (see core/PclTargets.cmake).
include(core/PclTargets.cmake)

include(cmake/PeduncleLibsvm.cmake)

if(PEDUNCLE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PEDUNCLE_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  # Coverage instrumentation and the sanitizers everywhere; only the fuzz targets link libFuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
add_subdirectory(core)
include(core/CheckCoreDependencies.cmake)
peduncle_check_core_dependencies(peduncle_core)

add_subdirectory(ui)
add_subdirectory(app)
if(PEDUNCLE_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# cmake --install: programs, libraries + headers, the CMake package, pkg-config, data; cpack -G DEB.
include(cmake/PeduncleInstall.cmake)
include(cmake/PeduncleDebian.cmake)

if(PEDUNCLE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
