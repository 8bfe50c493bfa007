"""The runner: artifacts, summary, --from, atomic output, failure attribution."""

from __future__ import annotations

import json

import pytest

from olp_core import hookimpl
from olp_core.errors import StageError
from olp_core.jobs import load_job
from olp_core.runner import run_job
from olp_core.stages import Sequencer


def test_run_writes_artifacts_summary_and_programs(toy_job, toy_plugins, tmp_path):
    out = tmp_path / "out"
    result = run_job(load_job(toy_job), toy_plugins, out=out)
    assert sorted(p.name for p in (out / "artifacts").iterdir()) == [
        "arrange.json", "classify.json", "plan.json", "read.json", "sequence.json", "write.json"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["job"] == "toyjob" and summary["seed"] == 3
    assert [(s["stage"], s["use"]) for s in summary["stages"]] == [
        ("read", "toy"), ("arrange", "as-given"), ("classify", "toy"), ("sequence", "as-read"), ("plan", "standard"),
        ("write", "toy")]
    assert [s["implied"] for s in summary["stages"]] == [False, True, False, False, False, False]
    assert all(s["seconds"] >= 0 for s in summary["stages"])
    assert summary["seams"] == {"count": 2, "by_class": {"horizontal_line": 2}, "by_case": {"4": 2},
                                "length_mm": 2000.0}
    assert summary["programs"] == ["programs/block_R1.txt"]
    robot = summary["robots"][0]
    assert robot["seams"] == 2 and robot["weld_mm"] == 2000.0
    assert robot["travel_mm"] == pytest.approx(((1000**2) + 500**2) ** 0.5, abs=0.1)
    assert (out / "programs" / "block_R1.txt").read_text().startswith("home")
    assert result.summary == summary


def test_same_inputs_give_byte_identical_programs(toy_job, toy_plugins, tmp_path):
    a = run_job(load_job(toy_job), toy_plugins, out=tmp_path / "a")
    b = run_job(load_job(toy_job), toy_plugins, out=tmp_path / "b")
    for f in a.summary["programs"]:
        assert (a.out_dir / f).read_bytes() == (b.out_dir / f).read_bytes()


def test_rerun_from_a_stage_loads_earlier_artifacts(toy_job, toy_plugins, tmp_path):
    out = tmp_path / "out"
    run_job(load_job(toy_job), toy_plugins, out=out)
    before = (out / "artifacts" / "read.json").read_bytes()
    res = run_job(load_job(toy_job), toy_plugins, out=out, from_stage="sequence")
    assert [t.rerun for t in res.timings] == [False, False, False, True, True, True]
    assert (out / "artifacts" / "read.json").read_bytes() == before
    assert res.state.block.name == "block"


def test_a_failing_stage_is_attributed_and_leaves_no_output(toy_job, toy_plugins, tmp_path):
    class Failing(Sequencer):
        """Fails."""

        def run(self, inputs, ctx):
            (ctx.output_path("half.txt")).write_text("x")
            raise ValueError("no order found")

    class P:
        @hookimpl
        def olp_register_sequencers(self, register):
            register("failing", Failing)

    toy_plugins.pm.register(P(), name="failplug")
    toy_plugins._registry = None
    toy_job.write_text(toy_job.read_text().replace("use: as-read", "use: failing"))
    out = tmp_path / "out"
    with pytest.raises(StageError) as exc:
        run_job(load_job(toy_job), toy_plugins, out=out)
    assert str(exc.value) == "stage 'sequence' (failing, plugin 'failplug'): no order found"
    assert exc.value.exit_code == 1
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".out")] == []


def test_a_failed_rerun_keeps_the_previous_output(toy_job, toy_plugins, tmp_path):
    out = tmp_path / "out"
    run_job(load_job(toy_job), toy_plugins, out=out)
    summary = (out / "summary.json").read_bytes()
    (tmp_path / "block.toy").write_text("TOY\n1,2,x 3,4,5\n")
    with pytest.raises(StageError) as exc:
        run_job(load_job(toy_job), toy_plugins, out=out)
    assert exc.value.exit_code == 2
    assert "block.toy:2:1: expected 'x,y,z x,y,z'" in str(exc.value)
    assert (out / "summary.json").read_bytes() == summary


def test_from_an_unknown_stage_or_without_output(toy_job, toy_plugins, tmp_path):
    from olp_core.errors import UserInputError

    with pytest.raises(UserInputError, match="no such stage"):
        run_job(load_job(toy_job), toy_plugins, out=tmp_path / "o", from_stage="scene")
    with pytest.raises(UserInputError, match="does not exist"):
        run_job(load_job(toy_job), toy_plugins, out=tmp_path / "o", from_stage="classify")
