# FR65-74 (seed 1's FR65-74sl) welded by FANUC M-6iB / ArcMate 100iB arms hanging from the
# four-axis gantry, as in seed 1's cell: the same block, the same read → classify →
# sequence (GA) → plan → check → write pipeline as jobs/fr65.yaml (the kinematic checker
# verifies the plan with the FANUC cell: reach, joint limits, collisions); only the robot model
# (fanuc_m6ib_gantry) and the writer (fanuc: ArcTool .LS) differ — a job switches robot
# brand by configuration alone. Three robots, each with its own zone along X (as in
# jobs/fr65.yaml); the controller drives each robot's gantry axes as motion group 2
# (GP2 in /POS, DEFAULT_GROUP 1,1,*,*,*). The M-6iB reaches ~1.4 m (the DSME arm 1.6 m):
# the gantry's Z stroke goes down to 1000 mm so the arm reaches the scallops at the
# bottom plate (z = 0) and their retreats below it.
# Lengths in mm, angles in degrees. Paths are relative to this file.
name: fr65_fanuc
description: Hull subassembly FR65-74, three FANUC M-6iB arms on a gantry, ArcTool .LS programs
seed: 65
cell:
  placement: {x_mm: 1000.0, y_mm: -1500.0, z_mm: 0.0, rz_deg: 0.0}
  gantry:
    span_x_mm: [0.0, 9500.0]
    span_y_mm: [-2500.0, 2500.0]
    span_z_mm: [1000.0, 3500.0]
    rotation_deg: [-180.0, 180.0]
  robots:
    - {name: R1, model: fanuc_m6ib_gantry, gantry: true, zone: {x_min_mm: 0.0, x_max_mm: 3400.0}}
    - {name: R2, model: fanuc_m6ib_gantry, gantry: true, zone: {x_min_mm: 3400.0, x_max_mm: 5800.0}}
    - {name: R3, model: fanuc_m6ib_gantry, gantry: true, zone: {x_min_mm: 5800.0, x_max_mm: 9500.0}}
stages:
  - stage: read
    use: tribon
    input: ../data/fr65/FR65-74sl.wld
    options:
      geometry: FR65-74sl.wrl
  - stage: classify
    use: simple-geometry
  - stage: sequence
    use: ga
  - stage: plan
    use: standard
    # FANUC touch sensing searches along the axes of the arm's frame (Search[+X]), which turns
    # with the gantry head: seams with a web search are first planned with the head turned so
    # the search runs along the arm's X or Y axis
    options: {motion: {gantry_touch_aligned: true}}
  - stage: check
    use: kinematic
  - stage: write
    use: fanuc
    options: {process: arc, weld_speed: schedule, touch: true}
