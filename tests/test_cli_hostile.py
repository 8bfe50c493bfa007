"""Bad input is normal input: hostile files, jobs, options and output folders through the CLI.

Every case must give one clear line (file, line, what was expected) and exit code 2, no
traceback, and leave no half-written or clobbered folder behind; exit 1 only for internal
failures. Uses the toy plugins of ``conftest.py`` so each case runs in milliseconds.
"""

from __future__ import annotations

import json
import os
import time

import pytest
import typer
from typer.testing import CliRunner

from olp_core import hookimpl
from olp_core.cli import build_app
from olp_core.plugins import load_plugins

runner = CliRunner()


def invoke(plugins, *args):
    return runner.invoke(build_app(lambda: plugins), [str(a) for a in args])


def one_error_line(res) -> str:
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, res.output
    assert "Traceback" not in res.output
    return lines[0]


# ---------------------------------------------------------------------------------------
# the output folder: never clobber what is not ours
# ---------------------------------------------------------------------------------------

def test_out_pointing_at_an_existing_file_is_refused_and_the_file_kept(toy_plugins, toy_job, tmp_path):
    f = tmp_path / "notes.txt"
    f.write_text("my notes\n")
    res = invoke(toy_plugins, "run", toy_job, "--out", f)
    assert res.exit_code == 2
    line = one_error_line(res)
    assert "notes.txt" in line and "is a file" in line
    assert f.read_text() == "my notes\n"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".notes.txt")]


def test_out_pointing_at_a_folder_that_is_not_an_olp_output_is_refused_and_kept(toy_plugins, toy_job, tmp_path):
    data = tmp_path / "data"
    data.mkdir()
    (data / "drawing.wld").write_text("precious\n")
    res = invoke(toy_plugins, "run", toy_job, "--out", data)
    assert res.exit_code == 2
    assert "not an olp output folder" in one_error_line(res)
    assert (data / "drawing.wld").read_text() == "precious\n"
    assert sorted(p.name for p in data.iterdir()) == ["drawing.wld"]


def test_out_being_the_job_folder_is_refused(toy_plugins, toy_job, tmp_path):
    res = invoke(toy_plugins, "run", toy_job, "--out", tmp_path)
    assert res.exit_code == 2
    one_error_line(res)
    assert toy_job.is_file() and (tmp_path / "block.toy").is_file()


def test_an_output_folder_holding_the_job_s_input_is_refused(toy_plugins, toy_job, tmp_path):
    out = tmp_path / "o"
    assert invoke(toy_plugins, "run", toy_job, "--out", out).exit_code == 0
    # the user moves the CAD file into the previous output and points the job at it
    (out / "block.toy").write_text((tmp_path / "block.toy").read_text())
    toy_job.write_text(toy_job.read_text().replace("input: block.toy", "input: o/block.toy"))
    res = invoke(toy_plugins, "run", toy_job, "--out", out)
    assert res.exit_code == 2
    assert "block.toy" in one_error_line(res)
    assert (out / "block.toy").is_file()


def test_an_empty_folder_and_a_previous_output_are_replaced(toy_plugins, toy_job, tmp_path):
    out = tmp_path / "empty"
    out.mkdir()
    assert invoke(toy_plugins, "run", toy_job, "--out", out).exit_code == 0
    assert (out / "summary.json").is_file()
    res = invoke(toy_plugins, "run", toy_job, "--out", out)
    assert res.exit_code == 0, res.output


def test_an_output_parent_that_cannot_be_created_exits_2(toy_plugins, toy_job):
    res = invoke(toy_plugins, "run", toy_job, "--out", "/proc/olp-qa-no-such/out")
    assert res.exit_code == 2
    assert "/proc/olp-qa-no-such" in one_error_line(res)


# ---------------------------------------------------------------------------------------
# job files
# ---------------------------------------------------------------------------------------

BOMB = "".join(f"{c}: &{c} [{', '.join([f'*{p}'] * 9) if p else ', '.join(['lol'] * 9)}]\n"
               for p, c in zip([None, *"abcdefgh"], "abcdefghi")) + "name: bomb\n"


def test_a_billion_laughs_job_is_refused_quickly(toy_plugins, tmp_path):
    job = tmp_path / "bomb.yaml"
    job.write_text(BOMB)
    t0 = time.perf_counter()
    for cmd in ("validate", "run"):
        res = invoke(toy_plugins, cmd, job)
        assert res.exit_code == 2
        assert "alias" in one_error_line(res)
    assert time.perf_counter() - t0 < 5.0


def test_a_recursive_alias_is_refused(toy_plugins, tmp_path):
    job = tmp_path / "rec.yaml"
    job.write_text("name: &a [*a]\n")
    res = invoke(toy_plugins, "validate", job)
    assert res.exit_code == 2
    assert "rec.yaml:1:" in one_error_line(res)


def test_deeply_nested_yaml_is_refused(toy_plugins, tmp_path):
    job = tmp_path / "deep.yaml"
    job.write_text("name: " + "[" * 20000 + "]" * 20000 + "\n")
    res = invoke(toy_plugins, "validate", job)
    assert res.exit_code == 2
    assert "deep.yaml" in one_error_line(res)


def test_a_job_with_sane_anchors_still_loads(toy_plugins, toy_job):
    text = toy_job.read_text().replace("    - name: R1\n      model: toy-arm\n",
                                       "    - &r1\n      name: R1\n      model: toy-arm\n    - {<<: *r1, name: R2}\n")
    toy_job.write_text(text)
    res = invoke(toy_plugins, "validate", toy_job)
    assert res.exit_code == 0, res.output


def test_duplicate_keys_name_the_second_one(toy_plugins, toy_job):
    toy_job.write_text(toy_job.read_text().replace("seed: 3\n", "seed: 3\nseed: 4\n"))
    res = invoke(toy_plugins, "validate", toy_job)
    assert res.exit_code == 2
    line = one_error_line(res)
    assert f"{toy_job}:3:1:" in line and "'seed'" in line and "line 2" in line


def test_non_utf8_job_names_line_and_column(toy_plugins, tmp_path):
    job = tmp_path / "latin1.yaml"
    job.write_bytes(b"name: x\ndescription: Bl\xf6ck\n")
    res = invoke(toy_plugins, "run", job)
    assert res.exit_code == 2
    assert f"{job}:2:16:" in one_error_line(res)


@pytest.mark.parametrize("old, new, key", [
    ("seed: 3\n", "seed: 3\nplan: {clearance_mm: .inf}\n", "plan.clearance_mm"),
    ("      model: toy-arm\n", "      model: toy-arm\n      base: [.nan, 0, 0, 0]\n", "cell.robots[0].base[0]"),
    ("      model: toy-arm\n", "      model: toy-arm\n      base: [1.0e400, 0, 0, 0]\n", "cell.robots[0].base[0]"),
    ("    input: block.toy\n", "    input: block.toy\n    options: {scale: -.inf}\n", "stages[0].options.scale"),
])
def test_non_finite_numbers_in_a_job_are_refused_with_their_line(toy_plugins, toy_job, old, new, key):
    toy_job.write_text(toy_job.read_text().replace(old, new))
    res = invoke(toy_plugins, "validate", toy_job)
    assert res.exit_code == 2
    line = one_error_line(res)
    assert "finite number" in line and f"{toy_job}:" in line and key in line


@pytest.mark.parametrize("old, new, key", [
    ("    input: block.toy\n", "    input: block.toy\n    options: {scale: 'nan'}\n", "stages[0].options.scale"),
    ("      model: toy-arm\n", "      model: toy-arm\n      base: ['inf', 0, 0, 0]\n", "cell.robots[0].base[0]"),
])
def test_quoted_nan_in_options_and_cell_is_refused(toy_plugins, toy_job, old, new, key):
    toy_job.write_text(toy_job.read_text().replace(old, new))
    res = invoke(toy_plugins, "validate", toy_job)
    assert res.exit_code == 2
    line = one_error_line(res)
    assert key in line and "finite number" in line


@pytest.mark.parametrize("seed", ["-1", "true"])
def test_a_negative_or_boolean_seed_in_the_job_is_refused(toy_plugins, toy_job, seed):
    toy_job.write_text(toy_job.read_text().replace("seed: 3", f"seed: {seed}"))
    res = invoke(toy_plugins, "validate", toy_job)
    assert res.exit_code == 2
    assert ": seed: " in one_error_line(res)


def test_a_negative_seed_option_is_refused(toy_plugins, toy_job, tmp_path):
    res = invoke(toy_plugins, "run", toy_job, "--seed", "-1", "--out", tmp_path / "o")
    assert res.exit_code == 2 and "Traceback" not in res.output
    assert not (tmp_path / "o").exists()


def test_home_deg_with_the_wrong_count_is_found_by_validate(toy_plugins, toy_job):
    toy_job.write_text(toy_job.read_text().replace("      model: toy-arm\n",
                                                   "      model: toy-arm\n      home_deg: [0, 10]\n"))
    res = invoke(toy_plugins, "validate", toy_job)
    assert res.exit_code == 2
    line = one_error_line(res)
    assert "cell.robots[0].home_deg" in line and "1 joint" in line and "2" in line


def test_validate_json_reports_an_unreadable_job_as_json(toy_plugins, tmp_path):
    job = tmp_path / "list.yaml"
    job.write_text("- a\n- b\n")
    res = invoke(toy_plugins, "validate", job, "--json")
    assert res.exit_code == 2
    data = json.loads(res.stdout)
    assert data["valid"] is False and data["problems"][0]["line"] == 1
    assert "mapping" in data["problems"][0]["message"]


# ---------------------------------------------------------------------------------------
# inspect
# ---------------------------------------------------------------------------------------

def test_inspect_a_folder_with_a_reader_says_it_is_a_folder(toy_plugins, tmp_path):
    res = invoke(toy_plugins, "inspect", tmp_path, "--reader", "toy")
    assert res.exit_code == 2
    assert one_error_line(res).endswith(": is a folder, expected a CAD file")


# ---------------------------------------------------------------------------------------
# robot fk / ik
# ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("cmd, values, message", [
    ("fk", "nan,0,0,0,0,0", "'nan' is not a finite number"),
    ("fk", "0,0,-inf,0,0,0", "'-inf' is not a finite number"),
    ("fk", "0,,0,0,0,0,0", "value 2 is empty"),
    ("ik", "900,nan,200,180,0,30", "'nan' is not a finite number"),
])
def test_robot_commands_refuse_non_finite_and_empty_values(cmd, values, message):
    res = invoke(load_plugins(), "robot", cmd, "fanuc_m6ib", values)
    assert res.exit_code == 2
    assert message in one_error_line(res)


def test_ik_out_of_reach_is_not_an_internal_failure():
    res = invoke(load_plugins(), "robot", "ik", "fanuc_m6ib", "5000,0,0,0,0,0")
    assert res.exit_code == 2
    assert "out_of_reach" in one_error_line(res)


# ---------------------------------------------------------------------------------------
# plugin commands share the CLI's error policy
# ---------------------------------------------------------------------------------------

class CrashingCommandPlugin:
    @hookimpl
    def olp_register_commands(self, app):
        @app.command("crash")
        def crash() -> None:
            """Fails inside."""
            raise ZeroDivisionError("boom")

        group = typer.Typer()

        @group.command("deep")
        def deep(value: int = typer.Argument(...)) -> None:
            """Fails inside a group."""
            raise KeyError(value)

        app.add_typer(group, name="grp")


@pytest.fixture
def crashing_plugins():
    return load_plugins(entry_points=False, extra=[("crashing", CrashingCommandPlugin())])


@pytest.mark.parametrize("args", [("crash",), ("grp", "deep", "7")])
def test_a_crashing_plugin_command_is_one_internal_error_line(crashing_plugins, args):
    res = invoke(crashing_plugins, *args)
    assert res.exit_code == 1
    line = one_error_line(res)
    assert line.startswith("internal error:") and "--debug" in line
    res = invoke(crashing_plugins, "--debug", *args)
    assert res.exit_code == 1 and isinstance(res.exception, (ZeroDivisionError, KeyError))


# ---------------------------------------------------------------------------------------
# new-plugin
# ---------------------------------------------------------------------------------------

def test_new_plugin_into_a_file_exits_2_and_writes_nothing(toy_plugins, tmp_path):
    f = tmp_path / "f"
    f.write_text("x")
    res = invoke(toy_plugins, "new-plugin", "acme", "--dest", f)
    assert res.exit_code == 2
    assert str(f) in one_error_line(res)


def test_new_plugin_that_cannot_be_written_leaves_no_half_folder(toy_plugins, tmp_path, monkeypatch):
    import olp_core.scaffold as scaffold

    calls = {"n": 0}
    real = scaffold.Path.write_text

    def flaky(self, *a, **k):
        calls["n"] += 1
        if calls["n"] == 3:
            raise OSError(28, "No space left on device")
        return real(self, *a, **k)

    monkeypatch.setattr(scaffold.Path, "write_text", flaky)
    res = invoke(toy_plugins, "new-plugin", "acme", "--dest", tmp_path)
    assert res.exit_code == 2
    assert "No space left on device" in one_error_line(res)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("name", ["core", "tribon"])
def test_new_plugin_refuses_a_name_whose_package_exists(toy_plugins, tmp_path, name):
    res = invoke(toy_plugins, "new-plugin", name, "--dest", tmp_path)
    assert res.exit_code == 2
    assert f"olp_{name}" in one_error_line(res)
    assert list(tmp_path.iterdir()) == []


def test_a_gantry_span_given_backwards_is_named(toy_plugins, toy_job):
    toy_job.write_text(toy_job.read_text().replace(
        "cell:\n", "cell:\n  gantry: {span_x_mm: [9500, 0]}\n"))
    res = invoke(toy_plugins, "validate", toy_job)
    assert res.exit_code == 2
    assert "span_x_mm [9500.0, 0.0]: expected [min, max]" in one_error_line(res)


@pytest.mark.parametrize("command", ["validate", "run"])
def test_an_unknown_gantry_model_is_refused_at_its_line(toy_plugins, toy_job, tmp_path, command):
    # issue 13: 'gantry.model' was accepted and never read
    toy_job.write_text(toy_job.read_text().replace(
        "cell:\n", "cell:\n  gantry:\n    span_x_mm: [0, 9500]\n    model: frobnicator\n"))
    args = ["--out", tmp_path / "out"] if command == "run" else []
    res = invoke(toy_plugins, command, toy_job, *args)
    assert res.exit_code == 2
    line = toy_job.read_text().splitlines().index("    model: frobnicator") + 1
    assert f"{toy_job}:{line}: cell.gantry.model: unknown key" in one_error_line(res)
    assert not (tmp_path / "out").exists()


def test_a_job_that_is_a_device_a_fifo_or_huge_is_named_and_never_read(toy_plugins, tmp_path):
    # found after issue 13: `olp validate /dev/zero` and a FIFO as the job never returned
    # (/dev/zero was read until memory ran out)
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    huge = tmp_path / "huge.yaml"
    with open(huge, "wb") as fh:
        fh.truncate(5 << 20)
    for command in ("validate", "run"):
        for job, message in (("/dev/zero", "not a regular file (a character device): expected a job file (YAML)"),
                             (fifo, "not a regular file (a FIFO (named pipe)): expected a job file (YAML)"),
                             (huge, "file is 5.0 MB: at most 4.0 MB accepted for a job file (YAML) "
                                    "(docs/limits.md)"),
                             (tmp_path, "is a folder, expected a job file (YAML)"),
                             (tmp_path / "nope.yaml", "job file not found")):
            t0 = time.monotonic()
            res = invoke(toy_plugins, command, job)
            assert time.monotonic() - t0 < 5
            assert res.exit_code == 2, res.output
            assert one_error_line(res) == f"error: {job}: {message}"


def test_a_report_printed_to_a_full_disk_is_one_line_exit_2():
    # found after issue 13: `olp schema > /dev/full` was 'internal error: OSError', exit 1
    import subprocess
    import sys

    with open("/dev/full", "w") as full:
        p = subprocess.run([sys.executable, "-c", "from olp_core.cli import main; main()", "schema"], stdout=full,
                           stderr=subprocess.PIPE, text=True, timeout=60)
    assert p.returncode == 2
    assert p.stderr.splitlines() == ["error: cannot write (standard output): No space left on device"]


def test_a_closed_pipe_and_a_full_disk_inside_a_command(toy_plugins, tmp_path):
    import errno

    from olp_core.cli import Session, user_errors

    session = Session(lambda: toy_plugins)
    with pytest.raises(typer.Exit) as e:
        with user_errors(session):
            raise BrokenPipeError(errno.EPIPE, "Broken pipe")
    assert e.value.exit_code == 141  # quiet, as a tool killed by SIGPIPE (`olp inspect --json F | head -1`)
    with pytest.raises(typer.Exit) as e:
        with user_errors(session):
            raise OSError(errno.ENOSPC, "No space left on device", str(tmp_path / "x.png"))
    assert e.value.exit_code == 2
    with pytest.raises(typer.Exit) as e:
        with user_errors(session):
            raise OSError(errno.EIO, "Input/output error")
    assert e.value.exit_code == 1  # anything else from the OS is still an internal failure


def test_a_closed_pipe_ends_olp_quietly():
    import subprocess
    import sys

    p = subprocess.Popen([sys.executable, "-c", "import sys; from olp_core.cli import main; "
                          "sys.argv[0] = 'olp'; main()", "schema"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdout.close()  # the reader is gone before olp writes
    _, err = p.communicate(timeout=60)
    assert p.returncode == 141 and err == b""


def test_a_stage_input_that_is_a_device_a_fifo_or_a_folder_is_named_as_such(toy_plugins, toy_job, tmp_path):
    # found after issue 13: each was 'input file not found' (the list's FIFO finding, for a job's input)
    fifo = tmp_path / "pipe.toy"
    os.mkfifo(fifo)
    text = toy_job.read_text()
    line = next(k for k, t in enumerate(text.splitlines(), 1) if "input: block.toy" in t)
    for inp, message in (("/dev/zero", "not a regular file (a character device): expected an input file"),
                         (fifo, "not a regular file (a FIFO (named pipe)): expected an input file"),
                         (tmp_path, "is a folder, expected an input file")):
        toy_job.write_text(text.replace("input: block.toy", f"input: {inp}"))
        for command in ("validate", "run"):
            res = invoke(toy_plugins, command, toy_job)
            assert res.exit_code == 2, res.output
            assert one_error_line(res).endswith(f"{toy_job}:{line}: stages[0].input: input {inp}: {message}")
