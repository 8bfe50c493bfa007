"""Authoring the OLP scene with usd-core (``pxr``).

Layout (all lengths metres, Z up, ``metersPerUnit`` 1, default prim ``/World``)::

    /World                       Xform, kind assembly
      /Block                     Xform: static translate + orient = {O} in {W}
        /<plate>                 Mesh, points in {O} (m)
      /Seams                     Scope
        /<seam>                  BasisCurves, type linear; olp:seamId, olp:geometryClass, ...
      /TeachPoints               Scope
        /<seam>                  Scope
          /<role>_<nn>           Xform: translate + orient of the teaching point
            /Axes                BasisCurves: x red, y green, z blue
      /Cell                      Scope
        /<robot>                 Xform: static pose of the URDF root in {W}
          /<robot>_<root link>   Xform per URDF link, nested along the kinematic tree:
            /<robot>_<link>      xformOp:translate (double3) + xformOp:orient (quatd)
              /<robot>_<link>_<geom>   Mesh (visual solid, in the link frame)
              /<robot>_tcp       Xform: the TCP frame (on the flange link)

Each link's ops hold its pose relative to its parent link, computed with Pinocchio
(``framesForwardKinematics``): an op is written once (static) when it is the same at
every sample and as time samples otherwise, so a revolute joint gives a static translate
and a time-sampled orient, a prismatic (gantry) axis a time-sampled translate. Orients
are double-precision quaternions, so link world poses match Pinocchio to ~1e-9 m.
Moving links also carry the raw joint value as ``olp:jointPosition`` (deg or mm,
time-sampled) with ``olp:jointName``. Time code = sample index of the 16 ms sampling
(``timeCodesPerSecond`` = ``framesPerSecond`` = 62.5); a trajectory sampled at another
``dt_s`` is placed at ``k · dt_s / 0.016``.
"""

from __future__ import annotations

import re
from typing import Sequence

import numpy as np
from pxr import Gf, Kind, Sdf, Usd, UsdGeom, UsdPhysics, Vt
from scipy.spatial.transform import Rotation

from olp_core.collision.robot_instance import RobotInstance
from olp_core.motion.trajectory import SAMPLE_S
from olp_core.scene.meshes import SEAM_RGB, Part

TIME_CODES_PER_SECOND = 1.0 / SAMPLE_S
"""62.5: one time code per 16 ms sample."""

_BAD = re.compile(r"[^A-Za-z0-9_]")


class Names:
    """Unique, valid USD prim names (ASCII identifiers) made from arbitrary text."""

    def __init__(self) -> None:
        self.used: set[str] = set()

    def __call__(self, text: str, default: str = "prim") -> str:
        s = _BAD.sub("_", text.encode("ascii", "replace").decode("ascii")) or default
        if s[0].isdigit():
            s = "_" + s
        name, n = s, 2
        while name in self.used:
            name, n = f"{s}_{n}", n + 1
        self.used.add(name)
        return name


def new_stage(end_time_code: float, layer_data: dict, doc: str) -> Usd.Stage:
    """An in-memory stage with the scene metadata and an empty ``/World``."""
    stage = Usd.Stage.CreateInMemory()
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    UsdPhysics.SetStageKilogramsPerUnit(stage, 1.0)
    stage.SetTimeCodesPerSecond(TIME_CODES_PER_SECOND)
    stage.SetFramesPerSecond(TIME_CODES_PER_SECOND)
    stage.SetStartTimeCode(0.0)
    stage.SetEndTimeCode(float(end_time_code))
    layer = stage.GetRootLayer()
    layer.customLayerData = layer_data
    layer.documentation = doc
    world = UsdGeom.Xform.Define(stage, "/World")
    Usd.ModelAPI(world.GetPrim()).SetKind(Kind.Tokens.assembly)
    stage.SetDefaultPrim(world.GetPrim())
    return stage


def _quat(rot: np.ndarray) -> Gf.Quatd:
    x, y, z, w = Rotation.from_matrix(rot).as_quat()
    return Gf.Quatd(float(w), Gf.Vec3d(float(x), float(y), float(z)))


def _set_static_pose(xf: UsdGeom.Xformable, matrix: np.ndarray) -> None:
    xf.AddTranslateOp(UsdGeom.XformOp.PrecisionDouble).Set(Gf.Vec3d(*map(float, matrix[:3, 3])))
    xf.AddOrientOp(UsdGeom.XformOp.PrecisionDouble).Set(_quat(matrix[:3, :3]))


def _attr(prim: Usd.Prim, name: str, type_name, value, uniform: bool = True):
    a = prim.CreateAttribute(name, type_name, custom=True,
                             variability=Sdf.VariabilityUniform if uniform else Sdf.VariabilityVarying)
    if value is not None:
        a.Set(value)
    return a


def add_mesh(stage: Usd.Stage, path: str, vertices: np.ndarray, faces: np.ndarray,
             rgb: Sequence[float]) -> UsdGeom.Mesh:
    """A triangle ``Mesh`` prim: points (m, float), no subdivision, extent, displayColor."""
    mesh = UsdGeom.Mesh.Define(stage, path)
    pts = Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(vertices, np.float32))
    mesh.CreatePointsAttr(pts)
    mesh.CreateFaceVertexCountsAttr(Vt.IntArray.FromNumpy(np.full(len(faces), 3, np.int32)))
    mesh.CreateFaceVertexIndicesAttr(Vt.IntArray.FromNumpy(np.ascontiguousarray(faces, np.int32).ravel()))
    mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
    mesh.CreateExtentAttr(UsdGeom.PointBased.ComputeExtent(pts))
    mesh.CreateDisplayColorAttr(Vt.Vec3fArray([Gf.Vec3f(*map(float, rgb))]))
    return mesh


def add_block(stage: Usd.Stage, block, world_from_object: np.ndarray, names: Names) -> None:
    """``/World/Block``: the plates as meshes in {O}, placed by {O} → {W}."""
    xf = UsdGeom.Xform.Define(stage, "/World/Block")
    _set_static_pose(xf, world_from_object)
    prim = xf.GetPrim()
    if block is None:
        return
    _attr(prim, "olp:block", Sdf.ValueTypeNames.String, block.name)
    for m in block.geometry.meshes:
        if not m.faces:
            continue
        mesh = add_mesh(stage, f"/World/Block/{names(m.name, 'plate')}", np.asarray(m.vertices, float) / 1000.0,
                        np.asarray(m.faces, int), (0.62, 0.66, 0.72))
        mesh.GetPrim().SetDisplayName(m.name)
        _attr(mesh.GetPrim(), "olp:plate", Sdf.ValueTypeNames.String, m.name)


def add_seams(stage: Usd.Stage, seams, visits: dict[str, tuple[str, int, bool]], width_mm: float,
              polyline, names: Names) -> dict[str, str]:
    """``/World/Seams``: one linear BasisCurves per seam, points relative to a double
    translate at the seam's first point. ``visits`` maps seam id → (robot, order, reversed).
    Returns seam id → prim name."""
    UsdGeom.Scope.Define(stage, "/World/Seams")
    out: dict[str, str] = {}
    for seam in (seams.seams if seams is not None else []):
        name = names(seam.id, "seam")
        out[seam.id] = name
        pts = polyline(seam)
        curve = UsdGeom.BasisCurves.Define(stage, f"/World/Seams/{name}")
        curve.CreateTypeAttr(UsdGeom.Tokens.linear)
        curve.CreateCurveVertexCountsAttr(Vt.IntArray([len(pts)]))
        local = Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(pts - pts[0], np.float32))
        curve.CreatePointsAttr(local)
        curve.CreateWidthsAttr(Vt.FloatArray([width_mm / 1000.0]))
        curve.SetWidthsInterpolation(UsdGeom.Tokens.constant)
        curve.CreateDisplayColorAttr(Vt.Vec3fArray([Gf.Vec3f(*SEAM_RGB.get(seam.geometry_class.value, (1, 0, 0)))]))
        curve.AddTranslateOp(UsdGeom.XformOp.PrecisionDouble).Set(Gf.Vec3d(*map(float, pts[0])))
        curve.CreateExtentAttr(UsdGeom.Boundable.ComputeExtentFromPlugins(curve, Usd.TimeCode.Default()))
        prim = curve.GetPrim()
        prim.SetDisplayName(seam.id)
        _attr(prim, "olp:seamId", Sdf.ValueTypeNames.String, seam.id)
        _attr(prim, "olp:joint", Sdf.ValueTypeNames.String, seam.joint)
        _attr(prim, "olp:position", Sdf.ValueTypeNames.String, seam.position)
        _attr(prim, "olp:geometryClass", Sdf.ValueTypeNames.String, seam.geometry_class.value)
        _attr(prim, "olp:lengthMm", Sdf.ValueTypeNames.Double, float(seam.length_mm))
        if seam.torch_case is not None:
            _attr(prim, "olp:torchCase", Sdf.ValueTypeNames.Int, int(seam.torch_case))
        if seam.id in visits:
            robot, order, rev = visits[seam.id]
            _attr(prim, "olp:robot", Sdf.ValueTypeNames.String, robot)
            _attr(prim, "olp:order", Sdf.ValueTypeNames.Int, order)
            _attr(prim, "olp:reversed", Sdf.ValueTypeNames.Bool, rev)
    return out


def _axes(stage: Usd.Stage, path: str, length_m: float) -> None:
    ax = UsdGeom.BasisCurves.Define(stage, path)
    ax.CreateTypeAttr(UsdGeom.Tokens.linear)
    ax.CreateCurveVertexCountsAttr(Vt.IntArray([2, 2, 2]))
    l = float(length_m)
    ax.CreatePointsAttr(Vt.Vec3fArray([Gf.Vec3f(0, 0, 0), Gf.Vec3f(l, 0, 0), Gf.Vec3f(0, 0, 0), Gf.Vec3f(0, l, 0),
                                       Gf.Vec3f(0, 0, 0), Gf.Vec3f(0, 0, l)]))
    ax.CreateWidthsAttr(Vt.FloatArray([l / 15.0]))
    ax.SetWidthsInterpolation(UsdGeom.Tokens.constant)
    color = ax.CreateDisplayColorAttr(Vt.Vec3fArray([Gf.Vec3f(1, 0, 0), Gf.Vec3f(0, 1, 0), Gf.Vec3f(0, 0, 1)]))
    UsdGeom.Primvar(color).SetInterpolation(UsdGeom.Tokens.uniform)
    ax.CreateExtentAttr(UsdGeom.Boundable.ComputeExtentFromPlugins(ax, Usd.TimeCode.Default()))


def add_teach_points(stage: Usd.Stage, seams, seam_prims: dict[str, str], axis_mm: float) -> int:
    """``/World/TeachPoints/<seam>/<role>_<nn>``: an Xform per teaching point (approach,
    weld points, retreat) with a small axis triad. Returns the number written."""
    UsdGeom.Scope.Define(stage, "/World/TeachPoints")
    count = 0
    for seam in (seams.seams if seams is not None else []):
        base = f"/World/TeachPoints/{seam_prims[seam.id]}"
        UsdGeom.Scope.Define(stage, base)
        for n, tp in enumerate([seam.approach, *seam.points, seam.retreat]):
            xf = UsdGeom.Xform.Define(stage, f"{base}/{tp.role}_{n:02d}")
            m = np.eye(4)
            m[:3, :3] = Rotation.from_euler("xyz", tp.rpy_deg, degrees=True).as_matrix()
            m[:3, 3] = np.asarray(tp.position, float) / 1000.0
            _set_static_pose(xf, m)
            prim = xf.GetPrim()
            _attr(prim, "olp:seamId", Sdf.ValueTypeNames.String, seam.id)
            _attr(prim, "olp:role", Sdf.ValueTypeNames.String, tp.role)
            _attr(prim, "olp:positionMm", Sdf.ValueTypeNames.Double3, Gf.Vec3d(*map(float, tp.position)))
            _attr(prim, "olp:rpyDeg", Sdf.ValueTypeNames.Double3, Gf.Vec3d(*map(float, tp.rpy_deg)))
            _axes(stage, f"{base}/{tp.role}_{n:02d}/Axes", axis_mm / 1000.0)
            count += 1
    return count


def _continuous(quats: np.ndarray) -> np.ndarray:
    """Flip quaternion signs (shape (n, 4)) so consecutive samples lie in one hemisphere."""
    q = quats.copy()
    for k in range(1, len(q)):
        if np.dot(q[k], q[k - 1]) < 0.0:
            q[k] = -q[k]
    return q


def add_robot(stage: Usd.Stage, inst: RobotInstance, parent: str, names: Names, qs: np.ndarray,
              time_codes: Sequence[float], joint_values: np.ndarray | None, joint_names: Sequence[str],
              parts: dict[int, list[Part]], extra: dict) -> dict[str, str]:
    """One robot as nested link Xforms under ``parent``.

    Parameters
    ----------
    qs : ndarray, shape (n, nq)
        Pinocchio configurations (rad / m) at ``time_codes`` (n ≥ 1).
    time_codes : sequence of float, length n
        USD time codes of the samples.
    joint_values : ndarray, shape (n, len(joint_names)), optional
        Raw joint values (deg / mm) for ``olp:jointPosition``.
    parts : dict
        Link index → visual meshes in the link frame (:func:`olp_core.scene.meshes.link_parts`).
    extra : dict
        ``olp:`` attributes for the robot prim (``arcOn``/``line`` arrays are time-sampled).

    Returns
    -------
    dict of str to str
        URDF link name → prim path.
    """
    import pinocchio as pin

    root_name = names(inst.name, "robot")
    root_path = f"{parent}/{root_name}"
    root = UsdGeom.Xform.Define(stage, root_path)
    _set_static_pose(root, inst.world_from_root)
    rprim = root.GetPrim()
    _attr(rprim, "olp:robot", Sdf.ValueTypeNames.String, inst.name)
    _attr(rprim, "olp:model", Sdf.ValueTypeNames.String, inst.model.name)
    for key, value in extra.items():
        if key in ("arcOn", "line"):
            a = _attr(rprim, f"olp:{key}", Sdf.ValueTypeNames.Bool if key == "arcOn" else Sdf.ValueTypeNames.Int,
                      None, uniform=False)
            for t, v in zip(time_codes, value):
                a.Set(bool(v) if key == "arcOn" else int(v), Usd.TimeCode(t))
        else:
            _attr(rprim, f"olp:{key}", Sdf.ValueTypeNames.String, str(value))
    # local pose of each link relative to its parent link at every sample
    n, L = len(qs), len(inst.links)
    local = np.empty((n, L, 4, 4))
    data = inst.pin_data
    for k in range(n):
        pin.framesForwardKinematics(inst.pin_model, data, qs[k])
        world = [data.oMf[ln.frame_id].homogeneous for ln in inst.links]
        for i, ln in enumerate(inst.links):
            local[k, i] = world[i] if ln.parent is None else np.linalg.solve(world[ln.parent], world[i])
    paths: dict[str, str] = {}
    column = {nm: j for j, nm in enumerate(joint_names)}
    for i, ln in enumerate(inst.links):
        ppath = root_path if ln.parent is None else paths[inst.links[ln.parent].name]
        path = f"{ppath}/{names(f'{inst.name}_{ln.name}', 'link')}"
        paths[ln.name] = path
        xf = UsdGeom.Xform.Define(stage, path)
        prim = xf.GetPrim()
        prim.SetDisplayName(f"{inst.name} {ln.name}")
        _attr(prim, "olp:link", Sdf.ValueTypeNames.String, ln.name)
        t_op = xf.AddTranslateOp(UsdGeom.XformOp.PrecisionDouble)
        o_op = xf.AddOrientOp(UsdGeom.XformOp.PrecisionDouble)
        trans = local[:, i, :3, 3]
        quats = _continuous(Rotation.from_matrix(local[:, i, :3, :3]).as_quat())  # x, y, z, w
        if np.abs(trans - trans[0]).max() < 1e-12:
            t_op.Set(Gf.Vec3d(*map(float, trans[0])))
        else:
            for t, v in zip(time_codes, trans):
                t_op.Set(Gf.Vec3d(*map(float, v)), Usd.TimeCode(t))
        if np.abs(quats - quats[0]).max() < 1e-12:
            x, y, z, w = quats[0]
            o_op.Set(Gf.Quatd(float(w), Gf.Vec3d(float(x), float(y), float(z))))
        else:
            for t, (x, y, z, w) in zip(time_codes, quats):
                o_op.Set(Gf.Quatd(float(w), Gf.Vec3d(float(x), float(y), float(z))), Usd.TimeCode(t))
        if ln.joint_name is not None:
            _attr(prim, "olp:jointName", Sdf.ValueTypeNames.String, ln.joint_name)
            _attr(prim, "olp:jointUnit", Sdf.ValueTypeNames.String, "mm" if ln.joint_kind == "prismatic" else "deg")
            if joint_values is not None and ln.joint_name in column:
                a = _attr(prim, "olp:jointPosition", Sdf.ValueTypeNames.Double, None, uniform=False)
                for t, v in zip(time_codes, joint_values[:, column[ln.joint_name]]):
                    a.Set(float(v), Usd.TimeCode(t))
        for p in parts.get(i, []):
            m = add_mesh(stage, f"{path}/{names(f'{inst.name}_{ln.name}_{p.name}', 'geom')}",
                         p.mesh.vertices, p.mesh.faces, p.rgb)
            m.GetPrim().SetDisplayName(p.name)
        if ln.frame_id == inst.flange_frame:
            tcp = UsdGeom.Xform.Define(stage, f"{path}/{names(f'{inst.name}_tcp', 'tcp')}")
            _set_static_pose(tcp, inst.tcp_in_flange)
            _axes(stage, f"{tcp.GetPath()}/{names(f'{inst.name}_tcp_axes', 'axes')}", 0.05)
    return paths
