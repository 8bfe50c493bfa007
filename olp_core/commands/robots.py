"""``olp robots`` and ``olp robot fk|ik``: list robot models, forward and inverse kinematics.

Joint values and poses at this surface are in the model's controller convention
(FANUC J3 against the horizontal), degrees and mm; poses are x, y, z (mm) and w, p, r
(degrees, fixed-axis X-Y-Z as FANUC defines them) in the robot's base frame.
"""

from __future__ import annotations

import json
import sys
from typing import Optional

import typer

from olp_core.errors import OlpError, UnreachableError, UserInputError


NEGATIVE_VALUES_AS_TYPED = {"ignore_unknown_options": True}
"""Click settings that pass ``-15.7,12.9,…`` to the command as its argument instead of
refusing it as an unknown option ``-1`` (the commands have no short options; ``--``
before the values works too)."""


def _fail(message: str, code: int = 2) -> None:
    print(f"error: {message}", file=sys.stderr)
    raise typer.Exit(code)


def _numbers(text: str, what: str, count: int | None = None) -> list[float]:
    """The numbers of a comma- (or semicolon-) separated list; an empty entry, a word,
    digits that are not ASCII, NaN, infinity or a magnitude above
    :data:`~olp_core.limits.MAX_COORDINATE` is a :class:`UserInputError` naming it."""
    parts = [p.strip() for p in text.replace(";", ",").split(",")]
    if parts and parts[-1] == "":
        parts.pop()  # a trailing comma
    if parts == [""]:
        parts = []
    from olp_core.limits import MAX_COORDINATE, ascii_number

    values = []
    for i, p in enumerate(parts, start=1):
        if p == "":
            raise UserInputError(f"{what}: value {i} is empty (expected comma-separated numbers)")
        v = ascii_number(p)
        if v is None:
            if p.lower().lstrip("+-") in ("nan", "inf", "infinity"):
                raise UserInputError(f"{what}: {p!r} is not a finite number")
            raise UserInputError(f"{what}: {p[:40]!r} is not a number (expected comma-separated numbers in ASCII "
                                 "digits)")
        if not abs(v) <= MAX_COORDINATE:
            raise UserInputError(f"{what}: {p[:40]!r} is out of range: at most {MAX_COORDINATE:,.0f} (mm or degrees) "
                                 "in magnitude is accepted (docs/limits.md)")
        values.append(v)
    if count is not None and len(values) != count:
        raise UserInputError(f"{what}: expected {count} comma-separated numbers, got {len(values)}")
    return values


def _model(name: str):
    from olp_core.plugins import load_plugins

    plugins = load_plugins()
    entry = plugins.registry.get("robot_model", name)  # UnknownImplementationError names the choices
    return entry.impl()


def _pose_dict(t) -> dict[str, float]:
    from olp_core.geometry.rotations import xyzwpr_from_pose

    v = xyzwpr_from_pose(t)
    return {k: round(float(x), 6) + 0.0 for k, x in zip(("x", "y", "z", "w", "p", "r"), v)}


def _fmt_pose(d: dict[str, float]) -> str:
    return "  ".join(f"{k.upper()} {d[k]:10.3f}" for k in ("x", "y", "z", "w", "p", "r"))


def list_models() -> list[dict]:
    """Rows of ``olp robots``: name, plugin, dof, description."""
    from olp_core.plugins import load_plugins

    plugins = load_plugins()
    rows = []
    for name in plugins.registry.names("robot_model"):
        entry = plugins.registry.get("robot_model", name)
        m = entry.impl()
        rows.append({"name": name, "plugin": entry.plugin, "dof": m.dof, "convention": m.convention,
                     "description": m.description})
    return rows


def fk_result(name: str, joints: list[float]) -> dict:
    """``{"flange": {x, y, z, w, p, r}, "tcp": {...}}`` for controller joint values."""
    from olp_core.kinematics.chain import kinematics_for

    model = _model(name)
    if len(joints) != model.dof:
        raise UserInputError(f"robot {name!r} has {model.dof} joints ({', '.join(model.joint_names)}), "
                             f"got {len(joints)} values")
    kin = kinematics_for(model)
    flange, tcp = kin.fk(joints)
    out = {"flange": _pose_dict(flange), "tcp": _pose_dict(tcp)}
    viol = kin.limit_violations(joints)
    if viol:
        out["warnings"] = ["beyond a joint limit: " + v for v in viol]
    return out


def ik_result(name: str, pose: list[float]) -> dict:
    """Every solution within limits of TCP pose x, y, z, w, p, r (base frame), nearest home
    first: ``{"solutions": [{"joints": [...], "singularity": s}], "reason": None}``; when
    there is none, ``solutions`` is empty and ``reason``/``message`` say why."""
    from olp_core.kinematics.chain import kinematics_for
    from olp_core.kinematics.ik import IkSolver
    from olp_core.geometry.rotations import pose_from_xyzwpr

    model = _model(name)
    kin = kinematics_for(model)
    if kin.arm_offset:
        raise UserInputError(f"robot {name!r} has {kin.arm_offset} axes before its arm (a gantry): "
                             "its IK needs a cell (use the check stage)")
    try:
        sols = IkSolver(kin).solve(pose_from_xyzwpr(pose))
    except UnreachableError as e:
        return {"solutions": [], "reason": e.reason, "message": str(e)}
    return {"solutions": [{"joints": [round(float(v), 6) + 0.0 for v in q], "singularity": round(float(s), 6)}
                          for q, s in zip(sols.q, sols.sigma)], "reason": None}


def add_commands(app: typer.Typer) -> None:
    """Add ``olp robots`` and the ``olp robot`` group (``fk``, ``ik``) to ``app``."""

    @app.command("robots")
    def robots_cmd(as_json: bool = typer.Option(False, "--json", help="print JSON")) -> None:
        """List the registered robot models: name, plugin, joints, description."""
        try:
            rows = list_models()
        except OlpError as exc:
            _fail(str(exc), exc.exit_code)
        if as_json:
            print(json.dumps(rows, indent=2))
            return
        from rich.console import Console
        from rich.table import Table

        table = Table(title="robot models")
        for col in ("name", "plugin", "dof", "convention", "description"):
            table.add_column(col)
        for r in rows:
            table.add_row(r["name"], r["plugin"], str(r["dof"]), r["convention"], r["description"])
        Console().print(table)

    robot = typer.Typer(help="Kinematics of one robot model (controller joint convention, mm, deg).",
                        no_args_is_help=True)

    @robot.command("fk", context_settings=NEGATIVE_VALUES_AS_TYPED,
                   epilog="Negative values as typed: olp robot fk fanuc_m6ib -15.7,12.9,-30,0,-90,0")
    def fk_cmd(name: str = typer.Argument(..., help="robot model name (see `olp robots`)"),
               joints: str = typer.Argument(..., help="J1,...,Jn in degrees (mm for gantry axes), e.g. "
                                            "-15.7,12.9,-30,0,-90,0"),
               as_json: bool = typer.Option(False, "--json", help="print JSON")) -> None:
        """Flange and TCP pose (x, y, z mm; w, p, r deg) in the robot's base frame."""
        try:
            res = fk_result(name, _numbers(joints, "joint values"))
        except OlpError as exc:
            _fail(str(exc), exc.exit_code)
        if as_json:
            print(json.dumps(res, indent=2))
            return
        print(f"flange  {_fmt_pose(res['flange'])}")
        print(f"tcp     {_fmt_pose(res['tcp'])}")
        for w in res.get("warnings", []):
            print(f"warning: {w}", file=sys.stderr)

    @robot.command("ik", context_settings=NEGATIVE_VALUES_AS_TYPED,
                   epilog="Negative values as typed: olp robot ik fanuc_m6ib -800,-200,300,-180,0,-15")
    def ik_cmd(name: str = typer.Argument(..., help="robot model name (see `olp robots`)"),
               pose: str = typer.Argument(..., help="x,y,z,w,p,r of the TCP (mm, deg) in the base frame, e.g. "
                                          "-800,-200,300,-180,0,-15"),
               as_json: bool = typer.Option(False, "--json", help="print JSON")) -> None:
        """Every joint solution within limits for a TCP pose, nearest the home first."""
        try:
            res = ik_result(name, _numbers(pose, "pose x,y,z,w,p,r", 6))
        except OlpError as exc:
            _fail(str(exc), exc.exit_code)
        if as_json:
            print(json.dumps(res, indent=2))
            if not res["solutions"]:
                raise typer.Exit(2)
            return
        if not res["solutions"]:  # the pose cannot be served: bad input, not an internal failure
            _fail(f"no solution ({res['reason']}): {res['message']}")
        for i, s in enumerate(res["solutions"], 1):
            js = "  ".join(f"{v:9.3f}" for v in s["joints"])
            print(f"{i:2d}: {js}   singularity {s['singularity']:.4f}")

    app.add_typer(robot, name="robot")


def main(argv: Optional[list[str]] = None) -> None:  # pragma: no cover - manual use
    app = typer.Typer()
    add_commands(app)
    app(argv)
