"""A real ``olp run`` process stopped by a signal in the middle of a stage (issue 13).

SIGINT, SIGTERM and SIGHUP: the unfinished output is removed, the previous output is left
byte-identical, the exit code is 128 + the signal's number, one line on stderr. SIGKILL cannot
be caught: the next run into the same folder removes what the killed one left.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from olp_core.jobs import load_job
from olp_core.runner import run_job

TESTS = Path(__file__).resolve().parent

SCRIPT = textwrap.dedent("""
    import sys, time
    sys.path.insert(0, {tests!r})
    from conftest import ToyPlugin
    from olp_core import hookimpl
    from olp_core.cli import build_app
    from olp_core.plugins import load_plugins
    from olp_core.stages import Sequencer

    class Slow(Sequencer):
        '''Writes half its output, says so, then takes its time.'''

        def run(self, inputs, ctx):
            ctx.output_path("sequence", "half.txt").write_text("half")
            open(sys.argv[1], "w").write("started")
            time.sleep(60)

    class P:
        @hookimpl
        def olp_register_sequencers(self, register):
            register("slow", Slow)

    plugins = load_plugins(entry_points=False, extra=[("toy", ToyPlugin()), ("slow", P())])
    build_app(lambda: plugins)(args=sys.argv[2:], prog_name="olp")
""")


def tree(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def start_slow_run(toy_job: Path, out: Path, tmp_path: Path, **popen) -> tuple[subprocess.Popen, Path]:
    """An ``olp run --out out`` process whose sequence stage is under way (bounded wait)."""
    script = tmp_path / "slow_olp.py"
    script.write_text(SCRIPT.format(tests=str(TESTS)))
    slow_job = tmp_path / "slow.yaml"
    slow_job.write_text(toy_job.read_text().replace("use: as-read", "use: slow"))
    started = tmp_path / "started"
    proc = subprocess.Popen([sys.executable, str(script), str(started), "run", str(slow_job), "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **popen)
    deadline = time.monotonic() + 60
    while not started.exists():
        if proc.poll() is not None or time.monotonic() > deadline:
            proc.kill()
            pytest.fail(f"the run did not reach its sequence stage: {proc.communicate()}")
        time.sleep(0.05)
    return proc, started


def temporaries(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if ".tmp-" in p.name or ".old-" in p.name)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT], ids=lambda s: s.name)
def test_a_signal_during_a_run_removes_the_unfinished_output_and_exits_128_plus_n(toy_plugins, toy_job, tmp_path,
                                                                                  sig):
    out = tmp_path / "o"
    run_job(load_job(toy_job), toy_plugins, out=out)
    before = tree(out)
    proc, _ = start_slow_run(toy_job, out, tmp_path)
    assert len(temporaries(tmp_path)) == 1  # the run's own, while it runs
    proc.send_signal(sig)
    try:
        _, stderr = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail(f"the run did not stop on {sig.name}")
    assert proc.returncode == 128 + sig.value
    assert stderr.strip().splitlines() == [
        f"olp: {sig.name}: stopping; the unfinished output is removed and {out} is left as it was"]
    assert temporaries(tmp_path) == []
    assert tree(out) == before


def test_under_nohup_sighup_is_still_ignored(toy_plugins, toy_job, tmp_path):
    out = tmp_path / "o"
    proc, _ = start_slow_run(toy_job, out, tmp_path, preexec_fn=lambda: signal.signal(signal.SIGHUP, signal.SIG_IGN))
    proc.send_signal(signal.SIGHUP)
    time.sleep(0.5)
    still_running = proc.poll() is None
    proc.send_signal(signal.SIGTERM)
    proc.communicate(timeout=30)
    assert still_running and proc.returncode == 128 + signal.SIGTERM.value
    assert temporaries(tmp_path) == [] and not out.exists()


def test_after_sigkill_the_next_run_removes_what_the_killed_run_left(toy_plugins, toy_job, tmp_path):
    out = tmp_path / "o"
    proc, _ = start_slow_run(toy_job, out, tmp_path)
    proc.kill()
    proc.communicate(timeout=30)
    left = temporaries(tmp_path)
    assert len(left) == 1 and left[0].startswith(".o.tmp-") and f"-{proc.pid}-" in left[0]
    assert (tmp_path / left[0] / "sequence" / "half.txt").read_text() == "half"
    run_job(load_job(toy_job), toy_plugins, out=out)
    assert temporaries(tmp_path) == []
    assert sorted(tree(out)) == [".olp-output", "artifacts/arrange.json", "artifacts/classify.json",
                                 "artifacts/plan.json",
                                 "artifacts/read.json", "artifacts/sequence.json", "artifacts/write.json",
                                 "manual_welding.csv", "manual_welding.md", "programs/block_R1.txt",
                                 "summary.json"]
