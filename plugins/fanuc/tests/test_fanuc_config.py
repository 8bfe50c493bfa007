"""W, P, R and CONFIG from the pose and the configuration (digest §2, §4.1 FK vectors)."""

from __future__ import annotations

import numpy as np
import pytest

from olp_core.kinematics.chain import kinematics_for
from olp_core.kinematics.ik import IkSolver
from olp_core.geometry.rotations import xyzwpr_from_pose
from olp_fanuc.config import config_from_joints, turn_number, xyzwpr_config_from_joints
from olp_fanuc.ls_format import FanucConfig
from olp_fanuc.robot_models import fanuc_m6ib


@pytest.fixture(scope="module")
def kin():
    return kinematics_for(fanuc_m6ib())


@pytest.mark.parametrize("q,flange", [
    ((0, 0, 0, 0, -90, 0), (765.0, 0.0, 600.0, 180.0, 0.0, 0.0)),
    ((0, 30, 0, 0, -90, 0), (1065.0, 0.0, 519.615, 180.0, 0.0, 0.0)),
    ((30, 0, 0, 0, -90, 0), (662.509, 382.5, 600.0, 180.0, 0.0, 30.0)),
    ((0, 0, -30, 0, -60, 0), (732.606, 0.0, 279.103, 180.0, 0.0, 0.0)),
    ((10, 20, -10, 15, -70, 25), (985.244, 149.029, 460.175, 162.556, -2.25, 39.263)),
])
def test_flange_wpr_of_the_digest_vectors(kin, q, flange):
    v = xyzwpr_from_pose(kin.fk(q)[0])
    assert np.allclose(v, flange, atol=1e-3)
    # all five are elbow up, wrist in front of J1, J5 < 0: 'N U T, 0, 0, 0'
    assert config_from_joints(kin, q).text() == "N U T, 0, 0, 0"


def test_turn_numbers():
    assert [turn_number(a) for a in (0.0, 179.9, 180.0, 180.1, -179.9, -180.0, -181.0, 359.0, 540.0, -540.0)] == \
        [0, 0, 1, 1, 0, -1, -1, 1, 2, -2]
    # rounded to the 3 written decimals first: within 0.0005 deg of 180 is turn 1 (the controller's tolerance)
    assert turn_number(179.9996) == 1 and turn_number(179.9993) == 0


def test_every_ik_branch_has_its_own_config(kin):
    """The 8 analytic branches of one pose: F/N follows the sign of J5, elbow-up/down and
    front/back split them in four, and the turn numbers count J1/J4/J6 turns."""
    ik = IkSolver(kin)
    t = kin.fk((20, 10, -20, 30, -60, 45))[1]
    cand, status = ik.candidates_batch(t[None])
    qs = cand[0][status[0] >= 0]
    configs = [config_from_joints(kin, q) for q in qs]
    for q, c in zip(qs, configs):
        assert c.flip == (q[4] > 0)
        assert c.turns == (turn_number(q[0]), turn_number(q[3]), turn_number(q[5]))
        # every branch reproduces the pose
        assert np.allclose(kin.fk(q)[1], t, atol=1e-6)
    shapes = {(c.up, c.top) for c in configs}
    assert shapes == {(True, True), (False, True), (True, False), (False, False)}
    ups = {c.up for c, q in zip(configs, qs) if c.top and abs(q[0] - 20) < 1e-6}
    assert ups == {True, False}


def test_elbow_boundary_is_the_elbow_singularity(kin):
    """U/D flips where the wrist centre crosses the shoulder-elbow line (the stretched
    arm): the wrist centre lies atan2(100, 615) = 9.2354 deg above the forearm, so with
    the upper arm at 90 - J2 deg and the forearm at J3 deg from the horizontal (FANUC J3)
    the boundary is J3 = 90 - J2 - 9.2354."""
    j2 = 10.0
    edge = 90.0 - j2 - np.degrees(np.arctan2(100.0, 615.0))
    below = config_from_joints(kin, (0, j2, edge - 0.5, 0, -30, 0))
    beyond = config_from_joints(kin, (0, j2, edge + 0.5, 0, -30, 0))
    assert below.up and not beyond.up


def test_back_config_behind_j1(kin):
    # J2 far back and the forearm turned back over: the wrist centre is behind the J1 axis
    c = config_from_joints(kin, (0, -80, 60, 0, 30, 0))
    assert not c.top and c.flip


def test_xyzwpr_and_config_of_a_table_ii_configuration(kin):
    v, c = xyzwpr_config_from_joints(kin, (-15.773, 12.887, -42.689, 20.365, 48.186, -16.120))
    assert c == FanucConfig(flip=True, up=True, top=True, turns=(0, 0, 0))
    assert np.allclose(v[:3], xyzwpr_from_pose(kin.fk((-15.773, 12.887, -42.689, 20.365, 48.186, -16.120))[1])[:3])


def test_config_text_round_trip():
    for text in ("N U T, 0, 0, 0", "F D B, -1, 1, 2"):
        assert FanucConfig.from_text(text).text() == text
    assert FanucConfig.from_text("N U T,0,0,-1") == FanucConfig(turns=(0, 0, -1))
    with pytest.raises(ValueError):
        FanucConfig.from_text("N U, 0, 0")
