add_executable(rovar
  main.cpp
  flags.cpp
  commands.cpp
  cmd_simulate.cpp
  cmd_data.cpp
  cmd_model.cpp
  cmd_rf.cpp
  cmd_vo.cpp
  cmd_ekf.cpp
  cmd_stream.cpp
  cmd_learned.cpp
  cmd_experiment.cpp
)
rovar_target_defaults(rovar)
# stream parses its input lines with the recording readers' field parsers (src/io/csv.hpp).
target_include_directories(rovar PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(rovar PRIVATE ROVAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                         ROVAR_VERSION="${PROJECT_VERSION}")
target_link_libraries(rovar PRIVATE rovar_trackers rovar_experiments Ceres::ceres glog::glog)
