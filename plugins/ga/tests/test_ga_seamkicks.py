"""Kicks of the seam memetic GA, and the open path's end-choosing moves."""

import numpy as np
import pytest

from olp_ga.problem import TaskProblem, node_model
from olp_ga.seam_memetic import seam_memetic_tour
from olp_ga.seamsearch import (SeamSearch, cluster_tour_cost, clusters_from_node_model, random_double_bridge,
                               segment_kick)


def _dist(p):
    return np.sqrt(((p[:, None] - p[None]) ** 2).sum(-1))


def _seams(rng, k, size=3000.0):
    ends = []
    for _ in range(k):
        a = rng.uniform(0, size, 2)
        d = rng.normal(size=2)
        ends += [a, a + d / np.linalg.norm(d) * rng.uniform(100, 600)]
    return _dist(np.asarray(ends))


def _edges(ss, o, f):
    _, _, _, IN, OUT = ss.state(o, f)
    nxt = np.roll(IN, -1)
    return {frozenset((int(a), int(b))) for a, b in zip(OUT, nxt)}


def _local_optimum(closed, k=40, seed=3):
    rng = np.random.default_rng(seed)
    nm = node_model(TaskProblem.from_seams(_seams(rng, k), closed=closed))
    cl = clusters_from_node_model(nm)
    ss = SeamSearch(cl, near_k=6, bridge_k=2)
    o = np.r_[cl.pinned, np.delete(np.arange(cl.K), cl.pinned)]
    o, f, c = ss.improve_with_dp(o, np.zeros(cl.K, bool))
    return nm, cl, ss, o, f, c


@pytest.mark.parametrize("closed", [False, True])
def test_random_double_bridge_is_a_4_change_and_keeps_every_seam_once(closed):
    nm, cl, ss, o, f, c = _local_optimum(closed)
    K = cl.K
    rng = np.random.default_rng(0)
    E0 = _edges(ss, o, f)
    for _ in range(30):
        ko, kf, touched = random_double_bridge(o, f, rng)
        assert sorted(ko.tolist()) == list(range(K)) and ko[0] == cl.pinned
        assert kf.tolist() == f.tolist()  # directions kept
        E1 = _edges(ss, ko, kf)
        assert len(E0 - E1) == 4 and len(E1 - E0) == 4  # all four cut edges replaced
        assert len(touched) == 8
        # the cost change is exactly the four new edges minus the four old ones
        Cs = ss.C
        gain = sum(Cs[tuple(e)] for e in E1 - E0) - sum(Cs[tuple(e)] for e in E0 - E1)
        assert ss.cost(ko, kf) - c == pytest.approx(gain, abs=1e-6)
    # the old near kick is a segment swap: three edges change (one or-3opt move)
    pos = np.empty(K, np.int64)
    pos[o] = np.arange(K)
    so, sf, _ = segment_kick(o, f, pos, cl, ss.near, rng)
    Es = _edges(ss, so, sf)
    assert len(E0 - Es) == 3


def test_local_search_takes_back_the_segment_swap_but_not_the_double_bridge():
    nm, cl, ss, o, f, c = _local_optimum(False, k=60, seed=8)
    K = cl.K
    rng = np.random.default_rng(1)
    back_swap = back_db = 0
    n = 40
    for _ in range(n):
        pos = np.empty(K, np.int64)
        pos[o] = np.arange(K)
        so, sf, t = segment_kick(o, f, pos, cl, ss.near, rng)
        back_swap += ss.improve(so, sf, t)[2] == pytest.approx(c, abs=1e-6)
        do, df, t = random_double_bridge(o, f, rng)
        co = ss.improve(do, df, t)[2]
        back_db += co == pytest.approx(c, abs=1e-6)
    assert back_swap >= n // 2  # the swap is mostly undone
    assert back_db <= back_swap // 2  # the double bridge leads elsewhere far more often (26 vs 6 here)


def test_prefix_and_suffix_reversals_of_an_open_path_are_all_candidates_with_exact_deltas():
    """On an open path a 2-opt with the dummy Z re-chooses one path end:
    Δ = C[IN_1, IN_{i+1}] − e_i (prefix 1..i reversed) or C[OUT_i, OUT_{K−1}] − e_i (suffix)."""
    rng = np.random.default_rng(4)
    nm = node_model(TaskProblem.from_seams(_seams(rng, 20)))
    cl = clusters_from_node_model(nm)
    ss = SeamSearch(cl, near_k=4)
    K = cl.K
    o = np.r_[cl.pinned, rng.permutation(np.delete(np.arange(K), cl.pinned))]
    f = rng.random(K) < 0.5
    f[cl.pinned] = False
    O, F, pos, IN, OUT = ss.state(o, f)
    C = ss.C
    e = C[OUT, np.roll(IN, -1)]
    rows = np.arange(1, K - 1)
    d, lo, hi = ss._two_opt(rows, pos, IN, OUT)
    got = {(int(a), int(b)): float(x) for a, b, x in zip(lo, hi, d)}
    for i in rows:
        assert got[(0, int(i))] == pytest.approx(C[IN[1], IN[i + 1]] - e[i], abs=1e-9)  # prefix
        assert got[(int(i), K - 1)] == pytest.approx(C[OUT[i], OUT[K - 1]] - e[i], abs=1e-9)  # suffix
        S = [x.copy() for x in (O, F, pos, IN, OUT)]
        ss.apply_two_opt(*S, 0, int(i))
        assert cluster_tour_cost(C, S[3], S[4]) - cluster_tour_cost(C, IN, OUT) == pytest.approx(
            got[(0, int(i))], abs=1e-6)


def test_seam_memetic_with_the_random_kick_is_never_worse_than_the_near_kick_here_and_deterministic():
    rng = np.random.default_rng(12)
    nm = node_model(TaskProblem.from_seams(_seams(rng, 60, 6000.0)))
    a = seam_memetic_tour(nm, 2, max_generations=40)
    b = seam_memetic_tour(nm, 2, max_generations=40)
    assert a.tour.tolist() == b.tour.tolist() and a.cost == b.cost
    near = seam_memetic_tour(nm, 2, max_generations=40, kick="near")
    assert a.cost <= near.cost + 1e-9
    assert all(x >= y - 1e-9 for x, y in zip(a.best, a.best[1:]))
    with pytest.raises(ValueError, match="unknown kick"):
        seam_memetic_tour(nm, 2, kick="bogus")
