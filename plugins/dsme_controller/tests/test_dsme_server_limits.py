"""The emulator's bounds: commits off the event loop, program size and transfer memory limits,
hostile JSON, bounded deviations, the handshake timeout and connection slots. Loopback only,
bounded loops, every server stopped by its context manager (or terminated)."""

from __future__ import annotations

import json
import re
import socket
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from olp_core.domain.cell import Gantry, RobotMount, Zone
from olp_dsme_controller import protocol as P
from olp_dsme_controller.client import ControllerReplyError, DsmeClient
from olp_dsme_controller.server import BackgroundEmulator, EmulatorServer, ServerLimits
from olp_dsme_controller.server.limits import MAX_BLOCK_BYTES, MAX_PROGRAM_BYTES
from olp_dsme_controller.touch import BlockWorld, Deviation

GANTRY = Gantry(span_x_mm=(0.0, 6000.0), span_y_mm=(-2500.0, 2500.0), span_z_mm=(1500.0, 3500.0))
R1 = RobotMount(name="R1", model="dsme_gantry_robot", gantry=True, zone=Zone(x_min_mm=0.0, x_max_mm=3000.0))


def big_program(n: int, name: str = "BIG") -> dict[str, bytes]:
    """A valid program of ``n`` RMOVL lines over ``n`` teaching points (about 83 bytes per point)."""
    pgm = [f":{name}.pgm", "000001 RHOME V=030.0(%) HF=1"]
    rpy, rule = [f":{name}.rpy"], [f":{name}.rule"]
    for i in range(1, n + 1):
        pgm.append(f"{i + 1:06d} RMOVL T{i:06d} V=050.0 PL=0")
        rpy.append(f"T{i:06d} = 180 0 0 1 1")
        rule.append(f"T{i:06d} G52 {1500 + i % 100}.0 0.0 800.0")
    pgm.append(f"{n + 2:06d} END")
    return {k: ("\n".join(v) + "\n").encode() for k, v in (("pgm", pgm), ("rpy", rpy), ("rule", rule))}


def hello() -> bytes:
    return P.encode_frame({"type": "hello", "protocol": P.PROTOCOL})


def frames_until_close(s: socket.socket, timeout_s: float = 4.0) -> list[dict]:
    """Every frame until the server closes the connection (or the timeout)."""
    buf, out = P.FrameBuffer(), []
    end = time.monotonic() + timeout_s
    s.settimeout(0.2)
    while time.monotonic() < end:
        try:
            data = s.recv(65536)
        except socket.timeout:
            continue
        except OSError:
            break
        if not data:
            break
        buf.feed(data)
        while (m := buf.next_message()) is not None:
            out.append(m)
    return out


def frames(s: socket.socket, count: int, timeout_s: float = 4.0) -> list[dict]:
    """The next ``count`` frames."""
    buf, out = P.FrameBuffer(), []
    end = time.monotonic() + timeout_s
    s.settimeout(0.2)
    while len(out) < count and time.monotonic() < end:
        try:
            data = s.recv(65536)
        except socket.timeout:
            continue
        if not data:
            break
        buf.feed(data)
        while (m := buf.next_message()) is not None:
            out.append(m)
    return out


def raw_frame(payload: bytes) -> bytes:
    return P.HEADER.pack(P.MAGIC, len(payload)) + payload


# -- heavy work off the event loop; program size ---------------------------------------------


def test_a_program_commit_does_not_stall_other_clients():
    """While a 1.9 MiB program (just under the limit, ~2 s of parsing) commits, a new client's
    handshake and ping are answered at once; before, they waited for the whole parse."""
    parts = big_program(24_000)
    size = sum(map(len, parts.values()))
    assert 1.8 * 2**20 < size < MAX_PROGRAM_BYTES
    with BackgroundEmulator([R1], gantry=GANTRY, speed=0) as emu:
        committing, result = threading.Event(), {}

        def send() -> None:
            with DsmeClient(emu.host, emu.port, timeout_s=120) as c:
                plan = P.transfer_messages("program", "BIG", [(k, parts[k]) for k in P.PROGRAM_PARTS], robot="R1")
                c.request(plan.begin, expect=("ack",))
                for chunk in plan.chunks:
                    c.send(chunk)
                c.ping()  # every chunk was read: the next frame starts the commit
                committing.set()
                result["loaded"] = c.request(plan.end, expect=("loaded",))
                result["at"] = time.monotonic()

        sender = threading.Thread(target=send)
        sender.start()
        assert committing.wait(60)
        t0 = time.monotonic()
        with DsmeClient(emu.host, emu.port, timeout_s=60, connect_attempts=1) as probe:
            handshake = time.monotonic() - t0
            t1 = time.monotonic()
            probe.ping()
            ping = time.monotonic() - t1
        probed_at = time.monotonic()
        sender.join(120)
    assert result["loaded"]["lines"] == 24_002
    assert handshake < 0.5 and ping < 0.5, (handshake, ping)
    assert probed_at < result["at"], "the commit was over before the probe: nothing measured"


def test_a_program_over_the_limit_is_refused_before_its_bytes_are_sent():
    parts = big_program(int(MAX_PROGRAM_BYTES / 83) + 2000)
    assert sum(map(len, parts.values())) > MAX_PROGRAM_BYTES
    with BackgroundEmulator([R1], gantry=GANTRY, speed=0) as emu, DsmeClient(emu.host, emu.port) as c:
        with pytest.raises(ControllerReplyError) as e:
            c.load_program("R1", "BIG", parts)
        assert e.value.code == P.E_TOO_LARGE and f"limit of {MAX_PROGRAM_BYTES} bytes" in str(e.value)
        assert c.status("R1")["state"] == "idle" and c.ping()["type"] == "pong"
        hello_limits = c.server_hello["limits"]
    assert hello_limits["max_program_bytes"] == MAX_PROGRAM_BYTES == 2 << 20
    assert hello_limits["max_block_bytes"] == MAX_BLOCK_BYTES == 16 << 20


def test_open_transfers_are_bounded_per_connection_and_in_total():
    """Declared bytes are reserved at load_begin: 32 MiB per connection, 64 MiB in all;
    a reservation ends with its transfer or its connection."""
    mib16 = 16 << 20

    def begin(c: DsmeClient, tid: str, size: int) -> dict:
        return c.request({"type": "load_begin", "transfer": tid, "kind": "block", "name": "B",
                          "parts": [{"name": "block", "size": size}], "sha256": "0" * 64}, expect=("ack",))

    with BackgroundEmulator([R1], gantry=GANTRY, speed=0) as emu:
        a, b, c = (DsmeClient(emu.host, emu.port, timeout_s=5) for _ in range(3))
        for x in (a, b, c):
            x.connect()
        assert begin(a, "a1", mib16)["total"] == mib16
        begin(a, "a2", mib16)
        with pytest.raises(ControllerReplyError) as e:  # a third on the same connection: over 32 MiB
            begin(a, "a3", 1)
        assert e.value.code == P.E_TOO_LARGE and "33554433 bytes" in str(e.value)
        begin(a, "a2", 1000)  # re-opening a transfer frees its old reservation
        begin(a, "a2", mib16)
        begin(b, "b1", mib16)
        begin(b, "b2", mib16)
        with pytest.raises(ControllerReplyError) as e:  # 64 MiB held by a and b: c waits
            begin(c, "c1", 1)
        assert e.value.code == P.E_BUSY and f"limit is {64 << 20} bytes" in str(e.value)
        with pytest.raises(ControllerReplyError) as e:  # one transfer over the block limit
            begin(c, "c1", mib16 + 1)
        assert e.value.code == P.E_TOO_LARGE
        with pytest.raises(ControllerReplyError):  # a load_end of a short transfer ends it ...
            b.request({"type": "load_end", "transfer": "b2"}, expect=("loaded",))
        assert begin(c, "c1", mib16)["total"] == mib16  # ... and frees its 16 MiB
        a.close()  # a vanishing connection frees all of its reservations
        assert _wait(lambda: emu.call(lambda s: s.desk.open_bytes()) == 2 * mib16)
        begin(c, "c2", mib16)
        for x in (b, c):
            x.close()


def _wait(pred, timeout_s: float = 5.0) -> bool:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if pred():
            return True
        time.sleep(0.02)
    return pred()


# -- hostile JSON -------------------------------------------------------------------------


@pytest.mark.parametrize("payload, code", [
    (b"[" * 200_000, P.E_BAD_FRAME),
    (b'{"type": "ping", "id": NaN}', P.E_BAD_FRAME),
    (b'{"type": "ping", "id": Infinity}', P.E_BAD_FRAME),
    (b'{"type": "ping", "id": 1e400}', P.E_BAD_FRAME),
    (b'{"type": "ping", "id": ' + b"9" * 5000 + b"}", P.E_BAD_FRAME),
    (b'{"type": "ping", "id": {"deep": [1, 2]}}', P.E_BAD_MESSAGE),
    (b'{"type": "ping", "id": 9007199254740993}', P.E_BAD_MESSAGE),
    (b'{"type": "ping", "id": "' + b"x" * 65 + b'"}', P.E_BAD_MESSAGE),
    (b'{"type": "set_deviation", "x_mm": NaN}', P.E_BAD_FRAME),
])
def test_hostile_json_gets_an_error_frame_and_the_connection_stays(payload, code, caplog):
    with BackgroundEmulator([R1], gantry=GANTRY, speed=0) as emu:
        s = socket.create_connection((emu.host, emu.port), timeout=3.0)
        s.sendall(hello() + raw_frame(payload) + P.encode_frame({"type": "ping", "id": 7}))
        got = frames(s, 3)
        s.close()
    assert [(f["type"], f.get("code"), f.get("id")) for f in got] == [
        ("hello", None, None), ("error", code, None), ("pong", None, 7)]
    assert not [r for r in caplog.records if r.levelname in ("ERROR", "CRITICAL") or r.exc_info]


def test_served_from_the_command_line_hostile_input_prints_nothing_on_stderr():
    """The emulator as ``olp controller serve dsme``: nested JSON, NaN ids, out-of-range
    deviations and garbage get error frames; its stderr stays empty (no traceback)."""
    proc = subprocess.Popen([sys.executable, "-c", "from olp_core.cli import main; main()", "controller", "serve",
                             "dsme", "--port", "0", "--speed", "0"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    try:
        line = proc.stdout.readline()
        m = re.search(r"listening on 127\.0\.0\.1:(\d+)", line)
        assert m, line
        port = int(m.group(1))
        s = socket.create_connection(("127.0.0.1", port), timeout=3.0)
        bad = [b"[" * 200_000, b'{"type": "ping", "id": NaN}', b'{"type": "status", "id": -Infinity}',
               b'{"type": "set_deviation", "id": 3, "x_mm": 1e308, "rz_deg": 1e308}', b"\xff\xfe not json"]
        s.sendall(hello() + b"".join(raw_frame(p) for p in bad) + P.encode_frame({"type": "ping", "id": 9}))
        got = frames(s, 2 + len(bad))
        s.sendall(b"GARBAGE!" * 10)  # a wrong magic: fatal for this connection only
        got += frames_until_close(s)
        s.close()
        with DsmeClient("127.0.0.1", port, timeout_s=5.0) as c:
            assert c.ping()["type"] == "pong"
    finally:
        proc.terminate()
        _, err = proc.communicate(timeout=10)
    assert [(f["type"], f.get("code")) for f in got] == [
        ("hello", None), ("error", P.E_BAD_FRAME), ("error", P.E_BAD_FRAME), ("error", P.E_BAD_FRAME),
        ("error", P.E_STATE), ("error", P.E_BAD_FRAME), ("pong", None), ("error", P.E_BAD_FRAME)]
    assert err == ""


# -- bounded deviations and coordinates --------------------------------------------------------


def plate_world(deviation: Deviation | None = None) -> BlockWorld:
    v = np.array([(0.0, -1000.0, 0.0), (3000.0, -1000.0, 0.0), (3000.0, 1000.0, 0.0), (0.0, 1000.0, 0.0)])
    return BlockWorld([("base", v, np.array([(0, 1, 2), (0, 2, 3)]))], (0.0, 0.0, 0.0, 0.0), deviation)


def block_doc(**over) -> bytes:
    doc = {"name": "B", "placement": {"x_mm": 0.0, "y_mm": 0.0, "z_mm": 0.0, "rz_deg": 0.0},
           "meshes": [{"name": "base", "vertices": [[0, -1000, 0], [3000, -1000, 0], [3000, 1000, 0]],
                       "faces": [[0, 1, 2]]}]}
    doc.update(over)
    return json.dumps(doc).encode()


def test_deviation_and_block_coordinates_must_be_finite_and_bounded():
    with BackgroundEmulator([R1], gantry=GANTRY, speed=0, world=plate_world()) as emu, \
            DsmeClient(emu.host, emu.port) as c:
        assert c.set_deviation(3.0, -2.0, 0.5, 1.0)["deviation"] == {"x_mm": 3.0, "y_mm": -2.0, "z_mm": 0.5,
                                                                      "rz_deg": 1.0}
        for args, what in (((1e308, 0.0, 0.0, 1e308), "x_mm"), ((0.0, 1000.5, 0.0, 0.0), "y_mm"),
                           ((0.0, 0.0, 0.0, 45.5), "rz_deg")):
            with pytest.raises(ControllerReplyError) as e:
                c.set_deviation(*args)
            assert e.value.code == P.E_BAD_MESSAGE and what in str(e.value) and "at most ±" in str(e.value)
        with pytest.raises(ControllerReplyError) as e:
            c.request({"type": "set_deviation", "x_mm": "3"}, expect=("ok",))
        assert e.value.code == P.E_BAD_MESSAGE
        # the refused values never reached the block: a run would see the last good deviation
        assert c.status()["block"]["deviation"] == {"x_mm": 3.0, "y_mm": -2.0, "z_mm": 0.5, "rz_deg": 1.0}
        for doc, what in ((block_doc(deviation={"x_mm": 1e308}), "deviation"),
                          (block_doc(placement={"x_mm": 2e5}), "placement"),
                          (block_doc(meshes=[{"name": "far", "vertices": [[0, 0, 0], [1e9, 0, 0], [0, 1, 0]],
                                              "faces": [[0, 1, 2]]}]), "vertex")):
            with pytest.raises(ControllerReplyError) as e:
                c.load_block("B", doc)
            assert e.value.code == P.E_BLOCK and what in str(e.value)
        assert c.load_block("B", block_doc(deviation={"x_mm": 999.0, "rz_deg": -45.0}))["triangles"] == 1
        assert c.status()["block"]["deviation"] == {"x_mm": 999.0, "y_mm": 0.0, "z_mm": 0.0, "rz_deg": -45.0}
    with pytest.raises(ValueError, match="deviation"):
        EmulatorServer([R1], gantry=GANTRY, world=plate_world(Deviation(0.0, 0.0, 1e308)))


# -- the handshake deadline and connection slots --------------------------------------------


SLOTS = ServerLimits(max_connections=4, handshake_timeout_s=3.0, idle_timeout_s=30.0)


def test_a_silent_connection_is_closed_after_the_handshake_timeout():
    limits = ServerLimits(handshake_timeout_s=1.0, idle_timeout_s=30.0)
    with BackgroundEmulator([R1], gantry=GANTRY, speed=0, limits=limits) as emu:
        s = socket.create_connection((emu.host, emu.port), timeout=3.0)
        t0 = time.monotonic()
        s.sendall(hello()[:5])  # a started hello that never completes is cut too
        got = frames_until_close(s, timeout_s=4.0)
        took = time.monotonic() - t0
        s.close()
    assert [(f["type"], f["code"]) for f in got] == [("error", P.E_HANDSHAKE)]
    assert "within 1 s" in got[0]["message"]
    assert 0.9 <= took <= 2.0


def test_silent_sockets_cannot_keep_a_client_out():
    """All slots held by sockets that never say hello: a new client takes the oldest one's
    slot at once; when every slot has completed its handshake, a new client is refused."""
    with BackgroundEmulator([R1], gantry=GANTRY, speed=0, limits=SLOTS) as emu:
        silent = []
        for _ in range(SLOTS.max_connections):
            silent.append(socket.create_connection((emu.host, emu.port), timeout=3.0))
            assert _wait(lambda: emu.call(lambda srv: len(srv.connections)) == len(silent))
        t0 = time.monotonic()
        with DsmeClient(emu.host, emu.port, timeout_s=3.0, connect_attempts=1) as c:
            took = time.monotonic() - t0
            assert c.ping()["type"] == "pong"
            oldest = frames_until_close(silent[0], timeout_s=1.0)
            assert [(f["type"], f["code"]) for f in oldest] == [("error", P.E_BUSY)]
            assert "has not said hello" in oldest[0]["message"]
            for s in silent:
                s.close()
            assert _wait(lambda: emu.call(lambda srv: len(srv.connections)) == 1)
            greeted = [DsmeClient(emu.host, emu.port, timeout_s=3.0) for _ in range(SLOTS.max_connections - 1)]
            for g in greeted:
                g.connect()
            with pytest.raises(ControllerReplyError) as e:
                DsmeClient(emu.host, emu.port, timeout_s=3.0, connect_attempts=1).connect()
            assert e.value.code == P.E_BUSY and "too many connections (limit 4)" in str(e.value)
            for g in greeted:
                g.close()
        assert emu.call(lambda srv: srv.stats()["evicted"]) == 1
    assert took < 0.5


def test_the_server_binds_loopback_unless_told_otherwise():
    with BackgroundEmulator([R1], gantry=GANTRY, speed=0) as emu:
        assert emu.host == "127.0.0.1"
        assert emu.call(lambda srv: srv.address[0]) == "127.0.0.1"


def test_a_reply_over_the_frame_limit_becomes_an_error_and_the_connection_stays():
    parts = {"pgm": b":W.pgm\n001 RHOME V=050.0(%) HF=1\n002 GMOVJ T01 V=040.0(%) PL=0\n003 END\n",
             "rpy": b":W.rpy\nT01 = 180 0 0 1 1\n", "rule": b":W.rule\nT01 G52 1500.0 100.0 400.0\n"}
    with BackgroundEmulator([R1], gantry=GANTRY, speed=0, limits=ServerLimits(max_frame_bytes=8192)) as emu, \
            DsmeClient(emu.host, emu.port) as c:
        c.load_program("R1", "W", parts)
        c.start("R1")
        assert c.wait_done("R1", timeout_s=60)["state"] == "done"
        with pytest.raises(ControllerReplyError) as e:
            c.request({"type": "trace", "robot": "R1", "count": 1500}, expect=("trace_part",))
        assert e.value.code == P.E_TOO_LARGE and "over the frame limit of 8192 bytes" in str(e.value)
        part = c.request({"type": "trace", "robot": "R1", "count": 10}, expect=("trace_part",))
        assert len(part["positions"]) == 10 and part["total"] > 100
