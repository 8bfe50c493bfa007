"""CLI commands: ``olp controller serve dsme``, ``olp controller send dsme``, ``olp dsme vision``.

Both live under a shared ``controller`` group with ``serve`` and ``send`` sub-groups, so
another plugin can add ``olp controller send fanuc`` next to them: :func:`add_commands`
reuses groups already registered on the app by name. Commands only parse arguments and
call library functions; the module top stays light (typer only).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any, Optional

import typer

from olp_core.commands import command_group, exit_with_error

DEFAULT_PORT = 7531


def add_commands(app: typer.Typer) -> None:
    """Add ``controller serve dsme`` and ``controller send dsme`` to ``app``."""
    controller = command_group(app, "controller", "Robot controllers: emulators and program transfer.")
    serve = command_group(controller, "serve", "Run a controller emulator.")
    send = command_group(controller, "send", "Send written programs to a controller, run them, print the result.")
    serve.command("dsme")(serve_dsme)
    send.command("dsme")(send_dsme)
    dsme = command_group(app, "dsme", "The DSME gantry cell's emulated devices: the vision sensor.")
    dsme.command("vision")(vision_dsme)


def vision_dsme(
    source: Path = typer.Argument(..., help="a job file (its block at cell.placement) or a run's output folder"),
    out: Path = typer.Option(..., "-o", "--out", help="the marker observation file to write (CSV)"),
    block: Optional[str] = typer.Option(None, help="the block's name (checked against the job's block)"),
    offset: str = typer.Option("0,0,0", help="the real block off the work order: 'DX_MM,DY_MM,DRZ_DEG' "
                                             "(turned about the block's centre, then shifted)"),
    noise_mm: float = typer.Option(0.0, min=0.0, max=100.0, help="sensor noise, one sigma per axis, mm"),
    seed: int = typer.Option(0, min=0, help="seed of the noise"),
    gantry_rz: float = typer.Option(0.0, min=-180.0, max=180.0, help="gantry rotation while reading, degrees"),
    field_mm: float = typer.Option(150.0, min=1.0, max=10000.0, help="half-width of the sensor's square field, mm"),
    offset_mm: float = typer.Option(300.0, min=0.0, max=10000.0, help="sensor ahead of the base frame {B}, mm"),
) -> None:
    """Emulate the gantry's vision sensor: write the marker file it reports for a block lying
    OFFSET off its nominal placement (seed 1 §5.1; read back by olp_core.floor.markers)."""
    from olp_core.errors import OlpError

    try:
        from olp_dsme_controller.vision_file import emulate_marker_file, parse_offset

        result = emulate_marker_file(source, out, block_name=block, offset=parse_offset(offset), noise_mm=noise_mm,
                                     seed=seed, gantry_rz_deg=gantry_rz, field_mm=field_mm, offset_mm=offset_mm)
    except OlpError as exc:
        exit_with_error(exc)
        return
    t = result["true"]
    print(f"{result['file']}: markers of block {result['block']} as the sensor sees them "
          f"(true placement x {t['x_mm']:.3f} mm, y {t['y_mm']:.3f} mm, rz {t['rz_deg']:.4f} deg)")


def serve_dsme(
    host: str = typer.Option("127.0.0.1", help="address to bind (loopback unless told otherwise)"),
    port: int = typer.Option(DEFAULT_PORT, min=0, max=65535, help="port (0: a free one)"),
    robots: str = typer.Option("R1", help="robot channels: NAME[:MODEL],... (model default dsme_gantry_robot)"),
    job: Optional[Path] = typer.Option(None, help="take the robots, gantry and placement from this job's cell"),
    block: Optional[Path] = typer.Option(None, help="block artifact JSON (artifacts/read.json) for touch sensing"),
    deviation: Optional[str] = typer.Option(None, help="real block offset 'dx,dy,dz[,rz]' (mm, deg)"),
    speed: float = typer.Option(1.0, min=0.0, max=1000.0, help="multiple of real time (0: as fast as possible)"),
    max_connections: int = typer.Option(16, min=1, help="connections at once"),
    idle_timeout: float = typer.Option(60.0, min=0.1, help="close idle connections after this many seconds"),
) -> None:
    """Emulate the DSME controller (hanging 6-axis robot on a 4-axis gantry) over TCP/IP."""
    import asyncio

    from olp_core.errors import OlpError, UserInputError

    try:
        mounts, gantry, placement = _cell_from_options(robots, job)
        world = _world_from_options(block, placement, deviation)
        from olp_dsme_controller.server import EmulatorServer, ServerLimits

        limits = ServerLimits(max_connections=max_connections, idle_timeout_s=idle_timeout)
        server = EmulatorServer(mounts, gantry=gantry, world=world, limits=limits, speed=speed,
                                controller_factory=registered_controller_factory())
    except (OlpError, ValueError) as exc:
        exit_with_error(exc if isinstance(exc, OlpError) else UserInputError(str(exc)))
        return

    async def main() -> None:
        h, p = await server.start(host, port)
        names = ", ".join(f"{n} ({ch.controller.model_name})" for n, ch in server.channels.items())
        print(f"DSME controller emulator (olp-dsme/1) listening on {h}:{p}; robots: {names}", flush=True)
        try:
            await server.serve_forever()
        finally:
            await server.stop()

    try:
        asyncio.run(main())
    except KeyboardInterrupt:
        print("stopped", file=sys.stderr)
    except OSError as exc:
        exit_with_error(UserInputError(f"cannot listen on {host}:{port}: {exc.strerror or exc}"))


def registered_controller_factory() -> Any:
    """``factory(mount, gantry)`` → a controller whose model is looked up in the registry of
    the installed plugins, loaded once here (``--robots R1:fanuc_m6ib`` is another plugin's model)."""
    from olp_core.plugins import load_plugins
    from olp_dsme_controller.controller import RobotController

    registry = load_plugins(strict=False).registry

    def robot_model(name: str) -> Any:
        return registry.get("robot_model", name).impl()

    def factory(mount: Any, gantry: Any) -> RobotController:
        return RobotController.for_mount(mount, gantry, robot_model=robot_model)

    return factory


def _cell_from_options(robots: str, job: Path | None) -> tuple[list[Any], Any, Any]:
    from olp_core.domain.cell import Placement, RobotMount
    from olp_core.errors import UserInputError

    if job is not None:
        from olp_core.jobs import load_job

        cell = load_job(job).job.cell
        return list(cell.robots), cell.gantry, cell.placement
    mounts = []
    for item in [r.strip() for r in robots.split(",") if r.strip()]:
        name, _, model = item.partition(":")
        try:
            mounts.append(RobotMount(name=name, model=model or "dsme_gantry_robot", gantry=False))
        except ValueError:
            raise UserInputError(f"--robots: {name!r} is not a robot name (letter, then letters, digits, - or _)") \
                from None
    if not mounts:
        raise UserInputError("--robots names no robot")
    return mounts, None, Placement()


def _world_from_options(block: Path | None, placement: Any, deviation: str | None) -> Any:
    from olp_core.errors import UserInputError

    dev = None
    if deviation is not None:
        from olp_dsme_controller.touch import Deviation

        try:
            dev = Deviation.parse(deviation)
        except ValueError as exc:
            raise UserInputError(f"--deviation: {exc}") from None
    if block is None:
        if dev is not None:
            raise UserInputError("--deviation needs --block (or a client's block transfer)")
        return None
    from olp_dsme_controller.touch import block_json, block_world_from_json

    return block_world_from_json(block_json(_block_artifact(block), placement, dev))


BLOCK_ARTIFACT_MAX_BYTES = 64 << 20
"""Largest block artifact ``--block`` reads, bytes (fr65's read.json is about 0.4 MB; the
block transfer it becomes is bounded to 16 MiB by the emulator)."""


def _block_artifact(path: Path) -> Any:
    """The :class:`~olp_core.domain.Block` saved in ``path`` (a run's ``artifacts/read.json``);
    a file that cannot be read or is no block artifact is a :class:`UserInputError`."""
    from pydantic import ValidationError

    from olp_core.domain import Block
    from olp_core.errors import UserInputError

    from olp_core.limits import regular_file_bytes

    data = regular_file_bytes(path, max_bytes=BLOCK_ARTIFACT_MAX_BYTES, what="a block artifact (artifacts/read.json)")
    try:
        return Block.model_validate_json(data)
    except ValidationError as exc:
        raise UserInputError(f"not a block artifact: {exc.errors()[0]['msg']}", path=path) from None


def send_dsme(
    program_dir: Path = typer.Argument(..., help="folder with written DSME programs (.job or .pgm/.rpy/.rule)"),
    host: str = typer.Option("127.0.0.1", help="controller address"),
    port: Optional[int] = typer.Option(None, min=1, max=65535, help=f"controller port (default {DEFAULT_PORT})"),
    robot: Optional[str] = typer.Option(None, help="robot channel for programs without a .job naming one"),
    embedded: bool = typer.Option(False, help="start an emulator in this process instead of connecting"),
    speed: float = typer.Option(0.0, min=0.0, max=1000.0, help="multiple of real time (0: as fast as possible)"),
    timeout: float = typer.Option(10.0, min=0.1, help="reply timeout, s"),
    block: Optional[Path] = typer.Option(
        None, help="block artifact (artifacts/read.json) for touch sensing; default: the run's, when "
                   "PROGRAM_DIR is inside an olp output folder"),
    as_json: bool = typer.Option(False, "--json", help="print the result as JSON"),
) -> None:
    """Send programs already written to a DSME controller, run them, print cycle time, lines, errors.

    Exit code 2 when the controller refused or stopped a program (its line is printed)."""
    from olp_core.errors import OlpError

    try:
        result = send_programs(program_dir, host=host, port=port or DEFAULT_PORT, robot=robot, embedded=embedded,
                               speed=speed, timeout_s=timeout, block=block)
    except OlpError as exc:
        exit_with_error(exc)
        return
    if as_json:
        print(json.dumps(result, indent=2))
    else:
        from rich.console import Console
        from rich.table import Table

        t = Table(title=f"DSME controller {result['endpoint']}")
        for col in ("robot", "program", "state", "cycle_time_s", "lines", "errors"):
            t.add_column(col)
        for r in result["robots"]:
            t.add_row(r["robot"], r["program"], r["state"],
                      "" if r["cycle_time_s"] is None else f"{r['cycle_time_s']:.2f}",
                      "" if r["lines_executed"] is None else str(r["lines_executed"]), "; ".join(r["errors"]))
        Console().print(t)
    if any(r["errors"] for r in result["robots"]):
        raise typer.Exit(2)


def programs_in_folder(folder: Path, robot: str | None) -> list[tuple[str, str, dict[str, bytes]]]:
    """(robot, program name, parts) for every program of ``folder``.

    A ``<name>.job`` names its robot and carries the three sections with the welding
    conditions; a bare ``<name>.pgm`` with its ``.rpy`` and ``.rule`` goes to ``robot``
    (``R1`` when not given).
    """
    from olp_core.errors import UserInputError
    from olp_dsme_controller.program_files import program_file_bytes, program_from_texts, read_job_program
    from olp_dsme_controller.standard import standard_program_texts

    if not folder.is_dir():
        raise UserInputError("not a folder", path=folder)
    out = []
    seen: set[str] = set()
    for job in sorted(folder.glob("*.job")):
        jp = read_job_program(job)
        texts = standard_program_texts(jp.standard)
        out.append((robot or jp.robot, jp.standard.name, {k: texts[k].encode("utf-8") for k in ("pgm", "rpy", "rule")}))
        seen.add(jp.standard.name)
    for pgm in sorted(folder.glob("*.pgm")):
        name = pgm.stem
        if name in seen:
            continue
        parts = {}
        for ext in ("pgm", "rpy", "rule"):
            p = folder / f"{name}.{ext}"
            if not p.exists() and not p.is_symlink():
                raise UserInputError(f"{name}.pgm has no {name}.{ext} beside it", path=p)
            parts[ext] = program_file_bytes(p)
        program_from_texts(name, parts, folder=folder)  # refuse a bad program here, naming its file and line
        out.append((robot or "R1", name, parts))
    if not out:
        raise UserInputError("no DSME programs (.job or .pgm) in this folder", path=folder)
    robots = [r for r, _, _ in out]
    dup = sorted({r for r in robots if robots.count(r) > 1})
    if dup:
        raise UserInputError(f"several programs for robot {', '.join(dup)}; one program per robot", path=folder)
    return out


def block_transfer_for_folder(folder: Path, block: Path | None) -> tuple[str, bytes] | None:
    """The block transfer (name, JSON) for the programs of ``folder``: the block artifact
    ``block``, or the run's ``artifacts/read.json`` beside ``folder``; placed as the
    ``.job`` files' ``PLACEMENT`` says. ``None`` when there is no block to send."""
    from olp_core.domain import Placement
    from olp_dsme_controller.program import read_job_program
    from olp_dsme_controller.touch import block_json

    if block is None:
        guess = folder.resolve().parent / "artifacts" / "read.json"
        if not guess.is_file():
            return None
        block = guess
    b = _block_artifact(block)
    placement = Placement()
    for job in sorted(folder.glob("*.job")):
        x, y, z, rz = read_job_program(job).placement
        placement = Placement(x_mm=x, y_mm=y, z_mm=z, rz_deg=rz)
        break
    return b.name[:64] or "block", block_json(b, placement, None)


def send_programs(folder: Path, *, host: str = "127.0.0.1", port: int = DEFAULT_PORT, robot: str | None = None,
                  embedded: bool = False, speed: float = 0.0, timeout_s: float = 10.0,
                  run_timeout_s: float = 3600.0, block: Path | None = None) -> dict[str, Any]:
    """Send, start and wait for every program of ``folder``; the per-robot result.

    The block geometry for touch sensing goes first (see :func:`block_transfer_for_folder`)."""
    from olp_dsme_controller.client import ControllerReplyError, DsmeClient

    programs = programs_in_folder(folder, robot)
    transfer = block_transfer_for_folder(folder, block)
    emulator = None
    if embedded:
        from olp_core.domain.cell import RobotMount
        from olp_dsme_controller.server import BackgroundEmulator

        emulator = BackgroundEmulator([RobotMount(name=r, model="dsme_gantry_robot") for r, _, _ in programs],
                                      speed=speed).start()
        host, port = emulator.host, emulator.port
    results = []
    try:
        with DsmeClient(host, port, timeout_s=timeout_s) as c:
            if transfer is not None:
                c.load_block(*transfer)
            started = []
            for r, name, parts in programs:
                res = {"robot": r, "program": name, "state": "refused", "cycle_time_s": None,
                       "lines_executed": None, "errors": []}
                results.append(res)
                try:
                    c.load_program(r, name, parts)
                    c.start(r, speed=speed)
                    started.append(res)
                except ControllerReplyError as exc:
                    res["errors"].append(str(exc))
            for res in started:
                st = c.wait_done(res["robot"], timeout_s=run_timeout_s)
                res.update(state=st["state"], cycle_time_s=st.get("cycle_time_s"),
                           lines_executed=st.get("lines_executed"))
                if st.get("error"):
                    e = st["error"]
                    res["errors"].append(f"{e.get('file') or res['program'] + '.pgm'}:{e.get('line')}: "
                                         f"{e.get('message')}")
    finally:
        if emulator is not None:
            emulator.stop()
    return {"endpoint": f"{host}:{port}", "robots": results}
