"""The controller link under faults: peers that never answer, drop the connection, trickle,
do not read, answer wrongly, or restart under a run. Each gives a ControllerError within its
timeout, never a hang or a traceback. Loopback only; every fake peer stops on its own."""

from __future__ import annotations

import base64
import socket
import struct
import threading
import time
from pathlib import Path
from typing import Callable

import pytest

from olp_core.context import StageContext
from olp_core.stages import LinkInputs
from olp_core.testing import link_inputs
from olp_core.domain import Block, BlockGeometry, Mesh, ProgramSet, WrittenProgram
from olp_core.domain.cell import Cell, Gantry, Placement, RobotMount, Zone
from olp_core.errors import ControllerError
from olp_core.plugins import load_plugins
from olp_dsme_controller import protocol as P
from olp_dsme_controller.client import ControllerReplyError, DsmeClient
from olp_dsme_controller.server import BackgroundEmulator

PARTS = {"pgm": b":X.pgm\n001 END\n", "rpy": b":X.rpy\n", "rule": b":X.rule\n"}


class FakeController:
    """A listening socket on 127.0.0.1 whose every connection is handled by ``behaviour(conn)``
    in a thread. Stops (listener closed, threads joined) when the block ends."""

    def __init__(self, behaviour: Callable[["Peer"], None]) -> None:
        self.behaviour = behaviour
        self.listener = socket.create_server(("127.0.0.1", 0))
        self.listener.settimeout(0.1)
        self.port = self.listener.getsockname()[1]
        self.stop = threading.Event()
        self.connections = 0
        self._threads: list[threading.Thread] = []
        self._acceptor = threading.Thread(target=self._accept, daemon=True)

    def _accept(self) -> None:
        while not self.stop.is_set():
            try:
                sock, _ = self.listener.accept()
            except (socket.timeout, OSError):
                continue
            self.connections += 1
            t = threading.Thread(target=self._serve, args=(Peer(sock, self.stop, self.connections),), daemon=True)
            t.start()
            self._threads.append(t)

    def _serve(self, peer: "Peer") -> None:
        try:
            self.behaviour(peer)
        except Exception:  # noqa: BLE001 - a client that left early ends the fake's script
            pass
        finally:
            peer.sock.close()

    def __enter__(self) -> "FakeController":
        self._acceptor.start()
        return self

    def __exit__(self, *exc) -> None:
        self.stop.set()
        self._acceptor.join(5)
        for t in self._threads:
            t.join(5)
        self.listener.close()


class Peer:
    """One accepted connection of the fake controller: read frames, write bytes."""

    def __init__(self, sock: socket.socket, stop: threading.Event, number: int) -> None:
        self.sock, self.stop, self.number = sock, stop, number
        self.buf = P.FrameBuffer(P.MAX_FRAME_BYTES << 6)
        sock.settimeout(0.1)

    def next(self, timeout_s: float = 5.0) -> dict | None:
        """The next frame from the client; None when it closed or the timeout passed."""
        end = time.monotonic() + timeout_s
        while not self.stop.is_set() and time.monotonic() < end:
            if (m := self.buf.next_message()) is not None:
                return m
            try:
                data = self.sock.recv(1 << 16)
            except socket.timeout:
                continue
            if not data:
                return None
            self.buf.feed(data)
        return None

    def send(self, msg: dict) -> None:
        self.sock.sendall(P.encode_frame(msg))

    def greet(self) -> dict | None:
        """Answer the client's hello; the hello."""
        hello = self.next()
        if hello is not None:
            self.send({"type": "hello", "id": hello.get("id"), "protocol": P.PROTOCOL, "robots": []})
        return hello

    def linger(self, seconds: float = 5.0) -> None:
        """Read and ignore everything for ``seconds`` (or until the client closes)."""
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0 and self.next(left) is not None:
            pass


def client(port: int, timeout_s: float = 1.0, attempts: int = 1) -> DsmeClient:
    return DsmeClient("127.0.0.1", port, timeout_s=timeout_s, connect_attempts=attempts, backoff_s=0.05,
                      backoff_max_s=0.1)


def timed(fn: Callable[[], object]) -> tuple[ControllerError, float]:
    """The ControllerError ``fn`` raises and the seconds it took to raise it."""
    t0 = time.monotonic()
    with pytest.raises(ControllerError) as e:
        fn()
    return e.value, time.monotonic() - t0


# ----------------------------------------------------------------------------------------


def test_a_controller_that_accepts_but_never_answers():
    with FakeController(lambda p: p.linger()) as fake:
        err, took = timed(lambda: client(fake.port, timeout_s=0.5, attempts=2).connect())
    assert f"127.0.0.1:{fake.port} never answered (2 attempts" in str(err)
    assert "did not answer within 0.5 s (waiting for the reply to 'hello')" in str(err)
    assert took < 2.5


@pytest.mark.parametrize("reset", [False, True])
def test_a_controller_that_drops_the_connection_mid_request(reset):
    def behaviour(p: Peer) -> None:
        p.greet()
        p.next()  # the ping
        if reset:
            p.sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))

    with FakeController(behaviour) as fake:
        c = client(fake.port)
        c.connect()
        err, took = timed(c.ping)
    assert f"127.0.0.1:{fake.port}" in str(err) and "while we waited for the reply to 'ping'" in str(err)
    assert ("closed the connection" in str(err)) or ("lost the connection" in str(err))
    assert took < 1.0
    with pytest.raises(ControllerError, match="not connected"):
        c.ping()  # the client knows it lost the connection


def test_a_controller_that_trickles_its_reply_is_cut_at_the_deadline():
    def behaviour(p: Peer) -> None:
        p.greet()
        ping = p.next()
        for b in P.encode_frame({"type": "pong", "id": ping["id"]}):
            if p.stop.wait(0.3):
                return
            p.sock.sendall(bytes([b]))

    with FakeController(behaviour) as fake:
        c = client(fake.port, timeout_s=1.0)
        c.connect()
        err, took = timed(c.ping)
        c.close()
    assert "did not answer within 1 s (waiting for the reply to 'ping')" in str(err)
    assert 0.9 <= took < 1.6


def test_a_controller_that_does_not_read_cannot_block_a_send():
    def behaviour(p: Peer) -> None:
        p.greet()
        p.stop.wait(10)  # reads nothing more

    with FakeController(behaviour) as fake:
        c = client(fake.port, timeout_s=1.0)
        c.connect()
        err, took = timed(lambda: c.send_raw(b"x" * (64 << 20)))
    assert "did not take our data within 1 s (it does not read)" in str(err)
    assert took < 3.0


@pytest.mark.parametrize("reply, expected", [
    (lambda rid: P.encode_frame({"type": "status", "id": rid}), "answered 'status', expected pong"),
    (lambda rid: b"HTTP/1.1 400 Bad Request\r\n\r\n", "sent a bad frame while we waited for the reply to 'ping'"),
    (lambda rid: P.HEADER.pack(P.MAGIC, 9) + b"not json!", "sent a bad frame"),
    (lambda rid: P.HEADER.pack(P.MAGIC, 2 << 20), "exceeds the limit"),
])
def test_a_controller_that_answers_wrongly(reply, expected):
    def behaviour(p: Peer) -> None:
        p.greet()
        ping = p.next()
        p.sock.sendall(reply(ping["id"]))
        p.linger(2.0)

    with FakeController(behaviour) as fake:
        c = client(fake.port)
        c.connect()
        err, took = timed(c.ping)
        c.close()
    assert expected in str(err) and not isinstance(err, ControllerReplyError)
    assert took < 1.0


def test_replies_without_their_promised_fields_are_errors_not_key_errors():
    def behaviour(p: Peer) -> None:
        p.greet()
        while (m := p.next(3.0)) is not None:
            if m["type"] == "load_begin":
                p.send({"type": "ack", "id": m["id"]})
            elif m["type"] == "load_end":
                p.send({"type": "loaded", "id": m["id"], "name": "X"})  # no sha256, no lines
            elif m["type"] == "status":
                p.send({"type": "status", "id": m["id"], "robot": "R1"})  # no state
            elif m["type"] == "trace":
                p.send({"type": "trace_part", "id": m["id"], "robot": "R1", "model": "m", "dt_s": 0.016,
                        "joint_names": [], "state": "done", "run": 1, "total": 10**15, "positions": [[0.0]],
                        "tcp": [], "arc_on": [], "line": []})

    with FakeController(behaviour) as fake:
        c = client(fake.port)
        c.connect()
        err, _ = timed(lambda: c.load_program("R1", "X", PARTS))
        assert "answered 'loaded' without 'sha256'" in str(err)
        err, _ = timed(lambda: c.status("R1"))
        assert "answered 'status' without 'state'" in str(err)
        err, _ = timed(lambda: c.trace("R1"))
        assert "lists of different lengths or more than 12000000 samples" in str(err)
        c.close()


def test_a_refused_transfer_stops_the_client_before_every_chunk_is_sent():
    """An error to the first chunk ends the transfer early: the client reads it between
    chunks instead of sending all 196 chunks and load_end first."""
    seen: list[str] = []

    def behaviour(p: Peer) -> None:
        p.greet()
        begin = p.next()
        p.send({"type": "ack", "id": begin["id"]})
        chunk = p.next()
        p.send(P.error_message(P.E_TRANSFER, "transfer discarded", request=chunk))
        while (m := p.next(1.0)) is not None:
            seen.append(m["type"])

    with FakeController(behaviour) as fake:
        c = client(fake.port, timeout_s=2.0)
        c.connect()
        parts = {**PARTS, "pgm": b":X.pgm\n" + b"001 END\n" * 1_200_000}  # 196 chunks
        with pytest.raises(ControllerReplyError) as e:
            c.load_program("R1", "X", parts)
        c.close()
    assert e.value.code == P.E_TRANSFER
    assert "load_end" not in seen and len(seen) < 100, (len(seen), seen[-1:])


def test_a_busy_controller_is_retried_with_backoff():
    def behaviour(p: Peer) -> None:
        if p.number == 1:  # the first connection finds every slot taken
            p.next()
            p.send(P.error_message(P.E_BUSY, "too many connections (limit 16)"))
            return
        p.greet()
        p.linger(2.0)

    with FakeController(behaviour) as fake:
        c = client(fake.port, attempts=3)
        assert c.connect()["type"] == "hello" and c.attempts_used == 2
        c.close()


# -- a real emulator restarted under a run ------------------------------------------------

CELL = Cell(gantry=Gantry(span_x_mm=(0.0, 6000.0), span_y_mm=(-2500.0, 2500.0), span_z_mm=(1500.0, 3500.0)),
            robots=[RobotMount(name="R1", model="dsme_gantry_robot", gantry=True,
                               zone=Zone(x_min_mm=0.0, x_max_mm=3000.0)),
                    RobotMount(name="R2", model="dsme_gantry_robot", gantry=True,
                               zone=Zone(x_min_mm=3000.0, x_max_mm=6000.0))],
            placement=Placement(x_mm=0.0, y_mm=0.0, z_mm=0.0))


def slow_program() -> dict[str, bytes]:
    """Home and a 1000 mm travel at 20 mm/s: about 50 s of robot time."""
    return {"pgm": b":SLOW.pgm\n001 RHOME V=050.0(%) HF=1\n002 GMOVJ T01 V=040.0(%) PL=0\n"
                   b"003 RMOVL T02 V=020.0 PL=0\n004 END\n",
            "rpy": b":SLOW.rpy\nT01 = 180 0 0 1 1\nT02 = 180 0 0 1 1\n",
            "rule": b":SLOW.rule\nT01 G52 1000.0 0.0 400.0\nT02 G52 2000.0 0.0 400.0\n"}


def test_a_controller_restarted_mid_run_is_reported_and_the_new_one_is_idle():
    first = BackgroundEmulator(list(CELL.robots), gantry=CELL.gantry, speed=1.0).start()
    port = first.port
    c = client(port, timeout_s=3.0)
    c.connect()
    c.load_program("R1", "SLOW", slow_program())
    c.start("R1", speed=1.0)
    restart = threading.Timer(0.5, first.stop)
    restart.start()
    try:
        err, took = timed(lambda: c.wait_done("R1", timeout_s=60))
    finally:
        restart.join()
        first.stop()
    assert f"127.0.0.1:{port}" in str(err) and "the reply to 'status'" in str(err)
    assert took < 5.0
    with BackgroundEmulator(list(CELL.robots), gantry=CELL.gantry, port=port, speed=0) as second:
        with client(second.port, timeout_s=3.0, attempts=3) as again:
            assert again.status("R1")["state"] == "idle"  # the restart lost the program and its run


def link_job(out: Path) -> tuple[StageContext, LinkInputs]:
    """A stage context on CELL, and the link's inputs: a base plate and the slow program
    written for R1 and R2."""
    plate = Mesh(name="base", vertices=[(0, -1000, 0), (6000, -1000, 0), (6000, 1000, 0), (0, 1000, 0)],
                 faces=[(0, 1, 2), (0, 2, 3)])
    ctx = StageContext(cell=CELL, out_dir=out, plugins=load_plugins())
    block = Block(name="plate", geometry=BlockGeometry(meshes=[plate]))
    written = []
    for robot, dx in (("R1", 0.0), ("R2", 3000.0)):
        files = []
        for ext, text in slow_program().items():
            text = text.decode().replace(":SLOW", f":P_{robot}")
            for x in ("1000.0", "2000.0"):
                text = text.replace(f"G52 {x}", f"G52 {float(x) + dx:.1f}")
            path = out / "dsme" / f"P_{robot}.{ext}"
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
            files.append(ctx.relative(path))
        written.append(WrittenProgram(robot=robot, name=f"P_{robot}", files=files))
    return ctx, link_inputs(ProgramSet(writer="dsme", neutral=[], written=written), block)


def test_the_link_stage_reports_a_controller_that_goes_away_mid_run(tmp_path: Path):
    from olp_dsme_controller.link import DsmeControllerLink

    ctx, programs = link_job(tmp_path)
    emu = BackgroundEmulator(list(CELL.robots), gantry=CELL.gantry, speed=1.0).start()
    link = DsmeControllerLink(DsmeControllerLink.Options(host="127.0.0.1", port=emu.port, timeout_s=3.0,
                                                         connect_attempts=1, speed=1.0))
    gone = threading.Timer(1.0, emu.stop)
    gone.start()
    try:
        err, took = timed(lambda: link.run(programs, ctx))
    finally:
        gone.join()
        emu.stop()
    assert type(err) is ControllerError and f"127.0.0.1:{emu.port}" in str(err)
    assert took < 8.0


@pytest.mark.parametrize("f64, expected", [("not base64!", "not base64 rows of 2 float64"),
                                           (base64.b64encode(b"\0" * 24).decode(), "not base64 rows of 2 float64"),
                                           (base64.b64encode(struct.pack("<2d", 1.0, float("nan"))).decode(),
                                            "not finite")])
def test_binary_trace_positions_that_are_not_float_rows_are_errors(f64, expected):
    def behaviour(p: Peer) -> None:
        p.greet()
        while (m := p.next(3.0)) is not None:
            if m["type"] == "trace":
                p.send({"type": "trace_part", "id": m["id"], "robot": "R1", "model": "m", "dt_s": 0.016,
                        "joint_names": ["a", "b"], "state": "done", "run": 1, "total": 1, "positions_f64": f64,
                        "arc_on": [False], "line": [1]})

    with FakeController(behaviour) as fake:
        c = client(fake.port)
        c.connect()
        err, _ = timed(lambda: c.trace("R1", fields=("positions", "arc_on", "line"), binary=True))
        assert isinstance(err, ControllerError) and expected in str(err)
        c.close()
