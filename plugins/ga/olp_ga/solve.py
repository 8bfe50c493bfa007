"""One entry point for every solver: ``solve_tasks(problem, mode=...)``.

- ``default``: Held–Karp when the node model has at most ``held_karp_nodes`` nodes;
  otherwise the memetic GA (:mod:`olp_ga.memetic`, on seams with their direction
  choice and on points alike), after which the integer
  programme (:func:`olp_ga.exact.ilp_tour`) certifies the optimum when the model has
  at most ``exact_max_nodes`` nodes and it finishes within ``exact_time_s``.
- ``paper``: the GA of the seed papers (:mod:`olp_ga.paper`).
- ``sa``: seed 2's simulated annealing (:mod:`olp_ga.anneal`).
- ``exact``: the exact solver only (raises if it cannot prove an optimum).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from olp_ga.problem import TaskProblem, node_model, order_cost, tasks_from_tour

MODES = ("default", "paper", "sa", "exact")


@dataclass
class Solution:
    """A solved ordering: task order, directions, cost (metric unit), proof, history."""

    order: list[int]
    reversed: list[bool]
    cost: float
    optimal: bool
    seconds: float
    method: str
    best: list[float] = field(default_factory=list)
    mean: list[float] = field(default_factory=list)
    generations: int = 0
    stopped_by_time_limit: bool = False
    """True when ``time_limit_s`` ended the search: the order is the best found by then."""


def solve_tasks(problem: TaskProblem, *, mode: str = "default", seed: int = 0,
                held_karp_nodes: int = 12, exact_max_nodes: int = 60, exact_time_s: float = 30.0,
                paper=None, anneal_settings=None, memetic_options: dict | None = None,
                time_limit_s: float | None = None, progress=None) -> Solution:
    """Order the tasks of ``problem``.

    Parameters
    ----------
    problem : TaskProblem
    mode : {"default", "paper", "sa", "exact"}
    seed : int
        Seed of every random generator used (same seed, same result).
    held_karp_nodes, exact_max_nodes : int
        Node-model sizes up to which Held–Karp, and the certifying integer programme,
        run automatically.
    exact_time_s : float
        Time limit of the integer programme, seconds.
    paper : olp_ga.paper.PaperSettings, optional
    anneal_settings : olp_ga.anneal.AnnealSettings, optional
    memetic_options : dict, optional
        Keyword arguments of :func:`olp_ga.memetic.memetic_tour`.
    time_limit_s : float, optional
        Wall-clock limit, seconds: the GA (or SA) stops at its next check after it and
        returns the best order found so far (``stopped_by_time_limit``), and the
        certifying integer programme gets only the time left. ``None`` (the default):
        no limit, and the same seed gives the same order.
    progress : callable, optional
        ``progress(generation, best_cost, seconds)``, called at each check (after every
        locally optimised member, paper generation or SA chain). It does not change
        the result.

    Returns
    -------
    Solution
    """
    t0 = time.perf_counter()
    deadline = None if time_limit_s is None else t0 + time_limit_s
    watched = deadline is not None or progress is not None
    timed_out = False

    def watch(generation: int, best: float) -> bool:
        nonlocal timed_out
        now = time.perf_counter()
        if progress is not None:
            progress(generation, best, now - t0)
        timed_out = timed_out or (deadline is not None and now >= deadline)
        return timed_out

    hook = watch if watched else None
    k = problem.k
    if k == 0:
        return Solution([], [], 0.0, True, 0.0, "empty")
    if k == 1:
        return Solution([0], [False], 0.0, True, time.perf_counter() - t0, "trivial", [0.0], [0.0])
    if mode == "paper":
        from olp_ga.paper import paper_ga

        r = paper_ga(problem, seed, paper, watch=hook)
        return Solution(r.order.tolist(), r.reversed.tolist(), order_cost(problem, r.order, r.reversed), False,
                        time.perf_counter() - t0, "paper-ga", r.best, r.mean, r.generations, r.stopped)
    if mode == "sa":
        from olp_ga.anneal import anneal

        r = anneal(problem, seed, anneal_settings, watch=hook)
        return Solution(r.order, r.reversed, r.cost, False, time.perf_counter() - t0, "sa", r.best, r.current,
                        r.chains, r.stopped)
    if mode not in ("default", "exact"):
        raise ValueError(f"unknown mode {mode!r}; expected one of {', '.join(MODES)}")
    from olp_ga.exact import held_karp_tour, ilp_tour

    nm = node_model(problem)
    if nm.n <= held_karp_nodes:
        tour, cost = held_karp_tour(nm)
        order, rev = tasks_from_tour(nm, tour)
        c = order_cost(problem, order, rev)
        return Solution(order, rev, c, True, time.perf_counter() - t0, "held-karp", [c], [c], 0)
    best, mean, gens = [], [], 0
    tour = None
    optimal = False
    method = "ilp"
    if mode == "default":
        from olp_ga.memetic import memetic_tour

        m = memetic_tour(nm, seed, **(memetic_options or {}), watch=hook)
        tour, best, mean, gens, method = m.tour, m.best, m.mean, m.generations, "memetic-ga"
    ilp_s = exact_time_s if deadline is None else min(exact_time_s, deadline - time.perf_counter())
    if (nm.n <= exact_max_nodes or mode == "exact") and (ilp_s > 0 or tour is None):
        t_ilp, c_ilp, proven = ilp_tour(nm, time_limit_s=max(ilp_s, 0.1))
        if proven:
            optimal = True
            if tour is None or c_ilp < order_cost(problem, *tasks_from_tour(nm, tour)) - 1e-9:
                tour = t_ilp
            method = method + "+ilp" if method != "ilp" else "ilp"
        elif mode == "exact":
            raise TimeoutError(f"the exact solver did not prove an optimum within {ilp_s:g} s")
    order, rev = tasks_from_tour(nm, tour)
    c = order_cost(problem, order, rev)
    if not best:
        best, mean = [c], [c]
    return Solution(order, rev, c, optimal, time.perf_counter() - t0, method, best, mean, gens,
                    timed_out and not optimal)
