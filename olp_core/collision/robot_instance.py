"""One robot of the cell loaded for collision checking and scene export.

A :class:`RobotInstance` holds a registered :class:`~olp_core.robots.RobotModel` loaded
into Pinocchio (model, collision and visual geometry), the pose of its URDF root in the
world frame {W}, and a torch added to its collision geometry.

Units: the public functions take joint values as the :class:`~olp_core.motion.trajectory.
Trajectory` does (degrees for revolute joints, mm for prismatic ones, URDF convention)
and lengths in mm; everything stored inside is SI (metres, radians) as Pinocchio and FCL
use it.

Torch model
-----------
When the model's TCP is not at the flange, three capsules along the TCP's z axis (the
torch's own axis at the tip) are added to the collision geometry, attached to the flange
frame, from the TCP backwards:

- ``torch_tip`` (radius ``tip_radius_mm``, default 1 mm) over the first ``tip_length_mm``
  (default 15 mm): the bare wire between the contact tip and the work — the only part
  allowed to touch the plates at the seam;
- ``torch_nozzle`` (radius ``nozzle_radius_mm``, Ø18 by default) over the next
  ``nozzle_length_mm`` (60 mm): the gas nozzle;
- ``torch_neck`` (radius ``torch_radius_mm``, 12 mm) from there back to the point of the
  TCP axis nearest the flange's z axis (a gooseneck's bend: where the straight body along
  the flange axis begins), or along the chord to the flange origin when the two axes pass
  farther than 5 mm from each other.

Each capsule, caps included, stays within its stretch. A torch link the URDF itself may
carry (the body) is checked like any other link.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Sequence

import numpy as np

from olp_core.errors import RobotModelError

if TYPE_CHECKING:
    from olp_core.domain.cell import Placement, RobotMount
    from olp_core.robots import RobotModel

TORCH_NECK = "torch_neck"
TORCH_NOZZLE = "torch_nozzle"
TORCH_TIP = "torch_tip"


@dataclass
class LinkNode:
    """One URDF link (a Pinocchio BODY frame) in the kinematic tree.

    ``parent`` indexes :attr:`RobotInstance.links` (``None`` for the root link);
    ``joint_name`` names the URDF joint that moves this link relative to its parent
    (``None`` for the root and for links attached by fixed joints) and ``joint_kind``
    is ``"revolute"``, ``"prismatic"`` or ``"fixed"``.
    """

    name: str
    frame_id: int
    parent: int | None
    joint_name: str | None
    joint_kind: str


@dataclass
class RobotInstance:
    """A robot of the cell ready for FK, collision and export.

    Attributes
    ----------
    name : str
        The robot's name in the cell (``R1``).
    model : RobotModel
        The registered model (URDF text and metadata).
    pin_model, pin_data : pinocchio.Model, pinocchio.Data
        The kinematic model and its workspace.
    collision_model, collision_data : pinocchio.GeometryModel, pinocchio.GeometryData
        URDF collision geometry plus the torch capsules.
    visual_model : pinocchio.GeometryModel
        URDF visual geometry (the collision geometry when the URDF has no visuals).
    world_from_root : ndarray, shape (4, 4)
        Homogeneous transform of the URDF root frame in {W}, metres.
    links : list of LinkNode
        BODY frames, parents before children.
    tcp_in_flange : ndarray, shape (4, 4)
        The model's TCP in the flange frame, metres.
    """

    name: str
    model: "RobotModel"
    pin_model: object
    pin_data: object
    collision_model: object
    collision_data: object
    visual_model: object
    world_from_root: np.ndarray
    links: list[LinkNode]
    tcp_in_flange: np.ndarray
    flange_frame: int
    home_q: np.ndarray | None = None
    """Pinocchio configuration of the model's home (radians, metres)."""
    _q_index: dict[str, tuple[int, int, str]] = field(default_factory=dict)

    @property
    def joint_names(self) -> list[str]:
        return list(self.model.joint_names)

    def q_from_values(self, values: Sequence[float], joint_names: Sequence[str] | None = None) -> np.ndarray:
        """Pinocchio configuration from joint values.

        Parameters
        ----------
        values : sequence of float, shape (n,)
            Joint values, degrees (revolute) or mm (prismatic), URDF convention.
        joint_names : sequence of str, optional
            Names of ``values``; the model's ``joint_names`` by default. Joints not
            named keep the model's home value.

        Returns
        -------
        ndarray, shape (nq,)
            Radians and metres (cos/sin pairs for continuous joints).
        """
        names = list(joint_names) if joint_names is not None else self.model.joint_names
        if len(names) != len(values):
            raise RobotModelError(
                f"robot {self.name}: {len(values)} joint values for {len(names)} joints")
        q = (self.home_q if self.home_q is not None else self._neutral()).copy()
        for name, v in zip(names, values):
            try:
                iq, nq, kind = self._q_index[name]
            except KeyError:
                raise RobotModelError(f"robot {self.name}: model {self.model.name} has no joint {name!r}") from None
            _set_joint(q, iq, nq, kind, float(v))
        return q

    def qs_from_values(self, values: np.ndarray, joint_names: Sequence[str] | None = None) -> np.ndarray:
        """:meth:`q_from_values` of every row of ``values`` (K, n): (K, nq), radians and metres."""
        names = list(joint_names) if joint_names is not None else self.model.joint_names
        values = np.asarray(values, float).reshape(-1, len(names))
        qs = np.tile(self.home_q if self.home_q is not None else self._neutral(), (len(values), 1))
        for c, name in enumerate(names):
            try:
                iq, nq, kind = self._q_index[name]
            except KeyError:
                raise RobotModelError(f"robot {self.name}: model {self.model.name} has no joint {name!r}") from None
            if kind == "prismatic":
                qs[:, iq] = values[:, c] / 1000.0
            elif nq == 2:
                a = np.deg2rad(values[:, c])
                qs[:, iq], qs[:, iq + 1] = np.cos(a), np.sin(a)
            else:
                qs[:, iq] = np.deg2rad(values[:, c])
        return qs

    def world_link_poses(self, q: np.ndarray) -> list[np.ndarray]:
        """World poses of :attr:`links` at configuration ``q``.

        Parameters
        ----------
        q : ndarray, shape (nq,)
            Pinocchio configuration (radians, metres).

        Returns
        -------
        list of ndarray, each shape (4, 4)
            {W} from link, metres, in the order of :attr:`links`.
        """
        import pinocchio as pin

        pin.framesForwardKinematics(self.pin_model, self.pin_data, q)
        return [self.world_from_root @ self.pin_data.oMf[ln.frame_id].homogeneous for ln in self.links]

    def update_collision_placements(self, q: np.ndarray) -> None:
        """Place the collision geometry at ``q`` (Pinocchio ``updateGeometryPlacements``)."""
        import pinocchio as pin

        pin.updateGeometryPlacements(self.pin_model, self.pin_data, self.collision_model, self.collision_data, q)

    def world_tcp(self, q: np.ndarray | None = None) -> np.ndarray:
        """{W} from TCP, metres, shape (4, 4); ``q`` None uses the last FK."""
        import pinocchio as pin

        if q is not None:
            pin.framesForwardKinematics(self.pin_model, self.pin_data, q)
        else:
            pin.updateFramePlacement(self.pin_model, self.pin_data, self.flange_frame)
        return self.world_from_root @ self.pin_data.oMf[self.flange_frame].homogeneous @ self.tcp_in_flange

    def _neutral(self) -> np.ndarray:
        import pinocchio as pin

        return pin.neutral(self.pin_model)


def _set_joint(q: np.ndarray, iq: int, nq: int, kind: str, value: float) -> None:
    if kind == "prismatic":
        q[iq] = value / 1000.0
    elif nq == 2:  # continuous joint: (cos, sin)
        a = np.deg2rad(value)
        q[iq], q[iq + 1] = np.cos(a), np.sin(a)
    else:
        q[iq] = np.deg2rad(value)


def transform_from_xyz_rz(x_mm: float, y_mm: float, z_mm: float, rz_deg: float) -> np.ndarray:
    """Homogeneous transform of a translation (mm) and a rotation about Z (degrees).

    Returns
    -------
    ndarray, shape (4, 4)
        ``Trans(x, y, z) · Rz(rz)`` with the translation in metres.
    """
    c, s = np.cos(np.deg2rad(rz_deg)), np.sin(np.deg2rad(rz_deg))
    t = np.eye(4)
    t[:3, :3] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
    t[:3, 3] = np.array([x_mm, y_mm, z_mm], float) / 1000.0
    return t


def world_from_object(placement: "Placement | None") -> np.ndarray:
    """{W} from the block's object frame {O}, metres, shape (4, 4) (seed 1 eq. 13).

    Uses :func:`olp_core.geometry.placement.matrix_from_placement` (mm) when it exists,
    else ``Trans(x, y, z) · Rz(rz)`` from the placement's fields.
    """
    if placement is None:
        return np.eye(4)
    try:
        from olp_core.geometry.placement import matrix_from_placement  # type: ignore[import-not-found]
    except ImportError:
        return transform_from_xyz_rz(placement.x_mm, placement.y_mm, placement.z_mm, placement.rz_deg)
    m = np.array(matrix_from_placement(placement), float)
    m[:3, 3] /= 1000.0
    return m


def world_from_mount(mount: "RobotMount | None") -> np.ndarray:
    """{W} from a robot's URDF root, metres, shape (4, 4).

    The root sits at the mount's ``base`` = (x_mm, y_mm, z_mm, rz_deg) for every robot,
    floor or gantry (a gantry model's URDF starts at the gantry's zero in {W}; the
    default base is the origin). A hanging mount is part of the URDF, not of this pose.
    """
    if mount is None:
        return np.eye(4)
    return transform_from_xyz_rz(*mount.base)


def home_urdf_deg(model: "RobotModel") -> list[float]:
    """The model's home (given in its controller convention) as URDF joint values, deg/mm.

    Uses :func:`olp_core.kinematics.conventions.urdf_from_controller_deg`; for a model
    with more than six joints the arm's J1 is taken to be joint ``dof - 6`` (gantry
    axes first).
    """
    if model.convention == "urdf":
        return list(model.home_deg)
    from olp_core.kinematics.conventions import urdf_from_controller_deg

    return [float(v) for v in urdf_from_controller_deg(model.home_deg, model.convention, max(0, model.dof - 6))]


def _tcp_matrix(tcp: Sequence[float]) -> np.ndarray:
    """Flange from TCP: (x, y, z) mm and (w, p, r) degrees, fixed-axis XYZ
    (``R = Rz(r) Ry(p) Rx(w)``), metres."""
    from scipy.spatial.transform import Rotation

    m = np.eye(4)
    m[:3, :3] = Rotation.from_euler("xyz", tcp[3:6], degrees=True).as_matrix()
    m[:3, 3] = np.asarray(tcp[:3], float) / 1000.0
    return m


def _link_tree(pin_model) -> list[LinkNode]:
    """The URDF link tree from Pinocchio's frames: each BODY frame's parent frame is the
    JOINT (moving) or FIXED_JOINT frame that attaches it; above that is the parent link."""
    import pinocchio as pin

    frames = pin_model.frames
    index: dict[int, int] = {}
    nodes: list[LinkNode] = []
    for fid, fr in enumerate(frames):
        if fr.type != pin.FrameType.BODY:
            continue
        attach = frames[fr.parentFrame]
        if attach.type == pin.FrameType.JOINT:
            joint_name, kind = attach.name, _joint_kind(pin_model, attach.parentJoint)
        else:
            joint_name, kind = None, "fixed"
        p = fr.parentFrame
        while p != 0 and frames[p].type != pin.FrameType.BODY:
            p = frames[p].parentFrame
        parent = index.get(p) if frames[p].type == pin.FrameType.BODY else None
        index[fid] = len(nodes)
        nodes.append(LinkNode(fr.name, fid, parent, joint_name, kind))
    return nodes


def _joint_kind(pin_model, joint_id: int) -> str:
    """``prismatic`` or ``revolute`` from Pinocchio's joint model name (JointModelPX,
    JointModelPrismaticUnaligned, ... vs JointModelRZ, JointModelRUBZ, ...)."""
    sn = pin_model.joints[joint_id].shortname()
    return "prismatic" if sn.startswith("JointModelP") and not sn.startswith("JointModelPlanar") else "revolute"


def robot_instance_from_model(name: str, model: "RobotModel", world_from_root: np.ndarray | None = None, *,
                              torch_radius_mm: float = 12.0, tip_radius_mm: float = 1.0,
                              tip_length_mm: float = 15.0, nozzle_radius_mm: float = 9.0,
                              nozzle_length_mm: float = 60.0) -> RobotInstance:
    """Load ``model`` into Pinocchio as robot ``name``.

    Parameters
    ----------
    name : str
        Robot name in the cell.
    model : RobotModel
        URDF (metres) and metadata.
    world_from_root : ndarray, shape (4, 4), optional
        Pose of the URDF root in {W}, metres; identity by default.
    torch_radius_mm, tip_radius_mm, tip_length_mm, nozzle_radius_mm, nozzle_length_mm : float
        Torch capsules (see the module docstring), mm.

    Raises
    ------
    RobotModelError
        The URDF does not parse, names no flange link, or uses a collision shape
        FCL cannot represent.
    """
    import coal
    import pinocchio as pin

    try:
        pm = pin.buildModelFromXML(model.urdf)
        cm = pin.buildGeomFromUrdfString(pm, model.urdf, pin.GeometryType.COLLISION)
        vm = pin.buildGeomFromUrdfString(pm, model.urdf, pin.GeometryType.VISUAL)
    except Exception as exc:  # noqa: BLE001 - pinocchio raises plain exceptions
        raise RobotModelError(f"robot model {model.name}: URDF does not load: {exc}") from exc
    if vm.ngeoms == 0:
        vm = cm.copy()
    if not pm.existFrame(model.flange_link):
        raise RobotModelError(f"robot model {model.name}: no link {model.flange_link!r} (flange_link)")
    flange = pm.getFrameId(model.flange_link)
    tcp = _tcp_matrix(model.tcp)
    fr = pm.frames[flange]
    for gname, p0, p1, r_mm in torch_capsules_m(tcp, tip_length_mm, tip_radius_mm, nozzle_length_mm,
                                               nozzle_radius_mm, torch_radius_mm):
        seg = p1 - p0
        length = float(np.linalg.norm(seg))
        r = r_mm / 1000.0
        placement = np.eye(4)
        placement[:3, :3] = _rotation_z_to(seg / length)
        placement[:3, 3] = 0.5 * (p0 + p1)
        se3 = fr.placement * pin.SE3(placement[:3, :3], placement[:3, 3])
        # the capsule, caps included, spans [p0, p1] (when its length is at least 2 r)
        go = pin.GeometryObject(gname, fr.parentJoint, flange, se3, coal.Capsule(r, max(0.0, length - 2.0 * r)))
        cm.addGeometryObject(go)
    inst = RobotInstance(
        name=name, model=model, pin_model=pm, pin_data=pm.createData(), collision_model=cm,
        collision_data=pin.GeometryData(cm), visual_model=vm,
        world_from_root=np.eye(4) if world_from_root is None else np.asarray(world_from_root, float),
        links=_link_tree(pm), tcp_in_flange=tcp, flange_frame=flange,
    )
    for jid in range(1, pm.njoints):
        inst._q_index[pm.names[jid]] = (pm.idx_qs[jid], pm.nqs[jid], _joint_kind(pm, jid))
    inst.home_q = inst.q_from_values(home_urdf_deg(model))
    return inst


def torch_capsules_m(tcp_in_flange: np.ndarray, tip_length_mm: float, tip_radius_mm: float,
                     nozzle_length_mm: float, nozzle_radius_mm: float, neck_radius_mm: float
                     ) -> list[tuple[str, np.ndarray, np.ndarray, float]]:
    """The torch capsules of the module docstring: (name, start, end, radius_mm), start
    and end (3,) in the flange frame in metres, from the TCP backwards; empty when the
    TCP is at the flange."""
    p_tcp = np.asarray(tcp_in_flange, float)[:3, 3]
    if float(np.linalg.norm(p_tcp)) <= 1e-9:
        return []
    z = np.asarray(tcp_in_flange, float)[:3, 2]
    # the TCP axis p - s z (s >= 0: behind the TCP) and the flange axis (0, 0, w):
    # their nearest points (where a gooseneck's bend meets the straight body)
    e = np.array([0.0, 0.0, 1.0])
    a, b = float(np.dot(z, e)), 1.0
    den = 1.0 - a * a
    back, foot, gap = -1.0, None, float("inf")
    if den > 1e-9:
        # minimise |p - s z - w e|: s = (p·z - a p·e) / (1 - a²)
        back = (float(np.dot(p_tcp, z)) - a * float(np.dot(p_tcp, e))) / den
        foot = p_tcp - back * z
        gap = float(np.hypot(foot[0], foot[1]))
    del b
    if back <= 0.0 or foot is None or gap > 0.005 or foot[2] < 0.0:
        end, back = np.zeros(3), float(np.linalg.norm(p_tcp))
        direction = -p_tcp / back
    else:
        end, direction = foot, -z
    tip = min(tip_length_mm / 1000.0, back)
    noz = min(tip + nozzle_length_mm / 1000.0, back)
    out = [(TORCH_TIP, p_tcp, p_tcp + tip * direction, tip_radius_mm),
           (TORCH_NOZZLE, p_tcp + tip * direction, p_tcp + noz * direction, nozzle_radius_mm),
           (TORCH_NECK, p_tcp + noz * direction, end, neck_radius_mm)]
    return [c for c in out if float(np.linalg.norm(c[2] - c[1])) > 1e-9]


def robot_instances_from_cell(cell, robot_model, **torch) -> list[RobotInstance]:
    """One :class:`RobotInstance` per robot of ``cell`` (``robot_model(name)`` returns the
    registered :class:`RobotModel`, e.g. ``ctx.robot_model``), placed by
    :func:`world_from_mount`. ``torch`` keywords go to :func:`robot_instance_from_model`."""
    return [robot_instance_from_model(m.name, robot_model(m.model), world_from_mount(m), **torch) for m in cell.robots]


def _rotation_z_to(axis: np.ndarray) -> np.ndarray:
    """A rotation matrix, shape (3, 3), whose Z column is the unit vector ``axis``."""
    z = axis / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return np.column_stack([x, y, z])
