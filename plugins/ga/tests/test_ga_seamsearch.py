"""Seam-level search: DP directions vs brute force, move deltas, optimum on small instances."""

import itertools

import numpy as np
import pytest

from olp_ga.problem import TaskProblem, best_directions, node_model, order_cost, tasks_from_tour, tour_is_feasible
from olp_ga.seam_memetic import seam_memetic_tour
from olp_ga.seamsearch import (SeamSearch, cluster_tour_cost, clusters_from_node_model, clusters_from_node_tour,
                               flips_by_dp, node_tour_from_clusters, segment_kick)
from olp_ga.solve import solve_tasks

VARIANTS = [(False, None), (True, None), (False, 2), (True, 1)]


def _dist(p):
    return np.sqrt(((p[:, None] - p[None]) ** 2).sum(-1))


def _seams(rng, k, size=1000.0):
    """k random seams of 50–300 mm; endpoints (2i, 2i+1)."""
    ends = []
    for _ in range(k):
        a = rng.uniform(0, size, 2)
        d = rng.normal(size=2)
        ends += [a, a + d / np.linalg.norm(d) * rng.uniform(50, 300)]
    return _dist(np.asarray(ends))


def _random_sequence(cl, rng):
    rest = [c for c in rng.permutation(cl.K) if c != cl.pinned]
    flip = rng.random(cl.K) < 0.5
    flip[cl.pinned] = False
    return np.array([cl.pinned] + rest), flip


@pytest.mark.parametrize("closed,start", VARIANTS)
def test_dp_directions_match_brute_force(closed, start):
    rng = np.random.default_rng(21)
    for k in (3, 6, 10):
        pr = TaskProblem.from_seams(_seams(rng, k), closed=closed, start=start)
        order = list(rng.permutation(k))
        if start is not None:
            order.remove(start)
            order = [start] + order
        free = [i for i in range(k) if not (start is not None and not closed and order[i] == start)]
        brute = np.inf
        for bits in itertools.product([False, True], repeat=len(free)):
            rev = [False] * k
            for i, b in zip(free, bits):
                rev[i] = b
            brute = min(brute, order_cost(pr, order, rev))
        c, r = best_directions(pr, [order])
        assert c[0] == pytest.approx(brute, rel=1e-12)
        assert order_cost(pr, order, r[0]) == pytest.approx(brute, rel=1e-12)
        # the cluster-level DP of the local search, on the same order
        nm = node_model(pr)
        cl = clusters_from_node_model(nm)
        task_cl = {int(cl.cluster_of[nm.entry_node(t)]): t for t in range(k)}
        seq = [cl.pinned] + [int(cl.cluster_of[nm.entry_node(t)]) for t in order
                             if int(cl.cluster_of[nm.entry_node(t)]) != cl.pinned]
        cd, seq2, fl = flips_by_dp(cl, seq)
        assert cd == pytest.approx(brute, rel=1e-12)
        assert seq2.tolist() in (seq, [seq[0]] + seq[1:][::-1])
        o, rv = tasks_from_tour(nm, node_tour_from_clusters(cl, seq2, fl))
        assert order_cost(pr, o, rv) == pytest.approx(brute, rel=1e-12)
        assert len(task_cl) == k


@pytest.mark.parametrize("closed,start", VARIANTS)
def test_moves_predict_their_delta_and_keep_every_seam_once(closed, start):
    rng = np.random.default_rng(5)
    pr = TaskProblem.from_seams(_seams(rng, 25), closed=closed, start=start)
    nm = node_model(pr)
    cl = clusters_from_node_model(nm)
    ss = SeamSearch(cl, near_k=6)
    o, fl = _random_sequence(cl, rng)
    O, F, pos, IN, OUT = ss.state(o, fl)
    c0 = cluster_tour_cost(ss.C, IN, OUT)
    allp = np.arange(cl.K)
    d2, lo, hi = ss._two_opt(allp, pos, IN, OUT)
    d3, f, L, j, rv = ss._or_opt(allp, allp, pos, IN, OUT)
    assert d2.size > 50 and d3.size > 500 and (L > 3).any()  # or-3opt chains longer than 3 too
    for k in rng.choice(d2.size, 40):
        S = [x.copy() for x in (O, F, pos, IN, OUT)]
        ss.apply_two_opt(*S, int(lo[k]), int(hi[k]))
        assert cluster_tour_cost(ss.C, S[3], S[4]) - c0 == pytest.approx(d2[k], abs=1e-6)
        assert sorted(S[0].tolist()) == list(range(cl.K)) and S[0][0] == cl.pinned and not S[1][cl.pinned]
    for k in rng.choice(d3.size, 80):
        S = [x.copy() for x in (O, F, pos, IN, OUT)]
        ss.apply_or_opt(*S, int(f[k]), int(L[k]), int(j[k]), bool(rv[k]))
        assert cluster_tour_cost(ss.C, S[3], S[4]) - c0 == pytest.approx(d3[k], abs=1e-6)
        assert ss.cost(S[0], S[1]) == pytest.approx(cluster_tour_cost(ss.C, S[3], S[4]))
        assert sorted(S[0].tolist()) == list(range(cl.K)) and S[0][0] == cl.pinned and not S[1][cl.pinned]
    # the local search never increases the cost and ends where no candidate move improves;
    # with the DP on top, no orientation change improves either
    o2, f2, c2 = ss.improve(o, fl)
    assert c2 < c0
    _, _, pos2, IN2, OUT2 = ss.state(o2, f2)
    assert ss._two_opt(allp, pos2, IN2, OUT2)[0].min() > -1e-9
    assert ss._or_opt(allp, allp, pos2, IN2, OUT2)[0].min() > -1e-9
    o3, f3, c3 = ss.improve_with_dp(o2, f2, [])
    assert c3 <= c2 + 1e-9 and flips_by_dp(cl, o3)[0] >= c3 - 1e-9 and ss.cost(o3, f3) == pytest.approx(c3)
    K = cl.K
    t = node_tour_from_clusters(cl, o2, f2)
    assert tour_is_feasible(nm, t)
    order, rev = tasks_from_tour(nm, t)
    assert sorted(order) == list(range(pr.k)) and order_cost(pr, order, rev) == pytest.approx(c2)
    if start is not None:
        assert order[0] == start
    oo, ff = clusters_from_node_tour(cl, t)
    assert oo.tolist() == o2.tolist() and ff.tolist() == f2.tolist()
    # a kick keeps every seam once and the pinned cluster first
    pos2 = np.empty(K, np.int64)
    pos2[o2] = np.arange(K)
    ko, kf, touched = segment_kick(o2, f2, pos2, cl, ss.near, np.random.default_rng(0))
    assert sorted(ko.tolist()) == list(range(K)) and ko[0] == cl.pinned and len(touched) == 6


def _brute_force_optimum(pr: TaskProblem) -> float:
    """Every order (start first when fixed) with its exact best directions."""
    k = pr.k
    if pr.start is not None:
        rest = [i for i in range(k) if i != pr.start]
        orders = [(pr.start,) + p for p in itertools.permutations(rest)]
    else:
        orders = list(itertools.permutations(range(k)))
    c, _ = best_directions(pr, np.asarray(orders))
    return float(c.min())


@pytest.mark.parametrize("closed,start", VARIANTS)
def test_default_mode_reaches_the_brute_force_optimum_on_8_seams(closed, start):
    rng = np.random.default_rng(40 + (2 if closed else 0) + (1 if start is not None else 0))
    pr = TaskProblem.from_seams(_seams(rng, 8), closed=closed, start=start)
    assert node_model(pr).n > 12  # beyond Held–Karp: the seam memetic GA runs
    best = _brute_force_optimum(pr)
    s = solve_tasks(pr, mode="default", seed=3, exact_max_nodes=0)
    assert s.method == "memetic-ga" and not s.optimal
    assert s.cost == pytest.approx(best, rel=1e-9)
    assert sorted(s.order) == list(range(8))
    if start is not None:
        assert s.order[0] == start and not s.reversed[0]
    # with the certifying ILP the same optimum is proven
    s2 = solve_tasks(pr, mode="default", seed=3)
    assert s2.optimal and s2.cost == pytest.approx(best, rel=1e-9)


def test_seam_memetic_is_deterministic_and_beats_its_start():
    rng = np.random.default_rng(12)
    nm = node_model(TaskProblem.from_seams(_seams(rng, 60, 3000.0)))
    a = seam_memetic_tour(nm, 4)
    b = seam_memetic_tour(nm, 4)
    assert a.tour.tolist() == b.tour.tolist() and a.best == b.best and a.cost == b.cost
    assert tour_is_feasible(nm, a.tour)
    assert a.cost == pytest.approx(a.best[-1]) and a.best[-1] <= a.best[0]
    assert all(x >= y - 1e-9 for x, y in zip(a.best, a.best[1:]))
