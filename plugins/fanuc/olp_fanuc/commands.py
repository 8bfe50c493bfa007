"""CLI commands of olp-fanuc: ``olp fanuc check FILE.LS ...`` and ``olp controller send fanuc``.

``send fanuc`` sits in the ``controller send`` group shared with other controller
plugins (the group is looked up on the app before it is created). Commands parse
arguments and call library functions; the module top imports typer only.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import List, Optional

import typer

from olp_core.commands import command_group, exit_with_error


def add_commands(app: typer.Typer) -> None:
    """Add ``fanuc check`` and ``controller send fanuc`` to ``app``."""
    fanuc = command_group(app, "fanuc", "FANUC .LS programs: check them as the controller would.")
    fanuc.command("check")(check_ls)
    controller = command_group(app, "controller", "Robot controllers: emulators and program transfer.")
    send = command_group(controller, "send", "Send written programs to a controller, run them, print the result.")
    send.command("fanuc")(send_fanuc)


def check_ls(
    files: List[Path] = typer.Argument(..., help=".LS files to check"),
    model: Optional[str] = typer.Option("fanuc_m6ib", help="robot model for the motion groups and joint limits "
                                        "(fanuc_m6ib_gantry for programs with GP2; '' to skip)"),
    max_name_length: int = typer.Option(36, min=1, max=36, help="longest program name the controller takes"),
    job: Optional[Path] = typer.Option(None, help="job file whose cell.gantry narrows the gantry axes' limits"),
) -> None:
    """Parse .LS files and run the controller's checks (names, positions, groups, joint limits)."""
    from olp_core.errors import OlpError, ProgramFileError
    from olp_fanuc.checks import check_program
    from olp_fanuc.ls_parser import read_ls

    try:
        robot = None
        limits = None
        if model:
            from olp_core.plugins import load_plugins

            robot = load_plugins(strict=False).registry.get("robot_model", model).impl()
            if job is not None:
                from olp_core.jobs import load_job
                from olp_fanuc.writer import controller_limits

                limits = controller_limits(robot, load_job(job).job.cell)
        errors = 0
        for f in files:
            try:
                parsed = read_ls(f)
            except ProgramFileError as exc:  # one unreadable file: say so, check the others
                print(f"error: {exc}", file=sys.stderr)
                errors += 1
                continue
            problems = check_program(parsed, robot, max_name_length=max_name_length, limits=limits)
            for q in problems:
                print(q.format(str(f)), file=sys.stderr if q.severity == "error" else sys.stdout)
            errors += sum(q.severity == "error" for q in problems)
            if not any(q.severity == "error" for q in problems):
                print(f"{f}: ok: {parsed.program.name}, {len(parsed.program.lines)} lines, "
                      f"{len(parsed.program.positions)} positions")
    except OlpError as exc:
        exit_with_error(exc)
    if errors:
        raise typer.Exit(2)


def send_fanuc(
    files: List[Path] = typer.Argument(..., help=".LS files to upload"),
    host: str = typer.Option("127.0.0.1", help="controller address"),
    port: int = typer.Option(21, min=1, max=65535),
    user: str = typer.Option("", help="FTP user (blank is common on FANUC controllers)"),
    password_env: Optional[str] = typer.Option(None, help="environment variable holding the FTP password"),
    device: str = typer.Option("md:", help="target device: md: converts .LS into TP programs"),
    timeout: float = typer.Option(10.0, min=0.1, help="seconds per FTP operation"),
    attempts: int = typer.Option(3, min=1, help="tries for transient failures"),
) -> None:
    """Upload .LS programs to a FANUC controller by FTP (ASCII Program Loader)."""
    import os

    from olp_core.errors import OlpError, UserInputError
    from olp_fanuc.ftp_link import REFUSAL_HINT, FtpUploader

    try:
        password = ""
        if password_env:
            if password_env not in os.environ:
                raise UserInputError(f"environment variable {password_env} is not set")
            password = os.environ[password_env]
        up = FtpUploader(host, port, user=user, password=password, device=device, timeout_s=timeout,
                         attempts=attempts)
        refused = 0
        try:
            for f in files:
                try:
                    text = f.read_text(encoding="ascii")
                except (OSError, UnicodeDecodeError) as exc:
                    raise UserInputError(f"cannot read: {exc}", path=f) from None
                res = up.store_text(f.name, text)
                if res.ok:
                    print(f"{f.name}: uploaded to {up.endpoint} ({res.reply})")
                else:
                    refused += 1
                    print(f"error: {f.name}: {res.reply} — {REFUSAL_HINT}", file=sys.stderr)
        finally:
            up.close()
    except OlpError as exc:
        exit_with_error(exc)
    if refused:
        raise typer.Exit(1)
