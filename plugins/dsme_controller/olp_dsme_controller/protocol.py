"""The wire protocol of the DSME controller emulator (``olp-dsme/1``).

Every message is one *frame*::

    +---------+----------------------+---------------------------------+
    | "DSME"  | length (uint32, BE)  | payload: UTF-8 JSON object      |
    | 4 bytes | 4 bytes              | ``length`` bytes, "type" member |
    +---------+----------------------+---------------------------------+

A frame whose magic is wrong, whose length exceeds the receiver's limit
(:data:`MAX_FRAME_BYTES` by default), or whose payload is not a JSON object with a
string ``type`` is answered with an ``error`` frame. After a bad header the byte
stream cannot be resynchronised, so the server closes that connection (and keeps
serving the others); after a bad payload inside an intact frame it keeps the
connection.

The first frame of a connection must be ``hello`` carrying ``protocol`` =
:data:`PROTOCOL`; anything else is refused with an ``error`` (code ``version`` or
``handshake``) and the connection is closed.

Program files travel in a *transfer* (``load_begin``, ``load_chunk``…, ``load_end``)
and are committed only when every declared byte arrived and the SHA-256 over the
parts (concatenated in the declared order) matches (:func:`transfer_checksum`). The
README of the plugin documents every message.

This module is light (stdlib only): the CLI and the link stage import it eagerly.
"""

from __future__ import annotations

import base64
import hashlib
import json
import struct
from dataclasses import dataclass
from typing import Any, Iterable, Mapping

PROTOCOL = "olp-dsme/1"
"""Protocol name and version sent in ``hello``; a different string is refused."""
MAGIC = b"DSME"
HEADER = struct.Struct(">4sI")
"""Frame header: 4-byte magic and the payload length as an unsigned 32-bit big-endian integer."""
HEADER_BYTES = HEADER.size
MAX_FRAME_BYTES = 1 << 20
"""Default bound on a frame's payload, bytes (1 MiB)."""
CHUNK_BYTES = 48 * 1024
"""Raw bytes per ``load_chunk`` (base64 makes it 64 KiB on the wire)."""
MAX_TRANSFER_BYTES = 16 << 20
"""Default bound on the total size of one transfer of any kind, bytes (16 MiB; a program transfer
is bounded to 2 MiB, see :mod:`olp_dsme_controller.server.limits`)."""
TRACE_PART_SAMPLES = 1500
"""Samples per ``trace_part`` frame (well below :data:`MAX_FRAME_BYTES` for 10 axes)."""

PROGRAM_PARTS = ("pgm", "rpy", "rule")
"""The parts of a DSME standard/job program, in transfer order."""

# error codes -------------------------------------------------------------------------
E_BAD_FRAME = "bad_frame"  # wrong magic or payload that is not a JSON object with "type"
E_TOO_LARGE = "too_large"  # frame or transfer larger than the limit
E_VERSION = "version"  # hello with another protocol version
E_HANDSHAKE = "handshake"  # first frame was not hello
E_BAD_MESSAGE = "bad_message"  # a known type with missing or ill-typed fields
E_UNKNOWN_TYPE = "unknown_type"
E_UNKNOWN_ROBOT = "unknown_robot"
E_TRANSFER = "transfer"  # chunk out of order, unknown transfer, size mismatch
E_CHECKSUM = "checksum"
E_PROGRAM = "program"  # the program does not parse (carries line)
E_BLOCK = "block"  # the block geometry does not validate
E_BUSY = "busy"  # robot running, or too many connections
E_STATE = "state"  # e.g. start without a loaded program
E_IDLE = "idle"  # idle timeout: the server closes the connection
E_TIMEOUT = "timeout"  # a frame started but did not complete in time
E_INTERNAL = "internal"  # the server could not answer (a bug); the connection stays

MAX_ID_CHARS = 64
"""Longest string ``id`` a request may carry (integers up to 2**53 are accepted too)."""
MAX_SAFE_ID = 2 ** 53


class ProtocolError(Exception):
    """A protocol violation; ``code`` is one of the ``E_*`` codes."""

    def __init__(self, code: str, message: str, *, fatal: bool = False) -> None:
        self.code = code
        self.message = message
        self.fatal = fatal
        """True when the byte stream cannot be trusted any more (close the connection)."""
        super().__init__(f"{code}: {message}")


class ErrorReply(ProtocolError):
    """A protocol error with a ready-made ``error`` message (extra fields such as a program's line)."""

    def __init__(self, message: dict[str, Any]) -> None:
        super().__init__(message["code"], message["message"])
        self.payload = message


def encode_frame(message: Mapping[str, Any]) -> bytes:
    """One frame (header + compact JSON payload) for ``message``.

    Parameters
    ----------
    message : mapping
        A JSON-serialisable mapping with a string ``"type"``.

    Returns
    -------
    bytes
        ``MAGIC + length + payload``. Key order is kept, so equal messages give equal bytes.
    """
    if not isinstance(message.get("type"), str):
        raise ValueError("a message needs a string 'type'")
    payload = json.dumps(message, separators=(",", ":"), ensure_ascii=False, allow_nan=False).encode("utf-8")
    return HEADER.pack(MAGIC, len(payload)) + payload


def payload_length_from_header(header: bytes, max_frame_bytes: int = MAX_FRAME_BYTES) -> int:
    """The payload length announced by an 8-byte header.

    Raises
    ------
    ProtocolError
        ``bad_frame`` (wrong magic) or ``too_large`` (over ``max_frame_bytes``); both fatal.
    """
    magic, length = HEADER.unpack(header)
    if magic != MAGIC:
        raise ProtocolError(E_BAD_FRAME, f"bad frame magic {magic!r} (expected {MAGIC!r})", fatal=True)
    if length > max_frame_bytes:
        raise ProtocolError(E_TOO_LARGE, f"frame of {length} bytes exceeds the limit of {max_frame_bytes} bytes",
                            fatal=True)
    return length


def _refuse_constant(name: str) -> float:
    raise ValueError(f"{name} is not a JSON number")


_DIGIT_SHAPES = bytes(ord("0") if chr(c).isdigit() and c < 128 else ord("e") if c in b"eE" else
                      ord("+") if c == ord("+") else ord(" ") for c in range(256))
"""Byte table for :func:`_may_overflow`: digits → ``0``, ``e``/``E`` → ``e``, ``+`` kept, all else a space."""


def _may_overflow(payload: bytes) -> bool:
    """Whether a JSON number of ``payload`` could exceed the float range: it has a positive
    exponent (a digit, ``e``/``E``, an optional ``+``, a digit) or a run of 300 digits.
    Without either every number is below 1e300 in magnitude (no positive exponent, fewer
    than 300 integer digits), so the payload is parsed without the per-number check: the
    same values, the same errors, at the C parser's speed (a trace part holds 24,000).
    Found by byte translation and substring search (no per-character Python)."""
    shape = payload.translate(_DIGIT_SHAPES)
    return b"0e0" in shape or b"0e+0" in shape or b"0" * 300 in shape


def _finite_float(text: str) -> float:
    value = float(text)
    if value in (float("inf"), float("-inf")):
        raise ValueError(f"number {text[:24]} is out of range")
    return value


def message_from_payload(payload: bytes) -> dict[str, Any]:
    """The message of a frame's payload.

    Parameters
    ----------
    payload : bytes
        The frame's payload (at most the receiver's frame limit).

    Returns
    -------
    dict
        The JSON object, with a string ``type``; a request ``id`` when present is an
        integer (|id| < 2**53) or a string of at most :data:`MAX_ID_CHARS` characters.

    Raises
    ------
    ProtocolError
        ``bad_frame`` (not fatal) when the payload is not UTF-8 JSON with a string ``type``
        (also for ``NaN``/``Infinity``, numbers out of the float range, integers over 4300
        digits and nesting deeper than the interpreter's recursion limit); ``bad_message``
        (not fatal) for an ``id`` of another kind.
    """
    try:
        text = payload.decode("utf-8")
        # the per-number range check only where a number could overflow (see _may_overflow)
        parse_float = _finite_float if _may_overflow(payload) else float
        msg = json.loads(text, parse_constant=_refuse_constant, parse_float=parse_float)
    except (UnicodeDecodeError, ValueError) as exc:
        raise ProtocolError(E_BAD_FRAME, f"payload is not UTF-8 JSON: {str(exc)[:200]}") from None
    except RecursionError:
        raise ProtocolError(E_BAD_FRAME, "payload is JSON nested too deeply") from None
    if not isinstance(msg, dict) or not isinstance(msg.get("type"), str):
        raise ProtocolError(E_BAD_FRAME, "payload must be a JSON object with a string 'type'")
    if "id" in msg and not _valid_id(msg["id"]):
        raise ProtocolError(E_BAD_MESSAGE, f"'id' must be an integer below 2**53 or a string of at most "
                            f"{MAX_ID_CHARS} characters")
    return msg


def _valid_id(rid: Any) -> bool:
    if isinstance(rid, bool):
        return False
    if isinstance(rid, int):
        return abs(rid) < MAX_SAFE_ID
    return isinstance(rid, str) and len(rid) <= MAX_ID_CHARS


def error_message(code: str, message: str, *, request: Mapping[str, Any] | None = None,
                  **extra: Any) -> dict[str, Any]:
    """An ``error`` message; echoes the request's ``id`` (and ``robot``) when it has one."""
    out: dict[str, Any] = {"type": "error", "code": code, "message": message}
    if request is not None:
        if "id" in request and _valid_id(request["id"]):
            out["id"] = request["id"]
        robot = request.get("robot")
        if isinstance(robot, str) and len(robot) <= MAX_ID_CHARS:
            out.setdefault("robot", robot)
    out.update({k: v for k, v in extra.items() if v is not None})
    return out


class FrameBuffer:
    """Incremental frame decoder for a byte stream (used by the blocking client).

    ``feed(data)`` appends bytes; ``next_message()`` returns the next complete message
    or ``None`` when more bytes are needed. Header errors raise a fatal
    :class:`ProtocolError`.
    """

    def __init__(self, max_frame_bytes: int = MAX_FRAME_BYTES) -> None:
        self._buf = bytearray()
        self.max_frame_bytes = max_frame_bytes

    def feed(self, data: bytes) -> None:
        self._buf += data

    def next_message(self) -> dict[str, Any] | None:
        if len(self._buf) < HEADER_BYTES:
            return None
        length = payload_length_from_header(bytes(self._buf[:HEADER_BYTES]), self.max_frame_bytes)
        end = HEADER_BYTES + length
        if len(self._buf) < end:
            return None
        payload = bytes(self._buf[HEADER_BYTES:end])
        del self._buf[:end]
        return message_from_payload(payload)


# transfers ---------------------------------------------------------------------------


def transfer_checksum(parts: Iterable[tuple[str, bytes]]) -> str:
    """SHA-256 (hex) over the parts' bytes, concatenated in the given order.

    Parameters
    ----------
    parts : iterable of (name, bytes)
        The parts in the order they are declared in ``load_begin``. Names are not
        hashed: the order and the declared sizes fix the split.
    """
    h = hashlib.sha256()
    for _name, data in parts:
        h.update(data)
    return h.hexdigest()


@dataclass(frozen=True)
class TransferPlan:
    """The frames of one transfer, before framing."""

    begin: dict[str, Any]
    chunks: list[dict[str, Any]]
    end: dict[str, Any]

    def messages(self) -> list[dict[str, Any]]:
        return [self.begin, *self.chunks, self.end]


def transfer_messages(kind: str, name: str, parts: list[tuple[str, bytes]], *, robot: str | None = None,
                      transfer: str = "t1", chunk_bytes: int = CHUNK_BYTES,
                      meta: Mapping[str, Any] | None = None) -> TransferPlan:
    """The ``load_begin`` / ``load_chunk`` / ``load_end`` messages of one transfer.

    Parameters
    ----------
    kind : {"program", "block"}
        A DSME program (parts ``pgm``, ``rpy``, ``rule``) for ``robot``, or the block
        geometry (one part ``block``, JSON; see :func:`olp_dsme_controller.touch.block_world_from_json`).
    name : str
        The program (or block) name, e.g. ``"FR65-74sl"``.
    parts : list of (part name, bytes)
        The parts in transfer order.
    robot : str, optional
        The robot channel (required for programs).
    transfer : str
        The transfer id, unique within the connection.
    chunk_bytes : int
        Raw bytes per chunk; chunks never span two parts.
    """
    begin: dict[str, Any] = {"type": "load_begin", "transfer": transfer, "kind": kind, "name": name}
    if robot is not None:
        begin["robot"] = robot
    begin["parts"] = [{"name": n, "size": len(d)} for n, d in parts]
    begin["sha256"] = transfer_checksum(parts)
    if meta:
        begin["meta"] = dict(meta)
    chunks: list[dict[str, Any]] = []
    for n, data in parts:
        for off in range(0, len(data), chunk_bytes):
            chunks.append({"type": "load_chunk", "transfer": transfer, "part": n, "offset": off,
                           "data": base64.b64encode(data[off:off + chunk_bytes]).decode("ascii")})
    end = {"type": "load_end", "transfer": transfer}
    return TransferPlan(begin, chunks, end)


def chunk_bytes_from_message(msg: Mapping[str, Any]) -> bytes:
    """The raw bytes of a ``load_chunk`` (strict base64).

    Raises
    ------
    ProtocolError
        ``bad_message`` when ``data`` is missing or not valid base64.
    """
    data = msg.get("data")
    if not isinstance(data, str):
        raise ProtocolError(E_BAD_MESSAGE, "load_chunk needs a base64 string 'data'")
    try:
        return base64.b64decode(data.encode("ascii"), validate=True)
    except (ValueError, UnicodeEncodeError):
        raise ProtocolError(E_BAD_MESSAGE, "load_chunk 'data' is not valid base64") from None
