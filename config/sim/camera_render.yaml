# Camera render parameters of the simulator's stereo renderer (rovar::sim::RenderParams;
# image formation at the top of include/rovar/sim/camera_render.hpp). Strict: every key
# must be present, no others. Used by `rovar simulate --camera render` and
# `rovar vo-report` (--render-model FILE).
#
# Calibrated against the paper's Fig. 5 through the ORB front end (not a formula):
# light_gamma and detail_gain set so that `rovar vo-report --quick` (office-1 corridor,
# practical conditions, walking, ORB budget 1500) gives median matched keypoints M of
# 565 in the bright corridor and 222 in its dim zone (paper ~570 and ~250), with
# tracking lost and re-initialised in the darkest stretch (paper: under ~100). Before:
# light_gamma 1.2, detail_gain 0.48 gave 299 / 106. Sweep (bright / dim M): detail 0.7
# 535 / 363; 0.9 588 / 515; 0.8 with gamma 1.3 571 / 361, 1.4 565 / 222, 1.6 568 / 99.
#
# Light: irradiance = lighting^light_gamma (the environment's lighting 0..1; with a gamma
# > 1 the dim zone of office-1, 0.15, gets 1/12 of the light of its 0.9 corridor).
light_gamma: 1.4
# Sensor: a bright office frame (~5 ms) collects ~800 electrons per pixel (SNR ~30), one
# in the dim zone ~210 at the longest exposure and the highest gain (SNR ~14, darker).
electrons_per_ms: 400
full_well_e: 2400
read_noise_e: 5
# Auto exposure: target mean grey level, exposure range, highest gain (exposure first).
target_mean_dn: 110
min_exposure_ms: 0.05
max_exposure_ms: 16
max_gain: 2.5
# Lens blur (also hides the aliasing of wall edges), px.
optics_sigma_px: 0.6
# World-fixed textures: texel size (m), texels per tile side (a power of two; the tile
# period is texel_m * tile_texels), and the contrast of the detail layer (posters, tiles,
# flecks: what sets how many corners FAST finds).
texel_m: 0.008
tile_texels: 512
detail_gain: 0.8
# Motion blur: at most this many samples along a streak.
max_blur_samples: 16
