"""Bench of a run's outputs: the size of every file, the write and read times of the
trajectory and trace files, and the scene stage's seconds — for a run and, optionally, a run
of an earlier olp to compare with.

Run fr65 first (a whole job: through the lock on a shared machine), then the bench::

    flock /work/heavy.lock nice -n 5 .venv/bin/olp run jobs/fr65.yaml --out out/fr65
    .venv/bin/python bench/outputs.py out/fr65 [--before OTHER_RUN]

``--before`` names the output folder of the same job run by an earlier olp (e.g. main's):
its files are listed beside and read with this olp's reader (JSON traces and version-1 NPZ
are still read), written again in their own format. ``--legacy`` writes each trajectory of
the run also as the previous olp did — a trace as ``Trajectory`` JSON (``link/*.trace.json``),
a checker trajectory as the version-1 NPZ (``positions.npy`` float64) — and times and sizes
that beside the columnar file: the formats compared on the same samples.

``--scene-before CODE`` times the scene stage of the run twice under the same load, each in
its own process: with this olp on the run's files, and with the olp checked out at ``CODE``
(e.g. ``git archive main | tar -x -C /tmp/main``) on the same trajectories written in the
previous forms (``--legacy``), with ``--scene-before-options`` (default: fr65's earlier
``{"max_samples": 20000}``). Times are wall seconds of one
``read_trajectory`` / ``write_trajectory`` per file (best of ``--repeat``); the scene stage's
seconds come from each run's ``summary.json``. Prints tables; no test runs this.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

TRAJECTORY_SUFFIXES = (".trajectory.npz", ".trajectory.json", ".trace.npz", ".trace.json")


def files_of(run: Path) -> dict[str, int]:
    """Relative path → size (bytes) of every file of an output folder."""
    return {str(p.relative_to(run)): p.stat().st_size for p in sorted(run.rglob("*")) if p.is_file()}


def _best(fn, repeat: int) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def trajectory_times(path: Path, repeat: int) -> tuple[float, float, int]:
    """(read s, write s, samples) of one trajectory or trace file, written again in its own form."""
    from olp_core.motion.io import read_trajectory, write_trajectory

    read_s, traj = _best(lambda: read_trajectory(path), repeat)
    name = path.name
    suffix = ".trace" if ".trace." in name else ".trajectory"
    fmt = "npz" if name.endswith(".npz") else "json"
    with tempfile.TemporaryDirectory() as tmp:
        write_s, _ = _best(lambda: write_trajectory(traj, Path(tmp) / "x", fmt, suffix=suffix), repeat)
    return read_s, write_s, len(traj.positions)


def legacy_times(path: Path, repeat: int, keep: Path | None = None) -> tuple[str, int, float, float]:
    """(form, bytes, write s, read s) of the trajectory at ``path`` written as the previous
    olp wrote it: a trace as Trajectory JSON, a checker trajectory as the version-1 NPZ
    (copied to ``keep`` when given)."""
    import io
    import zipfile

    import numpy as np

    from olp_core.motion.io import read_trajectory

    traj = read_trajectory(path)
    with tempfile.TemporaryDirectory() as tmp:
        if ".trace." in path.name:
            out = Path(tmp) / "x.trace.json"
            write_s, _ = _best(lambda: out.write_text(traj.to_model().model_dump_json(), encoding="utf-8"), repeat)
            form = "JSON"
        else:
            out = Path(tmp) / "x.trajectory.npz"

            def write_v1() -> None:
                meta = {"robot": traj.robot, "model": traj.model, "dt_s": traj.dt_s,
                        "joint_names": list(traj.joint_names), "segments": [s.model_dump() for s in traj.segments]}
                with zipfile.ZipFile(out, "w") as zf:
                    zf.writestr(zipfile.ZipInfo("meta.json", (1980, 1, 1, 0, 0, 0)), json.dumps(meta, sort_keys=True))
                    for name, arr in (("positions", np.asarray(traj.positions, np.float64)),
                                      ("arc_on", np.asarray(traj.arc_on, bool)),
                                      ("line", np.asarray(traj.line, np.int32))):
                        buf = io.BytesIO()
                        np.lib.format.write_array(buf, np.ascontiguousarray(arr), allow_pickle=False)
                        info = zipfile.ZipInfo(f"{name}.npy", (1980, 1, 1, 0, 0, 0))
                        info.compress_type = zipfile.ZIP_DEFLATED
                        zf.writestr(info, buf.getvalue(), compresslevel=6)

            write_s, _ = _best(write_v1, repeat)
            form = "NPZ v1"
        read_s, _ = _best(lambda: read_trajectory(out), repeat)
        if keep is not None:
            import shutil

            shutil.copy(out, keep)
        return form, out.stat().st_size, write_s, read_s


SCENE_TIMER = """
import json, sys, time
from pathlib import Path
from olp_core.context import StageContext
from olp_core.domain import Block, SeamSet, Sequence
from olp_core.jobs import load_job
from olp_core.plugins import load_plugins
from olp_core.scene.usd import UsdSceneExporter
from olp_core.stages import CheckReport, LinkReport, SceneInputs
run, job, opts = Path(sys.argv[1]), Path(sys.argv[2]), json.loads(sys.argv[3])
a = run / "artifacts"
ctx = StageContext(cell=load_job(job).job.cell, out_dir=run, plugins=load_plugins(), job_name="bench")
inputs = SceneInputs(block=Block.model_validate_json((a / "read.json").read_text()),
                     seams=SeamSet.model_validate_json((a / "classify.json").read_text()),
                     sequence=Sequence.model_validate_json((a / "sequence.json").read_text()), plan=None,
                     check=CheckReport.model_validate_json((a / "check.json").read_text()),
                     link=LinkReport.model_validate_json((a / "link.json").read_text()))
t0 = time.perf_counter()
report = UsdSceneExporter(UsdSceneExporter.Options(**opts)).run(inputs, ctx)
print(json.dumps({"seconds": time.perf_counter() - t0, "usd_bytes": (run / report.files[0]).stat().st_size,
                  "samples": {r: v["samples"] for r, v in report.extra["robots"].items()}}))
"""


def legacy_copy(run: Path, dest: Path) -> None:
    """The inputs of the scene stage of ``run`` as the previous olp wrote them, in ``dest``:
    the artifacts, each trace as Trajectory JSON, each checker trajectory as version-1 NPZ."""
    import shutil

    from olp_core.motion.io import read_trajectory

    (dest / "artifacts").mkdir(parents=True)
    for name in ("read", "classify", "sequence", "check", "link"):
        shutil.copy(run / "artifacts" / f"{name}.json", dest / "artifacts" / f"{name}.json")
    link = json.loads((dest / "artifacts" / "link.json").read_text())
    for r in link["robots"]:
        if r.get("trace_file", "").endswith(".npz"):
            src = run / r["trace_file"]
            r["trace_file"] = r["trace_file"][: -len(".npz")] + ".json"
            (dest / r["trace_file"]).parent.mkdir(parents=True, exist_ok=True)
            (dest / r["trace_file"]).write_text(read_trajectory(src).to_model().model_dump_json(), encoding="utf-8")
    (dest / "artifacts" / "link.json").write_text(json.dumps(link))
    check = json.loads((dest / "artifacts" / "check.json").read_text())
    for rel in check.get("files", []):
        (dest / rel).parent.mkdir(parents=True, exist_ok=True)
        if rel.endswith(".npz"):
            legacy_times(run / rel, 1, keep=dest / rel)
        else:
            shutil.copy(run / rel, dest / rel)


def scene_timing(run: Path, job: Path, code: Path | None, options: dict) -> dict:
    """Run the scene stage of ``run`` in a fresh process with the olp at ``code`` (None: this
    one); its seconds, USD file size and samples kept per robot."""
    import os
    import subprocess
    import sys

    env = dict(os.environ)
    if code is not None:
        paths = [code] + [code / "plugins" / p for p in ("tribon", "dsme_controller", "ga", "fanuc")]
        env["PYTHONPATH"] = os.pathsep.join(str(p) for p in paths)
    res = subprocess.run([sys.executable, "-c", SCENE_TIMER, str(run), str(job.resolve()), json.dumps(options)],
                         env=env, cwd=str(code or Path(__file__).resolve().parents[1]), capture_output=True, text=True)
    if res.returncode != 0:
        raise SystemExit(f"scene stage failed ({code or 'this olp'}): {res.stderr.strip().splitlines()[-1:]}")
    return json.loads(res.stdout.strip().splitlines()[-1])


def scene_seconds(run: Path) -> float | None:
    try:
        summary = json.loads((run / "summary.json").read_text())
    except (OSError, ValueError):
        return None
    return next((s["seconds"] for s in summary.get("stages", []) if s.get("stage") == "scene"), None)


def _mb(n: int | None) -> str:
    return "—" if n is None else f"{n / 1e6:8.2f}"


def _s(x: float | None) -> str:
    return "—" if x is None else f"{x:7.2f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run", type=Path, nargs="?", default=Path("out/fr65"))
    ap.add_argument("--before", type=Path, default=None, help="the same job's output folder from an earlier olp")
    ap.add_argument("--repeat", type=int, default=1, help="time each read/write this many times, keep the best")
    ap.add_argument("--all", action="store_true", help="list every file (default: files of 100 kB or more)")
    ap.add_argument("--legacy", action="store_true", help="also write each trajectory as the previous olp did")
    ap.add_argument("--job", type=Path, default=Path(__file__).resolve().parents[1] / "jobs" / "fr65.yaml")
    ap.add_argument("--scene-before", type=Path, default=None, help="an earlier olp checkout: time its scene stage")
    ap.add_argument("--scene-before-options", default='{"max_samples": 20000}')
    a = ap.parse_args()
    runs = [("after", a.run)] + ([("before", a.before)] if a.before else [])
    sizes = {label: files_of(run) for label, run in runs}

    print(f"Output files (MB): {a.run}" + (f" vs {a.before}" if a.before else ""))
    rows = sorted(set().union(*[set(s) for s in sizes.values()]))
    shown = [r for r in rows if a.all or max(s.get(r, 0) for s in sizes.values()) >= 100_000]
    print(f"{'file':44s} {'after':>8s}" + (f" {'before':>8s}" if a.before else ""))
    for r in shown:
        print(f"{r:44s} {_mb(sizes['after'].get(r))}" + (f" {_mb(sizes['before'].get(r))}" if a.before else ""))
    rest = {label: sum(v for k, v in s.items() if k not in shown) for label, s in sizes.items()}
    print(f"{'(other files)':44s} {_mb(rest['after'])}" + (f" {_mb(rest['before'])}" if a.before else ""))
    print(f"{'total':44s} {_mb(sum(sizes['after'].values()))}"
          + (f" {_mb(sum(sizes['before'].values()))}" if a.before else ""))

    print()
    print("Trajectory and trace files: read_trajectory / write_trajectory (s)")
    print(f"{'run':7s} {'file':30s} {'samples':>8s} {'MB':>8s} {'write s':>8s} {'read s':>8s}")
    for label, run in runs:
        for rel, size in sizes[label].items():
            if rel.endswith(TRAJECTORY_SUFFIXES):
                read_s, write_s, n = trajectory_times(run / rel, a.repeat)
                print(f"{label:7s} {rel:30s} {n:8d} {_mb(size)} {_s(write_s)}  {_s(read_s)}")
                if a.legacy and label == "after":
                    form, nbytes, w, r = legacy_times(run / rel, a.repeat)
                    print(f"{'':7s} {'  the same as ' + form:30s} {n:8d} {_mb(nbytes)} {_s(w)}  {_s(r)}")

    print()
    print("Scene stage (s, from summary.json)")
    for label, run in runs:
        art = run / "artifacts" / "scene.json"
        scene = json.loads(art.read_text()) if art.is_file() else {}
        kept = {r: v.get("samples") for r, v in (scene.get("extra", {}).get("robots") or {}).items()}
        print(f"{label:7s} {_s(scene_seconds(run))}   samples kept per robot: {kept}")
    if a.scene_before:
        scene_opts = next((st.get("options") or {} for st in __import__("yaml").safe_load(a.job.read_text())["stages"]
                           if st["stage"] == "scene"), {})
        with tempfile.TemporaryDirectory() as tmp:
            old, new = Path(tmp) / "before", Path(tmp) / "after"
            legacy_copy(a.run, old)
            import shutil

            shutil.copytree(a.run, new, ignore=shutil.ignore_patterns("scene"))
            rows = [("before", scene_timing(old, a.job, a.scene_before, json.loads(a.scene_before_options))),
                    ("after", scene_timing(new, a.job, None, scene_opts))]
        print()
        print("Scene stage re-run on the run's trajectories, one process each, same machine load")
        print(f"{'code':7s} {'scene s':>8s} {'USD MB':>8s}  samples kept per robot")
        for label, r in rows:
            print(f"{label:7s} {r['seconds']:8.2f} {_mb(r['usd_bytes'])}  {r['samples']}")


if __name__ == "__main__":
    main()
