"""Seconds per one-seam re-check (olp_core/recheck.py) on finished runs (not a test).

For each output folder given (an ``olp run`` of any job), loads the run once
(:func:`olp_core.recheck.load_run`), then re-checks seams of its sequence: each as planned,
and each with its first weld point pushed ``--push-mm`` down (into the plate below a fillet),
printing per seam the robot, the verdict, the ways simulated and the seconds, and per run the
load time and the median and largest seconds per re-check. The first re-check of a run also
builds the collision world (reported apart).

Usage: python bench/recheck.py OUTDIR [OUTDIR ...] [--seams N] [--push-mm MM]
       (N seams per run, spread over its robots' sequences; default 6; push default 6 mm)
       e.g. olp run jobs/spot21.yaml --out out/spot21; python bench/recheck.py out/spot21 out/fr65
"""

from __future__ import annotations

import statistics
import sys
import time


def _seams(run, n: int) -> list[str]:
    """``n`` seams of the run's sequence, taken in turn from each robot's visits."""
    per = [[v.seam for v in rs.visits] for rs in run.sequence.robots]
    out: list[str] = []
    k = 0
    while len(out) < n and any(k < len(p) for p in per):
        out += [p[k] for p in per if k < len(p)]
        k += 1
    return out[:n]


def bench(out_dir: str, n: int, push_mm: float) -> list[list[str]]:
    from olp_core.recheck import load_run, recheck_seam

    t0 = time.perf_counter()
    run = load_run(out_dir)
    load_s = time.perf_counter() - t0
    rows: list[list[str]] = []
    times: list[float] = []
    first = True
    for sid in _seams(run, n):
        seam = run.seams.by_id()[sid]
        edits = [None]
        if seam.points[0].joints_deg is None:
            edits.append({"point": 0, "dz_mm": -push_mm})
        for e in edits:
            r = recheck_seam(out_dir, sid, e, run=run)
            label = "as planned" if e is None else f"start {-push_mm:+g} mm z"
            why = "" if r.ok else (r.reason or "")[:60]
            rows.append([sid, r.robot, label, "ok" if r.ok else "NOT ok", str(r.ways_tried), str(len(r.collisions)),
                         f"{r.seconds:.2f}" + (" (first: world built)" if first else ""), why])
            if not first:
                times.append(r.seconds)
            first = False
    rows.append(["", "", f"load {load_s:.2f} s", "", "", "",
                 f"median {statistics.median(times):.2f}, max {max(times):.2f}" if times else "", ""])
    return rows


def main(argv: list[str]) -> None:
    args = list(argv)
    n, push = 6, 6.0
    if "--seams" in args:
        i = args.index("--seams")
        n = int(args[i + 1])
        del args[i:i + 2]
    if "--push-mm" in args:
        i = args.index("--push-mm")
        push = float(args[i + 1])
        del args[i:i + 2]
    if not args:
        print(__doc__)
        raise SystemExit(2)
    head = ["seam", "robot", "edit", "verdict", "ways", "contacts", "seconds", "reason"]
    for out_dir in args:
        rows = bench(out_dir, n, push)
        print(f"\n## {out_dir}\n")
        print("| " + " | ".join(head) + " |")
        print("|" + "---|" * len(head))
        for r in rows:
            print("| " + " | ".join(r) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
