"""The emulator's requests other than transfers: running, status, traces, streaming, the block's deviation.

Each handler receives the server, the connection and the request (a dict with a string
``type``) and returns the reply message (or ``None`` for no reply); a refusal is a
:class:`~olp_dsme_controller.protocol.ProtocolError` carrying its error code.
"""

from __future__ import annotations

import asyncio
from typing import TYPE_CHECKING, Any

from olp_dsme_controller import protocol as P

if TYPE_CHECKING:
    from olp_dsme_controller.server.channel import RobotChannel
    from olp_dsme_controller.server.connection import Connection
    from olp_dsme_controller.server.core import EmulatorServer

Reply = dict[str, Any]


async def on_ping(server: "EmulatorServer", conn: "Connection", msg: dict[str, Any]) -> Reply:
    return {"type": "pong"}


async def on_bye(server: "EmulatorServer", conn: "Connection", msg: dict[str, Any]) -> Reply:
    return {"type": "bye"}


# running -----------------------------------------------------------------------------
async def on_start(server: "EmulatorServer", conn: "Connection", msg: dict[str, Any]) -> Reply:
    """Start the robot's program; the ``started`` reply (``busy`` while running, ``state`` without one)."""
    ch = server.channel(msg)
    if ch.running:
        raise P.ProtocolError(P.E_BUSY, f"robot {ch.name} is already running")
    if ch.program is None:
        raise P.ProtocolError(P.E_STATE, f"robot {ch.name} has no program loaded")
    speed = msg.get("speed", server.speed)
    if not isinstance(speed, (int, float)) or isinstance(speed, bool) or not 0 <= speed <= 1000:
        raise P.ProtocolError(P.E_BAD_MESSAGE, "'speed' is a multiple of real time in 0..1000 (0: unpaced)")
    run = ch.start(float(speed), server.world, asyncio.get_running_loop())
    return {"type": "started", "robot": ch.name, "run": run.id, "program": run.program.name, "speed": run.speed}


async def on_stop(server: "EmulatorServer", conn: "Connection", msg: dict[str, Any]) -> Reply:
    """Stop the robot's run and wait (at most 10 s) for its thread; the robot's ``status``."""
    ch = server.channel(msg)
    run = ch.run
    if run is not None and not run.finished:
        run.stop_event.set()
        if run.thread is not None:
            await asyncio.to_thread(run.thread.join, 10.0)
    return ch.status()


async def on_status(server: "EmulatorServer", conn: "Connection", msg: dict[str, Any]) -> Reply:
    """One robot's ``status``, or (without ``robot``) every robot's, the connections and the block."""
    if msg.get("robot") is None:
        return {"type": "status", "robots": [ch.status() for ch in server.channels.values()],
                "connections": len(server.connections),
                "block": None if server.world is None else server.world.summary()}
    return server.channel(msg).status()


TRACE_COLUMNS = ("positions", "tcp", "arc_on", "line")
"""The per-sample lists of a ``trace_part``; a ``trace`` request's ``fields`` picks some."""


async def on_trace(server: "EmulatorServer", conn: "Connection", msg: dict[str, Any]) -> Reply:
    """A ``trace_part`` of the robot's last run: at most 1500 samples from ``start``; with
    ``fields`` (a list, some of :data:`TRACE_COLUMNS`) only those per-sample lists; with
    ``binary`` true the positions as ``positions_f64``: base64 of the (n, dof) little-endian
    float64 values, row by row (exact, and far cheaper to write and read than decimal text)."""
    ch = server.channel(msg)
    run = ch.run
    if run is None:
        raise P.ProtocolError(P.E_STATE, f"robot {ch.name} has not run a program")
    start = msg.get("start", 0)
    count = msg.get("count", P.TRACE_PART_SAMPLES)
    if not isinstance(start, int) or start < 0 or not isinstance(count, int) or count <= 0:
        raise P.ProtocolError(P.E_BAD_MESSAGE, "trace takes integers start >= 0 and count > 0")
    fields = msg.get("fields", TRACE_COLUMNS)
    if not isinstance(fields, list | tuple) or not fields or any(f not in TRACE_COLUMNS for f in fields):
        raise P.ProtocolError(P.E_BAD_MESSAGE, f"trace 'fields' is a non-empty list of {', '.join(TRACE_COLUMNS)}")
    count = min(count, P.TRACE_PART_SAMPLES)
    total = len(run.samples)
    part = run.samples[start:start + count]
    out = {"type": "trace_part", "robot": ch.name, "run": run.id, "state": run.state, "start": start,
           "total": total, "dt_s": ch.controller.dt_s, "joint_names": list(ch.controller.joint_names),
           "model": ch.controller.model_name}
    if "positions" in fields and msg.get("binary") is True:  # exact float64 columns, no decimal text
        import base64

        import numpy as np

        rows = np.array([s.joints for s in part], "<f8").reshape(len(part), len(ch.controller.joint_names))
        out["positions_f64"] = base64.b64encode(rows.tobytes()).decode("ascii")
    elif "positions" in fields:
        out["positions"] = [list(s.joints) for s in part]
    if "tcp" in fields:
        out["tcp"] = [list(s.tcp) for s in part]
    if "arc_on" in fields:
        out["arc_on"] = [bool(s.arc_on) for s in part]
    if "line" in fields:
        out["line"] = [int(s.line) for s in part]
    return out


async def on_set_deviation(server: "EmulatorServer", conn: "Connection", msg: dict[str, Any]) -> Reply:
    """Move the real block away from its CAD pose; the ``ok`` reply with the deviation.

    The values are bounded (:func:`~olp_dsme_controller.server.limits.deviation_from_message`);
    the block's ray-casting index is rebuilt in the commit worker.
    """
    from olp_dsme_controller.server.limits import deviation_from_message

    if server.world is None:
        raise P.ProtocolError(P.E_STATE, "no block geometry loaded; send a block transfer first")
    dev = deviation_from_message(msg)

    def moved(world: Any) -> Any:
        if world is None:
            raise P.ProtocolError(P.E_STATE, "no block geometry loaded; send a block transfer first")
        return world.with_deviation(dev)

    await server.desk.change_world(moved, "the block cannot move under it")
    return {"type": "ok", "deviation": dev.as_dict()}


# streaming ---------------------------------------------------------------------------
async def on_subscribe(server: "EmulatorServer", conn: "Connection", msg: dict[str, Any]) -> Reply:
    """Stream the robot's samples to this connection from now on; the ``subscribed`` reply."""
    ch = server.channel(msg)
    if ch.name not in conn.subscriptions:
        conn.subscriptions[ch.name] = asyncio.create_task(stream(conn, ch, server.limits.max_stream_lag))
    return {"type": "subscribed", "robot": ch.name, "dt_s": ch.controller.dt_s}


async def on_unsubscribe(server: "EmulatorServer", conn: "Connection", msg: dict[str, Any]) -> Reply:
    ch = server.channel(msg)
    task = conn.subscriptions.pop(ch.name, None)
    if task is not None:
        task.cancel()
    return {"type": "unsubscribed", "robot": ch.name}


def _state_frame(ch: "RobotChannel", run: Any, k: int, dropped: int) -> dict[str, Any]:
    s = run.samples[k]
    return {"type": "state", "robot": ch.name, "run": run.id, "k": k, "t_s": round(k * ch.controller.dt_s, 6),
            "joints": list(s.joints), "tcp": list(s.tcp), "arc_on": bool(s.arc_on), "line": int(s.line),
            "dropped": dropped}


async def stream(conn: "Connection", ch: "RobotChannel", max_lag: int) -> None:
    """Send a ``state`` frame per 16 ms sample of the channel's runs, then ``done`` per run.

    A subscriber more than ``max_lag`` samples behind skips ahead (``dropped`` counts the
    skipped samples). Ends when the connection closes or the task is cancelled.
    """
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
                if n - cursor > max_lag:
                    dropped += n - cursor - 1
                    cursor = n - 1
                batch = [_state_frame(ch, run, k, dropped) for k in range(cursor, min(n, cursor + 64))]
                cursor += len(batch)
                if batch:
                    await conn.send_many(batch)
                    continue
                if finished and cursor >= n and not announced:
                    st = ch.status()
                    await conn.send({"type": "done", "robot": ch.name, "run": run.id, "state": run.state,
                                     "cycle_time_s": st.get("cycle_time_s"), "lines_executed": run.lines_executed,
                                     "error": run.error, "dropped": dropped})
                    announced = True
            await wake.wait()
            wake.clear()
    except (ConnectionError, asyncio.CancelledError):
        pass
    finally:
        ch.wakers.discard(wake)
