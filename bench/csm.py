"""Mean positioning error of seed 2's camera-space manipulation on the simulated rig, over
the 130 dots of the sheet, against pixel noise and the number of cameras (plane and
curved panel). Prints a table; no lock needed (about 10 s per cell on this machine).

    python bench/csm.py [--quick]      # --quick: plane only, 2 of the noise levels

A second table: the error against the cameras' distance (the focal length scaled with it),
which is the orthographic model's own error against the rig's pinhole cameras.
"""

from __future__ import annotations

import sys
import time

import numpy as np


def run_cell(solver, surface: str, cameras: int, noise: float, seed: int = 2, distance_mm: float = 2500.0,
             droop_deg: float = 0.0, with_nominal: bool = False):
    from olp_csm.positioning import position_targets
    from olp_csm.rig import RigSpec, build_rig

    # the focal length follows the distance: 1.6 px per mm on the panel at every distance
    rig = build_rig(RigSpec(seed=seed, surface=surface, cameras=cameras, noise_px=noise, camera_distance_mm=distance_mm,
                            focal_px=1.6 * distance_mm, droop_deg=droop_deg))
    labels, uv, seen = rig.dot_clicks(0)
    res = position_targets(rig, solver, labels, [0] * len(labels), uv, rig.operator_polygon(0), 0)
    e = np.array([t.error_mm for t in res.targets if t.status == "ok"])
    if with_nominal:
        return len(e), len(labels), e, np.array([t.nominal_error_mm for t in res.targets if t.status == "ok"
                                                 and t.nominal_error_mm is not None])
    return len(e), len(labels), e


def main() -> None:
    from olp_core.kinematics.solver import RobotSolver
    from olp_core.plugins import load_plugins

    quick = "--quick" in sys.argv
    model = load_plugins().registry.get("robot_model", "fanuc_m6ib").impl()
    solver = RobotSolver(model)
    noises = (0.0, 0.3) if quick else (0.0, 0.1, 0.3, 0.5, 1.0)
    surfaces = ("plane",) if quick else ("plane", "curved")
    print("CSM positioning error over seed 2's 130 dots (rig seed 2, base error 2 mm / 0.2 deg), mm")
    print(f"{'surface':<8} {'cameras':>7} {'noise px':>8} {'positioned':>10} {'mean':>7} {'std':>7} {'max':>7} "
          f"{'s':>6}")
    for surface in surfaces:
        for cameras in (2, 3):
            for noise in noises:
                t0 = time.perf_counter()
                n, total, e = run_cell(solver, surface, cameras, noise)
                dt = time.perf_counter() - t0
                stats = (f"{e.mean():7.3f} {e.std():7.3f} {e.max():7.3f}" if n else f"{'—':>7} {'—':>7} {'—':>7}")
                print(f"{surface:<8} {cameras:>7} {noise:>8.1f} {f'{n}/{total}':>10} {stats} {dt:6.1f}", flush=True)
    if quick:
        return
    print()
    print("The orthographic model's own limit: plane, 3 cameras, focal length 1.6 px/mm x distance, mm")
    print(f"{'distance mm':>11} {'noise px':>8} {'positioned':>10} {'mean':>7} {'std':>7} {'max':>7}")
    for distance in (1000.0, 1500.0, 2500.0, 4000.0):
        for noise in (0.0, 0.3):
            n, total, e = run_cell(solver, "plane", 3, noise, distance_mm=distance)
            stats = (f"{e.mean():7.3f} {e.std():7.3f} {e.max():7.3f}" if n else f"{'—':>7} {'—':>7} {'—':>7}")
            print(f"{distance:>11.0f} {noise:>8.1f} {f'{n}/{total}':>10} {stats}", flush=True)
    print()
    print("Link droop (J2/J3 sag, a load change; base error 2 mm / 0.2 deg as above): plane, 3 cameras, 0.3 px, "
          "mean mm")
    print(f"{'droop deg':>9} {'positioned':>10} {'CSM':>7} {'nominal model alone':>20}")
    for droop in (0.0, 0.3, 0.6):
        n, total, e, nom = run_cell(solver, "plane", 3, 0.3, droop_deg=droop, with_nominal=True)
        print(f"{droop:>9.1f} {f'{n}/{total}':>10} {e.mean():7.3f} {nom.mean():20.3f}", flush=True)


if __name__ == "__main__":
    main()
