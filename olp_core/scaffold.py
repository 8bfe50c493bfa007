"""``olp new-plugin NAME``: the skeleton of a plugin for another robot brand.

:func:`write_plugin_skeleton` writes a working minimal plugin — the one
``docs/writing-a-plugin.md`` builds step by step — for an integrator to fill in:

- ``pyproject.toml``: distribution ``olp-<name>`` with the entry point
  ``[project.entry-points.olp] <name> = "olp_<name>.plugin"``;
- ``olp_<name>/plugin.py``: hook implementations (imports inside the hooks, so loading
  plugins stays cheap) registering a program writer ``<name>`` and a controller link
  ``<name>-folder``;
- ``olp_<name>/writer.py``: a writer turning each neutral program into a plain-text robot
  program (one line per step, points in mm and degrees) — replace its format with the
  brand's language;
- ``olp_<name>/link.py``: a link that copies the programs into a folder (a controller's
  network share) — replace it with the brand's transfer (FTP, sockets, ...);
- ``tests/test_<name>_writer.py``: a pytest test of the writer;
- ``README.md``.

Pure Python, standard library only.
"""

from __future__ import annotations

import importlib.util
import os
import re
import shutil
import tempfile
from pathlib import Path
from string import Template

from olp_core.errors import UserInputError

NAME_RULE = re.compile(r"^[a-z][a-z0-9_]{0,30}$")

_PYPROJECT = """[build-system]
requires = ["setuptools>=68"]
build-backend = "setuptools.build_meta"

[project]
name = "olp-$dist"
version = "0.1.0"
description = "$title robot programs for olp"
requires-python = ">=3.11"
dependencies = ["olp-core"]

[project.optional-dependencies]
test = ["pytest"]

[project.entry-points.olp]
$name = "olp_$name.plugin"

[tool.setuptools.packages.find]
include = ["olp_$name*"]
"""

_INIT = '''"""olp-$dist: $title robot programs for olp."""

__version__ = "0.1.0"
'''

_PLUGIN = '''"""Hook implementations of olp-$dist (imports stay inside the hooks: loading plugins stays cheap)."""

from __future__ import annotations

from olp_core import hookimpl


@hookimpl
def olp_register_program_writers(register):
    from olp_$name.writer import ${cls}Writer

    register("$name", ${cls}Writer)


@hookimpl
def olp_register_controller_links(register):
    from olp_$name.link import FolderLink

    register("$name-folder", FolderLink)
'''

_WRITER = '''"""The ``$name`` program writer: neutral programs -> $title programs (plain text).

One ``<program>.txt`` per neutral program in ``<folder>/`` of the output folder. Each step
becomes one line; points are written in {W}: x, y, z in mm and roll, pitch, yaw in
degrees. Replace ``program_text`` with the brand's language.
"""

from __future__ import annotations

from pydantic import Field

from olp_core.stages import Options, ProgramWriter


def program_text(program) -> str:
    """The text of one :class:`olp_core.domain.NeutralProgram` (LF line endings)."""
    lines = [f"PROGRAM {program.name} ROBOT {program.robot} BLOCK {program.block}"]
    for p in program.points:
        x, y, z = p.position
        r, pi, yw = p.rpy_deg
        lines.append(f"POINT {p.name} {x:.1f} {y:.1f} {z:.1f} {r:.1f} {pi:.1f} {yw:.1f}")
    for s in program.steps:
        if s.kind == "home":
            lines.append("HOME")
        elif s.kind == "move_joint":
            lines.append(f"MOVJ {s.point} {s.speed_pct:g}%")
        elif s.kind == "move_linear":
            lines.append(f"MOVL {s.point} {s.speed_mm_s:g}mm/s")
        elif s.kind == "move_circular":
            lines.append(f"MOVC {s.via} {s.point} {s.speed_mm_s:g}mm/s")
        elif s.kind == "arc_on":
            lines.append("ARCON")
        elif s.kind == "arc_off":
            lines.append("ARCOFF")
        elif s.kind == "touch":
            dx, dy, dz = s.direction
            lines.append(f"TOUCH {dx:.3f} {dy:.3f} {dz:.3f} {s.distance_mm:g}mm")
        elif s.kind == "shift":
            dx, dy, dz = s.offset_mm
            lines.append(f"SHIFT {dx:.1f} {dy:.1f} {dz:.1f}")
    lines.append("END")
    return "\\n".join(lines) + "\\n"


class ${cls}Writer(ProgramWriter):
    """$title programs (plain text, one line per step)."""

    class Options(Options):
        folder: str = Field("$name", description="sub-folder of the output folder for the programs")

    def run(self, inputs, ctx):
        """Write the plan's programs (``inputs.plan.programs``) into the folder."""
        from olp_core.domain import ProgramSet, WrittenProgram
        from olp_core.naming import safe_filename

        folder = safe_filename(self.options.folder)
        programs = inputs.plan.programs
        written = []
        for prog in programs:
            name = safe_filename(prog.name)
            path = ctx.output_path(folder, f"{name}.txt")
            path.write_text(program_text(prog), encoding="utf-8", newline="\\n")
            written.append(WrittenProgram(robot=prog.robot, name=name, files=[ctx.relative(path)]))
        return ProgramSet(writer="$name", neutral=list(programs), written=written)
'''

_LINK = '''"""The ``$name-folder`` link: copies the written programs into a folder (a controller share).

Replace it with the brand's transfer; keep the contract: return a LinkReport, report a
refused program in ``RobotRun.errors``, raise ControllerError when the controller never answers.
"""

from __future__ import annotations

from pydantic import Field

from olp_core.stages import ControllerLink, Options


class FolderLink(ControllerLink):
    """Copies the programs into ``inbox`` (relative to the job file)."""

    class Options(Options):
        inbox: str = Field(description="folder the controller reads programs from")

    def run(self, inputs, ctx):
        """Copy the written programs (``inputs.programs``) into the inbox."""
        import shutil

        from olp_core.errors import ControllerError
        from olp_core.stages import LinkReport, RobotRun

        inbox = ctx.resolve(self.options.inbox)
        if not inbox.is_dir():
            raise ControllerError(f"controller folder {inbox} does not exist")
        runs = []
        for wp in inputs.programs.written:
            for rel in wp.files:
                shutil.copyfile(ctx.out_dir / rel, inbox / (ctx.out_dir / rel).name)
            runs.append(RobotRun(robot=wp.robot, program=wp.name, transferred=True))
        return LinkReport(link="$name-folder", endpoint=str(inbox), robots=runs)
'''

_TEST = '''"""The $name writer writes one line per step (run: pytest tests/)."""

from __future__ import annotations

from olp_core.context import StageContext
from olp_core.domain import Cell, NeutralProgram, Plan, ProgramPoint, RobotMount, RobotPlan, SeamSet, Step
from olp_core.stages import WriteInputs
from olp_$name.writer import ${cls}Writer


def test_writer_writes_one_line_per_step(tmp_path):
    prog = NeutralProgram(name="B1_R1", robot="R1", block="B1",
                          points=[ProgramPoint(name="T01", position=(100.0, 0.0, 50.0), rpy_deg=(180.0, 0.0, 0.0),
                                               role="start", seam="W-1")],
                          steps=[Step(kind="home"), Step(kind="move_linear", point="T01", speed_mm_s=80.0),
                                 Step(kind="arc_on"), Step(kind="arc_off"), Step(kind="home")])
    ctx = StageContext(cell=Cell(robots=[RobotMount(name="R1", model="any")]), out_dir=tmp_path)
    plan = Plan(planner="test", block="B1", robots=[RobotPlan(robot="R1", program=prog)])
    result = ${cls}Writer().run(WriteInputs(plan=plan, seams=SeamSet(block="B1", classifier="test", seams=[])), ctx)
    text = (tmp_path / result.written[0].files[0]).read_text()
    assert text.splitlines() == ["PROGRAM B1_R1 ROBOT R1 BLOCK B1", "POINT T01 100.0 0.0 50.0 180.0 0.0 0.0",
                                 "HOME", "MOVL T01 80mm/s", "ARCON", "ARCOFF", "HOME", "END"]
'''

_README = """# olp-$dist

$title robot programs for olp, made with `olp new-plugin $name`. See the project's
`docs/writing-a-plugin.md` for what each part does.

- writer `$name`: the plan's neutral programs -> `<folder>/<program>.txt`
- link `$name-folder`: copies the programs into a controller folder

Install it next to olp (`pip install -e .`), check `olp plugins`, and use it in a job:

```yaml
  - stage: plan
    use: standard
  - stage: write
    use: $name
  - stage: link
    use: $name-folder
    options: {inbox: controller_inbox}
```

Run its tests with `pytest tests/`.
"""


def _class_name(name: str) -> str:
    return "".join(part.capitalize() for part in name.split("_"))


def write_plugin_skeleton(name: str, dest: str | Path) -> list[Path]:
    """Write the skeleton of plugin ``name`` into ``dest/olp-<name>/``.

    Parameters
    ----------
    name : the plugin's name: lower-case letters, digits and ``_``, starting with a
        letter (the package is ``olp_<name>``, the distribution ``olp-<name>``).
    dest : the folder to create the plugin folder in.

    Returns
    -------
    list of Path
        The files written, in writing order.

    Raises :class:`UserInputError` for a bad name or when ``dest/olp-<name>`` exists.
    """
    if not NAME_RULE.match(name):
        raise UserInputError(f"plugin name {name!r}: use lower-case letters, digits and '_', starting with a letter")
    if importlib.util.find_spec(f"olp_{name}") is not None:
        raise UserInputError(f"plugin name {name!r}: a package olp_{name} is installed already; choose another name")
    dist = name.replace("_", "-")
    dest = Path(dest)
    root = dest / f"olp-{dist}"
    if root.exists():
        raise UserInputError(f"{root} exists already; choose another name or folder")
    if dest.exists() and not dest.is_dir():
        raise UserInputError("is a file: expected the folder to create the plugin in", path=dest)
    values = {"name": name, "dist": dist, "cls": _class_name(name), "title": name.replace("_", " ").title()}
    files = {
        "pyproject.toml": _PYPROJECT,
        "README.md": _README,
        f"olp_{name}/__init__.py": _INIT,
        f"olp_{name}/plugin.py": _PLUGIN,
        f"olp_{name}/writer.py": _WRITER,
        f"olp_{name}/link.py": _LINK,
        f"tests/test_{name}_writer.py": _TEST,
    }
    tmp = None
    try:  # written into a hidden sibling and renamed: a failure leaves no half-written plugin
        dest.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".olp-{dist}.tmp-", dir=dest))
        for rel, template in files.items():
            p = tmp / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_text(Template(template).substitute(values), encoding="utf-8", newline="\n")
        os.chmod(tmp, 0o777 & ~_umask())
        os.rename(tmp, root)
    except OSError as exc:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        raise UserInputError(f"cannot write the plugin: {exc.strerror or exc}", path=exc.filename or dest) from None
    return [root / rel for rel in files]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
