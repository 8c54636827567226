# Formula-based VO model of the simulator (rovar::sim::VoModelParams; equations at the
# top of src/sim/vo_model.cpp). Strict: every key must be present, no others.
#
# Calibrated to the RoVaR paper (Sec. 4.2.2 and the VO baseline of Sec. 6):
# - matched keypoints M: median ~570 in a bright room (lighting 0.95, texture 0.7,
#   walking 1.4 m/s) and ~250 in a dim zone (lighting 0.2), from
#   max_keypoints * l^gamma * (floor + (1 - floor) t) / (1 + (v / 4)^2);
#   checked by VoModelTest.KeypointMediansBrightVsDim (measured 579 / 254).
# - accuracy: heading drift dominates; with the SE(2) start alignment of the VO baseline,
#   the median position error of a bright 100 s walking loop (rounded rectangle 20 m x
#   10 m, 1.4 m/s, lighting 1, texture 0.7) is ~0.34 m over seeds 1-10
#   (0.33 m before sigma_per_m was set from the real drift below), inside the paper's
#   0.3-0.4 m; checked by
#   VoModelTest.StartAlignedErrorOfBrightWalkingLoopIsCalibrated (band 0.2-0.6 m).
# - drift, against real VO (rovar/vo/drift.hpp: evo's RPE per metre, delta 1 m, and the
#   heading drift over 60 s windows; `rovar vo-drift` and `rovar simulate --report`):
#   the real indoor estimators give RPE per metre 0.94 % (fr2_desk ORB-SLAM2 RGB-D) to
#   3.44 % (EuRoC V1_02), heading drift 0.30 to 3.80 deg/min (medians). sigma_per_m
#   (0.02 before) is set to 0.045 so that the simulated RPE per metre of bright walking
#   recordings is the geometric centre of that range (1.8 %; p90 3.4 % vs 1.58-6.75 %);
#   heading_drift_rad_per_sqrt_s gives ~1.3-1.9 deg/min, inside the range, and is kept
#   for the VO-alone ATE above; scale_drift_per_sqrt_s (about a third of the simulated
#   RPE) is kept. KITTI 00 (1.5-2.0 %/m, 0.3-0.8 deg/min, an outdoor car) is not fitted.
#   Checked by RealDrift.SimulatedVoDriftIsInTheRealIndoorRange (tests/vo/drift_test.cpp).
# - tracking is lost under ~100 keypoints for 0.5 s (paper: "below 100 for longer
#   periods"); re-initialisation at a new origin once over 150 for 0.3 s.
max_keypoints: 817
lighting_gamma: 0.53
texture_floor: 0.35
turn_rate_scale: 2.5
blur_speed_scale: 4
keypoint_noise_frac: 0.08
keypoint_scene_frac: 0.1
keypoint_scene_tau_s: 2
ref_keypoints: 300
keypoint_power: 2
max_inflation: 10
sigma_per_m: 0.045
yaw_sigma_per_rad: 0.01
heading_drift_rad_per_sqrt_s: 0.0045
scale_drift_per_sqrt_s: 0.001
origin_range_m: 5
loss_keypoints: 100
loss_after_s: 0.5
reinit_keypoints: 150
reinit_after_s: 0.3
