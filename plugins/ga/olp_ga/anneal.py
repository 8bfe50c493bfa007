"""Seed 2's simulated-annealing baseline: T = 6000, Markov chains of L = 4000 moves,
cooling T ← α T with α = 0.97.

A move reverses a random stretch of the order (a 2-opt move), which also flips the
direction of every seam in it (a stretch of one seam just flips it); it is accepted with the Metropolis rule
``exp(−Δ / T)``. The run stops when the cost at the end of a chain has repeated
(within ``tolerance``) ``repeat`` chains in a row, as seed 2 describes, or after
``max_chains`` chains. Deterministic for a seed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from olp_ga.problem import TaskProblem, order_cost


@dataclass
class AnnealSettings:
    temperature: float = 6000.0
    chain_length: int = 4000
    alpha: float = 0.97
    repeat: int = 30
    tolerance: float = 1e-6
    max_chains: int = 400


@dataclass
class AnnealResult:
    order: list[int]
    reversed: list[bool]
    cost: float
    best: list[float] = field(default_factory=list)
    current: list[float] = field(default_factory=list)
    chains: int = 0
    stopped: bool = False
    """True when ``watch`` stopped the run before its own stopping rule."""


def anneal(problem: TaskProblem, seed: int, settings: AnnealSettings | None = None,
           initial: list[int] | None = None, watch=None) -> AnnealResult:
    """Simulated annealing over task orders and directions.

    Parameters
    ----------
    problem : TaskProblem
    seed : int
    settings : AnnealSettings
    initial : list of int, optional
        Starting order (seed 2 starts from the user's order); default: as given.
    watch : callable, optional
        ``watch(chain, best_cost) -> bool``, called after every chain; ``True`` stops
        the run (the best order so far is returned). Without a stop the result is
        unchanged.

    Returns
    -------
    AnnealResult
        Best order, directions, cost (metric unit) and best/current cost per chain.
    """
    s = settings or AnnealSettings()
    rng = np.random.default_rng(seed)
    k = problem.k
    order = list(initial) if initial is not None else list(range(k))
    rev = [False] * k
    if problem.start is not None:
        j = order.index(problem.start)
        order[0], order[j] = order[j], order[0]
    E = problem.E.tolist()
    ent0, ext0 = problem.entry.tolist(), problem.exit.tolist()
    closed = problem.closed and k > 2
    dirs = problem.has_directions
    lo = 1 if (problem.start is not None and not problem.closed) else 0

    def N(p):  # entry endpoint of the task at position p
        t = order[p]
        return ext0[t] if rev[p] else ent0[t]

    def X(p):
        t = order[p]
        return ent0[t] if rev[p] else ext0[t]

    cur = order_cost(problem, order, rev)
    best = (cur, order[:], rev[:])
    T = s.temperature
    hist_best, hist_cur = [], []
    same, last = 0, None
    chains = 0
    stopped = False
    if k - lo < 2:
        return AnnealResult(order, rev, cur, [cur], [cur], 0)
    for chains in range(1, s.max_chains + 1):  # noqa: B007 - the chain count is returned after the loop
        ii = rng.integers(lo, k, size=s.chain_length)
        jj = rng.integers(lo, k, size=s.chain_length)
        uu = rng.random(s.chain_length)
        for i, j, u in zip(ii.tolist(), jj.tolist(), uu.tolist()):
            if i == j and not dirs:
                continue
            if i > j:
                i, j = j, i
            if closed and i == 0 and j == k - 1:
                continue
            d = 0.0
            if i > 0 or closed:
                a = X(i - 1)
                d += E[a][X(j)] - E[a][N(i)]
            if j < k - 1 or closed:
                b = N((j + 1) % k)
                d += E[N(i)][b] - E[X(j)][b]
            if d <= 0.0 or u < math.exp(-d / T):
                order[i:j + 1] = order[i:j + 1][::-1]
                rev[i:j + 1] = [not r for r in rev[i:j + 1][::-1]]
                cur += d
                if cur < best[0] - 1e-12:
                    best = (cur, order[:], rev[:])
        cur = order_cost(problem, order, rev)  # refresh (no drift)
        hist_best.append(best[0])
        hist_cur.append(cur)
        if last is not None and abs(cur - last) <= s.tolerance * max(1.0, abs(last)):
            same += 1
        else:
            same = 0
        last = cur
        if same >= s.repeat:
            break
        if watch is not None and watch(chains, best[0]):
            stopped = True
            break
        T *= s.alpha
    c, o, r = best
    return AnnealResult(o, r, order_cost(problem, o, r), hist_best, hist_cur, chains, stopped)
