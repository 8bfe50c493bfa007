"""Collision world: distances of hand-built boxes, a link in a plate, self-collision,
robot against robot, the torch-tip allowance and checks along a trajectory."""

from __future__ import annotations

import re

import numpy as np
import pytest
import trimesh

from olp_core.collision.along import collision_issues, robot_robot_issues
from olp_core.collision.robot_instance import robot_instance_from_model, transform_from_xyz_rz
from olp_core.collision.world import CollisionOptions, CollisionWorld
from olp_core.domain.block import Block, BlockGeometry, Mesh
from olp_core.domain.cell import Placement
from olp_core.motion.trajectory import Trajectory, TrajectorySegment
from olp_core.robots import RobotModel

LIM = 'effort="1" velocity="1"'


def arm_urdf() -> str:
    """A 6R test arm (m): base box to z 0.2; J1 (z) at z 0.2; J2 (y) at z 0.4; upper arm
    0.5 up; J3 (y) at z 0.9; forearm box 0.4 along x; J4 (x), J5 (y) at x 0.5, J6 (x) at
    x 0.58; flange at x 0.6, z 0.9 at zero."""

    def joint(name, parent, child, xyz, axis, lo=-3.1, hi=3.1):
        return (f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
                f'<origin xyz="{xyz}"/><axis xyz="{axis}"/><limit lower="{lo}" upper="{hi}" {LIM}/></joint>')

    def link(name, geom, xyz="0 0 0", rpy="0 0 0"):
        g = f'<origin xyz="{xyz}" rpy="{rpy}"/><geometry>{geom}</geometry>'
        return f'<link name="{name}"><visual>{g}</visual><collision>{g}</collision></link>'

    return "".join([
        '<robot name="arm6">',
        link("base_link", '<box size="0.3 0.3 0.2"/>', "0 0 0.1"),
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
        joint("j5", "link4", "link5", "0.1 0 0", "0 1 0"),
        joint("j6", "link5", "link6", "0.08 0 0", "1 0 0"),
        '<joint name="j6_flange" type="fixed"><parent link="link6"/><child link="flange"/>'
        '<origin xyz="0.02 0 0"/></joint>',
        "</robot>",
    ])


def arm_model(tcp=(150.0, 0.0, 0.0, 0.0, 0.0, 0.0)) -> RobotModel:
    n = 6
    return RobotModel(name="arm6", urdf=arm_urdf(), joint_names=[f"j{i}" for i in range(1, 7)],
                      lower_deg=[-177.0] * n, upper_deg=[177.0] * n, max_speed_deg_s=[100.0] * n,
                      max_accel_deg_s2=[500.0] * n, home_deg=[0.0] * n, tcp=tcp)


def box_model() -> RobotModel:
    """One fixed box link 200 × 200 × 200 mm centred on the root (a 'robot' with one joint
    far away so the model has a configuration)."""
    urdf = ('<robot name="boxbot"><link name="base_link"><collision><geometry><box size="0.2 0.2 0.2"/>'
            '</geometry></collision></link><link name="flange"/><joint name="j1" type="revolute">'
            '<parent link="base_link"/><child link="flange"/><axis xyz="0 0 1"/>'
            f'<limit lower="-3" upper="3" {LIM}/></joint></robot>')
    return RobotModel(name="boxbot", urdf=urdf, joint_names=["j1"], lower_deg=[-170], upper_deg=[170],
                      max_speed_deg_s=[1], max_accel_deg_s2=[1], home_deg=[0])


def plate(name: str, extents_mm, center_mm) -> Mesh:
    b = trimesh.creation.box(extents=extents_mm)
    b.apply_translation(center_mm)
    return Mesh(name=name, vertices=[tuple(v) for v in b.vertices.tolist()], faces=[tuple(f) for f in b.faces.tolist()])


def block_of(*meshes: Mesh) -> Block:
    return Block(name="B", geometry=BlockGeometry(meshes=list(meshes)))


def world_with(block, *robots, placement=None, **opts) -> CollisionWorld:
    return CollisionWorld(block, list(robots), placement, CollisionOptions(**opts))


# ------------------------------------------------------------------ distances and contacts


@pytest.mark.parametrize("gap_mm", [37.5, 5.0, 0.25])
def test_box_above_plate_has_the_known_clearance(gap_mm):
    # plate 1000 x 1000 x 10 mm, top face at z = 0 of {O}; {O} is moved by the placement
    placement = Placement(x_mm=2000.0, y_mm=-500.0, z_mm=300.0, rz_deg=30.0)
    blk = block_of(plate("P1", (1000, 1000, 10), (0, 0, -5)))
    # box bottom at z = 300 + gap in {W}: centre 100 mm above that, over the plate's centre
    base = transform_from_xyz_rz(2000.0, -500.0, 300.0 + gap_mm + 100.0, 10.0)
    world = world_with(blk, robot_instance_from_model("B1", box_model(), base), placement=placement)
    c = world.clearance("B1", [0.0])
    assert c is not None and c.b == "plate P1" and c.a == "B1/base_link"
    assert abs(c.distance_mm - gap_mm) < 1e-3  # 1e-6 m
    assert abs(c.point_b_mm[2] - 300.0) < 1e-3 and abs(c.point_a_mm[2] - (300.0 + gap_mm)) < 1e-3
    assert world.issues_at("B1", [0.0]) == []


def test_box_sunk_into_plate_is_a_collision_naming_the_plate():
    blk = block_of(plate("P1", (1000, 1000, 10), (0, 0, -5)), plate("P2", (100, 100, 10), (3000, 0, -5)))
    base = transform_from_xyz_rz(0.0, 0.0, 100.0 - 3.0, 0.0)  # 3 mm into the plate
    world = world_with(blk, robot_instance_from_model("B1", box_model(), base))
    issues = world.issues_at("B1", [0.0], seam="S7", point="start")
    assert [(i.seam, i.point, i.reason, i.detail) for i in issues] == [
        ("S7", "start", "collision", "B1/base_link touches plate P1")]
    assert world.clearance("B1").distance_mm == 0.0


def test_link_intersecting_a_plate_and_clear_of_it():
    # a plate standing at x = 0.45 m .. 0.47 m, z 0.6..1.2 m: the forearm (x 0..0.4 at z 0.9)
    # reaches it when J1 is 0 and the arm is stretched by J3 = 0; turning J1 by 90 deg clears it
    blk = block_of(plate("wall", (20, 2000, 600), (1000.0 * 0.46 - 60.0, 0, 900)))
    arm = robot_instance_from_model("R1", arm_model(tcp=(0, 0, 0, 0, 0, 0)))
    world = world_with(blk, arm)
    hit = world.issues_at("R1", [0, 0, 0, 0, 0, 0])
    assert {i.detail for i in hit} == {"R1/link3 touches plate wall", "R1/link4 touches plate wall"}
    assert world.issues_at("R1", [90, 0, 0, 0, 0, 0]) == []
    # clearance at J1 = 90: the wall's near face is at x = 0.39 m, z 0.6..1.2 m; base and
    # link1 end at z 0.4, so the nearest part is the upper arm box (half width 0.05 m in x,
    # z 0.4..0.9 m): 390 - 50 = 340 mm, nearest points at z in 0.6..0.9
    c = world.clearance("R1", [90, 0, 0, 0, 0, 0])
    assert c.a == "R1/link2" and abs(c.distance_mm - 340.0) < 1e-3
    assert abs(c.point_a_mm[0] - 50.0) < 1e-3 and abs(c.point_b_mm[0] - 390.0) < 1e-3


def test_self_collision_of_a_folded_wrist_and_the_allowed_pairs():
    world = world_with(None, robot_instance_from_model("R1", arm_model()))
    assert world.issues_at("R1", [0] * 6) == []
    assert world.issues_at("R1", [0, 0, 0, 0, 90, 0]) == []
    # J5 = 150 deg folds link6 back onto the forearm: its centre comes within 0.045 m of
    # the J4 axis, inside link4's radius 0.04 + its own 0.03
    issues = world.issues_at("R1", [0, 0, 0, 0, 150, 0])
    assert all(i.reason == "self_collision" for i in issues)
    assert {i.detail for i in issues} == {"R1/link3 touches R1/link6", "R1/link4 touches R1/link6"}
    allowed = {(a, b): why for a, b, why in world.allowed_self_pairs("R1")}
    assert allowed[("R1/link1", "R1/link2")] == "adjacent links"
    assert allowed[("R1/base_link", "R1/link1")] == "adjacent links"
    assert allowed[("R1/link5", "R1/link6")] == "adjacent links"
    assert ("R1/link4", "R1/link6") not in allowed and ("R1/link1", "R1/link3") not in allowed
    # the torch is on the flange, the same rigid body (joint 6) as link6
    assert allowed[("R1/link6", "R1/torch_neck")] == "same body"
    # a user-allowed pair silences exactly that pair
    world2 = world_with(None, robot_instance_from_model("R1", arm_model()), allowed_pairs=[("link6", "link4")])
    assert [i.detail for i in world2.issues_at("R1", [0, 0, 0, 0, 150, 0])] == ["R1/link3 touches R1/link6"]


def test_pairs_touching_at_home_are_allowed():
    m = arm_model()
    m.home_deg = [0, 0, 0, 0, 150, 0]
    world = world_with(None, robot_instance_from_model("R1", m))
    allowed = {(a, b): why for a, b, why in world.allowed_self_pairs("R1")}
    assert allowed[("R1/link4", "R1/link6")] == "touching at home"
    assert world.issues_at("R1", [0, 0, 0, 0, 150, 0]) == []
    strict = world_with(None, robot_instance_from_model("R1", m), ignore_home_contacts=False)
    assert len(strict.issues_at("R1", [0, 0, 0, 0, 150, 0])) == 2


def test_robot_robot_contact_on_a_shared_rail():
    a = robot_instance_from_model("R1", arm_model())
    b = robot_instance_from_model("R2", arm_model(), transform_from_xyz_rz(1400.0, 0.0, 0.0, 180.0))
    world = world_with(None, a, b)
    # facing each other 1.4 m apart: the TCPs stop 2 x 750 = 1500 mm out -> the torches cross
    issues = world.issues_at("R1", [0] * 6, others={"R2": [0] * 6})
    details = {i.detail for i in issues}
    assert all(i.reason == "robot_collision" for i in issues)
    assert "R1/torch_tip touches R2/torch_neck" in details
    # R2 turned away by J1 = 90 deg: free
    assert world.issues_at("R1", [0] * 6, others={"R2": [90, 0, 0, 0, 0, 0]}) == []


# ------------------------------------------------------------------ torch-tip allowance


def _tip_world(depth_mm: float, **opts):
    # TCP at x = 750 mm, z = 900 mm pointing +x; a wall whose face is at x = 750 - depth
    face = 750.0 - depth_mm
    blk = block_of(plate("web", (10, 400, 400), (face + 5.0, 0, 900)))
    return world_with(blk, robot_instance_from_model("R1", arm_model()), **opts)


def test_torch_tip_touching_at_the_seam_is_accepted_within_the_tolerance():
    world = _tip_world(1.0)  # the wire point 1 mm into the web, tolerance 2 mm
    contacts = world.contacts_at("R1", [0] * 6, at_seam=True)
    assert [(c.a, c.b, c.accepted) for c in contacts] == [("R1/torch_tip", "plate web", True)]
    assert world.issues_at("R1", [0] * 6, at_seam=True) == []
    assert abs(world.tcp_plate_distance_mm("R1") - 1.0) < 1e-3
    # the same contact away from the seam (an air move) is a collision
    assert [i.detail for i in world.issues_at("R1", [0] * 6, at_seam=False)] == ["R1/torch_tip touches plate web"]


def test_torch_tip_too_deep_or_neck_in_plate_is_a_collision():
    world = _tip_world(5.0)  # 5 mm > 2 mm tolerance
    assert [i.detail for i in world.issues_at("R1", [0] * 6, at_seam=True)] == ["R1/torch_tip touches plate web"]
    world = _tip_world(5.0, tip_tolerance_mm=6.0)
    assert world.issues_at("R1", [0] * 6, at_seam=True) == []
    world = _tip_world(25.0, tip_tolerance_mm=30.0)  # past the 15 mm wire stick-out: the gas nozzle touches
    assert [i.detail for i in world.issues_at("R1", [0] * 6, at_seam=True)] == ["R1/torch_nozzle touches plate web"]
    world = _tip_world(90.0, tip_tolerance_mm=95.0)  # past nozzle (15 + 60 mm): the neck touches too
    assert "R1/torch_neck touches plate web" in [i.detail for i in world.issues_at("R1", [0] * 6, at_seam=True)]


# ------------------------------------------------------------------ along trajectories


def test_collision_issues_start_at_the_hand_computed_angle_and_split_per_line():
    # a table plate, top at z = 0.7 m, from x = 0.3 m on. J2 tilts the arm forward by θ;
    # the lowest point of link6 (0.6 m along the forearm, 0.03 m below its axis) is at
    # z = 0.4 + 0.5 cos θ - 0.6 sin θ - 0.03 cos θ, which reaches 0.7 m at θ* (≈ 14.89°)
    blk = block_of(plate("table", (3000, 2000, 10), (1800, 0, 695)))
    world = world_with(blk, robot_instance_from_model("R1", arm_model(tcp=(0, 0, 0, 0, 0, 0))))
    phi = np.arctan2(0.6, 0.47)
    theta = np.degrees(np.arccos(0.3 / np.hypot(0.47, 0.6)) - phi)
    assert abs(theta - 14.89) < 0.01
    j2 = np.round(np.arange(201) * 0.1, 10)  # 0.0 .. 20.0 deg
    first = int(np.ceil(theta / 0.1))
    traj = Trajectory(robot="R1", model="arm6", joint_names=[f"j{i}" for i in range(1, 7)],
                      positions=[[0, float(a), 0, 0, 0, 0] for a in j2], line=[1] * 150 + [2] * 51,
                      arc_on=[False] * 201)
    issues = collision_issues(world, traj, labels=lambda line: ("S3", f"move {line}"))
    link6 = [i for i in issues if i.detail.startswith("R1/link6 touches plate table")]
    assert [i.point for i in link6] == ["move 1", "move 2"]
    assert first == 149  # 14.9° is the first sample past θ*; line 1 ends at sample 149
    assert link6[0].detail == "R1/link6 touches plate table at t=2.384 s (sample 149)"
    assert link6[1].detail.startswith("R1/link6 touches plate table from t=2.400 s")
    assert all(i.seam == "S3" and i.reason == "collision" for i in issues)
    assert min(int(re.search(r"samples? (\d+)", i.detail).group(1)) for i in issues) == first
    # without labels, the trajectory's segments name seam and move per line
    traj.segments = [TrajectorySegment(line=1, kind="joint", t0_s=0.0, t1_s=2.384),
                     TrajectorySegment(line=2, kind="linear", seam="W-9", t0_s=2.4, t1_s=3.2)]
    by_segments = [i for i in collision_issues(world, traj) if i.detail.startswith("R1/link6")]
    assert [(i.seam, i.point) for i in by_segments] == [(None, "joint move, line 1"), ("W-9", "linear move, line 2")]
    traj.segments = []
    # every_n = 10 checks samples 0, 10, ..., 200: sample 149 is skipped, so the run
    # starts at sample 150, on line 2
    sparse = collision_issues(world, traj, every_n=10)
    link6 = [i for i in sparse if i.detail.startswith("R1/link6")]
    assert [i.point for i in link6] == ["line 2"]
    assert link6[0].detail.startswith("R1/link6 touches plate table from t=2.400 s")


def test_robot_robot_issues_follow_time():
    a = robot_instance_from_model("R1", arm_model())
    b = robot_instance_from_model("R2", arm_model(), transform_from_xyz_rz(1400.0, 0.0, 0.0, 180.0))
    world = world_with(None, a, b)
    names = [f"j{i}" for i in range(1, 7)]
    # R1 turns from J1 = 90 deg to 0 (towards R2) in 10 deg steps; R2's program is 2 samples
    # long, then it holds its last position facing R1. At J1 = 10 deg R1's torch axis is
    # >= 0.6 sin 10° = 0.104 m off R2's (radii 0.012 m): the torches meet at sample 9 (0 deg).
    ta = Trajectory(robot="R1", model="arm6", joint_names=names,
                    positions=[[90.0 - 10.0 * k, 0, 0, 0, 0, 0] for k in range(10)] + [[0] * 6])
    tb = Trajectory(robot="R2", model="arm6", joint_names=names, positions=[[0] * 6, [0] * 6])
    issues = robot_robot_issues(world, {"R1": ta, "R2": tb})
    assert [(i.reason, i.detail) for i in issues] == [
        ("robot_collision", f"R1/{x} touches R2/{y} from t=0.144 s to t=0.160 s (samples 9-10)")
        for x, y in [("torch_tip", "torch_neck"), ("torch_nozzle", "torch_nozzle"), ("torch_nozzle", "torch_neck"),
                     ("torch_neck", "torch_tip"), ("torch_neck", "torch_nozzle")]]


def test_torch_capsules_follow_the_tcp_axis_of_a_gooseneck():
    # the 22° gooseneck of the bundled models: TCP (-65, 0, 420) mm, P = -22°; its axis
    # passes 0.0 mm from the flange axis at z = 420 - 65 / tan 22° = 259.1 mm
    from olp_core.collision.robot_instance import _tcp_matrix, torch_capsules_m

    caps = {name: (p0 * 1000.0, p1 * 1000.0, r) for name, p0, p1, r in
            torch_capsules_m(_tcp_matrix((-65.0, 0.0, 420.0, 0.0, -22.0, 0.0)), 15.0, 1.0, 60.0, 9.0, 12.0)}
    assert list(caps) == ["torch_tip", "torch_nozzle", "torch_neck"]
    z = np.array([-np.sin(np.radians(22.0)), 0.0, np.cos(np.radians(22.0))])  # tool z in the flange frame
    tcp = np.array([-65.0, 0.0, 420.0])
    np.testing.assert_allclose(caps["torch_tip"][0], tcp, atol=1e-9)
    np.testing.assert_allclose(caps["torch_tip"][1], tcp - 15.0 * z, atol=1e-9)
    np.testing.assert_allclose(caps["torch_nozzle"][1], tcp - 75.0 * z, atol=1e-9)
    np.testing.assert_allclose(caps["torch_neck"][1], (0.0, 0.0, 420.0 - 65.0 / np.tan(np.radians(22.0))), atol=1e-6)
    assert [caps[n][2] for n in caps] == [1.0, 9.0, 12.0]
