"""Kinematics benchmark: IK solutions/s, FK/s, and fr65's teaching points.

Run: ``.venv/bin/python bench/kinematics.py`` (plain script, prints a table).

- ``FK``: Pinocchio TCP pose of the M-6iB, one call at a time.
- ``IK all branches``: eaik + limits + turn variants for a batch of random reachable
  M-6iB poses (every solution within limits).
- ``fr65 IK``: every teaching point (approach, weld points, retreat) of fr65's seams
  (read + classified from ``data/fr65``), for the cell's gantry robots: gantry station,
  all arm branches, limits — one batch per robot.
- ``fr65 IK chain``: the same points solved one after the other, nearest branch and
  singularity check per point (what the checker does).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _best(fn, repeat=5) -> float:
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def fr65_points():
    """fr65's cell, and per robot the teaching-point poses (K, 4, 4) in {W}, mm."""
    from olp_core.context import StageContext
    from olp_core.jobs import load_job
    from olp_core.geometry.rotations import pose_from_xyzwpr
    from olp_core.plugins import load_plugins
    from olp_core.sequencing.zones import seams_by_robot

    job = load_job(ROOT / "jobs" / "fr65.yaml").job
    plugins = load_plugins()
    read = next(s for s in job.stages if s.stage == "read")
    reader = plugins.registry.get("cad_reader", read.use).impl
    ctx = StageContext(cell=job.cell, out_dir=Path("/tmp"), job_dir=ROOT / "jobs", plugins=plugins)
    block = reader(reader.Options(**read.options)).read(ctx.resolve(read.input), ctx)
    clf = plugins.registry.get("geometry_classifier", "simple-geometry").impl
    from olp_core.stages import ClassifyInputs

    seams = clf().run(ClassifyInputs(block), ctx)
    per = {}
    for robot, ss in seams_by_robot(seams.seams, job.cell).items():
        tps = [tp for s in ss for tp in (s.approach, *s.points, s.retreat)]
        per[robot] = pose_from_xyzwpr(np.array([[*tp.position, *tp.rpy_deg] for tp in tps]))
    return job.cell, plugins, per


def main() -> int:
    from olp_core.kinematics.chain import Kinematics
    from olp_core.kinematics.ik import IkSolver
    from olp_core.kinematics.solver import RobotSolver
    from olp_fanuc.robot_models import MODELS

    rows = []
    kin = Kinematics(MODELS["fanuc_m6ib"]())
    ik = IkSolver(kin)
    rng = np.random.default_rng(0)
    q = rng.uniform(kin.lower, kin.upper, size=(2000, 6))
    t = _best(lambda: [kin.fk(x) for x in q[:500]], 3)
    rows.append(("M-6iB FK (Pinocchio)", 500, t, f"{500 / t:,.0f} FK/s"))
    poses = kin.fk_tcp_many(q)
    n_sol = int((ik.candidates_batch(poses)[1] == 0).sum())
    t = _best(lambda: ik.candidates_batch(poses), 3)
    rows.append(("M-6iB IK all branches (eaik)", 2000, t, f"{2000 / t:,.0f} poses/s, {n_sol / t:,.0f} solutions/s"))
    t = _best(lambda: ik.analytic.solver.IK_batched(list(ik.analytic.flange_targets(poses)), 1), 3)
    rows.append(("  eaik alone", 2000, t, f"{2000 / t:,.0f} poses/s"))

    cell, plugins, per = fr65_points()
    solvers = {r.name: RobotSolver(plugins.registry.get("robot_model", r.model).impl(), r, cell)
               for r in cell.robots}
    total = sum(len(p) for p in per.values())

    def all_ik():
        for name, p in per.items():
            s = solvers[name]
            s.ik.candidates_batch(s.base_world @ p, s.gantry_values(p, 0.0))

    t = _best(all_ik)
    rows.append((f"fr65 IK, all branches ({len(per)} robots)", total, t, f"{t * 1000:.1f} ms (target < 50 ms)"))

    def chain():
        for name, p in per.items():
            s = solvers[name]
            s.solve_chain(p, s.home())

    t = _best(chain, 3)
    rows.append(("fr65 IK chain (nearest + singularity)", total, t, f"{t * 1000:.1f} ms"))
    w = max(len(r[0]) for r in rows)
    print(f"{'benchmark':<{w}}  {'n':>6}  {'time':>10}  result")
    for name, n, tt, res in rows:
        print(f"{name:<{w}}  {n:>6}  {tt * 1000:>8.2f} ms  {res}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
