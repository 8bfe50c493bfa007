"""``olp batch`` over many small jobs: one local worker against two, and a Dask LocalCluster
of two worker processes (not a test).

Writes N stiffened panels (``olp_tribon.synth``; 1 longitudinal, 1 web, 12 welds, sizes
varied so no two jobs are alike) with one job each (one gantry robot: read, classify, GA
sequence, plan, kinematic check, DSME programs), runs the batch three times and prints wall
time, speed-up against one worker and the mean of the jobs' own wall times. The programs of the
three runs are compared byte for byte.

Usage: python bench/batch.py [--jobs 20] [--verify] [--no-dask]
       (--verify plans with the plan stage's verify on: check-clean programs, each job slower)
Run it under the heavy lock: flock /work/heavy.lock nice -n 5 python bench/batch.py
"""

from __future__ import annotations

import argparse
import hashlib
import statistics
import tempfile
import time
from pathlib import Path

JOB = """\
name: {name}
seed: 7
cell:
  placement: {{x_mm: 500.0, y_mm: -600.0, z_mm: 0.0, rz_deg: 0.0}}
  gantry:
    span_x_mm: [0.0, 3500.0]
    span_y_mm: [-2500.0, 2500.0]
    span_z_mm: [1500.0, 3500.0]
    rotation_deg: [-180.0, 180.0]
  robots:
    - {{name: R1, model: dsme_gantry_robot, gantry: true}}
stages:
  - stage: read
    use: tribon
    input: {name}.wld
    options: {{geometry: {name}.wrl, strict_lengths: true}}
  - stage: classify
    use: simple-geometry
  - stage: sequence
    use: ga
  - stage: plan
    use: standard
    options: {{clearance_mm: 450.0, touch_inset_mm: 20.0, verify: {verify}}}
  - stage: check
    use: kinematic
  - stage: write
    use: dsme
"""


def write_jobs(folder: Path, n: int, verify: bool) -> list[Path]:
    from olp_tribon.synth import PanelSpec, write_panel

    jobs = []
    for k in range(n):
        name = f"SP{k + 1:02d}"
        write_panel(PanelSpec(name=name, length_mm=1600.0 + 50.0 * k, width_mm=1000.0 + 20.0 * k, longitudinals=1,
                              webs=1), folder)
        path = folder / f"{name}.yaml"
        path.write_text(JOB.format(name=name, verify=str(verify).lower()), encoding="utf-8")
        jobs.append(path)
    return jobs


def programs_digest(out: Path) -> str:
    """One hash over every job's programs (the files its summary.json lists under ``programs``)."""
    import json

    h = hashlib.sha256()
    for summary in sorted(out.glob("*/summary.json")):
        for rel in json.loads(summary.read_text(encoding="utf-8"))["programs"]:
            h.update(f"{summary.parent.name}/{rel}".encode() + b"\0" + (summary.parent / rel).read_bytes())
    return h.hexdigest()[:16]


def run(label: str, jobs: list[Path], out: Path, **kw) -> dict:
    from olp_core.batch import plan_batch, run_batch

    planned = plan_batch(jobs, out)
    t0 = time.perf_counter()
    outcomes = run_batch(planned, **kw)
    wall = time.perf_counter() - t0
    return {"label": label, "wall": wall, "mean": statistics.mean(o.wall_s for o in outcomes),
            "status": {s: sum(o.status == s for o in outcomes) for s in ("ok", "issues", "failed")},
            "digest": programs_digest(out)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=20)
    ap.add_argument("--verify", action="store_true")
    ap.add_argument("--no-dask", action="store_true")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        jobs = write_jobs(tmp / "jobs", args.jobs, args.verify)
        rows = [run("local pool", jobs, tmp / "w1", workers=1), run("local pool", jobs, tmp / "w2", workers=2)]
        rows[0]["workers"], rows[1]["workers"] = 1, 2
        if not args.no_dask:
            from distributed import LocalCluster

            with LocalCluster(n_workers=2, processes=True, threads_per_worker=1, host="127.0.0.1",
                              dashboard_address=None) as cluster:
                rows.append(run("Dask LocalCluster", jobs, tmp / "dask", scheduler=cluster.scheduler_address))
                rows[-1]["workers"] = 2
    base = rows[0]["wall"]
    print(f"olp batch: {args.jobs} stiffened-panel jobs (12 welds each, verify {str(args.verify).lower()})")
    print(f"{'runner':<18} {'workers':>7} {'ok/issues/failed':>17} {'wall s':>8} {'speed-up':>8} "
          f"{'job mean s':>10}  programs")
    for r in rows:
        st = r["status"]
        print(f"{r['label']:<18} {r['workers']:>7} {st['ok']:>7}/{st['issues']}/{st['failed']:<7} {r['wall']:>8.1f} "
              f"{base / r['wall']:>8.2f} {r['mean']:>10.2f}  {r['digest']}")
    same = len({r["digest"] for r in rows}) == 1
    print(f"programs byte-identical across the runs: {'yes' if same else 'NO'}")


if __name__ == "__main__":
    main()
