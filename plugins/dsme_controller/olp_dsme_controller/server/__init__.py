"""The DSME controller emulator: an asyncio TCP server speaking ``olp-dsme/1``.

One server hosts several robots, each its own *channel* (program, run, trace,
subscribers). A started program runs in its own thread — like the paper's multi-thread
simulation driven by a 16 ms timer (seed 1 §3) — so robots run concurrently without
sharing any mutable state; the event loop only moves frames, and the heavy parts of a
commit (checksum, parsing, the block's ray index) run in a worker thread.

Modules, one concern each:

- :mod:`.limits` — :class:`ServerLimits` (time, connections, memory) and the bounds of the
  physical values a client may set (deviation, block coordinates);
- :mod:`.connection` — one connection: frames read within time bounds, replies written;
- :mod:`.channel` — a robot's committed program and its run threads;
- :mod:`.transfers` — ``load_begin``/``load_chunk``/``load_end``, memory bounds, commits off the loop;
- :mod:`.handlers` — start, stop, status, trace, subscriptions, set_deviation, ping, bye;
- :mod:`.core` — :class:`EmulatorServer`: accepting, connection slots, handshake, dispatch;
- :mod:`.background` — :class:`BackgroundEmulator`, the server on its own thread.
"""

from olp_dsme_controller.server.background import BackgroundEmulator
from olp_dsme_controller.server.channel import LoadedProgram, RobotChannel, Run
from olp_dsme_controller.server.connection import Connection
from olp_dsme_controller.server.core import DEFAULT_HOST, SERVER_NAME, EmulatorServer, default_controller_factory
from olp_dsme_controller.server.limits import ServerLimits
from olp_dsme_controller.server.transfers import Transfer

__all__ = ["BackgroundEmulator", "Connection", "DEFAULT_HOST", "EmulatorServer", "LoadedProgram", "RobotChannel",
           "Run", "SERVER_NAME", "ServerLimits", "Transfer", "default_controller_factory"]
