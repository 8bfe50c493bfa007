"""``olp controller send dsme`` on hostile programs and folders: one line ``error: FILE:LINE: …``
on stderr, exit code 2, no traceback, nothing sent (the embedded emulator never starts)."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from olp_core.cli import build_app

POINTS = {"T01": "G52 1500.0 100.0 400.0", "T02": "G52 1500.0 100.0 250.0", "T03": "G52 1550.0 150.0 250.0",
          "T04": "G52 1600.0 100.0 250.0"}
PGM = ["RHOME V=050.0(%) HF=1", "GMOVJ T01 V=040.0(%) PL=0", "RMOVL T02 V=100.0 PL=0", "ARCON C01",
       "RMOVC T03 T04 V=006.0 PL=0", "ARCOF", "END"]
JOB_HEAD = [":ARC.job", "BLOCK b", "ROBOT R1", "PROGRAM ARC", "EXTENT 0.0 0.0 0.0 1.0 1.0 1.0",
            "PLACEMENT 0.0 0.0 0.0 0.0", "COND C01 A=200.0 V=24.0 S=6.0 W=0.0 PASS=1 KEY=- SRC=database", "END"]


def sections(pgm: list[str]) -> dict[str, list[str]]:
    return {"pgm": [":ARC.pgm"] + [f"{i:03d} {t}" for i, t in enumerate(pgm, 1)],
            "rpy": [":ARC.rpy"] + [f"{n} = 180 0 0 1 1" for n in POINTS],
            "rule": [":ARC.rule"] + [f"{n} {r}" for n, r in POINTS.items()]}


def write_standard(folder: Path, pgm: list[str]) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    for ext, lines in sections(pgm).items():
        (folder / f"ARC.{ext}").write_text("\n".join(lines) + "\n")
    return folder


def write_job(folder: Path, pgm: list[str], head: list[str] = JOB_HEAD) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    s = sections(pgm)
    (folder / "ARC.job").write_text("\n".join(head + s["pgm"] + s["rpy"] + s["rule"]) + "\n")
    return folder


def send(folder: Path):
    return CliRunner().invoke(build_app(), ["controller", "send", "dsme", str(folder), "--embedded"])


def one_error_line(res) -> str:
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output and res.stdout == ""
    (line,) = res.stderr.splitlines()
    return line


def with_line(k: int, text: str) -> list[str]:
    """The program with instruction ``k`` (1-based) replaced by ``text``."""
    return [text if i == k else t for i, t in enumerate(PGM, 1)]


def test_rmovc_with_zero_speed_is_one_line_naming_the_pgm_and_its_line(tmp_path):
    folder = write_standard(tmp_path / "progs", with_line(5, "RMOVC T03 T04 V=0 PL=0"))
    expected = f"error: {folder / 'ARC.pgm'}:6: RMOVC: speed must be positive, found V=0 mm/s"
    assert one_error_line(send(folder)) == expected


def test_rmovc_with_zero_speed_in_a_job_names_the_job_file_and_its_line(tmp_path):
    folder = write_job(tmp_path / "progs", with_line(5, "RMOVC T03 T04 V=0 PL=0"))
    # the .pgm section starts on line 9 of the job: instruction 005 is on line 14
    expected = f"error: {folder / 'ARC.job'}:14: RMOVC: speed must be positive, found V=0 mm/s"
    assert one_error_line(send(folder)) == expected


@pytest.mark.parametrize(("k", "text", "message"), [
    (3, "RMOVL T02 V=-5.0 PL=0", "RMOVL: speed must be positive, found V=-5 mm/s"),
    (3, "RMOVL T02 V000.0 PL=0", "RMOVL: speed must be positive, found V=0 mm/s"),
    (3, "RMOVL T02 V=" + "9" * 400 + " PL=0", "RMOVL: speed_mm_s is not a finite number"),
    (3, "RMOVL T02 V=100.0 PL=0 D-1.0", "RMOVL: dwell must be at least 0 s, found D-1"),
    (3, "RMOVL T02 V=100.0 PL=12", "RMOVL: positioning level must be 0-9, found PL=12"),
    (3, "RTOUCH V=0 X0 Y0 Z-1 L50 P00", "RTOUCH: speed must be positive, found V=0 mm/s"),
    (3, "RTOUCH V=10.0 X0 Y0 Z-1 L0 P00", "RTOUCH: search length must be positive, found 0.0"),
    (3, "RTOUCH V=10.0 X0 Y0 Z-1 L-20 P00", "RTOUCH: search length must be positive, found -20.0"),
    (3, "RIMOV V=0.0 x=0 y=0 z=10 CRD=BASE", "RIMOV: speed must be positive, found V=0 mm/s"),
    (2, "GMOVJ T01 V=000.0(%) PL=0", "GMOVJ: speed 0.0 % is outside 0 < V <= 100"),
    (4, "ARCON C01 A=0.0 V=24.0 S=6.0", "ARCON: A= must be positive, found 'A=0.0'"),
    (4, "ARCON C01 A=200.0 V=24.0 S=-6.0", "ARCON: S= must be positive, found 'S=-6.0'"),
    (4, "ARCON C01 A=200.0 V=24.0 S=6.0 W=-1.0", "ARCON: W= must be at least 0, found 'W=-1.0'"),
])
def test_speeds_distances_and_values_that_cannot_run_are_refused_at_their_line(tmp_path, k, text, message):
    folder = write_standard(tmp_path / "progs", with_line(k, text))
    line = one_error_line(send(folder))
    assert line.startswith(f"error: {folder / 'ARC.pgm'}:{k + 1}:") and line.endswith(message), line


def test_a_huge_coordinate_in_the_rule_file_is_refused(tmp_path):
    folder = write_standard(tmp_path / "progs", PGM)
    rule = folder / "ARC.rule"
    rule.write_text(rule.read_text().replace("1600.0 100.0 250.0", "1" * 400 + " 100.0 250.0"))
    line = one_error_line(send(folder))
    assert line.startswith(f"error: {rule}:5:9: expected a number (mm), found '1111") and "not a finite number" in line


@pytest.mark.parametrize(("head_line", "message"), [
    ("COND C01 A=200.0 V=24.0 S=0.0 W=0.0 PASS=1 KEY=- SRC=database", "COND: S= must be positive, found 0.0"),
    ("COND C01 A=200.0 V=24.0 S=6.0 W=0.0 PASS=0 KEY=- SRC=database", "COND: PASS= must be at least 1, found 0"),
])
def test_job_conditions_that_cannot_weld_are_refused(tmp_path, head_line, message):
    folder = write_job(tmp_path / "progs", PGM, JOB_HEAD[:6] + [head_line] + JOB_HEAD[7:])
    line = one_error_line(send(folder))
    assert line.startswith(f"error: {folder / 'ARC.job'}:7:") and line.endswith(message), line


def test_a_job_path_that_is_a_folder(tmp_path):
    folder = tmp_path / "progs"
    (folder / "X.job").mkdir(parents=True)
    assert one_error_line(send(folder)) == f"error: {folder / 'X.job'}: is a folder, not a program file"


def test_a_pgm_or_rpy_path_that_is_a_folder_and_a_missing_part(tmp_path):
    folder = tmp_path / "a"
    (folder / "ARC.pgm").mkdir(parents=True)
    assert one_error_line(send(folder)) == f"error: {folder / 'ARC.pgm'}: is a folder, not a program file"
    folder = write_standard(tmp_path / "b", PGM)
    (folder / "ARC.rpy").unlink()
    (folder / "ARC.rpy").mkdir()
    assert one_error_line(send(folder)) == f"error: {folder / 'ARC.rpy'}: is a folder, not a program file"
    folder = write_standard(tmp_path / "c", PGM)
    (folder / "ARC.rule").unlink()
    assert one_error_line(send(folder)) == f"error: {folder / 'ARC.rule'}: ARC.pgm has no ARC.rule beside it"


def test_program_dir_that_is_missing_or_a_file_and_a_block_that_is_a_folder(tmp_path):
    assert one_error_line(send(tmp_path / "nowhere")) == f"error: {tmp_path / 'nowhere'}: not a folder"
    (tmp_path / "f.pgm").write_text(":f.pgm\n")
    assert one_error_line(send(tmp_path / "f.pgm")) == f"error: {tmp_path / 'f.pgm'}: not a folder"
    folder = write_standard(tmp_path / "progs", PGM)
    (tmp_path / "blk").mkdir()
    res = CliRunner().invoke(build_app(), ["controller", "send", "dsme", str(folder), "--embedded",
                                           "--block", str(tmp_path / "blk")])
    assert one_error_line(res) == (f"error: {tmp_path / 'blk'}: is a folder, expected a block artifact "
                                   "(artifacts/arrange.json)")


def test_a_program_file_that_is_a_fifo_is_named_and_never_opened(tmp_path):
    # found after issue 13: a FIFO among the program files made `send` wait forever
    import os

    folder = write_standard(tmp_path / "progs", PGM)
    (folder / "ARC.rpy").unlink()
    os.mkfifo(folder / "ARC.rpy")
    assert one_error_line(send(folder)) == (f"error: {folder / 'ARC.rpy'}: not a regular file (a FIFO (named "
                                            "pipe)): expected a DSME program file")
    jobs = tmp_path / "jobs"
    jobs.mkdir()
    os.mkfifo(jobs / "A.job")
    assert one_error_line(send(jobs)) == (f"error: {jobs / 'A.job'}: not a regular file (a FIFO (named pipe)): "
                                          "expected a DSME program file")


def test_a_block_artifact_that_is_a_device_or_huge_is_refused_unread(tmp_path):
    folder = write_standard(tmp_path / "progs", PGM)
    huge = tmp_path / "read.json"
    with open(huge, "wb") as fh:
        fh.truncate(100 << 20)
    for block, message in (("/dev/zero", "not a regular file (a character device): expected a block artifact "
                                         "(artifacts/arrange.json)"),
                           (huge, "file is 100.0 MB: at most 64.0 MB accepted for a block artifact "
                                  "(artifacts/arrange.json) (docs/limits.md)")):
        res = CliRunner().invoke(build_app(), ["controller", "send", "dsme", str(folder), "--embedded",
                                               "--block", str(block)])
        assert one_error_line(res) == f"error: {block}: {message}"
