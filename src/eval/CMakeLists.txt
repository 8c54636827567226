target_sources(rovar_core PRIVATE
  metrics.cpp
  quantile_sketch.cpp
  report.cpp
)
