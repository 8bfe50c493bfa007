"""The ``link`` stage for DSME controllers: transfer, run, collect the trace.

For every robot's written program (``ProgramSet.written``) it sends the job program —
the ``.pgm``/``.rpy``/``.rule`` triple with the welding conditions filled in from the
``.job`` file when the writer wrote one — to the robot's channel of a DSME controller
over TCP/IP (``olp-dsme/1``), starts all robots, waits for them, and fetches each
execution trace. The trace is written in the columnar NPZ of :mod:`olp_core.motion.io`
(``docs/trajectory-format.md``) to ``link/<robot>.trace.npz``; its duration is the robot's
``cycle_time_s``.

Without ``host``/``port`` in the options the stage starts an emulator itself on a free
loopback port (a background thread with its own event loop), with the job's cell, and
stops it afterwards, so a job always ends with a real execution over sockets. Before
the programs, the block geometry (``inputs.block``, {O}, mm) and the cell's placement
are sent in a ``block`` transfer, so touch sensing finds the plates; ``deviation``
injects a real block offset (emulator only).

The module top stays light (no numpy): the plugin imports it when it registers.
"""

from __future__ import annotations

from pathlib import PurePosixPath
from typing import TYPE_CHECKING, Any, Literal

from pydantic import Field, field_validator

from olp_core.stages import ControllerLink, Options

if TYPE_CHECKING:
    from olp_core.sections import ReportSection
    from olp_core.stages import LinkInputs
    from olp_core.context import StageContext
    from olp_core.motion.io import SampledTrajectory
    from olp_core.domain import WrittenProgram
    from olp_core.stages import LinkReport, RobotRun


class DsmeControllerLink(ControllerLink):
    """Sends DSME job programs to the controller (or an embedded emulator) over TCP/IP and runs them."""

    class Options(Options):
        host: str | None = Field(None, description="controller address; none: start an embedded emulator")
        port: int | None = Field(None, ge=1, le=65535, description="controller port (default 7531 with a host)")
        timeout_s: float = Field(30.0, gt=0, description="timeout of each reply, s")
        connect_attempts: int = Field(6, ge=1, le=100, description="connection attempts before giving up")
        backoff_s: float = Field(0.2, gt=0, description="first wait between attempts (doubles), s")
        run_timeout_s: float = Field(3600.0, gt=0, description="longest a program may run, s")
        speed: float = Field(0.0, ge=0, le=1000,
                             description="execution speed as a multiple of real time; 0: as fast as possible")
        send_block: bool = Field(True, description="send the block geometry for touch sensing")
        deviation: tuple[float, float, float, float] | None = Field(
            None, description="inject a real block offset dx, dy, dz (mm), rz (deg) (emulator only)")
        collision: Literal["stop", "report", "off"] = Field(
            "report", description="embedded emulator: a collision stops the program, is reported, or is not checked")
        prefer_job_program: bool = Field(True, description="send the job program (ARCON with values) when written")
        clearance_mm: float | dict[str, Any] | None = Field(
            None, description="embedded emulator: minimum clearance per body its collision check holds (as the check "
            "stage's clearance_mm: arm, gantry, torch_body, gas_nozzle, wire_tip, robot_robot, links; a number for "
            "all; 0: contacts only), mm; default the check stage's defaults")

        @field_validator("clearance_mm")
        @classmethod
        def _clearances(cls, value: Any) -> Any:
            if value is not None:
                from olp_core.simulate import Clearances

                Clearances.model_validate(value)
            return value

    def run(self, inputs: "LinkInputs", ctx: "StageContext") -> "LinkReport":
        from olp_core.errors import ControllerError, UserInputError
        from olp_core.stages import LinkReport
        from olp_dsme_controller.client import DEFAULT_PORT, DsmeClient

        o = self.options
        programs = inputs.programs
        if not programs.written:
            return LinkReport(link="dsme", endpoint="", robots=[])
        parts_by_robot = {w.robot: (w, program_parts_from_files(w, ctx, prefer_job=o.prefer_job_program))
                          for w in programs.written}
        for robot in parts_by_robot:
            try:
                ctx.cell.robot(robot)
            except KeyError:
                raise UserInputError(f"program for robot {robot!r}, which the cell lacks") from None
        emulator = None
        host, port = o.host, o.port
        if host is None and port is None:
            emulator = self._start_emulator(ctx)
            host, port = emulator.host, emulator.port
        host = host or "127.0.0.1"
        port = port or DEFAULT_PORT
        endpoint = f"{host}:{port}"
        ctx.progress(f"link: controller at {endpoint}{' (embedded emulator)' if emulator else ''}")
        try:
            with DsmeClient(host, port, timeout_s=o.timeout_s, connect_attempts=o.connect_attempts,
                            backoff_s=o.backoff_s) as client:
                block_info = self._send_block(client, ctx, inputs.block)
                runs = self._run_all(client, parts_by_robot, ctx)
        except ControllerError:
            raise
        finally:
            if emulator is not None:
                emulator.stop()
        extra: dict[str, Any] = {"embedded_emulator": emulator is not None}
        if block_info is not None:
            extra["block"] = block_info
        if o.deviation is not None:
            extra["injected_deviation"] = dict(zip(("x_mm", "y_mm", "z_mm", "rz_deg"), o.deviation))
        return LinkReport(link="dsme", endpoint=endpoint, robots=runs, extra=extra)

    def report_sections(self, artifact: "LinkReport") -> list["ReportSection"]:
        from olp_dsme_controller.link_report import controller_section

        section = controller_section(artifact)
        return [section] if section is not None else []

    # ------------------------------------------------------------------------------
    def _start_emulator(self, ctx: "StageContext") -> Any:
        from olp_dsme_controller.controller import RobotController
        from olp_dsme_controller.server import BackgroundEmulator

        o = self.options

        def factory(mount: Any, gantry: Any) -> RobotController:
            return RobotController(mount.name, ctx.robot_model(mount.model), mount, gantry, collision=o.collision,
                                   clearance_mm=o.clearance_mm)

        return BackgroundEmulator(list(ctx.cell.robots), gantry=ctx.cell.gantry, speed=o.speed,
                                  controller_factory=factory).start()

    def _send_block(self, client: Any, ctx: "StageContext", block) -> dict[str, Any] | None:
        from olp_dsme_controller.touch import Deviation, block_json

        o = self.options
        if not o.send_block or block is None or not block.geometry.meshes:
            if o.deviation is not None:
                ctx.warn("link: a deviation was given but no block geometry was sent")
            return None
        dev = Deviation(*o.deviation) if o.deviation is not None else None
        reply = client.load_block(block.name[:64] or "block", block_json(block, ctx.cell.placement, dev))
        return {"name": reply["name"], "meshes": reply["meshes"], "triangles": reply["triangles"],
                "sha256": reply["sha256"]}

    def _run_all(self, client: Any, parts_by_robot: dict[str, tuple["WrittenProgram", dict[str, bytes]]],
                 ctx: "StageContext") -> list["RobotRun"]:
        from olp_core.stages import RobotRun
        from olp_dsme_controller.client import ControllerReplyError

        o = self.options
        runs: dict[str, RobotRun] = {}
        started = []
        for robot, (written, parts) in parts_by_robot.items():
            run = RobotRun(robot=robot, program=written.name)
            runs[robot] = run
            try:
                loaded = client.load_program(robot, written.name, parts)
                run.transferred = True
                run.extra["sha256"] = loaded["sha256"]
                run.extra["lines"] = loaded["lines"]
                client.start(robot, speed=o.speed)
                started.append(robot)
            except ControllerReplyError as exc:
                run.errors.append(str(exc))
                ctx.warn(f"link: robot {robot}: {exc}")
        for robot in started:
            run = runs[robot]
            status = client.wait_done(robot, timeout_s=o.run_timeout_s)
            # the trace file has no TCP; the positions travel as exact float64 bytes
            trace = client.trace(robot, fields=("positions", "arc_on", "line"), binary=True)
            run.executed = status["state"] == "done"
            run.lines_executed = status.get("lines_executed")
            run.cycle_time_s = status.get("cycle_time_s")
            if status.get("error"):
                err = status["error"]
                where = f"{err.get('file')}:{err.get('line')}: " if err.get("file") else ""
                run.errors.append(f"{where}{err.get('message')} ({err.get('code')})")
                ctx.warn(f"link: robot {robot}: {run.errors[-1]}")
            run.trace_file = write_trace(trace, ctx)
            report = status.get("report") or {}
            run.extra.update({"state": status["state"], "samples": len(trace["positions"]),
                              "arc_time_s": report.get("arc_time_s"), "touches": report.get("touches", []),
                              "registers": report.get("registers", {}),
                              "collisions": report.get("collisions", [])})
            run.collisions = len(report.get("collisions", []))
            if report.get("collisions"):
                first = report["collisions"][0]
                ctx.warn(f"link: robot {robot}: {len(report['collisions'])} program line(s) with collisions, "
                         f"first at {written_name(parts_by_robot, robot)}.pgm:{first['line']}: {first['detail']}")
        return [runs[r] for r in parts_by_robot]


def written_name(parts_by_robot: dict[str, Any], robot: str) -> str:
    return parts_by_robot[robot][0].name


def program_parts_from_files(written: "WrittenProgram", ctx: "StageContext", *,
                             prefer_job: bool = True) -> dict[str, bytes]:
    """The ``pgm``/``rpy``/``rule`` bytes to send for one written program.

    With ``prefer_job`` and a ``.job`` file among ``written.files``, the three sections of
    the job program (its ``ARCON`` lines carry the welding-condition values) are sent;
    otherwise the standard program's files.

    Raises
    ------
    UserInputError
        When a part is missing or a file cannot be read.
    """
    from olp_core.errors import UserInputError
    from olp_core.naming import safe_join

    by_ext: dict[str, str] = {}
    for f in written.files:
        ext = PurePosixPath(f).suffix.lstrip(".").lower()
        by_ext.setdefault(ext, f)

    def read(rel: str) -> bytes:
        path = safe_join(ctx.out_dir, rel)
        try:
            return path.read_bytes()
        except OSError as exc:
            raise UserInputError(f"cannot read program file: {exc.strerror}", path=path) from None

    if prefer_job and "job" in by_ext:
        from olp_dsme_controller.program import parse_job, standard_program_texts

        rel = by_ext["job"]
        job = parse_job(read(rel).decode("utf-8"), rel)
        texts = standard_program_texts(job.standard)
        return {k: texts[k].encode("utf-8") for k in ("pgm", "rpy", "rule")}
    missing = [e for e in ("pgm", "rpy", "rule") if e not in by_ext]
    if missing:
        raise UserInputError(f"program {written.name!r} of robot {written.robot}: no "
                             f"{', '.join('.' + m for m in missing)} file among {', '.join(written.files)}")
    return {e: read(by_ext[e]) for e in ("pgm", "rpy", "rule")}


def trace_trajectory(trace: dict[str, Any], joint_units: list[str] | None = None) -> "SampledTrajectory":
    """A fetched trace (:meth:`DsmeClient.trace`) as the ``SampledTrajectory`` written to
    ``link/<robot>.trace.npz``: the joint values rounded to 1e-6 deg / mm (``numpy.round``:
    exact multiples of 1e-6, which the file stores losslessly), ``arc_on`` and ``line``."""
    import numpy as np

    from olp_core.motion.io import SampledTrajectory

    names = list(trace["joint_names"])
    positions = np.round(np.asarray(trace["positions"], np.float64).reshape(-1, len(names)), 6)
    return SampledTrajectory(trace["robot"], trace["model"], names, positions,
                             np.asarray(trace["arc_on"], bool), np.asarray(trace["line"], np.int64),
                             float(trace["dt_s"]), joint_units=joint_units)


def write_trace(trace: dict[str, Any], ctx: "StageContext") -> str:
    """Write a fetched trace (:meth:`DsmeClient.trace`) to ``link/<robot>.trace.npz``, the
    compact columnar form of :mod:`olp_core.motion.io` (``docs/trajectory-format.md``; see
    :func:`trace_trajectory`); returns the path relative to the output folder."""
    from olp_core.errors import OlpError
    from olp_core.motion.io import joint_units_from_urdf, write_trajectory
    from olp_core.naming import safe_filename

    try:
        units = joint_units_from_urdf(ctx.robot_model(trace["model"]).urdf, list(trace["joint_names"]))
    except (KeyError, OlpError):  # a model this run has not registered: units unknown
        units = None
    path = write_trajectory(trace_trajectory(trace, units), ctx.output_path("link", safe_filename(trace["robot"])),
                            "npz", suffix=".trace")
    return ctx.relative(path)
