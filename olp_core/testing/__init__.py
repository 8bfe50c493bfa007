"""Test helpers for the core and for plugin authors: a toy plugin (reader, classifier,
writer, one-joint arm) that needs no bundled plugin, a toy job, and plugin loading.

Use them from a test::

    from olp_core.testing import toy_plugins, write_toy_job

    def test_my_stage(tmp_path):
        job = write_toy_job(tmp_path)
        result = run_job(load_job(job), toy_plugins(), out=tmp_path / "out")

pytest fixtures of the same names are in :mod:`olp_core.testing.fixtures` (import them
into a ``conftest.py``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from olp_core import hookimpl
from olp_core.domain import (Block, GeometryClass, Joint, ProgramSet, Seam, SeamSet, Segment, TeachingPoint, Weld,
                             WrittenProgram)
from olp_core.errors import CadFileError
from olp_core.plugins import Plugins, load_plugins
from olp_core.robots import RobotModel
from olp_core.stages import CadReader, GeometryClassifier, Options, ProgramWriter

TOY_URDF = """<robot name="toy"><link name="base_link"/><link name="flange"/>
<joint name="j1" type="revolute"><parent link="base_link"/><child link="flange"/>
<origin xyz="0 0 0.5"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint></robot>"""


class ToyReader(CadReader):
    """Reads 'x,y,z x,y,z' lines: one straight weld per line (mm)."""

    class Options(Options):
        scale: float = 1.0

    @classmethod
    def sniff(cls, head: bytes) -> bool:
        return head.startswith(b"TOY")

    def run(self, inputs, ctx=None):
        path = inputs.path
        welds = []
        lines = Path(path).read_text().splitlines()
        if not lines or lines[0].strip() != "TOY":
            raise CadFileError("expected 'TOY' on the first line", path=path, line=1, column=1)
        for n, line in enumerate(lines[1:], start=2):
            if not line.strip():
                continue
            try:
                a, b = (tuple(float(v) * self.options.scale for v in p.split(",")) for p in line.split())
            except ValueError:
                raise CadFileError(f"expected 'x,y,z x,y,z', got {line!r}", path=path, line=n, column=1) from None
            welds.append(Weld(id=f"W{len(welds) + 1}", joint="J1", position="H", torch=(0, 0, -1),
                              segments=[Segment(start=a, end=b)], source_line=n))
        return Block(name=Path(path).stem, joints=[Joint(id="J1", part_a="A", part_b="B", thickness_a_mm=12,
                                                         thickness_b_mm=10, welds=welds)])


class ToyClassifier(GeometryClassifier):
    """Every weld is a horizontal line; teaching points straight from the segments."""

    def run(self, inputs, ctx):
        block = inputs.block
        seams = []
        for w in block.welds():
            s, e = w.segments[0].start, w.segments[-1].end
            tp = lambda role, p: TeachingPoint(role=role, position=p, rpy_deg=(180.0, 0.0, 0.0))  # noqa: E731
            seams.append(Seam(id=w.id, joint=w.joint, position=w.position,
                              geometry_class=GeometryClass.HORIZONTAL_LINE, torch_case=4, length_mm=w.length_mm,
                              thickness_mm=10, torch=(0, 0, -1), points=[tp("start", s), tp("end", e)],
                              approach=tp("approach", (s[0], s[1], s[2] + 100)),
                              retreat=tp("retreat", (e[0], e[1], e[2] + 100))))
        return SeamSet(block=block.name, classifier="toy", seams=seams)


class ToyWriter(ProgramWriter):
    """Writes one text file per program listing its steps."""

    class Options(Options):
        suffix: str = ".toy"

    def run(self, inputs, ctx):
        from olp_core.naming import safe_filename

        programs = inputs.plan.programs
        written = []
        for p in programs:
            path = ctx.output_path("programs", safe_filename(p.name) + self.options.suffix)
            path.write_text("".join(f"{s.kind} {s.point or ''}\n" for s in p.steps))
            written.append(WrittenProgram(robot=p.robot, name=p.name, files=[ctx.relative(path)]))
        return ProgramSet(writer="toy", neutral=programs, written=written)


def toy_model() -> RobotModel:
    """A one-joint arm: J1 about z, the flange 500 mm above the base (±170°, 90°/s)."""
    return RobotModel(name="toy-arm", urdf=TOY_URDF, joint_names=["j1"], lower_deg=[-170], upper_deg=[170],
                      max_speed_deg_s=[90], max_accel_deg_s2=[360], home_deg=[0])


class ToyPlugin:
    """Registers the toy reader, classifier, writer (all named ``toy``) and the ``toy-arm`` model."""

    @hookimpl
    def olp_register_cad_readers(self, register):
        register("toy", ToyReader)

    @hookimpl
    def olp_register_geometry_classifiers(self, register):
        register("toy", ToyClassifier)

    @hookimpl
    def olp_register_program_writers(self, register):
        register("toy", ToyWriter)

    @hookimpl
    def olp_register_robot_models(self, register):
        register("toy-arm", toy_model)


TOY_JOB = """\
name: toyjob
seed: 3
cell:
  robots:
    - name: R1
      model: toy-arm
stages:
  - stage: read
    use: toy
    input: block.toy
  - stage: classify
    use: toy
  - stage: sequence
    use: as-read
  - stage: plan
    use: standard
    options:
      verify: false   # the one-joint toy arm reaches no seam: the core's tests need programs, not verified ones
  - stage: write
    use: toy
    options:
      suffix: .txt
"""

TOY_CAD = "TOY\n0,0,0 1000,0,0\n0,500,0 1000,500,0\n"


def toy_plugins(*extra: tuple[str, object]) -> Plugins:
    """Plugins with only the core's built-ins, the toy plugin and ``extra`` ``(name, plugin)``
    pairs (no entry points: nothing installed is loaded)."""
    return load_plugins(entry_points=False, extra=[("toy", ToyPlugin()), *extra])


class FaultyClassifier(ToyClassifier):
    """The toy classifier that fails on purpose (option ``fault``): ``raise`` raises a
    RuntimeError, ``exit`` ends its process at once (``os._exit(13)``, as a crashing native
    library does), ``sleep`` sleeps 10 minutes (a job to interrupt), ``none`` classifies as
    :class:`ToyClassifier`."""

    class Options(Options):
        fault: Literal["none", "raise", "exit", "sleep"] = "raise"

    def run(self, inputs, ctx):
        if self.options.fault == "raise":
            raise RuntimeError("toy-fault: failing on purpose")
        if self.options.fault == "exit":
            import os

            os._exit(13)
        if self.options.fault == "sleep":
            import time

            time.sleep(600)
        return super().run(inputs, ctx)


class FaultyPlugin:
    """Registers the classifier ``toy-fault`` (:class:`FaultyClassifier`)."""

    @hookimpl
    def olp_register_geometry_classifiers(self, register):
        register("toy-fault", FaultyClassifier)


def faulty_toy_plugins() -> Plugins:
    """:func:`toy_plugins` and the plugin ``toy-fault`` (a module-level function, so worker
    processes of ``olp batch`` can load the same plugins by name)."""
    return toy_plugins(("toy-fault", FaultyPlugin()))


def write_toy_job(folder: Path, job: str = TOY_JOB, cad: str = TOY_CAD) -> Path:
    """Write the toy job (``job.yaml``) and its CAD file (``block.toy``) into ``folder``;
    return the job's path. The job reads, classifies, sequences (as read), plans and writes."""
    folder = Path(folder)
    (folder / "block.toy").write_text(cad)
    path = folder / "job.yaml"
    path.write_text(job)
    return path


def write_inputs(programs: list, seams: SeamSet | None = None, block: str | None = None):
    """:class:`~olp_core.stages.WriteInputs` for neutral programs written by a test: a
    :class:`~olp_core.domain.Plan` holding them (no seam choices) and ``seams`` (default:
    an empty seam set)."""
    from olp_core.domain import Plan, RobotPlan
    from olp_core.stages import WriteInputs

    name = block or (programs[0].block if programs else "block")
    plan = Plan(planner="test", block=name, robots=[RobotPlan(robot=p.robot, program=p) for p in programs])
    return WriteInputs(plan=plan, seams=seams or SeamSet(block=name, classifier="test", seams=[]))


def link_inputs(programs: ProgramSet, block: Block | None = None):
    """:class:`~olp_core.stages.LinkInputs` for a program set written by a test and
    ``block`` (default: an empty block)."""
    from olp_core.stages import LinkInputs

    return LinkInputs(programs=programs, block=block or Block(name="block"))
