"""``olp run --from``: saved artifacts read as strictly as the inputs they came from, the kept
ones agreeing with each other and the job, and a rerun keeping only what the stages it does not
rerun own (issue 13). Toy plugins of ``conftest.py``: milliseconds each."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from olp_core import hookimpl
from olp_core.artifacts import artifact_files, check_artifacts_agree, load_artifact
from olp_core.cli import build_app
from olp_core.domain import Cell, SeamSet, Sequence
from olp_core.errors import SavedArtifactError
from olp_core.outdir import MARKER
from olp_core.stages import Sequencer

runner = CliRunner()


def invoke(plugins, *args):
    return runner.invoke(build_app(lambda: plugins), [str(a) for a in args])


def one_error_line(res) -> str:
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, res.output
    assert "Traceback" not in res.output and ".tmp-" not in res.output
    return lines[0]


def tree(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture
def out(toy_plugins, toy_job, tmp_path) -> Path:
    """A finished run of the toy job in ``tmp_path/o``."""
    o = tmp_path / "o"
    res = invoke(toy_plugins, "run", toy_job, "--out", o)
    assert res.exit_code == 0, res.output
    return o


def edit(path: Path, change) -> None:
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data, indent=2))


def rerun_refused(plugins, job, out: Path, stage: str) -> str:
    """Run ``--from stage``: it must exit 2 with one line and leave ``out`` byte-identical."""
    before = tree(out)
    res = invoke(plugins, "run", job, "--out", out, "--from", stage)
    assert res.exit_code == 2, res.output
    assert tree(out) == before
    return one_error_line(res)


# ---------------------------------------------------------------------------------------
# reruns rebuild what they rerun from nothing
# ---------------------------------------------------------------------------------------

def test_a_rerun_after_renaming_the_robot_keeps_no_program_of_the_old_name(toy_plugins, toy_job, out):
    toy_job.write_text(toy_job.read_text().replace("name: R1", "name: RX"))
    res = invoke(toy_plugins, "run", toy_job, "--out", out, "--from", "sequence")
    assert res.exit_code == 0, res.output
    assert sorted(p.name for p in (out / "programs").iterdir()) == ["block_RX.txt"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["programs"] == ["programs/block_RX.txt"]
    assert summary["files"] == ["programs/block_RX.txt", "manual_welding.csv", "manual_welding.md"]
    assert [r["robot"] for r in summary["robots"]] == ["RX"]
    assert json.loads((out / MARKER).read_text())["stages"]["write"]["files"] == ["programs/block_RX.txt"]


def test_a_rerun_after_the_block_was_renamed_keeps_no_program_of_the_old_block(toy_plugins, toy_job, out):
    edit(out / "artifacts" / "arrange.json", lambda d: d.update(name="other"))
    res = invoke(toy_plugins, "run", toy_job, "--out", out, "--from", "classify")
    assert res.exit_code == 0, res.output
    assert sorted(p.name for p in (out / "programs").iterdir()) == ["other_R1.txt"]
    assert json.loads((out / "artifacts" / "classify.json").read_text())["block"] == "other"


class Drawing(Sequencer):
    """As read, and draws the order: one picture it lists, one scratch file it does not."""

    def run(self, inputs, ctx):
        from olp_core.sequencing.as_read import AsReadSequencer

        seams = inputs.seams
        seq = AsReadSequencer().sequence(seams, ctx)
        pic = ctx.output_path("sequence", "order.png")
        pic.write_bytes(b"PNG " + ",".join(v.seam for r in seq.robots for v in r.visits).encode())
        ctx.output_path("sequence", "scratch.log").write_text(f"{len(seams.seams)} seams\n")
        return seq.model_copy(update={"files": [ctx.relative(pic)]})


def use_drawing(plugins, job: Path) -> Path:
    """Register :class:`Drawing` and make ``job`` use it for its sequence stage."""
    class P:
        @hookimpl
        def olp_register_sequencers(self, register):
            register("drawing", Drawing)

    plugins.pm.register(P(), name="drawing")
    plugins._registry = None
    job.write_text(job.read_text().replace("use: as-read", "use: drawing"))
    return job


@pytest.fixture
def drawing_job(toy_plugins, toy_job):
    return use_drawing(toy_plugins, toy_job)


def test_a_rerun_keeps_the_files_of_the_stages_it_does_not_rerun_and_rebuilds_the_others(toy_plugins, drawing_job,
                                                                                          tmp_path):
    out = tmp_path / "o"
    assert invoke(toy_plugins, "run", drawing_job, "--out", out).exit_code == 0
    marker = json.loads((out / MARKER).read_text())
    assert marker["stages"]["sequence"]["files"] == ["sequence/order.png", "sequence/scratch.log"]
    first = tree(out)
    # --from write keeps the sequence stage's picture and its unlisted scratch file, byte for byte
    (out / "programs" / "block_R1.txt").write_text("stale\n")
    assert invoke(toy_plugins, "run", drawing_job, "--out", out, "--from", "write").exit_code == 0
    second = tree(out)
    assert second["sequence/order.png"] == first["sequence/order.png"] == b"PNG W1,W2"
    assert second["sequence/scratch.log"] == b"2 seams\n"
    assert second["programs/block_R1.txt"] == first["programs/block_R1.txt"]
    # --from sequence rebuilds them: a seam fewer in the CAD file, a picture and log without it
    (tmp_path / "block.toy").write_text("TOY\n0,0,0 1000,0,0\n")
    assert invoke(toy_plugins, "run", drawing_job, "--out", out, "--from", "read").exit_code == 0
    third = tree(out)
    assert third["sequence/order.png"] == b"PNG W1" and third["sequence/scratch.log"] == b"1 seams\n"


def test_a_missing_file_an_artifact_lists_is_refused(toy_plugins, drawing_job, tmp_path):
    out = tmp_path / "o"
    assert invoke(toy_plugins, "run", drawing_job, "--out", out).exit_code == 0
    (out / "sequence" / "order.png").unlink()
    line = rerun_refused(toy_plugins, drawing_job, out, "write")
    assert line == (f"error: {out}/artifacts/sequence.json: lists sequence/order.png, which is missing in {out}: "
                    "rerun from this stage")
    # an unlisted file the stage wrote and the user removed is not needed
    (out / "sequence" / "scratch.log").unlink()
    assert invoke(toy_plugins, "run", drawing_job, "--out", out, "--from", "sequence").exit_code == 0


# ---------------------------------------------------------------------------------------
# one artifact: as strict as the input it came from
# ---------------------------------------------------------------------------------------

def test_a_binary_artifact_is_exit_2_naming_the_user_s_path(toy_plugins, toy_job, out):
    (out / "artifacts" / "read.json").write_bytes(b'{"name": "bl\xffck"}')
    line = rerun_refused(toy_plugins, toy_job, out, "classify")
    assert line == f"error: {out}/artifacts/read.json:1:13: not UTF-8 text (byte 0xff): expected the JSON olp saved"


def test_an_artifact_that_is_not_json_names_line_and_column(toy_plugins, toy_job, out):
    p = out / "artifacts" / "classify.json"
    p.write_text(p.read_text()[:200])
    line = rerun_refused(toy_plugins, toy_job, out, "sequence")
    assert line.startswith(f"error: {out}/artifacts/classify.json:") and "not valid JSON: EOF while parsing" in line


@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity", "1e999"])
def test_a_number_that_is_not_finite_in_an_artifact_is_refused_with_its_place(toy_plugins, toy_job, out, literal):
    p = out / "artifacts" / "classify.json"
    text = p.read_text()
    data = json.loads(text)
    data["seams"][1]["points"][0]["position"][2] = 12345.5
    p.write_text(json.dumps(data, indent=2).replace("12345.5", literal))
    line = rerun_refused(toy_plugins, toy_job, out, "sequence")
    if literal == "1e999":
        assert line == (f"error: {out}/artifacts/classify.json: seams[1].points[0].position[2]: "
                        "expected a finite number")
    else:  # issue 13: NaN/inf in classify.json was exit 0 and 'nan' in the .rule
        lineno = next(k for k, text_line in enumerate(p.read_text().splitlines(), 1) if literal in text_line)
        assert line.startswith(f"error: {out}/artifacts/classify.json:{lineno}:"), line
        assert line.endswith(f": not valid JSON: {literal} is not a finite number (olp saves only finite numbers)")


def test_a_finite_number_a_model_forbids_names_the_key(toy_plugins, toy_job, out):
    edit(out / "artifacts" / "classify.json", lambda d: d["seams"][0].update(thickness_mm=-3))
    line = rerun_refused(toy_plugins, toy_job, out, "sequence")
    assert line == (f"error: {out}/artifacts/classify.json: seams[0].thickness_mm: Input should be greater than 0: "
                    "not the artifact olp saves")


def test_an_artifact_of_another_format_is_refused_with_a_hint(toy_plugins, toy_job, out):
    edit(out / "artifacts" / "sequence.json", lambda d: d["robots"][0].update(priority=1))
    line = rerun_refused(toy_plugins, toy_job, out, "write")
    assert line == (f"error: {out}/artifacts/sequence.json: robots[0].priority: Extra inputs are not permitted: not "
                    "the artifact olp saves; an artifact of another olp version? rerun the whole job")


def test_the_models_refuse_non_finite_numbers_when_built():
    from pydantic import ValidationError

    from olp_core.domain import ProgramPoint, Segment

    with pytest.raises(ValidationError, match="finite number"):
        Segment(start=(0, 0, float("nan")), end=(1, 0, 0))
    with pytest.raises(ValidationError, match="finite number"):
        ProgramPoint(name="P1", position=(0, 0, 0), rpy_deg=(float("inf"), 0, 0), role="via")


def test_load_artifact_names_the_path_it_is_told(tmp_path):
    p = tmp_path / ".o.tmp-x" / "artifacts" / "sequence.json"
    p.parent.mkdir(parents=True)
    p.write_text('{"sequencer": "x", "robots": [{"robot": "R1", "weld_mm": 1e400}]}')
    with pytest.raises(SavedArtifactError) as exc:
        load_artifact(p, Sequence, shown_as="out/job/artifacts/sequence.json")
    assert str(exc.value) == "out/job/artifacts/sequence.json: robots[0].weld_mm: expected a finite number"
    assert exc.value.exit_code == 2


# ---------------------------------------------------------------------------------------
# artifacts that must agree
# ---------------------------------------------------------------------------------------

def test_a_seam_twice_in_the_sequence_is_refused(toy_plugins, toy_job, out):
    edit(out / "artifacts" / "sequence.json", lambda d: d["robots"][0]["visits"].append({"seam": "W1"}))
    line = rerun_refused(toy_plugins, toy_job, out, "write")
    assert line == (f"error: {out}/artifacts/sequence.json: seam 'W1' is welded twice by R1: saved artifacts must "
                    "agree with each other and the job; rerun from sequence (or the whole job)")


def test_a_seam_dropped_from_the_sequence_is_refused(toy_plugins, toy_job, out):
    edit(out / "artifacts" / "sequence.json", lambda d: d["robots"][0]["visits"].pop())
    line = rerun_refused(toy_plugins, toy_job, out, "write")
    assert "seam 'W2' of the seam set is in no robot's sequence" in line and "rerun from sequence" in line


def test_a_robot_of_the_sequence_not_in_the_cell_is_refused(toy_plugins, toy_job, out):
    toy_job.write_text(toy_job.read_text().replace("name: R1", "name: RX"))
    line = rerun_refused(toy_plugins, toy_job, out, "write")
    assert line.startswith(f"error: {out}/artifacts/sequence.json: robot 'R1': not a robot of the job's cell (RX)")


def test_seams_of_another_block_are_refused(toy_plugins, toy_job, out):
    edit(out / "artifacts" / "classify.json", lambda d: d.update(block="FR99"))
    line = rerun_refused(toy_plugins, toy_job, out, "sequence")
    assert "the seams are of block 'FR99', arrange.json holds block 'block'" in line and "rerun from classify" in line


def test_an_artifact_of_another_job_is_refused(toy_plugins, toy_job, out):
    toy_job.write_text(toy_job.read_text().replace("name: toyjob", "name: otherjob"))
    line = rerun_refused(toy_plugins, toy_job, out, "sequence")
    assert line == (f"error: {out}: the output of job 'toyjob', not of 'otherjob': --from reuses the artifacts of "
                    "the same job; run the whole job")


def test_an_artifact_of_another_implementation_is_refused(toy_plugins, toy_job, out):
    use_drawing(toy_plugins, toy_job)  # the saved sequence was made by as-read
    line = rerun_refused(toy_plugins, toy_job, out, "write")
    assert line == (f"error: {out}/artifacts/sequence.json: made by 'as-read', but the job now uses 'drawing' for "
                    "stage 'sequence': rerun from sequence")


def test_an_output_of_an_older_olp_cannot_be_rerun(toy_plugins, toy_job, out):
    (out / MARKER).unlink()
    line = rerun_refused(toy_plugins, toy_job, out, "sequence")
    assert f"holds summary.json but no {MARKER}" in line


def test_check_artifacts_agree_on_programs(toy_plugins, toy_job, out):
    from olp_core.domain import ProgramSet

    arts = {s: load_artifact(out / "artifacts" / f"{s}.json", m)
            for s, m in (("classify", SeamSet), ("sequence", Sequence), ("write", ProgramSet))}
    cell = Cell.model_validate({"robots": [{"name": "R1", "model": "toy-arm"}]})
    check_artifacts_agree(arts, cell)  # as saved: they agree
    assert artifact_files(arts["write"]) == ["programs/block_R1.txt"] and artifact_files(arts["classify"]) == []
    step = next(s for s in arts["write"].neutral[0].steps if s.point)
    step.point = "P999"
    with pytest.raises(SavedArtifactError, match=r"^artifacts/write.json: program 'block_R1': step \d+ names point "
                                                 r"'P999', which it does not define"):
        check_artifacts_agree(arts, cell)


def test_a_symlinked_or_deeply_nested_artifact_is_refused(toy_plugins, toy_job, out, tmp_path):
    elsewhere = tmp_path / "elsewhere.json"
    p = out / "artifacts" / "read.json"
    elsewhere.write_bytes(p.read_bytes())
    p.unlink()
    p.symlink_to(elsewhere)
    assert rerun_refused(toy_plugins, toy_job, out, "classify") == (
        f"error: {p}: is a symbolic link: olp saves artifacts as files; rerun from this stage")
    p.unlink()
    p.write_text("[" * 100_000)
    line = rerun_refused(toy_plugins, toy_job, out, "classify")
    assert line.startswith(f"error: {p}:1:") and "not valid JSON: recursion limit exceeded" in line


def test_an_artifact_made_from_another_input_file_or_other_options_is_refused(toy_plugins, toy_job, out, tmp_path):
    cad = tmp_path / "block.toy"
    cad.write_text(cad.read_text() + "0,900,0 1000,900,0\n")  # a third weld since the run
    line = rerun_refused(toy_plugins, toy_job, out, "classify")
    assert line == (f"error: {out}/artifacts/read.json: made from another input file or other options than the job "
                    "now gives stage 'read': rerun from read")
    assert invoke(toy_plugins, "run", toy_job, "--out", out, "--from", "read").exit_code == 0
    assert json.loads((out / "summary.json").read_text())["seams"]["count"] == 3
    # other options for the reader: the saved block is not what the job describes now
    text = toy_job.read_text()
    toy_job.write_text(text.replace("    input: block.toy\n", "    input: block.toy\n    options: {scale: 2.0}\n"))
    assert "rerun from read" in rerun_refused(toy_plugins, toy_job, out, "sequence")
    # the same file moved elsewhere: the same block, the rerun goes ahead
    toy_job.write_text(text.replace("input: block.toy", "input: cad/moved.toy"))
    (tmp_path / "cad").mkdir()
    cad.rename(tmp_path / "cad" / "moved.toy")
    res = invoke(toy_plugins, "run", toy_job, "--out", out, "--from", "sequence")
    assert res.exit_code == 0, res.output
