"""Default mode for seams with direction choice: a memetic GA on cluster sequences.

Same scheme as :mod:`olp_ga.memetic` (one child per member and generation, the child
replaces its parent when no worse), but every tour is a sequence of *clusters* (seams,
points, the open path's dummy node) with one direction bit each, improved by the
seam-level search of :mod:`olp_ga.seamsearch` (2-opt that flips the reversed seams,
Or-opt of 1–3 seams with optional flip, all directions re-optimised by dynamic
programming):

- population: nearest-neighbour node tours from different start nodes, each taken to
  a local optimum;
- crossover (probability ``crossover_rate``): the distance-preserving crossover of
  :func:`olp_ga.memetic.edge_preserving_child` on the parents' node tours (seam edges
  are common to both parents, so children keep every seam whole), then local search
  from the fragment ends;
- otherwise a kick and local search from the cuts — the iterated local search step.
  The kick is a random double bridge (:func:`olp_ga.seamsearch.random_double_bridge`,
  ``A B C D E → A D C B E``, four cuts anywhere): measured on 150 open seams, the
  spatially local segment swap (:func:`olp_ga.seamsearch.segment_kick`, ``A C B D``)
  is one or-3opt move away from its parent and the local search took it straight back
  in 1500 of 1500 kicks, so the search only moved by crossover; the random double
  bridge changes the global structure and escapes (``kick="near"`` keeps the old kick).

A child that beats the best so far also gets its directions re-optimised by the DP.
The run stops after ``patience`` generations without a new best or ``max_generations``;
no wall-clock limit, so the same seed gives the same tour.
"""

from __future__ import annotations

import numpy as np

from olp_ga.memetic import MemeticResult, edge_preserving_child, nearest_neighbour_tour
from olp_ga.problem import NodeModel, tour_is_feasible
from olp_ga.seamsearch import (SeamSearch, clusters_from_node_model, clusters_from_node_tour,
                               node_tour_from_clusters, random_double_bridge, segment_kick)


def seam_memetic_tour(nm: NodeModel, seed: int, *, population: int = 6, max_generations: int = 300,
                      patience: int = 30, crossover_rate: float = 0.3, near_k: int = 6,
                      initial: list[np.ndarray] | None = None, or_max: int = 3, bridge: bool = True,
                      double_kick: bool = False, rotate_rate: float = 0.1, zdear: bool = True, bridge_k: int = 2,
                      kick: str = "random") -> MemeticResult:
    """Run the seam-level memetic GA on the node model ``nm``.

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
        Neighbour-list length (endpoints) of the local search and the kicks.
    initial : list of numpy.ndarray, optional
        Extra starting node tours.
    or_max : int
        Longest chain of the plain Or-opt (1–3 seams).
    bridge, bridge_k : bool, int
        Or-3opt: also move any chain whose removal joins an endpoint to one of its
        ``bridge_k`` nearest endpoints (and re-choose an open path's ends).
    kick : {"random", "near"}
        The kick: :func:`olp_ga.seamsearch.random_double_bridge` (default) or
        :func:`olp_ga.seamsearch.segment_kick` (segment swap between near clusters).
    double_kick : bool
        Kick twice per child (with ``kick="near"``: one segment swap is a single
        or-3opt move away).
    rotate_rate : float
        Open paths: probability that a kick cuts the path at a random edge and joins its
        old ends instead (explores other start/end pairs).
    zdear : bool
        Open paths: crossover treats links to ``Z`` as the dearest, so the children's
        path ends come from the parents or the local search, not from the greedy join.

    Returns
    -------
    MemeticResult
        Best node tour, its cost (metric unit) and per-generation best/mean.
    """
    if kick not in ("random", "near"):
        raise ValueError(f"unknown kick {kick!r}; expected 'random' or 'near'")
    rng = np.random.default_rng(seed)
    cl = clusters_from_node_model(nm)
    ss = SeamSearch(cl, near_k=near_k, or_max=or_max, bridge=bridge, bridge_k=bridge_k)
    K = cl.K
    # crossover joins fragments by the cheapest link; on an open path Z's links (cost 0)
    # would win every time and fix the path's ends arbitrarily: make them the dearest
    DX = nm.CM
    if nm.z is not None and zdear:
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

    for t in list(initial or []):
        o, f = clusters_from_node_tour(cl, t)
        add(*ss.improve_with_dp(o, f))
    for s in rng.permutation(nm.n):
        if len(pop_o) >= population:
            break
        t = nearest_neighbour_tour(nm.CM, int(s))
        if not tour_is_feasible(nm, t):
            continue
        o, f = clusters_from_node_tour(cl, t)
        add(*ss.improve_with_dp(o, f))
    while len(pop_o) < population:
        b = len(pop_o) % max(len(pop_o), 1)
        o0 = pop_o[b] if pop_o else np.r_[cl.pinned, np.delete(np.arange(K), cl.pinned)]
        f0 = pop_f[b] if pop_f else np.zeros(K, bool)
        pos = np.empty(K, np.int64)
        pos[o0] = np.arange(K)
        o, f, touched = segment_kick(o0, f0, pos, cl, ss.near, rng)
        add(*ss.improve_with_dp(o, f, touched))
    costs_a = np.asarray(costs)
    best_hist = [float(costs_a.min())]
    mean_hist = [float(costs_a.mean())]
    best_c = float(costs_a.min())
    since = 0
    evals = len(pop_o)
    gen = 0
    P = len(pop_o)
    for gen in range(1, max_generations + 1):
        for i in range(P):
            o0, f0 = pop_o[i], pop_f[i]
            touched: list[int] = []
            kid = None
            if P > 1 and rng.random() < crossover_rate:
                j = int(rng.integers(P - 1))
                j = j + 1 if j >= i else j
                t1 = node_tour_from_clusters(cl, o0, f0)
                t2 = node_tour_from_clusters(cl, pop_o[j], pop_f[j])
                child, ends = edge_preserving_child(DX, t1, t2, rng)
                if ends:
                    o, f = clusters_from_node_tour(cl, child)
                    touched = np.unique(cl.cluster_of[np.asarray(ends)]).tolist()
                    kid = (o, f)
            if kid is None:
                pos = np.empty(K, np.int64)
                pos[o0] = np.arange(K)
                if nm.z is not None and rng.random() < rotate_rate and K > 4:
                    # open path: cut it at a random edge and join its old ends (new start and end)
                    x = int(rng.integers(1, K - 1))
                    o = np.concatenate([o0[:1], o0[x + 1:], o0[1:x + 1]])
                    f = f0.copy()
                    touched = [int(o0[1]), int(o0[x]), int(o0[x + 1]), int(o0[-1])]
                elif kick == "random":
                    o, f, touched = random_double_bridge(o0, f0, rng)
                else:
                    o, f, touched = segment_kick(o0, f0, pos, cl, ss.near, rng)
                if double_kick:  # kick twice
                    pos[o] = np.arange(K)
                    if kick == "random":
                        o, f, t2 = random_double_bridge(o, f, rng)
                    else:
                        o, f, t2 = segment_kick(o, f, pos, cl, ss.near, rng)
                    touched = touched + t2
                kid = (o, f)
            o, f, c = ss.improve(kid[0], kid[1], touched)
            if c < best_c - ss.eps:
                o, f, c = ss.improve_with_dp(o, f, [])
            evals += 1
            if c <= costs_a[i] + ss.eps:
                pop_o[i], pop_f[i], costs_a[i] = o, f, c
        if costs_a.min() < best_c - ss.eps:
            best_c = float(costs_a.min())
            since = 0
        else:
            since += 1
        best_hist.append(float(costs_a.min()))
        mean_hist.append(float(costs_a.mean()))
        if since >= patience:
            break
    b = int(np.argmin(costs_a))
    tour = node_tour_from_clusters(cl, pop_o[b], pop_f[b])
    cost = float(nm.C[tour, np.roll(tour, -1)].sum())
    return MemeticResult(tour, cost, best_hist, mean_hist, gen, evals)
