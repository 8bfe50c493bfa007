"""A blocking client of the DSME controller (``olp-dsme/1``), with timeouts and retries.

Used by the ``link`` stage, ``olp controller send dsme`` and the bench. stdlib only::

    with DsmeClient("127.0.0.1", 7531) as c:
        c.load_program("R1", "FR65-74sl", {"pgm": b"...", "rpy": b"...", "rule": b"..."})
        c.start("R1", speed=0)
        status = c.wait_done("R1", timeout_s=600)
        trace = c.trace("R1")

Connecting retries with exponential backoff (a controller that is not up yet); a
controller that never answers raises :class:`olp_core.errors.ControllerError` naming
the address and the attempts. An ``error`` frame from the server raises
:class:`ControllerReplyError` carrying its code and, for program errors, the file and
line.

Faults never hang and never escape as anything but :class:`ControllerError`: every reply
is awaited at most ``timeout_s`` (a peer trickling bytes is cut at that deadline too),
every send may block at most ``timeout_s`` (a peer that does not read), a dropped
connection or a controller restarted under a run is reported with the address and the
request that was waiting, and a reply that lacks the fields its type promises (or is no
frame at all) is a ``ControllerError`` naming the field.
"""

from __future__ import annotations

import collections
import select
import socket
import time
from typing import Any, Iterable, Mapping

from olp_core.errors import ControllerError
from olp_dsme_controller import protocol as P

DEFAULT_PORT = 7531
TRACE_PART_FIELDS = {"robot": str, "model": str, "dt_s": (int, float), "joint_names": list, "state": str,
                     "run": int, "total": int, "positions": list, "tcp": list, "arc_on": list, "line": list}
"""The fields of a ``trace_part`` reply and their JSON types."""
MAX_TRACE_SAMPLES = 12_000_000
"""Longest trace :meth:`DsmeClient.trace` fetches: 12 million 16 ms samples (53 h of robot time)."""


class ControllerReplyError(ControllerError):
    """The controller answered with an ``error`` frame.

    Attributes
    ----------
    code : str
        The protocol error code (``program``, ``checksum``, ``unknown_robot``, ...).
    line, file : int or None, str or None
        Where a program error is, when the controller says.
    reply : dict
        The whole error message.
    """

    def __init__(self, reply: Mapping[str, Any]) -> None:
        self.reply = dict(reply)
        self.code = str(reply.get("code", "error"))
        self.line = reply.get("line")
        self.file = reply.get("file")
        where = ""
        if self.file:
            where = f"{self.file}:{self.line}: " if self.line is not None else f"{self.file}: "
        elif self.line is not None:
            where = f"line {self.line}: "
        super().__init__(f"controller refused ({self.code}): {where}{reply.get('message', '')}")


class DsmeClient:
    """One connection to a DSME controller (real or emulated).

    Parameters
    ----------
    host, port : str, int
        The controller's address (loopback by default).
    timeout_s : float
        Socket timeout for connecting and for each reply, s.
    connect_attempts : int
        Connection attempts before giving up (>= 1).
    backoff_s, backoff_max_s : float
        First wait between attempts and its cap, s; the wait doubles after each failure.
    max_frame_bytes : int
        Largest frame accepted from the server, bytes.
    """

    def __init__(self, host: str = "127.0.0.1", port: int = DEFAULT_PORT, *, timeout_s: float = 10.0,
                 connect_attempts: int = 6, backoff_s: float = 0.1, backoff_max_s: float = 3.0,
                 max_frame_bytes: int = P.MAX_FRAME_BYTES, client_name: str = "olp",
                 protocol: str = P.PROTOCOL) -> None:
        self.host, self.port = host, int(port)
        self.timeout_s = float(timeout_s)
        self.connect_attempts = max(1, int(connect_attempts))
        self.backoff_s, self.backoff_max_s = float(backoff_s), float(backoff_max_s)
        self.client_name = client_name
        self.protocol = protocol
        self._sock: socket.socket | None = None
        self._buf = P.FrameBuffer(max_frame_bytes)
        self._next_id = 1
        self.server_hello: dict[str, Any] | None = None
        self.events: collections.deque[dict[str, Any]] = collections.deque(maxlen=100_000)
        """``state`` and ``done`` frames received so far (oldest dropped past 100 000)."""
        self.attempts_used = 0

    # -- connection --------------------------------------------------------------------
    @property
    def endpoint(self) -> str:
        return f"{self.host}:{self.port}"

    def connect(self) -> dict[str, Any]:
        """Connect (with retries and backoff) and exchange ``hello``; returns the server's hello."""
        wait = self.backoff_s
        last: BaseException | None = None
        for attempt in range(1, self.connect_attempts + 1):
            self.attempts_used = attempt
            try:
                self._sock = socket.create_connection((self.host, self.port), timeout=self.timeout_s)
                self._sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
                self.server_hello = self.request({"type": "hello", "protocol": self.protocol,
                                                  "client": self.client_name}, expect=("hello",))
                return self.server_hello
            except ControllerReplyError as exc:
                self.close()
                if exc.code != P.E_BUSY or attempt == self.connect_attempts:
                    raise
                last = exc  # every connection slot taken: one may free up
                time.sleep(wait)
                wait = min(wait * 2.0, self.backoff_max_s)
            except (OSError, ControllerError) as exc:
                last = exc
                self.close()
                if attempt < self.connect_attempts:
                    time.sleep(wait)
                    wait = min(wait * 2.0, self.backoff_max_s)
        raise ControllerError(f"controller at {self.endpoint} never answered ({self.connect_attempts} attempts, "
                              f"last error: {_describe(last)})")

    def close(self) -> None:
        if self._sock is not None:
            try:
                self._sock.close()
            finally:
                self._sock = None
                self._buf = P.FrameBuffer(self._buf.max_frame_bytes)

    def __enter__(self) -> "DsmeClient":
        self.connect()
        return self

    def __exit__(self, *exc: Any) -> None:
        if self._sock is not None:
            try:
                self.request({"type": "bye"}, expect=("bye",), timeout_s=2.0)
            except (ControllerError, OSError):
                pass
        self.close()

    # -- frames ------------------------------------------------------------------------
    def _new_id(self) -> int:
        i = self._next_id
        self._next_id += 1
        return i

    def send(self, message: dict[str, Any]) -> None:
        """Send one message as a frame (no reply awaited)."""
        self.send_raw(P.encode_frame(message))

    def send_raw(self, data: bytes) -> None:
        """Send bytes; blocks at most ``timeout_s`` for a controller that does not read."""
        if self._sock is None:
            raise ControllerError(f"not connected to {self.endpoint}")
        try:
            self._sock.settimeout(self.timeout_s)
            self._sock.sendall(data)
        except socket.timeout:
            self.close()
            raise ControllerError(f"controller at {self.endpoint} did not take our data within {self.timeout_s:g} s "
                                  f"(it does not read); connection closed") from None
        except OSError as exc:
            self.close()
            raise ControllerError(f"lost the connection to {self.endpoint}: {_describe(exc)}") from None

    def receive(self, timeout_s: float | None = None, *, waiting_for: str = "a message",
                budget_s: float | None = None) -> dict[str, Any]:
        """The next message from the server (any type), within ``timeout_s`` (default ``timeout_s`` of the client).

        Raises
        ------
        ControllerError
            On timeout, a bad frame, a lost or closed connection; the message names the
            address, ``waiting_for`` and (on timeout) ``budget_s``, the whole time the caller
            allowed (default ``timeout_s``).
        """
        if self._sock is None:
            raise ControllerError(f"not connected to {self.endpoint}")
        deadline = time.monotonic() + (self.timeout_s if timeout_s is None else timeout_s)
        while True:
            try:
                msg = self._buf.next_message()
            except P.ProtocolError as exc:
                self.close()
                raise ControllerError(f"controller at {self.endpoint} sent a bad frame while we waited for "
                                      f"{waiting_for}: {exc.message}") from None
            if msg is not None:
                return msg
            left = deadline - time.monotonic()
            if left <= 0:
                allowed = budget_s if budget_s is not None else self.timeout_s if timeout_s is None else timeout_s
                raise ControllerError(f"controller at {self.endpoint} did not answer within {allowed:g} s "
                                      f"(waiting for {waiting_for})")
            self._sock.settimeout(left)
            try:
                data = self._sock.recv(1 << 16)
            except socket.timeout:
                continue
            except OSError as exc:
                self.close()
                raise ControllerError(f"lost the connection to {self.endpoint} while we waited for {waiting_for}: "
                                      f"{_describe(exc)}") from None
            if not data:
                self.close()
                raise ControllerError(f"controller at {self.endpoint} closed the connection while we waited for "
                                      f"{waiting_for}")
            self._buf.feed(data)

    def request(self, message: dict[str, Any], *, expect: Iterable[str] = (), timeout_s: float | None = None,
                also: Iterable[int] = ()) -> dict[str, Any]:
        """Send ``message`` with a fresh ``id`` and return the reply carrying that id.

        ``state``/``done`` frames arriving meanwhile go to :attr:`events`. An ``error``
        reply (to this id or to one of the ids in ``also``) raises
        :class:`ControllerReplyError`; a reply of a type not in ``expect`` (when given)
        raises :class:`ControllerError`.
        """
        rid = self._new_id()
        message = {**message, "id": rid}
        self.send(message)
        return self._reply_for(rid, expect=tuple(expect), timeout_s=timeout_s, also=set(also),
                               what=str(message.get("type")))

    def _reply_for(self, rid: int, *, expect: tuple[str, ...], timeout_s: float | None,
                   also: set[int], what: str = "a request") -> dict[str, Any]:
        budget = self.timeout_s if timeout_s is None else timeout_s
        deadline = time.monotonic() + budget
        while True:
            msg = self.receive(max(0.001, deadline - time.monotonic()), waiting_for=f"the reply to {what!r}",
                               budget_s=budget)
            mid = msg.get("id")
            if msg["type"] == "error" and (mid == rid or mid in also or mid is None):
                raise ControllerReplyError(msg)
            if msg["type"] == "error":
                continue  # an error for an earlier request nobody waits for any more
            if mid == rid:
                if expect and msg["type"] not in expect:
                    raise ControllerError(f"controller at {self.endpoint} answered {msg['type']!r}, expected "
                                          f"{' or '.join(expect)}")
                return msg
            if msg["type"] in ("state", "done"):
                self.events.append(msg)

    # -- commands ----------------------------------------------------------------------
    def _refusal_so_far(self, ids: set[int]) -> None:
        """Raise the controller's ``error`` to one of ``ids`` if one has arrived already (does not wait)."""
        assert self._sock is not None
        readable, _, _ = select.select([self._sock], [], [], 0)
        if not readable:
            return
        try:
            data = self._sock.recv(1 << 16)
        except OSError as exc:
            self.close()
            raise ControllerError(f"lost the connection to {self.endpoint} during a transfer: "
                                  f"{_describe(exc)}") from None
        if not data:
            self.close()
            raise ControllerError(f"controller at {self.endpoint} closed the connection during a transfer")
        self._buf.feed(data)
        try:
            while (msg := self._buf.next_message()) is not None:
                if msg["type"] == "error" and (msg.get("id") in ids or msg.get("id") is None):
                    raise ControllerReplyError(msg)
                if msg["type"] in ("state", "done"):
                    self.events.append(msg)
        except P.ProtocolError as exc:
            self.close()
            raise ControllerError(f"controller at {self.endpoint} sent a bad frame during a transfer: "
                                  f"{exc.message}") from None

    def _transfer(self, plan: P.TransferPlan, fields: tuple[str, ...]) -> dict[str, Any]:
        self.request(plan.begin, expect=("ack",))
        ids: set[int] = set()
        for i, chunk in enumerate(plan.chunks):
            rid = self._new_id()
            ids.add(rid)
            self.send({**chunk, "id": rid})
            if i % 16 == 15:  # a refused chunk ends the transfer now, not after every byte was sent
                self._refusal_so_far(ids)
        return self._checked(self.request(plan.end, expect=("loaded",), also=ids), fields)

    def _checked(self, reply: dict[str, Any], fields: Mapping[str, type] | Iterable[str]) -> dict[str, Any]:
        """``reply`` when it has every field (of the given type); else a ControllerError naming the field."""
        types = dict(fields) if isinstance(fields, Mapping) else dict.fromkeys(fields, object)
        for name, kind in types.items():
            value = reply.get(name)
            if name not in reply or not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
                raise ControllerError(f"controller at {self.endpoint} answered {reply.get('type')!r} without "
                                      f"{'a valid ' if name in reply else ''}{name!r}")
        return reply

    def _positions_of_f64(self, robot: str, part: dict[str, Any]) -> list[list[float]]:
        """The rows of a ``trace_part``'s ``positions_f64`` (base64, little-endian float64,
        ``len(joint_names)`` per row); a ControllerError when it is not that or not finite."""
        import base64
        import binascii

        import numpy as np

        dof = len(part["joint_names"])
        try:
            raw = base64.b64decode(part["positions_f64"], validate=True)
        except (binascii.Error, ValueError):
            raw = None
        if raw is None or dof == 0 or len(raw) % (8 * dof):
            raise ControllerError(f"controller at {self.endpoint} sent robot {robot}'s positions_f64 that are not "
                                  f"base64 rows of {dof} float64 values")
        rows = np.frombuffer(raw, "<f8").reshape(-1, dof)
        if not np.isfinite(rows).all():
            raise ControllerError(f"controller at {self.endpoint} sent robot {robot}'s positions that are not finite")
        return rows.astype(float).tolist()

    def load_program(self, robot: str, name: str, parts: Mapping[str, bytes]) -> dict[str, Any]:
        """Transfer a program (parts ``pgm``, ``rpy``, ``rule``) to ``robot``; returns ``loaded``
        (``name``, ``sha256``, ``lines``)."""
        ordered = [(p, bytes(parts[p])) for p in P.PROGRAM_PARTS]
        tid = f"p{self._next_id}"
        return self._transfer(P.transfer_messages("program", name, ordered, robot=robot, transfer=tid),
                              ("name", "sha256", "lines"))

    def load_block(self, name: str, block_json: bytes) -> dict[str, Any]:
        """Transfer the block geometry (JSON, see :func:`~olp_dsme_controller.touch.block_json`); returns
        ``loaded`` (``name``, ``sha256``, ``meshes``, ``triangles``)."""
        tid = f"b{self._next_id}"
        return self._transfer(P.transfer_messages("block", name, [("block", block_json)], transfer=tid),
                              ("name", "sha256", "meshes", "triangles"))

    def set_deviation(self, x_mm: float = 0.0, y_mm: float = 0.0, z_mm: float = 0.0,
                      rz_deg: float = 0.0) -> dict[str, Any]:
        """Move the emulated real block away from its CAD pose (mm, deg about Z of {W})."""
        return self.request({"type": "set_deviation", "x_mm": x_mm, "y_mm": y_mm, "z_mm": z_mm,
                             "rz_deg": rz_deg}, expect=("ok",))

    def start(self, robot: str, speed: float | None = None) -> dict[str, Any]:
        """Start the loaded program; ``speed`` is a multiple of real time (0: as fast as possible)."""
        msg: dict[str, Any] = {"type": "start", "robot": robot}
        if speed is not None:
            msg["speed"] = speed
        return self.request(msg, expect=("started",))

    def stop(self, robot: str) -> dict[str, Any]:
        return self.request({"type": "stop", "robot": robot}, expect=("status",))

    def status(self, robot: str | None = None) -> dict[str, Any]:
        msg: dict[str, Any] = {"type": "status"}
        if robot is not None:
            msg["robot"] = robot
        return self._checked(self.request(msg, expect=("status",)), ("state",) if robot is not None else ("robots",))

    def subscribe(self, robot: str) -> dict[str, Any]:
        return self.request({"type": "subscribe", "robot": robot}, expect=("subscribed",))

    def ping(self) -> dict[str, Any]:
        return self.request({"type": "ping"}, expect=("pong",))

    def wait_done(self, robot: str, *, timeout_s: float = 600.0, poll_s: float = 0.05) -> dict[str, Any]:
        """Poll ``status`` until the robot's run is over; returns the final status.

        Raises
        ------
        ControllerError
            When the run is still going after ``timeout_s``.
        """
        deadline = time.monotonic() + timeout_s
        while True:
            st = self.status(robot)
            if st.get("state") not in ("running",):
                return st
            if time.monotonic() > deadline:
                raise ControllerError(f"robot {robot} on {self.endpoint} still running after {timeout_s:g} s")
            time.sleep(poll_s)

    def trace(self, robot: str, *, max_samples: int = MAX_TRACE_SAMPLES,
              fields: Iterable[str] | None = None, binary: bool = False) -> dict[str, Any]:
        """The whole execution trace of the robot's last run, fetched part by part.

        ``fields``: only these per-sample lists (some of ``positions``, ``tcp``, ``arc_on``,
        ``line``; default all): a caller that does not need the TCP (the ``link`` stage)
        saves the controller computing and sending it. ``binary``: the positions travel as
        exact float64 bytes (``positions_f64``, base64) instead of decimal text; the result
        is the same.

        Returns
        -------
        dict
            ``robot``, ``model``, ``dt_s``, ``joint_names``, ``positions`` (n × dof, deg/mm),
            ``tcp`` (n × 6: x, y, z mm and roll, pitch, yaw deg in {W}), ``arc_on`` (n),
            ``line`` (n) (those asked for), ``state``.

        Raises
        ------
        ControllerError
            When a part lacks a field, its lists differ in length, or the trace announces
            more than ``max_samples`` samples.
        """
        columns = ("positions", "tcp", "arc_on", "line")
        wanted = columns if fields is None else tuple(c for c in columns if c in set(fields))
        if not wanted or (fields is not None and set(fields) - set(columns)):
            raise ValueError(f"trace fields are some of {', '.join(columns)}, not {fields!r}")
        expect = {k: v for k, v in TRACE_PART_FIELDS.items() if k not in columns or k in wanted}
        binary = binary and "positions" in wanted
        if binary:
            del expect["positions"]
            expect["positions_f64"] = str
        out: dict[str, Any] | None = None
        start = 0
        while True:
            req: dict[str, Any] = {"type": "trace", "robot": robot, "start": start}
            if fields is not None:
                req["fields"] = list(wanted)
            if binary:
                req["binary"] = True
            part = self._checked(self.request(req, expect=("trace_part",)), expect)
            if binary:
                part["positions"] = self._positions_of_f64(robot, part)
            n = len(part[wanted[0]])
            if any(len(part[k]) != n for k in wanted) or part["total"] > max_samples:
                raise ControllerError(f"controller at {self.endpoint} sent a trace part of robot {robot} with "
                                      f"lists of different lengths or more than {max_samples} samples in all")
            if out is None:
                out = {k: part[k] for k in ("robot", "model", "dt_s", "joint_names", "state", "run")}
                out.update({k: [] for k in wanted})
            elif part["run"] != out["run"]:
                raise ControllerError(f"robot {robot}: a new run started while its trace was fetched")
            for key in wanted:
                out[key].extend(part[key])
            start += n
            if not n or start >= part["total"]:
                out["state"] = part["state"]
                return out

def _describe(exc: BaseException | None) -> str:
    if exc is None:
        return "none"
    if isinstance(exc, ControllerError):
        return str(exc)
    return f"{type(exc).__name__}: {exc.strerror or exc}" if isinstance(exc, OSError) else str(exc)
