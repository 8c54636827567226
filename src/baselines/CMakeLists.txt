target_sources(rovar_core PRIVATE
  vo_only.cpp
  rf_only.cpp
)
