# The rovar-graph tracker (UWB ranges + VO in a factor graph, no learning): see
# include/rovar/graph/graph_config.hpp for the keys, src/graph/factor_registry.cpp for the
# factor types and each builder (src/graph/builders/) for its parameters.
# `rovar track --method rovar-graph [--online | --batch] [--graph-config FILE]`.
mode: batch
window:
  lag_s: 2                 # fixed lag, s: older nodes are marginalised (Schur complement)
  max_nodes: 31            # and at most this many nodes per agent (the lag at 15 Hz:
                           # an update's cost bounded at any rate; 0: the lag alone)
  init_yaw_sigma_rad: 0.1  # no marginalisation until the heading is known to this (std),
                           # where a factor reads it (odometry, IMU, a lever arm)
  init_max_s: 30           # ... or for at most this long
  init_max_iterations: 10  # iterations per update until then
  max_iterations: 10       # Levenberg-Marquardt iterations per update (warm-started) ...
  function_tolerance: 1e-5 # ... until one lowers the cost by less than this share of it
                           # (a fixed 3: the simulator alike, 0.39 vs 0.42 ms an update
                           # on office-3 practical, but windows without odometry short
                           # of their solution: cucudasluv NLoS A 2 0.552 -> 0.485 m)
  carry_trust_region: true # each update's trust region starts where the last one's
                           # ended (false: Ceres' 1e4 radius every update; with an
                           # IMU 7 iterations an update instead of 3, 1.7x the time)
  max_solve_time_s: 0      # per-update solver budget, s (0: none; a budget makes results
                           # depend on the machine)
  newest_covariance: true  # the newest pose's covariance with every update
  covariance_scale: 5.5    # reported covariances = the graph's times this: mean NEES 11.3,
                           # 15.9, 6.6 at 1 on the three tuning recordings -> ~2
  max_output_sigma_m: 5    # an estimate whose reported std (worst axis) is over this is
                           # withheld and counted: the position is not determined (0: off)
batch:
  max_iterations: 50
  covariances: false       # marginal covariances of every node (sparse, slower)
  threads: 1
  function_tolerance: 1e-8 # a solve stops when an iteration lowers the cost by less
                           # than this share of it (1e-6: 0.95x the time, +-2 mm)
  carry_trust_region: true # a re-solve's trust region starts where the last one's ended
                           # (false: Ceres' default radius, 1.4x the time with an IMU)
  max_retunes: 10          # self-tuned noise models: at most this many fit + solve rounds
nodes:
  fill_rate_hz: 5               # nodes while UWB is silent (0: only at UWB epochs)
  horizon_s: 30                 # dead-reckoning horizon: no fixed-rate node later than
                                # this after the last epoch; a node this long after the
                                # previous one restarts the agent from its ranges
  vo_gap_s: 0.5                 # a VO / odometry step longer than this, or than
  vo_gap_intervals: 5           # this many of the stream's own intervals, is a reset
  first_position_sigma_m: 5     # weak prior on an agent's first node (gauge)
  first_yaw_sigma_rad: 3
  no_vo_sigma_mps: 1.5          # prediction growth without VO (range gating)
  height_walk_sigma_m: 0.5      # a tag height meta.yaml does not fix walks randomly:
                                # std of its change over 1 s, m
  height_floor_m: 0             # world z of the floor: a tag height state stays above
                                # it (or above the lowest anchor, where lower), not in
                                # the mirror image under anchors near one plane
factors:
  # Tuned on simulated recordings of the trained environments (office-1 practical seed
  # 101, office-2 practical hall_loop 102, office-1 favorable rooms 103; rovar compare
  # --graph-config): VO noise tightened 3x from VoNoiseModel's defaults (batch median
  # 0.091 / 0.102 / 0.058 -> 0.074 / 0.088 / 0.038 m), Huber at 1 sigma and a 4-sigma
  # gate. anchor_bias: true halves the practical errors (0.038 / 0.034 m: the NLoS
  # anchors' excess is nearly constant) but triples the favorable one (0.112 m), so it
  # is off by default.
  # noise_model: fixed (sigma_m), or estimated from the recording: gaussian (a scale and
  # a bias common to all anchors, the robust spread and median of the range errors at the
  # solution), student_t (a scale, bias and dof by maximum likelihood, no robust loss),
  # max_mixture | sum_mixture (`components` Gaussians by EM, no robust loss),
  # or auto (the default): sigma_m until the errors at the solution refute it (in every
  # quarter of them a common bias over half their spread, or a spread over 2 sigma_m),
  # then gaussian. Batch: auto keeps every simulated and most real recordings exactly as
  # fixed has them and gains where a device's ranges read long (libRSF 0.072 -> 0.028 m,
  # LIAS fast 0.201 -> 0.082); always estimating (gaussian) loses on the simulator
  # (office-3 practical 0.028 -> 0.067). See the README.
  uwb_range: {sigma_m: 0.1, loss: huber, loss_scale: 1, gate_chi2: 16, gate_reset_s: 2,
              anchor_bias: false, bias_prior_sigma_m: 0.1,
              noise_model: auto, components: 2, tuning_samples: 1000}
  # Where the odometry gives heights (vo.csv z) and the tag height is a state, also their
  # change between nodes (vo_height), with the translation's std over the 3-D step.
  # noise: fixed (the default), or estimated: every sigma of both scaled by one factor
  # from the recording's variance components (see the README: it finds a misstated
  # noise on the simulator, and loosens NTU VIRAL's lidar-inertial odometry, whose
  # drift is not the white noise this model has, to its cost).
  vo_motion: {sigma_xy_min_m: 0.003, sigma_xy_per_m: 0.015, sigma_yaw_min_rad: 0.001,
              sigma_yaw_per_rad: 0.01, sigma_yaw_per_m: 0.003}
  # Each side of a range at its own time (between that agent's two nodes around it); the
  # batch drops a range over gate_chi2 at the solution. peer_bias: a constant range bias
  # state per pair of agents (their tags' antenna delays; reported as tuned), with a
  # zero-mean prior of bias_prior_sigma_m.
  inter_agent_range: {sigma_m: 0.1, max_dt_s: 0.1, gate_chi2: 16, peer_bias: true,
                      bias_prior_sigma_m: 0.5}
  # Where a recording has imu.csv (the window: only where the tag height is known; see
  # the README): preintegration between nodes with tilt, velocity and bias states.
  # Noise: an ICM-20948-class MEMS unit, its datasheet densities inflated 10x; bias walks
  # and start priors for consumer MEMS (src/graph/builders/imu_builder.hpp). Listed before
  # constant_velocity, which steps in where the IMU does not cover an interval.
  imu: {gyro_noise_density: 2.6e-3, acc_noise_density: 2.3e-2, gyro_bias_walk: 1e-4,
        acc_bias_walk: 1e-3, gravity_mps2: 9.81, gyro_bias_sigma: 0.05, acc_bias_sigma: 0.3,
        tilt_sigma_rad: 0.2, velocity_sigma_mps: 2, max_gap_s: 0.25}
  # The motion model where there is no odometry (no VO, or a reset): white acceleration
  # with its density estimated from each agent's fixes (sigma_acc_mps2 0), the fallback
  # until there are enough.
  constant_velocity: {sigma_acc_mps2: 0, fallback_sigma_acc_mps2: 1, with_odometry: false}
  # rovar only (rovar-graph has no learned inputs): FusionNet's (x, y) with its covariance
  # (calibrated per node on the validation split at training) times cov_scale, Huber at 2
  # sigma. The network's errors are correlated from node to node, which the graph's
  # independent priors do not model: cov_scale 16 (rovar mean median over the ten
  # recordings of the README's learned-fusion table, trained / unseen, online: 4 -> 0.064
  # / 0.063 m, 16 -> 0.063 / 0.057, 32 -> 0.064 / 0.055; batch: 4 -> 0.054 / 0.045, 16 ->
  # 0.054 / 0.041, 32 -> 0.054 / 0.041).
  learned_prior: {cov_scale: 16, loss: huber, loss_scale: 2}
