# EKF baseline settings (rovar::baselines::EkfOptions, include/rovar/baselines/ekf.hpp).
# Strict: every key must be present, no others.
# Tuned by `rovar tune-ekf --seed 1` on 24 recording(s):
#   office-1/favorable/corridor/seed 1
#   office-1/favorable/open_loop/seed 2
#   office-1/favorable/rooms/seed 3
#   office-1/practical/corridor/seed 4
#   office-1/practical/open_loop/seed 5
#   office-1/practical/rooms/seed 6
#   office-2/favorable/hall_loop/seed 7
#   office-2/favorable/wing_corridor/seed 8
#   office-2/favorable/office_visit/seed 9
#   office-2/practical/hall_loop/seed 10
#   office-2/practical/wing_corridor/seed 11
#   office-2/practical/office_visit/seed 12
#   office-1/favorable/corridor/seed 13
#   office-1/favorable/open_loop/seed 14
#   office-1/favorable/rooms/seed 15
#   office-1/practical/corridor/seed 16
#   office-1/practical/open_loop/seed 17
#   office-1/practical/rooms/seed 18
#   office-2/favorable/hall_loop/seed 19
#   office-2/favorable/wing_corridor/seed 20
#   office-2/favorable/office_visit/seed 21
#   office-2/practical/hall_loop/seed 22
#   office-2/practical/wing_corridor/seed 23
#   office-2/practical/office_visit/seed 24
# objective (sum of the median ATE): 1.8505 m before, 1.3572 m after (148 EKF evaluations)
update: ranges  # ranges | fix
position_sigma: 0.0105  # process noise of x and y, m / sqrt(s)
yaw_sigma: 0.0025  # process noise of yaw, rad / sqrt(s)
speed_sigma: 0.5  # process noise of the speed, (m/s) / sqrt(s)
no_vo_noise_scale: 1e+01  # process noise variance factor without VO (constant-speed model)
range_sigma_m: 0.075  # ranges: sigma of one UWB range, m
range_noise_window: 0  # ranges: > 0: the range noise from this many newest innovations; 0: fixed
fix_sigma_m: 0.15  # fix: range sigma of the multilateration fix's covariance, m
range_gate_chi2: 9  # gate of a range, chi-square 1 dof
fix_gate_chi2: 13.8  # gate of a fix, chi-square 2 dof
max_rejected_epochs: 45  # restart after this many epochs in a row with every measurement gated
init_min_path_m: 1.5  # yaw initialisation: distance moved first, m
init_min_fixes: 5  # yaw initialisation: fixes needed at least
init_window_s: 3  # yaw initialisation without VO: fixes of the last seconds
init_speed_sigma: 1.5  # random-walk speed while the yaw is unknown, m/s
init_min_yaw_sigma: 0.02  # floor of the initial yaw sigma, rad
