target_sources(rovar_core PRIVATE
  vo_deltas.cpp
)
