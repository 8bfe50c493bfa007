"""``olp sequence FILE``: order the points (or joint configurations) of a CSV file."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Optional

import typer

METRIC_HELP = "euclidean (mm) | l1 (eq. 5, deg) | l2 (deg) | max (deg) | time (s)"


def _floats(text: str | None, what: str, n: int) -> list[float] | None:
    from olp_core.errors import UserInputError

    if text is None:
        return None
    from olp_core.limits import ascii_number

    vals = [ascii_number(v) for v in text.split(",") if v.strip()]
    if any(v is None for v in vals):
        raise UserInputError(f"{what}: expected numbers (ASCII digits) separated by commas, got {text!r}")
    if len(vals) == 1:
        vals = vals * n
    if len(vals) != n or any(not math.isfinite(v) or v <= 0 for v in vals):
        raise UserInputError(f"{what}: expected one positive finite value or {n} (one per joint), got {text!r}")
    if any(not RATE_RANGE[0] <= v <= RATE_RANGE[1] for v in vals):
        raise UserInputError(f"{what}: expected values from {RATE_RANGE[0]:g} to {RATE_RANGE[1]:g} (docs/limits.md), "
                             f"got {text!r}")
    return vals


RATE_RANGE = (1e-3, 1e6)
"""Accepted joint speeds (deg/s) and accelerations (deg/s²) of metric time: beyond them
travel times underflow or overflow."""
MAX_LAMBDA = 1e6
"""Largest weight λ of the region term: λ·Δμ² stays finite for any region values."""


def sequence_command(
    file: Path = typer.Argument(..., help="CSV: header row, one point (x, y[, z] mm) or joint configuration (deg) "
                                "per row"),
    metric: str = typer.Option("euclidean", "--metric", help=METRIC_HELP),
    closed: bool = typer.Option(False, "--closed/--open", help="closed tour or open path (default --open)"),
    start: Optional[int] = typer.Option(None, "--start", help="row index (0-based) that must come first"),
    mode: str = typer.Option("default", "--mode", help="default (memetic GA + exact) | paper (seed papers' GA) | sa"),
    seed: int = typer.Option(0, "--seed", min=0, help="random seed (same seed, same order)"),
    as_json: bool = typer.Option(False, "--json", help="print a JSON object instead of the report"),
    region_lambda: float = typer.Option(0.0, "--lambda", help="weight λ of the region term (eq. 6; column 'region')"),
    vmax: Optional[str] = typer.Option(None, "--vmax",
                                       help="metric time: joint speeds, deg/s (one value or per joint)"),
    amax: Optional[str] = typer.Option(None, "--amax",
                                       help="metric time: joint accelerations, deg/s² (one or per joint)"),
    out: Optional[Path] = typer.Option(None, "--out", help="folder for convergence.png (default: none written)"),
    time_limit: Optional[float] = typer.Option(None, "--time-limit", min=0.001, max=86400.0,
                                               help="stop the search after this many seconds and print the best "
                                               "order found by then (default: no limit; same seed, same order)"),
) -> None:
    """Order the rows of FILE (and print the order, cost and convergence)."""
    from olp_core.commands import exit_with_error
    from olp_core.errors import OlpError

    try:
        _run(file, metric, closed, start, mode, seed, as_json, region_lambda, vmax, amax, out, time_limit)
    except OlpError as err:
        exit_with_error(err)


def check_out_folder(out: Path) -> None:
    """Raise :class:`UserInputError` unless ``out`` is a folder olp can write into, or a
    new folder it can create (checked before the search, so that a long run does not
    end on ``FileExistsError`` or ``PermissionError``)."""
    import os

    from olp_core.errors import UserInputError

    if out.exists() and not out.is_dir():
        raise UserInputError("--out: is a file, expected a folder (for convergence.png)", path=out)
    parent = out
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise UserInputError(f"--out: {parent} is a file, so the folder cannot be created", path=out)
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UserInputError(f"--out: the folder {parent} is not writable", path=out)


def write_convergence(out: Path, sol, title: str, unit: str) -> None:
    """``out/convergence.png`` (the folder made if needed); an OS refusal (read-only file
    system, permissions, full disk) is a :class:`UserInputError` naming the folder."""
    from olp_core.errors import UserInputError
    from olp_ga.pictures import convergence_png

    made = not out.exists()
    try:
        out.mkdir(parents=True, exist_ok=True)
        convergence_png(out / "convergence.png", sol.best, sol.mean, title=title, unit=unit)
    except OSError as exc:
        # no half-written picture (a full disk left an empty convergence.png), nor a folder made for it
        (out / "convergence.png").unlink(missing_ok=True)
        if made:
            try:
                out.rmdir()
            except OSError:
                pass
        raise UserInputError(f"--out: cannot write convergence.png: {exc.strerror or exc}", path=out) from None


class _Progress:
    """Progress of a long search on a terminal (stderr): generation, best cost, seconds.

    Shown only when stderr is a terminal and the search has run for ``after_s``
    seconds; redrawn at most every ``every_s`` seconds."""

    def __init__(self, unit: str, time_limit: float | None, after_s: float = 1.0, every_s: float = 0.25) -> None:
        from rich.console import Console

        self.console = Console(stderr=True)
        self.enabled = self.console.is_terminal
        self.unit, self.time_limit = unit, time_limit
        self.after_s, self.every_s = after_s, every_s
        self.status = None
        self.last = -1.0

    def __call__(self, generation: int, best: float, seconds: float) -> None:
        if not self.enabled or seconds < self.after_s or seconds - self.last < self.every_s:
            return
        self.last = seconds
        limit = f" of {self.time_limit:g} s" if self.time_limit is not None else ""
        text = f"sequencing: generation {generation}, best {best:,.3f} {self.unit}, {seconds:.0f} s{limit}"
        if self.status is None:
            self.status = self.console.status(text)
            self.status.start()
        else:
            self.status.update(text)

    def close(self) -> None:
        if self.status is not None:
            self.status.stop()


def _run(file, metric, closed, start, mode, seed, as_json, region_lambda, vmax, amax, out, time_limit=None) -> None:
    import numpy as np

    from olp_core.errors import UserInputError
    from olp_ga.csvinput import read_task_csv
    from olp_ga.metrics import METRICS, UNITS, cost_matrix
    from olp_ga.problem import TaskProblem
    from olp_ga.solve import solve_tasks

    if metric not in METRICS:
        raise UserInputError(f"--metric: expected one of {', '.join(METRICS)}, got {metric!r}")
    if mode not in ("default", "paper", "sa"):
        raise UserInputError(f"--mode: expected default, paper or sa, got {mode!r}")
    table = read_task_csv(file)
    q = np.asarray(table.values, float)
    n, d = q.shape
    if metric == "euclidean" and d not in (2, 3):
        raise UserInputError(f"metric euclidean expects 2 or 3 coordinate columns (x, y[, z]), found {d}: "
                             f"{', '.join(table.columns)}", path=file)
    if start is not None and not 0 <= start < n:
        raise UserInputError(f"--start {start}: expected a row index from 0 to {n - 1}")
    speeds = _floats(vmax, "--vmax", d)
    accels = _floats(amax, "--amax", d)
    if metric == "time" and (speeds is None or accels is None):
        raise UserInputError("metric time needs --vmax and --amax (joint speeds deg/s, accelerations deg/s²)")
    if metric != "time" and (speeds is not None or accels is not None):  # they were silently ignored
        raise UserInputError(f"--vmax and --amax are for --metric time; metric {metric} does not use them")
    if not math.isfinite(region_lambda) or not 0 <= region_lambda <= MAX_LAMBDA:
        raise UserInputError(f"--lambda {region_lambda}: expected a finite weight from 0 to {MAX_LAMBDA:g}")
    if region_lambda and table.region is None:
        raise UserInputError("--lambda needs a 'region' (or 'mu') column in the file", path=file)
    if out is not None:
        check_out_folder(out)
    with np.errstate(over="ignore", invalid="ignore"):
        C = cost_matrix(metric, q, max_speed_deg_s=speeds, max_accel_deg_s2=accels, region_mu=table.region,
                        weight_lambda=region_lambda)
    if not np.isfinite(C).all() or float(np.abs(C).max(initial=0.0)) * n > 1e300:
        raise UserInputError(f"the {metric} costs between rows overflow: check the values and options", path=file)
    problem = TaskProblem.from_points(C, closed=closed, start=start)
    progress = _Progress(UNITS[metric], time_limit)
    try:
        sol = solve_tasks(problem, mode=mode, seed=seed, time_limit_s=time_limit,
                          progress=progress if progress.enabled else None)
    finally:
        progress.close()
    if out is not None:
        write_convergence(out, sol, f"{file.name}: {sol.method}", UNITS[metric])
    if as_json:
        result = {"order": [int(i) for i in sol.order], "cost": round(sol.cost, 9), "metric": metric,
                  "optimal": sol.optimal, "seconds": round(sol.seconds, 4)}
        if time_limit is not None:
            result["stopped_by_time_limit"] = sol.stopped_by_time_limit
        sys.stdout.write(json.dumps(result) + "\n")
        return
    _report(file, table, sol, metric, UNITS[metric], closed, start, time_limit)


def _report(file, table, sol, metric, unit, closed, start, time_limit=None) -> None:
    from rich.console import Console
    from rich.table import Table

    from olp_ga.pictures import sparkline

    con = Console()
    t = Table(title=f"olp sequence {file.name}", show_header=False, box=None)
    t.add_row("tasks", str(len(sol.order)))
    t.add_row("metric", f"{metric} [{unit}]")
    t.add_row("path", ("closed tour" if closed else "open path")
              + (f", starting at row {start}" if start is not None else ""))
    t.add_row("method", sol.method)
    t.add_row("cost", f"{sol.cost:.3f} {unit}")
    t.add_row("optimal", "yes (proven by the exact solver)" if sol.optimal else "not proven")
    t.add_row("time", f"{sol.seconds:.2f} s" + (f" (stopped at the time limit of {time_limit:g} s: the best order "
                                                 "found by then)" if sol.stopped_by_time_limit else ""))
    con.print(t)
    if len(sol.best) > 1:
        con.print(f"convergence over {len(sol.best) - 1} generations, "
                  f"best {sol.best[0]:.3f} → {sol.best[-1]:.3f} {unit}")
        con.print(f"  best {sparkline(sol.best)}")
        if sol.mean:
            con.print(f"  mean {sparkline(sol.mean)}")
    con.print("order (row indices): " + " ".join(str(i) for i in sol.order))
    con.print("order (labels):      " + " ".join(table.labels[i] for i in sol.order))


def add_commands(app: typer.Typer) -> None:
    """Add ``olp sequence`` to the root typer ``app``."""
    app.command("sequence", help="Order the points or joint configurations of a CSV file (GA, exact, SA).")(
        sequence_command)
