"""``olp batch``: many jobs in worker processes, failures listed with their reasons, the
others unaffected; the same on a Dask LocalCluster; programs as ``olp run`` writes them."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from olp_core.batch import FAILED, ISSUES, OK, JobOutcome, batch_exit_code
from olp_core.cli import build_app
from olp_core.testing import TOY_JOB, faulty_toy_plugins, write_toy_job

runner = CliRunner()
REPO = Path(__file__).resolve().parents[1]


def toy(folder: Path, name: str, *, cad: str | None = None, fault: str | None = None) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    job = TOY_JOB.replace("name: toyjob", f"name: {name}")
    if fault:
        job = job.replace("  - stage: classify\n    use: toy\n",
                          f"  - stage: classify\n    use: toy-fault\n    options: {{fault: {fault}}}\n")
    return write_toy_job(folder, job, **({"cad": cad} if cad else {}))


def batch(*args: str, plugins=faulty_toy_plugins):
    res = runner.invoke(build_app(plugins), ["batch", *args, "--json"])
    return res, (json.loads(res.stdout) if res.stdout.strip().startswith("{") else None)


def by_name(data: dict) -> dict[str, dict]:
    return {j["name"]: j for j in data["jobs"]}


def test_bad_input_fails_its_job_only_with_the_line_olp_run_prints(tmp_path):
    jobs = [toy(tmp_path / "a", "ja"), toy(tmp_path / "b", "jb", cad="TOY\nnot numbers\n"), toy(tmp_path / "c", "jc")]
    res, data = batch(*map(str, jobs), "--out", str(tmp_path / "out"), "--workers", "2")
    assert res.exit_code == 2 and data["exit_code"] == 2, res.output
    jobs_out = by_name(data)
    assert [j["name"] for j in data["jobs"]] == ["ja", "jb", "jc"]
    for name in ("ja", "jc"):
        assert jobs_out[name]["status"] == OK and jobs_out[name]["exit_code"] == 0
        assert (jobs_out[name]["seams_achieved"], jobs_out[name]["seams_total"]) == (2, 2)
        assert jobs_out[name]["robot_welded_pct"] == 100.0 and jobs_out[name]["wall_s"] > 0
        assert (tmp_path / "out" / name / "programs" / "block_R1.txt").is_file()
    bad = jobs_out["jb"]
    assert bad["status"] == FAILED and bad["exit_code"] == 2
    run = runner.invoke(build_app(faulty_toy_plugins), ["run", str(jobs[1]), "--out", str(tmp_path / "o")])
    assert run.exit_code == 2 and bad["reason"] == run.stderr.strip()
    assert "block.toy:2:1:" in bad["reason"]
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["ja", "jc"]


def test_a_plugin_that_raises_fails_its_job_only(tmp_path):
    jobs = [toy(tmp_path / "a", "ja"), toy(tmp_path / "b", "jb", fault="raise"), toy(tmp_path / "c", "jc")]
    res, data = batch(*map(str, jobs), "--out", str(tmp_path / "out"), "--workers", "2")
    assert res.exit_code == 1, res.output
    out = by_name(data)
    assert out["jb"]["status"] == FAILED and out["jb"]["exit_code"] == 1
    run = runner.invoke(build_app(faulty_toy_plugins), ["run", str(jobs[1]), "--out", str(tmp_path / "o")])
    assert run.exit_code == 1 and out["jb"]["reason"] == run.stderr.strip()
    assert out["jb"]["reason"] == ("error: stage 'classify' (toy-fault, plugin 'toy-fault'): "
                                   "toy-fault: failing on purpose")
    assert out["ja"]["status"] == out["jc"]["status"] == OK
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["ja", "jc"]


def test_a_killed_worker_fails_its_job_and_the_batch_goes_on(tmp_path):
    jobs = [toy(tmp_path / "a", "ja"), toy(tmp_path / "k", "jk", fault="exit"),
            toy(tmp_path / "c", "jc"), toy(tmp_path / "d", "jd")]
    res, data = batch(*map(str, jobs), "--out", str(tmp_path / "out"), "--workers", "1")
    assert res.exit_code == 1, res.output
    out = by_name(data)
    assert out["jk"]["status"] == FAILED and out["jk"]["exit_code"] == 1
    assert "the worker process died while running the job (exit code 13)" in out["jk"]["reason"]
    # one worker: the jobs after the killed one ran on its replacement
    assert [out[n]["status"] for n in ("ja", "jc", "jd")] == [OK, OK, OK]
    # neither the killed job's folder nor its unfinished temporary folder is left
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["ja", "jc", "jd"]


def test_a_folder_is_its_yaml_files_sorted_and_the_table_lists_every_job(tmp_path):
    toy(tmp_path, "zeta")
    (tmp_path / "job.yaml").rename(tmp_path / "b.yaml")
    (tmp_path / "a.yaml").write_text(TOY_JOB.replace("name: toyjob", "name: alpha"))
    (tmp_path / "c.yaml").write_text("name: [unclosed\n")
    res = runner.invoke(build_app(faulty_toy_plugins), ["batch", str(tmp_path), "--out", str(tmp_path / "out")])
    assert res.exit_code == 2, res.output
    rows = [ln for ln in res.stdout.splitlines() if ln.startswith("│ ") and not ln.startswith("│    ")]
    assert [r.split("│")[1].strip() for r in rows] == ["alpha", "zeta", "c"]
    assert "3 job(s): 2 ok, 0 with issues, 1 failed" in res.stdout
    assert res.stderr.count("olp batch: [") == 3  # quiet lines, not a terminal


def test_two_jobs_with_one_name_are_refused_before_anything_runs(tmp_path):
    a, b = toy(tmp_path / "a", "same"), toy(tmp_path / "b", "same")
    res = runner.invoke(build_app(faulty_toy_plugins), ["batch", str(a), str(b), "--out", str(tmp_path / "out")])
    assert res.exit_code == 2
    assert "two jobs are named 'same'" in res.stderr and len(res.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_exit_code_precedence():
    def o(status, code):
        return JobOutcome("j", "f", "o", status, code)

    assert batch_exit_code([o(OK, 0), o(OK, 0)]) == 0
    assert batch_exit_code([o(OK, 0), o(ISSUES, 3)]) == 3
    assert batch_exit_code([o(ISSUES, 0)]) == 0  # issues allowed by the job
    assert batch_exit_code([o(ISSUES, 3), o(FAILED, 2)]) == 2
    assert batch_exit_code([o(FAILED, 2), o(FAILED, 1), o(ISSUES, 3)]) == 1


def files_of(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def test_programs_are_byte_identical_to_olp_run(tmp_path):
    """Two toy jobs through `olp batch` and `olp run`."""
    jobs = [toy(tmp_path / "t", "tj"), toy(tmp_path / "u", "tu", cad="TOY\n0,0,0 0,800,0\n5,5,0 900,5,0\n")]
    res, data = batch(*map(str, jobs), "--out", str(tmp_path / "b"), "--workers", "2")
    assert res.exit_code == 0, res.output
    app = build_app(faulty_toy_plugins)
    for job, name in ((jobs[0], "tj"), (jobs[1], "tu")):
        run = runner.invoke(app, ["run", str(job), "--out", str(tmp_path / "r" / name)])
        assert run.exit_code == by_name(data)[name]["exit_code"], run.output
        ran, batched = files_of(tmp_path / "r" / name / "programs"), files_of(tmp_path / "b" / name / "programs")
        assert ran and ran == batched


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    import dask

    # a task whose worker died is not retried on another worker (it would kill that one too)
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, host="127.0.0.1",
                                      dashboard_address=None) as c:
            yield c.scheduler_address


def test_dask_local_cluster_gives_the_local_pools_summary(tmp_path, cluster):
    jobs = [toy(tmp_path / "a", "ja"), toy(tmp_path / "b", "jb", cad="TOY\nnot numbers\n"),
            toy(tmp_path / "c", "jc", fault="raise"), toy(tmp_path / "d", "jd")]
    args = [str(j) for j in jobs]
    res_pool, pool = batch(*args, "--out", str(tmp_path / "pool"), "--workers", "2")
    res_dask, on_dask = batch(*args, "--out", str(tmp_path / "dask"), "--scheduler", cluster)
    assert res_pool.exit_code == res_dask.exit_code == 1, res_dask.output
    keys = ("name", "status", "exit_code", "seams_achieved", "seams_total", "robot_welded_pct")
    assert [[j[k] for k in keys] for j in pool["jobs"]] == [[j[k] for k in keys] for j in on_dask["jobs"]]
    strip = lambda j: j["reason"].replace(str(tmp_path / "pool"), "OUT").replace(str(tmp_path / "dask"), "OUT")  # noqa
    assert [strip(j) for j in pool["jobs"]] == [strip(j) for j in on_dask["jobs"]]
    assert files_of(tmp_path / "pool" / "ja" / "programs") == files_of(tmp_path / "dask" / "ja" / "programs")
    assert sorted(p.name for p in (tmp_path / "dask").iterdir()) == ["ja", "jd"]


def test_dask_a_killed_worker_fails_its_job_only(tmp_path, cluster):
    jobs = [toy(tmp_path / "a", "ja"), toy(tmp_path / "k", "jk", fault="exit"), toy(tmp_path / "c", "jc")]
    res, data = batch(*map(str, jobs), "--out", str(tmp_path / "out"), "--scheduler", cluster)
    assert res.exit_code == 1, res.output
    out = by_name(data)
    assert out["jk"]["status"] == FAILED and "the worker process died" in out["jk"]["reason"]
    assert out["ja"]["status"] == out["jc"]["status"] == OK


def test_an_unreachable_scheduler_is_one_line_exit_2(tmp_path, monkeypatch):
    pytest.importorskip("distributed")
    import olp_core.batch_dask

    monkeypatch.setattr(olp_core.batch_dask, "CONNECT_TIMEOUT_S", 2.0)
    res = runner.invoke(build_app(faulty_toy_plugins),
                        ["batch", str(toy(tmp_path, "ja")), "--scheduler", "tcp://127.0.0.1:9", "--out",
                         str(tmp_path / "out")])
    assert res.exit_code == 2 and "--scheduler tcp://127.0.0.1:9: cannot connect" in res.stderr


CTRL_C_MAIN = """\
import sys
from olp_core.cli import build_app
from olp_core.testing import faulty_toy_plugins
if __name__ == "__main__":
    build_app(faulty_toy_plugins)(args=sys.argv[1:], prog_name="olp")
"""


def _children(pid: int) -> set[int]:
    out: set[int] = set()
    for task in Path(f"/proc/{pid}/task").iterdir():
        text = (task / "children").read_text().split()
        out |= {int(p) for p in text}
    return out


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="reads /proc")
def test_ctrl_c_stops_the_workers_and_leaves_no_output(tmp_path):
    import signal
    import subprocess
    import sys
    import time

    jobs = [toy(tmp_path / "a", "ja", fault="sleep"), toy(tmp_path / "b", "jb", fault="sleep"),
            toy(tmp_path / "c", "jc")]
    main = tmp_path / "olp_main.py"
    main.write_text(CTRL_C_MAIN)
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, str(main), "batch", *map(str, jobs), "--out", str(out),
                             "--workers", "2"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len([p for p in (out.iterdir() if out.exists() else [])
                                                if p.name.startswith((".ja.tmp", ".jb.tmp"))]) < 2:
        time.sleep(0.2)
    assert proc.poll() is None, proc.communicate()
    workers = _children(proc.pid)
    assert len(workers) >= 2
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert "olp batch: interrupted" in stderr and "Traceback" not in stderr
    assert list(out.iterdir()) == []  # no job finished, no unfinished folder left
    def alive(pid: int) -> str | None:
        try:
            return Path(f"/proc/{pid}/cmdline").read_text().replace("\0", " ")
        except OSError:
            return None

    # every child is gone (multiprocessing's resource tracker ends once its pipe closes)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(alive(p) for p in workers):
        time.sleep(0.1)
    assert {p: alive(p) for p in workers if alive(p)} == {}


PANEL_JOB = """\
name: {name}
seed: 7
cell:
  placement: {{x_mm: 500.0, y_mm: -600.0, z_mm: 0.0, rz_deg: 0.0}}
  gantry: {{span_x_mm: [0.0, 3500.0], span_y_mm: [-2500.0, 2500.0], span_z_mm: [1500.0, 3500.0],
           rotation_deg: [-180.0, 180.0]}}
  robots:
    - {{name: R1, model: dsme_gantry_robot, gantry: true}}
stages:
  - {{stage: read, use: tribon, input: {name}.wld, options: {{geometry: {name}.wrl, strict_lengths: true}}}}
  - {{stage: classify, use: simple-geometry}}
  - {{stage: sequence, use: ga}}
  - {{stage: plan, use: standard, options: {{clearance_mm: 450.0, touch_inset_mm: 20.0, verify: {verify}}}}}
  - {{stage: check, use: kinematic}}
  - {{stage: write, use: dsme}}
"""


@pytest.mark.slow
def test_generated_panels_through_batch_and_run_write_the_same_programs(tmp_path):
    """Two small generated panels (installed plugins: tribon, GA, DSME), one planned with
    verify on (check-clean), one without (the check finds the collisions the plan left)."""
    from olp_tribon.synth import PanelSpec, write_panel

    jobs = []
    for name, length, verify in (("SPA", 2000.0, "true"), ("SPB", 2200.0, "false")):
        write_panel(PanelSpec(name=name, length_mm=length, width_mm=1200.0, longitudinals=1, webs=1), tmp_path)
        jobs.append(tmp_path / f"{name}.yaml")
        jobs[-1].write_text(PANEL_JOB.format(name=name, verify=verify))
    res, data = batch(*map(str, jobs), "--out", str(tmp_path / "b"), "--workers", "2", plugins=None)
    out = by_name(data)
    assert out["SPA"]["status"] == OK and (out["SPA"]["seams_achieved"], out["SPA"]["seams_total"]) == (12, 12)
    assert out["SPA"]["robot_welded_pct"] == 100.0
    assert out["SPB"]["status"] == ISSUES and out["SPB"]["exit_code"] == 3
    assert out["SPB"]["reason"].startswith("check (kinematic): ") and "collision(s)" in out["SPB"]["reason"]
    assert res.exit_code == 3
    app = build_app()
    for job in jobs:
        name = job.stem
        run = runner.invoke(app, ["run", str(job), "--out", str(tmp_path / "r" / name)])
        assert run.exit_code == out[name]["exit_code"], run.output
        listed = json.loads((tmp_path / "r" / name / "summary.json").read_text())["programs"]
        assert len(listed) == 4  # the DSME writer's .pgm, .rpy, .rule, .job of R1
        for rel in listed:
            assert (tmp_path / "r" / name / rel).read_bytes() == (tmp_path / "b" / name / rel).read_bytes(), rel
