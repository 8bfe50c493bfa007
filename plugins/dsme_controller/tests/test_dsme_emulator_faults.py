"""Fault tests of the emulator's server: cut transfers, garbage, oversized frames, slow
and idle clients, too many connections, wrong versions. Loopback only, bounded loops,
every server stopped by its context manager."""

from __future__ import annotations

import socket
import struct
import time

import numpy as np
import pytest

from olp_core.domain.cell import Gantry, RobotMount, Zone
from olp_dsme_controller import protocol as P
from olp_dsme_controller.client import ControllerReplyError, DsmeClient
from olp_dsme_controller.server import BackgroundEmulator, ServerLimits

NAME = "CUT"
PGM = (f":{NAME}.pgm\n001 RHOME V=030.0(%) HF=1\n002 PSET P00 0 0 0\n003 GMOVJ T01 V=030.0(%) PL=0\n"
       "004 RMOVL T02 V=050.0 PL=0\n005 END\n").encode()
RPY = f":{NAME}.rpy\nT01 = 180 0 0 1 1\nT02 = 180 0 0 1 1\n".encode()
RULE = f":{NAME}.rule\nT01 G52 1500.0 0.0 800.0\nT02 G52 1600.0 0.0 800.0\n".encode()
PARTS = {"pgm": PGM, "rpy": RPY, "rule": RULE}

FAST = ServerLimits(idle_timeout_s=1.5, frame_timeout_s=0.6, write_timeout_s=2.0, max_connections=6)


def robots(*names: str) -> list[RobotMount]:
    return [RobotMount(name=n, model="dsme_gantry_robot", gantry=True,
                       zone=Zone(x_min_mm=3000.0 * i, x_max_mm=3000.0 * (i + 1))) for i, n in enumerate(names)]


GANTRY = Gantry(span_x_mm=(0.0, 9000.0), span_y_mm=(-2500.0, 2500.0), span_z_mm=(1500.0, 3500.0))


@pytest.fixture
def emu():
    with BackgroundEmulator(robots("R1", "R2"), gantry=GANTRY, limits=FAST, speed=0) as e:
        yield e


def connections(emu) -> int:
    return emu.call(lambda s: len(s.connections))


def wait_for(pred, timeout_s: float = 5.0) -> bool:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if pred():
            return True
        time.sleep(0.01)
    return pred()


def raw(emu) -> socket.socket:
    s = socket.create_connection((emu.host, emu.port), timeout=3.0)
    return s


def read_frames(s: socket.socket, timeout_s: float = 3.0) -> list[dict]:
    """Every frame until the server closes the connection (or the timeout)."""
    buf = P.FrameBuffer()
    out = []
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


def hello_bytes() -> bytes:
    return P.encode_frame({"type": "hello", "protocol": P.PROTOCOL})


def session_bytes(chunk: int = 40) -> bytes:
    plan = P.transfer_messages("program", NAME, [(k, PARTS[k]) for k in P.PROGRAM_PARTS], robot="R1",
                               transfer="t1", chunk_bytes=chunk)
    return hello_bytes() + b"".join(P.encode_frame(m) for m in plan.messages())


def server_still_serves(emu) -> None:
    with DsmeClient(emu.host, emu.port, timeout_s=3.0, connect_attempts=2) as c:
        assert c.ping()["type"] == "pong"
        st = c.status()
        assert {r["robot"] for r in st["robots"]} == {"R1", "R2"}


# --------------------------------------------------------------------------------------


def test_cut_at_100_random_offsets_never_loads_or_runs(emu):
    """A client vanishing anywhere before the last byte of load_end leaves nothing
    loaded or running; the full stream (positive control) does load."""
    stream = session_bytes() + P.encode_frame({"type": "start", "robot": "R1"})
    end_of_transfer = len(session_bytes())
    rng = np.random.default_rng(20260514)
    offsets = sorted(rng.choice(end_of_transfer, size=100, replace=False).tolist())
    assert len(set(offsets)) == 100 and max(offsets) < end_of_transfer
    for i, off in enumerate(offsets):
        s = raw(emu)
        s.sendall(stream[:off])
        if i % 2:  # half the cuts are a reset instead of an orderly close
            s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        s.close()
        assert wait_for(lambda: connections(emu) == 0), f"connection cut at {off} not cleaned up"
        state = emu.call(lambda srv: [(ch.program, ch.run) for ch in srv.channels.values()])
        assert state == [(None, None), (None, None)], f"cut at byte {off} of {end_of_transfer} left {state}"
    # positive control: the same stream complete loads the program, and start runs it
    s = raw(emu)
    s.sendall(stream)
    frames = [m for m in read_frames_until(s, "started")]
    s.close()
    assert [m["type"] for m in frames] == ["hello", "ack", "loaded", "started"]
    assert frames[2]["sha256"] == P.transfer_checksum([(k, PARTS[k]) for k in P.PROGRAM_PARTS])
    assert emu.call(lambda srv: srv.channels["R1"].program.name) == NAME


def read_frames_until(s: socket.socket, last: str, timeout_s: float = 5.0, times: int = 1) -> list[dict]:
    """Frames up to the ``times``-th frame of type ``last``."""
    buf = P.FrameBuffer()
    out: list[dict] = []
    seen = 0
    end = time.monotonic() + timeout_s
    s.settimeout(0.5)
    while time.monotonic() < end:
        try:
            data = s.recv(65536)
        except socket.timeout:
            continue
        if not data:
            break
        buf.feed(data)
        while (m := buf.next_message()) is not None:
            out.append(m)
            seen += int(m["type"] == last)
            if seen == times:
                return out
    raise AssertionError(f"no {last!r} frame; got {[m['type'] for m in out]}")


def test_random_garbage_gets_error_frames_and_never_stops_the_server(emu):
    rng = np.random.default_rng(7)
    codes = []
    for i in range(40):
        n = int(rng.integers(1, 3000))
        junk = rng.integers(0, 256, size=n, dtype=np.uint8).tobytes()
        if i % 4 == 1:  # a valid hello, then junk
            junk = hello_bytes() + junk
        elif i % 4 == 2:  # a well-formed frame around a junk payload
            junk = hello_bytes() + P.HEADER.pack(P.MAGIC, len(junk)) + junk
        s = raw(emu)
        s.sendall(junk)
        try:
            s.shutdown(socket.SHUT_WR)
        except OSError:
            pass
        frames = read_frames(s, timeout_s=3.0)
        s.close()
        errors = [f for f in frames if f["type"] == "error"]
        if len(junk) >= P.HEADER_BYTES:
            assert errors, f"garbage #{i} ({len(junk)} bytes) got no error frame"
        codes += [e["code"] for e in errors]
    assert P.E_BAD_FRAME in codes
    assert wait_for(lambda: connections(emu) == 0)
    server_still_serves(emu)


def test_bad_payload_inside_an_intact_frame_keeps_the_connection(emu):
    s = raw(emu)
    s.sendall(hello_bytes() + P.HEADER.pack(P.MAGIC, 5) + b"nope!" + P.encode_frame({"type": "ping", "id": 3})
              + P.encode_frame({"type": "frobnicate", "id": 4}) + P.encode_frame({"type": "ping", "id": 5}))
    frames = read_frames_until(s, "pong", times=2)
    s.close()
    assert [(f["type"], f.get("code"), f.get("id")) for f in frames] == [
        ("hello", None, None), ("error", P.E_BAD_FRAME, None), ("pong", None, 3),
        ("error", P.E_UNKNOWN_TYPE, 4), ("pong", None, 5)]


def test_oversized_frame_is_refused_without_reading_it(emu):
    s = raw(emu)
    s.sendall(hello_bytes() + P.HEADER.pack(P.MAGIC, 512 << 20))  # announces 512 MiB
    frames = read_frames(s)
    s.close()
    assert [f["type"] for f in frames] == ["hello", "error"]
    assert frames[1]["code"] == P.E_TOO_LARGE
    server_still_serves(emu)


def test_wrong_version_and_missing_handshake_are_refused(emu):
    for first, code in ((P.encode_frame({"type": "hello", "protocol": "olp-dsme/2"}), P.E_VERSION),
                        (P.encode_frame({"type": "status"}), P.E_HANDSHAKE)):
        s = raw(emu)
        s.sendall(first)
        frames = read_frames(s)
        s.close()
        assert [(f["type"], f["code"]) for f in frames] == [("error", code)]
    with pytest.raises(ControllerReplyError) as e:  # the client does not retry a refusal
        DsmeClient(emu.host, emu.port, connect_attempts=3, protocol="olp-dsme/0").connect()
    assert e.value.code == P.E_VERSION and "olp-dsme/1" in str(e.value)
    server_still_serves(emu)


def test_slow_client_is_cut_while_others_are_served(emu):
    """A client trickling a frame one byte at a time is closed after frame_timeout_s;
    meanwhile a normal client gets its replies without delay."""
    slow = raw(emu)
    slow.sendall(hello_bytes())
    frame = P.encode_frame({"type": "ping", "id": 1})
    with DsmeClient(emu.host, emu.port, timeout_s=2.0) as fast:
        worst = 0.0
        for b in frame[:6]:
            try:
                slow.sendall(bytes([b]))
            except OSError:
                break
            t0 = time.monotonic()
            fast.ping()
            worst = max(worst, time.monotonic() - t0)
            time.sleep(0.2)
        assert worst < 0.25
        frames = read_frames(slow)
        assert frames[-1]["type"] == "error" and frames[-1]["code"] == P.E_TIMEOUT
        assert fast.ping()["type"] == "pong"
    slow.close()


def test_idle_client_is_closed_after_the_idle_timeout(emu):
    s = raw(emu)
    s.sendall(hello_bytes())
    t0 = time.monotonic()
    frames = read_frames(s, timeout_s=4.0)
    took = time.monotonic() - t0
    s.close()
    assert [f["type"] for f in frames] == ["hello", "error"] and frames[1]["code"] == P.E_IDLE
    assert FAST.idle_timeout_s - 0.1 <= took <= FAST.idle_timeout_s + 1.0


def test_connections_are_bounded(emu):
    held = [raw(emu) for _ in range(FAST.max_connections)]
    for s in held:
        s.sendall(hello_bytes())
    assert wait_for(lambda: connections(emu) == FAST.max_connections)
    extra = raw(emu)
    frames = read_frames(extra)
    extra.close()
    assert [(f["type"], f["code"]) for f in frames] == [("error", P.E_BUSY)]
    held.pop().close()
    assert wait_for(lambda: connections(emu) == FAST.max_connections - 1)
    server_still_serves(emu)
    for s in held:
        s.close()


def test_checksum_mismatch_and_bad_chunks_load_nothing(emu):
    ordered = [(k, PARTS[k]) for k in P.PROGRAM_PARTS]
    with DsmeClient(emu.host, emu.port) as c:
        plan = P.transfer_messages("program", NAME, ordered, robot="R1", transfer="x", chunk_bytes=32)
        c.request(plan.begin, expect=("ack",))
        for ch in plan.chunks:
            if ch is plan.chunks[2]:  # flip one byte of the third chunk
                data = bytearray(P.chunk_bytes_from_message(ch))
                data[0] ^= 0x01
                import base64

                ch = {**ch, "data": base64.b64encode(bytes(data)).decode()}
            c.send(ch)
        with pytest.raises(ControllerReplyError) as e:
            c.request(plan.end, expect=("loaded",))
        assert e.value.code == P.E_CHECKSUM
        # a chunk at the wrong offset discards the transfer
        plan = P.transfer_messages("program", NAME, ordered, robot="R1", transfer="y", chunk_bytes=32)
        c.request(plan.begin, expect=("ack",))
        with pytest.raises(ControllerReplyError) as e:
            c.request(plan.chunks[1], expect=("ack",))
        assert e.value.code == P.E_TRANSFER
        with pytest.raises(ControllerReplyError) as e:
            c.request(plan.end, expect=("loaded",))
        assert e.value.code == P.E_TRANSFER
        # a transfer for a robot the controller lacks
        plan = P.transfer_messages("program", NAME, ordered, robot="R9", transfer="z")
        with pytest.raises(ControllerReplyError) as e:
            c.request(plan.begin, expect=("ack",))
        assert e.value.code == P.E_UNKNOWN_ROBOT and "R1, R2" in str(e.value)
        assert c.status("R1")["state"] == "idle"
        # and the same transfer intact loads
        assert c.load_program("R1", NAME, PARTS)["lines"] == 5
        assert c.status("R1")["state"] == "loaded"


def test_client_retries_with_backoff_then_names_the_address():
    with socket.socket() as probe:  # a free port nobody listens on
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    c = DsmeClient("127.0.0.1", port, timeout_s=0.5, connect_attempts=4, backoff_s=0.05, backoff_max_s=0.1)
    t0 = time.monotonic()
    with pytest.raises(Exception) as e:
        c.connect()
    took = time.monotonic() - t0
    assert f"127.0.0.1:{port} never answered (4 attempts" in str(e.value)
    assert c.attempts_used == 4
    assert 0.05 + 0.1 + 0.1 <= took < 3.0  # three waits: 0.05, 0.1 (doubled), 0.1 (capped)


def test_client_connects_to_a_controller_that_comes_up_late():
    import threading

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    emu = BackgroundEmulator(robots("R1"), port=port, speed=0)
    timer = threading.Timer(0.4, emu.start)
    timer.start()
    try:
        c = DsmeClient("127.0.0.1", port, timeout_s=2.0, connect_attempts=8, backoff_s=0.1, backoff_max_s=0.4)
        hello = c.connect()
        assert hello["protocol"] == P.PROTOCOL and c.attempts_used > 1
        c.close()
    finally:
        timer.join()
        emu.stop()
