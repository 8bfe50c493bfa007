"""The ``ga``/``sa`` sequencers inside a run: zones, balance, pictures, errors."""

import numpy as np
import pytest

from olp_core.context import StageContext
from olp_core.domain import Cell, Gantry, GeometryClass, RobotMount, Seam, SeamSet, TeachingPoint, Zone
from olp_core.errors import UserInputError
from olp_core.sequencing.costs import travel_mm
from olp_ga.sequencers import SEQUENCERS, GaSequencer, SaSequencer


def _tp(role, xyz, joints=None):
    return TeachingPoint(role=role, position=tuple(map(float, xyz)), rpy_deg=(180.0, 0.0, 0.0), joints_deg=joints)


def seam(i, a, b, joints=None):
    length = float(np.linalg.norm(np.subtract(b, a)))
    pts = [_tp("start", a), _tp("end", b)] if length > 0 else [_tp("start", a, joints)]
    return Seam(id=f"S{i}", joint="J", position="H", geometry_class=GeometryClass.HORIZONTAL_LINE if length > 0
                else GeometryClass.SPOT, length_mm=length, thickness_mm=10.0, torch=(0.0, 0.0, -1.0),
                points=pts, approach=_tp("approach", a), retreat=_tp("retreat", b))


def random_seams(n, seed=0, x_max=9000.0):
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        a = np.r_[rng.uniform(100, x_max - 100), rng.uniform(0, 3000), 0.0]
        d = rng.normal(size=2)
        d = d / np.linalg.norm(d) * rng.uniform(100, 600)
        b = a + np.r_[d, 0.0]
        b[0] = min(max(b[0], 0.0), x_max)
        out.append(seam(i, a, b))
    return SeamSet(block="test", classifier="test", seams=out)


def cell3():
    return Cell(gantry=Gantry(span_x_mm=(0.0, 9000.0)), robots=[
        RobotMount(name=f"R{i + 1}", model="m", gantry=True, zone=Zone(x_min_mm=3000.0 * i, x_max_mm=3000.0 * (i + 1)))
        for i in range(3)])


def test_registered_names():
    assert SEQUENCERS == {"ga": GaSequencer, "sa": SaSequencer}


def test_one_robot_sequence_details_and_pictures(tmp_path):
    seams = random_seams(25, seed=1)
    ctx = StageContext(cell=Cell(robots=[RobotMount(name="R1", model="m")]), out_dir=tmp_path, seed=4)
    seq = GaSequencer(GaSequencer.Options(path="open")).sequence(seams, ctx)
    r = seq.robots[0]
    assert sorted(v.seam for v in r.visits) == sorted(s.id for s in seams.seams)
    assert r.travel_mm == pytest.approx(travel_mm(r.visits, seams.by_id()))
    assert seq.cost == pytest.approx(r.travel_mm)
    d = seq.details
    assert d["optimal"] is True  # 50 endpoints + Z: certified by the exact solver
    assert set(d["convergence"]) == {"best", "mean"} and d["convergence"]["best"]
    for p in d["pictures"]:
        assert (tmp_path / p).stat().st_size > 1000
    as_read = travel_mm([type(r.visits[0])(seam=s.id) for s in seams.seams], seams.by_id())
    assert r.travel_mm < as_read
    again = GaSequencer(GaSequencer.Options(path="open", pictures=False)).sequence(
        seams, StageContext(cell=ctx.cell, out_dir=tmp_path / "b", seed=4))
    assert [v.model_dump() for v in again.robots[0].visits] == [v.model_dump() for v in r.visits]


def test_three_robots_zones_never_overlap_and_balance(tmp_path):
    # uneven: most seams in the first zone near the separation layer
    rng = np.random.default_rng(3)
    seams = []
    for i in range(30):
        x = rng.uniform(1500, 3900) if i < 20 else rng.uniform(4000, 8800)
        a = (x, rng.uniform(0, 3000), 0.0)
        seams.append(seam(i, a, (x + 50.0, a[1] + 300.0, 0.0)))
    ss = SeamSet(block="b", classifier="c", seams=seams)
    ctx = StageContext(cell=cell3(), out_dir=tmp_path, seed=1)
    seq = GaSequencer(GaSequencer.Options(transfer_mm=1000.0)).sequence(ss, ctx)
    by_id = ss.by_id()
    ext = []
    for r in seq.robots:
        xs = [p.position[0] for v in r.visits for p in by_id[v.seam].points]
        if xs:
            ext.append((min(xs), max(xs)))
        zone = ctx.cell.robot(r.robot).zone
        for v in r.visits:  # within its zone widened by transfer_mm
            mid = 0.5 * sum(p.position[0] for p in by_id[v.seam].points)
            assert zone.x_min_mm - 1000.0 <= mid <= zone.x_max_mm + 1000.0
    assert all(a[1] <= b[0] for a, b in zip(ext, ext[1:]))  # working extents in zone order, disjoint
    welds = [r.weld_mm for r in seq.robots]
    zone_welds = [sum(s.length_mm for s in seams if 3000 * i <= s.points[0].position[0] + 25 < 3000 * (i + 1))
                  for i in range(3)]
    assert max(welds) < max(zone_welds)  # balancing moved work out of the crowded zone
    d = seq.details
    assert d["allotment"]["balanced"] and d["allotment"]["moved"] > 0
    assert d["makespan_mm"] == pytest.approx(max(r.weld_mm + r.travel_mm for r in seq.robots))
    assert d["single_robot_travel_mm"] > d["multi_robot_max_travel_mm"]


def test_paper_mode_three_robots(tmp_path):
    ss = random_seams(18, seed=5)
    ctx = StageContext(cell=cell3(), out_dir=tmp_path, seed=2)
    opts = GaSequencer.Options(mode="paper", population=40, generations=30, repeat=15, compare_single_robot=False)
    seq = GaSequencer(opts).sequence(ss, ctx)
    ids = sorted(v.seam for r in seq.robots for v in r.visits)
    assert ids == sorted(s.id for s in ss.seams)
    by_id = ss.by_id()
    for r in seq.robots:
        zone = ctx.cell.robot(r.robot).zone
        for v in r.visits:
            mid = 0.5 * sum(p.position[0] for p in by_id[v.seam].points)
            assert zone.x_min_mm - 1000.0 <= mid <= zone.x_max_mm + 1000.0
    conv = seq.details["convergence"]["best"]
    assert conv[-1] <= conv[0]


def test_joint_metric_needs_joints(tmp_path):
    ctx = StageContext(cell=Cell(robots=[RobotMount(name="R1", model="m")]), out_dir=tmp_path)
    with pytest.raises(UserInputError, match="metric l1 needs joint configurations"):
        GaSequencer(GaSequencer.Options(metric="l1")).sequence(random_seams(5), ctx)


def test_spot_tasks_with_joints_l1(tmp_path):
    q = [[0, 0, 0], [10, 0, 0], [5, 0, 0], [20, 0, 0]]
    ss = SeamSet(block="b", classifier="c", seams=[seam(i, (i, 0, 0), (i, 0, 0), joints=q[i]) for i in range(4)])
    ctx = StageContext(cell=Cell(robots=[RobotMount(name="R1", model="m")]), out_dir=tmp_path)
    seq = SaSequencer(SaSequencer.Options(metric="l1", chain_length=200, max_chains=40,
                                          pictures=False)).sequence(ss, ctx)
    assert seq.cost == pytest.approx(20.0) and seq.metric == "l1"
