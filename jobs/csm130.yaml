# Seed 2 (Loredo-Flores et al. 2008) §II-III on a simulated camera rig: the 130 dots of the
# sheet of Fig. 6 (10 x 13, 2 mm), clicked on camera 1's image (data/csm/dots130_cam1.csv,
# written by `olp csm designate`), positioned by camera-space manipulation (eqs. 1-3,
# three cameras, 7 x 7 laser spots, the operator's polygon), each configuration scored
# against the rig's truth; then ordered by the GA with the joint metric of eq. 5 and
# written as one FANUC SpotTool .LS program with joint-form positions, as jobs/spot21.yaml.
# The ArcMate 100iB / M-6iB (fanuc_m6ib) stands in for seed 2's ArcMate 100i.
# Lengths in mm, angles in degrees. Paths are relative to this file.
name: csm130
description: Seed 2's vision-based designation (CSM) of the 130-dot sheet, GA-ordered, FANUC SpotTool program
seed: 2
cell:
  robots:
    - {name: R1, model: fanuc_m6ib, base: [0.0, 0.0, 450.0, 0.0]}
stages:
  - stage: read
    use: csm-rig
    input: ../data/csm/dots130_cam1.csv
    options: {robot: R1, rig_seed: 2, surface: plane, cameras: 3, noise_px: 0.3}
  - stage: classify
    use: point-task
    options: {approach_mm: 50.0, retreat_mm: 50.0}
  - stage: sequence
    use: ga
    options: {metric: l1, path: open, mode: default}
  - stage: plan
    use: standard
  - stage: check
    use: point-cycle
    options:
      tool_speed_mm_s: 160.0
      # no figures: seed 2's Table I has paths of 3-35 points, none of 130; the user order
      # (the sheet's numbering) is the file order here, and the read stage's section gives it
      reference: {label: "seed 2 Table I (paths of 3-35 points, none of 130)"}
  - stage: write
    use: fanuc
    options: {process: spot, spot_path: joint, spot: "SD=1,P=1,S=1,ED=1"}
