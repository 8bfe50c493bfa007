# Seed 2 (Loredo-Flores et al. 2008): 21 spot configurations of a FANUC ArcMate 100i
# (Table II, joint angles in FANUC degrees: J3 against the horizontal), ordered by the GA
# with the joint metric of eq. 5 as an open path with free ends, written as one SpotTool
# .LS program with joint-form positions. The ArcMate 100i's successor, the ArcMate
# 100iB / M-6iB (fanuc_m6ib), stands in for it: the paper gives no dimensions.
# Lengths in mm, angles in degrees. Paths are relative to this file.
name: spot21
description: Seed 2's 21-point task (Table II), GA-ordered by joint displacement, FANUC SpotTool program
seed: 2
cell:
  robots:
    # FANUC world frame on the J1 axis at J2 height: 450 mm above the floor
    - {name: R1, model: fanuc_m6ib, base: [0.0, 0.0, 450.0, 0.0]}
stages:
  - stage: read
    use: joints-csv
    input: ../plugins/ga/olp_ga/data/seed2_table2.csv
    options: {robot: R1, thickness_mm: 1.0, name: spot21}
  - stage: classify
    use: point-task
    options: {approach_mm: 50.0, retreat_mm: 50.0}
  - stage: sequence
    use: ga
    # open path, free ends, eq. 5 (sum of |joint differences|); the exact solver certifies it
    options: {metric: l1, path: open, mode: default}
  - stage: plan
    use: standard
  - stage: check
    use: point-cycle
    options:
      tool_speed_mm_s: 160.0
      reference:
        label: seed 2 Table I, path 15
        designated_deg: 112.082
        optimised_deg: 98.751
        designated_s: 6.163
        optimised_s: 5.595
  - stage: write
    use: fanuc
    options: {process: spot, spot_path: joint, spot: "SD=1,P=1,S=1,ED=1"}
