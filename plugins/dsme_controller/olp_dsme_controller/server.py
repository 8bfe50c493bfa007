"""The DSME controller emulator: an asyncio TCP server speaking ``olp-dsme/1``.

One server hosts several robots, each its own *channel* (program, run, trace,
subscribers). A started program runs in its own thread — like the paper's multi-thread
simulation driven by a 16 ms timer (seed 1 §3) — so robots run concurrently without
sharing any mutable state; the event loop only moves frames.

Limits (:class:`ServerLimits`): frame size, number of connections, idle timeout,
time to complete a started frame, write timeout, transfer size. A protocol violation
gets an ``error`` frame; only that connection is closed (when its byte stream cannot be
trusted any more), the server keeps serving the others.

Commit rule: a transfer lives in its connection; it is committed (program parsed and
installed on the channel, or block geometry installed on the server) only on
``load_end`` when every declared byte arrived and the SHA-256 matches. A connection that
vanishes mid-transfer leaves nothing loaded and nothing running.
"""

from __future__ import annotations

import asyncio
import contextlib
import itertools
import logging
import threading
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable

from olp_dsme_controller import protocol as P

if TYPE_CHECKING:
    from olp_core.domain.cell import Gantry, RobotMount
    from olp_dsme_controller.touch import BlockWorld

log = logging.getLogger("olp.dsme.emulator")

SERVER_NAME = "olp-dsme-emulator"
DEFAULT_HOST = "127.0.0.1"


@dataclass(frozen=True)
class ServerLimits:
    """Bounds that keep one client from stopping the server.

    Attributes
    ----------
    max_frame_bytes : int
        Largest accepted frame payload, bytes.
    max_connections : int
        Open connections at once; one more is answered ``busy`` and closed.
    idle_timeout_s : float
        A connection with no frame for this long (and no live subscription) is closed, s.
    frame_timeout_s : float
        Time a frame may take from its first header byte to its last payload byte, s.
    write_timeout_s : float
        Time a reply may wait for a client that does not read, s; then the connection is closed.
    max_transfer_bytes : int
        Total declared size of one transfer, bytes.
    max_transfers : int
        Open transfers per connection.
    max_stream_lag : int
        A subscriber more than this many samples behind skips ahead (the skipped samples
        are counted in ``dropped``; the trace keeps them all).
    """

    max_frame_bytes: int = P.MAX_FRAME_BYTES
    max_connections: int = 16
    idle_timeout_s: float = 60.0
    frame_timeout_s: float = 10.0
    write_timeout_s: float = 10.0
    max_transfer_bytes: int = P.MAX_TRANSFER_BYTES
    max_transfers: int = 4
    max_stream_lag: int = 250


# --------------------------------------------------------------------------------------
# robot channels
# --------------------------------------------------------------------------------------


@dataclass
class LoadedProgram:
    """A committed program: its name, checksum, parts (bytes) and the parsed program."""

    name: str
    sha256: str
    parts: dict[str, bytes]
    parsed: Any


class Run:
    """One execution of a program on a channel; written by the run's thread only."""

    _ids = itertools.count(1)

    def __init__(self, program: LoadedProgram, speed: float) -> None:
        self.id = next(Run._ids)
        self.program = program
        self.speed = speed
        self.samples: list[Any] = []  # interpreter.Sample, appended by the thread
        self.state = "running"
        self.error: dict[str, Any] | None = None
        self.lines_executed = 0
        self.line: int | None = None
        self.report: dict[str, Any] = {}
        self.stop_event = threading.Event()
        self.thread: threading.Thread | None = None
        self.started_wall = time.monotonic()
        self.wall_s: float | None = None

    @property
    def finished(self) -> bool:
        return self.state != "running"


class RobotChannel:
    """One robot of the server: its controller, committed program, current run, subscribers."""

    def __init__(self, name: str, controller: Any, server: "EmulatorServer") -> None:
        self.name = name
        self.controller = controller
        self.server = server
        self.program: LoadedProgram | None = None
        self.run: Run | None = None
        self.wakers: set[asyncio.Event] = set()
        self._wake_pending = threading.Event()

    # -- state ---------------------------------------------------------------------
    @property
    def state(self) -> str:
        if self.run is not None:
            return self.run.state
        return "loaded" if self.program is not None else "idle"

    @property
    def running(self) -> bool:
        return self.run is not None and not self.run.finished

    def status(self) -> dict[str, Any]:
        run = self.run
        out: dict[str, Any] = {
            "type": "status", "robot": self.name, "state": self.state,
            "model": self.controller.model_name,
            "program": self.program.name if self.program else None,
            "sha256": self.program.sha256 if self.program else None,
        }
        if run is not None:
            n = len(run.samples)
            out.update({
                "run": run.id, "line": run.line, "lines_executed": run.lines_executed, "samples": n,
                "cycle_time_s": round(max(0, n - 1) * self.controller.dt_s, 6) if run.finished else None,
                "error": run.error, "speed": run.speed,
            })
            if run.finished:
                out["report"] = run.report
        return out

    # -- thread -> loop notification ---------------------------------------------------
    def notify_from_thread(self, loop: asyncio.AbstractEventLoop) -> None:
        """Wake the subscribers (coalesced: at most one pending callback)."""
        if not self._wake_pending.is_set():
            self._wake_pending.set()
            with contextlib.suppress(RuntimeError):  # loop closed during shutdown
                loop.call_soon_threadsafe(self._wake)

    def _wake(self) -> None:
        self._wake_pending.clear()
        for ev in list(self.wakers):
            ev.set()

    # -- running -----------------------------------------------------------------------
    def start(self, speed: float, world: "BlockWorld | None", loop: asyncio.AbstractEventLoop) -> Run:
        assert self.program is not None
        run = Run(self.program, speed)
        self.run = run
        run.thread = threading.Thread(target=self._execute, args=(run, world, loop),
                                      name=f"dsme-{self.name}-run{run.id}", daemon=True)
        run.thread.start()
        return run

    def _execute(self, run: Run, world: "BlockWorld | None", loop: asyncio.AbstractEventLoop) -> None:
        from olp_dsme_controller.interpreter import ProgramRuntimeError

        dt = self.controller.dt_s
        t0 = time.monotonic()
        execution = self.controller.execute(run.program.parsed, world=world, stop=run.stop_event)
        try:
            for sample in execution:
                run.samples.append(sample)
                run.line = sample.line
                run.lines_executed = execution.lines_executed
                if len(run.samples) % 8 == 0:
                    self.notify_from_thread(loop)
                if run.stop_event.is_set():
                    break
                if run.speed > 0:
                    ahead = t0 + len(run.samples) * dt / run.speed - time.monotonic()
                    if ahead > 0:
                        run.stop_event.wait(ahead)
            run.lines_executed = execution.lines_executed
            run.report = execution.report()
            run.state = "stopped" if run.stop_event.is_set() else "done"
        except ProgramRuntimeError as exc:
            run.lines_executed = execution.lines_executed
            run.report = execution.report()
            run.error = {"code": exc.code, "message": exc.message, "line": exc.line,
                         "instruction": exc.instruction, "file": exc.file}
            run.state = "error"
        except Exception as exc:  # noqa: BLE001 - an emulator bug must not kill the server
            log.exception("robot %s: internal error", self.name)
            run.error = {"code": "internal", "message": f"{type(exc).__name__}: {exc}", "line": run.line,
                         "file": None}
            run.state = "error"
        finally:
            run.wall_s = time.monotonic() - t0
            self.notify_from_thread(loop)


# --------------------------------------------------------------------------------------
# connections
# --------------------------------------------------------------------------------------


@dataclass
class Transfer:
    """A transfer in progress (lives in its connection; discarded when it closes)."""

    id: str
    kind: str
    name: str
    robot: str | None
    sizes: list[tuple[str, int]]
    sha256: str
    meta: dict[str, Any]
    data: dict[str, bytearray] = field(default_factory=dict)

    def received(self) -> int:
        return sum(len(b) for b in self.data.values())


class Connection:
    def __init__(self, server: "EmulatorServer", reader: asyncio.StreamReader,
                 writer: asyncio.StreamWriter) -> None:
        self.server = server
        self.reader = reader
        self.writer = writer
        self.transfers: dict[str, Transfer] = {}
        self.subscriptions: dict[str, asyncio.Task] = {}
        self.closed = False
        self.peer = writer.get_extra_info("peername")

    async def send(self, message: dict[str, Any]) -> None:
        await self.send_many([message])

    async def send_many(self, messages: list[dict[str, Any]]) -> None:
        if self.closed:
            return
        self.writer.write(b"".join(P.encode_frame(m) for m in messages))
        try:
            await asyncio.wait_for(self.writer.drain(), self.server.limits.write_timeout_s)
        except (asyncio.TimeoutError, ConnectionError):
            self.close()
            raise ConnectionResetError("client does not read its replies") from None

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            for task in self.subscriptions.values():
                task.cancel()
            self.transfers.clear()
            with contextlib.suppress(Exception):
                self.writer.close()


# --------------------------------------------------------------------------------------
# the server
# --------------------------------------------------------------------------------------


def default_controller_factory(mount: "RobotMount", gantry: "Gantry | None") -> Any:
    """The real DSME controller of one robot (interpreter, motion, kinematics)."""
    from olp_dsme_controller.interpreter import RobotController

    return RobotController.for_mount(mount, gantry)


class EmulatorServer:
    """The emulator: robot channels plus an asyncio TCP server.

    Parameters
    ----------
    robots : list of RobotMount
        The robots it hosts (name, registered model, gantry/zone/base), one channel each.
    gantry : Gantry, optional
        The cell's gantry, when the robots hang from one.
    world : BlockWorld, optional
        Block geometry for touch sensing (may also be sent with a ``block`` transfer).
    limits : ServerLimits, optional
    speed : float
        Default execution speed as a multiple of real time (``1.0``: a sample every
        16 ms like the real controller; ``0``: as fast as possible). ``start`` may override it.
    controller_factory : callable, optional
        ``factory(mount, gantry)`` returning a robot controller; defaults to
        :class:`olp_dsme_controller.interpreter.RobotController`.
    """

    def __init__(self, robots: list["RobotMount"], *, gantry: "Gantry | None" = None,
                 world: "BlockWorld | None" = None, limits: ServerLimits | None = None, speed: float = 1.0,
                 controller_factory: Callable[["RobotMount", "Gantry | None"], Any] | None = None) -> None:
        if not robots:
            raise ValueError("the emulator needs at least one robot")
        factory = controller_factory or default_controller_factory
        self.limits = limits or ServerLimits()
        self.speed = float(speed)
        self.world = world
        self.channels: dict[str, RobotChannel] = {}
        for mount in robots:
            if mount.name in self.channels:
                raise ValueError(f"robot {mount.name!r} given twice")
            self.channels[mount.name] = RobotChannel(mount.name, factory(mount, gantry), self)
        self.connections: set[Connection] = set()
        self.frames_in = 0
        self.frames_out = 0
        self.errors_sent = 0
        self._server: asyncio.base_events.Server | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._handlers: set[asyncio.Task] = set()

    # -- lifecycle -----------------------------------------------------------------------
    async def start(self, host: str = DEFAULT_HOST, port: int = 0) -> tuple[str, int]:
        """Bind and start accepting; returns the bound (host, port)."""
        self._loop = asyncio.get_running_loop()
        self._server = await asyncio.start_server(self._on_client, host, port,
                                                  limit=self.limits.max_frame_bytes + P.HEADER_BYTES)
        sock = self._server.sockets[0].getsockname()
        return sock[0], sock[1]

    @property
    def address(self) -> tuple[str, int]:
        assert self._server is not None, "server not started"
        s = self._server.sockets[0].getsockname()
        return s[0], s[1]

    async def serve_forever(self) -> None:
        assert self._server is not None
        async with self._server:
            await self._server.serve_forever()

    async def stop(self) -> None:
        """Stop accepting, close every connection, stop every running program and join its thread."""
        if self._server is not None:
            self._server.close()
        for conn in list(self.connections):
            conn.close()
        for task in list(self._handlers):
            task.cancel()
        if self._handlers:
            await asyncio.gather(*self._handlers, return_exceptions=True)
        for ch in self.channels.values():
            if ch.run is not None:
                ch.run.stop_event.set()
        for ch in self.channels.values():
            if ch.run is not None and ch.run.thread is not None:
                await asyncio.to_thread(ch.run.thread.join, 10.0)
        if self._server is not None:
            with contextlib.suppress(Exception):
                await self._server.wait_closed()

    # -- per connection --------------------------------------------------------------------
    async def _on_client(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        task = asyncio.current_task()
        assert task is not None
        self._handlers.add(task)
        conn = Connection(self, reader, writer)
        try:
            if len(self.connections) >= self.limits.max_connections:
                await self._send_error(conn, P.E_BUSY,
                                       f"too many connections (limit {self.limits.max_connections})")
                return
            self.connections.add(conn)
            await self._serve_connection(conn)
        except (ConnectionError, asyncio.IncompleteReadError, asyncio.CancelledError):
            pass
        except Exception:  # noqa: BLE001 - never let one client take the server down
            log.exception("connection %s: internal error", conn.peer)
        finally:
            self.connections.discard(conn)
            conn.close()
            self._handlers.discard(task)

    async def _send_error(self, conn: Connection, code: str, message: str, *,
                          request: dict[str, Any] | None = None, **extra: Any) -> None:
        self.errors_sent += 1
        with contextlib.suppress(ConnectionError):
            await conn.send(P.error_message(code, message, request=request, **extra))
            self.frames_out += 1

    async def _read_message(self, conn: Connection) -> dict[str, Any] | None:
        """The next message; ``None`` on a clean EOF between frames.

        Raises ProtocolError (fatal) for header problems, timeouts, truncation.
        """
        lim = self.limits
        while True:
            try:
                first = await asyncio.wait_for(conn.reader.readexactly(1), lim.idle_timeout_s)
                break
            except asyncio.IncompleteReadError:
                return None
            except asyncio.TimeoutError:
                if conn.subscriptions:
                    continue
                raise P.ProtocolError(P.E_IDLE, f"no frame for {lim.idle_timeout_s:g} s; closing",
                                      fatal=True) from None
        try:
            rest = await asyncio.wait_for(conn.reader.readexactly(P.HEADER_BYTES - 1), lim.frame_timeout_s)
            length = P.payload_length_from_header(first + rest, lim.max_frame_bytes)
            payload = await asyncio.wait_for(conn.reader.readexactly(length), lim.frame_timeout_s)
        except asyncio.TimeoutError:
            raise P.ProtocolError(P.E_TIMEOUT, f"frame not completed within {lim.frame_timeout_s:g} s",
                                  fatal=True) from None
        except asyncio.IncompleteReadError as exc:
            raise P.ProtocolError(P.E_BAD_FRAME, f"truncated frame ({len(exc.partial)} bytes of "
                                  f"{exc.expected} arrived)", fatal=True) from None
        self.frames_in += 1
        return P.message_from_payload(payload)

    async def _serve_connection(self, conn: Connection) -> None:
        # handshake ----------------------------------------------------------------------
        try:
            hello = await self._read_message(conn)
        except P.ProtocolError as exc:
            await self._send_error(conn, exc.code, exc.message)
            return
        if hello is None:
            return
        if hello.get("type") != "hello":
            await self._send_error(conn, P.E_HANDSHAKE, f"the first frame must be 'hello', not "
                                   f"{str(hello.get('type'))[:40]!r}", request=hello)
            return
        if hello.get("protocol") != P.PROTOCOL:
            await self._send_error(conn, P.E_VERSION, f"protocol {str(hello.get('protocol'))[:40]!r} is not "
                                   f"supported; this server speaks {P.PROTOCOL!r}", request=hello)
            return
        await conn.send(self._hello_reply(hello))
        self.frames_out += 1
        # requests -----------------------------------------------------------------------
        while not conn.closed:
            try:
                msg = await self._read_message(conn)
            except P.ProtocolError as exc:
                await self._send_error(conn, exc.code, exc.message)
                if exc.fatal:
                    return
                continue
            if msg is None:
                return
            try:
                reply = await self._dispatch(conn, msg)
            except _ErrorReply as exc:
                self.errors_sent += 1
                payload = dict(exc.payload)
                for key in ("id", "robot"):
                    if key in msg and key not in payload:
                        payload[key] = msg[key]
                await conn.send(payload)
                continue
            except P.ProtocolError as exc:
                await self._send_error(conn, exc.code, exc.message, request=msg)
                if exc.fatal:
                    return
                continue
            if reply is not None:
                if "id" in msg:
                    reply.setdefault("id", msg["id"])
                await conn.send(reply)
                self.frames_out += 1
            if msg.get("type") == "bye":
                return

    def _hello_reply(self, hello: dict[str, Any]) -> dict[str, Any]:
        from olp_dsme_controller import __version__

        reply = {"type": "hello", "protocol": P.PROTOCOL, "server": f"{SERVER_NAME} {__version__}",
                 "robots": [{"name": n, "model": ch.controller.model_name,
                             "joint_names": list(ch.controller.joint_names)} for n, ch in self.channels.items()],
                 "limits": {"max_frame_bytes": self.limits.max_frame_bytes,
                            "max_transfer_bytes": self.limits.max_transfer_bytes,
                            "idle_timeout_s": self.limits.idle_timeout_s},
                 "dt_s": next(iter(self.channels.values())).controller.dt_s}
        if "id" in hello:
            reply["id"] = hello["id"]
        return reply

    # -- dispatch ----------------------------------------------------------------------------
    def _channel(self, msg: dict[str, Any]) -> RobotChannel:
        name = msg.get("robot")
        if not isinstance(name, str):
            raise P.ProtocolError(P.E_BAD_MESSAGE, f"'{msg['type']}' needs a string 'robot'")
        ch = self.channels.get(name)
        if ch is None:
            raise P.ProtocolError(P.E_UNKNOWN_ROBOT, f"no robot {name[:40]!r} on this controller; it has "
                                  f"{', '.join(self.channels)}")
        return ch

    async def _dispatch(self, conn: Connection, msg: dict[str, Any]) -> dict[str, Any] | None:
        kind = msg["type"]
        handler = {
            "load_begin": self._on_load_begin, "load_chunk": self._on_load_chunk, "load_end": self._on_load_end,
            "start": self._on_start, "stop": self._on_stop, "status": self._on_status,
            "subscribe": self._on_subscribe, "unsubscribe": self._on_unsubscribe, "trace": self._on_trace,
            "set_deviation": self._on_set_deviation, "ping": self._on_ping, "bye": self._on_bye,
        }.get(kind)
        if handler is None:
            if kind == "hello":
                raise P.ProtocolError(P.E_HANDSHAKE, "hello was already exchanged")
            raise P.ProtocolError(P.E_UNKNOWN_TYPE, f"unknown message type {kind[:40]!r}")
        return await handler(conn, msg)

    async def _on_ping(self, conn: Connection, msg: dict[str, Any]) -> dict[str, Any]:
        return {"type": "pong"}

    async def _on_bye(self, conn: Connection, msg: dict[str, Any]) -> dict[str, Any]:
        return {"type": "bye"}

    # transfers ---------------------------------------------------------------------------
    async def _on_load_begin(self, conn: Connection, msg: dict[str, Any]) -> dict[str, Any]:
        tid, kind, name = msg.get("transfer"), msg.get("kind"), msg.get("name")
        parts, sha = msg.get("parts"), msg.get("sha256")
        if not isinstance(tid, str) or not tid or len(tid) > 64:
            raise P.ProtocolError(P.E_BAD_MESSAGE, "load_begin needs a 'transfer' id (1-64 characters)")
        if kind not in ("program", "block"):
            raise P.ProtocolError(P.E_BAD_MESSAGE, "load_begin 'kind' must be 'program' or 'block'")
        if not isinstance(name, str) or not 0 < len(name) <= 64:
            raise P.ProtocolError(P.E_BAD_MESSAGE, "load_begin needs a 'name' (1-64 characters)")
        if not isinstance(sha, str) or len(sha) != 64:
            raise P.ProtocolError(P.E_BAD_MESSAGE, "load_begin needs a hex 'sha256'")
        if not isinstance(parts, list) or not parts or not all(
                isinstance(p, dict) and isinstance(p.get("name"), str) and isinstance(p.get("size"), int)
                and p["size"] >= 0 for p in parts):
            raise P.ProtocolError(P.E_BAD_MESSAGE, "load_begin 'parts' must list {name, size} objects")
        sizes = [(p["name"], p["size"]) for p in parts]
        names = [n for n, _ in sizes]
        robot = None
        if kind == "program":
            robot = self._channel(msg).name
            if sorted(names) != sorted(P.PROGRAM_PARTS):
                raise P.ProtocolError(P.E_BAD_MESSAGE, f"a program transfer has the parts "
                                      f"{', '.join(P.PROGRAM_PARTS)}; got {', '.join(n[:16] for n in names)}")
        elif names != ["block"]:
            raise P.ProtocolError(P.E_BAD_MESSAGE, "a block transfer has one part named 'block'")
        total = sum(s for _, s in sizes)
        if total > self.limits.max_transfer_bytes:
            raise P.ProtocolError(P.E_TOO_LARGE, f"transfer of {total} bytes exceeds the limit of "
                                  f"{self.limits.max_transfer_bytes} bytes")
        if tid not in conn.transfers and len(conn.transfers) >= self.limits.max_transfers:
            raise P.ProtocolError(P.E_BUSY, f"too many open transfers (limit {self.limits.max_transfers})")
        meta = msg.get("meta") if isinstance(msg.get("meta"), dict) else {}
        conn.transfers[tid] = Transfer(tid, kind, name, robot, sizes, sha.lower(), meta,
                                       {n: bytearray() for n in names})
        return {"type": "ack", "transfer": tid, "received": 0, "total": total}

    def _transfer(self, conn: Connection, msg: dict[str, Any]) -> Transfer:
        tid = msg.get("transfer")
        t = conn.transfers.get(tid) if isinstance(tid, str) else None
        if t is None:
            raise P.ProtocolError(P.E_TRANSFER, f"no open transfer {str(tid)[:40]!r} on this connection")
        return t

    async def _on_load_chunk(self, conn: Connection, msg: dict[str, Any]) -> dict[str, Any] | None:
        t = self._transfer(conn, msg)
        part, offset = msg.get("part"), msg.get("offset")
        size = dict(t.sizes).get(part) if isinstance(part, str) else None
        if size is None:
            raise P.ProtocolError(P.E_TRANSFER, f"transfer {t.id!r} has no part {str(part)[:16]!r}")
        data = P.chunk_bytes_from_message(msg)
        buf = t.data[part]
        if offset != len(buf):
            conn.transfers.pop(t.id, None)
            raise P.ProtocolError(P.E_TRANSFER, f"chunk of part {part!r} at offset {offset!r}, expected "
                                  f"{len(buf)}; transfer {t.id!r} discarded")
        if len(buf) + len(data) > size:
            conn.transfers.pop(t.id, None)
            raise P.ProtocolError(P.E_TRANSFER, f"part {part!r} longer than its declared {size} bytes; "
                                  f"transfer {t.id!r} discarded")
        buf += data
        return None if not msg.get("ack") else {"type": "ack", "transfer": t.id, "received": t.received()}

    async def _on_load_end(self, conn: Connection, msg: dict[str, Any]) -> dict[str, Any]:
        t = self._transfer(conn, msg)
        conn.transfers.pop(t.id, None)  # whatever happens next, this transfer is over
        for name, size in t.sizes:
            if len(t.data[name]) != size:
                raise P.ProtocolError(P.E_TRANSFER, f"part {name!r}: {len(t.data[name])} of {size} bytes arrived; "
                                      f"nothing loaded")
        parts = [(n, bytes(t.data[n])) for n, _ in t.sizes]
        digest = P.transfer_checksum(parts)
        if digest != t.sha256:
            raise P.ProtocolError(P.E_CHECKSUM, f"checksum mismatch (got {digest[:12]}…, declared "
                                  f"{t.sha256[:12]}…); nothing loaded")
        if t.kind == "block":
            return self._commit_block(t, dict(parts))
        return self._commit_program(t, dict(parts))

    def _commit_program(self, t: Transfer, parts: dict[str, bytes]) -> dict[str, Any]:
        from olp_core.errors import UserInputError

        ch = self.channels[t.robot]  # type: ignore[index]
        if ch.running:
            raise P.ProtocolError(P.E_BUSY, f"robot {ch.name} is running {ch.run.program.name}; stop it "
                                  f"before loading")
        try:
            parsed = ch.controller.program_from_parts(t.name, parts)
        except UserInputError as exc:
            err = P.error_message(P.E_PROGRAM, exc.message, file=exc.path, line=exc.line, column=exc.column)
            raise _ErrorReply(err) from None
        ch.program = LoadedProgram(t.name, t.sha256, parts, parsed)
        ch.run = None
        return {"type": "loaded", "robot": ch.name, "kind": "program", "name": t.name, "sha256": t.sha256,
                "lines": ch.controller.program_lines(parsed)}

    def _commit_block(self, t: Transfer, parts: dict[str, bytes]) -> dict[str, Any]:
        from olp_core.errors import UserInputError
        from olp_dsme_controller.touch import block_world_from_json

        if any(ch.running for ch in self.channels.values()):
            raise P.ProtocolError(P.E_BUSY, "a robot is running; the block cannot change under it")
        try:
            world = block_world_from_json(parts["block"])
        except UserInputError as exc:
            raise P.ProtocolError(P.E_BLOCK, exc.message) from None
        self.world = world
        return {"type": "loaded", "kind": "block", "name": t.name, "sha256": t.sha256,
                "meshes": len(world.meshes), "triangles": world.triangle_count}

    async def _on_set_deviation(self, conn: Connection, msg: dict[str, Any]) -> dict[str, Any]:
        from olp_dsme_controller.touch import Deviation

        if self.world is None:
            raise P.ProtocolError(P.E_STATE, "no block geometry loaded; send a block transfer first")
        if any(ch.running for ch in self.channels.values()):
            raise P.ProtocolError(P.E_BUSY, "a robot is running; the block cannot move under it")
        try:
            dev = Deviation(**{k: float(msg.get(k, 0.0)) for k in ("x_mm", "y_mm", "z_mm", "rz_deg")})
        except (TypeError, ValueError):
            raise P.ProtocolError(P.E_BAD_MESSAGE, "set_deviation takes numbers x_mm, y_mm, z_mm, rz_deg") from None
        self.world = self.world.with_deviation(dev)
        return {"type": "ok", "deviation": dev.as_dict()}

    # running -----------------------------------------------------------------------------
    async def _on_start(self, conn: Connection, msg: dict[str, Any]) -> dict[str, Any]:
        ch = self._channel(msg)
        if ch.running:
            raise P.ProtocolError(P.E_BUSY, f"robot {ch.name} is already running")
        if ch.program is None:
            raise P.ProtocolError(P.E_STATE, f"robot {ch.name} has no program loaded")
        speed = msg.get("speed", self.speed)
        if not isinstance(speed, (int, float)) or isinstance(speed, bool) or not 0 <= speed <= 1000:
            raise P.ProtocolError(P.E_BAD_MESSAGE, "'speed' is a multiple of real time in 0..1000 (0: unpaced)")
        assert self._loop is not None
        run = ch.start(float(speed), self.world, self._loop)
        return {"type": "started", "robot": ch.name, "run": run.id, "program": run.program.name,
                "speed": run.speed}

    async def _on_stop(self, conn: Connection, msg: dict[str, Any]) -> dict[str, Any]:
        ch = self._channel(msg)
        run = ch.run
        if run is not None and not run.finished:
            run.stop_event.set()
            if run.thread is not None:
                await asyncio.to_thread(run.thread.join, 10.0)
        return ch.status()

    async def _on_status(self, conn: Connection, msg: dict[str, Any]) -> dict[str, Any]:
        if msg.get("robot") is None:
            return {"type": "status", "robots": [ch.status() for ch in self.channels.values()],
                    "connections": len(self.connections),
                    "block": None if self.world is None else self.world.summary()}
        return self._channel(msg).status()

    async def _on_trace(self, conn: Connection, msg: dict[str, Any]) -> dict[str, Any]:
        ch = self._channel(msg)
        run = ch.run
        if run is None:
            raise P.ProtocolError(P.E_STATE, f"robot {ch.name} has not run a program")
        start = msg.get("start", 0)
        count = msg.get("count", P.TRACE_PART_SAMPLES)
        if not isinstance(start, int) or start < 0 or not isinstance(count, int) or count <= 0:
            raise P.ProtocolError(P.E_BAD_MESSAGE, "trace takes integers start >= 0 and count > 0")
        count = min(count, P.TRACE_PART_SAMPLES)
        total = len(run.samples)
        part = run.samples[start:start + count]
        return {"type": "trace_part", "robot": ch.name, "run": run.id, "state": run.state, "start": start,
                "total": total, "dt_s": ch.controller.dt_s, "joint_names": list(ch.controller.joint_names),
                "model": ch.controller.model_name,
                "positions": [list(s.joints) for s in part], "tcp": [list(s.tcp) for s in part],
                "arc_on": [bool(s.arc_on) for s in part], "line": [int(s.line) for s in part]}

    # streaming ---------------------------------------------------------------------------
    async def _on_subscribe(self, conn: Connection, msg: dict[str, Any]) -> dict[str, Any]:
        ch = self._channel(msg)
        if ch.name not in conn.subscriptions:
            conn.subscriptions[ch.name] = asyncio.create_task(self._stream(conn, ch))
        return {"type": "subscribed", "robot": ch.name, "dt_s": ch.controller.dt_s}

    async def _on_unsubscribe(self, conn: Connection, msg: dict[str, Any]) -> dict[str, Any]:
        ch = self._channel(msg)
        task = conn.subscriptions.pop(ch.name, None)
        if task is not None:
            task.cancel()
        return {"type": "unsubscribed", "robot": ch.name}

    async def _stream(self, conn: Connection, ch: RobotChannel) -> None:
        """Send a ``state`` frame per 16 ms sample of the channel's runs, then ``done``."""
        wake = asyncio.Event()
        ch.wakers.add(wake)
        run_id, cursor, dropped, announced = None, 0, 0, False
        if ch.run is not None:  # join a run in progress at its latest sample; a finished one is not re-announced
            run_id, cursor, announced = ch.run.id, len(ch.run.samples), ch.run.finished
        try:
            while not conn.closed:
                run = ch.run
                if run is not None:
                    if run.id != run_id:
                        run_id, cursor, dropped, announced = run.id, 0, 0, False
                    finished = run.finished
                    n = len(run.samples)
                    if n - cursor > self.limits.max_stream_lag:
                        dropped += n - cursor - 1
                        cursor = n - 1
                    batch = []
                    while cursor < n and len(batch) < 64:
                        s = run.samples[cursor]
                        batch.append({"type": "state", "robot": ch.name, "run": run.id, "k": cursor,
                                      "t_s": round(cursor * ch.controller.dt_s, 6), "joints": list(s.joints),
                                      "tcp": list(s.tcp), "arc_on": bool(s.arc_on), "line": int(s.line),
                                      "dropped": dropped})
                        cursor += 1
                    if batch:
                        await conn.send_many(batch)
                        self.frames_out += len(batch)
                        continue
                    if finished and cursor >= n and not announced:
                        st = ch.status()
                        await conn.send({"type": "done", "robot": ch.name, "run": run.id, "state": run.state,
                                         "cycle_time_s": st.get("cycle_time_s"),
                                         "lines_executed": run.lines_executed, "error": run.error,
                                         "dropped": dropped})
                        self.frames_out += 1
                        announced = True
                await wake.wait()
                wake.clear()
        except (ConnectionError, asyncio.CancelledError):
            pass
        finally:
            ch.wakers.discard(wake)

    def stats(self) -> dict[str, Any]:
        return {"connections": len(self.connections), "frames_in": self.frames_in, "frames_out": self.frames_out,
                "errors_sent": self.errors_sent}


class _ErrorReply(P.ProtocolError):
    """A ready-made error message (carries extra fields such as the program line)."""

    def __init__(self, message: dict[str, Any]) -> None:
        super().__init__(message["code"], message["message"])
        self.payload = message


# --------------------------------------------------------------------------------------
# running the server in a background thread (the link stage, tests, bench)
# --------------------------------------------------------------------------------------


class BackgroundEmulator:
    """An :class:`EmulatorServer` on its own event loop in a daemon thread.

    Use as a context manager; ``host``/``port`` are the bound address::

        with BackgroundEmulator(robots, speed=0) as emu:
            client = DsmeClient(emu.host, emu.port)

    Leaving the block stops the server, its programs and its thread.
    """

    def __init__(self, robots: list["RobotMount"], *, host: str = DEFAULT_HOST, port: int = 0,
                 **server_kwargs: Any) -> None:
        self._robots, self._host, self._port, self._kwargs = robots, host, port, server_kwargs
        self.server: EmulatorServer | None = None
        self.host, self.port = host, port
        self._loop: asyncio.AbstractEventLoop | None = None
        self._thread: threading.Thread | None = None
        self._ready = threading.Event()
        self._error: BaseException | None = None
        self._stopped: asyncio.Event | None = None

    def start(self, timeout_s: float = 30.0) -> "BackgroundEmulator":
        self._thread = threading.Thread(target=self._main, name="dsme-emulator", daemon=True)
        self._thread.start()
        if not self._ready.wait(timeout_s):
            raise TimeoutError("the emulator did not start")
        if self._error is not None:
            raise self._error
        return self

    def _main(self) -> None:
        loop = asyncio.new_event_loop()
        self._loop = loop
        try:
            loop.run_until_complete(self._amain())
        finally:
            loop.close()

    async def _amain(self) -> None:
        self._stopped = asyncio.Event()
        try:
            self.server = EmulatorServer(self._robots, **self._kwargs)
            self.host, self.port = await self.server.start(self._host, self._port)
        except BaseException as exc:  # noqa: BLE001 - reported to the starting thread
            self._error = exc
            self._ready.set()
            return
        self._ready.set()
        await self._stopped.wait()
        await self.server.stop()

    def call(self, fn: Callable[[EmulatorServer], Any], timeout_s: float = 10.0) -> Any:
        """Run ``fn(server)`` on the server's loop and return its result (thread-safe)."""
        assert self._loop is not None and self.server is not None

        async def _call() -> Any:
            return fn(self.server)

        return asyncio.run_coroutine_threadsafe(_call(), self._loop).result(timeout_s)

    def stop(self, timeout_s: float = 30.0) -> None:
        if self._loop is not None and self._stopped is not None and self._thread is not None \
                and self._thread.is_alive():
            self._loop.call_soon_threadsafe(self._stopped.set)
            self._thread.join(timeout_s)

    def __enter__(self) -> "BackgroundEmulator":
        return self.start()

    def __exit__(self, *exc: Any) -> None:
        self.stop()

