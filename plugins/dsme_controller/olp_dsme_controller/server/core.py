"""The emulator server: robot channels behind an asyncio TCP server speaking ``olp-dsme/1``.

Accepting (connection slots, eviction), the handshake, the request loop of a connection and
the dispatch of requests to their handlers (:mod:`.transfers`, :mod:`.handlers`). A protocol
violation gets an ``error`` frame; only that connection is closed (when its byte stream
cannot be trusted any more), the server keeps serving the others.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
from typing import TYPE_CHECKING, Any, Awaitable, Callable

from olp_dsme_controller import protocol as P
from olp_dsme_controller.server import handlers as R
from olp_dsme_controller.server.channel import RobotChannel
from olp_dsme_controller.server.connection import Connection
from olp_dsme_controller.server.limits import ServerLimits, block_world_problem
from olp_dsme_controller.server.transfers import TransferDesk

if TYPE_CHECKING:
    from olp_core.domain.cell import Gantry, RobotMount
    from olp_dsme_controller.touch import BlockWorld

log = logging.getLogger("olp.dsme.emulator")

SERVER_NAME = "olp-dsme-emulator"
DEFAULT_HOST = "127.0.0.1"

Handler = Callable[[Connection, dict[str, Any]], Awaitable[dict[str, Any] | None]]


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
        Block geometry for touch sensing (may also be sent with a ``block`` transfer); its
        coordinates and deviation must be within :mod:`.limits`' bounds (else ValueError).
    limits : ServerLimits, optional
    speed : float
        Default execution speed as a multiple of real time (``1.0``: a sample every
        16 ms like the real controller; ``0``: as fast as possible). ``start`` may override it.
    controller_factory : callable, optional
        ``factory(mount, gantry)`` returning a robot controller; defaults to
        :class:`olp_dsme_controller.interpreter.RobotController`.
    processes : bool
        Execute unpaced runs (``speed`` 0) in forked worker processes, one per run, so
        robots running at once use every core (:mod:`.worker`; where ``fork`` exists).
        The samples, reports and errors are the same as in the run's thread.
    """

    def __init__(self, robots: list["RobotMount"], *, gantry: "Gantry | None" = None,
                 world: "BlockWorld | None" = None, limits: ServerLimits | None = None, speed: float = 1.0,
                 controller_factory: Callable[["RobotMount", "Gantry | None"], Any] | None = None,
                 processes: bool = True) -> None:
        if not robots:
            raise ValueError("the emulator needs at least one robot")
        if world is not None and (problem := block_world_problem(world)) is not None:
            raise ValueError(f"block {world.name}: {problem}")
        factory = controller_factory or default_controller_factory
        self.limits = limits or ServerLimits()
        self.speed = float(speed)
        self.world = world
        self.channels: dict[str, RobotChannel] = {}
        for mount in robots:
            if mount.name in self.channels:
                raise ValueError(f"robot {mount.name!r} given twice")
            self.channels[mount.name] = RobotChannel(mount.name, factory(mount, gantry), processes=processes)
        self.connections: set[Connection] = set()
        self.desk = TransferDesk(self)
        self.frames_in = self.frames_out = self.errors_sent = 0
        self.evicted = 0
        self._server: asyncio.base_events.Server | None = None
        self._handlers: set[asyncio.Task] = set()
        self._dispatch_table: dict[str, Handler] = {
            "load_begin": self.desk.on_load_begin, "load_chunk": self.desk.on_load_chunk,
            "load_end": self.desk.on_load_end,
            **{kind: self._bind(fn) for kind, fn in (
                ("start", R.on_start), ("stop", R.on_stop), ("status", R.on_status), ("trace", R.on_trace),
                ("subscribe", R.on_subscribe), ("unsubscribe", R.on_unsubscribe),
                ("set_deviation", R.on_set_deviation), ("ping", R.on_ping), ("bye", R.on_bye))},
        }

    def _bind(self, fn: Callable[..., Awaitable[dict[str, Any] | None]]) -> Handler:
        return lambda conn, msg: fn(self, conn, msg)

    # -- lifecycle -----------------------------------------------------------------------
    async def start(self, host: str = DEFAULT_HOST, port: int = 0) -> tuple[str, int]:
        """Bind (loopback unless told otherwise) and start accepting; returns the bound (host, port)."""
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
        self.desk.shutdown()
        for ch in self.channels.values():
            if ch.run is not None:
                ch.run.stop_event.set()
        for ch in self.channels.values():
            if ch.run is not None and ch.run.thread is not None:
                await asyncio.to_thread(ch.run.thread.join, 10.0)
        if self._server is not None:
            with contextlib.suppress(Exception):
                await self._server.wait_closed()

    # -- accepting -----------------------------------------------------------------------
    def _take_slot(self, conn: Connection) -> bool:
        """Find ``conn`` a connection slot, evicting the oldest connection still in its handshake
        when all are taken; False when every slot holds a connection past its handshake."""
        if len(self.connections) >= self.limits.max_connections:
            waiting = [c for c in self.connections if not c.greeted]
            if not waiting:
                return False
            victim = min(waiting, key=lambda c: c.accepted_at)
            self.connections.discard(victim)
            self.evicted += 1
            self.errors_sent += 1
            victim.abort(P.error_message(P.E_BUSY, f"all {self.limits.max_connections} connections are taken and "
                                         f"this one has not said hello; its slot goes to a new client"))
        self.connections.add(conn)
        return True

    async def _on_client(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        task = asyncio.current_task()
        assert task is not None
        self._handlers.add(task)
        conn = Connection(reader, writer, self.limits)
        conn.task = task
        try:
            if not self._take_slot(conn):
                await self._send_error(conn, P.E_BUSY, f"too many connections (limit {self.limits.max_connections})")
                return
            await self._serve_connection(conn)
        except (ConnectionError, asyncio.IncompleteReadError, asyncio.CancelledError):
            pass
        except Exception as exc:  # noqa: BLE001 - never let one client take the server down
            log.error("connection %s: internal error: %s: %s", conn.peer, type(exc).__name__, exc)
            log.debug("connection %s: internal error", conn.peer, exc_info=True)
        finally:
            self.connections.discard(conn)
            conn.close()
            self.frames_in += conn.frames_in
            self.frames_out += conn.frames_out
            self._handlers.discard(task)

    async def _send_error(self, conn: Connection, code: str, message: str, *,
                          request: dict[str, Any] | None = None, **extra: Any) -> None:
        self.errors_sent += 1
        with contextlib.suppress(ConnectionError):
            await conn.send(P.error_message(code, message, request=request, **extra))

    # -- one connection ------------------------------------------------------------------
    async def _handshake(self, conn: Connection) -> bool:
        """Exchange ``hello``; False (after an error frame) when the client failed it."""
        try:
            hello = await conn.read_hello()
        except P.ProtocolError as exc:
            await self._send_error(conn, exc.code, exc.message)
            return False
        if hello is None:
            return False
        if hello.get("type") != "hello":
            await self._send_error(conn, P.E_HANDSHAKE, f"the first frame must be 'hello', not "
                                   f"{str(hello.get('type'))[:40]!r}", request=hello)
            return False
        if hello.get("protocol") != P.PROTOCOL:
            await self._send_error(conn, P.E_VERSION, f"protocol {str(hello.get('protocol'))[:40]!r} is not "
                                   f"supported; this server speaks {P.PROTOCOL!r}", request=hello)
            return False
        conn.greeted = True
        await conn.send(self._hello_reply(hello))
        return True

    async def _serve_connection(self, conn: Connection) -> None:
        if not await self._handshake(conn):
            return
        while not conn.closed:
            try:
                msg = await conn.read_message()
            except P.ProtocolError as exc:
                await self._send_error(conn, exc.code, exc.message)
                if exc.fatal:
                    return
                continue
            if msg is None:
                return
            try:
                reply = await self._dispatch(conn, msg)
            except P.ErrorReply as exc:
                self.errors_sent += 1
                await conn.send({**P.error_message(exc.code, exc.message, request=msg), **exc.payload})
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
            if msg.get("type") == "bye":
                return

    def _hello_reply(self, hello: dict[str, Any]) -> dict[str, Any]:
        from olp_dsme_controller import __version__

        reply = {"type": "hello", "protocol": P.PROTOCOL, "server": f"{SERVER_NAME} {__version__}",
                 "robots": [{"name": n, "model": ch.controller.model_name,
                             "joint_names": list(ch.controller.joint_names)} for n, ch in self.channels.items()],
                 "limits": self.limits.as_hello(),
                 "dt_s": next(iter(self.channels.values())).controller.dt_s}
        if "id" in hello:
            reply["id"] = hello["id"]
        return reply

    # -- dispatch ------------------------------------------------------------------------
    def channel(self, msg: dict[str, Any]) -> RobotChannel:
        """The channel a request names in ``robot``.

        Raises
        ------
        ProtocolError
            ``bad_message`` without a string ``robot``, ``unknown_robot`` for a name the server lacks.
        """
        name = msg.get("robot")
        if not isinstance(name, str):
            raise P.ProtocolError(P.E_BAD_MESSAGE, f"'{msg['type'][:40]}' needs a string 'robot'")
        ch = self.channels.get(name)
        if ch is None:
            raise P.ProtocolError(P.E_UNKNOWN_ROBOT, f"no robot {name[:40]!r} on this controller; it has "
                                  f"{', '.join(self.channels)}")
        return ch

    async def _dispatch(self, conn: Connection, msg: dict[str, Any]) -> dict[str, Any] | None:
        kind = msg["type"]
        handler = self._dispatch_table.get(kind)
        if handler is None:
            if kind == "hello":
                raise P.ProtocolError(P.E_HANDSHAKE, "hello was already exchanged")
            raise P.ProtocolError(P.E_UNKNOWN_TYPE, f"unknown message type {kind[:40]!r}")
        return await handler(conn, msg)

    def stats(self) -> dict[str, Any]:
        """Connections now, frames in and out and errors sent so far (closed connections included)."""
        live_in = sum(c.frames_in for c in self.connections)
        live_out = sum(c.frames_out for c in self.connections)
        return {"connections": len(self.connections), "frames_in": self.frames_in + live_in,
                "frames_out": self.frames_out + live_out, "errors_sent": self.errors_sent,
                "evicted": self.evicted}
