"""The ``olp`` command line. Commands parse arguments and call library functions.

Exit codes: 0 success, 2 bad user input (file, job, option), 1 internal failure, 3 programs
written but not verified (``olp run``: the check or the controller found problems;
:mod:`olp_core.run_status`). Tracebacks only with ``--debug``.
"""

from __future__ import annotations

import errno
import functools
import json
import os
import sys
from contextlib import contextmanager
from pathlib import Path
from typing import Callable, Iterator, Optional

import typer

from olp_core.errors import OlpError

HELP = "Off-line programming for shipyard welding robots: CAD weld data → verified, ordered robot programs."


class Session:
    """What the commands share: the plugins (loaded once, on first need) and --debug."""

    def __init__(self, load: Callable[[], object]) -> None:
        self._load = load
        self._plugins = None
        self.debug = False

    @property
    def plugins(self):
        if self._plugins is None:
            self._plugins = self._load()
        return self._plugins


def _stderr(message: str) -> None:
    print(message, file=sys.stderr)


_WRITE_FULL = {errno.ENOSPC, errno.EDQUOT, errno.EFBIG}


def _silence_stdout() -> None:
    """Point stdout at /dev/null so Python's flush at exit does not fail (and print) again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):  # no real stdout (a test runner's buffer)
        pass


@contextmanager
def user_errors(session: Session) -> Iterator[None]:
    """Turn an :class:`OlpError` into one line on stderr and its exit code."""
    try:
        yield
    except (typer.Exit, typer.Abort, KeyboardInterrupt, SystemExit, typer.TyperException):
        raise
    except OlpError as exc:
        if session.debug:
            raise
        _stderr(f"error: {exc}")
        raise typer.Exit(exc.exit_code) from None
    except BrokenPipeError:
        # the reader of our output went away (`olp inspect --json F | head -1`): stop quietly,
        # as a shell tool killed by SIGPIPE does (exit 128 + 13)
        _silence_stdout()
        raise typer.Exit(141) from None
    except OSError as exc:
        if session.debug:
            raise
        if exc.errno not in _WRITE_FULL:
            _stderr(f"internal error: {type(exc).__name__}: {exc} (run with --debug for the traceback)")
            raise typer.Exit(1) from None
        # a report printed to a full disk (`olp inspect --json F > /mnt/full/x.json`): the
        # environment, not olp, stopped it
        where = f" ({exc.filename})" if exc.filename else " (standard output)"
        _silence_stdout()
        _stderr(f"error: cannot write{where}: {exc.strerror or exc}")
        raise typer.Exit(2) from None
    except Exception as exc:  # noqa: BLE001 - an internal failure, shown without traceback
        if session.debug:
            raise
        _stderr(f"internal error: {type(exc).__name__}: {exc} (run with --debug for the traceback)")
        raise typer.Exit(1) from None


def build_app(load_plugins: Callable[[], object] | None = None) -> typer.Typer:
    """The ``olp`` app. ``load_plugins`` returns an :class:`olp_core.plugins.Plugins`
    (tests pass one with throwaway plugins); default: the installed plugins."""
    if load_plugins is None:
        def load_plugins():
            from olp_core.plugins import load_plugins as _load

            plugins = _load(strict=False)
            for info in plugins.failed():
                _stderr(f"warning: plugin {info.name!r} failed to load: {info.error}")
            return plugins

    session = Session(load_plugins)
    app = typer.Typer(name="olp", help=HELP, no_args_is_help=True, add_completion=False,
                      pretty_exceptions_show_locals=False, rich_markup_mode=None)

    @app.callback()
    def _root(debug: bool = typer.Option(False, "--debug", help="Show full tracebacks.")) -> None:
        session.debug = session.debug or debug

    @app.command()
    def run(
        job: Path = typer.Argument(..., help="The job file (YAML)."),
        out: Optional[Path] = typer.Option(None, "--out",
                                           help="Output folder (default: the job's, or out/<job name>)."),
        from_stage: Optional[str] = typer.Option(None, "--from",
                                                 help="Rerun from this stage, reusing saved artifacts."),
        seed: Optional[int] = typer.Option(None, "--seed", min=0, help="Random seed (overrides the job's)."),
        as_json: bool = typer.Option(False, "--json", help="Print summary.json instead of the report."),
        allow_issues: bool = typer.Option(False, "--allow-issues",
                                          help="Exit 0 even when the check or the controller finds problems "
                                               "(exploration); summary.json still says ok: false."),
        debug: bool = typer.Option(False, "--debug", help="Show full tracebacks."),
    ) -> None:
        """Run a job: CAD import, classification, sequencing, programs, controller, scene.

        Exits 3 when the programs were written but the check or the controller found
        problems (collisions, unreachable points, a program stopped), unless --allow-issues."""
        session.debug = session.debug or debug
        with user_errors(session):
            from olp_core.jobs import load_job
            from olp_core.runner import run_job

            loaded = load_job(job)
            plugins = session.plugins
            if as_json:
                from olp_core.run_status import status_line

                result = run_job(loaded, plugins, out=out, from_stage=from_stage, seed=seed,
                                 allow_issues=allow_issues)
                print(json.dumps(result.summary, indent=2))
                _stderr(status_line(result.summary, result.out_dir))
            else:
                from rich.console import Console

                from olp_core.progress import run_progress
                from olp_core.report import render_run_report

                console = Console()
                with run_progress(Console(stderr=True)) as progress:
                    result = run_job(loaded, plugins, out=out, from_stage=from_stage, seed=seed, progress=progress,
                                     allow_issues=allow_issues)
                render_run_report(result, console)
        if result.exit_code:
            raise typer.Exit(result.exit_code)

    @app.command()
    def validate(
        job: Path = typer.Argument(..., help="The job file (YAML)."),
        as_json: bool = typer.Option(False, "--json", help="Print the problems as JSON."),
    ) -> None:
        """Check a job file without running it; report every problem with its key and line."""
        with user_errors(session):
            from olp_core.errors import JobFileError
            from olp_core.jobs import JobProblem, JobValidationError, load_job
            from olp_core.validate import job_problems

            try:
                loaded = load_job(job)
                problems = job_problems(loaded, session.plugins)[0]
            except JobValidationError as exc:
                problems = exc.problems
            except JobFileError as exc:  # unreadable or not a job at all: one problem
                if not as_json:
                    raise
                problems = [JobProblem(loc="(file)", line=exc.line, message=exc.message)]
            if not problems and loaded.job.overrides:
                from olp_core.overrides import load_overrides

                load_overrides(loaded.resolve(loaded.job.overrides))  # its own file and line, exit 2
            if as_json:
                print(json.dumps({"job": str(job), "valid": not problems,
                                  "problems": [p.model_dump() for p in problems]}, indent=2))
            else:
                for p in problems:
                    where = f"{job}:{p.line}" if p.line else str(job)
                    _stderr(f"{where}: {p.loc}: {p.message}")
                if not problems:
                    print(f"{job}: valid")
            if problems:
                raise typer.Exit(2)

    @app.command("plugins")
    def plugins_cmd(as_json: bool = typer.Option(False, "--json", help="Print JSON.")) -> None:
        """List installed plugins: version, what they register, load status."""
        with user_errors(session):
            from olp_core.listing import plugin_rows

            rows = plugin_rows(session.plugins)
            if as_json:
                print(json.dumps(rows, indent=2))
                return
            from rich.console import Console
            from rich.table import Table

            t = Table("plugin", "distribution", "version", "registers", "status")
            for r in rows:
                regs = ", ".join(f"{k['kind']}: {', '.join(k['names'])}" for k in r["registers"]) or "—"
                t.add_row(r["plugin"], r["distribution"] or "—", r["version"] or "—", regs, r["status"])
            console = Console()
            console.print(t)
            for r in rows:
                if r.get("error"):
                    console.print(f"[red]{r['plugin']}[/red]: {r['error']}", markup=True, highlight=False)

    @app.command()
    def stages(as_json: bool = typer.Option(False, "--json", help="Print JSON.")) -> None:
        """List the registered implementations by stage kind."""
        with user_errors(session):
            from olp_core.listing import stage_rows

            rows = stage_rows(session.plugins)
            if as_json:
                print(json.dumps(rows, indent=2))
                return
            from rich.console import Console
            from rich.table import Table

            t = Table("stage", "kind", "name", "plugin", "description")
            for r in rows:
                t.add_row(r["stage"] or "—", r["kind"], r["name"], r["plugin"], r["description"])
            Console().print(t)

    @app.command()
    def schema() -> None:
        """Print the JSON schema of job files."""
        from olp_core.jobs import Job

        print(json.dumps(Job.model_json_schema(), indent=2))

    @app.command()
    def inspect(
        path: Path = typer.Argument(..., help="A CAD file."),
        reader: Optional[str] = typer.Option(None, "--reader", help="A registered CAD reader (default: by content)."),
        as_json: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """Read one CAD file and show its block, joints and welds (lengths from the geometry)."""
        with user_errors(session):
            from olp_core.inspect import block_report, read_cad_file

            block, used, warnings = read_cad_file(path, session.plugins, reader)
            data = block_report(block, used)
            if as_json:
                data["warnings"] = warnings
                print(json.dumps(data, indent=2))
                return
            from rich.console import Console

            from olp_core.inspect import render_block

            render_block(data, warnings, Console())

    @app.command()
    def trajectory(path: Path = typer.Argument(..., help="A trajectory or trace file (.npz or .json).")) -> None:
        """Read a trajectory (check/*.trajectory.*) or controller trace (link/*.trace.*) and print
        what it holds as JSON: format, robot, samples, duration (s), joints with unit and range."""
        with user_errors(session):
            from olp_core.motion.io import trajectory_summary

            print(json.dumps(trajectory_summary(path), indent=2))

    @app.command()
    def recheck(
        out_dir: Path = typer.Argument(..., help="The output folder of an 'olp run'."),
        seam: str = typer.Argument(..., help="The seam id (W-12)."),
        point: Optional[int] = typer.Option(None, "--point", min=0,
                                            help="Weld point to edit: 0 = start (default: every point)."),
        dx_mm: float = typer.Option(0.0, "--dx-mm", help="Move in {W} x, mm."),
        dy_mm: float = typer.Option(0.0, "--dy-mm", help="Move in {W} y, mm."),
        dz_mm: float = typer.Option(0.0, "--dz-mm", help="Move in {W} z, mm."),
        work_deg: float = typer.Option(0.0, "--work-deg", help="Torch turned about the seam's forward direction, deg."),
        travel_deg: float = typer.Option(0.0, "--travel-deg",
                                         help="Torch tilted toward the seam's forward direction (push > 0), deg."),
        roll_deg: float = typer.Option(0.0, "--roll-deg", help="Torch turned about its own axis, deg."),
        note: str = typer.Option("", "--note", help="Who and why (kept with a saved edit)."),
        save: bool = typer.Option(False, "--save", help="Merge the edit into the job's overrides file when the "
                                                        "re-check is ok (the next 'olp run' applies it)."),
        force: bool = typer.Option(False, "--force", help="With --save: save even when the re-check is not ok."),
        as_json: bool = typer.Option(False, "--json", help="Print the result as JSON."),
    ) -> None:
        """Re-check one seam of a run, with an operator's edit, as the verified planner checks a visit.

        Exits 0 when the seam is reachable and free, 3 when not (2 on bad input)."""
        with user_errors(session):
            from olp_core.recheck import job_of_run, recheck_seam, save_override

            values = {"dx_mm": dx_mm, "dy_mm": dy_mm, "dz_mm": dz_mm, "work_deg": work_deg,
                      "travel_deg": travel_deg, "roll_deg": roll_deg}
            edit = {k: v for k, v in values.items() if v}
            if edit:
                edit.update({"point": point} if point is not None else {})
                edit.update({"note": note} if note else {})
            elif point is not None or save:
                from olp_core.errors import UserInputError

                raise UserInputError("--point/--save need an edit: one of --dx-mm, --dy-mm, --dz-mm, --work-deg, "
                                     "--travel-deg, --roll-deg")
            result = recheck_seam(out_dir, seam, [edit] if edit else None, plugins=session.plugins)
            saved = None
            if save and (result.ok or force):
                saved = save_override(job_of_run(out_dir), seam, edit)
            if as_json:
                print(json.dumps({**result.as_dict(), "saved": None if saved is None else str(saved)}, indent=2))
            else:
                for line in result.lines():
                    print(line)
                if saved is not None:
                    print(f"saved into {saved}")
                elif save:
                    _stderr("not saved: the re-check is not ok (--force saves anyway)")
        if not result.ok:
            raise typer.Exit(3)

    _register_plugin_commands(app, session)
    return app


def _register_plugin_commands(app: typer.Typer, session: Session) -> None:
    from olp_core.commands import robots, scaffold

    robots.add_commands(app)
    scaffold.add_commands(app)
    for impl in session.plugins.pm.hook.olp_register_commands.get_hookimpls():
        try:
            impl.function(app=app)
        except Exception as exc:  # noqa: BLE001 - one broken plugin must not break the CLI
            if session.debug:
                raise
            _stderr(f"warning: plugin {impl.plugin_name!r}: olp_register_commands failed: {type(exc).__name__}: {exc}")
    _guard_commands(app, session)


def _guarded(callback: Callable, session: Session) -> Callable:
    """``callback`` run inside :func:`user_errors` (its signature kept for typer)."""
    if getattr(callback, "__olp_guarded__", False):
        return callback

    @functools.wraps(callback)
    def run(*args, **kwargs):
        with user_errors(session):
            return callback(*args, **kwargs)

    run.__olp_guarded__ = True  # type: ignore[attr-defined]
    return run


def _guard_commands(app: typer.Typer, session: Session) -> None:
    """Give every command — the core's and the plugins', in groups too — the CLI's error
    policy: an :class:`OlpError` is one line and its exit code, anything else one
    ``internal error`` line and exit 1, tracebacks only with ``--debug``."""
    for info in app.registered_commands:
        if info.callback is not None:
            info.callback = _guarded(info.callback, session)
    for group in app.registered_groups:
        if group.typer_instance is not None:
            _guard_commands(group.typer_instance, session)


def main(argv: list[str] | None = None) -> None:
    """Console-script entry point."""
    app = build_app()
    debug = "--debug" in (argv if argv is not None else sys.argv[1:])
    try:
        app(args=argv, prog_name="olp")
    except OlpError as exc:  # raised outside a command (plugin loading, app construction)
        if debug:
            raise
        _stderr(f"error: {exc}")
        sys.exit(exc.exit_code)
