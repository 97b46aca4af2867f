# peduncle_ui: Qt5 Widgets + VTK views, panels and background jobs.

set(CMAKE_AUTOMOC ON)
set(CMAKE_AUTORCC ON)
find_package(Qt5 5.15 REQUIRED COMPONENTS Gui Widgets Concurrent OpenGL Charts)
find_package(VTK 9 REQUIRED COMPONENTS GUISupportQt RenderingOpenGL2 RenderingCore
                                       InteractionStyle CommonCore CommonDataModel IOImage)

# Charts as PNG (no widgets, no display), a library of its own: ui/plot.
add_subdirectory(plot)

add_library(peduncle_ui
  include/peduncle/ui/CloudView.h
  include/peduncle/ui/MainWindow.h
  include/peduncle/ui/CloudLoadJob.h
  include/peduncle/ui/ContactSheet.h
  include/peduncle/ui/CloudListPanel.h
  include/peduncle/ui/LabelDocument.h
  include/peduncle/ui/LabelPanel.h
  include/peduncle/ui/PrChartView.h
  include/peduncle/ui/DetectorController.h
  include/peduncle/ui/RegionGrowController.h
  include/peduncle/ui/LiveController.h
  include/peduncle/ui/AssistController.h
  include/peduncle/ui/AssistPanel.h
  include/peduncle/ui/TuningController.h
  include/peduncle/ui/TrainPanel.h
  include/peduncle/ui/ReviewPanel.h
  include/peduncle/ui/TuneHeatMap.h
  include/peduncle/ui/TuningPanel.h
  include/peduncle/ui/CutPoseController.h
  include/peduncle/ui/CutPosePanel.h
  src/PointPolyData.h
  src/CloudListPanel.cpp
  src/LabelDocument.cpp
  src/LabelPanel.cpp
  src/PrChartView.cpp
  src/JobRunner.h
  src/JobRunner.cpp
  src/Scrollable.h
  src/LoadProgress.h
  src/LoadProgress.cpp
  src/Swatch.h
  src/DetectorController.cpp
  src/RegionGrowController.cpp
  src/LiveController.cpp
  src/AssistController.cpp
  src/AssistPanel.cpp
  src/MainWindowAssist.cpp
  src/TuningController.cpp
  src/TrainPanel.cpp
  src/ReviewPanel.cpp
  src/MainWindowDetector.cpp
  src/MainWindowCutPose.cpp
  src/CutPoseController.cpp
  src/CutPosePanel.cpp
  src/ContactSheet.cpp
  src/CloudView.cpp
  src/MainWindow.cpp
  src/RgbdFrameDialog.h
  src/RgbdFrameDialog.cpp
  src/CloudLoadJob.cpp
  src/TuneHeatMap.cpp
  src/TuningPanel.cpp
  "${PROJECT_SOURCE_DIR}/resources/resources.qrc"
)
target_include_directories(peduncle_ui PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
# VTK is an implementation detail: no public header names a VTK type (CloudView keeps its VTK
# widget and objects in a private Impl), so users of peduncle_ui need no VTK headers.
target_link_libraries(peduncle_ui
  PUBLIC peduncle_core peduncle_plot Qt5::Widgets Qt5::Charts
  PRIVATE peduncle_warnings Qt5::Concurrent VTK::GUISupportQt VTK::RenderingCore
          VTK::RenderingOpenGL2 VTK::InteractionStyle VTK::CommonCore VTK::CommonDataModel
          VTK::IOImage)
vtk_module_autoinit(TARGETS peduncle_ui MODULES VTK::RenderingOpenGL2 VTK::InteractionStyle
                                                 VTK::GUISupportQt)
