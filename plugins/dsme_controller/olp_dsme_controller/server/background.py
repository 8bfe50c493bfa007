"""The emulator in a background thread with its own event loop (the link stage, tests, bench)."""

from __future__ import annotations

import asyncio
import contextlib
import threading
from typing import TYPE_CHECKING, Any, Callable

from olp_dsme_controller.server.core import DEFAULT_HOST, EmulatorServer

if TYPE_CHECKING:
    from olp_core.domain.cell import RobotMount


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
        """Stop the server, its programs and its thread (waits at most ``timeout_s``); safe to call twice,
        from any thread."""
        if self._loop is not None and self._stopped is not None and self._thread is not None \
                and self._thread.is_alive():
            with contextlib.suppress(RuntimeError):  # the loop closed meanwhile: it is stopping already
                self._loop.call_soon_threadsafe(self._stopped.set)
            self._thread.join(timeout_s)

    def __enter__(self) -> "BackgroundEmulator":
        return self.start()

    def __exit__(self, *exc: Any) -> None:
        self.stop()

