"""Collision checks per second on fr65's teaching points (not a test).

Loads ``jobs/fr65.yaml`` (block plates from the TRIBON/VRML files, seams from the
simple-geometry classifier, three gantry robots), solves every teaching point of every
seam with the robot of its zone (``olp_core.kinematics.solver.RobotSolver``), then times
``CollisionWorld.issues_at`` (robot–block with the torch-tip allowance at weld points,
self-collision) over those configurations, and a robot–robot check of R1 against R2.

Usage: python bench/collision.py [repeats]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def fr65_context(tmp: Path):
    from olp_core.context import StageContext
    from olp_core.jobs import load_job
    from olp_core.plugins import load_plugins

    job = load_job(ROOT / "jobs" / "fr65.yaml")
    plugins = load_plugins()
    ctx = StageContext(cell=job.job.cell, out_dir=tmp, job_dir=(ROOT / "jobs"), plugins=plugins, job_name="fr65")
    stages = {s.stage: s for s in job.job.stages}
    read = stages["read"]
    reader_cls = plugins.registry.get("cad_reader", read.use).impl
    reader = reader_cls(reader_cls.Options(**(read.options or {})))
    block = reader.read(ctx.resolve(read.input), ctx)
    cls_ = plugins.registry.get("geometry_classifier", stages["classify"].use).impl
    from olp_core.stages import ClassifyInputs

    seams = cls_(cls_.Options()).run(ClassifyInputs(block), ctx)
    return ctx, block, seams


def main() -> None:
    import tempfile

    from olp_core.collision.world import CollisionWorld
    from olp_core.errors import UnreachableError
    from olp_core.geometry.rotations import pose_from_xyzwpr
    from olp_core.kinematics.solver import RobotSolver

    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        ctx, block, seam_set = fr65_context(Path(tmp))
        t1 = time.perf_counter()
        world = CollisionWorld.for_cell(block, ctx.cell, ctx.robot_model)
        t2 = time.perf_counter()
        seams = seam_set.seams
        mounts = {m.name: m for m in ctx.cell.robots}
        solvers = {n: RobotSolver(ctx.robot_model(m.model), m, ctx.cell) for n, m in mounts.items()}
        configs: list[tuple[str, np.ndarray, bool]] = []
        unreachable = 0
        for s in seams:
            x = s.points[0].position[0]
            robot = next((n for n, m in mounts.items() if m.zone and m.zone.contains(x)), next(iter(mounts)))
            sol = solvers[robot]
            for tp in [s.approach, *s.points, s.retreat]:
                pose = pose_from_xyzwpr([*tp.position, *tp.rpy_deg])
                try:
                    q = sol.solve(pose).best
                except UnreachableError:
                    unreachable += 1
                    continue
                configs.append((robot, q, tp.role in ("start", "mid", "end", "via")))
        t3 = time.perf_counter()
        print(f"fr65: {len(seams)} seams, {len(world.plate_names)} plates, {len(configs)} solved teaching points "
              f"({unreachable} unreachable); load {t1 - t0:.2f} s, world {t2 - t1:.2f} s, IK {t3 - t2:.2f} s")
        issues = 0
        best = float("inf")
        for _ in range(repeats):
            t = time.perf_counter()
            issues = sum(len(world.issues_at(r, q, at_seam=at)) for r, q, at in configs)
            best = min(best, time.perf_counter() - t)
        n = len(configs)
        print(f"{'check':<34}{'checks/s':>12}{'us/check':>12}")
        print(f"{'robot-block + self (teach points)':<34}{n / best:>12.0f}{1e6 * best / n:>12.1f}")
        print(f"  {issues} collision issues at the {n} points")
        home = {name: ctx.robot_model(m.model).home_deg for name, m in mounts.items()}
        r1 = [q for r, q, _ in configs if r == "R1"]
        t = time.perf_counter()
        for q in r1:
            world.place("R1", q)
            world.place("R2", home["R2"])
            world.robot_contacts("R1", "R2")
        dt = time.perf_counter() - t
        if r1:
            print(f"{'robot-robot (R1 vs R2)':<34}{len(r1) / dt:>12.0f}{1e6 * dt / len(r1):>12.1f}")
        t = time.perf_counter()
        for r, q, _ in configs[:200]:
            world.clearance(r, q)
        dt = time.perf_counter() - t
        k = min(200, n)
        if k:
            print(f"{'clearance (distance query)':<34}{k / dt:>12.0f}{1e6 * dt / k:>12.1f}")


if __name__ == "__main__":
    main()
