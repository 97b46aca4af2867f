# peduncle_plot: charts as PNG (QPainter on QImage, no widgets, no display), used by the CLI
# and by the GUI's views and exports. Depends on peduncle_core and Qt5::Gui only.

find_package(Qt5 5.15 REQUIRED COMPONENTS Gui)

add_library(peduncle_plot
  include/peduncle/plot/PrChart.h
  include/peduncle/plot/Heatmap.h
  include/peduncle/plot/HeatmapPainter.h
  src/PrChart.cpp
  src/Heatmap.cpp
  src/HeatmapPainter.cpp
  src/PngImage.h
  src/PngImage.cpp
)
target_include_directories(peduncle_plot PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>"
                                                "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>"
                                         PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
# Qt5::Gui is public: HeatmapPainter.h draws with QPainter and hands out QRect and QColor.
target_link_libraries(peduncle_plot PUBLIC peduncle_core Qt5::Gui PRIVATE $<BUILD_INTERFACE:peduncle_warnings>)
