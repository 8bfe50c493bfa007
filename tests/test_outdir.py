"""The output folder through ``olp run``: recognised by its marker, never clobbering what is not
olp's, temporary folders of dead runs removed, a full or read-only disk reported in one line,
messages naming the user's folder (issue 13). Toy plugins of ``conftest.py``: milliseconds each."""

from __future__ import annotations

import errno
import json
import os
import pathlib
import subprocess

import pytest
from typer.testing import CliRunner

from olp_core import hookimpl
from olp_core.cli import build_app
from olp_core.errors import UserInputError
from olp_core.outdir import FORMAT, MARKER, _host, remove_stale_temporaries
from olp_core.stages import Sequencer

runner = CliRunner()


def invoke(plugins, *args):
    return runner.invoke(build_app(lambda: plugins), [str(a) for a in args])


def one_error_line(res) -> str:
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, res.output
    assert "Traceback" not in res.output
    return lines[0]


def tree(folder: pathlib.Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def temporaries(parent: pathlib.Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if ".tmp-" in p.name or ".old-" in p.name)


# ---------------------------------------------------------------------------------------
# the marker
# ---------------------------------------------------------------------------------------

def test_a_folder_with_a_summary_json_but_no_marker_is_refused_and_kept(toy_plugins, toy_job, tmp_path):
    d = tmp_path / "d"
    d.mkdir()
    (d / "summary.json").write_text("{}")
    (d / "precious.txt").write_text("x\n")
    res = invoke(toy_plugins, "run", toy_job, "--out", d)
    assert res.exit_code == 2
    line = one_error_line(res)
    assert line.startswith(f"error: {d}: the folder holds summary.json but no {MARKER}")
    assert "older than output format 1" in line
    assert tree(d) == {"precious.txt": b"x\n", "summary.json": b"{}"}


def test_a_run_writes_a_marker_naming_the_job_and_the_files_of_each_stage(toy_plugins, toy_job, tmp_path):
    out = tmp_path / "o"
    assert invoke(toy_plugins, "run", toy_job, "--out", out).exit_code == 0
    marker = json.loads((out / MARKER).read_text())
    assert marker["olp_output"] == FORMAT == 1 and marker["job"] == "toyjob"
    assert {s: r["use"] for s, r in marker["stages"].items()} == {
        "read": "toy", "arrange": "as-given", "classify": "toy", "sequence": "as-read", "plan": "standard",
        "write": "toy"}
    assert marker["stages"]["write"]["files"] == ["programs/block_R1.txt"]
    assert [marker["stages"][s]["files"] for s in ("read", "arrange", "classify", "sequence", "plan")] == [[]] * 5
    assert marker["other_files"] == ["manual_welding.csv", "manual_welding.md"]  # written by the core after the stages
    first = tree(out)
    assert invoke(toy_plugins, "run", toy_job, "--out", out).exit_code == 0
    second = tree(out)
    assert first.pop("summary.json") != b"" and second.pop("summary.json") != b""  # its timings differ
    assert second == first  # same inputs, same output, marker included


def test_an_olp_output_holding_a_file_olp_did_not_write_is_refused_and_kept(toy_plugins, toy_job, tmp_path):
    out = tmp_path / "o"
    assert invoke(toy_plugins, "run", toy_job, "--out", out).exit_code == 0
    (out / "programs" / "my-notes.txt").write_text("keep me\n")
    before = tree(out)
    for args in ((), ("--from", "sequence")):
        res = invoke(toy_plugins, "run", toy_job, "--out", out, *args)
        assert res.exit_code == 2
        line = one_error_line(res)
        assert "files olp did not write (programs/my-notes.txt)" in line and "would delete them" in line
        assert tree(out) == before


@pytest.mark.parametrize("marker, expected", [
    ('{"olp_output": 2, "job": "toyjob", "stages": {}}', "written by a newer olp (output format 2"),
    ('{"olp_output": 0, "job": "toyjob"}', "written by an older olp (output format 0"),
    ("not json at all", "not an olp output marker"),
    ('{"job": "toyjob"}', "no 'olp_output' format number"),
    ('{"olp_output": 1, "job": "toyjob", "stages": {"write": {"use": "toy", "files": ["../../etc/x"]}}}',
     "a path outside the folder"),
    # read in full before (a marker of gigabytes); now at most 4 MiB are read
    ('{"olp_output": 1, "job": "' + "x" * (5 << 20) + '"}', "larger than the 4 MiB a marker may have"),
])
def test_a_marker_olp_did_not_write_in_this_format_is_refused(toy_plugins, toy_job, tmp_path, marker, expected):
    out = tmp_path / "o"
    assert invoke(toy_plugins, "run", toy_job, "--out", out).exit_code == 0
    (out / MARKER).write_text(marker)
    before = tree(out)
    res = invoke(toy_plugins, "run", toy_job, "--out", out)
    assert res.exit_code == 2
    line = one_error_line(res)
    assert line.startswith(f"error: {out / MARKER}: ") and expected in line
    assert tree(out) == before


def test_a_symlinked_output_folder_replaces_the_folder_it_points_to_and_keeps_the_link(toy_plugins, toy_job,
                                                                                      tmp_path):
    real = tmp_path / "scratch" / "real"
    real.mkdir(parents=True)
    link = tmp_path / "out"
    link.symlink_to(real)
    assert invoke(toy_plugins, "run", toy_job, "--out", link).exit_code == 0
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert (real / "programs" / "block_R1.txt").is_file() and (real / MARKER).is_file()
    assert invoke(toy_plugins, "run", toy_job, "--out", link, "--from", "sequence").exit_code == 0
    assert link.is_symlink() and (real / "programs" / "block_R1.txt").is_file()
    assert temporaries(tmp_path) == [] and temporaries(real.parent) == []


def test_a_symlink_to_nothing_or_to_a_foreign_folder_is_refused(toy_plugins, toy_job, tmp_path):
    dangling = tmp_path / "dangling"
    dangling.symlink_to(tmp_path / "nowhere")
    res = invoke(toy_plugins, "run", toy_job, "--out", dangling)
    assert res.exit_code == 2 and "which does not exist" in one_error_line(res)
    assert not (tmp_path / "nowhere").exists()
    data = tmp_path / "data"
    data.mkdir()
    (data / "drawing.wld").write_text("precious\n")
    link = tmp_path / "link"
    link.symlink_to(data)
    res = invoke(toy_plugins, "run", toy_job, "--out", link)
    assert res.exit_code == 2 and "not an olp output folder" in one_error_line(res)
    assert tree(data) == {"drawing.wld": b"precious\n"} and link.is_symlink()


@pytest.mark.parametrize("where", ["job folder", "parent of the job folder", "the inputs through a link"])
def test_out_being_the_job_folder_or_a_parent_of_the_inputs_is_refused(toy_plugins, toy_job, tmp_path, where):
    target = {"job folder": tmp_path, "parent of the job folder": tmp_path.parent}.get(where)
    if target is None:
        target = tmp_path.parent / f"{tmp_path.name}-link"
        target.symlink_to(tmp_path)
    res = invoke(toy_plugins, "run", toy_job, "--out", target)
    assert res.exit_code == 2
    line = one_error_line(res)
    assert "holds this run's input" in line and str(target) in line
    assert toy_job.is_file() and (tmp_path / "block.toy").is_file()


# ---------------------------------------------------------------------------------------
# temporary folders of runs that died
# ---------------------------------------------------------------------------------------

def dead_pid() -> int:
    p = subprocess.Popen(["true"])
    p.wait()
    return p.pid


def test_temporary_folders_of_dead_runs_are_removed_by_the_next_run(toy_plugins, toy_job, tmp_path):
    out = tmp_path / "o"
    host = _host()
    dead = tmp_path / f".o.tmp-{host}-{dead_pid()}-abcd1234"
    live = tmp_path / f".o.tmp-{host}-{os.getppid()}-abcd1234"
    other_host = tmp_path / f".o.tmp-elsewhere_{host}-{dead_pid()}-abcd1234"
    other_target = tmp_path / f".p.tmp-{host}-{dead_pid()}-abcd1234"
    legacy_new, legacy_old = tmp_path / ".o.tmp-k2j4h5g6", tmp_path / ".o.tmp-a1b2c3d4"
    for d in (dead, live, other_host, other_target, legacy_new, legacy_old):
        (d / "dsme").mkdir(parents=True)
        (d / "dsme" / "half.pgm").write_text("half\n")
    os.utime(legacy_old, (0, 0))
    assert invoke(toy_plugins, "run", toy_job, "--out", out).exit_code == 0
    assert temporaries(tmp_path) == sorted(d.name for d in (live, other_host, other_target, legacy_new))


def test_a_run_killed_between_the_two_renames_gets_its_previous_output_back(toy_plugins, toy_job, tmp_path):
    out = tmp_path / "o"
    assert invoke(toy_plugins, "run", toy_job, "--out", out).exit_code == 0
    before = tree(out)
    parked = tmp_path / f".o.old-{_host()}-{dead_pid()}-abcd1234"
    os.replace(out, parked)  # what SIGKILL after the first rename leaves
    assert remove_stale_temporaries(out) == [parked]
    assert tree(out) == before and not parked.exists()


# ---------------------------------------------------------------------------------------
# a full disk, a read-only folder, messages naming the user's folder
# ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("code, text", [(errno.ENOSPC, "No space left on device"),
                                        (errno.EROFS, "Read-only file system"),
                                        (errno.EDQUOT, "Disk quota exceeded")])
def test_a_full_disk_while_a_stage_writes_is_one_line_and_leaves_the_previous_output(toy_plugins, toy_job, tmp_path,
                                                                                     monkeypatch, code, text):
    out = tmp_path / "o"
    assert invoke(toy_plugins, "run", toy_job, "--out", out).exit_code == 0
    before = tree(out)
    real_write = pathlib.Path.write_text

    def write_text(self, data, *a, **k):
        if self.name == "block_R1.txt":
            real_write(self, data[:3], *a, **k)  # half a program, then the disk is full
            raise OSError(code, os.strerror(code))  # as write() raises it: no file name
        return real_write(self, data, *a, **k)

    monkeypatch.setattr(pathlib.Path, "write_text", write_text)
    res = invoke(toy_plugins, "run", toy_job, "--out", out)
    assert res.exit_code == 2
    line = one_error_line(res)
    assert line == (f"error: {out}: cannot write the output in stage 'write' (toy, plugin 'toy'): {text} ({out}); "
                    "nothing was changed")
    assert tree(out) == before and temporaries(tmp_path) == []


def test_a_read_only_folder_when_the_output_moves_into_place_restores_the_previous_output(toy_plugins, toy_job,
                                                                                          tmp_path, monkeypatch):
    import olp_core.outdir as outdir

    out = tmp_path / "o"
    assert invoke(toy_plugins, "run", toy_job, "--out", out).exit_code == 0
    before = tree(out)
    real_replace = os.replace

    def replace(src, dst):
        if ".tmp-" in str(src):
            raise OSError(errno.EROFS, os.strerror(errno.EROFS), str(dst))
        return real_replace(src, dst)

    monkeypatch.setattr(outdir.os, "replace", replace)
    res = invoke(toy_plugins, "run", toy_job, "--out", out)
    assert res.exit_code == 2
    line = one_error_line(res)
    assert "cannot write the output: Read-only file system" in line and ".tmp-" not in line
    assert tree(out) == before and temporaries(tmp_path) == []


def test_a_stage_error_names_the_user_s_output_folder_not_the_temporary_one(toy_plugins, toy_job, tmp_path):
    class Picky(Sequencer):
        """Refuses a file it finds in its own output."""

        def run(self, inputs, ctx):
            p = ctx.output_path("sequence", "order.txt")
            p.write_text("W9\n")
            raise UserInputError(f"seam W9 of {p} is unknown", path=p, line=1)

    class P:
        @hookimpl
        def olp_register_sequencers(self, register):
            register("picky", Picky)

    toy_plugins.pm.register(P(), name="picky")
    toy_plugins._registry = None
    toy_job.write_text(toy_job.read_text().replace("use: as-read", "use: picky"))
    out = tmp_path / "o"
    res = invoke(toy_plugins, "run", toy_job, "--out", out)
    assert res.exit_code == 2
    order = out / "sequence" / "order.txt"
    assert one_error_line(res) == (f"error: stage 'sequence' (picky, plugin 'picky'): {order}:1: "
                                   f"seam W9 of {order} is unknown")
    assert not out.exists() and temporaries(tmp_path) == []


def test_a_folder_that_cannot_be_moved_into_place_is_one_line_and_restored(toy_plugins, toy_job, tmp_path,
                                                                           monkeypatch):
    import olp_core.outdir as outdir

    out = tmp_path / "o"
    assert invoke(toy_plugins, "run", toy_job, "--out", out).exit_code == 0
    before = tree(out)
    real_replace = os.replace

    def replace(src, dst):
        if ".tmp-" in str(src):
            raise OSError(errno.EBUSY, os.strerror(errno.EBUSY), str(dst))
        return real_replace(src, dst)

    monkeypatch.setattr(outdir.os, "replace", replace)
    res = invoke(toy_plugins, "run", toy_job, "--out", out)
    assert res.exit_code == 2
    assert one_error_line(res) == (f"error: {out}: cannot move the finished output into place: "
                                   f"Device or resource busy ({out}); nothing was changed")
    assert tree(out) == before and temporaries(tmp_path) == []


def test_a_signal_while_the_output_moves_into_place_waits_for_the_move(capfd):
    import signal

    from olp_core.errors import RunInterrupted
    from olp_core.output_faults import ExitOnSignals

    with pytest.raises(RunInterrupted) as exc:
        with ExitOnSignals("out/x") as guard:
            guard.hold()
            os.kill(os.getpid(), signal.SIGTERM)
            moved = True  # the handler ran (at the kill) without raising
            guard.release()
    assert moved and exc.value.code == 143 and exc.value.signal_name == "SIGTERM"
    assert capfd.readouterr().err == "olp: SIGTERM: stopping; the output out/x was already complete\n"
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL


def test_a_temporary_folder_that_cannot_be_made_is_named_as_the_user_s_folder(toy_plugins, toy_job, tmp_path,
                                                                             monkeypatch):
    # found after issue 13: `olp run JOB --out /proc/x` named '/proc/.x.tmp-HOST-PID-XXXX'
    import tempfile

    def refuse(prefix="", dir=None, **k):
        raise FileNotFoundError(2, "No such file or directory", os.path.join(dir, prefix + "abcd1234"))

    monkeypatch.setattr(tempfile, "mkdtemp", refuse)
    out = tmp_path / "x"
    res = invoke(toy_plugins, "run", toy_job, "--out", out)
    assert res.exit_code == 2
    assert one_error_line(res) == f"error: {out}: cannot create the output folder: No such file or directory ({out})"
