"""The M-6iB on the four-axis gantry: the model, GP2 in .LS programs, the checks of group 2,
and the writer's gantry stations — with values computed by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from olp_core.context import StageContext
from olp_core.testing import write_inputs
from olp_core.domain import Cell, Gantry, NeutralProgram, ProgramPoint, RobotMount, Step, Zone
from olp_core.errors import UserInputError
from olp_core.kinematics.chain import Kinematics
from olp_core.kinematics.gantry_urdf import arm_under_gantry, renamed_link
from olp_core.geometry.rotations import inverse_pose, pose_from_xyzwpr
from olp_core.kinematics.solver import RobotSolver
from olp_core.plugins import load_plugins
from olp_dsme_controller.robot_models import dsme_gantry_robot
from olp_fanuc.checks import check_program, motion_groups
from olp_fanuc.gantry_positions import aligned_heading_deg
from olp_fanuc.ls_format import FanucConfig, GroupPosition, LsAttributes, LsLine, LsPosition, LsProgram
from olp_fanuc.ls_parser import parse_ls, program_from_ls_text, read_ls
from olp_fanuc.ls_writer import ls_text
from olp_fanuc.robot_models import M6IB, fanuc_m6ib, fanuc_m6ib_gantry
from olp_fanuc.writer import FanucLsWriter, controller_limits

T = "\t"


@pytest.fixture(scope="module")
def model():
    return fanuc_m6ib_gantry()


@pytest.fixture(scope="module")
def kin(model):
    return Kinematics(model)


# ----------------------------------------------------------------------------- the model
def test_joints_limits_speeds_are_the_gantrys_then_the_m6ibs(model):
    assert model.joint_names == ["gantry_x", "gantry_y", "gantry_z", "gantry_r"] + [f"joint_{i}" for i in range(1, 7)]
    assert model.lower_deg == [-100000, -20000, 0, -360, -170, -90, -170, -190, -140, -360]
    assert model.upper_deg == [100000, 20000, 10000, 360, 170, 160, 170, 190, 140, 360]
    assert model.max_speed_deg_s == [500, 500, 300, 45, 150, 160, 170, 400, 400, 520]
    # gantry axes reach top speed in 0.5 s, the arm's joints in 0.4 s
    assert model.max_accel_deg_s2 == pytest.approx([1000, 1000, 600, 90, 375, 400, 425, 1000, 1000, 1300])
    assert model.convention == "fanuc" and model.mount == "hanging" and model.dof == 10
    assert model.home_deg == [0, 0, 2500, 0, 0, 0, 0, 0, 90, 0]
    assert model.tcp == fanuc_m6ib().tcp
    assert motion_groups(model) == {1: [4, 5, 6, 7, 8, 9], 2: [0, 1, 2, 3]}
    assert motion_groups(fanuc_m6ib()) == {1: [0, 1, 2, 3, 4, 5]}


def test_flange_and_tcp_positions_computed_by_hand(kin):
    # zero: the arm's base frame hangs 450 mm below the mount point (z down); the floor
    # arm's flange at (865, 0, 700) in that frame is (865, 0, -1150) below the mount
    flange, _ = kin.fk([0.0] * 10)
    assert flange[:3, 3] == pytest.approx([865.0, 0.0, -1150.0], abs=1e-9)
    # the head turned by 90 deg: the arm's forward axis is world +Y
    flange, _ = kin.fk([1000.0, 200.0, 2500.0, 90.0, 0, 0, 0, 0, 0, 0])
    assert flange[:3, 3] == pytest.approx([1000.0, 200.0 + 865.0, 2500.0 - 1150.0], abs=1e-9)
    # home: J5 = +90 turns the flange down: wrist centre (765, 0, 700) + 100 mm down in the
    # arm's frame -> (1765, 200, 2500 - 450 - 800); the torch tip 420 mm lower and 65 mm forward
    flange, tcp = kin.fk([1000.0, 200.0, 2500.0, 0.0, 0, 0, 0, 0, 90, 0])
    assert flange[:3, 3] == pytest.approx([1765.0, 200.0, 1250.0], abs=1e-9)
    assert tcp[:3, 3] == pytest.approx([1830.0, 200.0, 830.0], abs=1e-9)
    s, c = math.sin(math.radians(22.0)), math.cos(math.radians(22.0))
    assert tcp[:3, 2] == pytest.approx([s, 0.0, -c], abs=1e-12)  # torch 22 deg off the vertical


def test_the_hanging_arm_is_the_floor_m6ib(kin):
    """Relative to its own base frame, the arm on the gantry moves exactly as the floor M-6iB."""
    floor = Kinematics(fanuc_m6ib())
    from olp_core.kinematics.ik import IkSolver

    ik = IkSolver(kin)
    rng = np.random.default_rng(6)
    for _ in range(20):
        g = rng.uniform([0, -2000, 1000, -180], [9000, 2000, 3500, 180])
        arm = rng.uniform(floor.lower, floor.upper)
        q = np.concatenate([g, arm])
        a = ik.arm_base_pose(q)
        assert np.allclose(inverse_pose(a) @ kin.fk(q)[1], floor.fk(arm)[1], atol=1e-9)
        assert kin.limit_violations(q) == []


def test_both_gantry_models_share_the_gantry_urdf(model):
    def gantry_part(urdf: str) -> list[str]:
        keep, out = False, []
        for line in urdf.splitlines():
            if any(f'name="{n}"' in line for n in ("base_link", "gantry_bridge", "gantry_carriage", "gantry_column",
                                                     "gantry_head", "gantry_x", "gantry_y", "gantry_z", "gantry_r")):
                keep = True
            if keep:
                out.append(line)
            if line.strip() in ("</link>", "</joint>"):
                keep = False
        return out

    ours, dsme = gantry_part(model.urdf), gantry_part(dsme_gantry_robot().urdf)
    assert len(ours) > 20 and ours == dsme


def test_arm_under_gantry_renames_the_arm_root_and_hangs_it():
    spec = arm_under_gantry("x", M6IB.spec("x"), drop_m=0.45)
    names = [lk.name for lk in spec.links]
    assert names[:7] == ["base_link", "gantry_bridge", "gantry_carriage", "gantry_column", "gantry_head", "arm_base",
                         "link_1"]
    mount = next(j for j in spec.joints if j.name == "arm_mount")
    assert (mount.parent, mount.child, mount.xyz, mount.rpy) == ("gantry_head", "arm_base", (0.0, 0.0, -0.45),
                                                                (math.pi, 0.0, 0.0))
    assert next(j for j in spec.joints if j.name == "joint_1").parent == "arm_base"
    assert renamed_link(M6IB.spec("y"), "base_link", "foot").links[0].name == "foot"
    with pytest.raises(ValueError, match="no link 'nope'"):
        arm_under_gantry("x", M6IB.spec("x"), arm_root="nope")


# ----------------------------------------------------------------------------- .LS with GP2
def two_group_program() -> LsProgram:
    gp2 = dict(group=2, uf=0, ut=1, joint_units=["mm", "mm", "mm", "deg"])
    return LsProgram(
        name="GANTRY_A",
        attr=LsAttributes(line_count=2, default_group="1,1,*,*,*", file_name="GANTRY_A"),
        lines=[LsLine(text="J P[1] 30% FINE"), LsLine(text="L P[2] 80mm/sec FINE")],
        positions=[
            LsPosition(number=1, groups=[GroupPosition(uf=0, ut=1, joints=[0.0, 0.0, 0.0, 0.0, 90.0, 0.0]),
                                         GroupPosition(joints=[0.0, 0.0, 2500.0, 0.0], **gp2)]),
            LsPosition(number=2, groups=[
                GroupPosition(uf=0, ut=1, config=FanucConfig(flip=True),
                              xyzwpr=(900.0, -500.0, 650.0, 45.0, 0.0, 90.0)),
                GroupPosition(joints=[1500.0, -900.0, 1100.0, 90.0], **gp2)]),
        ])


TWO_GROUP_POS = "\r\n".join([
    "/POS",
    "P[1]{",
    "   GP1:",
    f"{T}UF : 0, UT : 1,{T}",
    f"{T}J1=     0.000 deg,{T}J2=     0.000 deg,{T}J3=     0.000 deg,",
    f"{T}J4=     0.000 deg,{T}J5=    90.000 deg,{T}J6=     0.000 deg",
    "   GP2:",
    f"{T}UF : 0, UT : 1,{T}",
    f"{T}J1=     0.000  mm,{T}J2=     0.000  mm,{T}J3=  2500.000  mm,",
    f"{T}J4=     0.000 deg",
    "};",
    "P[2]{",
    "   GP1:",
    f"{T}UF : 0, UT : 1,{T}{T}CONFIG : 'F U T, 0, 0, 0',",
    f"{T}X =   900.000  mm,{T}Y =  -500.000  mm,{T}Z =   650.000  mm,",
    f"{T}W =    45.000 deg,{T}P =     0.000 deg,{T}R =    90.000 deg",
    "   GP2:",
    f"{T}UF : 0, UT : 1,{T}",
    f"{T}J1=  1500.000  mm,{T}J2=  -900.000  mm,{T}J3=  1100.000  mm,",
    f"{T}J4=    90.000 deg",
    "};",
    "/END",
]) + "\r\n"


def test_two_groups_written_as_the_controller_exports_them():
    text = ls_text(two_group_program())
    assert f"DEFAULT_GROUP{T}= 1,1,*,*,*;\r\n" in text
    assert text.endswith(TWO_GROUP_POS)
    again = program_from_ls_text(text)
    assert again == two_group_program()
    assert ls_text(again) == text  # write -> parse -> write is byte-identical
    assert again.position(2).groups[1].joints == [1500.0, -900.0, 1100.0, 90.0]
    assert again.position(2).groups[1].joint_units == ["mm", "mm", "mm", "deg"]


def test_hand_written_gp2_in_catia_style_parses():
    text = ls_text(two_group_program()).replace("\r\n", "\n")
    ours = (f"   GP2:\n{T}UF : 0, UT : 1,{T}\n{T}J1=  1500.000  mm,{T}J2=  -900.000  mm,{T}J3=  1100.000  mm,"
            f"\n{T}J4=    90.000 deg")
    assert ours in text
    text = text.replace(ours, "   GP2 :\n    UF : 0, UT : 1,\n    J1 = 1500 mm, J2 = -900.0 mm,\n"
                              "    J3 = 1100 mm, J4 = 90 deg")
    prog = program_from_ls_text(text)
    assert prog.position(2).groups[1].joints == [1500.0, -900.0, 1100.0, 90.0]
    assert ls_text(prog) == ls_text(two_group_program())


def _errors(text: str, robot, limits=None) -> set[tuple[str, int | None, int | None]]:
    return {(q.code, q.line, q.column) for q in check_program(parse_ls(text, "G.LS"), robot, limits=limits)
            if q.severity == "error"}


def test_controller_checks_cover_group_2(model):
    text = ls_text(two_group_program())
    assert check_program(parse_ls(text), model) == []
    lines = text.split("\r\n")
    gp2_line = lines.index(f"{T}J1=  1500.000  mm,{T}J2=  -900.000  mm,{T}J3=  1100.000  mm,") + 1
    cell = Cell(gantry=Gantry(span_x_mm=(0.0, 1400.0), span_y_mm=(-2500.0, 2500.0), span_z_mm=(1000.0, 3500.0)),
                robots=[RobotMount(name="R1", model=model.name, gantry=True, zone=Zone(x_min_mm=0.0, x_max_mm=1400.0))])
    limits = controller_limits(model, cell)
    assert limits[0][:4] == [0.0, -2500.0, 1000.0, -180.0] and limits[1][:4] == [1400.0, 2500.0, 3500.0, 180.0]
    assert limits[0][4:] == model.lower_deg[4:]
    # X = 1500 mm beyond the cell's 1400 mm: the error points at the number (column 7, after "\tJ1=  ")
    assert _errors(text, model, limits) == {("joint-limit", gp2_line, 7)}
    msg = [q.message for q in check_program(parse_ls(text), model, limits=limits) if q.code == "joint-limit"][0]
    assert msg == "P[2] GP2 J1 (gantry_x) = 1500.000 mm is outside the limits [0, 1400] of fanuc_m6ib_gantry"
    # a rotary axis written in mm, a linear one in deg
    bad = text.replace(f"{T}J4=    90.000 deg", f"{T}J4=    90.000  mm")
    bad = bad.replace("J2=  -900.000  mm", "J2=  -900.000 deg")
    assert {c for c, _, _ in _errors(bad, model)} == {"joint-unit"} and len(_errors(bad, model)) == 2
    # GP2 missing while DEFAULT_GROUP activates group 2
    no_gp2 = text.replace(f"   GP2:\r\n{T}UF : 0, UT : 1,{T}\r\n{T}J1=     0.000  mm,{T}J2=     0.000  mm,"
                          f"{T}J3=  2500.000  mm,\r\n{T}J4=     0.000 deg\r\n", "")
    assert _errors(no_gp2, model) == {("group-missing", lines.index("P[1]{") + 1, None)}
    # the gantry robot's program without group 2 in DEFAULT_GROUP
    one_group = text.replace("1,1,*,*,*", "1,*,*,*,*")
    codes = sorted(c for c, _, _ in _errors(one_group, model))
    assert codes == ["group", "group", "group"]  # the mask, and P[1], P[2] carry GP2 data it does not activate
    # three gantry values, and the floor arm's model for a two-group program
    short = text.replace(f",\r\n{T}J4=    90.000 deg", "")
    assert {c for c, _, _ in _errors(short, model)} == {"joint-count"}
    assert {c for c, _, _ in _errors(text, fanuc_m6ib())} == {"group"}


# ----------------------------------------------------------------------------- the writer
@pytest.fixture(scope="module")
def plugins():
    return load_plugins()


def gantry_cell() -> Cell:
    return Cell(gantry=Gantry(span_x_mm=(0.0, 5000.0), span_y_mm=(-2500.0, 2500.0), span_z_mm=(1000.0, 3500.0)),
                robots=[RobotMount(name="R1", model="fanuc_m6ib_gantry", gantry=True,
                                   zone=Zone(x_min_mm=0.0, x_max_mm=5000.0))])


TORCH = (-135.0, 0.0, 0.0)
"""roll, pitch, yaw (deg): tool z = (0, .7071, -.7071), a 45 deg torch into a web on the +Y side."""


def fillet_program() -> NeutralProgram:
    """A 1000 mm fillet along X at z = 0 against a web facing -Y, with touch sensing."""
    pts = [ProgramPoint(name="V1", position=(1000.0, -50.0, 200.0), rpy_deg=TORCH, role="via"),
           ProgramPoint(name="A1", position=(1000.0, -50.0, 50.0), rpy_deg=TORCH, role="approach", seam="S1"),
           ProgramPoint(name="T1", position=(1000.0, -20.0, 20.0), rpy_deg=TORCH, role="approach", seam="S1"),
           ProgramPoint(name="S1", position=(1000.0, 0.0, 0.0), rpy_deg=TORCH, role="start", seam="S1"),
           ProgramPoint(name="E1", position=(2000.0, 0.0, 0.0), rpy_deg=TORCH, role="end", seam="S1"),
           ProgramPoint(name="R1", position=(2000.0, -50.0, 50.0), rpy_deg=TORCH, role="retreat", seam="S1"),
           ProgramPoint(name="V2", position=(2000.0, -50.0, 200.0), rpy_deg=TORCH, role="via")]
    steps = [Step(kind="home", speed_pct=30), Step(kind="move_joint", point="V1", speed_pct=30),
             Step(kind="move_joint", point="A1", speed_pct=30, seam="S1"),
             Step(kind="move_linear", point="T1", speed_mm_s=80, seam="S1"),
             Step(kind="touch", direction=(0.0, 1.0, 0.0), distance_mm=40, speed_mm_s=10, seam="S1"),
             Step(kind="shift", offset_mm=(0.0, -5.0, 0.0), speed_mm_s=20, seam="S1"),
             Step(kind="touch", direction=(0.0, 0.0, -1.0), distance_mm=40, speed_mm_s=10, seam="S1"),
             Step(kind="move_linear", point="S1", speed_mm_s=80, seam="S1"),
             Step(kind="arc_on", seam="S1"), Step(kind="move_linear", point="E1", speed_mm_s=6, seam="S1"),
             Step(kind="arc_off", seam="S1"), Step(kind="move_linear", point="R1", speed_mm_s=80, seam="S1"),
             Step(kind="move_joint", point="V2", speed_pct=30), Step(kind="home", speed_pct=30)]
    return NeutralProgram(name="G1_R1", robot="R1", block="G1", points=pts, steps=steps)


@pytest.fixture(scope="module")
def written(plugins, tmp_path_factory):
    out = tmp_path_factory.mktemp("gantry_writer")
    ctx = StageContext(cell=gantry_cell(), out_dir=out, plugins=plugins)
    res = FanucLsWriter().run(write_inputs([fillet_program()]), ctx)
    path = out / res.written[0].files[0]
    return ctx, path, read_ls(path)


def _by_point(parsed) -> dict[str, LsPosition]:
    """Position of each point of :func:`fillet_program` (numbered in order of first use)."""
    order = ["HOME", "V1", "A1", "T1", "S1", "E1", "R1", "V2"]
    return {name: parsed.program.position(i + 1) for i, name in enumerate(order)}


def test_writer_holds_the_seams_station_computed_by_hand(written):
    _, path, parsed = written
    pos = _by_point(parsed)
    assert parsed.program.attr.default_group == "1,1,*,*,*"
    # heading 90 deg (the torch's azimuth, +Y, is also the web normal's); the mount 900 mm
    # behind the seam's middle (1500, 0, 0) and 1300 mm above it: (1500, -900, 1300)
    for name in ("A1", "T1", "S1", "E1", "R1"):
        gp1, gp2 = pos[name].groups
        assert (gp1.group, gp2.group) == (1, 2)
        assert gp2.joints == [1500.0, -900.0, 1300.0, 90.0] and gp2.joint_units == ["mm", "mm", "mm", "deg"]
    # group 1 in the arm's frame: origin (1500, -900, 1300 - 450), x = world +Y, y = world +X,
    # z = world -Z; the torch (0, .7071, -.7071) is (.7071, 0, .7071) there: W, P, R = 45, 0, 90
    assert pos["S1"].groups[0].xyzwpr == (900.0, -500.0, 850.0, 45.0, 0.0, 90.0)
    assert pos["E1"].groups[0].xyzwpr == (900.0, 500.0, 850.0, 45.0, 0.0, 90.0)
    assert pos["A1"].groups[0].xyzwpr == (850.0, -500.0, 800.0, 45.0, 0.0, 90.0)
    # the via above the approach: the gantry 150 mm higher, the arm's pose unchanged
    assert pos["V1"].groups[1].joints == [1500.0, -900.0, 1450.0, 90.0]
    assert pos["V1"].groups[0].xyzwpr == pos["A1"].groups[0].xyzwpr
    assert pos["V1"].groups[0].config == pos["A1"].groups[0].config
    assert pos["V2"].groups[1].joints == [1500.0, -900.0, 1450.0, 90.0]
    # home: joint form in both groups (the gantry's home clamped into the cell: z 2500 is inside)
    assert pos["HOME"].groups[0].joints == [0.0, 0.0, 0.0, 0.0, 90.0, 0.0]
    assert pos["HOME"].groups[1].joints == [0.0, 0.0, 2500.0, 0.0]


def test_writer_searches_along_the_arms_axes(written):
    ctx, _, parsed = written
    texts = [ln.text for ln in parsed.program.lines]
    # the web's normal +Y is the arm's +X; the plate's normal -Z the hanging arm's +Z
    assert "L P[4] 80mm/sec FINE Search[+X]" in texts and "L P[4] 10mm/sec FINE Search[+Z]" in texts
    assert not any("touch direction" in w for w in ctx.warnings)


def test_written_positions_compose_to_the_neutral_poses(written, model):
    """GP2 (gantry) then GP1 (arm pose in its frame) give the neutral point in {W}, and the
    configuration behind each CONFIG reaches it."""
    ctx, path, parsed = written
    solver = RobotSolver(model, ctx.cell.robots[0], ctx.cell)
    prog = fillet_program()
    for name, p in _by_point(parsed).items():
        if name == "HOME":
            continue
        gp1, gp2 = p.groups
        a = solver.ik.arm_base_pose(np.concatenate([gp2.joints, np.zeros(6)]))
        t = solver.world_base @ a @ pose_from_xyzwpr(gp1.xyzwpr)
        pt = prog.point(name)
        want = pose_from_xyzwpr([*pt.position, *pt.rpy_deg])
        assert np.allclose(t[:3, 3], want[:3, 3], atol=2e-3) and np.allclose(t[:3, :3], want[:3, :3], atol=2e-5)
    assert check_program(parsed, model, limits=controller_limits(model, ctx.cell)) == []
    assert ls_text(parsed.program) == path.read_bytes().decode("ascii")


def test_unreachable_gantry_point_is_reported(plugins, tmp_path):
    prog = fillet_program()
    far = prog.model_copy(deep=True)
    far.points[4] = far.points[4].model_copy(update={"position": (2000.0, 0.0, -2500.0)})  # 2.5 m below the plate
    ctx = StageContext(cell=gantry_cell(), out_dir=tmp_path, plugins=plugins)
    FanucLsWriter().run(write_inputs([far]), ctx)
    assert any("1 of 7 Cartesian positions are out of reach of R1 (fanuc_m6ib_gantry)" in w and "E1 end" in w
               for w in ctx.warnings)
    with pytest.raises(UserInputError, match=r"P\[6\] \(E1, end of seam S1\) is not reachable"):
        FanucLsWriter(FanucLsWriter.Options(unreachable="error")).run(
            write_inputs([far]), StageContext(cell=gantry_cell(), out_dir=tmp_path / "e", plugins=plugins))


def test_aligned_heading_turns_by_the_least_multiple_of_90():
    assert aligned_heading_deg(17.4, 0.0, (-180.0, 180.0)) == 0.0
    assert aligned_heading_deg(50.0, 0.0, (-180.0, 180.0)) == 90.0
    assert aligned_heading_deg(-100.0, 30.0, (-180.0, 180.0)) == -60.0
    assert aligned_heading_deg(170.0, 0.0, (-90.0, 90.0)) == 90.0
    assert aligned_heading_deg(10.0, 45.0, (100.0, 120.0)) is None


def test_check_command_takes_the_gantry_travel_from_a_job(tmp_path):
    import typer
    from typer.testing import CliRunner

    from olp_fanuc.commands import add_commands

    app = typer.Typer()
    add_commands(app)
    f = tmp_path / "GANTRY_A.LS"
    f.write_bytes(ls_text(two_group_program()).encode("ascii"))
    job = tmp_path / "cell.yaml"
    job.write_text("name: c\ncell:\n  gantry: {span_x_mm: [0.0, 1400.0], span_z_mm: [1000.0, 3500.0]}\n"
                   "  robots: [{name: R1, model: fanuc_m6ib_gantry, gantry: true, "
                   "zone: {x_min_mm: 0.0, x_max_mm: 1400.0}}]\n"
                   "stages: [{stage: read, use: tribon, input: block.wld}]\n")
    runner = CliRunner()
    ok = runner.invoke(app, ["fanuc", "check", str(f), "--model", "fanuc_m6ib_gantry"])
    assert ok.exit_code == 0 and "ok: GANTRY_A, 2 lines, 2 positions" in ok.output
    bad = runner.invoke(app, ["fanuc", "check", str(f), "--model", "fanuc_m6ib_gantry", "--job", str(job)])
    assert bad.exit_code == 2
    assert "GANTRY_A.LS:42:7: error: P[2] GP2 J1 (gantry_x) = 1500.000 mm is outside the limits [0, 1400]" in bad.output
