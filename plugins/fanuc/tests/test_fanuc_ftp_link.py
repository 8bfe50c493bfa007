"""The fanuc-ftp link against a loopback FTP server that behaves like the controller."""

from __future__ import annotations

import socket
import threading
import time

import pytest

from olp_core.context import StageContext
from olp_core.testing import link_inputs
from olp_core.domain import Cell, ProgramSet, RobotMount, WrittenProgram
from olp_core.errors import ControllerError
from olp_fanuc.ftp_link import FanucFtpLink, FtpUploader



def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


PROGRAM = "/PROG  A\r\n/ATTR\r\n/MN\r\n   1:  !hello ;\r\n/POS\r\n/END\r\n"


def _ctx(tmp_path, names):
    out = tmp_path / "out"
    (out / "fanuc").mkdir(parents=True)
    written = []
    for robot, name in names:
        (out / "fanuc" / f"{name}.LS").write_bytes(PROGRAM.replace("/PROG  A", f"/PROG  {name}").encode())
        written.append(WrittenProgram(robot=robot, name=name, files=[f"fanuc/{name}.LS"]))
    cell = Cell(robots=[RobotMount(name=r, model="fanuc_m6ib") for r, _ in names])
    return StageContext(cell=cell, out_dir=out), ProgramSet(writer="fanuc", neutral=[], written=written)


def test_uploads_into_md(tmp_path, controller_ftp):
    srv = controller_ftp()
    ctx, programs = _ctx(tmp_path, [("R1", "WELD_R1"), ("R2", "WELD_R2")])
    link = FanucFtpLink(FanucFtpLink.Options(port=srv.port, timeout_s=2.0))
    report = link.run(link_inputs(programs), ctx)
    assert [r.transferred for r in report.robots] == [True, True]
    assert report.endpoint == f"ftp://127.0.0.1:{srv.port}/md:"
    text = srv.file("WELD_R1.LS").read_text()
    assert text.replace("\r\n", "\n") == PROGRAM.replace("/PROG  A", "/PROG  WELD_R1").replace("\r\n", "\n")
    assert srv.stored == ["WELD_R1.LS", "WELD_R2.LS"]
    assert ctx.warnings == []


def test_user_and_password_from_the_environment(tmp_path, controller_ftp, monkeypatch):
    srv = controller_ftp()
    ctx, programs = _ctx(tmp_path, [("R1", "P1")])
    monkeypatch.setenv("OLP_TEST_FTP_PW", "fanuc")
    link = FanucFtpLink(FanucFtpLink.Options(port=srv.port, user="robot", password_env="OLP_TEST_FTP_PW"))
    assert link.run(link_inputs(programs), ctx).robots[0].transferred
    bad = FanucFtpLink(FanucFtpLink.Options(port=srv.port, user="robot", password="nope", attempts=1))
    with pytest.raises(ControllerError, match="login refused for user 'robot'.*530"):
        bad.run(link_inputs(programs), ctx)


def test_refusals_55x_are_reported_clearly_and_not_retried(tmp_path, controller_ftp):
    srv = controller_ftp(protected={"LOCKED.LS"}, busy={"RUNNING.LS"})
    ctx, programs = _ctx(tmp_path, [("R1", "LOCKED"), ("R2", "RUNNING"), ("R3", "FREE")])
    link = FanucFtpLink(FanucFtpLink.Options(port=srv.port, attempts=3, backoff_s=0.01))
    report = link.run(link_inputs(programs), ctx)
    r1, r2, r3 = report.robots
    assert not r1.transferred and "550" in r1.errors[0] and "write protected" in r1.errors[0]
    assert not r2.transferred and "553" in r2.errors[0] and "in use" in r2.errors[0]
    assert "refused the program" in r1.errors[0]
    assert r3.transferred and not r3.errors
    assert r1.extra["attempts"] == 1 and r2.extra["attempts"] == 1  # a refusal is final
    assert report.extra["retry_waits_s"] == []
    assert len(ctx.warnings) == 2 and all(f"127.0.0.1:{srv.port}" in w for w in ctx.warnings)
    assert not srv.file("LOCKED.LS").exists() and srv.file("FREE.LS").exists()


def test_retries_with_backoff_until_the_controller_is_up(tmp_path, controller_ftp):
    port = free_port()
    waits = []

    def sleep(w):  # the controller comes up during the second wait
        waits.append(w)
        if len(waits) == 2:
            controller_ftp(port=port)

    up = FtpUploader("127.0.0.1", port, timeout_s=2.0, attempts=4, backoff_s=0.05, backoff_max_s=0.08, sleep=sleep)
    up.connect()
    res = up.store_text("LATE.LS", PROGRAM)
    up.close()
    assert res.ok and waits == [0.05, 0.08]  # doubled, capped


def test_a_controller_that_never_answers(tmp_path):
    lsock = socket.socket()
    lsock.bind(("127.0.0.1", 0))
    lsock.listen(4)
    held = []
    stop = threading.Event()

    def accept():  # accepts connections and never sends the 220 banner
        lsock.settimeout(0.05)
        while not stop.is_set():
            try:
                held.append(lsock.accept()[0])
            except OSError:
                pass

    t = threading.Thread(target=accept, daemon=True)
    t.start()
    try:
        up = FtpUploader("127.0.0.1", lsock.getsockname()[1], timeout_s=0.3, attempts=2, backoff_s=0.01)
        t0 = time.monotonic()
        with pytest.raises(ControllerError, match="no answer after 2 attempts.*timed out"):
            up.connect()
        assert time.monotonic() - t0 < 3.0
    finally:
        stop.set()
        t.join()
        for c in held:
            c.close()
        lsock.close()


def test_connection_refused_names_the_endpoint():
    port = free_port()
    up = FtpUploader("127.0.0.1", port, timeout_s=0.5, attempts=2, backoff_s=0.0, sleep=lambda w: None)
    with pytest.raises(ControllerError, match=f"ftp://127.0.0.1:{port}/md:: no answer after 2 attempts"):
        up.connect()
