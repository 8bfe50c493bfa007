"""Exact solvers: Held–Karp vs brute force, the ILP, seed 2's Table II certified."""

import itertools
import time
from importlib import resources

import numpy as np
import pytest

from olp_ga.exact import brute_force_tour, held_karp_tour, ilp_tour
from olp_ga.metrics import joint_l1_matrix
from olp_ga.problem import TaskProblem, node_model, order_cost, tasks_from_tour
from olp_ga.solve import solve_tasks


def _dist(p):
    return np.sqrt(((p[:, None] - p[None]) ** 2).sum(-1))


def table2():
    path = resources.files("olp_ga") / "data" / "seed2_table2.csv"
    return np.loadtxt(str(path), delimiter=",", comments="#", skiprows=2)[:, 1:]


@pytest.mark.parametrize("closed,start", [(False, None), (False, 3), (True, None), (True, 5)])
def test_held_karp_matches_brute_force_on_8_points(closed, start):
    rng = np.random.default_rng(11)
    for _ in range(2):
        pr = TaskProblem.from_points(_dist(rng.uniform(0, 1000, (8, 2))), closed=closed, start=start)
        nm = node_model(pr)
        _, c_bf = brute_force_tour(nm)
        t, c_hk = held_karp_tour(nm)
        assert c_hk == pytest.approx(c_bf, rel=1e-12)
        order, rev = tasks_from_tour(nm, t)
        assert sorted(order) == list(range(8))
        assert order_cost(pr, order, rev) == pytest.approx(c_bf, rel=1e-12)
        if start is not None:
            assert order[0] == start
        # brute force over task orders directly (no node model)
        perms = itertools.permutations(range(8)) if start is None else (
            (start,) + p for p in itertools.permutations([i for i in range(8) if i != start]))
        assert min(order_cost(pr, p) for p in perms) == pytest.approx(c_bf, rel=1e-12)


def test_ilp_matches_held_karp():
    rng = np.random.default_rng(5)
    for closed in (False, True):
        pr = TaskProblem.from_points(_dist(rng.uniform(0, 500, (11, 3))), closed=closed)
        nm = node_model(pr)
        _, c_hk = held_karp_tour(nm)
        t, c, proven = ilp_tour(nm)
        assert proven and c == pytest.approx(c_hk, rel=1e-9)


def test_seam_directions_exact_vs_brute_force():
    rng = np.random.default_rng(2)
    for closed in (False, True):
        ends = rng.uniform(0, 100, (10, 2))  # 5 seams: (start, end) = rows (2i, 2i+1)
        pr = TaskProblem.from_seams(_dist(ends), closed=closed)
        best = min(order_cost(pr, p, d) for p in itertools.permutations(range(5))
                   for d in itertools.product([False, True], repeat=5))
        nm = node_model(pr)
        t, c = held_karp_tour(nm)
        o, r = tasks_from_tour(nm, t)
        assert order_cost(pr, o, r) == pytest.approx(best, rel=1e-12)
        t2, c2, proven = ilp_tour(nm)
        assert proven and c2 == pytest.approx(best, rel=1e-9)


def test_table2_paper_order_cost_and_certified_optimum():
    q = table2()
    assert q.shape == (21, 6)
    pr = TaskProblem.from_points(joint_l1_matrix(q))
    # eq. 5 along the paper's order (open path): hand-summed from Table II
    assert order_cost(pr, range(21)) == pytest.approx(182.097, abs=1e-9)
    t0 = time.perf_counter()
    tour, cost, proven = ilp_tour(node_model(pr), time_limit_s=30)
    assert time.perf_counter() - t0 < 30
    assert proven
    assert cost == pytest.approx(154.645, abs=1e-9)
    sol = solve_tasks(pr, mode="default", seed=0)
    assert sol.optimal and sol.cost == pytest.approx(154.645, abs=1e-9)
