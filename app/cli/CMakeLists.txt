find_package(CLI11 REQUIRED)
add_executable(peduncle
  main.cpp
  CliProgress.cpp
  ClassOptions.cpp
  CloudSelection.cpp
  InfoCommand.cpp
  ConvertCommand.cpp
  CutposeCommand.cpp
  EvaluateCommand.cpp
  FeaturesCommand.cpp
  GenerateCommand.cpp
  PipelineOptions.cpp
  PlanCli.cpp
  PredictCommand.cpp
  ReproduceCommand.cpp
  ReproduceReport.cpp
  ReproduceReport.h
  StatsCommand.cpp
  TrainCommand.cpp
  TuneCommand.cpp
)
target_link_libraries(peduncle PRIVATE peduncle_core peduncle_plot peduncle_warnings CLI11::CLI11
                                       nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
target_compile_definitions(peduncle PRIVATE PEDUNCLE_VERSION="${PROJECT_VERSION}")
