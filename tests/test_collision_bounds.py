"""Compiled collision bounds (olp_core.collision.bounds, .chain): the forward kinematics
agrees with Pinocchio, and every bound is at most fcl's distance (so a bound above the
margin really proves a pair free), while staying close to it where a torch faces a plate."""

from __future__ import annotations

import fcl
import numpy as np
import trimesh

from olp_core.collision.bounds import PlateBoxes, bounding_radii, pair_bounds, plate_bounds, shape_table
from olp_core.collision.chain import geometry_chain
from olp_core.collision.robot_instance import robot_instance_from_model, transform_from_xyz_rz
from olp_core.collision.shapes import fcl_transform
from olp_core.collision.world import CollisionWorld
from olp_core.domain.block import Block, BlockGeometry, Mesh
from olp_core.plugins import load_plugins


def _plate(name, extents_mm, center_mm) -> Mesh:
    b = trimesh.creation.box(extents=extents_mm)
    b.apply_translation(center_mm)
    return Mesh(name=name, vertices=[tuple(v) for v in b.vertices.tolist()], faces=[tuple(f) for f in b.faces.tolist()])


def _l_profile(name, x0_mm) -> Mesh:
    """An L-shaped (non-convex) profile along y as one triangle soup: a web 200 mm high
    and 10 mm thick, a flange 80 mm wide on top."""
    web = trimesh.creation.box(extents=(10.0, 1500.0, 200.0))
    web.apply_translation((x0_mm + 5.0, 0.0, -250.0))
    flange = trimesh.creation.box(extents=(80.0, 1500.0, 10.0))
    flange.apply_translation((x0_mm + 40.0, 0.0, -145.0))
    v = np.vstack([web.vertices, flange.vertices])
    f = np.vstack([web.faces, flange.faces + len(web.vertices)])
    return Mesh(name=name, vertices=[tuple(x) for x in v.tolist()], faces=[tuple(x) for x in f.tolist()])


def _world():
    model = load_plugins().registry.get("robot_model", "fanuc_m6ib").impl()
    inst = robot_instance_from_model("R1", model, transform_from_xyz_rz(0.0, 0.0, 0.0, 0.0))
    plates = [_plate("floor", (3000.0, 3000.0, 12.0), (0.0, 0.0, -456.0)),
              _plate("post", (20.0, 20.0, 2000.0), (900.0, 0.0, 0.0)), _l_profile("L", 700.0)]
    return CollisionWorld(Block(name="b", geometry=BlockGeometry(meshes=plates)), [inst]), model


def _random_configs(n, seed):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.0, 1.0, size=(n, 6)) * np.array([170.0, 80.0, 80.0, 180.0, 120.0, 180.0])
    q[:, 2] -= 40.0  # torch towards the floor and the posts
    return q


def test_compiled_poses_equal_pinocchio_placements():
    world, model = _world()
    inst = world.robot("R1")
    chain = geometry_chain(inst, model.joint_names)
    for q in _random_configs(20, 1):
        poses = chain.poses(q)
        inst.update_collision_placements(inst.q_from_values(q))
        for g, m in enumerate(inst.collision_data.oMg):
            assert np.abs(poses[g] - inst.world_from_root @ m.homogeneous).max() < 1e-12


def test_plate_and_pair_bounds_never_exceed_the_fcl_distance():
    world, model = _world()
    rg = world._robots["R1"]
    inst = rg.inst
    chain = geometry_chain(inst, model.joint_names)
    kinds, params = shape_table(inst.collision_model.geometryObjects)
    radii = bounding_radii(kinds, params)
    boxes = world.plate_boxes
    n = len(kinds)
    objs = np.arange(n, dtype=np.int64)
    pi, pj = np.triu_indices(n, 1)
    low = np.empty((n, len(boxes)))
    pair_low = np.empty(len(pi))
    checked = near = 0
    for q in _random_configs(150, 2):
        poses = chain.poses(q)
        plate_bounds(poses, kinds, params, objs, *boxes.arrays, 0.05, low)
        pair_bounds(poses, kinds, params, radii, poses, kinds, params, radii, pi.astype(np.int64),
                    pj.astype(np.int64), 0.05, pair_low)
        inst.update_collision_placements(inst.q_from_values(q))
        for g, m in enumerate(inst.collision_data.oMg):
            rg.objects[g].setTransform(fcl_transform(inst.world_from_root @ m.homogeneous))
        for g in range(n):
            for p, plate in enumerate(world._plates):
                d = max(0.0, fcl.distance(rg.objects[g], plate, fcl.DistanceRequest(), fcl.DistanceResult()))
                assert low[g, p] <= d + 1e-12, (rg.labels[g], world.plate_names[p], low[g, p], d)
                checked += 1
                near += d < 0.05
        for n_, (i, j) in enumerate(zip(pi, pj)):
            d = max(0.0, fcl.distance(rg.objects[i], rg.objects[j], fcl.DistanceRequest(), fcl.DistanceResult()))
            assert pair_low[n_] <= d + 1e-12, (rg.labels[i], rg.labels[j], pair_low[n_], d)
    assert checked == 150 * n * 3 and near > 50  # the sample does come near the plates


def test_a_capsule_facing_a_plate_is_bounded_by_its_true_gap():
    # a torch-like capsule 3 mm above a floor plate, tilted 45 degrees: the bound is the exact gap
    boxes = PlateBoxes([(np.array(trimesh.creation.box(extents=(1.0, 1.0, 0.01)).vertices),
                         np.array(trimesh.creation.box(extents=(1.0, 1.0, 0.01)).faces))])
    kinds = np.array([1], np.int64)
    params = np.array([[0.009, 0.03, 0.0]])
    pose = np.eye(4)
    c, s = np.cos(np.pi / 4), np.sin(np.pi / 4)
    pose[:3, :3] = [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    lowest = 0.005 + 0.003  # plate top at 5 mm, capsule bottom 3 mm above it
    pose[2, 3] = lowest + 0.009 + 0.03 * s
    out = np.empty((1, 1))
    plate_bounds(pose.reshape(1, 4, 4), kinds, params, np.zeros(1, np.int64), *boxes.arrays, 0.05, out)
    assert abs(out[0, 0] - 0.003) < 1e-12
