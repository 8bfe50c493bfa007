"""The ``usd`` scene exporter: link poses equal Pinocchio's FK at each time code, the file
validates, seams and teaching points carry their ids, time-code settings, GLB and PNG."""

from __future__ import annotations

from types import SimpleNamespace
import json
import struct

import numpy as np
import pinocchio as pin
import pytest
import trimesh
from pxr import Usd, UsdGeom, UsdValidation
from scipy.spatial.transform import Rotation

from olp_core import hookimpl
from olp_core.context import StageContext
from olp_core.domain.block import Block, BlockGeometry, Mesh
from olp_core.domain.cell import Cell, Placement, RobotMount
from olp_core.domain.seam import GeometryClass, Seam, SeamSet, TeachingPoint
from olp_core.domain.sequence import RobotSequence, SeamVisit, Sequence
from olp_core.errors import UserInputError
from olp_core.motion.trajectory import Trajectory
from olp_core.plugins import load_plugins
from olp_core.robots import RobotModel
from olp_core.scene.build import sample_indices, static_pose
from olp_core.scene.usd import UsdSceneExporter
from olp_core.stages import SceneInputs, CheckReport, LinkReport, RobotRun

LIM = 'effort="1" velocity="1"'


def arm_urdf(rail: bool) -> str:
    """A 6R test arm (m), optionally behind a prismatic rail along X (a gantry axis)."""

    def joint(name, parent, child, xyz, axis, kind="revolute", lo=-3.1, hi=3.1, rpy="0 0 0"):
        return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
                f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/><limit lower="{lo}" upper="{hi}" {LIM}/>'
                "</joint>")

    def link(name, geom, xyz="0 0 0", rpy="0 0 0", rgba="0.9 0.7 0.1 1"):
        g = f'<origin xyz="{xyz}" rpy="{rpy}"/><geometry>{geom}</geometry>'
        return (f'<link name="{name}"><visual>{g}<material name="m_{name}"><color rgba="{rgba}"/></material>'
                f'</visual><collision>{g}</collision></link>')

    parts = ['<robot name="arm6">']
    first = "base_link"
    if rail:
        parts += [link("rail", '<box size="4 0.2 0.1"/>', "2 0 -0.05"),
                  joint("rail_x", "rail", "base_link", "0 0 0", "1 0 0", "prismatic", 0, 4)]
    parts += [
        link(first, '<box size="0.3 0.3 0.2"/>', "0 0 0.1"),
        link("link1", '<cylinder radius="0.1" length="0.2"/>', "0 0 0.1"),
        link("link2", '<box size="0.1 0.1 0.5"/>', "0 0 0.25"),
        link("link3", '<box size="0.4 0.08 0.08"/>', "0.2 0 0"),
        link("link4", '<cylinder radius="0.04" length="0.1"/>', "0.05 0 0", "0 1.5707963267948966 0"),
        link("link5", '<sphere radius="0.04"/>'),
        link("link6", '<cylinder radius="0.03" length="0.02"/>', "0.01 0 0", "0 1.5707963267948966 0"),
        '<link name="flange"/>',
        joint("j1", "base_link", "link1", "0 0 0.2", "0 0 1"),
        joint("j2", "link1", "link2", "0 0 0.2", "0 1 0"),
        joint("j3", "link2", "link3", "0 0 0.5", "0 1 0"),
        joint("j4", "link3", "link4", "0.4 0 0", "1 0 0"),
        joint("j5", "link4", "link5", "0.1 0 0", "0 1 0", rpy="0.1 0 0.2"),
        joint("j6", "link5", "link6", "0.08 0 0", "1 0 0"),
        '<joint name="j6_flange" type="fixed"><parent link="link6"/><child link="flange"/>'
        '<origin xyz="0.02 0 0" rpy="0 1.5707963267948966 0"/></joint>',
        "</robot>",
    ]
    return "".join(parts)


def model(rail: bool) -> RobotModel:
    names = (["rail_x"] if rail else []) + [f"j{i}" for i in range(1, 7)]
    n = len(names)
    return RobotModel(name="arm6_rail" if rail else "arm6", urdf=arm_urdf(rail), joint_names=names,
                      lower_deg=[-177.0] * n, upper_deg=[177.0] * n, max_speed_deg_s=[100.0] * n,
                      max_accel_deg_s2=[500.0] * n, home_deg=[0.0] * (n - 6) + [0, 10, 20, 0, 30, 0],
                      base_link="rail" if rail else "base_link", tcp=(0.0, 0.0, 150.0, 0.0, 0.0, 0.0))


class _Models:
    @hookimpl
    def olp_register_robot_models(self, register):
        register("arm6", lambda: model(False))
        register("arm6_rail", lambda: model(True))


def plate(name, extents_mm, center_mm) -> Mesh:
    b = trimesh.creation.box(extents=extents_mm)
    b.apply_translation(center_mm)
    return Mesh(name=name, vertices=[tuple(v) for v in b.vertices.tolist()], faces=[tuple(f) for f in b.faces.tolist()])


def tp(role, xyz, rpy=(180.0, 0.0, 0.0)):
    return TeachingPoint(role=role, position=xyz, rpy_deg=rpy)


def seam(sid, a, b, cls=GeometryClass.HORIZONTAL_LINE):
    up = tuple(v + 100.0 * (i == 2) for i, v in enumerate(a))
    return Seam(id=sid, joint="J1", position="H", geometry_class=cls, torch_case=1, length_mm=float(
        np.linalg.norm(np.subtract(b, a))), thickness_mm=10.0, torch=(0.0, 0.0, -1.0),
        points=[tp("start", a), tp("end", b)], approach=tp("approach", up), retreat=tp("retreat", up))


def traj_json(robot, model_name, names, rows, **kw) -> str:
    return Trajectory(robot=robot, model=model_name, joint_names=names, positions=rows, **kw).model_dump_json()


N = 40


def rows_r1():
    t = np.linspace(0.0, 1.0, N)
    return [[30 * np.sin(3 * x), 10 + 20 * x, 20 - 40 * x, 90 * x, 30 + 40 * x, -180 * x] for x in t]


def rows_r2(scale=1.0):
    t = np.linspace(0.0, 1.0, N // 2)
    return [[1500.0 + 800.0 * x * scale, -45 * x, 5, 10, 0, 60 * x, 0] for x in t]


@pytest.fixture()
def ctx(tmp_path):
    plugins = load_plugins(entry_points=False, extra=[("f2-models", _Models())])
    cell = Cell(robots=[RobotMount(name="R1", model="arm6", base=(500.0, -2000.0, 0.0, 90.0)),
                        RobotMount(name="R-2", model="arm6_rail", base=(0.0, 2000.0, 0.0, 0.0))],
                placement=Placement(x_mm=1000.0, y_mm=-500.0, z_mm=0.0, rz_deg=15.0))
    c = StageContext(cell=cell, out_dir=tmp_path, plugins=plugins, job_name="t")
    c.state = SimpleNamespace(block=None, seams=None, sequence=None, check=None, link=None)  # the scene's inputs
    c.state.block = Block(name="B1", geometry=BlockGeometry(meshes=[plate("P1", (3000, 2000, 12), (1500, 1000, -6)),
                                                                  plate("L-1", (3000, 12, 300), (1500, 1000, 150))]))
    c.state.seams = SeamSet(block="B1", classifier="t", seams=[
        seam("W1-a", (1200.0, 490.0, 0.0), (3800.0, 490.0, 0.0)),
        seam("W2", (1200.0, 510.0, 0.0), (3800.0, 510.0, 0.0), GeometryClass.VERTICAL_LINE)])
    c.state.sequence = Sequence(sequencer="t", robots=[
        RobotSequence(robot="R1", visits=[SeamVisit(seam="W2", reversed=True), SeamVisit(seam="W1-a")])])
    (tmp_path / "check").mkdir()
    (tmp_path / "link").mkdir()
    (tmp_path / "check" / "R1.trajectory.json").write_text(
        traj_json("R1", "arm6", [f"j{i}" for i in range(1, 7)], rows_r1(), arc_on=[k > 10 for k in range(N)],
                  line=[1 + k // 10 for k in range(N)]))
    names2 = ["rail_x"] + [f"j{i}" for i in range(1, 7)]
    (tmp_path / "check" / "R-2.trajectory.json").write_text(traj_json("R-2", "arm6_rail", names2, rows_r2(0.0)))
    (tmp_path / "link" / "R-2.trace.json").write_text(traj_json("R-2", "arm6_rail", names2, rows_r2()))
    c.state.check = CheckReport(checker="t", robots=[], files=["check/R1.trajectory.json", "check/R-2.trajectory.json"])
    c.state.link = LinkReport(link="t", robots=[RobotRun(robot="R-2", program="P", trace_file="link/R-2.trace.json")])
    return c


def _inputs(ctx) -> SceneInputs:
    st = ctx.state
    return SceneInputs(block=st.block, seams=st.seams, sequence=st.sequence, check=st.check, link=st.link)


def _export(ctx, **opts):
    report = UsdSceneExporter(UsdSceneExporter.Options(usd_name="scene.usda", **opts)).run(_inputs(ctx), ctx)
    return report, Usd.Stage.Open(str(ctx.out_dir / "scene" / "scene.usda"))


def _expected_world(mount_base, m: RobotModel, names, row):
    """{W} from each link by Pinocchio directly: base (mm, deg) · oMf(q)."""
    pm = pin.buildModelFromXML(m.urdf)
    data = pm.createData()
    q = pin.neutral(pm)
    for nm, v in zip(names, row):
        j = pm.getJointId(nm)
        q[pm.idx_qs[j]] = v / 1000.0 if nm == "rail_x" else np.deg2rad(v)
    pin.framesForwardKinematics(pm, data, q)
    x, y, z, rz = mount_base
    base = np.eye(4)
    base[:3, :3] = Rotation.from_euler("z", rz, degrees=True).as_matrix()
    base[:3, 3] = np.array([x, y, z]) / 1000.0
    return {f.name: base @ data.oMf[i].homogeneous for i, f in enumerate(pm.frames) if f.type == pin.FrameType.BODY}


def test_link_world_poses_equal_pinocchio_fk_at_every_time_code(ctx):
    report, stage = _export(ctx)
    assert report.extra["robots"] == {"R1": {"samples": N, "source": "check"},
                                      "R-2": {"samples": N // 2, "source": "link"}}
    cases = [("R1", (500.0, -2000.0, 0.0, 90.0), model(False), [f"j{i}" for i in range(1, 7)], rows_r1()),
             ("R_2", (0.0, 2000.0, 0.0, 0.0), model(True), ["rail_x"] + [f"j{i}" for i in range(1, 7)], rows_r2())]
    checked = 0
    for prefix, base, m, names, rows in cases:
        prims = {p.GetAttribute("olp:link").Get(): p for p in stage.Traverse()
                 if p.GetPath().pathString.startswith(f"/World/Cell/{prefix}/") and p.HasAttribute("olp:link")}
        assert len(prims) == (9 if prefix == "R_2" else 8)
        for k in (0, 7, len(rows) - 1):
            expected = _expected_world(base, m, names, rows[k])
            for link, prim in prims.items():
                got = np.array(UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(Usd.TimeCode(k))).T
                assert np.abs(got[:3, 3] - expected[link][:3, 3]).max() < 1e-6, (prefix, link, k)
                assert np.abs(got[:3, :3] - expected[link][:3, :3]).max() < 1e-9, (prefix, link, k)
                checked += 1
    assert checked == 3 * 8 + 3 * 9
    # beyond the end of R-2's program (time code 19) its links hold the last sample
    expected = _expected_world((0.0, 2000.0, 0.0, 0.0), model(True), cases[1][3], rows_r2()[-1])
    prim = stage.GetPrimAtPath("/World/Cell/R_2/R_2_rail/R_2_base_link/R_2_link1/R_2_link2/R_2_link3")
    got = np.array(UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(Usd.TimeCode(N - 1))).T
    assert np.abs(got[:3, 3] - expected["link3"][:3, 3]).max() < 1e-6


def test_revolute_links_have_static_translate_and_sampled_orient_prismatic_the_reverse(ctx):
    _, stage = _export(ctx)
    link2 = stage.GetPrimAtPath("/World/Cell/R1/R1_base_link/R1_link1/R1_link2")
    ops = {op.GetOpName(): op for op in UsdGeom.Xformable(link2).GetOrderedXformOps()}
    assert list(ops) == ["xformOp:translate", "xformOp:orient"]
    assert ops["xformOp:translate"].GetNumTimeSamples() == 0
    assert ops["xformOp:orient"].GetNumTimeSamples() == N
    assert ops["xformOp:orient"].GetPrecision() == UsdGeom.XformOp.PrecisionDouble
    jp = link2.GetAttribute("olp:jointPosition")
    assert link2.GetAttribute("olp:jointName").Get() == "j2"
    assert jp.GetTimeSamples() == [float(k) for k in range(N)]
    assert jp.Get(Usd.TimeCode(5)) == pytest.approx(rows_r1()[5][1])
    base = stage.GetPrimAtPath("/World/Cell/R_2/R_2_rail/R_2_base_link")
    ops = {op.GetOpName(): op for op in UsdGeom.Xformable(base).GetOrderedXformOps()}
    assert ops["xformOp:translate"].GetNumTimeSamples() == N // 2
    assert ops["xformOp:orient"].GetNumTimeSamples() == 0
    assert base.GetAttribute("olp:jointUnit").Get() == "mm"
    assert ops["xformOp:translate"].Get(Usd.TimeCode(3))[0] == pytest.approx(rows_r2()[3][0] / 1000.0)
    r1 = stage.GetPrimAtPath("/World/Cell/R1")
    assert r1.GetAttribute("olp:arcOn").Get(Usd.TimeCode(10)) is False
    assert r1.GetAttribute("olp:arcOn").Get(Usd.TimeCode(11)) is True
    assert r1.GetAttribute("olp:line").Get(Usd.TimeCode(25)) == 3
    assert r1.GetAttribute("olp:trajectorySource").Get() == "check"
    # names are unique across robots (three.js binds animation by prim name)
    names = [p.GetName() for p in stage.Traverse() if p.GetPath().pathString.startswith("/World/Cell/")]
    assert len(names) == len(set(names))


def test_stage_metadata_and_validation(ctx):
    _, stage = _export(ctx)
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z
    assert UsdGeom.GetStageMetersPerUnit(stage) == 1.0
    assert stage.GetTimeCodesPerSecond() == 62.5 and stage.GetFramesPerSecond() == 62.5
    assert stage.GetStartTimeCode() == 0.0 and stage.GetEndTimeCode() == N - 1
    assert stage.GetDefaultPrim().GetPath().pathString == "/World"
    assert stage.GetRootLayer().customLayerData["olp:samplePeriod_s"] == pytest.approx(0.016)
    assert "" not in {p.GetTypeName() for p in stage.Traverse()}  # no typeless prims
    vctx = UsdValidation.ValidationContext(UsdValidation.ValidationRegistry().GetOrLoadAllValidators())
    errors = vctx.Validate(stage)
    assert [e.GetMessage() for e in errors] == []


def test_validator_catches_a_broken_stage():
    # the check above can fail: a stage without metadata and default prim is reported
    stage = Usd.Stage.CreateInMemory()
    UsdGeom.Xform.Define(stage, "/World")
    vctx = UsdValidation.ValidationContext(UsdValidation.ValidationRegistry().GetOrLoadAllValidators())
    assert len(vctx.Validate(stage)) >= 2


def test_seams_and_teaching_points(ctx):
    _, stage = _export(ctx)
    seams = {p.GetAttribute("olp:seamId").Get(): p for p in stage.GetPrimAtPath("/World/Seams").GetChildren()}
    assert set(seams) == {"W1-a", "W2"}
    w1 = seams["W1-a"]
    assert w1.GetName() == "W1_a" and w1.GetDisplayName() == "W1-a"
    curve = UsdGeom.BasisCurves(w1)
    assert curve.GetTypeAttr().Get() == UsdGeom.Tokens.linear
    assert list(curve.GetCurveVertexCountsAttr().Get()) == [2]
    m = np.array(curve.ComputeLocalToWorldTransform(Usd.TimeCode.Default())).T
    pts = np.array(curve.GetPointsAttr().Get(), float) @ m[:3, :3].T + m[:3, 3]
    assert np.abs(pts - np.array([[1.2, 0.49, 0.0], [3.8, 0.49, 0.0]])).max() < 1e-6
    assert w1.GetAttribute("olp:geometryClass").Get() == "horizontal_line"
    assert seams["W2"].GetAttribute("olp:geometryClass").Get() == "vertical_line"
    assert (w1.GetAttribute("olp:robot").Get(), w1.GetAttribute("olp:order").Get()) == ("R1", 2)
    assert seams["W2"].GetAttribute("olp:reversed").Get() is True
    tps = [p for p in stage.Traverse() if p.HasAttribute("olp:role")]
    assert len(tps) == 8
    start = stage.GetPrimAtPath("/World/TeachPoints/W1_a/start_01")
    m = np.array(UsdGeom.Xformable(start).ComputeLocalToWorldTransform(Usd.TimeCode.Default())).T
    assert np.abs(m[:3, 3] - [1.2, 0.49, 0.0]).max() < 1e-9
    # rpy (180, 0, 0): the teaching point's z axis points down
    assert np.abs(m[:3, 2] - [0.0, 0.0, -1.0]).max() < 1e-9
    # plates: local points in {O}, the Block xform is the placement (15 deg about Z)
    p1 = UsdGeom.Mesh(stage.GetPrimAtPath("/World/Block/P1"))
    mb = np.array(p1.ComputeLocalToWorldTransform(Usd.TimeCode.Default())).T
    corner = np.array([3.0, 2.0, 0.0, 1.0])
    c, s = np.cos(np.radians(15)), np.sin(np.radians(15))
    assert np.abs((mb @ corner)[:3] - [1.0 + 3 * c - 2 * s, -0.5 + 3 * s + 2 * c, 0.0]).max() < 1e-9
    assert stage.GetPrimAtPath("/World/Block/L_1").GetDisplayName() == "L-1"


def test_png_and_glb(ctx):
    report, _ = _export(ctx)
    assert report.files == ["scene/scene.usda", "scene/scene.glb", "scene/preview.png"]
    png = (ctx.out_dir / "scene" / "preview.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", png[16:24])
    assert (width, height) == (1600, 800)
    assert len(png) > 20_000  # an image with content, not a blank canvas
    glb = trimesh.load(ctx.out_dir / "scene" / "scene.glb", force="scene")
    names = set(glb.geometry)
    assert {"plate_P1", "plate_L-1", "seam_W1_a", "seam_W2"} <= names
    assert any(n.startswith("R1_link3") for n in names) and any(n.startswith("R-2_rail") for n in names)
    # Y-up: the plate P1 (z in -12..0 mm in {W}) spans glTF y -0.012..0
    b = glb.geometry["plate_P1"].bounds
    assert b[0][1] == pytest.approx(-0.012, abs=1e-6) and b[1][1] == pytest.approx(0.0, abs=1e-6)


def test_output_is_byte_identical_for_the_same_input(ctx, tmp_path):
    UsdSceneExporter(UsdSceneExporter.Options()).run(_inputs(ctx), ctx)
    first = {p.name: p.read_bytes() for p in (ctx.out_dir / "scene").iterdir()}
    UsdSceneExporter(UsdSceneExporter.Options()).run(_inputs(ctx), ctx)
    second = {p.name: p.read_bytes() for p in (ctx.out_dir / "scene").iterdir()}
    assert set(first) == {"scene.usdc", "scene.glb", "preview.png"} and first == second


def test_max_samples_decimates_and_keeps_true_time_codes(ctx):
    assert sample_indices(10, None) == list(range(10))
    assert sample_indices(10, 4) == [0, 3, 6, 9]
    assert sample_indices(11, 4) == [0, 3, 6, 9, 10]
    _, stage = _export(ctx, max_samples=8, glb=False, png=False)
    link2 = stage.GetPrimAtPath("/World/Cell/R1/R1_base_link/R1_link1/R1_link2")
    op = UsdGeom.Xformable(link2).GetOrderedXformOps()[1]
    assert op.GetTimeSamples() == [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 39.0]
    assert stage.GetEndTimeCode() == N - 1


def test_no_trajectory_shows_home_and_bad_trace_is_a_user_error(ctx):
    ctx.state.check = None
    ctx.state.link = None
    report, stage = _export(ctx, glb=False, png=False)
    assert report.extra["robots"]["R1"] == {"samples": 0, "source": "home"}
    link2 = stage.GetPrimAtPath("/World/Cell/R1/R1_base_link/R1_link1/R1_link2")
    expected = _expected_world((500.0, -2000.0, 0.0, 90.0), model(False), [f"j{i}" for i in range(1, 7)],
                               [0, 10, 20, 0, 30, 0])
    got = np.array(UsdGeom.Xformable(link2).ComputeLocalToWorldTransform(Usd.TimeCode(0))).T
    assert np.abs(got - expected["link2"]).max() < 1e-9
    (ctx.out_dir / "link" / "R-2.trace.json").write_text('{"robot": "R-2",\n  "positions": [1, }')
    ctx.state.link = LinkReport(link="t", robots=[RobotRun(robot="R-2", program="P", trace_file="link/R-2.trace.json")])
    with pytest.raises(UserInputError) as err:
        _export(ctx)
    assert str(err.value).startswith(f"{ctx.out_dir / 'link' / 'R-2.trace.json'}:2:")


def test_registered_as_scene_exporter_usd(ctx):
    entry = ctx.plugins.registry.get("scene_exporter", "usd")
    assert entry.impl is UsdSceneExporter and entry.plugin == "olp-core"
    with pytest.raises(ValueError):
        UsdSceneExporter.Options(usd_name="../x.usda")
    assert json.loads(UsdSceneExporter.Options().model_dump_json())["usd_name"] == "scene.usdc"


def test_reads_the_checker_npz_trajectory(ctx):
    from olp_core.motion.io import SampledTrajectory, write_trajectory

    traj = Trajectory.model_validate_json((ctx.out_dir / "check" / "R1.trajectory.json").read_text())
    (ctx.out_dir / "check" / "R1.trajectory.json").unlink()
    path = write_trajectory(SampledTrajectory.from_model(traj), ctx.out_dir / "check" / "R1", fmt="npz")
    ctx.state.check = CheckReport(checker="t", robots=[], files=[ctx.relative(path)])
    report, stage = _export(ctx, glb=False, png=False)
    assert report.extra["robots"]["R1"] == {"samples": N, "source": "check"}
    prim = stage.GetPrimAtPath("/World/Cell/R1/R1_base_link/R1_link1/R1_link2/R1_link3")
    expected = _expected_world((500.0, -2000.0, 0.0, 90.0), model(False), [f"j{i}" for i in range(1, 7)],
                               rows_r1()[13])
    got = np.array(UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(Usd.TimeCode(13))).T
    assert np.abs(got[:3, 3] - expected["link3"][:3, 3]).max() < 1e-6


def test_static_pose_is_the_first_weld_then_the_first_sample():
    qs = np.arange(12.0).reshape(4, 3)
    assert static_pose((qs, [0, 1, 2, 3], None, [], {"arcOn": [False, False, True, True]}, 4)).tolist() == [6, 7, 8]
    assert static_pose((qs, [0, 1, 2, 3], None, [], {"arcOn": [False] * 4}, 4)).tolist() == [0, 1, 2]
    assert static_pose((qs[:1], [0.0], None, [], {"trajectorySource": "home"}, 0)).tolist() == [0, 1, 2]
