"""Conservative advancement (olp_core.check.sweep): the same contacts as testing every
sample, with far fewer fcl tests; the same intervals as the reference sweep that asks fcl at
every tested sample (olp_core.check.sweep_fcl) on a deliberately colliding program; motion
bounds that really bound the motion."""

from __future__ import annotations

import numpy as np
import trimesh

from olp_core.check import sweep_fcl
from olp_core.check.sweep import _groups, motion_bounds, sweep_issues
from olp_core.collision.along import collision_issues
from olp_core.collision.robot_instance import robot_instance_from_model, transform_from_xyz_rz
from olp_core.collision.world import CollisionOptions, CollisionWorld
from olp_core.domain.block import Block, BlockGeometry, Mesh
from olp_core.motion.io import SampledTrajectory
from olp_core.plugins import load_plugins


def _plate(name, extents_mm, center_mm) -> Mesh:
    b = trimesh.creation.box(extents=extents_mm)
    b.apply_translation(center_mm)
    return Mesh(name=name, vertices=[tuple(v) for v in b.vertices.tolist()], faces=[tuple(f) for f in b.faces.tolist()])


def _world(*plates, self_collision=False, clearance_mm=0.0):
    model = load_plugins().registry.get("robot_model", "fanuc_m6ib").impl()
    # the FANUC base frame at J2 height: the URDF root stands 450 mm below it
    inst = robot_instance_from_model("R1", model, transform_from_xyz_rz(0.0, 0.0, 0.0, 0.0))
    blk = Block(name="b", geometry=BlockGeometry(meshes=list(plates)))
    return CollisionWorld(blk, [inst], options=CollisionOptions(self_collision=self_collision,
                                                                 clearance_mm=clearance_mm)), model


def _sweep_traj(model, j1_deg) -> SampledTrajectory:
    k = len(j1_deg)
    q = np.zeros((k, 6))
    q[:, 0] = j1_deg
    q[:, 2] = -30.0  # forearm a little down: the torch at about 1 m radius
    return SampledTrajectory("R1", model.name, list(model.joint_names), q, np.zeros(k, bool),
                             np.ones(k, np.int64), 0.016, [])


def test_sweep_reports_what_testing_every_sample_reports_with_fewer_tests():
    # J1 sweeps -60 .. +60 deg in 0.25 deg steps; a thin post stands in the torch's way
    world, model = _world(_plate("post", (20.0, 20.0, 2000.0), (900.0, 0.0, 0.0)),
                          _plate("far", (50.0, 50.0, 50.0), (0.0, 3000.0, 0.0)))
    traj = _sweep_traj(model, np.arange(-60.0, 60.0 + 1e-9, 0.25))
    dense = collision_issues(world, traj, 1, labels=lambda line: ("S", "travel"))
    stats: dict = {}
    swept = sweep_issues(world, traj, {1: ("S", "travel")}, set(), stats=stats, contact_stride=1)
    assert dense, "the post must be hit"
    assert [i.detail for i in swept] == [i.detail for i in dense]
    assert stats["tested"] < 0.5 * stats["samples"]


def test_free_motion_is_proven_with_few_tests():
    world, model = _world(_plate("far", (50.0, 50.0, 50.0), (0.0, 3000.0, 0.0)))
    traj = _sweep_traj(model, np.linspace(-60.0, 60.0, 2001))
    stats: dict = {}
    assert sweep_issues(world, traj, {}, set(), stats=stats) == []
    assert stats["tested"] < 40  # ~1.6 m clearance, a ~1.2 m arc of the torch at most


def test_motion_bound_is_an_upper_bound_of_the_real_displacement():
    world, model = _world(_plate("far", (50.0, 50.0, 50.0), (0.0, 3000.0, 0.0)))
    rng = np.random.default_rng(7)
    q = np.cumsum(rng.normal(0.0, 2.0, size=(60, 6)), axis=0)  # deg, a random walk
    g = _groups(world, "R1", list(model.joint_names))
    cum_arm, cum_tool = motion_bounds(g, q, None)
    inst = world.robot("R1")
    for a, b in ((0, 59), (10, 30), (5, 6)):
        pa = inst.world_link_poses(inst.q_from_values(q[a]))
        pb = inst.world_link_poses(inst.q_from_values(q[b]))
        # the TCP (a point of the tool group) moved less than the tool bound
        ta = inst.world_tcp(inst.q_from_values(q[a]))[:3, 3]
        tb = inst.world_tcp(inst.q_from_values(q[b]))[:3, 3]
        assert np.linalg.norm(tb - ta) <= cum_tool[b] - cum_tool[a] + 1e-9
        # every link origin moved less than the larger of the two bounds
        for ma, mb in zip(pa, pb):
            bound = max(cum_arm[b] - cum_arm[a], cum_tool[b] - cum_tool[a])
            assert np.linalg.norm(mb[:3, 3] - ma[:3, 3]) <= bound + 1e-9


# Today's checker's report (olp_core.check.sweep_fcl, commit 61d237e) of the colliding program
# below: (seam, reason, detail) per issue, in its order.
COLLIDING_PROGRAM_ISSUES = [
    ('S3', 'self_collision', 'R1/link_4 touches R1/link_6 from t=22.144 s to t=23.936 s (samples 1384-1496)'),
    ('S3', 'collision', 'R1/link_4 touches plate post from t=23.296 s to t=23.936 s (samples 1456-1496)'),
    ('S3', 'collision', 'R1/link_5 touches plate post from t=23.424 s to t=23.936 s (samples 1464-1496)'),
    ('S4', 'self_collision', 'R1/link_4 touches R1/link_6 from t=24.000 s to t=24.640 s (samples 1500-1540)'),
    ('S4', 'collision', 'R1/link_4 touches plate post from t=24.000 s to t=33.472 s (samples 1500-2092)'),
    ('S4', 'collision', 'R1/link_5 touches plate post from t=24.000 s to t=33.472 s (samples 1500-2092)'),
    ('S4', 'collision', 'R1/link_6 touches plate post from t=25.152 s to t=27.968 s (samples 1572-1748)'),
    ('S4', 'collision', 'R1/torch touches plate table from t=25.792 s to t=28.608 s (samples 1612-1788)'),
    ('S4', 'collision', 'R1/torch_neck touches plate table from t=25.920 s to t=26.048 s (samples 1620-1628)'),
    ('S4', 'collision', 'R1/torch touches plate post from t=25.920 s to t=27.456 s (samples 1620-1716)'),
    ('S4', 'collision', 'R1/torch_neck touches plate post from t=27.072 s to t=27.328 s (samples 1692-1708)'),
    ('S4', 'collision', 'R1/torch_nozzle touches plate post from t=27.328 s to t=27.456 s (samples 1708-1716)'),
    ('S4', 'self_collision', 'R1/link_4 touches R1/link_6 from t=32.320 s to t=33.472 s (samples 2020-2092)'),
    ('S4', 'self_collision', 'R1/link_4 touches R1/torch from t=33.088 s to t=33.472 s (samples 2068-2092)'),
    ('S4', 'collision', 'R1/link_6 touches plate post from t=33.344 s to t=33.472 s (samples 2084-2092)'),
    ('S5', 'self_collision', 'R1/link_4 touches R1/torch from t=33.600 s to t=33.984 s (samples 2100-2124)'),
    ('S5', 'self_collision', 'R1/link_4 touches R1/link_6 from t=33.600 s to t=34.880 s (samples 2100-2180)'),
    ('S5', 'collision', 'R1/link_4 touches plate post from t=33.600 s to t=35.264 s (samples 2100-2204)'),
    ('S5', 'collision', 'R1/link_5 touches plate post from t=33.600 s to t=35.648 s (samples 2100-2228)'),
    ('S5', 'collision', 'R1/link_6 touches plate post from t=33.600 s to t=36.416 s (samples 2100-2276)'),
    ('S5', 'collision', 'R1/torch touches plate post from t=36.032 s to t=37.568 s (samples 2252-2348)'),
    ('S5', 'collision', 'R1/torch touches plate table from t=36.288 s to t=37.696 s (samples 2268-2356)'),
    ('S5', 'collision', 'R1/link_6 touches plate table from t=36.928 s to t=38.208 s (samples 2308-2388)'),
    ('S5', 'collision', 'R1/link_5 touches plate table from t=37.312 s to t=37.568 s (samples 2332-2348)'),
    ('S5', 'collision', 'R1/torch_neck touches plate post at t=37.440 s (sample 2340)'),
    ('S5', 'collision', 'R1/link_5 touches plate table from t=38.080 s to t=38.464 s (samples 2380-2404)'),
    ('S5', 'self_collision', 'R1/base_link touches R1/torch_neck from t=39.984 s to t=40.880 s (samples 2499-2555)'),
    ('S5', 'self_collision', 'R1/base_link touches R1/torch from t=39.984 s to t=41.008 s (samples 2499-2563)'),
    ('S5', 'self_collision', 'R1/base_link touches R1/torch_tip from t=40.112 s to t=40.624 s (samples 2507-2539)'),
    ('S5', 'self_collision', 'R1/base_link touches R1/torch_nozzle from t=40.112 s to t=40.752 s (samples 2507-2547)'),
    ('S5', 'self_collision', 'R1/link_1 touches R1/torch from t=40.752 s to t=41.520 s (samples 2547-2595)'),
    ('S5', 'self_collision', 'R1/link_1 touches R1/torch_tip from t=40.752 s to t=41.520 s (samples 2547-2595)'),
    ('S5', 'self_collision', 'R1/link_1 touches R1/torch_nozzle from t=40.752 s to t=41.520 s (samples 2547-2595)'),
    ('S5', 'self_collision', 'R1/link_1 touches R1/torch_neck from t=40.752 s to t=41.520 s (samples 2547-2595)'),
    ('S5', 'self_collision', 'R1/link_2 touches R1/torch at t=41.520 s (sample 2595)'),
    ('S5', 'self_collision', 'R1/link_2 touches R1/torch_neck at t=41.520 s (sample 2595)'),
    ('S6', 'self_collision', 'R1/link_2 touches R1/torch_neck from t=41.600 s to t=42.240 s (samples 2600-2640)'),
    ('S6', 'self_collision', 'R1/link_1 touches R1/torch_neck from t=41.600 s to t=42.496 s (samples 2600-2656)'),
    ('S6', 'self_collision', 'R1/link_2 touches R1/torch from t=41.600 s to t=42.752 s (samples 2600-2672)'),
    ('S6', 'self_collision', 'R1/link_2 touches R1/torch_nozzle from t=41.600 s to t=42.752 s (samples 2600-2672)'),
    ('S6', 'self_collision', 'R1/link_1 touches R1/torch from t=41.600 s to t=43.008 s (samples 2600-2688)'),
    ('S6', 'self_collision', 'R1/link_1 touches R1/torch_nozzle from t=41.600 s to t=43.008 s (samples 2600-2688)'),
    ('S6', 'self_collision', 'R1/link_1 touches R1/torch_tip from t=41.600 s to t=43.136 s (samples 2600-2696)'),
    ('S6', 'collision', 'R1/link_5 touches plate post from t=44.544 s to t=47.360 s (samples 2784-2960)'),
    ('S6', 'collision', 'R1/link_6 touches plate post from t=46.336 s to t=46.592 s (samples 2896-2912)'),
]


def _colliding_program():
    """The FANUC M-6iB folding its wrist and sweeping its torch through a post and over a
    table: six joint moves (lines 1-6), 3001 samples of 16 ms; lines 3 and 5 are contact
    lines (the torch tip may touch there)."""
    world, model = _world(_plate("post", (20.0, 20.0, 2000.0), (900.0, 0.0, 0.0)),
                          _plate("table", (400.0, 600.0, 20.0), (900.0, 0.0, -310.0)),
                          _plate("far", (50.0, 50.0, 50.0), (0.0, 3000.0, 0.0)), self_collision=True)
    home = np.array([0, 0, 0, 0, -90, 0.0])
    way = [home, np.array([-40, 0, -30, 0, -60, 0.0]), np.array([40, 0, -30, 0, -60, 0.0]),
           np.array([0, 40, -20, 0, -120, 0.0]), np.array([0, 40, -20, 0, 140, 0.0]),
           np.array([0, 60, -60, 0, -90, 0.0]), home]
    counts = [300, 800, 400, 600, 500, 400]
    q = np.vstack([np.linspace(a, b, n, endpoint=False) for a, b, n in zip(way[:-1], way[1:], counts)] + [home[None]])
    line = np.concatenate([np.full(n, i + 1) for i, n in enumerate(counts)] + [[6]]).astype(np.int64)
    traj = SampledTrajectory("R1", model.name, list(model.joint_names), q, np.zeros(len(q), bool), line, 0.016, [])
    return world, traj, {n: (f"S{n}", f"move {n}") for n in range(1, 7)}


def test_colliding_program_reports_todays_exact_intervals():
    world, traj, labels = _colliding_program()
    stats: dict = {}
    issues = sweep_issues(world, traj, labels, {3, 5}, stats=stats)
    assert [(i.seam, i.reason, i.detail) for i in issues] == COLLIDING_PROGRAM_ISSUES
    assert all(i.point == f"move {i.seam[1:]}" for i in issues)
    # the reference (fcl at every tested sample) still agrees, with many more fcl queries
    ref = sweep_fcl.sweep_issues(world, traj, labels, {3, 5})
    assert [i.model_dump() for i in ref] == [i.model_dump() for i in issues]
    assert stats["fcl_distance"] < 50 and stats["in_contact"] == 180


def test_colliding_program_with_stride_one_is_what_testing_every_sample_reports():
    world, traj, labels = _colliding_program()
    dense = collision_issues(world, traj, 1, labels=lambda line: labels[line])
    stats: dict = {}
    swept = sweep_issues(world, traj, labels, set(), contact_stride=1, stats=stats)
    assert [(i.seam, i.reason, i.detail) for i in swept] == [(i.seam, i.reason, i.detail) for i in dense]
    assert {i.reason for i in swept} == {"collision", "self_collision"}
    assert stats["tested"] < 0.6 * stats["samples"]


def test_robot_robot_sweep_reports_the_reference_intervals():
    from olp_core.check.sweep import robot_robot_sweep_issues

    model = load_plugins().registry.get("robot_model", "fanuc_m6ib").impl()
    a = robot_instance_from_model("A", model, transform_from_xyz_rz(0.0, 0.0, 0.0, 0.0))
    b = robot_instance_from_model("B", model, transform_from_xyz_rz(1500.0, 0.0, 0.0, 180.0))
    world = CollisionWorld(Block(name="b", geometry=BlockGeometry(meshes=[])), [a, b],
                           options=CollisionOptions(clearance_mm=0))  # contacts only, as the reference
    k = 1200
    qa = np.zeros((k, 6))
    qa[:, 0] = np.linspace(-60.0, 60.0, k)
    qa[:, 2] = -30.0
    qb = qa.copy()
    qb[:, 0] = np.linspace(60.0, -60.0, k)
    trajs = {n: SampledTrajectory(n, model.name, list(model.joint_names), q, np.zeros(k, bool),
                                  np.ones(k, np.int64), 0.016, []) for n, q in (("A", qa), ("B", qb))}
    labels = {"A": {1: ("S", "travel")}, "B": {1: ("T", "travel")}}
    stats: dict = {}
    new = robot_robot_sweep_issues(world, trajs, labels, stats=stats)
    ref = sweep_fcl.robot_robot_sweep_issues(world, trajs, labels)
    assert {n: [i.model_dump() for i in v] for n, v in new.items()} == \
        {n: [i.model_dump() for i in v] for n, v in ref.items()}
    assert new["A"] and all(i.reason == "robot_collision" for i in new["A"]) and new["B"] == []
    assert stats["robot_robot_tested"] < k
