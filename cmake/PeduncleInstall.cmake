# What `cmake --install build [--prefix P]` puts where (GNUInstallDirs):
#   bin/                      peduncle, peduncle-studio
#   lib/                      libpeduncle_core.a, libpeduncle_plot.a (static), pkgconfig/
#   include/peduncle/         the public headers of core and plot
#   lib/cmake/PeduncleStudio/ the CMake package (find_package(PeduncleStudio 0.2))
#   share/peduncle-studio/    labels.json (the label schema), sample/ (the sample dataset)
#   share/applications/, share/icons/hicolor/scalable/apps/, share/man/man1/
#   the Python module `peduncle` (python/CMakeLists.txt says where)
include(CMakePackageConfigHelpers)

set(PEDUNCLE_CMAKE_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/PeduncleStudio" CACHE STRING
    "Where the CMake package goes, relative to the prefix")
set(PEDUNCLE_DATA_INSTALL_DIR "${CMAKE_INSTALL_DATADIR}/peduncle-studio")

install(TARGETS peduncle peduncle-studio RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}"
        COMPONENT runtime)

# The libraries and their headers; exported as peduncle::core and peduncle::plot in two files,
# so a consumer that only wants core needs no Qt.
set_target_properties(peduncle_core PROPERTIES EXPORT_NAME core)
set_target_properties(peduncle_plot PROPERTIES EXPORT_NAME plot)
install(TARGETS peduncle_core EXPORT PeduncleStudioCoreTargets
        ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT development
        LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT development)
install(TARGETS peduncle_plot EXPORT PeduncleStudioPlotTargets
        ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT development
        LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT development)
install(DIRECTORY "${PROJECT_SOURCE_DIR}/core/include/peduncle"
                  "${PROJECT_SOURCE_DIR}/ui/plot/include/peduncle"
        DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}" COMPONENT development
        FILES_MATCHING PATTERN "*.h")
install(EXPORT PeduncleStudioCoreTargets NAMESPACE peduncle::
        DESTINATION "${PEDUNCLE_CMAKE_INSTALL_DIR}" COMPONENT development)
install(EXPORT PeduncleStudioPlotTargets NAMESPACE peduncle::
        DESTINATION "${PEDUNCLE_CMAKE_INSTALL_DIR}" COMPONENT development)

configure_package_config_file(
  "${PROJECT_SOURCE_DIR}/cmake/PeduncleStudioConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/PeduncleStudioConfig.cmake"
  INSTALL_DESTINATION "${PEDUNCLE_CMAKE_INSTALL_DIR}"
  PATH_VARS PEDUNCLE_DATA_INSTALL_DIR)
write_basic_package_version_file("${PROJECT_BINARY_DIR}/PeduncleStudioConfigVersion.cmake"
                                 VERSION "${PROJECT_VERSION}" COMPATIBILITY SameMajorVersion)
install(FILES "${PROJECT_BINARY_DIR}/PeduncleStudioConfig.cmake"
              "${PROJECT_BINARY_DIR}/PeduncleStudioConfigVersion.cmake"
        DESTINATION "${PEDUNCLE_CMAKE_INSTALL_DIR}" COMPONENT development)
# The wrappers of PCL and libsvm that peduncle_core links, re-created in the consumer's project
# from its own find_package(PCL) (the same files the build includes).
install(FILES "${PROJECT_SOURCE_DIR}/core/PclTargets.cmake"
        DESTINATION "${PEDUNCLE_CMAKE_INSTALL_DIR}" RENAME PeduncleStudioPclTargets.cmake
        COMPONENT development)
install(FILES "${PROJECT_SOURCE_DIR}/cmake/PeduncleLibsvm.cmake"
        DESTINATION "${PEDUNCLE_CMAKE_INSTALL_DIR}" RENAME PeduncleStudioLibsvm.cmake
        COMPONENT development)

# pkg-config: peduncle-core (the static library and everything it links). Relocatable: the
# prefix is found from the .pc file's own folder, so an install under any --prefix works.
file(RELATIVE_PATH PEDUNCLE_PC_TO_PREFIX "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
set(PEDUNCLE_PC_PCL "")
foreach(component common search kdtree sample_consensus octree)
  string(APPEND PEDUNCLE_PC_PCL " pcl_${component}")
endforeach()
configure_file("${PROJECT_SOURCE_DIR}/cmake/peduncle-core.pc.in"
               "${PROJECT_BINARY_DIR}/peduncle-core.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/peduncle-core.pc"
        DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig" COMPONENT development)

# Data: the label schema, the sample dataset, the desktop entry, the icon, the man pages.
install(FILES "${PROJECT_SOURCE_DIR}/resources/labels.json"
        DESTINATION "${PEDUNCLE_DATA_INSTALL_DIR}" COMPONENT runtime)
install(DIRECTORY "${PROJECT_SOURCE_DIR}/datasets/sample"
        DESTINATION "${PEDUNCLE_DATA_INSTALL_DIR}" COMPONENT runtime)
install(FILES "${PROJECT_SOURCE_DIR}/resources/peduncle-studio.desktop"
        DESTINATION "${CMAKE_INSTALL_DATADIR}/applications" COMPONENT runtime)
install(FILES "${PROJECT_SOURCE_DIR}/resources/icons/peduncle-studio.svg"
        DESTINATION "${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps" COMPONENT runtime)
install(FILES "${PROJECT_SOURCE_DIR}/docs/man/peduncle.1" "${PROJECT_SOURCE_DIR}/docs/man/peduncle-studio.1"
        DESTINATION "${CMAKE_INSTALL_MANDIR}/man1" COMPONENT runtime)
