"""Property tests (hypothesis) of the core's own readers (issue 13): a job file and a saved
artifact with bytes changed, inserted or cut raise only the project's UserInputError (a
JobFileError, a SavedArtifactError naming the file), never another exception; an artifact
olp wrote reads back to the same model. Skipped where hypothesis is not installed (it is in
the test extra: pip install -e .[test])."""

from __future__ import annotations

import os

import pytest

pytest.importorskip("hypothesis")

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from olp_core.artifacts import artifact_model, load_artifact  # noqa: E402
from olp_core.errors import JobFileError, SavedArtifactError  # noqa: E402
from olp_core.jobs import load_job  # noqa: E402
from olp_core import testing  # noqa: E402

SETTINGS = settings(max_examples=int(os.environ.get("OLP_HYPOTHESIS_EXAMPLES", "100")), deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


def mutate(data, raw: bytes) -> bytes:
    buf = bytearray(raw)
    for _ in range(data.draw(st.integers(1, 4), label="edits")):
        k = data.draw(st.integers(0, len(buf)), label="at")
        how = data.draw(st.sampled_from(["set", "insert", "delete"]), label="how")
        piece = data.draw(st.sampled_from([b"\x00", b"\xff", b":", b"- ", b"[", b"{", b"&a ", b"*a", b"!!python/name:",
                                           b"1e999", b"NaN", b'"', b"\n  ", b"\t"]) | st.binary(max_size=8))
        if how == "delete":
            del buf[k:k + len(piece)]
        elif how == "insert" or k == len(buf):
            buf[k:k] = piece
        else:
            buf[k:k + len(piece)] = piece
    return bytes(buf[:data.draw(st.integers(0, len(buf)), label="cut")])


@SETTINGS
@given(st.data())
def test_a_mutated_job_file_raises_only_job_file_errors(tmp_path, data):
    p = tmp_path / "job.yaml"
    p.write_bytes(mutate(data, testing.TOY_JOB.encode()))
    try:
        load_job(p)
    except JobFileError as exc:
        assert str(exc).startswith(str(p)), str(exc)


@SETTINGS
@given(st.data())
def test_a_mutated_artifact_raises_only_saved_artifact_errors(tmp_path, toy_artifacts, data):
    stage = data.draw(st.sampled_from(sorted(toy_artifacts)), label="stage")
    p = tmp_path / f"{stage}.json"
    p.write_bytes(mutate(data, toy_artifacts[stage]))
    try:
        load_artifact(p, artifact_model(stage), shown_as=f"out/artifacts/{stage}.json")
    except SavedArtifactError as exc:
        assert str(exc).startswith(f"out/artifacts/{stage}.json"), str(exc)


def test_the_artifacts_olp_wrote_read_back_to_the_same_models(tmp_path, toy_artifacts):
    for stage, raw in toy_artifacts.items():
        p = tmp_path / f"{stage}.json"
        p.write_bytes(raw)
        model = artifact_model(stage)
        assert load_artifact(p, model) == model.model_validate_json(raw)


@pytest.fixture(scope="module")
def toy_artifacts(tmp_path_factory) -> dict[str, bytes]:
    """The artifacts of one run of the toy job: ``{stage: bytes}``."""
    from typer.testing import CliRunner

    from olp_core.cli import build_app

    folder = tmp_path_factory.mktemp("toy")
    job = testing.write_toy_job(folder)
    plugins = testing.toy_plugins()
    res = CliRunner().invoke(build_app(lambda: plugins), ["run", str(job), "--out", str(folder / "out")])
    assert res.exit_code == 0, res.output
    found = {p.stem: p.read_bytes() for p in sorted((folder / "out" / "artifacts").glob("*.json"))}
    assert {"read", "classify", "sequence", "plan", "write"} <= set(found), sorted(found)
    return found
