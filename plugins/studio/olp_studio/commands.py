"""``olp studio``: the live studio of a finished run, and its standalone HTML replay.

    olp studio OUTDIR|JOB [--port N] [--host 127.0.0.1] [--job JOB]
    olp studio export OUTDIR|JOB -o replay.html [--max-frames N]
    olp studio designate IMAGE -o clicks.csv [--port N]   (olp_studio.designate_commands)

The command only parses its arguments; :mod:`olp_studio.state` reads the run,
:mod:`olp_studio.app` serves it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

HELP = """Open a finished run in the browser studio (3D scene, robots, seams, teaching points,
trace playback, jog, GA convergence, messages) on http://HOST:PORT; Ctrl-C stops it.

TARGET is a run's output folder, or a job file (.yaml): then its default output folder
(the job's `output`, else out/<job name>) is shown, and the job is run first (olp run
--allow-issues) only when that folder holds no finished run.

`olp studio export TARGET -o replay.html` writes the standalone HTML replay instead: one
file, no server, opens from disk with no network.

`olp studio designate IMAGE -o clicks.csv` serves a camera image on which the operator clicks
targets in order and the polygon; Save writes the CSM designation file (the click order is
the report's user order)."""


def studio(target: str = typer.Argument(..., metavar="OUTDIR|JOB|export", help="a run's output folder or a job "
                                        "file; or `export` followed by one"),
           export_target: Optional[str] = typer.Argument(None, metavar="[OUTDIR|JOB]",
                                                         help="with `export`: the run to export"),
           port: int = typer.Option(8080, "--port", min=1, max=65535, help="port to serve on"),
           host: str = typer.Option("127.0.0.1", "--host", help="address to bind (0.0.0.0 serves the LAN)"),
           job: Optional[Path] = typer.Option(None, "--job", help="the run's job file (default: the one its "
                                                                   "summary.json names)"),
           out: Optional[Path] = typer.Option(None, "-o", "--out", help="export: the HTML file to write"),
           max_frames: int = typer.Option(2000, "--max-frames", min=1, help="export: at most this many frames "
                                                                             "of the trace (evenly spaced)")) -> None:
    from olp_core.commands import exit_with_error
    from olp_core.errors import OlpError, UserInputError

    try:
        if target == "designate":
            from olp_studio.designate_commands import designate

            designate(export_target, out, host, port)
            return
        if target == "export":
            if export_target is None or out is None:
                raise UserInputError("olp studio export: expected `olp studio export OUTDIR|JOB -o replay.html`")
            _export(export_target, job, out, max_frames)
            return
        if export_target is not None:
            raise UserInputError(f"olp studio: unexpected second argument {export_target!r} (only "
                                 "`olp studio export OUTDIR -o FILE` takes two)")
        _serve(target, job, host, port)
    except OlpError as exc:
        exit_with_error(exc)
    except OSError as exc:
        exit_with_error(UserInputError(f"olp studio: {exc.strerror or exc}"))


def resolve_target(target: str, job: Path | None) -> tuple[Path, Path | None]:
    """(output folder, job file) of ``target``: an output folder as given, or a job file's
    default output folder (run first when it holds no finished run)."""
    path = Path(target)
    if path.is_file() and path.suffix.lower() in (".yaml", ".yml"):
        from olp_core.jobs import load_job
        from olp_core.runner import default_output

        loaded = load_job(path)
        outdir = default_output(loaded)
        if not (outdir / "summary.json").is_file():
            _run_job(loaded, outdir)
        return outdir, path
    if not path.is_dir():
        from olp_core.errors import UserInputError

        raise UserInputError(f"{target}: expected a run's output folder or a job file (.yaml)")
    return path, job


def _run_job(loaded, outdir: Path) -> None:
    from olp_core.plugins import load_plugins
    from olp_core.runner import run_job

    typer.echo(f"{outdir}: no finished run; running {loaded.path} first", err=True)
    run_job(loaded, load_plugins(), out=outdir, allow_issues=True)


def _serve(target: str, job: Path | None, host: str, port: int) -> None:
    import time

    from olp_studio.app import StudioApp
    from olp_studio.state import StudioState

    outdir, job_file = resolve_target(target, job)
    state = StudioState.load(outdir, job_file)
    if host not in ("127.0.0.1", "localhost", "::1"):
        typer.echo(f"warning: --host {host}: the studio (jog, edits saved into the job's overrides) is open to "
                   "every machine that reaches this address; there is no login", err=True)
    app = StudioApp(state, host=host, port=port)
    try:
        typer.echo(f"olp studio: {state.job} ({outdir}) on {app.url} (Ctrl-C stops it)")
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        typer.echo("stopped", err=True)
    finally:
        app.stop()


def _export(target: str, job: Path | None, out: Path, max_frames: int) -> None:
    from olp_studio.app import export_html
    from olp_studio.state import StudioState

    outdir, job_file = resolve_target(target, job)
    state = StudioState.load(outdir, job_file)
    html, frames = export_html(state, max_frames=max_frames)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(html, encoding="utf-8")
    tmp.replace(out)
    typer.echo(f"{out}: {len(html.encode()):,} bytes, {frames} frames of {state.samples} samples "
               f"({state.samples * state.dt_s:.1f} s)")


def add_commands(app: typer.Typer) -> None:
    app.command("studio", help=HELP)(studio)
