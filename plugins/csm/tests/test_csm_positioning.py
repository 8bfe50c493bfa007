"""The estimator on the rig: accuracy against the truth, the three failure reports (a spot
seen by one camera, a target outside the polygon, a target out of reach), reproducibility."""

from __future__ import annotations

import numpy as np
import pytest

from olp_csm.positioning import position_targets
from olp_csm.rig import RigSpec, build_rig

SOME = [0, 6, 12, 58, 64, 70, 117, 123, 129]  # corners, middle row, centre (0-based dot indices)


def run(solver, spec, idx=SOME, clicks=None, polygon=None):
    rig = build_rig(spec)
    labels, uv, _ = rig.dot_clicks(0)
    uv = uv if clicks is None else clicks
    poly = rig.operator_polygon(0) if polygon is None else polygon
    return rig, position_targets(rig, solver, [labels[i] for i in idx], [0] * len(idx), uv[idx], poly, 0)


def test_positions_the_dots_within_half_a_millimetre_at_0_3_px(solver):
    rig, res = run(solver, RigSpec(noise_px=0.3))
    ok = [t for t in res.targets if t.status == "ok"]
    assert len(ok) == len(SOME)
    err = np.array([t.error_mm for t in ok])
    assert err.mean() < 0.5 and err.max() < 1.2
    # the tool axis is within a degree of the true normal (seed 2 observed < 5°)
    assert max(t.axis_error_deg for t in ok) < 1.0
    # the nominal model alone would be off by the base error (2 mm, 0.2° at ~1 m: about 3 mm)
    assert min(t.nominal_error_mm for t in ok) > 2.0
    # the configurations are within the model's joint limits
    assert all(not solver.kin.limit_violations(t.joints_deg) for t in ok)


def test_link_droop_is_compensated_the_nominal_model_is_not(solver):
    # the arm truly sags 0.3° on J2/J3 (a load change): CSM's samples see it, the nominal model does not
    _, res = run(solver, RigSpec(noise_px=0.3, droop_deg=0.3, base_error_mm=0.0, base_error_deg=0.0))
    ok = [t for t in res.targets if t.status == "ok"]
    assert len(ok) == len(SOME)
    assert np.mean([t.error_mm for t in ok]) < 0.5
    assert np.mean([t.nominal_error_mm for t in ok]) > 2.0


def test_noise_free_error_is_the_orthographic_models_own(solver):
    _, res = run(solver, RigSpec(noise_px=0.0))
    err = np.array([t.error_mm for t in res.targets])
    assert 0.05 < err.mean() < 0.35  # not zero: pinhole + distortion against eq. (1)


def test_spots_seen_by_one_camera_are_listed_not_located(solver):
    rig, res = run(solver, RigSpec(cameras=2), idx=[64])
    ids, _, seen = rig.spot_images()
    one = {ids[i] for i in np.flatnonzero(seen.sum(axis=0) == 1)}
    assert one and set(res.spots_one_camera) == one
    assert res.spots_kept + res.spots_outside_polygon == int((seen.sum(axis=0) >= 2).sum())


def test_a_target_outside_the_polygon_is_left_out_with_its_reason(solver):
    rig = build_rig(RigSpec())
    poly = rig.operator_polygon(0)
    lo, hi = poly.min(axis=0), poly.max(axis=0)
    clicks = np.array([[lo[0] - 20.0, lo[1] - 20.0], (lo + hi) / 2])
    res = position_targets(rig, solver, ["outside", "65"], [0, 0], clicks, poly, 0)
    assert res.targets[0].status == "left_out"
    assert res.targets[0].reason == "outside the operator's polygon"
    assert res.targets[0].joints_deg is None
    assert res.targets[1].status == "ok"


def test_a_target_out_of_reach_is_left_out_with_its_reason(solver):
    # the panel 1.45 m in front of the robot: its far dots are beyond the M-6iB's reach
    from olp_csm.positioning import CsmSettings

    rig = build_rig(RigSpec(panel_centre_mm=(1450.0, 0.0, -250.0)))
    labels, uv, _ = rig.dot_clicks(0)
    st = CsmSettings(sample_box_mm=(1250.0, 0.0, -130.0, 150.0, 150.0, 90.0))
    res = position_targets(rig, solver, [labels[0], labels[12]], [0, 0], uv[[0, 12]], rig.operator_polygon(0), 0, st)
    near, far = res.targets
    assert near.status == "ok" and near.error_mm < 1.0
    assert far.status == "left_out" and far.reason.startswith("out of the arm's reach")
    assert far.joints_deg is None


def test_samples_out_of_every_camera_are_a_clear_error(solver):
    from olp_core.errors import UserInputError

    rig = build_rig(RigSpec(panel_centre_mm=(2200.0, 0.0, -250.0)))  # the cameras look far from the samples
    labels, uv, _ = rig.dot_clicks(0)
    with pytest.raises(UserInputError, match="camera 1 sees 0 of the 192 pre-planned tool samples"):
        position_targets(rig, solver, labels[:1], [0], uv[:1], rig.operator_polygon(0), 0)


def test_same_seed_same_configurations_other_seed_others(solver):
    idx = [0, 64]
    _, a = run(solver, RigSpec(seed=5), idx)
    _, b = run(solver, RigSpec(seed=5), idx)
    _, c = run(solver, RigSpec(seed=6), idx)
    qa = [t.joints_deg for t in a.targets]
    assert qa == [t.joints_deg for t in b.targets]
    assert not np.allclose(qa, [t.joints_deg for t in c.targets], atol=1e-6)


def test_curved_panel(solver):
    _, res = run(solver, RigSpec(surface="curved", noise_px=0.3))
    ok = [t for t in res.targets if t.status == "ok"]
    assert len(ok) >= len(SOME) - 1
    assert np.mean([t.error_mm for t in ok]) < 0.8
    assert max(t.axis_error_deg for t in ok) < 2.0


@pytest.mark.parametrize("surface", ["plane", "curved"])
def test_rig_truth_dots_lie_on_the_panel(surface):
    rig = build_rig(RigSpec(surface=surface))
    labels, pts, normals = rig.dots()
    assert len(labels) == 130 and labels[0] == "1" and labels[-1] == "130"
    s, t = rig.panel.coordinates(pts)
    assert np.allclose(rig.panel.point(s, t), pts)
    assert np.allclose(np.linalg.norm(normals, axis=1), 1.0)
    # neighbouring dots 20 mm apart along the surface (arc length on the curved panel)
    assert np.linalg.norm(pts[1] - pts[0]) == pytest.approx(20.0, abs=0.01)


def test_clicks_on_another_camera_than_the_polygons(solver):
    rig = build_rig(RigSpec())
    labels, uv2, _ = rig.dot_clicks(1)  # clicked on camera 2, the polygon drawn on camera 1
    res = position_targets(rig, solver, [labels[0], labels[64]], [1, 1], uv2[[0, 64]], rig.operator_polygon(0), 0)
    assert [t.status for t in res.targets] == ["ok", "ok"]
    assert max(t.error_mm for t in res.targets) < 1.0
    # a polygon around a corner of the panel only: the centre dot's surface point falls outside it
    poly1 = rig.operator_polygon(0)
    corner = np.array([poly1.min(axis=0), poly1.min(axis=0) + [60, 0], poly1.min(axis=0) + [60, 60],
                       poly1.min(axis=0) + [0, 60]])
    res = position_targets(rig, solver, [labels[64]], [1], uv2[[64]], corner, 0)
    assert res.targets[0].status == "left_out" and res.targets[0].reason == "outside the operator's polygon"

