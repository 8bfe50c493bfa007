# FR65-74: a hull subassembly between frames 65 and 74 (seed 1's FR65-74sl), welded by
# three hanging robots on one four-axis gantry, each in its own zone (seed 1 §5): CAD import,
# seam classification, GA ordering, planning (via points, touch sensing, gantry stations,
# IK branches), the check of the plan, DSME programs, execution on the emulated controller
# over TCP/IP, and the USD scene.
# Lengths in mm, angles in degrees. Paths are relative to this file.
name: fr65
description: Hull subassembly FR65-74, three robots on a gantry, GA-ordered, DSME programs
seed: 65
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
    input: ../data/fr65/FR65-74sl.wld
    options:
      geometry: FR65-74sl.wrl
  - stage: classify
    use: simple-geometry
  - stage: sequence
    use: ga
  - stage: plan
    use: standard
    options:
      clearance_mm: 450.0        # via points: lift this far above both seams (and over the floors between)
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
      deviation: [3.0, -2.0, 0.0, 0.0]     # the real block lies 3 mm / -2 mm off the drawing; touch sensing finds it
  - stage: scene
    use: usd
    options:
      tcp_tolerance_mm: 0.5    # the animation keeps the 16 ms samples of the executed trace the motion needs:
      tcp_tolerance_deg: 0.1   # the TCP within 0.5 mm / 0.1 deg of the trace at every sample, true time codes
