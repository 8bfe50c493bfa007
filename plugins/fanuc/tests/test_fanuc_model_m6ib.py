"""The FANUC M-6iB model: FK against the digest's numbers, the J2/J3 convention, IK round trips."""

from __future__ import annotations

import numpy as np
import pytest

from olp_core.kinematics.chain import Kinematics
from olp_core.kinematics.ik import IkSolver
from olp_core.geometry.rotations import rotation_angle_deg, xyzwpr_from_pose, pose_from_xyzwpr
from olp_fanuc.robot_models import MODELS


@pytest.fixture(scope="module")
def kin() -> Kinematics:
    return Kinematics(MODELS["fanuc_m6ib"]())


def test_flange_at_zero_is_865_0_700(kin):
    flange, _ = kin.fk([0, 0, 0, 0, 0, 0])
    assert flange[:3, 3] == pytest.approx([865.0, 0.0, 700.0], abs=1e-9)
    # flange z (out of the faceplate) points along +X at zero
    assert flange[:3, 2] == pytest.approx([1.0, 0.0, 0.0], abs=1e-12)


@pytest.mark.parametrize("joints, expected", [
    ((0, 0, 0, 0, -90, 0), (765.000, 0.0, 600.000, 180.0, 0.0, 0.0)),
    ((0, 30, 0, 0, -90, 0), (1065.000, 0.0, 519.615, 180.0, 0.0, 0.0)),
    ((30, 0, 0, 0, -90, 0), (662.509, 382.500, 600.000, 180.0, 0.0, 30.0)),
    ((0, 0, -30, 0, -60, 0), (732.606, 0.0, 279.103, 180.0, 0.0, 0.0)),
    ((10, 20, -10, 15, -70, 25), (985.244, 149.029, 460.175, 162.556, -2.250, 39.263)),
])
def test_flange_fk_matches_the_digest_vectors(kin, joints, expected):
    flange, _ = kin.fk(joints)  # FANUC joint convention
    got = xyzwpr_from_pose(flange)
    assert got[:3] == pytest.approx(expected[:3], abs=1e-3)
    assert got[3:] == pytest.approx(expected[3:], abs=1e-3)


def test_j3_is_measured_against_the_horizontal(kin):
    # only J2 moves: the forearm stays horizontal, the wrist height drops by 600 (1 - cos 30)
    f0, _ = kin.fk([0, 0, 0, 0, -90, 0])
    f1, _ = kin.fk([0, 30, 0, 0, -90, 0])
    assert f1[:3, :3] == pytest.approx(f0[:3, :3], abs=1e-12)
    assert f1[2, 3] - f0[2, 3] == pytest.approx(-600.0 * (1 - np.cos(np.radians(30))), abs=1e-9)
    assert f1[0, 3] - f0[0, 3] == pytest.approx(600.0 * np.sin(np.radians(30)), abs=1e-9)
    # the same pose in URDF joint values has joint_3 = J3 + J2
    f2, _ = kin.fk([0, 30, 30, 0, -90, 0], convention="urdf")
    assert f2 == pytest.approx(f1, abs=1e-9)


def test_convention_both_ways(kin):
    fanuc = np.array([[10.0, 20.0, -10.0, 15.0, -70.0, 25.0], [0.0, -45.0, 60.0, 0.0, 0.0, 0.0]])
    urdf = kin.to_urdf(fanuc)
    assert urdf[0] == pytest.approx([10, 20, 10, 15, -70, 25])
    assert urdf[1] == pytest.approx([0, -45, 15, 0, 0, 0])
    assert kin.to_controller(urdf) == pytest.approx(fanuc)
    assert kin.to_controller([0, 30, 30, 0, -90, 0]) == pytest.approx([0, 30, 0, 0, -90, 0])


def test_model_metadata_follows_the_digest():
    m = MODELS["fanuc_m6ib"]()
    assert m.lower_deg == [-170, -90, -170, -190, -140, -360]
    assert m.upper_deg == [170, 160, 170, 190, 140, 360]
    assert m.max_speed_deg_s == [150, 160, 170, 400, 400, 520]
    assert m.max_accel_deg_s2 == pytest.approx([v / 0.4 for v in m.max_speed_deg_s])
    assert m.convention == "fanuc" and m.dof == 6
    assert MODELS["arcmate_100ib"]().urdf.replace("arcmate_100ib", "x") == m.urdf.replace("fanuc_m6ib", "x")
    s = MODELS["fanuc_m6ib_6s"]()
    k6 = Kinematics(s)
    assert k6.fk([0] * 6)[0][:3, 3] == pytest.approx([150 + 430 + 100, 0, 360 + 100])


def test_tcp_is_the_documented_torch(kin):
    flange, tcp = kin.fk([0, 0, 0, 0, -90, 0])
    rel = np.linalg.inv(flange) @ tcp
    assert xyzwpr_from_pose(rel) == pytest.approx([-65.0, 0.0, 420.0, 0.0, -22.0, 0.0], abs=1e-9)


def test_eaik_matches_pinocchio_to_1e_12(kin):
    an = IkSolver(kin).analytic
    assert an is not None and an.decomposable
    rng = np.random.default_rng(3)
    for q in rng.uniform(kin.lower, kin.upper, size=(50, 6)):
        flange, _ = kin.fk(q)
        t_e = an.solver.fwdKin(np.radians(kin.to_urdf(q)))
        assert t_e[:3, 3] * 1000.0 == pytest.approx(flange[:3, 3], abs=1e-9)
        assert t_e[:3, :3] @ an.R0 == pytest.approx(flange[:3, :3], abs=1e-12)


def test_ik_fk_round_trip_on_1000_random_poses(kin):
    solver = IkSolver(kin)
    rng = np.random.default_rng(2026)
    q_true = rng.uniform(kin.lower, kin.upper, size=(1000, 6))
    poses = kin.fk_tcp_many(q_true)
    cand, status = solver.candidates_batch(poses)
    for i in range(1000):
        sols = cand[i][status[i] == 0]
        assert len(sols) >= 1
        # the configuration the pose came from is among the solutions
        assert np.abs(sols - q_true[i]).max(axis=1).min() < 1e-6
        for q in sols:
            t = kin.fk(q)[1]
            assert np.linalg.norm(t[:3, 3] - poses[i, :3, 3]) < 0.01
            assert rotation_angle_deg(t[:3, :3], poses[i, :3, :3]) < 0.01
        assert kin.within_limits(sols).all()


def test_ik_solutions_are_sorted_nearest_first(kin):
    solver = IkSolver(kin)
    target = pose_from_xyzwpr([900, 100, 200, 180, 0, 30])
    sols = solver.solve(target, q_near=[0, 0, 0, 0, -90, 0])
    keys = np.max(np.abs(sols.q - [0, 0, 0, 0, -90, 0]) / kin.vmax, axis=1)
    assert np.all(np.diff(keys) >= -1e-12)
    # J6 has a ±360 range: turn variants of the best branch are listed too
    assert any(np.allclose(q[:5], sols.best[:5]) and abs(q[5] - sols.best[5]) == pytest.approx(360.0)
               for q in sols.q[1:])
