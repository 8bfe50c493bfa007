"""The stage table is the one place a stage kind is defined: a toy kind added by one table
entry, one base class (with its inputs) and one hookspec runs in a job, saves its artifact,
shows in the typed state and reruns with --from."""

from __future__ import annotations

import json
from abc import abstractmethod
from dataclasses import dataclass

import pytest
from pydantic import BaseModel

from olp_core import hookimpl, hookspecs, pipeline
from olp_core.domain import Plan
from olp_core.hookspecs import hookspec
from olp_core.jobs import load_job
from olp_core.pipeline import StageDef
from olp_core.runner import run_job
from olp_core.stages import Implementation
from olp_core.testing import TOY_JOB, toy_plugins, write_toy_job


class Estimate(BaseModel):
    """The toy stage's artifact: steps and moves of every program."""

    steps: int
    moves: int


@dataclass(frozen=True)
class EstimateInputs:
    plan: Plan


class Estimator(Implementation):
    """Base class of the toy stage kind."""

    @abstractmethod
    def run(self, inputs: EstimateInputs, ctx) -> Estimate: ...


class CountingEstimator(Estimator):
    """Counts the plan's steps."""

    def run(self, inputs, ctx):
        steps = [s for p in inputs.plan.programs for s in p.steps]
        return Estimate(steps=len(steps), moves=sum(s.kind.startswith("move_") for s in steps))


@hookspec
def olp_register_estimators(register) -> None:
    """Register estimators (stage ``estimate``)."""


class EstimatorPlugin:
    @hookimpl
    def olp_register_estimators(self, register):
        register("counting", CountingEstimator)


@pytest.fixture
def estimate_stage(monkeypatch):
    entry = StageDef("estimate", "estimator", "estimator", Estimator, "olp_register_estimators", EstimateInputs,
                     "estimate", Estimate, "steps and moves of the plan")
    names = [s.name for s in pipeline.STAGES]
    table = list(pipeline.STAGES)
    table.insert(names.index("plan") + 1, entry)
    monkeypatch.setattr(pipeline, "STAGES", tuple(table))
    monkeypatch.setattr(hookspecs, "olp_register_estimators", olp_register_estimators, raising=False)
    return entry


def test_a_toy_stage_kind_added_by_one_table_entry_runs_in_a_job(estimate_stage, tmp_path):
    job = write_toy_job(tmp_path, TOY_JOB.replace("  - stage: write\n",
                                                  "  - stage: estimate\n    use: counting\n  - stage: write\n"))
    plugins = toy_plugins(("estimators", EstimatorPlugin()))
    assert plugins.registry.get("estimator", "counting").plugin == "estimators"
    out = tmp_path / "out"
    res = run_job(load_job(job), plugins, out=out)
    # home; per seam its vias, approach, touch start, touch, shift, touch, start, arc_on, end, arc_off,
    # retreat (1 via before the first seam, 2 between seams); a via and home at the end
    assert res.state.estimate == Estimate(steps=26, moves=14)
    assert json.loads((out / "artifacts" / "estimate.json").read_text()) == {"steps": 26, "moves": 14}
    assert [t["stage"] for t in res.summary["stages"]] == ["read", "arrange", "classify", "sequence", "plan",
                                                           "estimate", "write"]
    again = run_job(load_job(job), plugins, out=out, from_stage="write")
    assert again.state.estimate == Estimate(steps=26, moves=14)
    assert [t.rerun for t in again.timings] == [False] * 6 + [True]


def test_the_toy_stage_kind_is_validated_like_any_other(estimate_stage, tmp_path):
    from olp_core.jobs import JobValidationError

    job = write_toy_job(tmp_path, TOY_JOB.replace("  - stage: plan\n    use: standard\n", "").replace(
        "  - stage: write\n", "  - stage: estimate\n    use: counting\n  - stage: write\n"))
    with pytest.raises(JobValidationError, match="stage 'estimate' needs a 'plan' stage before it"):
        load_job(job)


def test_the_state_is_typed_from_the_table(estimate_stage):
    state = pipeline.new_state()
    assert list(type(state).model_fields) == [s.artifact for s in pipeline.STAGES]
    with pytest.raises(ValueError):
        state.estimate = "not an estimate"
    with pytest.raises(ValueError):
        state.block = Estimate(steps=1, moves=1)
