# FR65-74: a hull subassembly between frames 65 and 74 (seed 1's FR65-74sl), welded by
# three hanging robots on one four-axis gantry, each in its own zone (seed 1 §5).
# Lengths in mm, angles in degrees. Paths are relative to this file.
name: fr65
description: Hull subassembly FR65-74, three robots on a gantry, GA-ordered, DSME programs
seed: 65
cell:
  placement: {x_mm: 1000.0, y_mm: -1500.0, z_mm: 0.0, rz_deg: 0.0}
  gantry:
    model: dsme-gantry
    span_x_mm: [0.0, 9500.0]
    span_y_mm: [-2500.0, 2500.0]
    span_z_mm: [1500.0, 3500.0]
    rotation_deg: [-180.0, 180.0]
  robots:
    - {name: R1, model: dsme_gantry_robot, gantry: true, zone: {x_min_mm: 0.0, x_max_mm: 3400.0}}
    - {name: R2, model: dsme_gantry_robot, gantry: true, zone: {x_min_mm: 3400.0, x_max_mm: 5800.0}}
    - {name: R3, model: dsme_gantry_robot, gantry: true, zone: {x_min_mm: 5800.0, x_max_mm: 9500.0}}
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
  - stage: write
    use: dsme
