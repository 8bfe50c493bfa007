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
    if len(q) > 1:
        flips = np.where(np.einsum("ij,ij->i", q[1:], q[:-1]) < 0.0, -1.0, 1.0)
        q[1:] *= np.cumprod(flips)[:, None]
    return q


def _rigid_inverse(m: np.ndarray) -> np.ndarray:
    """Inverses of rigid transforms ``m`` (..., 4, 4)."""
    out = np.zeros_like(m)
    rt = np.swapaxes(m[..., :3, :3], -1, -2)
    out[..., :3, :3] = rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", rt, m[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def local_link_poses(inst: RobotInstance, qs: np.ndarray) -> np.ndarray:
    """(n, L, 4, 4): each link's pose relative to its parent link (the root link: relative
    to the URDF root) at the Pinocchio configurations ``qs`` (n, nq), metres."""
    import pinocchio as pin

    n, L = len(qs), len(inst.links)
    world = np.empty((n, L, 4, 4))
    data, model = inst.pin_data, inst.pin_model
    fids = [ln.frame_id for ln in inst.links]
    for k in range(n):
        pin.framesForwardKinematics(model, data, qs[k])
        oMf = data.oMf
        world[k] = [oMf[f].homogeneous for f in fids]
    local = world.copy()
    for i, ln in enumerate(inst.links):
        if ln.parent is not None:
            local[:, i] = _rigid_inverse(world[:, ln.parent]) @ world[:, i]
    return local


def set_time_samples(layer: Sdf.Layer, path: Sdf.Path, time_codes: Sequence[float], values: Sequence) -> None:
    """Write ``values`` at ``time_codes`` as the time samples of the attribute at ``path``
    of ``layer`` (Sdf level: no Usd notices per sample; call inside ``Sdf.ChangeBlock``)."""
    set_sample = layer.SetTimeSample
    for t, v in zip(time_codes, values):
        set_sample(path, t, v)


def _joint_motion(inst: RobotInstance, i: int, qs: np.ndarray, local: np.ndarray, values: np.ndarray):
    """Link ``i``'s motion as a static pose times its joint: ``(S, u, kind)`` with
    ``local[k] = S · M(u, values[k])`` at the configurations ``qs`` (M a rotation by
    ``values[k]`` degrees about the unit axis ``u`` of the link frame, or a translation by
    ``values[k]`` mm along it), or None when the link's poses are not of that form (its
    frame is not at the joint). The form is the model's: checked at a few samples
    (:func:`_probe_samples`), it holds at all."""
    from olp_core.collision.robot_instance import _set_joint

    iq, nq, kind = inst._q_index[inst.links[i].joint_name]
    q1 = qs[0].copy()
    _set_joint(q1, iq, nq, kind, float(values[0]) + 1.0)
    rel = _rigid_inverse(local[0]) @ local_link_poses(inst, q1[None, :])[0, i]
    if kind == "prismatic":
        u = rel[:3, 3] / 0.001
    else:
        u = Rotation.from_matrix(rel[:3, :3]).as_rotvec() / np.radians(1.0)
    if abs(np.linalg.norm(u) - 1.0) > 1e-6:
        return None
    u = u / np.linalg.norm(u)
    motion = _joint_transforms(u, kind, np.asarray(values, float))
    static = local[0] @ _rigid_inverse(motion[0])
    if np.abs(static @ motion - local).max() > 1e-9:
        return None
    return static, u, kind


def _probe_samples(values: np.ndarray) -> np.ndarray:
    """A few sample indices that span the motion: the first and last, where each joint is
    at its smallest and largest, and eight evenly spaced."""
    n = len(values)
    picks = [0, n - 1, *np.linspace(0, n - 1, 8).astype(int)]
    v = np.asarray(values, float).reshape(n, -1)
    picks += [*np.argmin(v, axis=0), *np.argmax(v, axis=0)]
    return np.unique(np.asarray(picks, np.int64))


def _joint_transforms(u: np.ndarray, kind: str, values: np.ndarray) -> np.ndarray:
    """(n, 4, 4): the joint's motion at ``values`` (deg about / mm along the unit axis ``u``)."""
    m = np.tile(np.eye(4), (len(values), 1, 1))
    if kind == "prismatic":
        m[:, :3, 3] = values[:, None] * u[None, :] / 1000.0
    else:
        m[:, :3, :3] = Rotation.from_rotvec(np.radians(values)[:, None] * u[None, :]).as_matrix()
    return m


def _joint_op(xf: UsdGeom.Xformable, u: np.ndarray, kind: str, codes: list[float], values: np.ndarray) -> tuple:
    """Add the time-sampled op of a joint after the link's static translate and orient: a
    revolute joint about a principal axis ±X/±Y/±Z is ``xformOp:rotateX|Y|Z:joint`` (deg), about
    another axis a static ``xformOp:orient:jointAxis`` (Z onto the axis), ``rotateZ:joint`` and
    the inverse orient; a prismatic joint ``xformOp:translate:joint`` (m). Returns the
    (attribute, time codes, values) to write."""
    if kind == "prismatic":
        op = xf.AddTranslateOp(UsdGeom.XformOp.PrecisionDouble, "joint")
        return op.GetAttr(), codes, [Gf.Vec3d(*v) for v in (values[:, None] * u[None, :] / 1000.0).tolist()]
    c = int(np.argmax(np.abs(u)))
    if abs(abs(u[c]) - 1.0) < 1e-12:
        add = (xf.AddRotateXOp, xf.AddRotateYOp, xf.AddRotateZOp)[c]
        op = add(UsdGeom.XformOp.PrecisionDouble, "joint")
        return op.GetAttr(), codes, (np.sign(u[c]) * values).tolist()
    align, _ = Rotation.align_vectors([u], [[0.0, 0.0, 1.0]])
    x, y, z, w = align.as_quat()
    xf.AddOrientOp(UsdGeom.XformOp.PrecisionDouble, "jointAxis").Set(Gf.Quatd(w, x, y, z))
    op = xf.AddRotateZOp(UsdGeom.XformOp.PrecisionDouble, "joint")
    xf.AddOrientOp(UsdGeom.XformOp.PrecisionDouble, "jointAxisInverse").Set(Gf.Quatd(w, x, y, z).GetInverse())
    return op.GetAttr(), codes, values.tolist()


def _sampled_pose(xf: UsdGeom.Xformable, local: np.ndarray, codes: list[float], animated: list) -> None:
    """A translate and an orient op holding ``local`` (n, 4, 4): static where it does not
    change, else time-sampled (appended to ``animated``)."""
    t_op = xf.AddTranslateOp(UsdGeom.XformOp.PrecisionDouble)
    o_op = xf.AddOrientOp(UsdGeom.XformOp.PrecisionDouble)
    trans = local[:, :3, 3]
    quats = _continuous(Rotation.from_matrix(local[:, :3, :3]).as_quat())  # x, y, z, w
    if np.abs(trans - trans[0]).max() < 1e-12:
        t_op.Set(Gf.Vec3d(*map(float, trans[0])))
    else:
        animated.append((t_op.GetAttr(), codes, [Gf.Vec3d(*v) for v in trans.tolist()]))
    if np.abs(quats - quats[0]).max() < 1e-12:
        x, y, z, w = quats[0]
        o_op.Set(Gf.Quatd(float(w), Gf.Vec3d(float(x), float(y), float(z))))
    else:
        animated.append((o_op.GetAttr(), codes, [Gf.Quatd(w, x, y, z) for x, y, z, w in quats.tolist()]))


def add_robot(stage: Usd.Stage, inst: RobotInstance, parent: str, names: Names, qs: np.ndarray,
              time_codes: Sequence[float], joint_values: np.ndarray | None, joint_names: Sequence[str],
              parts: dict[int, list[Part]], extra: dict, held: dict | None = None) -> dict[str, str]:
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
        ``olp:`` string attributes for the robot prim.
    held : dict, optional
        ``arcOn``/``line`` → (time codes, values): step attributes of the robot prim,
        written where their value changes (USD holds a bool or int between samples).

    Returns
    -------
    dict of str to str
        URDF link name → prim path.
    """
    root_name = names(inst.name, "robot")
    root_path = f"{parent}/{root_name}"
    root = UsdGeom.Xform.Define(stage, root_path)
    _set_static_pose(root, inst.world_from_root)
    rprim = root.GetPrim()
    layer = stage.GetRootLayer()
    _attr(rprim, "olp:robot", Sdf.ValueTypeNames.String, inst.name)
    _attr(rprim, "olp:model", Sdf.ValueTypeNames.String, inst.model.name)
    for key, value in extra.items():
        _attr(rprim, f"olp:{key}", Sdf.ValueTypeNames.String, str(value))
    animated: list[tuple] = []  # (attribute, time codes, values), written in one Sdf change block
    for key, (codes, values) in (held or {}).items():
        a = _attr(rprim, f"olp:{key}", Sdf.ValueTypeNames.Bool if key == "arcOn" else Sdf.ValueTypeNames.Int,
                  None, uniform=False)
        animated.append((a, [float(c) for c in codes], [bool(v) if key == "arcOn" else int(v) for v in values]))
    codes = [float(t) for t in time_codes]
    probe = _probe_samples(qs if joint_values is None else joint_values)
    local = local_link_poses(inst, qs[probe])  # the poses at a few samples: the rest follows from the joints
    every: list[np.ndarray] = []  # every sample's local poses, computed only when a link needs them

    def all_local(i: int) -> np.ndarray:
        if not every:
            every.append(local_link_poses(inst, qs))
        return every[0][:, i]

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
        moving = joint_values is not None and ln.joint_name in column
        joint = (_joint_motion(inst, i, qs[probe], local[:, i], joint_values[probe, column[ln.joint_name]])
                 if moving else None)
        if joint is not None:
            static, axis, kind = joint
            _set_static_pose(xf, static)
            animated.append(_joint_op(xf, axis, kind, codes, np.asarray(joint_values[:, column[ln.joint_name]], float)))
        elif not moving and np.abs(local[:, i] - local[0, i]).max() < 1e-12:
            _set_static_pose(xf, local[0, i])
        else:
            _sampled_pose(xf, all_local(i), codes, animated)
        if ln.joint_name is not None:
            _attr(prim, "olp:jointName", Sdf.ValueTypeNames.String, ln.joint_name)
            _attr(prim, "olp:jointUnit", Sdf.ValueTypeNames.String, "mm" if ln.joint_kind == "prismatic" else "deg")
            if joint_values is not None and ln.joint_name in column:
                a = _attr(prim, "olp:jointPosition", Sdf.ValueTypeNames.Double, None, uniform=False)
                animated.append((a, codes, joint_values[:, column[ln.joint_name]].astype(float).tolist()))
        for p in parts.get(i, []):
            m = add_mesh(stage, f"{path}/{names(f'{inst.name}_{ln.name}_{p.name}', 'geom')}",
                         p.mesh.vertices, p.mesh.faces, p.rgb)
            m.GetPrim().SetDisplayName(p.name)
        if ln.frame_id == inst.flange_frame:
            tcp = UsdGeom.Xform.Define(stage, f"{path}/{names(f'{inst.name}_tcp', 'tcp')}")
            _set_static_pose(tcp, inst.tcp_in_flange)
            _axes(stage, f"{tcp.GetPath()}/{names(f'{inst.name}_tcp_axes', 'axes')}", 0.05)
    with Sdf.ChangeBlock():
        for attr, ts, values in animated:
            set_time_samples(layer, attr.GetPath(), ts, values)
    return paths
