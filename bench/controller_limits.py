"""Bench of the DSME emulator's limits: a big program commit and many open transfers.

The emulator runs in its own process (``EmulatorServer`` on 127.0.0.1, a free port), so
its memory is measured alone (``VmRSS`` sampled every 20 ms, ``VmHWM`` at the end, from
``/proc/<pid>/status``).

1. ``commit MIB``: one client transfers a generated program of about MIB MiB (``RMOVL``
   lines over as many teaching points) and sends ``load_end``; meanwhile a second client
   connects, exchanges ``hello`` and ``ping`` over and over. Prints the commit time (from
   ``load_end`` to the reply), the reply, the worst and median handshake and ping
   latency while the commit ran, and the server's peak RSS.
2. ``transfers N K MIB KIND``: N connections each open K transfers (``program`` or ``block``)
   declaring MIB MiB and send every byte of those the server accepts; prints what
   ``load_begin`` answered and the server's RSS afterwards.

Run: ``python bench/controller_limits.py commit 29 [LIMITS_JSON]`` or
``python bench/controller_limits.py transfers 8 4 16 block [LIMITS_JSON]``; ``LIMITS_JSON``
overrides fields of ``ServerLimits``, e.g. ``'{"max_program_bytes": 33554432}'``.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import threading
import time

SERVER = r"""
import asyncio, json, sys
from olp_core.domain.cell import Gantry, RobotMount, Zone
from olp_dsme_controller.server import EmulatorServer, ServerLimits

async def main():
    robots = [RobotMount(name="R1", model="dsme_gantry_robot", gantry=True, zone=Zone(x_min_mm=0, x_max_mm=3000))]
    gantry = Gantry(span_x_mm=(0.0, 9000.0), span_y_mm=(-2500.0, 2500.0), span_z_mm=(1500.0, 3500.0))
    server = EmulatorServer(robots, gantry=gantry, limits=ServerLimits(**json.loads(sys.argv[1])), speed=0)
    host, port = await server.start("127.0.0.1", 0)
    print(port, flush=True)
    await server.serve_forever()

asyncio.run(main())
"""


def program_parts(mib: float, name: str = "BIG") -> dict[str, bytes]:
    """A valid program of about ``mib`` MiB: one RMOVL per teaching point (each ~83 bytes over 3 parts)."""
    n = max(1, int(mib * (1 << 20) / 83))
    pgm = [f":{name}.pgm", "000001 RHOME V=030.0(%) HF=1"]
    rpy, rule = [f":{name}.rpy"], [f":{name}.rule"]
    for i in range(1, n + 1):
        pgm.append(f"{i + 1:06d} RMOVL T{i:06d} V=050.0 PL=0")
        rpy.append(f"T{i:06d} = 180 0 0 1 1")
        rule.append(f"T{i:06d} G52 {1500 + i % 100}.0 0.0 800.0")
    pgm.append(f"{n + 2:06d} END")
    return {k: ("\n".join(v) + "\n").encode() for k, v in (("pgm", pgm), ("rpy", rpy), ("rule", rule))}


class Server:
    """The emulator in a child process, with an RSS sampler."""

    def __init__(self, limits: dict) -> None:
        self.proc = subprocess.Popen([sys.executable, "-c", SERVER, json.dumps(limits)], stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True)
        self.port = int(self.proc.stdout.readline())
        self.rss: list[float] = []
        self._stop = threading.Event()
        self._sampler = threading.Thread(target=self._sample, daemon=True)
        self._sampler.start()

    def _status(self, key: str) -> float:
        with open(f"/proc/{self.proc.pid}/status") as f:
            for line in f:
                if line.startswith(key):
                    return int(line.split()[1]) / 1024.0
        return float("nan")

    def _sample(self) -> None:
        while not self._stop.wait(0.02):
            self.rss.append(self._status("VmRSS"))

    def finish(self) -> tuple[float, float, str]:
        """(peak RSS MB, last RSS MB, the server's stderr); stops the server."""
        peak, last = self._status("VmHWM"), self._status("VmRSS")
        self._stop.set()
        self.proc.terminate()
        _, err = self.proc.communicate(timeout=30)
        return peak, last, err


def commit(mib: float, limits: dict) -> None:
    from olp_dsme_controller import protocol as P
    from olp_dsme_controller.client import ControllerError, DsmeClient

    parts = program_parts(mib)
    size = sum(map(len, parts.values()))
    srv = Server(limits)
    base_rss = srv._status("VmRSS")
    committing = threading.Event()
    done = threading.Event()
    result: dict = {}

    def sender() -> None:
        with DsmeClient("127.0.0.1", srv.port, timeout_s=600) as c:
            plan = P.transfer_messages("program", "BIG", [(k, parts[k]) for k in P.PROGRAM_PARTS], robot="R1")
            try:
                c.request(plan.begin, expect=("ack",))
                for chunk in plan.chunks:
                    c.send(chunk)
                committing.set()
                t0 = time.perf_counter()
                reply = c.request(plan.end, expect=("loaded",))
                result["reply"] = f"loaded, {reply['lines']} lines"
            except ControllerError as exc:
                t0 = t0 if committing.is_set() else time.perf_counter()
                result["reply"] = str(exc)
            result["commit_s"] = time.perf_counter() - t0
        committing.set()
        done.set()

    hs: list[float] = []
    pings: list[float] = []
    t = threading.Thread(target=sender)
    t.start()
    committing.wait(600)
    while not done.is_set():
        t0 = time.perf_counter()
        with DsmeClient("127.0.0.1", srv.port, timeout_s=120, connect_attempts=1) as c:
            hs.append(time.perf_counter() - t0)
            t1 = time.perf_counter()
            c.ping()
            pings.append(time.perf_counter() - t1)
        time.sleep(0.05)
    t.join()
    peak, _, err = srv.finish()
    print(f"program {size / 2**20:.1f} MiB; limits {limits or 'default'}")
    print(f"  reply: {result['reply']}")
    print(f"  commit (load_end -> reply): {result['commit_s']:.2f} s")
    if hs:
        print(f"  new client while committing ({len(hs)} probes): handshake max {max(hs) * 1e3:.0f} ms, "
              f"median {statistics.median(hs) * 1e3:.0f} ms; ping max {max(pings) * 1e3:.0f} ms, "
              f"median {statistics.median(pings) * 1e3:.0f} ms")
    print(f"  server RSS: {base_rss:.0f} MB at start, peak {peak:.0f} MB; stderr lines: {len(err.splitlines())}")


def transfers(n_conn: int, k: int, mib: float, kind: str, limits: dict) -> None:
    import base64

    from olp_dsme_controller import protocol as P
    from olp_dsme_controller.client import ControllerError, DsmeClient

    srv = Server(limits)
    base_rss = srv._status("VmRSS")
    size = int(mib * (1 << 20))
    chunk = base64.b64encode(b"x" * P.CHUNK_BYTES).decode()
    answers: dict[str, int] = {}
    clients = []
    t0 = time.perf_counter()
    for i in range(n_conn):
        c = DsmeClient("127.0.0.1", srv.port, timeout_s=120)
        c.connect()
        clients.append(c)
        for j in range(k):
            tid = f"c{i}t{j}"
            part = "pgm" if kind == "program" else "block"
            begin = {"type": "load_begin", "transfer": tid, "kind": kind, "name": "X", "robot": "R1",
                     "parts": [{"name": "pgm", "size": size}, {"name": "rpy", "size": 0}, {"name": "rule", "size": 0}]
                     if kind == "program" else [{"name": "block", "size": size}], "sha256": "0" * 64}
            try:
                c.request(begin, expect=("ack",))
            except ControllerError as exc:
                key = getattr(exc, "code", "error")
                answers[key] = answers.get(key, 0) + 1
                continue
            answers["ack"] = answers.get("ack", 0) + 1
            for off in range(0, size - P.CHUNK_BYTES + 1, P.CHUNK_BYTES):
                c.send({"type": "load_chunk", "transfer": tid, "part": part, "offset": off, "data": chunk})
            c.ping()  # every chunk was read
    took = time.perf_counter() - t0
    last = srv._status("VmRSS")
    for c in clients:
        c.close()
    peak, _, err = srv.finish()
    print(f"{n_conn} connections x {k} {kind} transfers of {mib:g} MiB; limits {limits or 'default'}")
    print(f"  load_begin answers: {answers}; {took:.1f} s")
    print(f"  server RSS: {base_rss:.0f} MB at start, {last:.0f} MB holding the transfers, peak {peak:.0f} MB; "
          f"stderr lines: {len(err.splitlines())}")


def main() -> None:
    what = sys.argv[1] if len(sys.argv) > 1 else "commit"
    if what == "commit":
        mib = float(sys.argv[2]) if len(sys.argv) > 2 else 29.0
        commit(mib, json.loads(sys.argv[3]) if len(sys.argv) > 3 else {})
    elif what == "transfers":
        n, k, mib, kind = int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
        transfers(n, k, mib, kind, json.loads(sys.argv[6]) if len(sys.argv) > 6 else {})
    else:
        raise SystemExit(f"unknown bench {what!r}; commit or transfers")


if __name__ == "__main__":
    main()
