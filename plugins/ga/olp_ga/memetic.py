"""Default mode: a memetic GA (a GA whose every offspring is locally optimised).

Every member of the population is a sequence of *clusters* (:mod:`olp_ga.clusters`:
seams, points, the open path's dummy node) with one direction bit each, kept at a
local optimum of the compiled search of :mod:`olp_ga.compiled_search` (2-opt that
flips the reversed seams, Or-opt of 1–3 clusters with optional flip, all directions
re-optimised by dynamic programming). The population starts from nearest-neighbour
tours from different start nodes. Each generation every member makes one child:

- with probability ``crossover_rate`` by edge-preserving crossover (the
  distance-preserving crossover of Freisleben & Merz, :func:`edge_preserving_child`, on
  the parents' node tours): the child keeps every edge its two parents share (the
  seam edges among them, so every seam stays whole) and reconnects the fragments
  greedily; it is locally optimised from the fragment ends;
- then ``kicks`` steps of iterated local search (a local segment swap or, on an open
  path, a new pair of path ends, then local search; a kicked sequence is kept when it
  is no dearer).

The child replaces its parent when it is no dearer (elitist, one slot per member, so
the population stays diverse). The run stops after ``patience`` generations without a
new best, after ``max_generations``, or when the children have made ``max_kicks``
kicks; the population size, kicks per child and these limits scale with the number
of clusters (:func:`search_settings`). There is no wall-clock limit, so the same seed
gives the same tour.

On an open path the crossover treats links to ``Z`` as the dearest, so the children's
path ends come from the parents or the local search, not from the greedy join (``Z``
costs 0 to every endpoint and would otherwise win every join).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from olp_ga.clusters import clusters_from_node_model, clusters_from_node_tour, node_tour_from_clusters
from olp_ga.problem import NodeModel, tour_is_feasible


@dataclass
class MemeticResult:
    tour: np.ndarray
    cost: float
    best: list[float] = field(default_factory=list)
    mean: list[float] = field(default_factory=list)
    generations: int = 0
    evaluations: int = 0
    stopped: bool = False
    """True when ``watch`` stopped the run before its own stopping rule."""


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


def search_settings(K: int) -> dict:
    """Population, crossover rate, kicks per child, kick kind and stopping rule for ``K`` clusters.

    Up to 200 clusters (a robot's seams): six members, 30 % crossover, 100 kicks per
    child, segment swaps at nearby positions only, at most ``400·max(K, 50)`` kicks, 20
    generations of patience. Beyond: three members, every child a crossover, ``K``
    kicks per child, half the segment swaps cut next to clusters close in space
    (cheaper kicks), at most ``100·K`` kicks (patience 40 generations, so the budget
    decides). On 1,000 seams three members beat one at equal kicks (+0.5 % against
    +1.2 % over LKH-3), and crossing every child beat 30 % (seeds 0–3: +0.34 to +0.73 %
    against +0.58 to +1.37 %). ``bench/sequencing_scale.py`` measures the choice.
    """
    if K <= 200:
        return {"population": 6, "crossover_rate": 0.3, "kicks": 100, "near_rate": 0.0, "patience": 20,
                "max_generations": 200, "max_kicks": 400 * max(int(K), 50)}
    return {"population": 3, "crossover_rate": 1.0, "kicks": int(K), "near_rate": 0.5, "patience": 40,
            "max_generations": 200, "max_kicks": 100 * int(K)}


def memetic_tour(nm: NodeModel, seed: int, *, population: int | None = None, max_generations: int | None = None,
                 patience: int | None = None, crossover_rate: float | None = None, near_k: int = 8,
                 kicks: int | None = None, max_kicks: int | None = None, seg_max: int = 50,
                 rotate_rate: float = 0.05, near_rate: float | None = None, or_max: int = 3,
                 initial: list[np.ndarray] | None = None, watch=None) -> MemeticResult:
    """Run the memetic GA on the node model ``nm``.

    Parameters
    ----------
    nm : NodeModel
    seed : int
        Seed of ``numpy.random.default_rng`` (which also seeds every compiled search).
    population : int
        Members (each a local optimum).
    max_generations, patience, max_kicks : int
        Stop after ``max_generations``, or ``patience`` generations without a new best, or
        once the children have made ``max_kicks`` kicks in all (each ``None``: from
        :func:`search_settings`, as are ``population`` and ``kicks``).
    crossover_rate : float
        Probability that a member's child starts from a crossover with another member
        (``None``: from :func:`search_settings`).
    near_k : int
        Neighbour-list length (endpoints) of the local search.
    kicks : int
        Iterated-local-search steps per child.
    seg_max : int
        Longest segment (clusters) of a segment-swap kick.
    rotate_rate : float
        Open paths: probability that a kick joins the old path ends and cuts at a
        random edge instead (new start and end).
    near_rate : float
        Probability that a segment swap cuts next to three clusters close in space
        (``None``: from :func:`search_settings`).
    or_max : int
        Longest chain moved by Or-opt (1–3 seams).
    initial : list of numpy.ndarray, optional
        Extra starting node tours.
    watch : callable, optional
        ``watch(generation, best_cost) -> bool``, called after every locally optimised
        member (generation 0 while the population is built); ``True`` stops the run,
        which returns the best tour found so far. It draws no random numbers, so
        without a stop the result is the same as without ``watch``.

    Returns
    -------
    MemeticResult
        Best node tour, its cost (metric unit) and per-generation best/mean.
    """
    from olp_ga.compiled_search import ClusterSearch

    rng = np.random.default_rng(seed)
    cl = clusters_from_node_model(nm)
    K = cl.K
    auto = search_settings(K)
    population = auto["population"] if population is None else population
    kicks = auto["kicks"] if kicks is None else kicks
    patience = auto["patience"] if patience is None else patience
    max_generations = auto["max_generations"] if max_generations is None else max_generations
    max_kicks = auto["max_kicks"] if max_kicks is None else max_kicks
    near_rate = auto["near_rate"] if near_rate is None else near_rate
    crossover_rate = auto["crossover_rate"] if crossover_rate is None else crossover_rate
    cs = ClusterSearch(cl, near_k=near_k, or_max=or_max, seg_max=seg_max, rotate_rate=rotate_rate,
                       near_rate=near_rate)
    eps = cs.eps
    every = np.arange(K, dtype=np.int64)

    def search(o, f, active, n_kicks):
        return cs.run(o, f, active, n_kicks, int(rng.integers(2**31 - 1)))

    # crossover joins fragments by the cheapest link; on an open path Z's links (cost 0)
    # would win every time and fix the path's ends arbitrarily: make them the dearest
    DX = nm.CM
    if nm.z is not None:
        DX = nm.CM.copy()
        big = 3.0 * float(nm.CM.max()) + 1.0
        DX[nm.z, :] = DX[:, nm.z] = big
        DX[nm.z, nm.z] = 0.0
        for u, v in nm.forced:
            DX[u, v] = DX[v, u] = 0.0
    pop_o: list[np.ndarray] = []
    pop_f: list[np.ndarray] = []
    costs: list[float] = []

    def add(o, f, c):
        pop_o.append(o)
        pop_f.append(f)
        costs.append(c)

    stopped = False

    def stop(generation: int, best: float) -> bool:
        nonlocal stopped
        stopped = stopped or (watch is not None and bool(watch(generation, best)))
        return stopped

    for t in list(initial or []):
        add(*search(*clusters_from_node_tour(cl, t), every, 0))
    for s in rng.permutation(nm.n):
        if len(pop_o) >= population or (pop_o and stop(0, min(costs))):
            break
        t = nearest_neighbour_tour(nm.CM, int(s))
        if tour_is_feasible(nm, t):
            add(*search(*clusters_from_node_tour(cl, t), every, 0))
    while len(pop_o) < population and not (pop_o and stop(0, min(costs))):  # too few feasible starts: kicked copies
        b = len(pop_o) % max(len(pop_o), 1)
        o0 = pop_o[b] if pop_o else np.r_[cl.pinned, np.delete(every, cl.pinned)]
        f0 = pop_f[b] if pop_f else np.zeros(K, bool)
        add(*search(o0, f0, every, max(1, kicks // 10)))
    costs_a = np.asarray(costs)
    best_hist = [float(costs_a.min())]
    mean_hist = [float(costs_a.mean())]
    best_c = float(costs_a.min())
    since = 0
    evals = len(pop_o)
    gen = 0
    P = len(pop_o)
    for gen in range(1, max_generations + 1):  # noqa: B007 - the generation count is returned after the loop
        if stopped:
            gen -= 1
            break
        for i in range(P):
            o0, f0 = pop_o[i], pop_f[i]
            active: list[int] = []
            if P > 1 and rng.random() < crossover_rate:
                j = int(rng.integers(P - 1))
                j = j + 1 if j >= i else j
                t1 = node_tour_from_clusters(cl, o0, f0)
                t2 = node_tour_from_clusters(cl, pop_o[j], pop_f[j])
                child, ends = edge_preserving_child(DX, t1, t2, rng)
                if ends:
                    o0, f0 = clusters_from_node_tour(cl, child)
                    active = np.unique(cl.cluster_of[np.asarray(ends)]).tolist()
            o, f, c = search(o0, f0, active, kicks)
            evals += 1
            if c <= costs_a[i] + eps:
                pop_o[i], pop_f[i], costs_a[i] = o, f, c
            if stop(gen, float(costs_a.min())):
                break
        if costs_a.min() < best_c - eps:
            best_c = float(costs_a.min())
            since = 0
        else:
            since += 1
        best_hist.append(float(costs_a.min()))
        mean_hist.append(float(costs_a.mean()))
        if since >= patience or stopped or (evals - P) * kicks >= max_kicks:
            break
    b = int(np.argmin(costs_a))
    tour = node_tour_from_clusters(cl, pop_o[b], pop_f[b])
    cost = float(nm.C[tour, np.roll(tour, -1)].sum())
    return MemeticResult(tour, cost, best_hist, mean_hist, gen, evals, stopped)
