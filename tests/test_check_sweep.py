"""Conservative advancement (olp_core.check.sweep): the same contacts as testing every
sample, with far fewer fcl tests; motion bounds that really bound the motion."""

from __future__ import annotations

import numpy as np
import trimesh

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


def _world(*plates, self_collision=False):
    model = load_plugins().registry.get("robot_model", "fanuc_m6ib").impl()
    # the FANUC base frame at J2 height: the URDF root stands 450 mm below it
    inst = robot_instance_from_model("R1", model, transform_from_xyz_rz(0.0, 0.0, 0.0, 0.0))
    blk = Block(name="b", geometry=BlockGeometry(meshes=list(plates)))
    return CollisionWorld(blk, [inst], options=CollisionOptions(self_collision=self_collision)), model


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
