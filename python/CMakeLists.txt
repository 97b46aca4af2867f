# The peduncle Python module (pybind11 over peduncle_core; numpy arrays in and out). Built when
# pybind11 and Python's headers are found (Debian: python3-pybind11, python3-dev), for
# /usr/bin/python3 when it exists (the interpreter Debian's numpy, Open3D and pybind11 belong to).
#
# Build tree: build/python/peduncle/ (PYTHONPATH=build/python). Install: the package `peduncle`
# goes into lib/python3/dist-packages under a /usr prefix (Debian's own layout, what the .deb
# uses), else into lib/python3.X/dist-packages (on Debian's sys.path for /usr/local; for other
# prefixes add it to PYTHONPATH), or PEDUNCLE_PYTHON_INSTALL_DIR when set.

if(PEDUNCLE_SANITIZE)
  message(STATUS "Python module: off under PEDUNCLE_SANITIZE (the interpreter is not instrumented)")
  return()
endif()
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 COMPONENTS Interpreter Development.Module)
if(NOT Python3_FOUND)
  message(STATUS "Python module: off (no Python 3 interpreter with headers found)")
  return()
endif()
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "Python module: off (pybind11 not found; Debian: python3-pybind11)")
  return()
endif()
message(STATUS "Python module: on, for ${Python3_EXECUTABLE} ${Python3_VERSION} (pybind11 ${pybind11_VERSION})")

pybind11_add_module(_peduncle MODULE NO_EXTRAS
  src/Module.cpp
  src/Arrays.h
  src/Errors.h
  src/Errors.cpp
  src/ProgressBridge.h
  src/ProgressBridge.cpp
  src/PyCloud.h
  src/PyCloud.cpp
  src/Pipeline.h
  src/Pipeline.cpp
  src/ModelBindings.cpp
  src/DataBindings.cpp
)
target_link_libraries(_peduncle PRIVATE peduncle_core peduncle_warnings)
target_compile_definitions(_peduncle PRIVATE PEDUNCLE_VERSION="${PROJECT_VERSION}")
set_target_properties(_peduncle PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/peduncle"
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
configure_file(peduncle/__init__.py "${CMAKE_CURRENT_BINARY_DIR}/peduncle/__init__.py" COPYONLY)

# For the tests and the Debian package's Depends.
set(PEDUNCLE_PYTHON_BUILD_DIR "${CMAKE_CURRENT_BINARY_DIR}" PARENT_SCOPE)
set(PEDUNCLE_PYTHON_EXECUTABLE "${Python3_EXECUTABLE}" PARENT_SCOPE)
set(PEDUNCLE_PYTHON_VERSION "${Python3_VERSION}" PARENT_SCOPE)

set(PEDUNCLE_PYTHON_INSTALL_DIR "" CACHE STRING
    "Where `cmake --install` puts the Python package, relative to the prefix (empty: see python/CMakeLists.txt)")
set(_site "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages")
# Chosen when installing, from the prefix then in use (cmake --install --prefix, or cpack's /usr).
install(CODE "
  set(_dir \"${PEDUNCLE_PYTHON_INSTALL_DIR}\")
  if(NOT _dir)
    if(CMAKE_INSTALL_PREFIX MATCHES \"(^|/)usr/?$\")
      set(_dir lib/python3/dist-packages)
    else()
      set(_dir ${_site})
    endif()
  endif()
  file(INSTALL DESTINATION \"\${CMAKE_INSTALL_PREFIX}/\${_dir}/peduncle\" TYPE FILE FILES
       \"${CMAKE_CURRENT_SOURCE_DIR}/peduncle/__init__.py\"
       \"$<TARGET_FILE:_peduncle>\")
" COMPONENT python)
