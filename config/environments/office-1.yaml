# office-1 (trained): one floor of an office, 30 m x 13 m (390 m^2).
# A corridor along y 4..6.5 opens onto an open-plan area (low cubicle partitions, a
# concrete lift core against the north wall); along the south a row of rooms behind the
# corridor wall: two offices (drywall), a glass-walled meeting room with two doors and a
# concrete storage room. Exterior walls concrete.
# Paths: corridor (straight, all favorable anchors in LoS), open_loop (curvy loop: the
# corridor east, a visit to the concrete storage room, where every anchor is behind
# concrete (the RF-weak segment of the paper's Fig. 8, next to the dim corridor east in
# practical), then the open plan), rooms (through the meeting room into office_b).
# Practical: the east end of the corridor is dimmed; A2, A3, A5 move into the south rooms
# (office_b, meeting, office_a), behind the corridor's drywall or glass (and the room
# partitions from farther away).
name: office-1
set: trained
resolution_m: 0.05
ceiling_m: 2.8
tag_height_m: 1.2
rooms:
  - {name: corridor,  min: [0.0, 4.0],  max: [30.0, 6.5],  lighting: 0.9,  texture: 0.45}
  - {name: open_plan, min: [0.0, 6.5],  max: [30.0, 13.0], lighting: 0.95, texture: 0.8}
  - {name: office_a,  min: [0.0, 0.0],  max: [8.0, 4.0],   lighting: 0.85, texture: 0.75}
  - {name: meeting,   min: [8.0, 0.0],  max: [16.0, 4.0],  lighting: 1.0,  texture: 0.6}
  - {name: office_b,  min: [16.0, 0.0], max: [24.0, 4.0],  lighting: 0.85, texture: 0.7}
  - {name: storage,   min: [24.0, 0.0], max: [30.0, 4.0],  lighting: 0.6,  texture: 0.5}
walls:
  # exterior
  - {a: [0.0, 0.0],   b: [30.0, 0.0],  material: concrete, thickness_m: 0.25}
  - {a: [30.0, 0.0],  b: [30.0, 13.0], material: concrete, thickness_m: 0.25}
  - {a: [30.0, 13.0], b: [0.0, 13.0],  material: concrete, thickness_m: 0.25}
  - {a: [0.0, 13.0],  b: [0.0, 0.0],   material: concrete, thickness_m: 0.25}
  # corridor south wall, doors at x 3-4.2, 9-10.2, 13.5-14.7, 19-20.2, 26-27.2
  - {a: [0.0, 4.0],   b: [3.0, 4.0],   material: drywall}
  - {a: [4.2, 4.0],   b: [8.0, 4.0],   material: drywall}
  - {a: [8.0, 4.0],   b: [9.0, 4.0],   material: glass, thickness_m: 0.05}
  - {a: [10.2, 4.0],  b: [13.5, 4.0],  material: glass, thickness_m: 0.05}
  - {a: [14.7, 4.0],  b: [16.0, 4.0],  material: glass, thickness_m: 0.05}
  - {a: [16.0, 4.0],  b: [19.0, 4.0],  material: drywall}
  - {a: [20.2, 4.0],  b: [24.0, 4.0],  material: drywall}
  - {a: [24.0, 4.0],  b: [26.0, 4.0],  material: concrete, thickness_m: 0.2}
  - {a: [27.2, 4.0],  b: [30.0, 4.0],  material: concrete, thickness_m: 0.2}
  # partitions between the south rooms
  - {a: [8.0, 0.0],   b: [8.0, 4.0],   material: drywall}
  - {a: [16.0, 0.0],  b: [16.0, 4.0],  material: glass, thickness_m: 0.05}
  - {a: [24.0, 0.0],  b: [24.0, 4.0],  material: concrete, thickness_m: 0.2}
  # open plan: two rows of cubicle partitions (1.4 m high) and the lift core
  - {a: [3.0, 9.2],   b: [11.0, 9.2],  material: drywall, thickness_m: 0.08, height_m: 1.4}
  - {a: [17.0, 9.2],  b: [26.0, 9.2],  material: drywall, thickness_m: 0.08, height_m: 1.4}
  - {a: [14.0, 11.5], b: [16.0, 11.5], material: concrete, thickness_m: 0.2}
  - {a: [14.0, 11.5], b: [14.0, 13.0], material: concrete, thickness_m: 0.2}
  - {a: [16.0, 11.5], b: [16.0, 13.0], material: concrete, thickness_m: 0.2}
anchors:
  - {id: A0, position: [0.15, 5.2, 2.4]}
  - {id: A1, position: [8.0, 12.85, 2.5]}
  - {id: A2, position: [17.5, 4.08, 2.3]}
  - {id: A3, position: [29.85, 8.5, 2.4]}
  - {id: A4, position: [22.0, 12.85, 2.4]}
  - {id: A5, position: [6.0, 4.08, 2.4]}
  - {id: A6, position: [2.0, 12.85, 2.2]}
paths:
  - name: corridor
    closed: false
    waypoints: [[1.0, 5.25], [29.0, 5.25]]
  - name: open_loop
    closed: true
    waypoints: [[2.0, 5.25], [15.0, 5.5], [26.6, 5.4], [26.6, 2.0], [29.0, 2.0], [29.0, 1.0],
                [25.0, 1.0], [25.0, 2.6], [26.6, 2.6], [26.6, 5.6], [27.5, 7.8], [28.5, 10.5],
                [24.0, 11.8], [16.8, 11.6], [16.5, 9.8], [11.5, 9.9], [2.0, 10.8], [1.2, 8.0]]
  - name: rooms
    closed: false
    waypoints: [[1.0, 5.0], [9.6, 5.0], [9.6, 2.0], [14.1, 2.0], [14.1, 5.0], [19.6, 5.0],
                [19.6, 2.0], [22.5, 2.0]]
practical:
  dim_zones:
    - {name: corridor_east, min: [20.0, 4.0], max: [30.0, 8.5], lighting: 0.15}
  nlos_moves:
    - {anchor: A2, position: [21.0, 0.2, 2.3]}
    - {anchor: A3, position: [12.0, 0.2, 2.4]}
    - {anchor: A5, position: [2.0, 0.2, 2.4]}
