"""The packers on cases whose optimum is computed by hand (mm, weld speed 5 mm/s)."""

from __future__ import annotations

import pytest

from olp_floor.exact import pack_floor_exact
from olp_floor.grid import overlaps_found, world_polygon
from olp_floor.packing import pack_floor
from olp_floor.problem import BlockToPack, FloorProblem, Pose, Rect, RobotZone, WeldPiece
from olp_floor.solve import arrange_floor


def rect(w, h):
    return ((0.0, 0.0), (w, 0.0), (w, h), (0.0, h))


def uniform_welds(w, h, weld_mm, step=500.0):
    """Weld spread evenly along the block's x: one piece per ``step`` mm, at its middle."""
    n = round(w / step)
    return tuple(WeldPiece((i + 0.5) * step, h / 2, weld_mm / n) for i in range(n))


def bounds(problem, layout, name):
    block = next(b for b in problem.blocks if b.name == name)
    pts = world_polygon(block, layout.poses[name])
    xs, ys = [round(p[0], 6) for p in pts], [round(p[1], 6) for p in pts]
    return (min(xs), min(ys), max(xs), max(ys))


PACKERS = [pytest.param(pack_floor, id="heuristic"), pytest.param(pack_floor_exact, id="exact")]


@pytest.mark.parametrize("pack", PACKERS)
def test_two_4x2_blocks_on_a_4x4_floor_stack_and_split_their_work(pack):
    # A's 3,000 mm of weld sits at x 1,000 of A, B's 2,000 mm at x 3,000 of B. Stacked (the only
    # way both fit), each turned 0° or 180°: A's weld at world x 1,000 or 3,000, B's likewise.
    # Both in one zone: 5,000 mm on one robot; apart: 3,000 / 2,000 mm, cycle 3,000 mm = 600 s.
    p = FloorProblem(floor=Rect(0, 0, 4000, 4000),
                     blocks=(BlockToPack("A", rect(4000, 2000), (WeldPiece(1000, 1000, 3000),)),
                             BlockToPack("B", rect(4000, 2000), (WeldPiece(3000, 1000, 2000),))),
                     zones=(RobotZone("R1", 0, 2000), RobotZone("R2", 2000, 4000)), grid_mm=100)
    lay = pack(p)
    assert lay.not_fit == {}
    assert lay.utilisation_pct == 100.0
    assert sorted(lay.weld_mm_by_robot.values()) == [2000.0, 3000.0]
    assert lay.cycle_s == 600.0
    assert sorted(bounds(p, lay, n) for n in "AB") == [(0, 0, 4000, 2000), (0, 2000, 4000, 4000)]
    assert {lay.poses[n].rz_deg for n in "AB"} <= {0.0, 180.0}
    assert overlaps_found(p, lay) == []


@pytest.mark.parametrize("pack", PACKERS)
def test_two_2x4_blocks_on_an_8x2_floor_must_turn(pack):
    p = FloorProblem(floor=Rect(0, 0, 8000, 2000),
                     blocks=(BlockToPack("A", rect(2000, 4000), uniform_welds(2000, 4000, 1000)),
                             BlockToPack("B", rect(2000, 4000), uniform_welds(2000, 4000, 1000))),
                     zones=(RobotZone("R1", 0, 4000), RobotZone("R2", 4000, 8000)), grid_mm=100)
    lay = pack(p)
    assert lay.not_fit == {}
    assert {lay.poses[n].rz_deg for n in "AB"} <= {90.0, 270.0}
    # the robots' work balanced: one block in each zone, 1,000 mm each, 200 s
    assert lay.weld_mm_by_robot == {"R1": 1000.0, "R2": 1000.0}
    assert lay.cycle_s == 200.0
    assert overlaps_found(p, lay) == []


def balance_problem():
    # Floor 12,000 × 2,000 mm, filled exactly by A (6,000 wide, 6,000 mm of weld), B and C
    # (3,000 wide; 6,000 and 2,000 mm), all 2,000 tall, weld spread evenly along x: no block
    # can turn by 90°, every order has the same area and compactness; only the balance differs.
    # Zones R1 [0, 4,500), R2 [4,500, 12,000]. Per order (R1, R2) mm:
    #   A B C (4500, 10000)  A C B (4500, 9500)  B A C (7500, 6500)
    #   B C A (7000, 7000)   C A B (3500, 10500) C B A (5000, 9000)
    # e.g. B C A: B's 6,000 in R1; C [3,000, 6,000): half in R1 (1,000), half in R2; A in R2.
    return FloorProblem(floor=Rect(0, 0, 12000, 2000),
                        blocks=(BlockToPack("A", rect(6000, 2000), uniform_welds(6000, 2000, 6000)),
                                BlockToPack("B", rect(3000, 2000), uniform_welds(3000, 2000, 6000)),
                                BlockToPack("C", rect(3000, 2000), uniform_welds(3000, 2000, 2000))),
                        zones=(RobotZone("R1", 0, 4500), RobotZone("R2", 4500, 12000)), grid_mm=100)


@pytest.mark.parametrize("pack", PACKERS)
def test_only_the_balance_decides_the_order_along_x(pack):
    p = balance_problem()
    lay = pack(p)
    order = sorted("ABC", key=lambda n: bounds(p, lay, n)[0])
    assert order == ["B", "C", "A"]
    assert lay.weld_mm_by_robot == {"R1": pytest.approx(7000.0), "R2": pytest.approx(7000.0)}
    assert lay.cycle_s == pytest.approx(1400.0)
    assert lay.utilisation_pct == 100.0


@pytest.mark.parametrize("pack", PACKERS)
def test_keep_out_respected_and_margin_makes_a_block_not_fit(pack):
    # A keep-out across the floor at x 2,000..3,000 leaves 2,000 and 3,000 mm: B (2,000 square)
    # goes left, A (3,000 × 2,000) right.
    zones = (RobotZone("R1", 0, 6000),)
    blocks = (BlockToPack("A", rect(3000, 2000), uniform_welds(3000, 2000, 900)),
              BlockToPack("B", rect(2000, 2000), uniform_welds(2000, 2000, 400)))
    ko = (Rect(2000, 0, 3000, 2000, "crane rail"),)
    p = FloorProblem(floor=Rect(0, 0, 6000, 2000), keep_outs=ko, blocks=blocks, zones=zones, grid_mm=100)
    lay = pack(p)
    assert lay.not_fit == {}
    assert bounds(p, lay, "A") == (3000, 0, 6000, 2000)
    assert bounds(p, lay, "B") == (0, 0, 2000, 2000)
    assert overlaps_found(p, lay) == []
    # usable floor 12 - 2 = 10 m², footprints 6 + 4 m²
    assert lay.utilisation_pct == 100.0
    # 100 mm margin: left of the rail 1,900 mm are left, right of it 2,900: B fits right, A nowhere
    p2 = FloorProblem(floor=Rect(0, 0, 6000, 2000), keep_outs=ko, blocks=blocks, zones=zones, grid_mm=100,
                      margin_mm=100)
    lay2 = pack(p2)
    assert list(lay2.poses) == ["B"]
    assert bounds(p2, lay2, "B")[0] >= 3100
    assert lay2.not_fit == {"A": "no free place of 3000 × 2000 mm between the keep-outs"}
    assert lay2.utilisation_pct == 40.0


def test_a_block_too_big_does_not_fit_with_its_reason():
    p = FloorProblem(floor=Rect(0, 0, 5000, 3000),
                     blocks=(BlockToPack("BIG", rect(6000, 3500)), BlockToPack("S", rect(1000, 1000))),
                     zones=(RobotZone("R1", 0, 5000),), grid_mm=100)
    for lay in (pack_floor(p), pack_floor_exact(p)):
        assert lay.not_fit == {"BIG": "its footprint (6000 × 3500 mm at its best rotation) is larger than the floor "
                                      "(5000 × 3000 mm)"}
        assert list(lay.poses) == ["S"]
        assert lay.utilisation_pct == pytest.approx(100 * 1e6 / 15e6, abs=1e-3)


def test_a_fixed_block_keeps_its_pose_and_the_others_pack_around_it():
    fixed = Pose(2000.0, 0.0, 0.0)
    p = FloorProblem(floor=Rect(0, 0, 6000, 2000),
                     blocks=(BlockToPack("F", rect(2000, 2000), uniform_welds(2000, 2000, 1000), fixed=fixed),
                             BlockToPack("A", rect(2000, 2000), uniform_welds(2000, 2000, 1000)),
                             BlockToPack("B", rect(2000, 2000), uniform_welds(2000, 2000, 1000))),
                     zones=(RobotZone("R1", 0, 3000), RobotZone("R2", 3000, 6000)), grid_mm=100)
    for lay in (pack_floor(p), pack_floor_exact(p)):
        assert lay.poses["F"] == fixed
        assert sorted(bounds(p, lay, n)[0] for n in "AB") == [0, 4000]
        # F straddles the border at 3,000: half its weld each side; A left, B right (or swapped)
        assert lay.weld_mm_by_robot == {"R1": 1500.0, "R2": 1500.0}
        assert overlaps_found(p, lay) == []


def test_free_rotation_turns_a_skewed_block_square_to_the_axes():
    # a 4,000 × 1,000 rectangle drawn at 30°: free rotation finds the 4,000 × 1,000 box
    import math

    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    poly = tuple((c * x - s * y, s * x + c * y) for x, y in rect(4000, 1000))
    p = FloorProblem(floor=Rect(0, 0, 4000, 1000), blocks=(BlockToPack("S", poly),),
                     zones=(RobotZone("R1", 0, 4000),), grid_mm=10, rotation="free")
    lay = pack_floor(p)
    assert lay.not_fit == {}
    assert lay.poses["S"].rz_deg in (330.0, 150.0)
    assert overlaps_found(p, lay) == []
    steps = FloorProblem(floor=p.floor, blocks=p.blocks, zones=p.zones, grid_mm=10)
    assert list(pack_floor(steps).not_fit) == ["S"]


def test_exact_is_never_worse_and_the_gap_is_reported():
    # four blocks on 12 × 3 m with a pillar, three zones, 200 mm margin
    blocks = tuple(BlockToPack(n, rect(w, h), (WeldPiece(w / 4, h / 2, v), WeldPiece(0.9 * w, h / 2, v / 2)))
                   for n, w, h, v in [("A", 3000, 2000, 4000), ("B", 4000, 1500, 3000), ("C", 2500, 2500, 5000),
                                      ("D", 3000, 1000, 1000)])
    p = FloorProblem(floor=Rect(0, 0, 12000, 3000), keep_outs=(Rect(5000, 0, 6000, 1000, "pillar"),), blocks=blocks,
                     zones=(RobotZone("R1", 0, 4000), RobotZone("R2", 4000, 8000), RobotZone("R3", 8000, 12000)),
                     grid_mm=100, margin_mm=200)
    arr = arrange_floor(p, exact="auto")
    assert arr.exact is not None and arr.exact.status == "optimal"
    assert arr.exact.score() <= arr.heuristic.score()
    assert overlaps_found(p, arr.exact) == [] and overlaps_found(p, arr.heuristic) == []
    # the total weld is 19,500 mm: no robot can have less than a third, and the exact packer
    # gets within one piece of it
    assert sum(arr.exact.weld_mm_by_robot.values()) == 19500.0
    assert 6500.0 <= max(arr.exact.weld_mm_by_robot.values()) <= 7500.0
    gap = arr.gap
    assert gap is not None
    h, e = arr.heuristic.cycle_s, arr.exact.cycle_s
    assert gap.cycle_pct == pytest.approx(100 * (h - e) / e, abs=1e-3) and gap.cycle_pct >= 0
    assert gap.utilisation_pts == pytest.approx(arr.exact.utilisation_pct - arr.heuristic.utilisation_pct, abs=1e-3)
    assert arr.layout.score() == min(arr.exact.score(), arr.heuristic.score())
    # the weld spread evenly: 19,500 mm / 3 robots / 5 mm/s = 1,300 s, no layout is below it
    assert arr.cycle_lower_bound_s == 1300.0 <= arr.exact.cycle_s
    # off: no exact run
    assert arrange_floor(p, exact="off").exact is None


def test_the_balanced_order_meets_the_lower_bound():
    # 14,000 mm over two robots at 5 mm/s: 1,400 s, which B C A reaches
    arr = arrange_floor(balance_problem())
    assert arr.cycle_lower_bound_s == 1400.0 == arr.layout.cycle_s
    assert arr.gap is not None and arr.gap.cycle_pct == 0.0 and arr.exact.status == "optimal"


def test_the_same_problem_and_seed_give_the_same_layout():
    p = balance_problem()
    a, b = pack_floor(p, seed=3), pack_floor(p, seed=3)
    assert a.poses == b.poses and a.weld_mm_by_robot == b.weld_mm_by_robot


def test_bad_problem_values_are_refused():
    with pytest.raises(ValueError, match="multiple of grid_mm"):
        FloorProblem(floor=Rect(0, 0, 1, 1), blocks=(), zones=(), grid_mm=100, margin_mm=150)


@pytest.mark.parametrize("pack", PACKERS)
def test_weld_outside_every_zone_is_avoided(pack):
    # the gantry reaches x 0..4,000 of an 8,000 mm floor: a 4,000 mm block must lie at x 0 to be
    # welded whole; its neighbour without weld goes to the far end
    p = FloorProblem(floor=Rect(0, 0, 8000, 2000),
                     blocks=(BlockToPack("W", rect(4000, 2000), uniform_welds(4000, 2000, 4000)),
                             BlockToPack("E", rect(2000, 2000))),
                     zones=(RobotZone("R1", 0, 4000),), grid_mm=100)
    lay = pack(p)
    assert bounds(p, lay, "W") == (0, 0, 4000, 2000)
    assert lay.weld_mm_by_robot == {"R1": 4000.0} and lay.unreached_mm == 0.0
    assert bounds(p, lay, "E")[0] >= 4000
