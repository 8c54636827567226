format_version: 1
source: simulator
environment: office-1
environment_set: trained
conditions: practical
motion: walk
seed: 42
rates:
  uwb_hz: 15
  vo_hz: 30
  gt_hz: 50
prf_mhz: 64
tag_height_m: 1.2
p_b_tag: [0, 0, 0.1]
nlos_anchors: [A3]
lighting_zones:
  - name: dim
    min: [0, 0]
    max: [4, 3]
    lighting: 0.2
agents: [p1, p2]
