"""Default mode: a memetic GA (a GA whose every offspring is locally optimised).

Population: nearest-neighbour tours from different start nodes, each improved by
2-opt + Or-opt (:mod:`olp_ga.localsearch`). Each generation every member makes one
child, either by

- edge-preserving crossover (distance-preserving crossover, Freisleben & Merz): the
  child keeps every edge its two parents share and reconnects the fragments greedily
  by the cheapest link, preferring a parent's edge; only the fragment ends are then
  re-examined by the local search; or
- mutation: a double-bridge kick between spatially near nodes, then local search;

and the child replaces its parent when it is no worse (elitist, one slot per member,
so the population stays diverse). The run stops after ``patience`` generations
without a new best or ``max_generations``; no wall-clock limit, so the same seed gives
the same tour.

All tours are closed tours of the node model (:mod:`olp_ga.problem`) under its ``CM``
matrix, so seam pairs stay together and the direction of each seam is chosen by the
search itself.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from olp_ga.localsearch import TourSearch, near_double_bridge, tour_cost
from olp_ga.problem import NodeModel, tour_is_feasible


@dataclass
class MemeticResult:
    tour: np.ndarray
    cost: float
    best: list[float] = field(default_factory=list)
    mean: list[float] = field(default_factory=list)
    generations: int = 0
    evaluations: int = 0


def nearest_neighbour_tour(D: np.ndarray, start: int) -> np.ndarray:
    """Greedy nearest-neighbour closed tour from ``start`` over ``D`` (N, N)."""
    n = D.shape[0]
    seen = np.zeros(n, bool)
    tour = [start]
    seen[start] = True
    cur = start
    for _ in range(n - 1):
        row = np.where(seen, np.inf, D[cur])
        cur = int(np.argmin(row))
        seen[cur] = True
        tour.append(cur)
    return np.asarray(tour, dtype=np.int64)


def edge_preserving_child(D: np.ndarray, p1: np.ndarray, p2: np.ndarray, rng) -> tuple[np.ndarray, list[int]]:
    """Distance-preserving crossover: common edges kept, fragments joined greedily.

    Returns the child tour and the fragment ends (nodes whose edges changed).
    """
    n = p1.size
    succ1 = np.empty(n, np.int64)
    succ1[p1] = np.roll(p1, -1)
    pred1 = np.empty(n, np.int64)
    pred1[p1] = np.roll(p1, 1)
    succ2 = np.empty(n, np.int64)
    succ2[p2] = np.roll(p2, -1)
    pred2 = np.empty(n, np.int64)
    pred2[p2] = np.roll(p2, 1)
    # edge (p1_i, p1_i+1) is common when it is an edge of p2 too
    nxt = np.roll(p1, -1)
    common = (succ2[p1] == nxt) | (pred2[p1] == nxt)
    if common.all():
        return p1.copy(), []
    # fragments: maximal runs of p1 joined by common edges
    cut = np.nonzero(~common)[0]  # edge after position cut[i] is broken
    shift = int(cut[-1]) + 1
    q = np.roll(p1, -shift)  # now a fragment starts at index 0
    br = np.nonzero(~np.roll(common, -shift))[0]
    starts = np.r_[0, br[:-1] + 1]
    ends = br
    frags = [q[s:e + 1] for s, e in zip(starts, ends)]
    m = len(frags)
    end_a = np.array([f[0] for f in frags])
    end_b = np.array([f[-1] for f in frags])
    used = np.zeros(m, bool)
    cur = int(rng.integers(m))
    used[cur] = True
    out = [frags[cur]]
    tail = int(end_b[cur])
    ends_out: list[int] = []
    for _ in range(m - 1):
        free = ~used
        ca = np.where(free, D[tail, end_a], np.inf)
        cb = np.where(free, D[tail, end_b], np.inf)
        # avoid re-creating the parents' broken links where an alternative exists
        pa = (succ1[tail] == end_a) | (pred1[tail] == end_a) | (succ2[tail] == end_a) | (pred2[tail] == end_a)
        pb = (succ1[tail] == end_b) | (pred1[tail] == end_b) | (succ2[tail] == end_b) | (pred2[tail] == end_b)
        ca2 = np.where(pa, np.inf, ca)
        cb2 = np.where(pb, np.inf, cb)
        if np.isfinite(np.minimum(ca2, cb2)).any():
            ca, cb = ca2, cb2
        ja, jb = int(np.argmin(ca)), int(np.argmin(cb))
        if ca[ja] <= cb[jb]:
            j, frag = ja, frags[ja]
        else:
            j, frag = jb, frags[jb][::-1]
        used[j] = True
        ends_out.extend([tail, int(frag[0])])
        out.append(frag)
        tail = int(frag[-1])
    ends_out.extend([tail, int(out[0][0])])
    return np.concatenate(out), ends_out


def memetic_tour(nm: NodeModel, seed: int, *, population: int = 8, max_generations: int = 200,
                 patience: int = 80, crossover_rate: float = 0.3, near_k: int = 8,
                 initial: list[np.ndarray] | None = None, or_max: int = 3) -> MemeticResult:
    """Run the memetic GA on the node model ``nm``.

    Parameters
    ----------
    nm : NodeModel
    seed : int
        Seed of ``numpy.random.default_rng``.
    population : int
        Members (each a local optimum).
    max_generations, patience : int
        Stop after ``max_generations``, or ``patience`` generations without a new best.
    crossover_rate : float
        Probability that a member's child comes from crossover (else from a kick).
    near_k : int
        Neighbours per node for the kicks.
    initial : list of numpy.ndarray, optional
        Extra starting tours (node tours).

    Returns
    -------
    MemeticResult
        Best tour, its cost (true cost, metric unit) and per-generation best/mean.
    """
    rng = np.random.default_rng(seed)
    D = nm.CM
    n = nm.n
    ts = TourSearch(D, or_max=or_max)
    if n <= 3:
        t = np.arange(n)
        c = tour_cost(nm.C, t)
        return MemeticResult(t, c, [c], [c], 0, 1)
    near = np.argsort(D + np.diag(np.full(n, np.inf)), axis=1, kind="stable")[:, :max(1, min(near_k, n - 1))]
    forced = nm.forced_mask()

    def allowed(t: np.ndarray) -> np.ndarray:
        return ~forced[t, np.roll(t, -1)]

    pop: list[np.ndarray] = []
    starts = rng.permutation(n)
    for s in list(initial or []):
        pop.append(ts.improve(np.asarray(s, np.int64)))
    for s in starts:
        if len(pop) >= population:
            break
        t = nearest_neighbour_tour(D, int(s))
        if not tour_is_feasible(nm, t):
            continue
        pop.append(ts.improve(t))
    while len(pop) < population:  # fall back to kicked copies
        base = pop[len(pop) % max(len(pop), 1)] if pop else np.arange(n)
        pos = np.empty(n, np.int64)
        pos[base] = np.arange(n)
        kid, touched = near_double_bridge(base, pos, near, rng, allowed(base))
        pop.append(ts.improve(kid, touched))
    costs = np.array([tour_cost(D, t) for t in pop])
    best_hist = [float(costs.min())]
    mean_hist = [float(costs.mean())]
    best_c = costs.min()
    since = 0
    evals = len(pop)
    gen = 0
    for gen in range(1, max_generations + 1):
        for i in range(len(pop)):
            parent = pop[i]
            if len(pop) > 1 and rng.random() < crossover_rate:
                j = int(rng.integers(len(pop) - 1))
                j = j + 1 if j >= i else j
                kid, touched = edge_preserving_child(D, parent, pop[j], rng)
                if not touched:
                    pos = np.empty(n, np.int64)
                    pos[parent] = np.arange(n)
                    kid, touched = near_double_bridge(parent, pos, near, rng, allowed(parent))
            else:
                pos = np.empty(n, np.int64)
                pos[parent] = np.arange(n)
                kid, touched = near_double_bridge(parent, pos, near, rng, allowed(parent))
            kid = ts.improve(kid, touched)
            evals += 1
            c = tour_cost(D, kid)
            if c <= costs[i] + ts.eps and tour_is_feasible(nm, kid):
                pop[i], costs[i] = kid, c
        if costs.min() < best_c - ts.eps:
            best_c = costs.min()
            since = 0
        else:
            since += 1
        best_hist.append(float(costs.min()))
        mean_hist.append(float(costs.mean()))
        if since >= patience:
            break
    b = int(np.argmin(costs))
    tour = pop[b]
    shift = float(D[tour, np.roll(tour, -1)].sum() - nm.C[tour, np.roll(tour, -1)].sum())
    return MemeticResult(tour, tour_cost(nm.C, tour), [x - shift for x in best_hist],
                         [x - shift for x in mean_hist], gen, evals)
