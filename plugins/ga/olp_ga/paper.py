"""Paper mode: the GA of seed 1 §5.2 with seed 2's settings.

- Chromosome (seed 1 Fig. 15): one gene per seam (the task index, which carries the
  seam's assembly and path IDs); ``R − 1`` cut points split it into the robots'
  parts, robot ``r`` owning genes ``cuts[r]:cuts[r+1]`` (its zone on the gantry).
  The weld direction of each seam is not a gene: for a given order the cheapest
  directions follow exactly from a two-state dynamic programme
  (:func:`olp_ga.problem.best_directions`).
- Crossover: PMX (:func:`pmx`) with the mapping resolved by transitivity; with
  several robots the two crossover points are one robot's cut points (so a child
  takes that robot's part from the other parent), with one robot two random points.
- Mutation: the spatially adaptive Gaussian rate of eq. 14 (:func:`mutation_rate`):
  the gene to mutate is drawn with probability ∝ ``y(x)``, high near a separation
  layer; with probability ``y`` a seam beside an inner layer moves across the cut
  point to the neighbouring robot, otherwise it swaps place with another seam of its
  robot.
- Selection: rank selection of eqs. 15–16 (:func:`rank_value`, :func:`rank_position`).
- Termination (seed 2): the best cost repeats ``repeat`` generations in a row, or
  ``generations`` are done. One elite survives each generation.
- Fitness: travel cost (metric unit); with several robots the makespan
  ``max_r(weld_r + travel_r)`` (mm, constant speed as seed 1 argues) plus a penalty
  for every seam outside its robot's reach band and every overlap of neighbouring
  robots' work along the gantry (seed 1's selection constraints (i)–(ii)).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from olp_ga.problem import TaskProblem, best_directions


# ----------------------------------------------------------------------------------
# operators (each one a paper equation or worked example)
# ----------------------------------------------------------------------------------


def pmx_mapping(middle_child1, middle_child2) -> dict[int, int]:
    """PMX mapping between the two exchanged parts, reduced by transitivity.

    Seed 1's example: parts (3 7 6 9) and (4 5 6 7) relate 3↔4, 7↔5, 6↔6, 9↔7, which
    transitivity reduces to 3↔4, 9↔5, 6↔6.

    Returns
    -------
    dict
        ``{gene of part 1: gene of part 2}`` for the reduced pairs.
    """
    s1 = [int(x) for x in middle_child1]
    s2 = [int(x) for x in middle_child2]
    to2 = dict(zip(s1, s2))
    in1, in2 = set(s1), set(s2)
    out: dict[int, int] = {}
    for a, b in zip(s1, s2):
        if a == b:
            out[a] = b
        elif a not in in2:
            g = b
            while g in in1:
                g = to2[g]
            out[a] = g
    return out


def _pmx_child(outer: np.ndarray, middle: np.ndarray, a: int, b: int) -> np.ndarray:
    child = outer.copy()
    child[a:b] = middle[a:b]
    m = {int(x): int(y) for x, y in zip(middle[a:b], outer[a:b])}
    for i in list(range(0, a)) + list(range(b, outer.size)):
        g = int(outer[i])
        while g in m:
            g = m[g]
        child[i] = g
    return child


def pmx(p1, p2, a: int, b: int) -> tuple[np.ndarray, np.ndarray]:
    """Partially matched crossover of seed 1 §5.2 with crossover points ``a < b``.

    ``C1`` takes ``P2[a:b]`` and ``C2`` takes ``P1[a:b]``; every other gene is inherited
    by position from the other parent unless it clashes, in which case the mapping
    (by transitivity) replaces it.

    Parameters
    ----------
    p1, p2 : array_like of int, shape (k,)
        Parent permutations.
    a, b : int
        Crossover points (0-based; the exchanged part is ``[a, b)``).

    Returns
    -------
    (C1, C2) : tuple of numpy.ndarray, shape (k,)
    """
    p1 = np.asarray(p1)
    p2 = np.asarray(p2)
    return _pmx_child(p1, p2, a, b), _pmx_child(p2, p1, a, b)


def mutation_rate(x, n_robots: int, k: float = 1.0, sigma: float = 0.25) -> np.ndarray:
    """Seed 1 eq. 14: ``y = k exp(−(x − x_i)² / (2σ²))`` at the nearest separation layer.

    Parameters
    ----------
    x : array_like
        Position along the gantry in zone units: robot ``r``'s zone spans ``[r, r+1]``,
        so the separation layers sit at ``x_i = i``, ``i = 0..n_robots``.
    n_robots : int
    k, sigma : float
        Seed 1 uses ``k = 1``, ``σ = 0.25`` (68 % of the area within ±σ of a layer).

    Returns
    -------
    numpy.ndarray
        Mutation rate, ``k`` on a layer and ``k e^{-2}`` at a zone's centre.
    """
    u = np.asarray(x, dtype=float)
    layers = np.arange(n_robots + 1, dtype=float)
    d = np.min(np.abs(u[..., None] - layers), axis=-1)
    return k * np.exp(-(d * d) / (2.0 * sigma * sigma))


def rank_value(r, bias: float = 1.5) -> np.ndarray:
    """Seed 1 eq. 15: ``(bias − sqrt(bias² − 4(bias − 1) r)) / (2 (bias − 1))``.

    Maps a uniform draw ``r`` in [0, 1) to a rank fraction in [0, 1) whose density
    ``bias − 2(bias − 1) v`` is ``bias`` at the best rank and ``2 − bias`` at the worst
    (1 < bias ≤ 2). ``bias = 1`` is the uniform limit.
    """
    r = np.asarray(r, dtype=float)
    if bias == 1.0:
        return r
    return (bias - np.sqrt(bias * bias - 4.0 * (bias - 1.0) * r)) / (2.0 * (bias - 1.0))


def rank_position(value, size: int) -> np.ndarray:
    """Seed 1 eq. 16: position ``range − (base + value)`` of the selected chromosome.

    The population (``range`` = ``size`` chromosomes) is sorted from worst (position 0)
    to best (position ``size − 1``, the *base* of the count being that last position):
    the rank fraction ``value`` counts back from the best, so the selected position is
    ``size − 1 − ⌊size·value⌋``.
    """
    v = np.asarray(value, dtype=float)
    return (size - 1 - np.floor(v * size)).astype(np.int64).clip(0, size - 1)


# ----------------------------------------------------------------------------------
# the GA
# ----------------------------------------------------------------------------------


@dataclass
class PaperSettings:
    """Seed 2's settings by default: population 500, crossover 0.8, mutation 0.2."""

    population: int = 500
    crossover_rate: float = 0.8
    mutation_rate: float = 0.2
    generations: int = 200
    repeat: int = 50
    """Stop when the best cost has repeated this many generations in a row (seed 2)."""
    bias: float = 1.5
    k: float = 1.0
    sigma: float = 0.25
    penalty: float | None = None


@dataclass
class MultiRobotSetup:
    """How tasks relate to the robots in paper mode.

    ``gantry_u`` (k,): each task's position along the gantry in zone units (eq. 14);
    ``allowed`` (k, R): whether robot r may weld task i (its reach band);
    ``weld`` (k,): weld length per task (mm); ``x_lo``/``x_hi`` (k,): the task's extent
    along the gantry (mm); ``initial`` (k,): the zone allotment (robot per task).
    """

    gantry_u: np.ndarray
    allowed: np.ndarray
    weld: np.ndarray
    x_lo: np.ndarray
    x_hi: np.ndarray
    initial: np.ndarray

    @property
    def robots(self) -> int:
        return int(self.allowed.shape[1])


@dataclass
class PaperResult:
    order: np.ndarray
    reversed: np.ndarray
    cuts: np.ndarray
    cost: float
    fitness: float
    best: list[float] = field(default_factory=list)
    mean: list[float] = field(default_factory=list)
    generations: int = 0
    stopped: bool = False
    """True when ``watch`` stopped the run before its own stopping rule."""


def _segmented_costs(problem: TaskProblem, pop: np.ndarray, cuts: np.ndarray, R: int):
    """Per-robot travel (P, R) and directions (P, k) for open paths per robot."""
    P, k = pop.shape
    E = problem.E
    ent = np.stack([problem.entry[pop], problem.exit[pop]], axis=2)
    ext = np.stack([problem.exit[pop], problem.entry[pop]], axis=2)
    owner = np.zeros((P, k), np.int64)
    for r in range(1, R):
        owner += (np.arange(k)[None, :] >= cuts[:, r:r + 1])
    brk = owner[:, 1:] != owner[:, :-1]  # (P, k-1)
    cost = np.zeros((P, 2))
    back = np.zeros((P, k, 2), np.int64)
    rows = np.arange(P)
    for i in range(1, k):
        trans = E[ext[:, i - 1, :, None], ent[:, i, None, :]] * (~brk[:, i - 1])[:, None, None]
        tot = cost[:, :, None] + trans
        back[:, i, :] = np.argmin(tot, axis=1)
        cost = np.take_along_axis(tot, back[:, i, None, :], axis=1)[:, 0, :]
    last = np.argmin(cost, axis=1)
    rev = np.zeros((P, k), np.int64)
    rev[:, k - 1] = last
    for i in range(k - 1, 0, -1):
        rev[:, i - 1] = back[rows, i, rev[:, i]]
    e_in = np.take_along_axis(ent, rev[:, :, None], axis=2)[:, :, 0]
    e_out = np.take_along_axis(ext, rev[:, :, None], axis=2)[:, :, 0]
    step = E[e_out[:, :-1], e_in[:, 1:]] * ~brk
    per = np.zeros((P, R))
    np.add.at(per, (np.repeat(rows, k - 1), owner[:, 1:].ravel()), step.ravel())
    return per, rev.astype(bool), owner


def _multi_fitness(problem, setup: MultiRobotSetup, pop, cuts, penalty):
    R = setup.robots
    per, rev, owner = _segmented_costs(problem, pop, cuts, R)
    weld = np.zeros_like(per)
    P, k = pop.shape
    rows = np.repeat(np.arange(P), k)
    np.add.at(weld, (rows, owner.ravel()), setup.weld[pop].ravel())
    makespan = (weld + per).max(axis=1)
    bad = (~setup.allowed[pop, owner]).sum(axis=1).astype(float)
    lo = np.full((P, R), np.inf)
    hi = np.full((P, R), -np.inf)
    np.minimum.at(lo, (rows, owner.ravel()), setup.x_lo[pop].ravel())
    np.maximum.at(hi, (rows, owner.ravel()), setup.x_hi[pop].ravel())
    for r in range(R - 1):
        bad += (hi[:, r] > lo[:, r + 1]) & np.isfinite(hi[:, r]) & np.isfinite(lo[:, r + 1])
    fit = makespan + 1e-3 * per.sum(axis=1) + penalty * bad
    return fit, per, rev


def paper_ga(problem: TaskProblem, seed: int, settings: PaperSettings | None = None,
             setup: MultiRobotSetup | None = None, watch=None) -> PaperResult:
    """Run the paper-mode GA.

    Parameters
    ----------
    problem : TaskProblem
        All tasks (with several robots: open paths per robot, no fixed start).
    seed : int
    settings : PaperSettings
    setup : MultiRobotSetup, optional
        Zones and reach of several robots; ``None`` = one robot.
    watch : callable, optional
        ``watch(generation, best_fitness) -> bool``, called once per generation; ``True``
        stops the run, which returns the best order of the last evaluated population.
        It draws no random numbers: without a stop the result is unchanged.

    Returns
    -------
    PaperResult
        Best order (k,), its directions, cut points (R+1,), travel cost (metric unit;
        summed over robots) and fitness, with best/mean fitness per generation.
    """
    s = settings or PaperSettings()
    rng = np.random.default_rng(seed)
    k = problem.k
    R = 1 if setup is None else setup.robots
    P = max(2, s.population)
    span = float(problem.E.max()) if problem.E.size else 1.0
    if setup is None:
        u_task = np.full(k, 0.5)
        rate_task = np.ones(k)  # no gantry positions known: every gene alike
    else:
        u_task = setup.gantry_u
        span += float(setup.weld.sum())
        rate_task = mutation_rate(u_task, R, s.k, s.sigma) if k else np.zeros(0)
    penalty = s.penalty if s.penalty is not None else 10.0 * (span * k + 1.0)

    # initial population: random orders within the zone allotment
    pop = np.empty((P, k), np.int64)
    cuts = np.zeros((P, R + 1), np.int64)
    if R == 1:
        for p in range(P):
            pop[p] = rng.permutation(k)
        cuts[:, 1] = k
        if problem.start is not None and not problem.closed:
            for p in range(P):  # the fixed start stays first
                row = pop[p]
                j = int(np.nonzero(row == problem.start)[0][0])
                row[0], row[j] = row[j], row[0]
    else:
        groups = [np.nonzero(setup.initial == r)[0] for r in range(R)]
        sizes = np.array([g.size for g in groups])
        for p in range(P):
            pop[p] = np.concatenate([rng.permutation(g) for g in groups])
            cuts[p] = np.r_[0, np.cumsum(sizes)]

    def evaluate(pop, cuts):
        if R == 1:
            c, rev = best_directions(problem, pop)
            return c, c, rev
        fit, per, rev = _multi_fitness(problem, setup, pop, cuts, penalty)
        return fit, per.sum(axis=1), rev

    fit, travel, rev = evaluate(pop, cuts)
    best_hist, mean_hist = [], []
    best_fit, same = np.inf, 0
    fixed_first = R == 1 and problem.start is not None and not problem.closed
    gen = 0
    stopped = False
    for gen in range(1, s.generations + 1):  # noqa: B007 - the generation count is returned after the loop
        order = np.argsort(-fit, kind="stable")  # worst first, best last (eq. 16)
        pop, cuts, fit, travel, rev = pop[order], cuts[order], fit[order], travel[order], rev[order]
        best_hist.append(float(fit[-1]))
        mean_hist.append(float(fit.mean()))
        if not np.isfinite(best_fit) or fit[-1] < best_fit - 1e-9 * max(1.0, abs(best_fit)):
            best_fit, same = float(fit[-1]), 1
        else:
            same += 1
        if same >= s.repeat:
            break
        if watch is not None and watch(gen, float(fit[-1])):
            stopped = True
            break
        new_pop = np.empty_like(pop)
        new_cuts = np.empty_like(cuts)
        new_pop[0], new_cuts[0] = pop[-1], cuts[-1]  # elitism
        filled = 1
        while filled < P:
            i1, i2 = rank_position(rank_value(rng.random(2), s.bias), P)
            c1, c2 = pop[i1].copy(), pop[i2].copy()
            k1, k2 = cuts[i1].copy(), cuts[i2].copy()
            if k >= 2 and rng.random() < s.crossover_rate:
                k2 = cuts[i1].copy()  # both children keep P1's cut points (the exchanged part is P1's robot r)
                if R > 1:
                    r = int(rng.integers(R))
                    a, b = int(cuts[i1][r]), int(cuts[i1][r + 1])
                else:
                    lo = 1 if fixed_first else 0
                    a, b = np.sort(rng.choice(np.arange(lo, k + 1), size=2, replace=False))
                if b > a:
                    c1, c2 = pmx(pop[i1], pop[i2], int(a), int(b))
            for child, ck in ((c1, k1), (c2, k2)):
                if filled >= P:
                    break
                if k >= 2 and rng.random() < s.mutation_rate:
                    _mutate(child, ck, rate_task, u_task, R, rng, fixed_first)
                new_pop[filled], new_cuts[filled] = child, ck
                filled += 1
        pop, cuts = new_pop, new_cuts
        fit, travel, rev = evaluate(pop, cuts)
    b = int(np.argmin(fit))
    return PaperResult(pop[b].copy(), rev[b].copy(), cuts[b].copy(), float(travel[b]), float(fit[b]),
                       best_hist, mean_hist, gen, stopped)


def _mutate(child: np.ndarray, cuts: np.ndarray, rate_task: np.ndarray, gantry_u: np.ndarray, R: int, rng,
            fixed_first: bool) -> None:
    """Eq. 14 mutation in place: choose a gene by its rate; move it across a cut point
    (several robots, near an inner layer) or swap it within its robot's part."""
    k = child.size
    lo = 1 if fixed_first else 0
    w = rate_task[child[lo:]]
    if w.sum() <= 0:
        return
    g = lo + int(rng.choice(k - lo, p=w / w.sum()))
    r = int(np.searchsorted(cuts, g, side="right") - 1)
    r = min(max(r, 0), R - 1)
    if R > 1 and rng.random() < rate_task[child[g]]:
        # across the separation layer the seam lies beside: left (r-1) or right (r+1)
        target = r - 1 if gantry_u[child[g]] < r + 0.5 else r + 1
        if 0 <= target < R and cuts[r + 1] - cuts[r] > 1:
            gene = child[g]
            rest = np.delete(child, g)
            if target < r:  # append into robot r-1's part; robot r's first cut moves right
                pos = int(rng.integers(cuts[target], cuts[r] + 1))
                cuts[r] += 1
            else:  # into robot r+1's part; robot r's last cut moves left
                pos = int(rng.integers(cuts[r + 1] - 1, cuts[r + 2]))
                cuts[r + 1] -= 1
            child[:] = np.insert(rest, pos, gene)
            return
    a, b = int(cuts[r]), int(cuts[r + 1])
    a = max(a, lo)
    if b - a >= 2:
        h = int(rng.integers(a, b - 1))
        h = h + 1 if h >= g else h
        child[g], child[h] = child[h], child[g]
