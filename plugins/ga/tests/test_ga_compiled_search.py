"""The compiled seam-level search: DP directions, move deltas, kicks, proven optima."""

import itertools

import numpy as np
import pytest

from olp_ga.clusters import clusters_from_node_model, clusters_from_node_tour, node_tour_from_clusters
from olp_ga.compiled_search import ClusterSearch
from olp_ga.exact import ilp_tour
from olp_ga.memetic import memetic_tour
from olp_ga.problem import TaskProblem, best_directions, node_model, order_cost, tasks_from_tour, tour_is_feasible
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


def _edges(cs, o, f):
    _, _, _, IN, OUT = cs._arrays(o, f)
    return {frozenset((int(a), int(b))) for a, b in zip(OUT, np.roll(IN, -1))}


def _valid(cl, o, f):
    return sorted(o.tolist()) == list(range(cl.K)) and o[0] == cl.pinned and not f[cl.pinned]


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
        # the compiled DP of the local search, on the same order
        nm = node_model(pr)
        cl = clusters_from_node_model(nm)
        seq = [cl.pinned] + [int(cl.cluster_of[nm.entry_node(t)]) for t in order
                             if int(cl.cluster_of[nm.entry_node(t)]) != cl.pinned]
        cd, seq2, fl = ClusterSearch(cl).directions(seq)
        assert cd == pytest.approx(brute, rel=1e-12)
        assert seq2.tolist() in (seq, [seq[0]] + seq[1:][::-1]) and not fl[cl.pinned]
        o, rv = tasks_from_tour(nm, node_tour_from_clusters(cl, seq2, fl))
        assert order_cost(pr, o, rv) == pytest.approx(brute, rel=1e-12)


@pytest.mark.parametrize("closed,start", VARIANTS)
def test_moves_predict_their_delta_exactly_and_keep_every_seam_once(closed, start):
    rng = np.random.default_rng(5)
    pr = TaskProblem.from_seams(_seams(rng, 25), closed=closed, start=start)
    nm = node_model(pr)
    cl = clusters_from_node_model(nm)
    cs = ClusterSearch(cl, near_k=6)
    o, f = _random_sequence(cl, rng)
    c0 = c = cs.cost(o, f)
    kinds = set()
    for _ in range(400):  # best move of each cluster in turn, until none improves
        moved = False
        for cluster in rng.permutation(cl.K):
            m = cs.best_move(o, f, int(cluster))
            if m is None:
                continue
            o2, f2, c2 = cs.apply_move(o, f, m)
            assert m[0] < 0 and c2 - c == pytest.approx(m[0], abs=1e-6)
            assert cs.cost(o2, f2) == pytest.approx(c2) and _valid(cl, o2, f2)
            kinds.add(m[1])
            o, f, c, moved = o2, f2, c2, True
        if not moved:
            break
    assert not moved and kinds == {1, 2} and c < 0.6 * c0
    # the search stops at the same kind of point: no cluster has an improving move
    o3, f3, c3 = cs.run(*_random_sequence(cl, rng))
    assert all(cs.best_move(o3, f3, x) is None for x in range(cl.K))
    assert cs.directions(o3)[0] >= c3 - 1e-9 and cs.cost(o3, f3) == pytest.approx(c3)
    t = node_tour_from_clusters(cl, o3, f3)
    assert tour_is_feasible(nm, t)
    order, rev = tasks_from_tour(nm, t)
    assert sorted(order) == list(range(pr.k)) and order_cost(pr, order, rev) == pytest.approx(c3)
    if start is not None:
        assert order[0] == start and not rev[0]
    oo, ff = clusters_from_node_tour(cl, t)
    assert oo.tolist() == o3.tolist() and ff.tolist() == f3.tolist()


@pytest.mark.parametrize("start", [None, 3])
def test_open_path_local_optimum_admits_no_better_ends(start):
    """Z costs 0 to everything and is nobody's neighbour, so the moves that re-choose a
    path end are tried for every cluster: after the search no prefix or suffix reversal
    (a 2-opt with one of Z's edges) and no single seam moved to either end improves."""
    rng = np.random.default_rng(4)
    pr = TaskProblem.from_seams(_seams(rng, 30, 3000.0), start=start)
    cl = clusters_from_node_model(node_model(pr))
    cs = ClusterSearch(cl, near_k=3)
    o, f, c = cs.run(*_random_sequence(cl, rng))
    K = cl.K
    for i in range(1, K - 1):
        for lo, hi in ((0, i), (i, K - 1)):  # reverse positions lo+1 .. hi, flipping them
            o2, f2 = o.copy(), f.copy()
            seg = o2[lo + 1:hi + 1][::-1].copy()
            o2[lo + 1:hi + 1] = seg
            f2[seg] ^= True
            assert cs.cost(o2, f2) >= c - 1e-9
    for p in range(1, K):
        for where in (1, K - 1):
            for flip in (False, True):
                rest = [x for x in o.tolist() if x != o[p]]
                o2 = np.array(rest[:where] + [int(o[p])] + rest[where:])
                f2 = f.copy()
                f2[o[p]] ^= flip and cl.first[o[p]] != cl.last[o[p]]
                assert cs.cost(o2, f2) >= c - 1e-9


@pytest.mark.parametrize("closed", [False, True])
def test_kick_is_a_three_edge_change_that_keeps_directions_and_every_seam(closed):
    rng = np.random.default_rng(3)
    cl = clusters_from_node_model(node_model(TaskProblem.from_seams(_seams(rng, 40, 3000.0), closed=closed)))
    cs = ClusterSearch(cl, seg_max=10, rotate_rate=0.3)
    o, f, c = cs.run(*_random_sequence(cl, rng))
    E0 = _edges(cs, o, f)
    sizes = set()
    for seed in range(60):
        ko, kf, touched = cs.kick(o, f, seed)
        assert _valid(cl, ko, kf) and kf.tolist() == f.tolist()
        E1 = _edges(cs, ko, kf)
        assert len(E0 - E1) == 3 and len(E1 - E0) == 3
        gain = sum(cs.C[tuple(e)] for e in E1 - E0) - sum(cs.C[tuple(e)] for e in E0 - E1)
        assert cs.cost(ko, kf) - c == pytest.approx(gain, abs=1e-6)
        assert set(touched) >= {int(ko[0])} or len(touched) in (4, 6)
        sizes.add(len(touched))
        assert ko.tolist() == cs.kick(o, f, seed)[0].tolist()  # seeded
    assert sizes == ({4, 6} if not closed else {6})  # rotations only on open paths


def test_iterated_local_search_is_seeded_and_never_worse_than_its_start():
    rng = np.random.default_rng(9)
    cl = clusters_from_node_model(node_model(TaskProblem.from_seams(_seams(rng, 80, 5000.0))))
    cs = ClusterSearch(cl)
    o, f, c = cs.run(*_random_sequence(cl, rng))
    a = cs.run(o, f, [], 2000, 7)
    b = cs.run(o, f, [], 2000, 7)
    assert a[0].tolist() == b[0].tolist() and a[2] == b[2]
    assert a[2] <= c + 1e-9 and a[2] < 0.99 * c and cs.cost(a[0], a[1]) == pytest.approx(a[2])
    assert _valid(cl, a[0], a[1])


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
    assert node_model(pr).n > 12  # beyond Held–Karp: the memetic GA runs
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


@pytest.mark.parametrize("closed", [False, True])
def test_memetic_reaches_the_ilp_certified_optimum_on_25_seams(closed):
    rng = np.random.default_rng(77 + closed)
    nm = node_model(TaskProblem.from_seams(_seams(rng, 25, 3000.0), closed=closed))
    _, opt, proven = ilp_tour(nm, time_limit_s=60.0)
    assert proven
    m = memetic_tour(nm, 0)
    assert tour_is_feasible(nm, m.tour) and m.cost == pytest.approx(opt, rel=1e-9)


def test_memetic_is_deterministic_and_beats_its_start():
    rng = np.random.default_rng(12)
    nm = node_model(TaskProblem.from_seams(_seams(rng, 60, 3000.0)))
    a = memetic_tour(nm, 4)
    b = memetic_tour(nm, 4)
    assert a.tour.tolist() == b.tour.tolist() and a.best == b.best and a.cost == b.cost
    assert tour_is_feasible(nm, a.tour)
    assert a.cost == pytest.approx(a.best[-1]) and a.best[-1] <= a.best[0]
    assert all(x >= y - 1e-9 for x, y in zip(a.best, a.best[1:]))
