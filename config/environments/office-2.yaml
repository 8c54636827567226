# office-2 (trained): an L-shaped lab floor (180 m^2). A bright open lab hall
# (20 m x 6 m) and, at its east end, a wing to the north: a 2.5 m wide corridor with a
# server room (metal racks) and an office off it. Exterior walls concrete, drywall
# towards the neighbouring tenancy on the inside of the L.
# Paths: hall_loop (curvy loop in the hall, all favorable anchors in LoS), wing_corridor
# (straight, from the hall up the wing corridor), office_visit (hall, corridor, office).
# Practical: the west of the hall is dimmed; B2 moves into the office, B4 into the server
# room, B5 to the far end of the wing corridor, all behind walls from the hall.
name: office-2
set: trained
resolution_m: 0.05
ceiling_m: 2.7
tag_height_m: 1.2
rooms:
  - {name: hall_west,     min: [0.0, 0.0],   max: [10.0, 6.0],  lighting: 0.9,  texture: 0.8}
  - {name: hall_east,     min: [10.0, 0.0],  max: [20.0, 6.0],  lighting: 1.0,  texture: 0.7}
  - {name: wing_corridor, min: [14.0, 6.0],  max: [16.5, 16.0], lighting: 0.8,  texture: 0.35}
  - {name: server,        min: [16.5, 6.0],  max: [20.0, 11.0], lighting: 0.5,  texture: 0.6}
  - {name: office,        min: [16.5, 11.0], max: [20.0, 16.0], lighting: 0.9,  texture: 0.7}
walls:
  # exterior (concrete) and, on the inside of the L, the partitions towards the
  # neighbouring tenancy (drywall)
  - {a: [0.0, 0.0],   b: [20.0, 0.0],  material: concrete, thickness_m: 0.25}
  - {a: [20.0, 0.0],  b: [20.0, 16.0], material: concrete, thickness_m: 0.25}
  - {a: [20.0, 16.0], b: [14.0, 16.0], material: concrete, thickness_m: 0.25}
  - {a: [14.0, 16.0], b: [14.0, 6.0],  material: drywall, thickness_m: 0.15}
  - {a: [14.0, 6.0],  b: [0.0, 6.0],   material: drywall, thickness_m: 0.15}
  - {a: [0.0, 6.0],   b: [0.0, 0.0],   material: concrete, thickness_m: 0.25}
  # server room, door to the corridor at y 7.5-8.5, a row of metal racks inside
  - {a: [16.5, 6.0],  b: [20.0, 6.0],  material: drywall}
  - {a: [16.5, 6.0],  b: [16.5, 7.5],  material: drywall}
  - {a: [16.5, 8.5],  b: [16.5, 11.0], material: drywall}
  - {a: [16.5, 11.0], b: [20.0, 11.0], material: drywall}
  - {a: [19.0, 7.0],  b: [19.0, 10.5], material: metal, thickness_m: 0.6, height_m: 2.0}
  # office: glass side light towards the corridor, door at y 13-14.2
  - {a: [16.5, 11.0], b: [16.5, 13.0], material: glass, thickness_m: 0.05}
  - {a: [16.5, 14.2], b: [16.5, 16.0], material: drywall}
anchors:
  - {id: B0, position: [0.15, 3.0, 2.4]}
  - {id: B1, position: [6.0, 0.15, 2.3]}
  - {id: B2, position: [14.0, 0.15, 2.5]}
  - {id: B3, position: [19.85, 3.0, 2.4]}
  - {id: B4, position: [18.0, 5.92, 2.4]}
  - {id: B5, position: [9.0, 5.85, 2.4]}
paths:
  - name: hall_loop
    closed: true
    waypoints: [[2.0, 1.5], [7.0, 1.2], [12.0, 2.2], [17.5, 1.3], [18.5, 3.5], [16.0, 4.8],
                [10.0, 3.8], [5.0, 4.8], [1.5, 4.0]]
  - name: wing_corridor
    closed: false
    waypoints: [[15.25, 1.0], [15.25, 15.3]]
  - name: office_visit
    closed: false
    waypoints: [[3.0, 3.0], [15.25, 3.0], [15.25, 13.6], [18.2, 13.6], [18.6, 15.0]]
practical:
  dim_zones:
    - {name: hall_west_dim, min: [0.0, 0.0], max: [8.0, 6.0], lighting: 0.2}
  nlos_moves:
    - {anchor: B2, position: [17.0, 15.85, 2.4]}
    - {anchor: B4, position: [18.0, 6.1, 2.3]}
    - {anchor: B5, position: [15.25, 15.85, 2.4]}
