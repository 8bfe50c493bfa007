# DK2-P31: a flat deck panel between frames 112 and 124 (five bulb-flat longitudinals through
# slots in three T-bar web frames, collars, tripping brackets, scallops at the plate butt and
# seam, two pipe sleeves), welded by the three hanging robots of the FR65 gantry cell, each in
# its own zone: the same pipeline as jobs/fr65.yaml, with the block's geometry read from STL
# and the controller's own collision check left on.
# Lengths in mm, angles in degrees. Paths are relative to this file.
name: deck
description: Deck panel DK2-P31, three robots on a gantry, GA-ordered, DSME programs, controller collision check on
seed: 112
cell:
  # the 8400 x 3500 panel centred in the gantry span: x 550 .. 8950, y -1750 .. 1750 in {W}
  placement: {x_mm: 550.0, y_mm: -1750.0, z_mm: 0.0, rz_deg: 0.0}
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
    input: ../data/deck/DK2-P31.wld
    options:
      geometry: DK2-P31.stl      # ASCII STL, one solid per part, read through trimesh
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
      verify: true               # every seam visit simulated and swept as it is planned; what cannot be made
                                 # safe goes on the manual-welding list, never into a program
  - stage: check
    use: kinematic
  - stage: write
    use: dsme
  - stage: link
    use: dsme
    options:
      collision: "stop"                    # the emulator checks the executed motion; a collision stops the program
      deviation: [3.0, -2.0, 0.0, 0.0]     # the real block lies 3 mm / -2 mm off the drawing; touch sensing finds it
  - stage: scene
    use: usd
    options:
      max_samples: 20000     # per robot: every k-th 16 ms sample of the executed trace, at its true time code
