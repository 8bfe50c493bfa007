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


ALL = 10 * N  # max_samples that keeps every sample


def test_link_world_poses_equal_pinocchio_fk_at_every_time_code(ctx):
    report, stage = _export(ctx, max_samples=ALL)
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


def test_each_joint_is_one_time_sampled_op_after_a_static_translate_and_orient(ctx):
    _, stage = _export(ctx, max_samples=ALL)
    link2 = stage.GetPrimAtPath("/World/Cell/R1/R1_base_link/R1_link1/R1_link2")
    ops = {op.GetOpName(): op for op in UsdGeom.Xformable(link2).GetOrderedXformOps()}
    assert list(ops) == ["xformOp:translate", "xformOp:orient", "xformOp:rotateY:joint"]  # j2 turns about +Y
    assert [op.GetNumTimeSamples() for op in ops.values()] == [0, 0, N]
    assert ops["xformOp:rotateY:joint"].GetPrecision() == UsdGeom.XformOp.PrecisionDouble
    assert ops["xformOp:rotateY:joint"].Get(Usd.TimeCode(5)) == pytest.approx(rows_r1()[5][1], abs=1e-12)
    assert ops["xformOp:rotateY:joint"].Get(Usd.TimeCode(5.5)) == pytest.approx(
        (rows_r1()[5][1] + rows_r1()[6][1]) / 2, abs=1e-12)  # linear in the joint between samples
    jp = link2.GetAttribute("olp:jointPosition")
    assert link2.GetAttribute("olp:jointName").Get() == "j2"
    assert jp.GetTimeSamples() == [float(k) for k in range(N)]
    assert jp.Get(Usd.TimeCode(5)) == pytest.approx(rows_r1()[5][1])
    base = stage.GetPrimAtPath("/World/Cell/R_2/R_2_rail/R_2_base_link")
    ops = {op.GetOpName(): op for op in UsdGeom.Xformable(base).GetOrderedXformOps()}
    assert list(ops) == ["xformOp:translate", "xformOp:orient", "xformOp:translate:joint"]
    assert [op.GetNumTimeSamples() for op in ops.values()] == [0, 0, N // 2]
    assert base.GetAttribute("olp:jointUnit").Get() == "mm"
    assert ops["xformOp:translate:joint"].Get(Usd.TimeCode(3))[0] == pytest.approx(rows_r2()[3][0] / 1000.0)
    r1 = stage.GetPrimAtPath("/World/Cell/R1")
    assert r1.GetAttribute("olp:arcOn").Get(Usd.TimeCode(10)) is False
    assert r1.GetAttribute("olp:arcOn").Get(Usd.TimeCode(11)) is True
    assert r1.GetAttribute("olp:line").Get(Usd.TimeCode(25)) == 3
    # step signals are written where they change (USD holds them in between)
    assert r1.GetAttribute("olp:arcOn").GetTimeSamples() == [0.0, 11.0]
    assert r1.GetAttribute("olp:line").GetTimeSamples() == [0.0, 10.0, 20.0, 30.0]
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
    op = UsdGeom.Xformable(link2).GetOrderedXformOps()[2]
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


def test_a_trace_of_another_format_version_is_a_user_error(ctx):
    import zipfile

    from olp_core.motion.io import SampledTrajectory, write_trajectory

    traj = Trajectory.model_validate_json((ctx.out_dir / "link" / "R-2.trace.json").read_text())
    path = write_trajectory(SampledTrajectory.from_model(traj), ctx.out_dir / "link" / "R-2", "npz", suffix=".trace")
    with zipfile.ZipFile(path) as zf:
        members = {n: zf.read(n) for n in zf.namelist()}
    meta = json.loads(members["meta.json"])
    meta["version"] = 99
    members["meta.json"] = json.dumps(meta).encode()
    with zipfile.ZipFile(path, "w") as zf:
        for n, data in members.items():
            zf.writestr(n, data)
    ctx.state.link = LinkReport(link="t", robots=[RobotRun(robot="R-2", program="P", trace_file="link/R-2.trace.npz")])
    with pytest.raises(UserInputError) as err:
        _export(ctx, glb=False, png=False)
    assert str(err.value) == f"{path}: olp-trajectory format version 99; this olp reads version 2 " \
                             "(and the version-1 NPZ of earlier olp)"
    assert not (ctx.out_dir / "scene" / "scene.usda").exists()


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
    report, stage = _export(ctx, glb=False, png=False, max_samples=ALL)
    assert report.extra["robots"]["R1"] == {"samples": N, "source": "check"}
    prim = stage.GetPrimAtPath("/World/Cell/R1/R1_base_link/R1_link1/R1_link2/R1_link3")
    expected = _expected_world((500.0, -2000.0, 0.0, 90.0), model(False), [f"j{i}" for i in range(1, 7)],
                               rows_r1()[13])
    got = np.array(UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(Usd.TimeCode(13))).T
    assert np.abs(got[:3, 3] - expected["link3"][:3, 3]).max() < 1e-6


def test_static_pose_is_the_first_weld_then_the_first_sample():
    qs = np.arange(12.0).reshape(4, 3)
    assert static_pose(qs, [False, False, True, True]) == 2
    assert static_pose(qs, [False] * 4) == 0
    assert static_pose(qs, None) == 0
    assert static_pose(qs[:1], [True, False]) == 0  # arc_on of another length: ignored


def dense_rows(n_slow=1500, n_fast=1000, n_dwell=500) -> np.ndarray:
    """16 ms samples of R1: a slow weld (the wrist weaving slowly), a fast joint move (a
    smooth-step of 120° on J1 in 16 s, the other joints along), then standing still."""
    t = np.arange(n_slow) * 0.016
    slow = np.stack([10 + 0.5 * t, 20 + 2 * np.sin(0.3 * t), 30 - 0.2 * t, 5 * np.sin(0.5 * t),
                     40 + 3 * np.cos(0.4 * t), 0.3 * t], axis=1)
    s = np.linspace(0.0, 1.0, n_fast + 1)[1:]
    ease = (3 * s ** 2 - 2 * s ** 3)[:, None]
    fast = slow[-1] + ease * np.array([120.0, -25.0, 40.0, 60.0, -30.0, 90.0])
    return np.vstack([slow, fast, np.repeat(fast[-1:], n_dwell, axis=0)])


def _tcp_world(stage, robot: str, k: int) -> np.ndarray:
    prim = next(p for p in stage.Traverse() if p.GetName() == f"{robot}_tcp")
    return np.array(UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(Usd.TimeCode(k))).T


def test_decimated_animation_keeps_the_tcp_within_the_bound_at_every_sample(ctx):
    rows = dense_rows()
    n = len(rows)
    names = [f"j{i}" for i in range(1, 7)]
    (ctx.out_dir / "check" / "R1.trajectory.json").write_text(
        traj_json("R1", "arm6", names, rows.tolist(), arc_on=[k < 1500 for k in range(n)],
                  line=[1 if k < 1500 else 2 for k in range(n)]))
    report, stage = _export(ctx, glb=False, png=False)  # defaults: 0.5 mm, 0.1 deg
    r1 = report.extra["robots"]["R1"]
    link1 = stage.GetPrimAtPath("/World/Cell/R1/R1_base_link/R1_link1")
    codes = UsdGeom.Xformable(link1).GetOrderedXformOps()[2].GetTimeSamples()
    # true time codes (sample indices), the ends and the arc's end kept, far fewer than 3000
    assert codes[0] == 0.0 and codes[-1] == n - 1 and 1500.0 in codes and all(c == int(c) for c in codes)
    assert len(codes) == r1["samples"] and 20 < len(codes) < n // 10
    slow = sum(c < 1500 for c in codes) / 1500
    fast = sum(1500 <= c < 2500 for c in codes) / 1000
    dwell = sum(c > 2500 for c in codes)
    assert fast > 2 * slow and dwell <= 3  # denser where the motion is fast; hardly any while standing
    m = model(False)
    tcp = np.eye(4)
    tcp[2, 3] = 0.150
    pos_err, ang_err = [], []
    for k in range(n):
        expected = _expected_world((500.0, -2000.0, 0.0, 90.0), m, names, rows[k])["flange"] @ tcp
        got = _tcp_world(stage, "R1", k)
        pos_err.append(np.linalg.norm(got[:3, 3] - expected[:3, 3]) * 1000.0)
        rel = got[:3, :3].T @ expected[:3, :3]
        ang_err.append(np.degrees(np.arccos(np.clip((np.trace(rel) - 1) / 2, -1, 1))))
    assert max(pos_err) <= 0.5 and max(ang_err) <= 0.1
    assert max(pos_err) > 0.05  # the thinning used its allowance: not every sample kept
    # the reported bound is an upper bound of what the animation shows, and within the tolerance
    assert max(pos_err) <= r1["tcp_error_bound_mm"] + 1e-6 <= 0.5 + 1e-6
    assert max(ang_err) <= r1["tcp_error_bound_deg"] + 1e-6 <= 0.1 + 1e-6
    # a tighter tolerance keeps more samples
    report2, _ = _export(ctx, glb=False, png=False, tcp_tolerance_mm=0.05)
    assert report2.extra["robots"]["R1"]["samples"] > 2 * len(codes)
    assert report2.extra["robots"]["R1"]["tcp_error_bound_mm"] <= 0.05


def test_kept_samples_bound_holds_and_zero_tolerance_drops_only_exact_samples():
    from olp_core.scene.decimate import interpolation_error, kept_samples

    rows = dense_rows()
    w_pos, w_rot = np.full(6, np.radians(800.0)), np.ones(6)  # 800 mm levers
    kept = kept_samples(rows, w_pos, w_rot, 0.5, 0.1, must_keep=[700])
    e_mm, e_deg = interpolation_error(rows, kept, w_pos, w_rot)
    assert 700 in kept and e_mm.max() <= 0.5 and e_deg.max() <= 0.1 and e_mm.max() > 0.25
    assert np.all(e_mm[kept] == 0)
    # a linear ramp and a constant need only their ends, even at tolerance 0
    ramp = np.linspace(0, 80, 500)[:, None] * np.ones((1, 6))
    assert kept_samples(np.vstack([ramp, np.repeat(ramp[-1:], 300, axis=0)]), w_pos, w_rot, 0.0, 0.0).tolist() \
        == [0, 499, 799]
    # no kept interval turns a joint by more than 90 deg, whatever the tolerance
    wide = kept_samples(ramp * 4, w_pos, w_rot, 1e9, 1e9)  # 320 deg: split in halves down to 80 deg
    assert wide.tolist() == [0, 124, 249, 374, 499]
