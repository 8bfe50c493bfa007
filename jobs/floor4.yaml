# A day on the work floor (seed 1 §1, §5.1; issue 14): four blocks — the hull subassembly FR65-74,
# the deck panel DK2-P31 and two generated stiffened panels P1 and P2 (data/panels) — arranged on
# one 20 x 9 m floor by the packer so the three gantry robots' weld is balanced, each block's pose
# measured from its three vision markers (eqs. 11-13), one program per robot across the blocks,
# GA-ordered, checked, written, run on the emulated DSME controller, exported as one scene.
# Lengths in mm, angles in degrees. Paths are relative to this file.
name: floor4
description: Four blocks on one floor, packed, calibrated from markers, three robots on one gantry
seed: 14
cell:
  floor:
    x_mm: [0.0, 20000.0]
    y_mm: [-4500.0, 4500.0]
    keep_out:
      - {label: column C2, x_mm: [9700.0, 10300.0], y_mm: [3900.0, 4500.0]}
  vision: {offset_mm: 300.0, tolerance_mm: 1.0}
  gantry:
    span_x_mm: [0.0, 20000.0]
    span_y_mm: [-4500.0, 4500.0]
    span_z_mm: [1500.0, 3500.0]
    rotation_deg: [-180.0, 180.0]
  robots:
    - {name: R1, model: dsme_gantry_robot, gantry: true, zone: {x_min_mm: 0.0, x_max_mm: 6700.0}}
    - {name: R2, model: dsme_gantry_robot, gantry: true, zone: {x_min_mm: 6700.0, x_max_mm: 13300.0}}
    - {name: R3, model: dsme_gantry_robot, gantry: true, zone: {x_min_mm: 13300.0, x_max_mm: 20000.0}}
stages:
  - stage: read
    use: tribon
    blocks:
      - {name: FR65, markers: ../data/floor4/markers/FR65.csv, input: ../data/fr65/FR65-74sl.wld, options: {geometry: FR65-74sl.wrl}}
      - {name: DK2, markers: ../data/floor4/markers/DK2.csv, input: ../data/deck/DK2-P31.wld, options: {geometry: DK2-P31.stl, strict_lengths: true}}
      - {name: P1, markers: ../data/floor4/markers/P1.csv, input: ../data/panels/P1.wld, options: {geometry: P1.wrl, strict_lengths: true}}
      - {name: P2, markers: ../data/floor4/markers/P2.csv, input: ../data/panels/P2.wld, options: {geometry: P2.wrl, strict_lengths: true}}
  - stage: arrange
    use: packer
  - stage: classify
    use: simple-geometry
  - stage: sequence
    use: ga
  - stage: plan
    use: standard
    options:
      clearance_mm: 450.0
      touch_inset_mm: 20.0
      verify: true               # every seam visit simulated and swept as it is planned; what cannot be made
                                 # safe goes on the manual-welding list, never into a program
  - stage: check
    use: kinematic
  - stage: write
    use: dsme
  - stage: link
    use: dsme
  - stage: scene
    use: usd
