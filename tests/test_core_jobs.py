"""Job files: structure, key paths with lines, options validated against the registry."""

from __future__ import annotations

import pytest

from olp_core.errors import JobFileError
from olp_core.jobs import JobValidationError, load_job
from olp_core.validate import job_problems, validate_job


def test_toy_job_validates(toy_job, toy_plugins):
    valid = validate_job(load_job(toy_job), toy_plugins)
    assert [b.spec.stage for b in valid.stages] == ["read", "arrange", "classify", "sequence", "plan", "write"]
    assert [b.implied for b in valid.stages] == [False, True, False, False, False, False]
    assert valid.stages[1].spec.use == "as-given"
    assert valid.stages[5].options.suffix == ".txt"


def test_unknown_top_level_key_is_named_with_its_line(write_job):
    p = write_job("""\
        name: j
        cell:
          robots: [{name: R1, model: toy-arm}]
        stagez: []
        stages:
          - {stage: read, use: toy, input: x}
        """)
    with pytest.raises(JobValidationError) as exc:
        load_job(p)
    assert f"{p}:4: stagez: unknown key" in str(exc.value)


def test_a_gantry_model_is_an_unknown_key_with_its_line(write_job):
    # the gantry's kinematics come from the robots' models: a gantry ``model`` was never read
    p = write_job("""\
        name: j
        cell:
          gantry:
            span_x_mm: [0, 10000]
            model: dsme-gantry
          robots: [{name: R1, model: toy-arm}]
        stages:
          - {stage: read, use: toy, input: x}
        """)
    with pytest.raises(JobValidationError) as exc:
        load_job(p)
    assert f"{p}:5: cell.gantry.model: unknown key" in str(exc.value)


def test_yaml_syntax_error_has_line_and_column(write_job):
    p = write_job("name: j\ncell: [unclosed\n")
    with pytest.raises(JobFileError) as exc:
        load_job(p)
    assert str(exc.value).startswith(f"{p}:3:1: invalid YAML") or str(exc.value).startswith(f"{p}:2:")


def test_not_a_mapping_and_missing_file(write_job, tmp_path):
    with pytest.raises(JobFileError, match=":1: expected a mapping"):
        load_job(write_job("- a\n- b\n"))
    with pytest.raises(JobFileError, match="job file not found"):
        load_job(tmp_path / "nope.yaml")


def test_stage_order_and_needs(write_job):
    p = write_job("""\
        name: j
        cell: {robots: [{name: R1, model: toy-arm}]}
        stages:
          - {stage: read, use: toy, input: x}
          - {stage: sequence, use: as-read}
          - {stage: plan, use: standard}
        """)
    with pytest.raises(JobValidationError) as exc:
        load_job(p)
    assert str(exc.value) == f"{p}:3: stages: stage 'sequence' needs a 'classify' stage before it"
    p = write_job("""\
        name: j
        cell: {robots: [{name: R1, model: toy-arm}]}
        stages:
          - {stage: read, use: toy, input: x}
          - {stage: classify, use: toy}
          - {stage: sequence, use: as-read}
          - {stage: plan, use: standard}
          - {stage: scene, use: usd}
          - {stage: write, use: toy}
        """)
    with pytest.raises(JobValidationError, match="must run in the order"):
        load_job(p)


def test_unknown_use_lists_choices_and_bad_options_have_key_paths(write_job, toy_plugins, tmp_path):
    (tmp_path / "b.toy").write_text("TOY\n")
    p = write_job("""\
        name: j
        cell:
          robots:
            - {name: R1, model: toy-arm}
            - {name: R2, model: nosuch}
        stages:
          - stage: read
            use: toy
            input: b.toy
            options:
              scale: lots
              colour: red
          - stage: classify
            use: tyo
          - stage: sequence
            use: as-read
          - stage: plan
            use: standard
        """)
    problems, _ = job_problems(load_job(p), toy_plugins)
    got = {(q.loc, q.line): q.message for q in problems}
    assert any(loc == "stages[0].options.scale" and line == 11 for loc, line in got)
    assert got[("stages[0].options.colour", 12)].startswith("unknown option")
    assert got[("stages[1].use", 14)] == "no geometry classifier named 'tyo'; registered: simple-geometry, toy"
    assert "no robot model named 'nosuch'; registered: toy-arm" in got[("cell.robots[1].model", 5)]


def test_missing_input_file_is_a_problem(write_job, toy_plugins):
    p = write_job("""\
        name: j
        cell: {robots: [{name: R1, model: toy-arm}]}
        stages:
          - {stage: read, use: toy, input: missing.toy}
        """)
    problems, _ = job_problems(load_job(p), toy_plugins)
    assert problems[0].loc == "stages[0].input" and "input file not found" in problems[0].message


def test_cell_zones_must_not_overlap_or_leave_the_gantry(write_job):
    p = write_job("""\
        name: j
        cell:
          gantry: {span_x_mm: [0, 10000]}
          robots:
            - {name: R1, model: m, gantry: true, zone: {x_min_mm: 0, x_max_mm: 5000}}
            - {name: R2, model: m, gantry: true, zone: {x_min_mm: 4000, x_max_mm: 10000}}
        stages:
          - {stage: read, use: toy, input: x}
        """)
    with pytest.raises(JobValidationError, match="zones of R1 and R2 overlap"):
        load_job(p)


def test_job_name_must_be_a_safe_folder_name(write_job):
    p = write_job("""\
        name: ../../etc
        cell: {robots: [{name: R1, model: m}]}
        stages:
          - {stage: read, use: toy, input: x}
        """)
    with pytest.raises(JobValidationError, match="name"):
        load_job(p)
