"""One client connection of the emulator: reading frames within time bounds, writing replies.

Reading: the ``hello`` frame must be complete within ``handshake_timeout_s`` of the accept;
later, a frame may be awaited for ``idle_timeout_s`` (forever while a subscription is live)
and, once its first byte arrived, must be complete within ``frame_timeout_s``. A header
announcing more than ``max_frame_bytes`` is refused before its payload is read.

Writing: replies are framed here; a reply that cannot be encoded (a server bug) becomes an
``internal`` error frame instead of a crash, and a client that does not read its replies
for ``write_timeout_s`` is disconnected.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import time
from typing import TYPE_CHECKING, Any

from olp_dsme_controller import protocol as P

if TYPE_CHECKING:
    from olp_dsme_controller.server.limits import ServerLimits
    from olp_dsme_controller.server.transfers import Transfer

log = logging.getLogger("olp.dsme.emulator")


class Connection:
    """A client connection: its streams, open transfers, subscriptions and handshake state.

    Parameters
    ----------
    reader, writer : asyncio streams
        The accepted connection.
    limits : ServerLimits
        Time and size bounds of its frames.
    """

    def __init__(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter, limits: "ServerLimits") -> None:
        self.reader = reader
        self.writer = writer
        self.limits = limits
        self.transfers: dict[str, "Transfer"] = {}
        self.subscriptions: dict[str, asyncio.Task] = {}
        self.closed = False
        self.greeted = False
        """True once the ``hello`` exchange completed."""
        self.accepted_at = time.monotonic()
        self.task: asyncio.Task | None = None
        """The task serving this connection (cancelled when the connection is evicted)."""
        self.peer = writer.get_extra_info("peername")
        self.frames_in = 0
        self.frames_out = 0

    # -- reading -------------------------------------------------------------------------
    async def read_hello(self) -> dict[str, Any] | None:
        """The first message, complete within ``handshake_timeout_s`` of the accept; ``None`` on EOF.

        Raises
        ------
        ProtocolError
            ``handshake`` (fatal) when the frame is not complete in time; the errors of
            :meth:`read_message` otherwise.
        """
        left = self.limits.handshake_timeout_s - (time.monotonic() - self.accepted_at)
        try:
            return await asyncio.wait_for(self._read(None, whole_frame=True), max(0.0, left))
        except asyncio.TimeoutError:
            raise P.ProtocolError(P.E_HANDSHAKE, f"no complete 'hello' within {self.limits.handshake_timeout_s:g} s "
                                  f"of connecting; closing", fatal=True) from None

    async def read_message(self) -> dict[str, Any] | None:
        """The next message; ``None`` on a clean EOF between frames.

        Raises
        ------
        ProtocolError
            Fatal for header problems, the idle timeout, a frame not completed in time and
            truncation; not fatal for a payload that is not a valid message.
        """
        return await self._read(self.limits.idle_timeout_s)

    async def _read(self, idle_s: float | None, *, whole_frame: bool = False) -> dict[str, Any] | None:
        lim = self.limits
        while True:
            try:
                first = await asyncio.wait_for(self.reader.readexactly(1), idle_s)
                break
            except asyncio.IncompleteReadError:
                return None
            except asyncio.TimeoutError:
                if self.subscriptions:
                    continue
                raise P.ProtocolError(P.E_IDLE, f"no frame for {lim.idle_timeout_s:g} s; closing",
                                      fatal=True) from None
        frame_s = None if whole_frame else lim.frame_timeout_s  # the handshake has its own deadline
        try:
            rest = await asyncio.wait_for(self.reader.readexactly(P.HEADER_BYTES - 1), frame_s)
            length = P.payload_length_from_header(first + rest, lim.max_frame_bytes)
            payload = await asyncio.wait_for(self.reader.readexactly(length), frame_s)
        except asyncio.TimeoutError:
            raise P.ProtocolError(P.E_TIMEOUT, f"frame not completed within {lim.frame_timeout_s:g} s",
                                  fatal=True) from None
        except asyncio.IncompleteReadError as exc:
            raise P.ProtocolError(P.E_BAD_FRAME, f"truncated frame ({len(exc.partial)} bytes of "
                                  f"{exc.expected} arrived)", fatal=True) from None
        self.frames_in += 1
        return P.message_from_payload(payload)

    # -- writing -------------------------------------------------------------------------
    def _encode(self, message: dict[str, Any]) -> bytes:
        """The frame of ``message``; an ``internal`` error frame when it cannot be encoded (a server
        bug), a ``too_large`` one when it would exceed the frame limit a client accepts."""
        kind = str(message.get("type"))[:40]
        try:
            frame = P.encode_frame(message)
        except (TypeError, ValueError) as exc:  # a server bug: say so on the wire, not with a traceback
            log.error("connection %s: cannot encode a %r reply: %s", self.peer, kind, exc)
            return P.encode_frame(P.error_message(P.E_INTERNAL, f"the server could not encode its {kind!r} reply",
                                                  request=message))
        if len(frame) - P.HEADER_BYTES > self.limits.max_frame_bytes:
            return P.encode_frame(P.error_message(
                P.E_TOO_LARGE, f"the {kind!r} reply would be {len(frame) - P.HEADER_BYTES} bytes, over the frame "
                f"limit of {self.limits.max_frame_bytes} bytes", request=message))
        return frame

    async def send(self, message: dict[str, Any]) -> None:
        """Send one message; see :meth:`send_many`."""
        await self.send_many([message])

    async def send_many(self, messages: list[dict[str, Any]]) -> None:
        """Send messages and wait until the client took them.

        Raises
        ------
        ConnectionResetError
            When the client does not read them within ``write_timeout_s`` or is gone (the
            connection is closed then).
        """
        if self.closed:
            return
        self.writer.write(b"".join(self._encode(m) for m in messages))
        self.frames_out += len(messages)
        try:
            await asyncio.wait_for(self.writer.drain(), self.limits.write_timeout_s)
        except (asyncio.TimeoutError, ConnectionError):
            self.close()
            raise ConnectionResetError("client does not read its replies") from None

    def abort(self, message: dict[str, Any]) -> None:
        """Write ``message`` without waiting for the client, then close (used to evict a connection)."""
        if not self.closed:
            with contextlib.suppress(Exception):
                self.writer.write(self._encode(message))
            self.close()
            if self.task is not None:
                self.task.cancel()

    def close(self) -> None:
        """Close the connection: cancel its subscriptions, drop its open transfers."""
        if not self.closed:
            self.closed = True
            for task in self.subscriptions.values():
                task.cancel()
            self.transfers.clear()
            with contextlib.suppress(Exception):
                self.writer.close()

    @property
    def transfer_bytes(self) -> int:
        """Declared bytes of this connection's open transfers."""
        return sum(t.total for t in self.transfers.values())
