"""The ``joints-csv`` reader: a file of robot joint configurations → a Block of point tasks.

Seed 2's tasks are given in joint space: one configuration per spot, measured by the
vision system (Table II). The pipeline's ``read`` stage returns a
:class:`~olp_core.domain.Block`, so each configuration becomes a **zero-length weld**:

- one :class:`~olp_core.domain.block.Segment` with ``start == end`` = the TCP position of
  the configuration (forward kinematics of the robot model, mm);
- ``Weld.joints_deg`` = the configuration (degrees, the model's controller convention —
  FANUC J3 against the horizontal for FANUC models);
- ``Weld.torch`` = the tool's z axis at that configuration (unit vector);
- ``Weld.position`` = ``"spot"``, ``declared_length_mm`` = 0.

The block's object frame {O} is the **base frame of the robot that recorded the
configurations** (for the FANUC models, FANUC's world frame on the J1 axis at J2 height);
the ``point-task`` classifier places the points in {W} with that robot's mount.

File format (CSV, UTF-8 or ASCII): lines starting with ``#`` are comments (name the
source there); a header row; one configuration per row. Columns: an optional label
(``point``, ``id``, ``label`` or ``name``) and one column per joint named ``j1`` … ``jn``
(case-insensitive; ``joint_1`` … also accepted), n = the model's joint count. Any other
column is an error (so a typo cannot drop a joint). Bad values are reported with line
and column.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from pydantic import Field

from olp_core.stages import CadReader, Options

if TYPE_CHECKING:
    from olp_core.stages import ReadInputs
    from olp_core.context import StageContext
    from olp_core.domain import Block
    from olp_core.robots import RobotModel

LABEL_COLUMNS = ("point", "id", "label", "name")


class JointTable:
    """Rows of a joint-configuration file: labels, configurations (deg), file lines."""

    def __init__(self, labels: list[str], joints: list[list[float]], lines: list[int], comments: list[str]) -> None:
        self.labels, self.joints, self.lines, self.comments = labels, joints, lines, comments


def _joint_index(name: str) -> int | None:
    import re

    m = re.fullmatch(r"(?:j|joint_?|theta_?|θ_?)(\d+)", name.strip().lower())
    return int(m.group(1)) if m else None


def read_joint_table(path: str | Path, dof: int | None = None) -> JointTable:
    """Parse a joint-configuration CSV (see the module docstring).

    Raises :class:`~olp_core.errors.CadFileError` with line (and column) for bad input.
    """
    from olp_core.errors import CadFileError
    from olp_core.limits import MAX_TASK_CSV_BYTES, regular_file_bytes

    p = Path(path)
    data = regular_file_bytes(p, max_bytes=MAX_TASK_CSV_BYTES, what="a joint-configuration CSV file",
                              error=CadFileError)
    return joint_table_from_bytes(data, p, dof)


def joint_table_from_bytes(data: bytes, path: str | Path = "<bytes>", dof: int | None = None) -> JointTable:
    """:func:`read_joint_table` of a file's bytes (``path`` names it in errors)."""
    import csv

    from olp_core.errors import CadFileError
    from olp_core.limits import MAX_COORDINATE, MAX_TASKS, ascii_number

    p = path
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise CadFileError(f"not UTF-8 text ({exc.reason})", path=p) from None
    header: list[str] | None = None
    label_col: int | None = None
    joint_cols: list[int] = []
    labels: list[str] = []
    joints: list[list[float]] = []
    lines: list[int] = []
    comments: list[str] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        if not raw.strip():
            continue
        if raw.lstrip().startswith("#"):
            comments.append(raw.lstrip()[1:].strip())
            continue
        cells = next(csv.reader([raw]))
        if header is None:
            header = [c.strip() for c in cells]
            by_joint: dict[int, int] = {}
            for col, name in enumerate(header):
                if name.lower() in LABEL_COLUMNS and label_col is None:
                    label_col = col
                    continue
                k = _joint_index(name)
                if k is None:
                    raise CadFileError(f"unknown column {name!r}: expected a label column ({', '.join(LABEL_COLUMNS)}) "
                                       "and joint columns j1, j2, ...", path=p, line=lineno,
                                       column=sum(len(c) + 1 for c in cells[:col]) + 1)
                if k in by_joint:
                    raise CadFileError(f"joint column j{k} appears twice", path=p, line=lineno,
                                       column=sum(len(c) + 1 for c in cells[:col]) + 1)
                by_joint[k] = col
            n = len(by_joint)
            if sorted(by_joint) != list(range(1, n + 1)) or n == 0:
                raise CadFileError(f"joint columns must be j1..jn without gaps, found {sorted(by_joint)}", path=p,
                                   line=lineno)
            if dof is not None and n != dof:
                raise CadFileError(f"{n} joint columns, but the robot model has {dof} joints", path=p, line=lineno)
            joint_cols = [by_joint[k] for k in range(1, n + 1)]
            continue
        if len(cells) != len(header):
            raise CadFileError(f"{len(cells)} values, the header has {len(header)} columns", path=p, line=lineno)
        if len(joints) >= MAX_TASKS:
            raise CadFileError(f"more than {MAX_TASKS:,} configurations: at most that many are accepted "
                               "(docs/limits.md)", path=p, line=lineno)
        q = []
        for j, col in enumerate(joint_cols):
            cell = cells[col].strip()
            v = ascii_number(cell)
            if v is None or not abs(v) <= MAX_COORDINATE:
                column = sum(len(c) + 1 for c in cells[:col]) + 1
                shown = cell if len(cell) <= 40 else cell[:37] + "..."
                why = (f"a number in degrees, not {shown!r}" if v is None else
                       f"at most {MAX_COORDINATE:,.0f} in magnitude, not {shown!r} (docs/limits.md)")
                raise CadFileError(f"j{j + 1} must be {why}", path=p, line=lineno, column=column)
            q.append(v)
        label = cells[label_col].strip() if label_col is not None else str(len(joints) + 1)
        if not label:
            raise CadFileError("empty point label", path=p, line=lineno, column=1)
        if label in labels:
            raise CadFileError(f"point {label!r} appears twice (first on line {lines[labels.index(label)]})",
                               path=p, line=lineno)
        labels.append(label)
        joints.append(q)
        lines.append(lineno)
    if header is None:
        raise CadFileError("no header row: expected e.g. 'point,j1,j2,j3,j4,j5,j6'", path=p, line=1)
    if not joints:
        raise CadFileError("no configurations after the header row", path=p)
    return JointTable(labels, joints, lines, comments)


def robot_for_points(ctx: "StageContext | None", robot: str | None) -> tuple[str, "RobotModel"]:
    """The cell robot (name) and its model that the configurations belong to."""
    from olp_core.errors import UserInputError

    if ctx is None:
        raise UserInputError("joint configurations need the job's cell (which robot model they belong to)")
    names = [r.name for r in ctx.cell.robots]
    name = robot or names[0]
    if name not in names:
        raise UserInputError(f"robot {name!r} is not in the cell; robots: {', '.join(names)}")
    return name, ctx.robot_model(ctx.cell.robot(name).model)


class JointsCsvReader(CadReader):
    """Joint configurations (CSV, degrees) as zero-length point tasks (seed 2 Table II)."""

    class Options(Options):
        robot: str | None = Field(None, description="cell robot the configurations belong to (default: the first)")
        thickness_mm: float = Field(1.0, gt=0, description="sheet thickness of the spots, mm")
        name: str | None = Field(None, description="block name (default: the file name without extension)")

    @classmethod
    def sniff(cls, head: bytes) -> bool:
        lines = [ln.strip() for ln in head.decode("utf-8", "ignore").splitlines() if ln.strip()]
        rows = [ln for ln in lines if not ln.startswith("#")]
        if not rows:
            return False
        cols = [c.strip().lower() for c in rows[0].split(",")]
        return "j1" in cols and all(c in LABEL_COLUMNS or _joint_index(c) is not None for c in cols)

    def run(self, inputs: "ReadInputs", ctx: "StageContext | None" = None) -> "Block":
        path = inputs.path
        import numpy as np

        from olp_core.domain import Block, Joint, Part, Segment, Weld
        from olp_core.kinematics.chain import kinematics_for

        robot, model = robot_for_points(ctx, self.options.robot)
        table = read_joint_table(path, model.dof)
        kin = kinematics_for(model)
        from olp_core.errors import CadFileError

        welds = []
        for label, q, line in zip(table.labels, table.joints, table.lines):
            bad = kin.limit_violations(q)
            if bad:
                raise CadFileError(f"point {label}: {'; '.join(bad)} (model {model.name})", path=path, line=line)
            t = kin.fk(q)[1]
            p = tuple(round(float(x), 6) for x in t[:3, 3])
            z = tuple(round(float(x), 9) for x in t[:3, 2] / np.linalg.norm(t[:3, 2]))
            welds.append(Weld(id=f"P{label}", joint="points", position="spot", torch=z, declared_length_mm=0.0,
                              segments=[Segment(start=p, end=p)], source_line=line, joints_deg=[float(v) for v in q]))
        th = self.options.thickness_mm
        name = self.options.name or Path(path).stem
        info = {"robot": robot, "model": model.name, "frame": f"base frame of robot {robot}",
                "points": str(len(welds))}
        if table.comments:
            info["source"] = " ".join(table.comments)
        return Block(name=name, source=str(path), parts=[Part(name="sheet", thickness_mm=th)],
                     joints=[Joint(id="points", part_a="sheet", part_b="sheet", thickness_a_mm=th, thickness_b_mm=th,
                                   welds=welds)], info=info)
