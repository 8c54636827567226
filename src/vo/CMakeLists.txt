# Visual odometry (the paper's Sec. 4.2.2): the camera model, the ORB stereo front end,
# external VO import, drift measurements, and the per-epoch VO features.
target_sources(rovar_core PRIVATE
  camera.cpp
  vo_deltas.cpp
  vo_features.cpp
)
# External VO import and drift measurements (3-D trajectories of evo's formats).
target_sources(rovar_core PRIVATE
  trajectory3d.cpp
  vo_import.cpp
  drift.cpp
)
# The ORB stereo front end (OpenCV).
target_sources(rovar_core PRIVATE
  stereo_frontend.cpp
  stereo_matching.cpp
)
