"""Exact solvers for the closed-tour node model (they certify optimality).

- :func:`brute_force_tour`: every permutation; the test oracle (N ≤ 9).
- :func:`held_karp_tour`: Held–Karp dynamic programme over subsets, O(2^N N²),
  vectorised per subset with numpy (N ≤ 15 or so).
- :func:`ilp_tour`: the symmetric TSP as an integer programme (degree 2 at every
  node, forced edges fixed to 1) solved by HiGHS through :func:`scipy.optimize.milp`,
  adding the subtour-elimination constraint (Dantzig–Fulkerson–Johnson) of every
  subtour found until the solution is one tour. With ``mip_rel_gap = 0`` the final
  solution is a proven optimum. Seed 2's 21 points solve in well under a second.

All take the node model's true cost ``C`` plus its forced edges and return
``(tour, cost)`` with ``tour`` a closed node order.
"""

from __future__ import annotations

import itertools
import time

import numpy as np

from olp_ga.problem import NodeModel


def _rigorous_big_m(nm: NodeModel) -> np.ndarray:
    """Cost matrix where breaking a forced edge can never pay off: M > N max c."""
    C = nm.C
    M = (nm.n + 1) * float(C.max() if C.size else 0.0) + 1.0
    A = C + M
    np.fill_diagonal(A, 0.0)
    for u, v in nm.forced:
        A[u, v] = A[v, u] = 0.0
    return A


def _cycle_cost(C: np.ndarray, tour) -> float:
    t = np.asarray(tour)
    return float(C[t, np.roll(t, -1)].sum())


def brute_force_tour(nm: NodeModel) -> tuple[np.ndarray, float]:
    """Optimal closed tour by enumerating every permutation of nodes 1..N-1 (N ≤ 9)."""
    n = nm.n
    if n > 10:
        raise ValueError("brute force is for at most 10 nodes")
    A = _rigorous_big_m(nm)
    best, best_c = None, np.inf
    for perm in itertools.permutations(range(1, n)):
        t = (0,) + perm
        c = _cycle_cost(A, t)
        if c < best_c - 1e-12:
            best, best_c = t, c
    tour = np.asarray(best, dtype=np.int64)
    return tour, _cycle_cost(nm.C, tour)


def held_karp_tour(nm: NodeModel) -> tuple[np.ndarray, float]:
    """Optimal closed tour by the Held–Karp recursion.

    ``g(S, j) = min_{i ∈ S∖{j}} g(S∖{j}, i) + c(i, j)`` over subsets ``S`` of nodes
    1..N-1 with the tour fixed to start at node 0; the optimum is
    ``min_j g({1..N-1}, j) + c(j, 0)``.

    Returns
    -------
    tour : numpy.ndarray of int, shape (N,)
    cost : float
        In the metric's unit (forced edges and ``Z`` edges cost 0).
    """
    n = nm.n
    if n > 17:
        raise ValueError("Held–Karp here is for at most 17 nodes")
    A = _rigorous_big_m(nm)
    if n <= 3:
        tour = np.arange(n)
        return tour, _cycle_cost(nm.C, tour)
    m = n - 1  # nodes 1..n-1 as bits 0..m-1
    full = (1 << m) - 1
    g = np.full((1 << m, m), np.inf)
    parent = np.full((1 << m, m), -1, dtype=np.int8)
    for j in range(m):
        g[1 << j, j] = A[0, j + 1]
    D = A[1:, 1:]
    bits = [1 << j for j in range(m)]
    for S in range(1, full + 1):
        if S & (S - 1) == 0:
            continue
        members = [j for j in range(m) if S & bits[j]]
        prev = np.stack([g[S ^ bits[j]] for j in members])  # (|S|, m): g(S\{j}, i)
        tot = prev + D[:, members].T  # + c(i, j)
        arg = np.argmin(tot, axis=1)
        g[S, members] = tot[np.arange(len(members)), arg]
        parent[S, members] = arg
    final = g[full] + A[1:, 0]
    j = int(np.argmin(final))
    path = []
    S = full
    while j >= 0:
        path.append(j + 1)
        pj = int(parent[S, j])
        S ^= bits[j]
        j = pj if S else -1
    tour = np.asarray([0] + path[::-1], dtype=np.int64)
    return tour, _cycle_cost(nm.C, tour)


def _components(n: int, edges: list[tuple[int, int]]) -> list[list[int]]:
    adj: list[list[int]] = [[] for _ in range(n)]
    for u, v in edges:
        adj[u].append(v)
        adj[v].append(u)
    seen = [False] * n
    comps = []
    for s in range(n):
        if seen[s]:
            continue
        comp, stack = [], [s]
        seen[s] = True
        while stack:
            u = stack.pop()
            comp.append(u)
            for w in adj[u]:
                if not seen[w]:
                    seen[w] = True
                    stack.append(w)
        comps.append(sorted(comp))
    return comps


def _tour_from_edges(n: int, edges: list[tuple[int, int]]) -> np.ndarray:
    adj: list[list[int]] = [[] for _ in range(n)]
    for u, v in edges:
        adj[u].append(v)
        adj[v].append(u)
    tour, prev, cur = [0], -1, 0
    while len(tour) < n:
        nxt = adj[cur][0] if adj[cur][0] != prev else adj[cur][1]
        tour.append(nxt)
        prev, cur = cur, nxt
    return np.asarray(tour, dtype=np.int64)


def ilp_tour(nm: NodeModel, *, time_limit_s: float = 30.0, upper_bound: float | None = None
             ) -> tuple[np.ndarray | None, float, bool]:
    """Proven-optimal closed tour by integer programming with lazy subtour cuts.

    Parameters
    ----------
    time_limit_s : float
        Give up (returning ``proven = False``) after this many seconds in total.
    upper_bound : float, optional
        Cost of a known tour (unused by HiGHS here; kept for the caller's report).

    Returns
    -------
    tour : numpy.ndarray or None
    cost : float
    proven : bool
        True when the returned tour is a certified optimum.
    """
    from scipy.optimize import Bounds, LinearConstraint, milp
    from scipy.sparse import coo_matrix, vstack

    n = nm.n
    if n < 3:
        tour = np.arange(n)
        return tour, _cycle_cost(nm.C, tour), True
    iu, ju = np.triu_indices(n, 1)
    ne = iu.size
    cost = nm.C[iu, ju]
    eid = {}
    for e, (u, v) in enumerate(zip(iu.tolist(), ju.tolist())):
        eid[(u, v)] = e
    lb = np.zeros(ne)
    for u, v in nm.forced:
        lb[eid[(min(u, v), max(u, v))]] = 1.0
    rows = np.concatenate([iu, ju])
    cols = np.concatenate([np.arange(ne), np.arange(ne)])
    A_deg = coo_matrix((np.ones(2 * ne), (rows, cols)), shape=(n, ne)).tocsr()
    cuts: list = []
    rhs: list[float] = []
    t0 = time.perf_counter()
    integrality = np.ones(ne)
    while True:
        left = time_limit_s - (time.perf_counter() - t0)
        if left <= 0:
            return None, float("inf"), False
        A = vstack([A_deg] + cuts).tocsr() if cuts else A_deg
        lo = np.concatenate([np.full(n, 2.0), np.full(len(cuts), -np.inf)])
        hi = np.concatenate([np.full(n, 2.0), np.asarray(rhs, float)])
        res = milp(cost, constraints=LinearConstraint(A, lo, hi), integrality=integrality,
                   bounds=Bounds(lb, np.ones(ne)),
                   options={"mip_rel_gap": 0.0, "time_limit": max(left, 0.1), "disp": False})
        if res.x is None or res.status not in (0,):
            return None, float("inf"), False
        x = np.round(res.x).astype(int)
        edges = [(int(iu[e]), int(ju[e])) for e in np.nonzero(x)[0]]
        comps = _components(n, edges)
        if len(comps) == 1:
            tour = _tour_from_edges(n, edges)
            return tour, _cycle_cost(nm.C, tour), True
        for comp in comps:
            cs = set(comp)
            es = [eid[(u, v)] for u in comp for v in comp if u < v]
            row = coo_matrix((np.ones(len(es)), (np.zeros(len(es), int), es)), shape=(1, ne)).tocsr()
            cuts.append(row)
            rhs.append(len(cs) - 1.0)
