# home (unseen): a flat, 12 m x 10 m (120 m^2). An open-plan living room and kitchen
# (a kitchen island below tag height), a hallway, two
# bedrooms (a wooden wardrobe in one) and a bathroom. Exterior walls brick, a brick
# load-bearing wall between bedroom 1 and the bathroom, the rest drywall.
# Paths: living_kitchen (curvy loop through the living room and kitchen, all favorable
# anchors in LoS), hallway (straight),
# bedrooms (from bedroom 1 along the hallway into bedroom 2).
# Practical: the west of the living room is dim (curtains drawn); H3 and H4 move into the
# bedrooms, behind the hallway walls.
name: home
set: unseen
resolution_m: 0.05
ceiling_m: 2.6
tag_height_m: 1.2
rooms:
  - {name: living,  min: [0.0, 0.0],  max: [7.0, 5.0],   lighting: 0.85, texture: 0.75}
  - {name: kitchen, min: [7.0, 0.0],  max: [12.0, 5.0],  lighting: 0.95, texture: 0.65}
  - {name: hallway, min: [0.0, 5.0],  max: [12.0, 6.4],  lighting: 0.6,  texture: 0.4}
  - {name: bed_1,   min: [0.0, 6.4],  max: [4.5, 10.0],  lighting: 0.7,  texture: 0.7}
  - {name: bath,    min: [4.5, 6.4],  max: [7.0, 10.0],  lighting: 0.9,  texture: 0.3}
  - {name: bed_2,   min: [7.0, 6.4],  max: [12.0, 10.0], lighting: 0.75, texture: 0.7}
walls:
  # exterior brick
  - {a: [0.0, 0.0],   b: [12.0, 0.0],  material: brick, thickness_m: 0.3}
  - {a: [12.0, 0.0],  b: [12.0, 10.0], material: brick, thickness_m: 0.3}
  - {a: [12.0, 10.0], b: [0.0, 10.0],  material: brick, thickness_m: 0.3}
  - {a: [0.0, 10.0],  b: [0.0, 0.0],   material: brick, thickness_m: 0.3}
  # hallway south wall, doors at x 2.5-3.6 (living) and 9-10 (kitchen)
  - {a: [0.0, 5.0],   b: [2.5, 5.0],   material: drywall}
  - {a: [3.6, 5.0],   b: [9.0, 5.0],   material: drywall}
  - {a: [10.0, 5.0],  b: [12.0, 5.0],  material: drywall}
  # hallway north wall, doors at x 1.5-2.4 (bed_1), 5.3-6.1 (bath), 9.5-10.4 (bed_2)
  - {a: [0.0, 6.4],   b: [1.5, 6.4],   material: drywall}
  - {a: [2.4, 6.4],   b: [5.3, 6.4],   material: drywall}
  - {a: [6.1, 6.4],   b: [9.5, 6.4],   material: drywall}
  - {a: [10.4, 6.4],  b: [12.0, 6.4],  material: drywall}
  # between the bedrooms and the bathroom
  - {a: [4.5, 6.4],   b: [4.5, 10.0],  material: brick, thickness_m: 0.2}
  - {a: [7.0, 6.4],   b: [7.0, 10.0],  material: drywall}
  # furniture: kitchen island (0.9 m high), wardrobe in bed_1
  - {a: [8.3, 2.6],   b: [10.0, 2.6],  material: wood, thickness_m: 0.6, height_m: 0.9}
  - {a: [0.5, 8.0],   b: [0.5, 9.6],   material: wood, thickness_m: 0.6, height_m: 2.2}
anchors:
  - {id: H0, position: [0.15, 2.5, 2.3]}
  - {id: H1, position: [3.5, 0.15, 2.4]}
  - {id: H2, position: [9.0, 0.15, 2.2]}
  - {id: H3, position: [11.85, 2.5, 2.4]}
  - {id: H4, position: [5.5, 4.94, 2.4]}
  - {id: H5, position: [11.0, 4.94, 2.3]}
paths:
  - name: living_kitchen
    closed: true
    waypoints: [[1.5, 1.5], [6.0, 1.3], [10.8, 1.5], [11.0, 3.8], [8.0, 4.2], [5.5, 3.0],
                [2.5, 4.2], [1.2, 3.2]]
  - name: hallway
    closed: false
    waypoints: [[0.8, 5.7], [11.2, 5.7]]
  - name: bedrooms
    closed: false
    waypoints: [[3.6, 8.9], [1.95, 7.4], [1.95, 5.7], [9.95, 5.7], [9.95, 7.5], [8.0, 9.0],
                [11.0, 9.0]]
practical:
  dim_zones:
    - {name: living_curtains, min: [0.0, 0.0], max: [4.0, 5.0], lighting: 0.12}
  nlos_moves:
    - {anchor: H3, position: [11.85, 8.0, 2.4]}
    - {anchor: H4, position: [2.5, 9.85, 2.4]}
