"""The olp-dsme/1 framing and transfer encoding (no network)."""

from __future__ import annotations

import base64
import hashlib
import struct

import pytest

from olp_dsme_controller import protocol as P


def test_frame_layout_is_magic_length_json():
    frame = P.encode_frame({"type": "ping", "id": 7})
    payload = b'{"type":"ping","id":7}'
    assert frame == b"DSME" + struct.pack(">I", len(payload)) + payload
    assert P.payload_length_from_header(frame[:8]) == len(payload)
    assert P.message_from_payload(frame[8:]) == {"type": "ping", "id": 7}


def test_frame_buffer_reassembles_byte_by_byte_and_back_to_back():
    msgs = [{"type": "a", "n": i, "s": "é" * i} for i in range(5)]
    stream = b"".join(P.encode_frame(m) for m in msgs)
    buf = P.FrameBuffer()
    got = []
    for b in stream:  # one byte at a time: never a message before its last byte
        buf.feed(bytes([b]))
        m = buf.next_message()
        if m is not None:
            got.append(m)
    assert got == msgs
    buf.feed(stream)
    assert [buf.next_message() for _ in msgs] == msgs
    assert buf.next_message() is None


@pytest.mark.parametrize("header, code", [
    (b"XXXX" + struct.pack(">I", 10), P.E_BAD_FRAME),
    (b"DSME" + struct.pack(">I", P.MAX_FRAME_BYTES + 1), P.E_TOO_LARGE),
])
def test_bad_headers_are_fatal(header, code):
    with pytest.raises(P.ProtocolError) as e:
        P.payload_length_from_header(header)
    assert e.value.code == code and e.value.fatal


@pytest.mark.parametrize("payload", [b"\xff\xfe", b"not json", b"[1,2]", b'{"type":3}', b'{"no":"type"}'])
def test_bad_payloads_are_not_fatal(payload):
    with pytest.raises(P.ProtocolError) as e:
        P.message_from_payload(payload)
    assert e.value.code == P.E_BAD_FRAME and not e.value.fatal


def test_checksum_is_sha256_of_parts_in_order():
    parts = [("pgm", b"abc"), ("rpy", b""), ("rule", b"def")]
    assert P.transfer_checksum(parts) == hashlib.sha256(b"abcdef").hexdigest()
    assert P.transfer_checksum(parts) != P.transfer_checksum(parts[::-1])


def test_transfer_plan_chunks_reassemble_each_part():
    pgm = bytes(range(256)) * 700  # 179 200 bytes: four chunks of 48 KiB
    parts = [("pgm", pgm), ("rpy", b"T01 = 1 2 3 1 1\n"), ("rule", b"")]
    plan = P.transfer_messages("program", "X", parts, robot="R1", transfer="t9", chunk_bytes=48 * 1024)
    assert plan.begin["parts"] == [{"name": "pgm", "size": len(pgm)}, {"name": "rpy", "size": 16},
                                   {"name": "rule", "size": 0}]
    assert plan.begin["sha256"] == hashlib.sha256(pgm + parts[1][1]).hexdigest()
    got: dict[str, bytes] = {"pgm": b"", "rpy": b"", "rule": b""}
    for c in plan.chunks:
        assert c["offset"] == len(got[c["part"]])
        got[c["part"]] += P.chunk_bytes_from_message(c)
    assert got == dict(parts)
    assert sum(1 for c in plan.chunks if c["part"] == "pgm") == 4
    for m in plan.messages():  # every frame fits the default limit
        assert len(P.encode_frame(m)) - P.HEADER_BYTES <= P.MAX_FRAME_BYTES


def test_chunk_data_must_be_strict_base64():
    with pytest.raises(P.ProtocolError) as e:
        P.chunk_bytes_from_message({"type": "load_chunk", "data": "@@@"})
    assert e.value.code == P.E_BAD_MESSAGE
    assert P.chunk_bytes_from_message({"data": base64.b64encode(b"x").decode()}) == b"x"


@pytest.mark.parametrize("number", ["1e400", "1E+309", "1" * 400 + "e-50", "9" * 309 + ".0", "-" + "9" * 320 + ".5"])
def test_numbers_beyond_the_float_range_are_refused_with_or_without_an_exponent(number):
    from olp_dsme_controller.protocol import message_from_payload

    with pytest.raises(P.ProtocolError) as err:
        message_from_payload(b'{"type":"x","v":[1.5,' + number.encode() + b"]}")
    assert err.value.code == P.E_BAD_FRAME and "out of range" in err.value.message


def test_a_trace_part_parses_to_the_very_floats_it_was_written_from():
    import json
    import random

    from olp_dsme_controller.protocol import encode_frame, message_from_payload

    rnd = random.Random(7)
    rows = [[rnd.uniform(-4000.0, 4000.0) for _ in range(10)] + [rnd.uniform(-1e-12, 1e-12), 1e-300, -0.0, 2.0 ** -1074]
            for _ in range(300)]
    frame = encode_frame({"type": "trace_part", "positions": rows})
    msg = message_from_payload(frame[P.HEADER_BYTES:])
    assert msg["positions"] == rows and json.loads(frame[P.HEADER_BYTES:])["positions"] == rows


@pytest.mark.parametrize("number, value", [("1.5e+3", 1500.0), ("2E2", 200.0), ("-7.25e-4", -7.25e-4),
                                           ("9" * 299 + ".5", float("9" * 299 + ".5")), ("1e-400", 0.0)])
def test_numbers_in_range_parse_to_their_values_on_either_path(number, value):
    from olp_dsme_controller.protocol import message_from_payload

    assert message_from_payload(b'{"type":"x","v":[' + number.encode() + b"]}")["v"] == [value]
