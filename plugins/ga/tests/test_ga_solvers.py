"""Memetic GA, paper GA, SA: direction choice, variants, determinism, quality."""

import numpy as np
import pytest

from olp_ga.anneal import AnnealSettings
from olp_ga.metrics import joint_move_time_s, joint_time_matrix, cost_matrix
from olp_ga.paper import PaperSettings
from olp_ga.problem import TaskProblem, node_model, order_cost, tour_is_feasible
from olp_ga.memetic import memetic_tour
from olp_ga.exact import ilp_tour
from olp_ga.solve import solve_tasks


def _dist(p):
    return np.sqrt(((p[:, None] - p[None]) ** 2).sum(-1))


def _line_seams():
    # seam A (0,0)->(10,0); B (20,0)->(11,0); C (30,0)->(21,0): best is A fwd, B rev, C rev, travel 2
    ends = np.array([[0, 0], [10, 0], [20, 0], [11, 0], [30, 0], [21, 0]], float)
    return TaskProblem.from_seams(_dist(ends))


@pytest.mark.parametrize("mode", ["default", "paper", "sa"])
def test_direction_choice(mode):
    pr = _line_seams()
    sol = solve_tasks(pr, mode=mode, seed=1, paper=PaperSettings(population=40, generations=60, repeat=30),
                      anneal_settings=AnnealSettings(chain_length=200, max_chains=60))
    assert sol.cost == pytest.approx(2.0)
    pairs = dict(zip(sol.order, sol.reversed))
    if sol.order[0] == 0:
        assert pairs == {0: False, 1: True, 2: True}
    else:  # the same path walked the other way round
        assert pairs == {0: True, 1: False, 2: False}


def test_fixed_start_open_closed_variants():
    # four points on a line 0, 1, 2, 10 (mm)
    p = np.array([[0, 0], [1, 0], [2, 0], [10, 0]], float)
    C = _dist(p)
    assert solve_tasks(TaskProblem.from_points(C)).cost == pytest.approx(10.0)
    s = solve_tasks(TaskProblem.from_points(C, start=1))
    assert s.order[0] == 1 and s.cost == pytest.approx(11.0)  # 1 -> 0 -> 2 -> 10
    assert solve_tasks(TaskProblem.from_points(C, closed=True)).cost == pytest.approx(20.0)
    s = solve_tasks(TaskProblem.from_points(C, closed=True, start=3))
    assert s.order[0] == 3 and s.cost == pytest.approx(20.0)


def test_memetic_reaches_the_proven_optimum_and_is_deterministic():
    rng = np.random.default_rng(4)
    pr = TaskProblem.from_points(_dist(rng.uniform(0, 1000, (40, 2))), closed=True)
    nm = node_model(pr)
    _, opt, proven = ilp_tour(nm)
    assert proven
    a = memetic_tour(nm, 9)
    b = memetic_tour(nm, 9)
    assert tour_is_feasible(nm, a.tour)
    assert a.tour.tolist() == b.tour.tolist() and a.best == b.best
    assert a.cost == pytest.approx(opt, rel=1e-9)
    assert a.best[-1] <= a.best[0] and all(x >= y - 1e-9 for x, y in zip(a.best, a.best[1:]))


def test_memetic_with_seams_keeps_pairs_and_beats_paper_mode():
    rng = np.random.default_rng(8)
    ends = rng.uniform(0, 2000, (2 * 30, 2))
    pr = TaskProblem.from_seams(_dist(ends))
    d = solve_tasks(pr, mode="default", seed=3, exact_max_nodes=0)
    p = solve_tasks(pr, mode="paper", seed=3, paper=PaperSettings(population=60, generations=40, repeat=20))
    assert sorted(d.order) == list(range(30))
    assert d.cost == pytest.approx(order_cost(pr, d.order, d.reversed))
    assert d.cost < p.cost


def test_paper_and_sa_are_deterministic_and_improve():
    rng = np.random.default_rng(6)
    pr = TaskProblem.from_points(_dist(rng.uniform(0, 100, (15, 2))))
    ps = PaperSettings(population=60, generations=40, repeat=15)
    a = solve_tasks(pr, mode="paper", seed=2, paper=ps)
    b = solve_tasks(pr, mode="paper", seed=2, paper=ps)
    assert a.order == b.order and a.best == b.best
    assert a.best[-1] < a.best[0] and not a.optimal
    st = AnnealSettings(chain_length=300, max_chains=80)
    s1 = solve_tasks(pr, mode="sa", seed=2, anneal_settings=st)
    s2 = solve_tasks(pr, mode="sa", seed=2, anneal_settings=st)
    assert s1.order == s2.order and s1.cost == s2.cost
    assert s1.cost < order_cost(pr, range(15))


def test_time_metric_trapezoid_and_triangle():
    # v = 180 deg/s, a = 360 deg/s²: v²/a = 90 deg
    assert joint_move_time_s([90.0], [180.0], [360.0])[0] == pytest.approx(1.0)  # both profiles meet
    assert joint_move_time_s([270.0], [180.0], [360.0])[0] == pytest.approx(270 / 180 + 0.5)
    assert joint_move_time_s([10.0], [180.0], [360.0])[0] == pytest.approx(2 * np.sqrt(10 / 360))
    T = joint_time_matrix([[0, 0], [270, 10]], [180, 90], [360, 360])
    assert T[0, 1] == pytest.approx(2.0) and T[1, 0] == pytest.approx(2.0)


def test_joint_metrics_and_region_term():
    q = [[0, 0, 0], [10, -20, 5]]
    assert cost_matrix("l1", q)[0, 1] == pytest.approx(35.0)
    assert cost_matrix("l2", q)[0, 1] == pytest.approx(np.sqrt(100 + 400 + 25))
    assert cost_matrix("max", q)[0, 1] == pytest.approx(20.0)
    assert cost_matrix("l1", q, region_mu=[0, 2], weight_lambda=3.0)[0, 1] == pytest.approx(35.0 + 12.0)
