# rovar_experiments: the experiment suites (simulate, track with every tracker, report).
add_library(rovar_experiments STATIC suite.cpp suite_multi.cpp suite_learned.cpp suite_real.cpp suite_latency.cpp report.cpp plot.cpp)
rovar_target_defaults(rovar_experiments)
target_link_libraries(rovar_experiments PUBLIC rovar_trackers PRIVATE glog::glog)
