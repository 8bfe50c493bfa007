# FR65-74 (seed 1's FR65-74sl) welded by FANUC ArcMate 100iB / M-6iB arms: the same block,
# the same read → classify → sequence (GA) → write pipeline as jobs/fr65.yaml; only the cell
# (robots) and the writer (fanuc: ArcTool .LS) differ — a job switches robot brand by
# configuration alone. Four floor-standing arms in the block's centre aisle (y = 0),
# each owning an 1800 mm zone along X. An M-6iB reaches ~1.4 m (plus the torch): seams
# beyond that are written with a warning and reported by the writer.
# Lengths in mm, angles in degrees. Paths are relative to this file.
name: fr65_fanuc
description: Hull subassembly FR65-74 welded by four FANUC M-6iB arms, ArcTool .LS programs
seed: 65
cell:
  placement: {x_mm: 1000.0, y_mm: -1500.0, z_mm: 0.0, rz_deg: 0.0}
  robots:
    # base = FANUC world frame: on the J1 axis at J2 height, 450 mm above the floor
    - {name: R1, model: fanuc_m6ib, base: [1900.0, 0.0, 450.0, 0.0], zone: {x_min_mm: 1000.0, x_max_mm: 2800.0}}
    - {name: R2, model: fanuc_m6ib, base: [3700.0, 0.0, 450.0, 0.0], zone: {x_min_mm: 2800.0, x_max_mm: 4600.0}}
    - {name: R3, model: fanuc_m6ib, base: [5500.0, 0.0, 450.0, 0.0], zone: {x_min_mm: 4600.0, x_max_mm: 6400.0}}
    - {name: R4, model: fanuc_m6ib, base: [7300.0, 0.0, 450.0, 0.0], zone: {x_min_mm: 6400.0, x_max_mm: 8200.0}}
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
    use: fanuc
    options: {process: arc, weld_speed: schedule, touch: true}
