"""Transfers of programs and block geometry: ``load_begin``, ``load_chunk``, ``load_end``.

A transfer lives in its connection; it is committed (program parsed and installed on its
robot's channel, or block geometry installed on the server) only on ``load_end`` when
every declared byte arrived and the SHA-256 matches. A connection that vanishes
mid-transfer leaves nothing loaded and nothing running.

Memory: ``load_begin`` reserves the declared size. It is refused when the transfer is over
its kind's limit (``too_large``), when the connection's open transfers would exceed
``max_connection_transfer_bytes`` (``too_large``) or the server's open and committing
transfers ``max_total_transfer_bytes`` (``busy``: retry later).

Time: checking the checksum, parsing the program (about 0.8 s per MiB) and building the
block's ray-casting index run in one worker thread, off the event loop, so other clients'
handshakes and pings are answered meanwhile; one commit at a time bounds their memory.
"""

from __future__ import annotations

import asyncio
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable

from olp_dsme_controller import protocol as P
from olp_dsme_controller.server.channel import LoadedProgram

if TYPE_CHECKING:
    from olp_dsme_controller.server.connection import Connection
    from olp_dsme_controller.server.core import EmulatorServer
    from olp_dsme_controller.touch import BlockWorld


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

    @property
    def total(self) -> int:
        """Declared bytes of all parts."""
        return sum(s for _, s in self.sizes)

    def received(self) -> int:
        """Bytes received so far."""
        return sum(len(b) for b in self.data.values())


def _checked_digest(t: Transfer) -> None:
    digest = P.transfer_checksum((n, t.data[n]) for n, _ in t.sizes)  # type: ignore[misc]
    if digest != t.sha256:
        raise P.ProtocolError(P.E_CHECKSUM, f"checksum mismatch (got {digest[:12]}…, declared "
                              f"{t.sha256[:12]}…); nothing loaded")


def _parse_program(controller: Any, t: Transfer) -> Any:
    """Worker thread: checksum and parse a program; the parsed program."""
    from olp_core.errors import UserInputError

    _checked_digest(t)
    try:
        return controller.program_from_parts(t.name, {n: bytes(t.data[n]) for n, _ in t.sizes})
    except UserInputError as exc:
        raise P.ErrorReply(P.error_message(P.E_PROGRAM, exc.message, file=exc.path, line=exc.line,
                                           column=exc.column)) from None


def _parse_block(t: Transfer) -> "BlockWorld":
    """Worker thread: checksum, parse and bound-check a block; its world."""
    from olp_core.errors import UserInputError
    from olp_dsme_controller.server.limits import block_world_problem
    from olp_dsme_controller.touch import block_world_from_json

    _checked_digest(t)
    try:
        world = block_world_from_json(t.data["block"])
    except UserInputError as exc:
        raise P.ProtocolError(P.E_BLOCK, exc.message) from None
    problem = block_world_problem(world)
    if problem is not None:
        raise P.ProtocolError(P.E_BLOCK, problem)
    return world


class TransferDesk:
    """The server's transfers: opening with memory bounds, filling, committing off the loop.

    Parameters
    ----------
    server : EmulatorServer
        Its channels, connections, block world and limits.
    """

    def __init__(self, server: "EmulatorServer") -> None:
        self.server = server
        self.limits = server.limits
        self.committing_bytes = 0
        """Bytes of transfers taken from their connection and being committed."""
        self._worker: ThreadPoolExecutor | None = None
        self._world_lock = asyncio.Lock()

    # -- the worker -------------------------------------------------------------------
    async def off_loop(self, fn: Callable[..., Any], *args: Any) -> Any:
        """``fn(*args)`` in the commit worker thread (one at a time); its result or exception."""
        if self._worker is None:
            self._worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="dsme-commit")
        return await asyncio.get_running_loop().run_in_executor(self._worker, fn, *args)

    def shutdown(self) -> None:
        """Stop the worker (a commit in progress finishes in its thread; nothing waits for it)."""
        if self._worker is not None:
            self._worker.shutdown(wait=False, cancel_futures=True)
            self._worker = None

    def open_bytes(self) -> int:
        """Declared bytes of every connection's open transfers plus those being committed."""
        return sum(c.transfer_bytes for c in self.server.connections) + self.committing_bytes

    # -- requests ---------------------------------------------------------------------
    async def on_load_begin(self, conn: "Connection", msg: dict[str, Any]) -> dict[str, Any]:
        """Open a transfer; the ``ack`` reply."""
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
        if not isinstance(parts, list) or not 0 < len(parts) <= 8 or not all(
                isinstance(p, dict) and isinstance(p.get("name"), str) and isinstance(p.get("size"), int)
                and not isinstance(p.get("size"), bool) and p["size"] >= 0 for p in parts):
            raise P.ProtocolError(P.E_BAD_MESSAGE, "load_begin 'parts' must list {name, size} objects")
        sizes = [(p["name"], p["size"]) for p in parts]
        names = [n for n, _ in sizes]
        robot = None
        if kind == "program":
            robot = self.server.channel(msg).name
            if sorted(names) != sorted(P.PROGRAM_PARTS):
                raise P.ProtocolError(P.E_BAD_MESSAGE, f"a program transfer has the parts "
                                      f"{', '.join(P.PROGRAM_PARTS)}; got {', '.join(n[:16] for n in names)}")
        elif names != ["block"]:
            raise P.ProtocolError(P.E_BAD_MESSAGE, "a block transfer has one part named 'block'")
        total = sum(s for _, s in sizes)
        self._check_room(conn, tid, kind, total)
        meta = msg.get("meta") if isinstance(msg.get("meta"), dict) else {}
        conn.transfers[tid] = Transfer(tid, kind, name, robot, sizes, sha.lower(), meta,
                                       {n: bytearray() for n in names})
        return {"type": "ack", "transfer": tid, "received": 0, "total": total}

    def _check_room(self, conn: "Connection", tid: str, kind: str, total: int) -> None:
        lim = self.limits
        kind_limit = min(lim.max_transfer_bytes, lim.max_program_bytes if kind == "program" else lim.max_block_bytes)
        if total > kind_limit:
            raise P.ProtocolError(P.E_TOO_LARGE, f"{kind} transfer of {total} bytes exceeds the limit of "
                                  f"{kind_limit} bytes")
        replaced = conn.transfers.get(tid)
        if replaced is None and len(conn.transfers) >= lim.max_transfers:
            raise P.ProtocolError(P.E_BUSY, f"too many open transfers (limit {lim.max_transfers})")
        freed = replaced.total if replaced is not None else 0
        mine = conn.transfer_bytes - freed + total
        if mine > lim.max_connection_transfer_bytes:
            raise P.ProtocolError(P.E_TOO_LARGE, f"the open transfers of this connection would hold {mine} bytes; "
                                  f"the limit is {lim.max_connection_transfer_bytes} bytes: finish or abandon one")
        everyone = self.open_bytes() - freed + total
        if everyone > lim.max_total_transfer_bytes:
            raise P.ProtocolError(P.E_BUSY, f"the server's open transfers would hold {everyone} bytes; the limit "
                                  f"is {lim.max_total_transfer_bytes} bytes: retry when others have finished")

    @staticmethod
    def _transfer(conn: "Connection", msg: dict[str, Any]) -> Transfer:
        tid = msg.get("transfer")
        t = conn.transfers.get(tid) if isinstance(tid, str) else None
        if t is None:
            raise P.ProtocolError(P.E_TRANSFER, f"no open transfer {str(tid)[:40]!r} on this connection")
        return t

    async def on_load_chunk(self, conn: "Connection", msg: dict[str, Any]) -> dict[str, Any] | None:
        """Append a chunk; an ``ack`` only when asked for."""
        t = self._transfer(conn, msg)
        part, offset = msg.get("part"), msg.get("offset")
        size = dict(t.sizes).get(part) if isinstance(part, str) else None
        if size is None:
            raise P.ProtocolError(P.E_TRANSFER, f"transfer {t.id!r} has no part {str(part)[:16]!r}")
        data = P.chunk_bytes_from_message(msg)
        buf = t.data[part]
        if offset != len(buf) or isinstance(offset, bool):
            conn.transfers.pop(t.id, None)
            raise P.ProtocolError(P.E_TRANSFER, f"chunk of part {part!r} at offset {str(offset)[:24]}, expected "
                                  f"{len(buf)}; transfer {t.id!r} discarded")
        if len(buf) + len(data) > size:
            conn.transfers.pop(t.id, None)
            raise P.ProtocolError(P.E_TRANSFER, f"part {part!r} longer than its declared {size} bytes; "
                                  f"transfer {t.id!r} discarded")
        buf += data
        return None if not msg.get("ack") else {"type": "ack", "transfer": t.id, "received": t.received()}

    async def on_load_end(self, conn: "Connection", msg: dict[str, Any]) -> dict[str, Any]:
        """Commit the transfer; the ``loaded`` reply."""
        t = self._transfer(conn, msg)
        conn.transfers.pop(t.id, None)  # whatever happens next, this transfer is over
        for name, size in t.sizes:
            if len(t.data[name]) != size:
                raise P.ProtocolError(P.E_TRANSFER, f"part {name!r}: {len(t.data[name])} of {size} bytes arrived; "
                                      f"nothing loaded")
        self.committing_bytes += t.total
        try:
            if t.kind == "block":
                return await self._commit_block(t)
            return await self._commit_program(t)
        finally:
            self.committing_bytes -= t.total
            t.data.clear()

    async def _commit_program(self, t: Transfer) -> dict[str, Any]:
        ch = self.server.channels[t.robot]  # type: ignore[index]
        self._refuse_if_running(ch)
        parsed = await self.off_loop(_parse_program, ch.controller, t)
        self._refuse_if_running(ch)  # it may have been started while the program was parsed
        ch.install(LoadedProgram(t.name, t.sha256, t.total, parsed))
        return {"type": "loaded", "robot": ch.name, "kind": "program", "name": t.name, "sha256": t.sha256,
                "lines": ch.controller.program_lines(parsed)}

    @staticmethod
    def _refuse_if_running(ch: Any) -> None:
        if ch.running:
            raise P.ProtocolError(P.E_BUSY, f"robot {ch.name} is running {ch.run.program.name}; stop it "
                                  f"before loading")

    async def _commit_block(self, t: Transfer) -> dict[str, Any]:
        world = await self.change_world(lambda _current: _parse_block(t), "the block cannot change under it")
        return {"type": "loaded", "kind": "block", "name": t.name, "sha256": t.sha256,
                "meshes": len(world.meshes), "triangles": world.triangle_count}

    async def change_world(self, make: Callable[["BlockWorld | None"], "BlockWorld"], why: str) -> "BlockWorld":
        """Replace the server's block world by ``make(current world)``, computed in the worker.

        One change at a time; refused (``busy``, ``why`` says what) while a robot runs, before
        and after the (possibly long) computation.
        """
        async with self._world_lock:
            self._refuse_while_any_runs(why)
            world = await self.off_loop(make, self.server.world)
            self._refuse_while_any_runs(why)
            self.server.world = world
            return world

    def _refuse_while_any_runs(self, why: str) -> None:
        if any(ch.running for ch in self.server.channels.values()):
            raise P.ProtocolError(P.E_BUSY, f"a robot is running; {why}")
