"""Bench of the DSME controller emulator: emulation speed and frame throughput.

1. Emulation speed as a multiple of real time: every robot's fr65 job program (from an
   ``olp run`` output folder, default ``out/fr65``; written there by the ``write``
   stage) is sent to an emulator over loopback and run unpaced, first one robot alone,
   then all robots at once. Speed = robot time (cycle time) / wall time.
2. Frames per second the server sustains: ``ping`` round trips on one connection, and a
   ``state`` stream (unpaced run, one frame per 16 ms sample) drained by a subscriber.

Run: ``.venv/bin/python bench/controller.py [OUT_DIR]``. Prints a table.
"""

from __future__ import annotations

import sys
import threading
import time
from pathlib import Path


def programs_of(out_dir: Path) -> list[tuple[str, str, dict[str, bytes]]]:
    from olp_dsme_controller.commands import programs_in_folder

    return programs_in_folder(out_dir / "dsme", None)


def main() -> None:
    from olp_core.domain import Block
    from olp_core.jobs import load_job
    from olp_dsme_controller.client import DsmeClient
    from olp_dsme_controller.server import BackgroundEmulator
    from olp_dsme_controller.touch import block_json

    out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/fr65")
    job = load_job(Path(__file__).resolve().parents[1] / "jobs" / "fr65.yaml").job
    progs = programs_of(out)
    block = Block.model_validate_json((out / "artifacts" / "read.json").read_text())
    rows = []
    from olp_dsme_controller.interpreter import RobotController

    def controller(mount, gantry):  # as the link stage's embedded emulator: collisions reported
        return RobotController.for_mount(mount, gantry, collision="report")

    with BackgroundEmulator(list(job.cell.robots), gantry=job.cell.gantry, speed=0,
                            controller_factory=controller) as emu:
        with DsmeClient(emu.host, emu.port, timeout_s=30) as c:
            c.load_block(block.name, block_json(block, job.cell.placement))
            # 1a: one robot alone
            robot, name, parts = progs[0]
            c.load_program(robot, name, parts)
            t0 = time.perf_counter()
            c.start(robot, speed=0)
            st = c.wait_done(robot, timeout_s=3600, poll_s=0.2)
            wall = time.perf_counter() - t0
            rows.append((f"fr65 {robot} alone ({st['lines_executed']} lines, {st['state']})",
                         f"{st['cycle_time_s']:.1f} s robot time", f"{wall:.1f} s wall",
                         f"{st['cycle_time_s'] / wall:.1f}x real time"))
            # 1b: all robots at once
            for robot, name, parts in progs:
                c.load_program(robot, name, parts)
            t0 = time.perf_counter()
            for robot, _, _ in progs:
                c.start(robot, speed=0)
            sts = [c.wait_done(r, timeout_s=3600, poll_s=0.2) for r, _, _ in progs]
            wall = time.perf_counter() - t0
            total = sum(s["cycle_time_s"] for s in sts)
            longest = max(s["cycle_time_s"] for s in sts)
            rows.append((f"fr65 {len(progs)} robots at once", f"{total:.1f} s robot time (longest {longest:.1f})",
                         f"{wall:.1f} s wall", f"{total / wall:.1f}x real time (aggregate), "
                         f"{longest / wall:.1f}x (cell)"))
            # 2a: request/reply frames
            n = 3000
            t0 = time.perf_counter()
            for _ in range(n):
                c.ping()
            wall = time.perf_counter() - t0
            rows.append(("ping round trips", f"{n} requests", f"{wall:.2f} s", f"{2 * n / wall:.0f} frames/s"))
        # 2b: streaming state frames to a subscriber
        robot, name, parts = progs[0]
        with DsmeClient(emu.host, emu.port, timeout_s=30) as sub, DsmeClient(emu.host, emu.port) as ctl:
            sub.subscribe(robot)
            ctl.load_program(robot, name, parts)
            got = {"state": 0, "dropped": 0}
            done = threading.Event()

            def drain() -> None:
                while not done.is_set():
                    m = sub.receive(timeout_s=60)
                    if m["type"] == "state":
                        got["state"] += 1
                        got["dropped"] = m["dropped"]
                    elif m["type"] == "done":
                        got["dropped"] = m["dropped"]
                        done.set()

            th = threading.Thread(target=drain)
            th.start()
            t0 = time.perf_counter()
            ctl.start(robot, speed=0)
            th.join(3600)
            wall = time.perf_counter() - t0
            rows.append((f"state stream, {robot} unpaced", f"{got['state']} frames ({got['dropped']} skipped)",
                         f"{wall:.1f} s", f"{got['state'] / wall:.0f} frames/s"))
    width = [max(len(r[i]) for r in rows) for i in range(4)]
    print(" | ".join(h.ljust(w) for h, w in zip(("what", "amount", "wall", "rate"), width)))
    print("-+-".join("-" * w for w in width))
    for r in rows:
        print(" | ".join(c.ljust(w) for c, w in zip(r, width)))


if __name__ == "__main__":
    main()
