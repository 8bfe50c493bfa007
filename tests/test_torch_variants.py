"""The torch attitudes the planner tries where the nominal one collides (roll, work, travel, lift)."""

from __future__ import annotations

import numpy as np
import pytest

from olp_core.domain import Seam
from olp_core.domain.seam import TeachingPoint
from olp_core.geometry.rotations import matrix_from_rpy_deg
from olp_core.plan.torch_variants import TorchVariant, seam_with_variant, torch_variants

RPY = (135.0, 0.0, 90.0)  # tool z = (0.7071, 0, -0.7071): 45° down towards +X; tool x = +Y (the travel)


def _seam() -> Seam:
    z = matrix_from_rpy_deg(*RPY)[:, 2]
    a, b = np.array([1000.0, 0.0, 300.0]), np.array([1000.0, 500.0, 300.0])
    tp = lambda role, p: TeachingPoint(role=role, position=tuple(p), rpy_deg=RPY)  # noqa: E731
    return Seam(id="W-1", joint="J", position="H", geometry_class="horizontal_line", length_mm=500.0,
                thickness_mm=10.0, torch=tuple(z), points=[tp("start", a), tp("end", b)],
                approach=tp("approach", a - 100.0 * z), retreat=tp("retreat", b - 100.0 * z))


def _axes(tp: TeachingPoint) -> np.ndarray:
    return matrix_from_rpy_deg(*tp.rpy_deg)


def _angle(u, v) -> float:
    return float(np.degrees(np.arccos(np.clip(np.dot(u, v), -1.0, 1.0))))


def test_nominal_first_then_rolls_then_tilts_then_lifts():
    vs = torch_variants(roll_step_deg=30, roll_limit_deg=180, work_window_deg=15, work_step_deg=7.5,
                        travel_window_deg=(-5, 20), travel_step_deg=10, lifts_mm=[300], max_variants=1000)
    assert vs[0] == TorchVariant()
    # 12 rolls (0, ±30 … ±150, 180) × 5 work angles (0, ±7.5, ±15) × 4 travel (−5, 0, 10, 20) × 2 lifts
    assert len(vs) == 12 * 5 * 4 * 2 == len(set(vs))
    assert vs[1:3] == [TorchVariant(roll_deg=30.0), TorchVariant(roll_deg=-30.0)]
    costs = [round(v.cost(15, (-5, 20), 300), 9) for v in vs]
    assert costs == sorted(costs)
    # a full roll (180°, cost 0.5) comes before a tilt to the edge of the work window (cost 1)
    assert vs.index(TorchVariant(roll_deg=180.0)) < vs.index(TorchVariant(work_deg=15.0))
    assert len(torch_variants(roll_step_deg=30, roll_limit_deg=180, work_window_deg=15, work_step_deg=7.5,
                              travel_window_deg=(-5, 20), travel_step_deg=10, lifts_mm=[300], max_variants=7)) == 7


def test_only_roll_when_the_windows_are_closed():
    vs = torch_variants(roll_step_deg=90, roll_limit_deg=180, work_window_deg=0, work_step_deg=5,
                        travel_window_deg=(0, 0), travel_step_deg=5, lifts_mm=[], max_variants=100)
    assert vs == [TorchVariant(), TorchVariant(roll_deg=90.0), TorchVariant(roll_deg=-90.0),
                  TorchVariant(roll_deg=180.0)]


def test_roll_keeps_the_torch_axis_and_turns_the_tool_x_axis():
    s = _seam()
    r = seam_with_variant(s, TorchVariant(roll_deg=60.0), False)
    for old, new in zip(s.points, r.points):
        assert new.position == old.position
        assert _angle(_axes(old)[:, 2], _axes(new)[:, 2]) == pytest.approx(0.0, abs=1e-3)
        assert _angle(_axes(old)[:, 0], _axes(new)[:, 0]) == pytest.approx(60.0, abs=1e-3)
    assert r.approach.position == pytest.approx(s.approach.position, abs=1e-3)


def test_work_angle_tilts_about_the_travel_direction():
    s = _seam()
    r = seam_with_variant(s, TorchVariant(work_deg=15.0), False)
    z0, z1 = _axes(s.points[0])[:, 2], _axes(r.points[0])[:, 2]
    assert _angle(z0, z1) == pytest.approx(15.0, abs=1e-3)
    assert np.dot(z1, [0.0, 1.0, 0.0]) == pytest.approx(0.0, abs=1e-9)  # still square to the travel (+Y)
    # nominal 45° down; +15° about tool x (= +Y) turns z = (s, 0, -s) to 60° or 30° below the horizon
    assert abs(np.degrees(np.arcsin(-z1[2]))) in (pytest.approx(30.0, abs=1e-3), pytest.approx(60.0, abs=1e-3))


def test_push_leans_the_torch_towards_the_travel_and_flips_on_a_reversed_visit():
    s = _seam()
    fwd = seam_with_variant(s, TorchVariant(travel_deg=20.0), False)
    back = seam_with_variant(s, TorchVariant(travel_deg=20.0), True)
    z_f, z_b = _axes(fwd.points[0])[:, 2], _axes(back.points[0])[:, 2]
    # the torch axis points from the torch to the seam: a push leans it along the travel
    assert np.dot(z_f, [0.0, 1.0, 0.0]) == pytest.approx(np.sin(np.radians(20.0)), abs=1e-4)
    assert np.dot(z_b, [0.0, 1.0, 0.0]) == pytest.approx(-np.sin(np.radians(20.0)), abs=1e-4)


def test_approach_and_retreat_keep_their_stand_off_on_the_new_axis():
    s = _seam()
    r = seam_with_variant(s, TorchVariant(roll_deg=90.0, work_deg=-7.5, travel_deg=10.0), False)
    for edge, weld in ((r.approach, r.points[0]), (r.retreat, r.points[-1])):
        z = _axes(weld)[:, 2]
        d = np.asarray(weld.position) - np.asarray(edge.position)
        assert np.linalg.norm(d) == pytest.approx(100.0, abs=1e-2)
        assert _angle(d / np.linalg.norm(d), z) == pytest.approx(0.0, abs=0.01)
        assert edge.rpy_deg == weld.rpy_deg


def test_a_lift_alone_leaves_the_seam_untouched_and_describes_itself():
    s = _seam()
    assert seam_with_variant(s, TorchVariant(lift_mm=300.0), False) is s
    assert TorchVariant().describe() == "nominal"
    assert TorchVariant(roll_deg=-60, work_deg=7.5, lift_mm=300).describe() == "roll -60°, work +7.5°, via +300 mm"
