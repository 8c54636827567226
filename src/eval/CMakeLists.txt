target_sources(rovar_core PRIVATE
  metrics.cpp
  report.cpp
)
