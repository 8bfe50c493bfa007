"""Default mode beyond a robot's seams: the large-instance settings on instances with a known optimum."""

import numpy as np
import pytest

from olp_ga.clusters import _first_k_stable
from olp_ga.memetic import search_settings
from olp_ga.problem import TaskProblem, order_cost
from olp_ga.solve import solve_tasks


def _dist(p):
    return np.sqrt(((p[:, None] - p[None]) ** 2).sum(-1))


def test_first_k_matches_a_stable_argsort_with_ties_and_infinities():
    rng = np.random.default_rng(3)
    D = np.round(rng.uniform(0, 40, (700, 700)))  # many ties
    D[rng.random(D.shape) < 0.02] = np.inf
    D[5, :] = np.inf  # a row with fewer finite entries than k
    D[5, :3] = 1.0
    for k in (1, 8, 12):
        assert np.array_equal(_first_k_stable(D, k), np.argsort(D, axis=1, kind="stable")[:, :k])


def test_settings_change_with_the_number_of_clusters():
    small, large = search_settings(150), search_settings(1001)
    assert small["population"] == 6 and small["kicks"] == 100 and small["max_kicks"] == 60_000
    assert large["population"] == 3 and large["kicks"] == 1001 and large["max_kicks"] == 100_100
    assert small["crossover_rate"] == 0.3 and large["crossover_rate"] == 1.0


def test_a_grid_of_300_points_gets_its_optimal_open_path():
    # a 20 x 15 grid, 50 mm pitch, rows shuffled: every open path has 299 edges of at
    # least 50 mm, and the serpentine has exactly that
    g = np.array([(x, y) for x in range(20) for y in range(15)], float) * 50.0
    g = g[np.random.default_rng(1).permutation(len(g))]
    problem = TaskProblem.from_points(_dist(g))
    s = solve_tasks(problem, mode="default", seed=2)
    assert s.method == "memetic-ga" and sorted(s.order) == list(range(300))
    assert s.cost == pytest.approx(299 * 50.0, rel=1e-9)
    again = solve_tasks(problem, mode="default", seed=2)
    assert again.order == s.order and again.reversed == s.reversed


def test_rows_of_250_seams_get_the_serpentine_with_its_directions():
    # 10 rows of 25 seams (300 mm long, 100 mm apart), rows 200 mm apart; every seam is
    # stored in a random direction and the seams in a random order. A move between rows
    # costs at least 200 mm, one within a row at least 100 mm: the serpentine's
    # 9 * 200 + 240 * 100 mm is optimal.
    rng = np.random.default_rng(7)
    ends = []
    for r in range(10):
        for i in range(25):
            a, b = np.array([400.0 * i, 200.0 * r]), np.array([400.0 * i + 300.0, 200.0 * r])
            ends.append((a, b) if rng.random() < 0.5 else (b, a))
    perm = rng.permutation(len(ends))
    E = _dist(np.asarray([p for j in perm for p in ends[j]]))
    problem = TaskProblem.from_seams(E)
    s = solve_tasks(problem, mode="default", seed=0)
    assert s.method == "memetic-ga"
    assert s.cost == pytest.approx(9 * 200.0 + 240 * 100.0, rel=1e-9)
    assert order_cost(problem, s.order, s.reversed) == pytest.approx(s.cost)


def test_a_time_limit_on_1000_seams_returns_a_whole_order_no_dearer_than_the_first():
    rng = np.random.default_rng(4)
    ends = []
    for _ in range(1000):
        a = rng.uniform(0, 10000, 2)
        d = rng.normal(size=2)
        ends += [a, a + d / np.linalg.norm(d) * rng.uniform(100, 800)]
    problem = TaskProblem.from_seams(_dist(np.asarray(ends)))
    s = solve_tasks(problem, mode="default", seed=0, time_limit_s=1.0)
    assert s.stopped_by_time_limit and sorted(s.order) == list(range(1000))
    assert s.cost == pytest.approx(order_cost(problem, s.order, s.reversed))
    assert s.cost <= s.best[0] + 1e-6 and s.seconds < 15
