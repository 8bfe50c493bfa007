"""Clearances per body in the collision sweep: what measuring every sample with fcl
reports, the distances in the report, and the single-configuration query."""

from __future__ import annotations

import fcl
import numpy as np
import pytest

from olp_core.check.clearance_query import path_violations, violations_at
from olp_core.check.sweep import sweep_issues
from olp_core.collision.clearance import Clearances
from tests.test_check_sweep import _colliding_program, _plate, _world


def _brute_force(world, q, mask, names):
    """(kind, a, b) -> [(first, last, min distance mm, required mm)]: every sample, every
    geometry against every plate with fcl (distance below the clearance, or collide where
    the clearance is 0); ranges split where the contact mask changes."""
    rg = world._robots["R1"]
    clr = world.geometry_clearances_m("R1")
    hits: dict[tuple, dict[int, float]] = {}
    for k, row in enumerate(q):
        world.place("R1", row, names)
        for i, obj in enumerate(rg.objects):
            if i == rg.tip and mask[k]:
                continue
            for p, plate in enumerate(world._plates):
                key = ("block", rg.labels[i], f"plate {world.plate_names[p]}")
                if clr[i] > 0:
                    d = fcl.distance(obj, plate, fcl.DistanceRequest(), fcl.DistanceResult())
                    if d < clr[i]:
                        hits.setdefault(key, {})
                        hits[key][k] = min(hits[key].get(k, np.inf), max(0.0, d) * 1000.0)
                else:
                    res = fcl.CollisionResult()
                    if fcl.collide(obj, plate, fcl.CollisionRequest(), res) and res.contacts:
                        hits.setdefault(key, {})[k] = 0.0
    out = {}
    for key, ks in hits.items():
        runs, cur = [], None
        for k in sorted(ks):
            if cur and k == cur[1] + 1 and mask[k] == mask[cur[1]]:
                cur = [cur[0], k, min(cur[2], ks[k])]
            else:
                if cur:
                    runs.append(tuple(cur))
                cur = [k, k, ks[k]]
        runs.append(tuple(cur))
        need = 1000.0 * float(clr[[i for i, lab in enumerate(rg.labels) if lab == key[1]][0]])
        out[key] = [(a, b, round(d, 6), need) for a, b, d in runs]
    return out


def _program_with(clearances):
    _, traj, labels = _colliding_program()
    world, _ = _world(_plate("post", (20.0, 20.0, 2000.0), (900.0, 0.0, 0.0)),
                      _plate("table", (400.0, 600.0, 20.0), (900.0, 0.0, -310.0)),
                      _plate("far", (50.0, 50.0, 50.0), (0.0, 3000.0, 0.0)), clearance_mm=clearances)
    return world, traj, labels


def test_default_clearances_of_the_fanuc_bodies():
    world, _, _ = _program_with(Clearances())
    rg = world._robots["R1"]
    by_label: dict[str, list[float]] = {}
    for lab, need in zip(rg.labels, (1000.0 * world.geometry_clearances_m("R1")).round(6).tolist()):
        by_label.setdefault(lab, []).append(need)
    # the torch link: its body and gooseneck are torch body (10 mm), its gas nozzle (the
    # Ø18 cylinder within the stick-out plus the nozzle's length of the TCP) gas nozzle (3 mm)
    assert by_label == {"R1/base_link": [25.0], "R1/link_1": [25.0, 25.0], "R1/link_2": [25.0],
                        "R1/link_3": [25.0], "R1/link_4": [25.0], "R1/link_5": [25.0], "R1/link_6": [25.0],
                        "R1/torch": [10.0, 10.0, 3.0], "R1/torch_tip": [0.0], "R1/torch_nozzle": [3.0],
                        "R1/torch_neck": [10.0]}
    assert Clearances.model_validate(0).is_contact_only
    assert Clearances(links={"link_6": 15.0}).of_link("link_6", True) == 15.0
    with pytest.raises(ValueError):
        Clearances(links={"link_6": -1.0})


def test_path_violations_are_what_measuring_every_sample_reports():
    world, traj, _ = _program_with(Clearances())
    q = np.asarray(traj.positions[::2], float)  # every other sample: 1501 configurations
    mask = np.isin(np.asarray(traj.line[::2]), [3, 5])
    found = path_violations(world, "R1", q, mask, joint_names=traj.joint_names)
    got: dict[tuple, list] = {}
    for v in found:
        got.setdefault((v.kind, v.a, v.b), []).append((v.first, v.last, round(v.distance_mm, 6), v.required_mm))
    assert got == _brute_force(world, q, mask, list(traj.joint_names))
    # clearance violations that never touch: the arm passes the table nearer than 25 mm
    near = [v for v in found if not v.touching]
    assert near and all(0.0 < v.distance_mm < v.required_mm for v in near)
    assert "is " in near[0].detail and "mm from plate" in near[0].detail


def test_clearance_issues_name_distance_and_required_clearance():
    world, traj, labels = _program_with(Clearances())
    issues = sweep_issues(world, traj, labels, {3, 5})
    reasons = {i.reason for i in issues}
    assert reasons == {"collision", "clearance"}
    clear = [i for i in issues if i.reason == "clearance"]
    assert all(" mm from plate " in i.detail and "(needs " in i.detail for i in clear)
    # a clearance violation starts no later than the contact it precedes
    contact, _, _ = _program_with(0.0)
    first_touch = {i.detail.split(" from t=")[0]: i for i in sweep_issues(contact, traj, labels, {3, 5})}
    assert len(issues) > len(first_touch)


def test_one_configuration_query_measures_the_distance():
    # the FANUC arm straight, a wall 1 m away in +x, moved until link 6 is ~12 mm from it
    world, _ = _world(_plate("wall", (20.0, 2000.0, 2000.0), (3000.0, 0.0, 0.0)), clearance_mm=Clearances())
    rg = world._robots["R1"]
    q = np.array([0.0, 0.0, -30.0, 0.0, -60.0, 0.0])
    best = None
    for x in np.arange(700.0, 1400.0, 1.0):
        w2, _ = _world(_plate("wall", (20.0, 2000.0, 2000.0), (x, 0.0, 0.0)), clearance_mm=Clearances())
        w2.place("R1", q)
        d = min(fcl.distance(o, w2._plates[0], fcl.DistanceRequest(), fcl.DistanceResult())
                for i, o in enumerate(w2._robots["R1"].objects) if i != w2._robots["R1"].tip)
        if 0.010 < d < 0.015:
            best = (w2, d)
            break
    assert best is not None
    w2, d = best
    found = violations_at(w2, "R1", q, tip_may_touch=True)
    assert found and min(v.distance_mm for v in found) == pytest.approx(1000.0 * d, abs=1e-9)
    assert all(v.first == v.last == 0 for v in found)
    assert violations_at(world, "R1", q) == [] and rg is not None


@pytest.mark.parametrize("clearances", [Clearances(), Clearances.contact_only()])
def test_one_configuration_is_a_path_of_one_sample(clearances):
    _, traj, _ = _colliding_program()
    world, _ = _world(_plate("post", (20.0, 20.0, 2000.0), (900.0, 0.0, 0.0)),
                      _plate("table", (400.0, 600.0, 20.0), (900.0, 0.0, -310.0)), self_collision=True,
                      clearance_mm=clearances)
    names = list(traj.joint_names)
    seen = 0
    for k in range(0, len(traj.positions), 40):
        for tip in (True, False):
            one = violations_at(world, "R1", traj.positions[k], tip_may_touch=tip, joint_names=names)
            path = path_violations(world, "R1", traj.positions[k:k + 1], [tip], joint_names=names)
            assert sorted(one, key=str) == sorted(path, key=str)
            seen += len(one)
    assert seen > 100


def test_the_public_probe_answers_as_the_checker_world():
    from olp_core.domain.block import Block, BlockGeometry
    from olp_core.domain.cell import Placement
    from olp_core.plugins import load_plugins
    from olp_core.simulate import clearance_issues_at, collision_probe, path_clearance

    plates = [_plate("post", (20.0, 20.0, 2000.0), (900.0, 0.0, 0.0)),
              _plate("table", (400.0, 600.0, 20.0), (900.0, 0.0, -310.0))]
    _, traj, _ = _colliding_program()
    world, _ = _world(*plates, self_collision=True, clearance_mm=Clearances())
    model = load_plugins().registry.get("robot_model", "fanuc_m6ib").impl()
    probe = collision_probe("R1", model, None, Block(name="b", geometry=BlockGeometry(meshes=plates)), Placement(),
                            tip_tolerance_mm=2.0)
    q = np.asarray(traj.positions[::3])
    mask = np.isin(np.asarray(traj.line[::3]), [3, 5])
    got = path_clearance(probe, "R1", q, mask)
    assert got == path_violations(world, "R1", q, mask) and len(got) > 20
    k = got[0].first
    assert clearance_issues_at(probe, "R1", q[k], tip_may_touch=bool(mask[k])) == \
        violations_at(world, "R1", q[k], tip_may_touch=bool(mask[k]))
    issues = probe.issues_at(q[k])
    assert issues and {i.reason for i in issues} <= {"collision", "self_collision", "clearance"}


def test_the_nozzle_keeps_its_sensing_clearance_on_touch_lines():
    # a touch search ends with the wire on the plate, the nozzle's rim a few mm off it: on the
    # lines labelled "touch" the nozzle keeps gas_nozzle_sensing, every other body its clearance
    world, traj, labels = _program_with(Clearances(gas_nozzle=60.0, gas_nozzle_sensing=0.0))
    sensing = dict(zip(world._robots["R1"].labels, (1000.0 * world.geometry_clearances_m("R1", sensing=True)).tolist()))
    assert sensing["R1/torch_nozzle"] == 0.0 and sensing["R1/link_6"] == 25.0 and sensing["R1/torch_neck"] == 10.0
    off = sweep_issues(world, traj, labels, set())
    on = sweep_issues(world, traj, {ln: (lab[0], "touch") for ln, lab in labels.items()}, set())

    def nozzle(issues):
        return [i.detail for i in issues if i.detail.startswith("R1/torch_nozzle is")]

    def others(issues):  # the torch link carries a nozzle cylinder too: its runs mix both clearances
        return [i.detail for i in issues if not i.detail.startswith(("R1/torch_nozzle", "R1/torch "))]

    assert nozzle(off) and not nozzle(on)
    assert others(on) == others(off)


@pytest.mark.parametrize("clearances", [Clearances(), Clearances.contact_only()])
def test_configurations_proven_free_are_free_and_the_others_are_left_to_the_query(clearances):
    from olp_core.simulate import clearance_issues_at, configurations_proven_free

    _, traj, _ = _colliding_program()
    world, _ = _world(_plate("post", (20.0, 20.0, 2000.0), (900.0, 0.0, 0.0)),
                      _plate("table", (400.0, 600.0, 20.0), (900.0, 0.0, -310.0)), self_collision=True,
                      clearance_mm=clearances)
    q = np.asarray(traj.positions[::5], float)
    for tip in (None, True, False):
        for sensing in (False, True):
            free = configurations_proven_free(world, "R1", q, tip_may_touch=tip, sensing=sensing)
            assert free.shape == (len(q),) and free.dtype == bool
            found = [clearance_issues_at(world, "R1", row, tip_may_touch=tip, sensing=sensing) for row in q]
            assert not any(found[k] for k in np.nonzero(free)[0])  # proven free: the query finds nothing
            violated = sum(1 for f in found if f)
            assert violated > 50 and 0 < int(free.sum()) < len(q) - violated  # the rest: left to the query
    # no plates: only the self pairs are bounded
    bare, _ = _world(self_collision=True, clearance_mm=clearances)
    assert configurations_proven_free(bare, "R1", q).sum() > 0
    assert configurations_proven_free(world, "R1", q[:0]).shape == (0,)
