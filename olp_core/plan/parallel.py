"""Robots planned side by side: one worker process per robot, at most one per core.

Each robot's program is planned and verified on its own (its own recording, the block and
itself), so the robots are independent. ``run_per_robot`` runs ``plan_one(i, on_seam)`` for
each robot ``i`` in forked worker processes (they inherit the block, seams and collision
world: nothing is pickled but the results) and relays their progress to the stage's
``ctx.progress``. One worker, or a platform without ``fork``, runs them in turn in this
process; the results are the same either way (same inputs, same order).
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any, Callable

if TYPE_CHECKING:
    from olp_core.context import StageContext

_JOB: dict[str, Any] = {}


def _child(i: int) -> Any:
    queue, plan_one, robots = _JOB["queue"], _JOB["plan_one"], _JOB["robots"]
    return plan_one(i, lambda done, total: queue.put((robots[i], done, total)))


def workers_for(requested: int, n_robots: int) -> int:
    """How many worker processes: ``requested`` (0: one per core), at most one per robot."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    return max(1, min(n_robots, requested or cores))


def run_per_robot(plan_one: Callable[[int, Callable[[int, int], None]], Any], robots: list[str], workers: int,
                  ctx: "StageContext") -> list[Any]:
    """``[plan_one(i, on_seam) for i in range(len(robots))]``, in worker processes when
    more than one is allowed (``workers``: 0 = one per core)."""
    import multiprocessing as mp

    n = workers_for(workers, len(robots))
    if n == 1 or "fork" not in mp.get_all_start_methods():
        return [plan_one(i, lambda done, total, r=r: ctx.progress(f"{r}: seams", done, total))
                for i, r in enumerate(robots)]
    from concurrent.futures import ProcessPoolExecutor, wait

    fork = mp.get_context("fork")
    queue = fork.SimpleQueue()
    _JOB.update(queue=queue, plan_one=plan_one, robots=robots)
    try:
        with ProcessPoolExecutor(max_workers=n, mp_context=fork) as pool:
            futures = [pool.submit(_child, i) for i in range(len(robots))]
            pending = set(futures)
            while pending:
                _, pending = wait(pending, timeout=0.2)
                while not queue.empty():
                    robot, done, total = queue.get()
                    ctx.progress(f"{robot}: seams", done, total)
            while not queue.empty():
                robot, done, total = queue.get()
                ctx.progress(f"{robot}: seams", done, total)
            return [f.result() for f in futures]
    finally:
        _JOB.clear()
