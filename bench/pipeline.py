"""Seconds per stage of whole jobs, and the controller emulator's speed (not a test).

Runs ``olp run JOB --out OUT/<job> --allow-issues`` for each job (a full run each: several
minutes for fr65-sized jobs; on a shared machine run it under the heavy lock), or, with
``--reuse``, reads the ``summary.json`` a previous run left there; then prints

1. the seconds of every stage per job (``summary.json``'s ``stages``) and the wall time of
   the whole ``olp run`` (with the load average before and after: the machine may be shared);
2. per robot of the ``link`` stage: its executed cycle time, the link stage's wall seconds
   (the robots run at once) and the emulator's real-time factor = cycle time / link seconds.

Usage: ``python bench/pipeline.py [--reuse] [--out DIR] [JOB ...]``
(default jobs: ``jobs/fr65.yaml jobs/deck.yaml jobs/fr65_fanuc.yaml``; default DIR ``out/bench``).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_JOBS = ["jobs/fr65.yaml", "jobs/deck.yaml", "jobs/fr65_fanuc.yaml"]


def run_job(job: Path, out: Path) -> tuple[dict, float | None, str]:
    """(summary, wall seconds of ``olp run`` or None when reused, load averages)."""
    before = os.getloadavg()
    t0 = time.perf_counter()
    cli = [sys.executable, "-c", "from olp_core.cli import main; main()"]
    proc = subprocess.run([*cli, "run", str(job), "--out", str(out), "--allow-issues"], cwd=ROOT,
                          capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = os.getloadavg()
    if proc.returncode not in (0, 3):
        raise SystemExit(f"olp run {job} failed (exit {proc.returncode}):\n{proc.stderr[-2000:]}")
    summary = json.loads((out / "summary.json").read_text())
    return summary, wall, f"{before[0]:.1f} -> {after[0]:.1f}"


def table(rows: list[list[str]], head: list[str]) -> str:
    widths = [max(len(str(r[i])) for r in [head, *rows]) for i in range(len(head))]
    fmt = "  ".join(("{:<%d}" if i == 0 else "{:>%d}") % w for i, w in enumerate(widths))
    lines = [fmt.format(*head), "  ".join("-" * w for w in widths)]
    lines += [fmt.format(*map(str, r)) for r in rows]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("jobs", nargs="*", default=DEFAULT_JOBS)
    ap.add_argument("--out", default="out/bench", help="folder of the runs' output folders")
    ap.add_argument("--reuse", action="store_true", help="read OUT/<job>/summary.json instead of running")
    a = ap.parse_args()
    results = []
    for j in a.jobs:
        job = (ROOT / j).resolve() if not Path(j).is_absolute() else Path(j)
        out = (ROOT / a.out / job.stem) if not Path(a.out).is_absolute() else Path(a.out) / job.stem
        if a.reuse:
            results.append((job.stem, json.loads((out / "summary.json").read_text()), None, "-"))
        else:
            print(f"running {job.name} -> {out} ...", file=sys.stderr, flush=True)
            results.append((job.stem, *run_job(job, out)))
    stages: list[str] = []
    for _, s, _, _ in results:
        stages += [x["stage"] for x in s["stages"] if x["stage"] not in stages]
    rows = []
    for name, s, wall, load in results:
        secs = {x["stage"]: x["seconds"] for x in s["stages"]}
        rows.append([name] + [f"{secs[st]:.1f}" if st in secs else "-" for st in stages]
                    + [f"{sum(secs.values()):.1f}", "-" if wall is None else f"{wall:.1f}", load])
    print("Seconds per stage (summary.json), wall seconds of olp run, load average before -> after")
    print(table(rows, ["job"] + stages + ["stages", "olp run", "load"]))
    rows = []
    for name, s, _, _ in results:
        link = {x["stage"]: x["seconds"] for x in s["stages"]}.get("link")
        for r in s.get("robots", []):
            cyc = r.get("executed_cycle_time_s")
            if link is None or not cyc:
                continue
            rows.append([name, r["robot"], f"{cyc:,.1f}", f"{link:.1f}", f"{cyc / link:,.0f}x"])
    if rows:
        print()
        print("Controller emulator (link stage, robots at once): real-time factor = cycle time / link seconds")
        print(table(rows, ["job", "robot", "cycle s", "link s", "real time x"]))


if __name__ == "__main__":
    main()
