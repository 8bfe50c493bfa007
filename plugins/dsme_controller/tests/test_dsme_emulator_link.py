"""The ``link`` stage (embedded emulator and remote controller) and the CLI commands."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from olp_core.context import StageContext
from olp_core.testing import link_inputs
from olp_core.domain import Block, BlockGeometry, Mesh, ProgramSet, WrittenProgram
from olp_core.domain.cell import Cell, Gantry, Placement, RobotMount, Zone
from olp_core.errors import ControllerError
from olp_core.motion.io import read_trajectory
from olp_core.plugins import load_plugins
from olp_dsme_controller.link import DsmeControllerLink

CELL = Cell(gantry=Gantry(span_x_mm=(0.0, 6000.0), span_y_mm=(-2500.0, 2500.0), span_z_mm=(1500.0, 3500.0)),
            robots=[RobotMount(name="R1", model="dsme_gantry_robot", gantry=True,
                               zone=Zone(x_min_mm=0.0, x_max_mm=3000.0)),
                    RobotMount(name="R2", model="dsme_gantry_robot", gantry=True,
                               zone=Zone(x_min_mm=3000.0, x_max_mm=6000.0))],
            placement=Placement(x_mm=0.0, y_mm=0.0, z_mm=0.0))


def write_program(folder: Path, name: str, x0: float, *, bad: bool = False) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    pts = {"T01": f"G52 {x0:.1f} 100.0 400.0", "T02": f"G52 {x0:.1f} 100.0 250.0",
           "T03": f"G52 {x0 + 100:.1f} 100.0 250.0"}
    pgm = ["RHOME V=050.0(%) HF=1", "GMOVJ T01 V=040.0(%) PL=0", "RMOVL T02 V=100.0 PL=0", "ARCON C01",
           "RMOVL T03 V=020.0 PL=0", "ARCOF", "RMOVL T09 V=100.0 PL=0" if bad else "RMOVJ T01 V=040.0(%) PL=0",
           "END"]
    texts = {"pgm": [f":{name}.pgm"] + [f"{i:03d} {t}" for i, t in enumerate(pgm, 1)],
             "rpy": [f":{name}.rpy"] + [f"{n} = 180 0 0 1 1" for n in pts],
             "rule": [f":{name}.rule"] + [f"{n} {r}" for n, r in pts.items()]}
    out = []
    for ext, lines in texts.items():
        p = folder / f"{name}.{ext}"
        p.write_text("\n".join(lines) + "\n")
        out.append(p)
    return out


def context(out: Path) -> StageContext:
    return StageContext(cell=CELL, out_dir=out, plugins=load_plugins())


def plate_block() -> Block:
    plate = Mesh(name="base", vertices=[(0, -1000, 0), (6000, -1000, 0), (6000, 1000, 0), (0, 1000, 0)],
                 faces=[(0, 1, 2), (0, 2, 3)])
    return Block(name="plate", geometry=BlockGeometry(meshes=[plate]))


def program_set(ctx: StageContext, bad_r2: bool = False) -> ProgramSet:
    written = []
    for robot, x0 in (("R1", 1500.0), ("R2", 4200.0)):
        files = write_program(ctx.out_dir / "dsme", f"P_{robot}", x0, bad=bad_r2 and robot == "R2")
        written.append(WrittenProgram(robot=robot, name=f"P_{robot}", files=[ctx.relative(f) for f in files]))
    return ProgramSet(writer="dsme", neutral=[], written=written)


def test_link_runs_every_robot_on_an_embedded_emulator_and_writes_traces(tmp_path):
    runs = []
    for k in range(2):
        ctx = context(tmp_path / f"run{k}")
        report = DsmeControllerLink().run(link_inputs(program_set(ctx), plate_block()), ctx)
        runs.append((ctx, report))
    ctx, report = runs[0]
    assert report.link == "dsme" and re.fullmatch(r"127\.0\.0\.1:\d+", report.endpoint)
    assert report.extra["embedded_emulator"] is True and report.extra["block"]["triangles"] == 2
    assert [r.robot for r in report.robots] == ["R1", "R2"]
    for r in report.robots:
        assert r.transferred and r.executed and not r.errors and r.lines_executed == 8
        assert r.trace_file == f"link/{r.robot}.trace.npz"
        traj = read_trajectory(ctx.out_dir / r.trace_file)
        assert traj.robot == r.robot and traj.model == "dsme_gantry_robot" and traj.dt_s == 0.016
        assert traj.joint_units == ["mm"] * 3 + ["deg"] * 7
        assert r.cycle_time_s == pytest.approx(traj.duration_s)
        assert len(traj.arc_on) == len(traj.positions) == len(traj.line) == r.extra["samples"]
        assert sum(traj.arc_on) * 0.016 == pytest.approx(100.0 / 20.0 + 20.0 / 1000.0, abs=0.02)
        # the joint values are those of the controller rounded to 1e-6, stored exactly
        assert np.array_equal(traj.positions, np.round(traj.positions, 6))
    # same inputs, byte-identical traces (the port differs, the execution does not)
    for r in report.robots:
        assert (runs[0][0].out_dir / r.trace_file).read_bytes() == (runs[1][0].out_dir / r.trace_file).read_bytes()


def test_link_reports_a_program_error_with_its_line_and_runs_the_others(tmp_path):
    ctx = context(tmp_path)
    report = DsmeControllerLink().run(link_inputs(program_set(ctx, bad_r2=True), plate_block()), ctx)
    r1, r2 = report.robots
    assert r1.executed and not r1.errors
    assert not r2.transferred and not r2.executed and r2.trace_file is None
    assert r2.errors == ["controller refused (program): P_R2.pgm:8: RMOVL: undefined teaching point T09 "
                         "(no entry in P_R2.rule or P_R2.rpy)"]
    assert any("P_R2.pgm:8" in w for w in ctx.warnings)


def test_link_to_a_controller_that_never_answers_fails_clearly(tmp_path):
    import socket

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    ctx = context(tmp_path)
    link = DsmeControllerLink(DsmeControllerLink.Options(host="127.0.0.1", port=port, connect_attempts=3,
                                                         backoff_s=0.05, timeout_s=0.5))
    t0 = time.monotonic()
    with pytest.raises(ControllerError, match=rf"127\.0\.0\.1:{port} never answered \(3 attempts"):
        link.run(link_inputs(program_set(ctx), plate_block()), ctx)
    assert time.monotonic() - t0 < 3.0


def test_link_options_reject_unknown_keys():
    from pydantic import ValidationError

    with pytest.raises(ValidationError):
        DsmeControllerLink.Options(hots="x")
    assert DsmeControllerLink.Options().collision == "report"


# --------------------------------------------------------------------------------------
# commands
# --------------------------------------------------------------------------------------


def test_send_dsme_command_prints_cycle_time_lines_and_errors(tmp_path):
    import typer
    from typer.testing import CliRunner

    from olp_dsme_controller.commands import add_commands

    app = typer.Typer()

    @app.callback()
    def _root() -> None:
        """root"""

    add_commands(app)
    write_program(tmp_path / "progs", "ONE", 1500.0)
    res = CliRunner().invoke(app, ["controller", "send", "dsme", str(tmp_path / "progs"), "--embedded", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    (r,) = out["robots"]
    assert (r["robot"], r["program"], r["state"], r["lines_executed"], r["errors"]) == ("R1", "ONE", "done", 8, [])
    assert r["cycle_time_s"] > 5.0
    write_program(tmp_path / "bad", "TWO", 1500.0, bad=True)
    res = CliRunner().invoke(app, ["controller", "send", "dsme", str(tmp_path / "bad"), "--embedded"])
    assert res.exit_code == 2 and "TWO.pgm:8" in res.output
    res = CliRunner().invoke(app, ["controller", "send", "dsme", str(tmp_path / "nowhere"), "--embedded"])
    assert res.exit_code == 2


def test_commands_share_the_controller_group_with_other_plugins():
    import typer
    from typer.testing import CliRunner

    from olp_core.commands import command_group as group
    from olp_dsme_controller.commands import add_commands

    app = typer.Typer()

    @app.callback()
    def _root() -> None:
        """root"""

    send = group(group(app, "controller", "controllers"), "send", "send programs")

    @send.command("fanuc")
    def fanuc() -> None:
        """Send FANUC programs."""

    add_commands(app)
    # one 'controller' group, shared; 'dsme' is the plugin's own (olp dsme vision)
    assert [g.name for g in app.registered_groups] == ["controller", "dsme"]
    out = CliRunner().invoke(app, ["controller", "send", "--help"]).output
    assert "fanuc" in out and "dsme" in out


def test_serve_dsme_listens_on_loopback_and_answers(tmp_path):
    from olp_dsme_controller.client import DsmeClient

    proc = subprocess.Popen([sys.executable, "-c", "from olp_core.cli import main; main()", "controller", "serve",
                             "dsme", "--port", "0", "--robots", "R1,R2", "--speed", "0"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        m = re.search(r"listening on 127\.0\.0\.1:(\d+); robots: R1 \(dsme_gantry_robot\), R2", line)
        assert m, line + proc.stderr.read() if proc.poll() is not None else line
        with DsmeClient("127.0.0.1", int(m.group(1)), timeout_s=5.0) as c:
            assert [r["name"] for r in c.server_hello["robots"]] == ["R1", "R2"]
            write_program(tmp_path, "SRV", 1500.0)
            parts = {e: (tmp_path / f"SRV.{e}").read_bytes() for e in ("pgm", "rpy", "rule")}
            c.load_program("R2", "SRV", parts)
            assert c.status("R2")["state"] == "loaded"
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def shelf_block() -> Block:
    """The base plate and a shelf at z = 300 mm over x 1000…2000 mm: R1's program (x 1500 mm)
    goes down from z 400 to 250 mm through it, R2's (x 4200 mm) does not."""
    base = plate_block().geometry.meshes[0]
    shelf = Mesh(name="shelf", vertices=[(1000, -500, 300), (2000, -500, 300), (2000, 500, 300), (1000, 500, 300)],
                 faces=[(0, 1, 2), (0, 2, 3)])
    return Block(name="shelf", geometry=BlockGeometry(meshes=[base, shelf]))


def test_link_counts_the_collisions_it_reports_and_the_run_status_reads_them(tmp_path):
    from olp_core.run_status import run_status

    ctx = context(tmp_path / "report")
    report = DsmeControllerLink().run(link_inputs(program_set(ctx), shelf_block()), ctx)  # default: report
    r1, r2 = report.robots
    assert r1.executed and r1.lines_executed == 8 and r1.collisions >= 1 and r1.collisions == \
        len(r1.extra["collisions"]) and "shelf" in r1.extra["collisions"][0]["detail"]
    assert r2.executed and r2.collisions == 0
    status = run_status(None, report, allow_issues=False)
    assert status["ok"] is False and status["exit_code"] == 3
    assert status["problems"]["robots"] == {"R1": {"controller_stopped": 0, "controller_errors": 0,
                                                   "controller_collisions": r1.collisions, "not_transferred": 0}}
    ctx = context(tmp_path / "stop")
    report = DsmeControllerLink(DsmeControllerLink.Options(collision="stop")).run(
        link_inputs(program_set(ctx), shelf_block()), ctx)
    r1, r2 = report.robots
    assert not r1.executed and r1.collisions == 0 and r1.lines_executed < 8
    assert r1.errors and r1.errors[0].startswith("P_R1.pgm:") and "collision" in r1.errors[0]
    status = run_status(None, report, allow_issues=True)
    assert status["ok"] is False and status["exit_code"] == 0
    assert status["problems"]["robots"]["R1"]["controller_stopped"] == 1
