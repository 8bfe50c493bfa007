"""Plugins own their report rows: an implementation's sections reach the terminal report
and summary.json; the core names no plugin payload; duplicate keys are refused; the job's
old top-level 'plan:' key is refused with the new place; progress is reported."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from olp_core import hookimpl
from olp_core.cli import build_app
from olp_core.errors import StageError
from olp_core.jobs import JobValidationError, load_job
from olp_core.runner import run_job
from olp_core.sections import ReportSection, ReportTable
from olp_core.sequencing.as_read import AsReadSequencer
from olp_core.testing import TOY_JOB, toy_plugins, write_toy_job


class ReportingSequencer(AsReadSequencer):
    """The file's order, with a section of its own about it."""

    def run(self, inputs, ctx):
        seq = super().run(inputs, ctx)
        return seq.model_copy(update={"details": {"private_payload": [3.5, 1.25]}})

    def report_sections(self, artifact):
        vals = artifact.details["private_payload"]
        return [ReportSection(key="order_figures", title="Order figures",
                              table=ReportTable(columns=["what", "mm"], rows=[["first", f"{vals[0]:.2f}"],
                                                                              ["second", f"{vals[1]:.2f}"]]),
                              data={"first_mm": vals[0], "second_mm": vals[1]})]


class P:
    @hookimpl
    def olp_register_sequencers(self, register):
        register("reporting", ReportingSequencer)


def _job(tmp_path):
    return write_toy_job(tmp_path, TOY_JOB.replace("use: as-read", "use: reporting"))


def test_a_plugin_section_is_in_the_report_and_the_summary(tmp_path):
    plugins = toy_plugins(("reporting", P()))
    job = _job(tmp_path)
    res = CliRunner().invoke(build_app(lambda: plugins), ["run", str(job), "--out", str(tmp_path / "o")])
    assert res.exit_code == 0, res.output
    assert "Order figures" in res.output and "3.50" in res.output and "1.25" in res.output
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["sections"]["order_figures"] == {"first_mm": 3.5, "second_mm": 1.25}
    assert summary["sections"]["plan"]["robots"]["R1"]["seams"] == 2  # the core planner's own section
    # the saved artifact gives the same section on a rerun that does not run the sequencer
    again = run_job(load_job(job), plugins, out=tmp_path / "o", from_stage="plan")
    assert again.summary["sections"]["order_figures"] == {"first_mm": 3.5, "second_mm": 1.25}


def test_two_sections_with_one_key_are_an_error_naming_both(tmp_path):
    from olp_core.plan.standard import StandardPlanner

    class Planner2(StandardPlanner):
        def report_sections(self, artifact):
            return [ReportSection(key="order_figures", title="mine too")]

    class Q:
        @hookimpl
        def olp_register_planners(self, register):
            register("planner2", Planner2)

    plugins = toy_plugins(("reporting", P()), ("q", Q()))
    job = write_toy_job(tmp_path, TOY_JOB.replace("use: as-read", "use: reporting").replace(
        "use: standard", "use: planner2"))
    with pytest.raises(StageError, match=r"report section key 'order_figures' is already used by "
                                         r"sequence: reporting \(reporting\)"):
        run_job(load_job(job), plugins, out=tmp_path / "o")


def test_the_core_report_names_no_plugin_payload_keys():
    from pathlib import Path

    import olp_core

    root = Path(olp_core.__file__).parent
    for name in ("report.py", "summary.py"):
        text = (root / name).read_text(encoding="utf-8")
        for key in ("touches", "convergence", "comparison", "single_robot", "pictures", "details"):
            assert key not in text, (name, key)


def test_a_job_with_the_old_plan_key_names_the_new_place(tmp_path):
    job = write_toy_job(tmp_path, TOY_JOB.replace("stages:\n", "plan:\n  clearance_mm: 300\nstages:\n"))
    with pytest.raises(JobValidationError) as exc:
        load_job(job)
    text = str(exc.value)
    assert f"{job}:7: plan: the planner's options moved into the pipeline" in text
    assert "'- {stage: plan, use: standard, options: {...}}'" in text


def test_a_job_without_a_plan_stage_before_write_is_refused(tmp_path):
    job = write_toy_job(tmp_path, TOY_JOB.replace("  - stage: plan\n    use: standard\n", ""))
    with pytest.raises(JobValidationError, match="stage 'write' needs a 'plan' stage before it"):
        load_job(job)


class Recorder:
    def __init__(self):
        self.events = []

    def stage(self, label, index, count):
        self.events.append(("stage", label, index, count))

    def task(self, description, done, total):
        self.events.append(("task", description, done, total))


def test_the_runner_reports_each_stage_and_the_planner_its_robots(tmp_path):
    rec = Recorder()
    run_job(load_job(write_toy_job(tmp_path)), toy_plugins(), out=tmp_path / "o", progress=rec)
    stages = [e for e in rec.events if e[0] == "stage"]
    assert stages == [("stage", "read: toy", 0, 6), ("stage", "arrange: as-given", 1, 6),
                      ("stage", "classify: toy", 2, 6), ("stage", "sequence: as-read", 3, 6),
                      ("stage", "plan: standard", 4, 6), ("stage", "write: toy", 5, 6)]
    plan_tasks = rec.events[rec.events.index(stages[4]) + 1:rec.events.index(stages[5])]
    assert ("task", "R1: seams", 0, 2) in plan_tasks and ("task", "R1: seams", 2, 2) in plan_tasks


def test_progress_stays_quiet_off_a_terminal():
    from io import StringIO

    from rich.console import Console

    from olp_core.context import NoProgress
    from olp_core.progress import TerminalProgress, run_progress

    assert isinstance(run_progress(Console(file=StringIO())), NoProgress)
    assert isinstance(run_progress(Console(file=StringIO(), force_terminal=True)), TerminalProgress)
