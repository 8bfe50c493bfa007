# P1: a generated stiffened panel (data/panels/README.md: 6000 x 3000 mm deck plate, 4 flat-bar
# longitudinals, 3 slotted transverse webs, 110 fillet welds), welded by the three hanging robots
# of the FR65 gantry cell, each in its own zone; the panel lies where fr65 lies (x 1000, y -1500).
# Lengths in mm, angles in degrees. Paths are relative to this file.
name: panel_p1
description: Generated stiffened panel P1, three robots on a gantry, GA-ordered, DSME programs
seed: 61
cell:
  placement: {x_mm: 1000.0, y_mm: -1500.0, z_mm: 0.0, rz_deg: 0.0}
  gantry:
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
    input: ../data/panels/P1.wld
    options:
      geometry: P1.wrl
      strict_lengths: true
  - stage: classify
    use: simple-geometry
  - stage: sequence
    use: ga
  - stage: plan
    use: standard
    options:
      clearance_mm: 450.0        # via points: lift this far above both seams (and over the webs between)
      touch_inset_mm: 20.0       # touch-sense 20 mm inside the seam, not at a plate's end
      verify: true               # what cannot be made safe goes on the manual-welding list, never into a program
  - stage: check
    use: kinematic
  - stage: write
    use: dsme
