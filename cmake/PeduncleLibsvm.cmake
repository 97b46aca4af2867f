# libsvm as the imported target libsvm::svm (Debian's libsvm-dev has no CMake package). Used by
# the build and, installed as PeduncleStudioLibsvm.cmake, by the installed package config: the
# static peduncle_core links it.
if(NOT TARGET libsvm::svm)
  find_path(LIBSVM_INCLUDE_DIR libsvm/svm.h REQUIRED)
  find_library(LIBSVM_LIBRARY svm REQUIRED)
  add_library(libsvm::svm UNKNOWN IMPORTED)
  set_target_properties(libsvm::svm PROPERTIES IMPORTED_LOCATION "${LIBSVM_LIBRARY}"
                                               INTERFACE_INCLUDE_DIRECTORIES "${LIBSVM_INCLUDE_DIR}")
endif()
