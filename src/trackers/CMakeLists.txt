add_library(rovar_trackers STATIC
  tracker_registry.cpp
  builtin_trackers.cpp
  vo_tracker.cpp
  rf_tracker.cpp
  ekf_tracker.cpp
  graph_tracker.cpp
  learned_trackers.cpp
  learned_training.cpp
)
add_library(rovar::trackers ALIAS rovar_trackers)
rovar_target_defaults(rovar_trackers)
target_link_libraries(rovar_trackers PUBLIC rovar_core rovar_learned PRIVATE glog::glog)
