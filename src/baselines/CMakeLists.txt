target_sources(rovar_core PRIVATE
  vo_only.cpp
  rf_only.cpp
  ekf.cpp
  ekf_options.cpp
  ekf_tuning.cpp
)
