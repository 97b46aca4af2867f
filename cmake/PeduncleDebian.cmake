# `cpack -G DEB` in the build folder: one package, peduncle-studio, installing under /usr.
# Depends comes from the shared libraries the binaries and the Python module link
# (dpkg-shlibdeps), plus Python and numpy for the module.
set(CPACK_GENERATOR "DEB")
set(CPACK_PACKAGE_NAME "peduncle-studio")
set(CPACK_PACKAGE_VENDOR "Peduncle Studio")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Peduncle detection for sweet-pepper harvesting in RGB-D point clouds")
set(CPACK_PACKAGE_DESCRIPTION
    "Peduncle Studio finds the peduncle of a sweet pepper in fused RGB-D point clouds (Sa et al.,
IEEE RA-L 2017: HSV and FPFH features, an RBF SVM, precision-recall AUC) and where to cut it.
This package holds the desktop application peduncle-studio, the command line peduncle, the
static C++ libraries with their headers, CMake package (find_package(PeduncleStudio)) and
pkg-config file, the Python module peduncle, and a small sample dataset under
/usr/share/peduncle-studio/sample.")
set(CPACK_PACKAGE_CONTACT "Peduncle Studio authors")
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION "science")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
if(PEDUNCLE_PYTHON_VERSION)
  # The module is built for one Python minor version (python/CMakeLists.txt).
  string(REGEX MATCH "^[0-9]+\\.[0-9]+" _py "${PEDUNCLE_PYTHON_VERSION}")
  string(REGEX REPLACE "^([0-9]+)\\.([0-9]+)$" "\\1" _py_major "${_py}")
  string(REGEX REPLACE "^([0-9]+)\\.([0-9]+)$" "\\2" _py_minor "${_py}")
  math(EXPR _py_next "${_py_minor} + 1")
  set(CPACK_DEBIAN_PACKAGE_DEPENDS
      "python3 (>= ${_py}), python3 (<< ${_py_major}.${_py_next}), python3-numpy")
endif()
# What building against the installed library (CMake or pkg-config) needs.
set(CPACK_DEBIAN_PACKAGE_SUGGESTS
    "libpcl-dev (>= 1.13), libeigen3-dev, libsvm-dev, liblzf-dev, nlohmann-json3-dev, qtbase5-dev, python3-open3d, python3-matplotlib")
set(CPACK_RESOURCE_FILE_LICENSE "${PROJECT_SOURCE_DIR}/LICENSE")
# One package of everything installed (runtime and development components together).
set(CPACK_DEB_COMPONENT_INSTALL OFF)
set(CPACK_STRIP_FILES ON)
include(CPack)
