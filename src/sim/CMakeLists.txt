# The simulator (DESIGN.md "Simulator"): environments and their OctoMap, agent motion,
# the UWB channel model and its calibration, the VO model, and the calibration report.
target_sources(rovar_core PRIVATE
  environment.cpp
  wall_map.cpp
  motion.cpp
  imu_model.cpp
  uwb_model.cpp
  calibration.cpp
  calibration_fit.cpp
  vo_model.cpp
  vo_calibration.cpp
  vo_report.cpp
  simulator.cpp
  sim_report.cpp
  training_set.cpp
)
# Rendered camera frames (the VO issue): the 2.5-D stereo renderer and its textures.
target_sources(rovar_core PRIVATE
  camera_render.cpp camera_render_params.cpp camera_exposure.cpp camera_sequence.cpp
  textures.cpp)
