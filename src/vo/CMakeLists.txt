# Visual odometry (the paper's Sec. 4.2.2): the camera model, the ORB stereo front end,
# external VO import, drift measurements, and the per-epoch VO features.
target_sources(rovar_core PRIVATE
  camera.cpp
  vo_deltas.cpp
  vo_features.cpp
)
