"""Programs executed by the emulator over loopback sockets: traces, errors with their
line, concurrency without crosstalk, touch sensing, stop and streaming."""

from __future__ import annotations

import time

import numpy as np
import pytest

from olp_core.domain.cell import Gantry, RobotMount, Zone
from olp_dsme_controller import protocol as P
from olp_dsme_controller.client import ControllerReplyError, DsmeClient
from olp_dsme_controller.collision_probe import RunCollisionProbe
from olp_dsme_controller.controller import RobotController
from olp_dsme_controller.runtime import ProgramRuntimeError
from olp_dsme_controller.server import BackgroundEmulator
from olp_dsme_controller.touch import BlockWorld, Deviation

GANTRY = Gantry(span_x_mm=(0.0, 6000.0), span_y_mm=(-2500.0, 2500.0), span_z_mm=(1500.0, 3500.0))
MOUNTS = [RobotMount(name="R1", model="dsme_gantry_robot", gantry=True, zone=Zone(x_min_mm=0.0, x_max_mm=3000.0)),
          RobotMount(name="R2", model="dsme_gantry_robot", gantry=True, zone=Zone(x_min_mm=3000.0, x_max_mm=6000.0))]


def program(name: str, lines: list[str], points: dict[str, tuple[str, str]]) -> dict[str, bytes]:
    """A standard program: instructions (numbered here), points name → (rpy, rule)."""
    pgm = [f":{name}.pgm"] + [f"{i:03d} {text}" for i, text in enumerate(lines, start=1)]
    rpy = [f":{name}.rpy"] + [f"{n} = {r} 1 1" for n, (r, _) in points.items()]
    rule = [f":{name}.rule"] + [f"{n} {u}" for n, (_, u) in points.items()]
    return {"pgm": "\n".join(pgm).encode() + b"\n", "rpy": "\n".join(rpy).encode() + b"\n",
            "rule": "\n".join(rule).encode() + b"\n"}


DOWN = "180 0 0"  # torch pointing straight down


def controller_with(clearance_mm):
    """A controller factory whose collision check holds ``clearance_mm``."""
    return lambda mount, gantry: RobotController.for_mount(mount, gantry, clearance_mm=clearance_mm)


def weld_program(name: str, x0: float) -> dict[str, bytes]:
    """Home, travel, approach, a 150 mm weld at 15 mm/s along +x from x0, retreat."""
    return program(name, [
        "RHOME V=050.0(%) HF=1", "GMOVJ T01 V=040.0(%) PL=0", "RMOVL T02 V=100.0 PL=0", "ARCON C01",
        "RMOVL T03 V=015.0 PL=0", "ARCOF", "RMOVL T04 V=100.0 PL=0", "END"],
        {"T01": (DOWN, f"G52 {x0:.1f} 100.0 400.0"), "T02": (DOWN, f"G52 {x0:.1f} 100.0 250.0"),
         "T03": (DOWN, f"G52 {x0 + 150:.1f} 100.0 250.0"), "T04": (DOWN, f"G52 {x0 + 150:.1f} 100.0 400.0")})


@pytest.fixture
def emu():
    with BackgroundEmulator(MOUNTS, gantry=GANTRY, speed=0) as e:
        yield e


def run(c: DsmeClient, robot: str, name: str, parts: dict[str, bytes]) -> tuple[dict, dict]:
    c.load_program(robot, name, parts)
    c.start(robot, speed=0)
    st = c.wait_done(robot, timeout_s=60)
    return st, c.trace(robot)


def test_weld_program_runs_and_its_trace_ends_on_the_last_point(emu):
    with DsmeClient(emu.host, emu.port) as c:
        st, tr = run(c, "R1", "W1", weld_program("W1", 1500.0))
    assert st["state"] == "done" and st["error"] is None and st["lines_executed"] == 8
    n = len(tr["positions"])
    assert st["cycle_time_s"] == pytest.approx((n - 1) * 0.016)
    assert tr["dt_s"] == 0.016 and tr["joint_names"][:4] == ["gantry_x", "gantry_y", "gantry_z", "gantry_r"]
    tcp = np.array(tr["tcp"])
    assert np.allclose(tcp[-1, :3], (1650.0, 100.0, 400.0), atol=1e-6)
    # the model's home, gantry x clamped into the zone less the checker's zone margin (450 mm)
    assert np.allclose(tcp[0, :3], (965.0 + 450.0, 0.0, 710.0), atol=1e-6)
    # the arc is on exactly while the 150 mm weld runs at 15 mm/s: a trapezoid of
    # T = L/v + v/a = 10 s + 15/2000 s = 10.0075 s, i.e. 2002 ticks of 5 ms: the seam is
    # planned like the checker plans it, the gantry holds at the seam's station and the arm
    # alone welds at the TCP's 2000 mm/s²
    arc = np.array(tr["arc_on"])
    weld_s = arc.sum() * 0.016
    assert abs(weld_s - (10.0 + 15.0 / 2000.0)) <= 0.016
    assert st["report"]["arc_time_s"] == pytest.approx(2002 * 0.005, abs=1e-6)
    assert np.ptp(np.array(tr["positions"])[arc][:, :4], axis=0).max() < 1e-9  # the gantry stands still
    on = tcp[arc]
    assert np.allclose(on[:, 1:3], (100.0, 250.0), atol=1e-6)  # a straight weld line
    assert np.all(np.diff(on[:, 0]) >= -1e-9)
    # every line number in the trace is an instruction line of the .pgm (file lines 2..9)
    assert set(tr["line"]) <= set(range(2, 10)) and tr["line"][-1] == 9


def test_two_robots_run_at_once_without_crosstalk(emu):
    a, b = weld_program("WA", 1500.0), weld_program("WB", 4200.0)
    with DsmeClient(emu.host, emu.port) as c:
        _, alone_a = run(c, "R1", "WA", a)
        _, alone_b = run(c, "R2", "WB", b)
        c.load_program("R1", "WA", a)
        c.load_program("R2", "WB", b)
        c.start("R1", speed=0)
        c.start("R2", speed=0)
        both = c.status()
        st_a, st_b = c.wait_done("R1"), c.wait_done("R2")
        tr_a, tr_b = c.trace("R1"), c.trace("R2")
    assert [r["state"] for r in both["robots"]].count("running") >= 1
    assert st_a["state"] == st_b["state"] == "done"
    # each concurrent trace equals the same program run alone, sample for sample
    for key in ("positions", "tcp", "arc_on", "line"):
        assert tr_a[key] == alone_a[key]
        assert tr_b[key] == alone_b[key]
    assert np.allclose(np.array(tr_b["tcp"])[-1, :3], (4350.0, 100.0, 400.0), atol=1e-6)
    assert np.array(tr_b["positions"])[:, 0].min() >= 3000.0 - 1e-9  # R2 never leaves its zone


def test_undefined_teaching_point_is_rejected_with_its_line(emu):
    parts = program("BAD", ["RHOME V=030.0(%) HF=1", "GETP P01 0 0 0 CRD=BASE", "GMOVJ T01 V=030.0(%) PL=0"],
                    {"T02": (DOWN, "G52 1500.0 0.0 300.0")})
    with DsmeClient(emu.host, emu.port) as c:
        with pytest.raises(ControllerReplyError) as e:
            c.load_program("R1", "BAD", parts)
        assert e.value.code == P.E_PROGRAM and e.value.line == 4 and e.value.file == "BAD.pgm"
        assert "undefined teaching point T01" in str(e.value)
        assert c.status("R1")["state"] == "idle"  # nothing loaded; the server answers
        with pytest.raises(ControllerReplyError) as e:  # an unknown instruction: the parser's line and column
            c.load_program("R1", "BAD", program("BAD", ["RHOME V=030.0(%) HF=1", "RJUMP T02"],
                                                {"T02": (DOWN, "G52 1500.0 0.0 300.0")}))
        assert e.value.code == P.E_PROGRAM and (e.value.line, e.value.reply["column"]) == (3, 5)
        assert c.ping()["type"] == "pong"


@pytest.mark.parametrize("rule, code", [("G52 9000.0 0.0 300.0", "unreachable"),  # 6 m beyond R1's zone
                                        ("G52 1500.0 0.0 -2500.0", "unreachable")])  # below the reach
def test_unreachable_point_stops_the_program_at_its_line(emu, rule, code):
    parts = program("FAR", ["RHOME V=030.0(%) HF=1", "GMOVJ T01 V=030.0(%) PL=0", "RMOVL T02 V=050.0 PL=0"],
                    {"T01": (DOWN, "G52 1500.0 0.0 300.0"), "T02": (DOWN, rule)})
    with DsmeClient(emu.host, emu.port) as c:
        st, tr = run(c, "R1", "FAR", parts)
        assert st["state"] == "error" and st["error"]["code"] == code
        assert st["error"]["line"] == 4 and st["error"]["instruction"] == 3 and st["error"]["file"] == "FAR.pgm"
        assert st["lines_executed"] == 2
        # the trace stops where the robot stopped: at T01
        assert np.allclose(np.array(tr["tcp"])[-1, :3], (1500.0, 0.0, 300.0), atol=1e-6)
        assert c.ping()["type"] == "pong"
        st, _ = run(c, "R1", "W1", weld_program("W1", 1500.0))  # and it runs the next program
        assert st["state"] == "done"


def block_world(deviation: Deviation | None = None) -> BlockWorld:
    """A base plate (top at z=0) and a web standing on it (face at y=200), in {W}."""
    import trimesh

    base = trimesh.creation.box((3000.0, 2000.0, 12.0))
    base.apply_translation((1500.0, 0.0, -6.0))
    web = trimesh.creation.box((3000.0, 12.0, 300.0))
    web.apply_translation((1500.0, 206.0, 150.0))
    meshes = [(n, np.asarray(m.vertices), np.asarray(m.faces)) for n, m in (("base", base), ("web", web))]
    return BlockWorld(meshes, (0.0, 0.0, 0.0, 0.0), deviation)


FILLET = "180 -45 90"  # a 45° fillet torch aimed at the web/base corner (+y side)


def touch_program(approach_z: float = 450.0) -> dict[str, bytes]:
    """The touch group of a horizontal fillet: touch the web along +y, back off, touch the
    base along −z, then move to the A52 weld start (which follows the touch shift)."""
    return program("TCH", [
        "RHOME V=050.0(%) HF=1", "PSET P00 0 0 0", "GMOVJ T01 V=040.0(%) PL=0", "RMOVL T02 V=080.0 PL=0",
        "RTOUCH V=035.0 X0 Y1 Z0 L100 P00", "RIMOV V=030.0 x=0 y=-10 z=0 CRD=BASE",
        "RTOUCH V=035.0 X0 Y0 Z-1 L100 P00", "RMOVL T03 V=080.0 PL=0", "END"],
        {"T01": (FILLET, f"G52 1500.0 100.0 {approach_z:.1f}"),
         # the touch start, an A52 point whose reference p1 is the web/base corner (1500, 200, 0)
         "T02": (FILLET, f"A52 1500.0 200.0 0.0 1500.0 150.0 40.0 {np.hypot(50.0, 40.0):.4f}"),
         "T03": (FILLET, "A52 1500.0 196.0 4.0 1500.0 150.0 40.0 0.0")})


@pytest.mark.parametrize("dev", [(2.7, -1.8, 3.1), (-4.0, 3.5, -2.2)])
def test_touch_sensing_finds_the_injected_block_offset(dev):
    world = block_world(Deviation(*dev))
    with BackgroundEmulator(MOUNTS[:1], gantry=GANTRY, speed=0, world=world) as emu:
        with DsmeClient(emu.host, emu.port) as c:
            st, tr = run(c, "R1", "TCH", touch_program())
    assert st["state"] == "done", st["error"]
    touches = st["report"]["touches"]
    assert [t["direction"] for t in touches] == [[0.0, 1.0, 0.0], [0.0, 0.0, -1.0]]
    # planned contacts: the web face y=200 from y=150 (50 mm); the base top z=0 from z=40
    assert [t["nominal_mm"] for t in touches] == pytest.approx([50.0, 40.0], abs=1e-6)
    found = np.array(st["report"]["registers"]["P00"])
    injected = np.array([0.0, dev[1], dev[2]])  # a touch along y and one along z see dy, dz
    assert np.all(np.abs(found - injected) <= 0.5)
    assert np.allclose(found, injected, atol=1e-6)  # exact: plane plates, axis-aligned touches
    for t in touches:  # δ against the A52 reference equals the injected offset and the CAD difference
        assert t["reference"] == "a52"
        assert t["deviation_mm"] == pytest.approx(t["injected_mm"], abs=1e-6)
        assert t["deviation_mm"] == pytest.approx(t["cad_deviation_mm"], abs=1e-6)
    # the A52 weld start followed the shift: the corner point moved with the block
    end = np.array(tr["tcp"])[-1, :3]
    assert np.allclose(end, np.array([1500.0, 196.0, 4.0]) + injected, atol=1e-6)


def test_collision_with_the_block_stops_the_program_at_its_line():
    """An approach point too low makes the joint move swing the torch through the web."""
    with BackgroundEmulator(MOUNTS[:1], gantry=GANTRY, speed=0, world=block_world(),
                            controller_factory=controller_with(0)) as emu:  # contacts only
        with DsmeClient(emu.host, emu.port) as c:
            st, _ = run(c, "R1", "TCH", touch_program(approach_z=150.0))
            assert st["state"] == "error" and st["error"]["code"] == "collision"
            assert st["error"]["line"] == 4 and "touches plate web" in st["error"]["message"]
            st, _ = run(c, "R1", "TCH", touch_program())  # the server stays up; a sound program runs
            assert st["state"] == "done"


def test_clearances_stop_the_program_where_a_body_comes_nearer():
    """The touch program keeps the default clearances (it runs to END in the tests above);
    asking the gas nozzle for 8 mm stops it where the nozzle passes the web nearer, with
    the distance; with a sensing clearance of 1 mm for the nozzle the touch search (line 6)
    passes and the program stops at line 9; the too-low approach is stopped at its line by
    the torch body's 10 mm."""
    with BackgroundEmulator(MOUNTS[:1], gantry=GANTRY, speed=0, world=block_world(),
                            controller_factory=controller_with({"gas_nozzle": 8.0})) as emu:
        with DsmeClient(emu.host, emu.port) as c:
            st, _ = run(c, "R1", "TCH", touch_program())
    assert st["state"] == "error" and st["error"]["code"] == "collision"
    assert (st["error"]["line"], st["error"]["message"]) == \
        (6, "collision: R1/torch is 5.5 mm from plate web (needs 8 mm)")
    with BackgroundEmulator(MOUNTS[:1], gantry=GANTRY, speed=0, world=block_world(),
                            controller_factory=controller_with({"gas_nozzle": 8.0,
                                                                "gas_nozzle_sensing": 1.0})) as emu:
        with DsmeClient(emu.host, emu.port) as c:
            st, _ = run(c, "R1", "TCH", touch_program())
    assert st["state"] == "error" and st["error"]["code"] == "collision" and st["error"]["line"] == 9
    assert st["error"]["message"].endswith("(needs 8 mm)")
    with BackgroundEmulator(MOUNTS[:1], gantry=GANTRY, speed=0, world=block_world()) as emu:
        with DsmeClient(emu.host, emu.port) as c:
            st, _ = run(c, "R1", "TCH", touch_program(approach_z=150.0))
    assert (st["error"]["line"], st["error"]["message"]) == \
        (4, "collision: R1/torch is 3.3 mm from plate web (needs 10 mm)")


def test_touch_without_a_plate_in_reach_stops_with_the_line():
    world = block_world(Deviation(0.0, 150.0, 0.0))  # the web stands 150 mm farther than drawn
    with BackgroundEmulator(MOUNTS[:1], gantry=GANTRY, speed=0, world=world) as emu:
        with DsmeClient(emu.host, emu.port) as c:
            st, _ = run(c, "R1", "TCH", touch_program())
    assert st["state"] == "error" and st["error"]["code"] == "touch" and st["error"]["line"] == 6


def test_block_transfer_then_touch_over_the_wire():
    from olp_core.domain import Block, BlockGeometry, Mesh
    from olp_core.domain.cell import Placement
    from olp_dsme_controller.touch import block_json

    w = block_world()
    block = Block(name="B", geometry=BlockGeometry(meshes=[
        Mesh(name=n, vertices=[tuple(map(float, p)) for p in v], faces=[tuple(map(int, f)) for f in fc])
        for n, v, fc in w.meshes]))
    with BackgroundEmulator(MOUNTS[:1], gantry=GANTRY, speed=0) as emu:
        with DsmeClient(emu.host, emu.port) as c:
            st, _ = run(c, "R1", "TCH", touch_program())
            assert st["error"]["code"] == "touch"  # no geometry yet: the emulator says so
            loaded = c.load_block("B", block_json(block, Placement(), Deviation(1.0, 2.0, -1.5)))
            assert (loaded["meshes"], loaded["triangles"]) == (2, 24)
            st, _ = run(c, "R1", "TCH", touch_program())
            assert st["state"] == "done"
            assert st["report"]["registers"]["P00"] == pytest.approx([0.0, 2.0, -1.5], abs=1e-6)
            c.set_deviation(0.0, -3.0, 0.0)
            st, _ = run(c, "R1", "TCH", touch_program())
            assert st["report"]["registers"]["P00"] == pytest.approx([0.0, -3.0, 0.0], abs=1e-6)


def test_stop_ends_a_real_time_run_and_streaming_is_paced_at_16_ms(emu):
    with DsmeClient(emu.host, emu.port) as c:
        c.load_program("R1", "W1", weld_program("W1", 1500.0))
        c.subscribe("R1")
        t0 = time.monotonic()
        c.start("R1", speed=1.0)
        states = []
        while len(states) < 40:
            m = c.receive(timeout_s=2.0)
            if m["type"] == "state":
                states.append((time.monotonic(), m))
        stopped = c.stop("R1")
        took = time.monotonic() - t0
        assert stopped["state"] == "stopped"
        assert stopped["samples"] < 1000  # the full program is ~20 s = 1250 samples
        ks = [m["k"] for _, m in states]
        assert ks == list(range(ks[0], ks[0] + 40))
        assert [m["t_s"] for _, m in states] == pytest.approx([k * 0.016 for k in ks])
        assert took >= 39 * 0.016 * 0.9  # paced like the real controller, not as fast as possible
        assert all(len(m["joints"]) == 10 and len(m["tcp"]) == 6 for _, m in states)
        deadline = time.monotonic() + 3.0
        while not any(e["type"] == "done" for e in c.events):  # the run's end is announced
            assert time.monotonic() < deadline
            try:
                c.events.append(c.receive(timeout_s=0.5))
            except Exception:  # noqa: BLE001 - keep waiting until the deadline
                pass
        assert [e["state"] for e in c.events if e["type"] == "done"] == ["stopped"]


def test_a_subscriber_joining_after_a_run_gets_the_next_run_from_its_first_sample(emu):
    with DsmeClient(emu.host, emu.port) as c:
        first, _ = run(c, "R1", "W1", weld_program("W1", 1500.0))
        c.subscribe("R1")
        started = c.start("R1", speed=0)
        states, done = [], None
        deadline = time.monotonic() + 30.0
        while done is None and time.monotonic() < deadline:
            m = c.receive(timeout_s=5.0)
            if m["type"] == "state":
                states.append(m)
            elif m["type"] == "done":
                done = m
    assert done is not None and done["run"] == started["run"] and done["state"] == "done"
    assert {m["run"] for m in states} == {started["run"]} and states[0]["k"] == 0
    assert len(states) + done["dropped"] == first["samples"]  # every sample sent or counted as skipped


def _execute(mode: str, clearance_mm, approach_z: float):
    c = RobotController.for_mount(MOUNTS[0], GANTRY, collision=mode, clearance_mm=clearance_mm)
    ex = c.execute(c.program_from_parts("TCH", touch_program(approach_z)), world=block_world())
    samples, error = [], None
    try:
        for s in ex:
            samples.append(s)
    except ProgramRuntimeError as exc:
        error = (exc.code, exc.line, exc.message)
    return samples, ex.report(), error


def _every_due_sample(monkeypatch):
    """Switch both collision-check shortcuts off: every due sample is asked with issues_at."""
    calls = {"n": 0}
    check = RunCollisionProbe.check

    def counted(self, run, q):
        calls["n"] += 1
        return check(self, run, q)

    def none_free(self, run, q_due):
        return [False if f is not None else None for f in proven_free(self, run, q_due)]

    proven_free = RunCollisionProbe.proven_free
    monkeypatch.setattr(RunCollisionProbe, "proven_free", none_free)
    monkeypatch.setattr(RunCollisionProbe, "settled", staticmethod(lambda run: False))
    monkeypatch.setattr(RunCollisionProbe, "check", counted)
    return calls


@pytest.mark.parametrize("mode", ["report", "stop"])
@pytest.mark.parametrize("clearance_mm, approach_z", [({"gas_nozzle": 8.0}, 450.0), (None, 150.0), (0, 150.0)])
def test_collision_check_shortcuts_change_nothing(monkeypatch, mode, clearance_mm, approach_z):
    """The due samples the bounds prove free and (report mode) the rest of a line already
    reported are not asked; with both shortcuts off the run is the same."""
    calls = {"n": 0}
    check = RunCollisionProbe.check

    def counted(self, run, q):
        calls["n"] += 1
        return check(self, run, q)

    monkeypatch.setattr(RunCollisionProbe, "check", counted)
    fast = _execute(mode, clearance_mm, approach_z)
    asked_fast = calls["n"]
    monkeypatch.undo()
    every = _every_due_sample(monkeypatch)
    slow = _execute(mode, clearance_mm, approach_z)
    assert fast == slow  # the same samples (joints, TCP, arc, line), report and error
    assert every["n"] > asked_fast  # the shortcuts skipped some exact queries
    samples, report, error = fast
    if mode == "report":
        assert error is None and report["collisions"], report
        lines = [c["line"] for c in report["collisions"]]
        assert lines == sorted(set(lines))  # the first collision of each line, in order
    else:
        assert error is not None and error[0] == "collision" and not report["collisions"]


def test_a_run_in_a_forked_worker_is_the_run_in_its_thread():
    """Unpaced runs execute in forked worker processes by default; the samples (joints,
    TCP, arc, line), the report and the error are those of the run in the channel's thread."""
    from olp_dsme_controller.server import worker

    assert worker.fork_available()
    out = {}
    for processes in (True, False):
        with BackgroundEmulator(MOUNTS, gantry=GANTRY, speed=0, world=block_world(), processes=processes,
                                controller_factory=controller_with({"gas_nozzle": 8.0})) as e:
            with DsmeClient(e.host, e.port) as c:
                got = [run(c, "R1", "TCH", touch_program()), run(c, "R1", "TCH", touch_program(approach_z=150.0)),
                       run(c, "R2", "W2", weld_program("W2", 4200.0))]
        out[processes] = [({k: v for k, v in st.items() if k not in ("run", "id")},
                           {k: v for k, v in tr.items() if k not in ("run", "id")})
                          for st, tr in got]
    assert out[True] == out[False]
    (touch, trace), (low, _), (weld, _) = out[True]
    assert touch["state"] == low["state"] == "error" and weld["state"] == "done"
    assert len(trace["positions"]) > worker.BATCH  # several batches from the worker
    assert touch["error"]["line"] == 6 and low["error"]["line"] == 4


def test_stop_reaches_a_run_in_a_forked_worker():
    with BackgroundEmulator(MOUNTS[:1], gantry=GANTRY, speed=0) as e:
        with DsmeClient(e.host, e.port) as c:
            c.load_program("R1", "W1", weld_program("W1", 1500.0))
            c.start("R1", speed=0)
            st = c.stop("R1")
            assert st["state"] in ("stopped", "done")
            done = c.wait_done("R1", timeout_s=30)
            assert done["state"] == st["state"] and done["samples"] == len(c.trace("R1")["positions"])
            full, _ = run(c, "R1", "W1", weld_program("W1", 1500.0))
            assert full["state"] == "done" and (st["state"] == "done" or done["samples"] < full["samples"])


def test_a_trace_of_some_fields_is_those_lists_of_the_whole_trace(emu):
    with DsmeClient(emu.host, emu.port) as c:
        st, whole = run(c, "R1", "W1", weld_program("W1", 1500.0))
        some = c.trace("R1", fields=("line", "positions", "arc_on"))
        assert set(some) == set(whole) - {"tcp"} and len(some["positions"]) == st["samples"] > 1000
        assert all(some[k] == whole[k] for k in some)
        assert c.trace("R1", fields=["tcp"])["tcp"] == whole["tcp"]
        with pytest.raises(ValueError):
            c.trace("R1", fields=["speed"])
        with pytest.raises(ControllerReplyError) as err:
            c.request({"type": "trace", "robot": "R1", "fields": ["tcp", "speed"]})
        assert err.value.code == P.E_BAD_MESSAGE


def test_a_binary_trace_is_the_decimal_one(emu):
    with DsmeClient(emu.host, emu.port) as c:
        _, whole = run(c, "R1", "W1", weld_program("W1", 1500.0))
        fast = c.trace("R1", fields=("positions", "arc_on", "line"), binary=True)
        assert fast["positions"] == whole["positions"] and fast["line"] == whole["line"]
        part = c.request({"type": "trace", "robot": "R1", "binary": True, "count": 7})
        assert "positions" not in part and len(part["positions_f64"]) == 4 * -(-7 * 10 * 8 // 3)
