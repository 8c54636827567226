format_version: 1
source: "simulator (2 laps)"
environment: home
environment_set: unseen
conditions: practical
motion: walk
seed: 1
rates:
  uwb_hz: 15
  vo_hz: 30
  gt_hz: 50
prf_mhz: 64
tag_height_m: 1.2
p_b_tag: [0, 0, 0]
nlos_anchors: [H3, H4]
lighting_zones:
  - name: living_curtains
    min: [0, 0]
    max: [4, 5]
    lighting: 0.12
agents: [a0, a1]
