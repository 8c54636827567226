# office-3 (unseen): a large open-plan floor, 24 m x 18 m (432 m^2). A wide south aisle
# with two concrete pillars; two glass meeting rooms with an open atrium between them;
# to the north an open-plan area and a semi-constructed, cemented area behind concrete
# walls (low texture), and a concrete pillar in the open plan. Exterior walls concrete.
# Paths: south_aisle (straight, all favorable anchors in LoS), atrium_loop (curvy loop
# through the atrium, the north area and the construction area), north_curve (curvy,
# open plan north).
# Practical: the east end of the south aisle is dimmed; C2, C4 and C5 move inside the
# meeting rooms, behind their glass walls.
name: office-3
set: unseen
resolution_m: 0.05
ceiling_m: 3.0
tag_height_m: 1.2
rooms:
  - {name: south_aisle,  min: [0.0, 0.0],   max: [24.0, 6.0],  lighting: 0.95, texture: 0.75}
  - {name: west_aisle,   min: [0.0, 6.0],   max: [4.0, 11.0],  lighting: 0.85, texture: 0.6}
  - {name: meet_1,       min: [4.0, 6.0],   max: [10.0, 11.0], lighting: 1.0,  texture: 0.55}
  - {name: atrium,       min: [10.0, 6.0],  max: [16.0, 11.0], lighting: 0.9,  texture: 0.6}
  - {name: meet_2,       min: [16.0, 6.0],  max: [22.0, 11.0], lighting: 1.0,  texture: 0.55}
  - {name: east_aisle,   min: [22.0, 6.0],  max: [24.0, 11.0], lighting: 0.85, texture: 0.6}
  - {name: construction, min: [0.0, 11.0],  max: [12.0, 18.0], lighting: 0.7,  texture: 0.3}
  - {name: open_north,   min: [12.0, 11.0], max: [24.0, 18.0], lighting: 0.9,  texture: 0.8}
walls:
  # exterior
  - {a: [0.0, 0.0],   b: [24.0, 0.0],  material: concrete, thickness_m: 0.3}
  - {a: [24.0, 0.0],  b: [24.0, 18.0], material: concrete, thickness_m: 0.3}
  - {a: [24.0, 18.0], b: [0.0, 18.0],  material: concrete, thickness_m: 0.3}
  - {a: [0.0, 18.0],  b: [0.0, 0.0],   material: concrete, thickness_m: 0.3}
  # a pillar in the open plan north (0.4 m wide, rounded ends)
  - {a: [18.5, 16.6], b: [18.5, 16.8], material: concrete, thickness_m: 0.4}
  # meeting room 1 (glass), door at x 6.2-7.4
  - {a: [4.0, 6.0],   b: [6.2, 6.0],   material: glass, thickness_m: 0.05}
  - {a: [7.4, 6.0],   b: [10.0, 6.0],  material: glass, thickness_m: 0.05}
  - {a: [4.0, 6.0],   b: [4.0, 11.0],  material: glass, thickness_m: 0.05}
  - {a: [10.0, 6.0],  b: [10.0, 11.0], material: glass, thickness_m: 0.05}
  # meeting room 2 (glass), door at x 19-20.2
  - {a: [16.0, 6.0],  b: [19.0, 6.0],  material: glass, thickness_m: 0.05}
  - {a: [20.2, 6.0],  b: [22.0, 6.0],  material: glass, thickness_m: 0.05}
  - {a: [16.0, 6.0],  b: [16.0, 11.0], material: glass, thickness_m: 0.05}
  - {a: [22.0, 6.0],  b: [22.0, 11.0], material: glass, thickness_m: 0.05}
  - {a: [16.0, 11.0], b: [22.0, 11.0], material: glass, thickness_m: 0.05}
  # construction area: concrete, door to the west aisle at x 1-2.2, to the north area at
  # y 13-14.5
  - {a: [0.0, 11.0],  b: [1.0, 11.0],  material: concrete, thickness_m: 0.25}
  - {a: [2.2, 11.0],  b: [12.0, 11.0], material: concrete, thickness_m: 0.25}
  - {a: [12.0, 11.0], b: [12.0, 13.0], material: concrete, thickness_m: 0.25}
  - {a: [12.0, 14.5], b: [12.0, 18.0], material: concrete, thickness_m: 0.25}
anchors:
  - {id: C0, position: [0.17, 3.0, 2.4]}
  - {id: C1, position: [4.0, 0.17, 2.5]}
  - {id: C2, position: [12.0, 0.17, 2.2]}
  - {id: C3, position: [23.83, 3.5, 2.4]}
  - {id: C4, position: [17.5, 5.95, 2.4]}
  - {id: C5, position: [8.5, 5.95, 2.4]}
  - {id: C6, position: [20.0, 0.17, 2.6]}
paths:
  - name: south_aisle
    closed: false
    waypoints: [[1.5, 1.5], [22.5, 1.5]]
  - name: atrium_loop
    closed: true
    waypoints: [[2.5, 3.5], [11.5, 4.0], [13.0, 8.5], [14.0, 13.75], [10.5, 13.75], [6.0, 15.5],
                [1.6, 14.0], [1.6, 9.5]]
  - name: north_curve
    closed: false
    waypoints: [[13.5, 12.2], [17.0, 14.5], [20.5, 12.3], [23.0, 15.0], [21.0, 17.0]]
practical:
  dim_zones:
    - {name: aisle_east_dim, min: [15.0, 0.0], max: [24.0, 6.0], lighting: 0.2}
  nlos_moves:
    - {anchor: C2, position: [16.06, 9.5, 2.2]}
    - {anchor: C4, position: [21.94, 8.5, 2.4]}
    - {anchor: C5, position: [7.0, 10.85, 2.4]}
