"""The emulator's bounds: resources per connection and per server, and the physical values it accepts.

:class:`ServerLimits` keeps one client from stopping the server (time, connections,
memory); the ``MAX_*`` constants below bound the numbers of the physical world a client
may set (the block's deviation, placement and coordinates), so a run never starts on
values no shipyard block has (``1e308`` mm would run, and drown the solver in
non-converging iterations). Both are documented in the plugin README.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Mapping

from olp_dsme_controller import protocol as P

if TYPE_CHECKING:
    from olp_dsme_controller.touch import BlockWorld, Deviation

MAX_PROGRAM_BYTES = 2 << 20
"""Default bound on a program transfer (the three parts together), bytes (2 MiB). The fr65 job
program of one robot is 49 KB; parsing costs about 0.8 s and 35 MB of memory per MiB."""
MAX_BLOCK_BYTES = P.MAX_TRANSFER_BYTES
"""Default bound on a block transfer (its JSON), bytes (16 MiB; the fr65 block is about 0.4 MB)."""

MAX_DEVIATION_MM = 1000.0
"""Largest deviation of the real block from its CAD pose along each axis of {W}, mm."""
MAX_DEVIATION_DEG = 45.0
"""Largest rotation of the real block about Z of {W} relative to its CAD pose, degrees."""
MAX_COORDINATE_MM = 100_000.0
"""Largest absolute block coordinate (vertices in {O}, placement in {W}), mm (100 m)."""
MAX_PLACEMENT_DEG = 360.0
"""Largest absolute rotation of the block's placement about Z, degrees."""


@dataclass(frozen=True)
class ServerLimits:
    """Bounds that keep one client from stopping the server.

    Attributes
    ----------
    max_frame_bytes : int
        Largest accepted frame payload, bytes.
    max_connections : int
        Open connections at once. When they are all taken, a new client takes the slot of
        the oldest connection that has not completed its handshake (that one gets a
        ``busy`` error and is closed); when every connection has, the new one is answered
        ``busy`` and closed.
    handshake_timeout_s : float
        Time from accepting a connection to its complete ``hello`` frame, s.
    idle_timeout_s : float
        A connection with no frame for this long (and no live subscription) is closed, s.
    frame_timeout_s : float
        Time a frame may take from its first header byte to its last payload byte, s.
    write_timeout_s : float
        Time a reply may wait for a client that does not read, s; then the connection is closed.
    max_transfer_bytes : int
        Total declared size of one transfer of any kind, bytes.
    max_program_bytes : int
        Total declared size of one program transfer, bytes.
    max_block_bytes : int
        Declared size of one block transfer, bytes.
    max_transfers : int
        Open transfers per connection.
    max_connection_transfer_bytes : int
        Declared bytes of the open transfers of one connection together, bytes.
    max_total_transfer_bytes : int
        Declared bytes of the open (and committing) transfers of all connections together, bytes;
        a ``load_begin`` over it is answered ``busy`` (retry when others finished).
    max_stream_lag : int
        A subscriber more than this many samples behind skips ahead (the skipped samples
        are counted in ``dropped``; the trace keeps them all).
    """

    max_frame_bytes: int = P.MAX_FRAME_BYTES
    max_connections: int = 16
    handshake_timeout_s: float = 5.0
    idle_timeout_s: float = 60.0
    frame_timeout_s: float = 10.0
    write_timeout_s: float = 10.0
    max_transfer_bytes: int = P.MAX_TRANSFER_BYTES
    max_program_bytes: int = MAX_PROGRAM_BYTES
    max_block_bytes: int = MAX_BLOCK_BYTES
    max_transfers: int = 4
    max_connection_transfer_bytes: int = 32 << 20
    max_total_transfer_bytes: int = 64 << 20
    max_stream_lag: int = 250

    def as_hello(self) -> dict[str, Any]:
        """The limits a client needs to know, as sent in the ``hello`` reply."""
        return {"max_frame_bytes": self.max_frame_bytes, "max_transfer_bytes": self.max_transfer_bytes,
                "max_program_bytes": self.max_program_bytes, "max_block_bytes": self.max_block_bytes,
                "max_transfers": self.max_transfers,
                "max_connection_transfer_bytes": self.max_connection_transfer_bytes,
                "handshake_timeout_s": self.handshake_timeout_s, "idle_timeout_s": self.idle_timeout_s,
                "frame_timeout_s": self.frame_timeout_s}


def _bounded_number(value: Any, name: str, bound: float, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise P.ProtocolError(P.E_BAD_MESSAGE, f"{name} must be a number ({unit})")
    v = float(value)
    if not math.isfinite(v) or abs(v) > bound:
        raise P.ProtocolError(P.E_BAD_MESSAGE, f"{name} = {value!r:.24} {unit} is out of range: at most "
                              f"±{bound:g} {unit}")
    return v


def deviation_from_message(msg: Mapping[str, Any]) -> "Deviation":
    """The deviation a ``set_deviation`` request asks for.

    Parameters
    ----------
    msg : mapping
        The request: ``x_mm``, ``y_mm``, ``z_mm`` (mm along {W}) and ``rz_deg`` (degrees
        about Z); a missing one is 0.

    Returns
    -------
    Deviation

    Raises
    ------
    ProtocolError
        ``bad_message`` for a value that is not a finite number within ±:data:`MAX_DEVIATION_MM`
        mm (±:data:`MAX_DEVIATION_DEG` degrees for ``rz_deg``).
    """
    from olp_dsme_controller.touch import Deviation

    values = {k: _bounded_number(msg.get(k, 0.0), f"set_deviation {k}", MAX_DEVIATION_MM, "mm")
              for k in ("x_mm", "y_mm", "z_mm")}
    values["rz_deg"] = _bounded_number(msg.get("rz_deg", 0.0), "set_deviation rz_deg", MAX_DEVIATION_DEG, "deg")
    return Deviation(**values)


def block_world_problem(world: "BlockWorld") -> str | None:
    """Why a parsed block is out of the accepted ranges, or None when it is within them.

    Checks every vertex (|coordinate| ≤ :data:`MAX_COORDINATE_MM` mm in {O}), the placement
    (same bound in mm, ±:data:`MAX_PLACEMENT_DEG` degrees) and the deviation (±:data:`MAX_DEVIATION_MM`
    mm, ±:data:`MAX_DEVIATION_DEG` degrees).
    """
    import numpy as np

    for name, vertices, _faces in world.meshes:
        if len(vertices) and float(np.abs(vertices).max()) > MAX_COORDINATE_MM:
            return f"mesh {name[:40]!r}: a vertex lies beyond ±{MAX_COORDINATE_MM:g} mm"
    *xyz, rz = world.placement
    if any(abs(v) > MAX_COORDINATE_MM for v in xyz) or abs(rz) > MAX_PLACEMENT_DEG:
        return (f"placement {list(world.placement)} is out of range: at most ±{MAX_COORDINATE_MM:g} mm and "
                f"±{MAX_PLACEMENT_DEG:g} deg")
    d = world.deviation
    if any(abs(v) > MAX_DEVIATION_MM for v in (d.x_mm, d.y_mm, d.z_mm)) or abs(d.rz_deg) > MAX_DEVIATION_DEG:
        return (f"deviation {d.as_dict()} is out of range: at most ±{MAX_DEVIATION_MM:g} mm and "
                f"±{MAX_DEVIATION_DEG:g} deg")
    return None
