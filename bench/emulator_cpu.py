"""CPU seconds of the DSME controller emulator per robot, without the server (not a test).

Runs each robot's job program from an ``olp run`` output folder (``dsme/*.job``, the block
from ``artifacts/read.json``, the job's cell and the link stage's deviation and collision
options) on :class:`~olp_dsme_controller.controller.RobotController` in this process, one
robot after the other, and prints per robot: samples, cycle time, lines executed,
collisions reported, CPU seconds (``time.process_time``: not inflated by other load on a
shared machine), wall seconds, and the real-time factors cycle time / CPU and / wall.

Usage: ``python bench/emulator_cpu.py OUT_DIR [JOB]`` (default job ``jobs/fr65.yaml``).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    from olp_core.domain import Block
    from olp_core.jobs import load_job
    from olp_dsme_controller.commands import programs_in_folder
    from olp_dsme_controller.controller import RobotController
    from olp_dsme_controller.robot_models import dsme_robot_model
    from olp_dsme_controller.runtime import ProgramRuntimeError
    from olp_dsme_controller.touch import Deviation, block_json, block_world_from_json

    out = Path(sys.argv[1])
    job = load_job(ROOT / (sys.argv[2] if len(sys.argv) > 2 else "jobs/fr65.yaml")).job
    link = next(s for s in job.stages if s.stage == "link")
    opts = link.options or {}
    dev = Deviation(*opts["deviation"]) if opts.get("deviation") else None
    block = Block.model_validate_json((out / "artifacts" / "read.json").read_text())
    world = block_world_from_json(block_json(block, job.cell.placement, dev))
    rows = []
    for robot, name, parts in programs_in_folder(out / "dsme", None):
        mount = job.cell.robot(robot)
        c = RobotController(robot, dsme_robot_model(mount.model), mount, job.cell.gantry,
                            collision=opts.get("collision", "report"), clearance_mm=opts.get("clearance_mm"))
        program = c.program_from_parts(name, parts)
        t0, c0 = time.perf_counter(), time.process_time()
        ex = c.execute(program, world=world)
        n, state = 0, "done"
        try:
            for _ in ex:
                n += 1
        except ProgramRuntimeError as exc:
            state = f"error ({exc.code})"
        cpu, wall = time.process_time() - c0, time.perf_counter() - t0
        cycle = max(0, n - 1) * c.dt_s
        rows.append((robot, f"{n:,}", f"{cycle:,.1f}", str(ex.lines_executed), str(len(ex.collisions)), state,
                     f"{cpu:.1f}", f"{wall:.1f}", f"{cycle / cpu:,.0f}x", f"{cycle / wall:,.0f}x"))
    head = ("robot", "samples", "cycle s", "lines", "collision lines", "state", "CPU s", "wall s", "RT/CPU",
            "RT/wall")
    widths = [max(len(r[i]) for r in (head, *rows)) for i in range(len(head))]
    for r in (head, tuple("-" * w for w in widths), *rows):
        print("  ".join(x.rjust(w) if i else x.ljust(w) for i, (x, w) in enumerate(zip(r, widths))))


if __name__ == "__main__":
    main()
