"""The ordering problem: tasks with an entry and an exit, and its closed-tour node model.

A *task* is a spot/point (entry = exit) or a seam (entry = start, exit = end when
welded forward; swapped when reversed). Travel from one task to the next costs
``E[exit, entry]`` in the metric's unit (mm, degrees or seconds).

Every variant is turned into one symmetric closed tour over *nodes* (the task
endpoints, plus a dummy node ``Z`` for open paths), so that one solver handles them
all (sequencing_anchors §5):

- a seam's two endpoints are joined by a *forced* edge of cost 0 (the weld itself);
  the side on which the tour enters the pair gives the weld direction;
- open path (free ends): ``Z`` costs 0 to every node and the tour is cut at ``Z``;
- fixed start task ``s`` (open): the edge ``Z – entry(s)`` is forced too;
- closed tour: no ``Z``; a fixed start only rotates the result.

For local search every non-forced edge gets ``+M`` (``M > 3 max c``), which leaves
move deltas of tours that keep all forced edges unchanged and makes every 2-opt or
Or-opt move that would break a forced edge non-improving.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class TaskProblem:
    """``k`` tasks over an endpoint cost matrix.

    Parameters
    ----------
    E : numpy.ndarray, shape (m, m)
        Symmetric travel cost between endpoints (metric unit), zero diagonal.
    entry, exit : numpy.ndarray of int, shape (k,)
        Endpoint index where task ``i`` is entered / left when done forward;
        ``entry[i] == exit[i]`` for a point task.
    closed : bool
        Return to the first task at the end (closed tour) instead of an open path.
    start : int or None
        Task index that must come first (entered forward); ``None`` = free.
    """

    E: np.ndarray
    entry: np.ndarray
    exit: np.ndarray
    closed: bool = False
    start: int | None = None

    def __post_init__(self) -> None:
        self.E = np.asarray(self.E, dtype=float)
        self.entry = np.asarray(self.entry, dtype=np.int64)
        self.exit = np.asarray(self.exit, dtype=np.int64)
        if self.start is not None and not 0 <= self.start < self.k:
            raise ValueError(f"start task {self.start} is not among the {self.k} tasks")

    @property
    def k(self) -> int:
        return int(self.entry.size)

    @property
    def has_directions(self) -> bool:
        return bool(np.any(self.entry != self.exit))

    @classmethod
    def from_points(cls, C, *, closed: bool = False, start: int | None = None) -> "TaskProblem":
        """Point tasks (spots, joint configurations) with cost matrix ``C`` (n, n)."""
        n = np.asarray(C).shape[0]
        idx = np.arange(n)
        return cls(np.asarray(C, float), idx, idx.copy(), closed=closed, start=start)

    @classmethod
    def from_seams(cls, E, *, closed: bool = False, start: int | None = None) -> "TaskProblem":
        """Seam tasks over endpoints ``(2i, 2i+1)`` = (start, end) of seam ``i``; E is (2k, 2k)."""
        m = np.asarray(E).shape[0]
        return cls(np.asarray(E, float), np.arange(0, m, 2), np.arange(1, m, 2), closed=closed, start=start)


@dataclass
class NodeModel:
    """The closed-tour node model of a :class:`TaskProblem`.

    ``C`` (N, N) is the true cost (forced edges 0, ``Z`` edges 0); ``CM`` adds ``M`` to
    every non-forced edge. ``partner[u]`` is the node joined to ``u`` by a forced pair
    edge of a seam (−1 if none); ``task[u]`` the task of node ``u`` (−1 for ``Z``);
    ``is_exit[u]`` whether ``u`` is the task's forward exit endpoint.
    """

    problem: TaskProblem
    C: np.ndarray
    CM: np.ndarray
    M: float
    partner: np.ndarray
    task: np.ndarray
    is_exit: np.ndarray
    z: int | None
    entry_nodes: np.ndarray
    start_node: int = -1
    forced: list[tuple[int, int]] = field(default_factory=list)

    @property
    def n(self) -> int:
        return int(self.C.shape[0])

    def entry_node(self, task: int) -> int:
        return int(self.entry_nodes[task])

    def forced_mask(self) -> np.ndarray:
        """Boolean (N, N) matrix of forced edges."""
        f = np.zeros((self.n, self.n), bool)
        for u, v in self.forced:
            f[u, v] = f[v, u] = True
        return f


def node_model(problem: TaskProblem) -> NodeModel:
    """Build the closed-tour node model (see the module docstring)."""
    E = problem.E
    ep: list[int] = []
    task: list[int] = []
    is_exit: list[bool] = []
    entry_node = np.empty(problem.k, dtype=np.int64)
    pairs: list[tuple[int, int]] = []
    for i in range(problem.k):
        entry_node[i] = len(ep)
        ep.append(int(problem.entry[i]))
        task.append(i)
        is_exit.append(False)
        if problem.exit[i] != problem.entry[i]:
            pairs.append((len(ep) - 1, len(ep)))
            ep.append(int(problem.exit[i]))
            task.append(i)
            is_exit.append(True)
    epa = np.asarray(ep)
    nt = len(ep)
    open_path = not problem.closed
    n = nt + (1 if open_path else 0)
    C = np.zeros((n, n))
    C[:nt, :nt] = E[np.ix_(epa, epa)]
    partner = np.full(n, -1, dtype=np.int64)
    forced = list(pairs)
    for u, v in pairs:
        C[u, v] = C[v, u] = 0.0
        partner[u], partner[v] = v, u
    z = nt if open_path else None
    start_node = -1
    if z is not None and problem.start is not None:
        start_node = int(entry_node[problem.start])
        forced.append((z, start_node))
    maxc = float(C.max()) if C.size else 0.0
    M = 3.0 * maxc + 1.0
    CM = C + M
    np.fill_diagonal(CM, 0.0)
    for u, v in forced:
        CM[u, v] = CM[v, u] = 0.0
    task.extend([-1] * (n - nt))
    is_exit.extend([False] * (n - nt))
    return NodeModel(problem, C, CM, M, partner, np.asarray(task), np.asarray(is_exit), z, entry_node,
                     start_node, forced)


def tour_is_feasible(nm: NodeModel, tour) -> bool:
    """True when the closed node tour visits every node once and keeps every forced edge."""
    t = np.asarray(tour)
    if t.size != nm.n or np.unique(t).size != nm.n:
        return False
    pos = np.empty(nm.n, dtype=np.int64)
    pos[t] = np.arange(nm.n)
    for u, v in nm.forced:
        d = abs(int(pos[u]) - int(pos[v]))
        if d not in (1, nm.n - 1):
            return False
    return True


def tasks_from_tour(nm: NodeModel, tour) -> tuple[list[int], list[bool]]:
    """Task order and per-task ``reversed`` flags read off a closed node tour.

    Open paths are cut at ``Z``; a fixed start comes first; closed tours start at the
    fixed start task (or task 0).
    """
    t = [int(x) for x in tour]
    n = len(t)
    p = nm.problem
    if nm.z is not None:
        i = t.index(nm.z)
        seq = t[i + 1:] + t[:i]
        if p.start is not None and seq[0] != nm.entry_node(p.start):
            seq.reverse()
    else:
        first = nm.entry_node(p.start if p.start is not None else 0)
        i = t.index(first)
        seq = t[i:] + t[:i]
        partner = int(nm.partner[first])
        if partner >= 0 and seq[-1] == partner:
            # the pair is entered at ``first`` from the far side: start with the partner
            seq = [partner] + seq[:-1]
    order: list[int] = []
    rev: list[bool] = []
    j = 0
    while j < len(seq):
        u = seq[j]
        order.append(int(nm.task[u]))
        rev.append(bool(nm.is_exit[u]))
        j += 2 if nm.partner[u] >= 0 else 1
    assert len(order) == p.k, (len(order), p.k, n)
    return order, rev


def tour_from_tasks(nm: NodeModel, order, reversed_) -> np.ndarray:
    """The closed node tour of a task order with directions (inverse of :func:`tasks_from_tour`)."""
    seq: list[int] = []
    for t, r in zip(order, reversed_):
        a = nm.entry_node(int(t))
        b = int(nm.partner[a])
        if b < 0:
            seq.append(a)
        else:
            seq.extend([b, a] if r else [a, b])
    if nm.z is not None:
        seq = [nm.z] + seq
    return np.asarray(seq, dtype=np.int64)


def order_cost(problem: TaskProblem, order, reversed_=None) -> float:
    """Travel cost of tasks done in ``order`` with directions ``reversed_`` (metric unit)."""
    o = np.asarray(order, dtype=np.int64)
    r = np.zeros(o.size, bool) if reversed_ is None else np.asarray(reversed_, bool)
    ent = np.where(r, problem.exit[o], problem.entry[o])
    ext = np.where(r, problem.entry[o], problem.exit[o])
    c = float(problem.E[ext[:-1], ent[1:]].sum()) if o.size > 1 else 0.0
    if problem.closed and o.size > 1:
        c += float(problem.E[ext[-1], ent[0]])
    return c


def best_directions(problem: TaskProblem, orders) -> tuple[np.ndarray, np.ndarray]:
    """Cheapest directions for fixed task orders, by a two-state dynamic programme.

    Exact for each given order: state = (position, direction of the task there).

    Parameters
    ----------
    orders : array_like of int, shape (P, k)
        P task orders (a population).

    Returns
    -------
    costs : numpy.ndarray, shape (P,)
        Travel cost of each order with its best directions.
    reversed : numpy.ndarray of bool, shape (P, k)
    """
    o = np.atleast_2d(np.asarray(orders, dtype=np.int64))
    P, k = o.shape
    E = problem.E
    ent = np.stack([problem.entry[o], problem.exit[o]], axis=2)  # (P, k, dir)
    ext = np.stack([problem.exit[o], problem.entry[o]], axis=2)
    fixed_first = problem.start is not None and not problem.closed
    if not problem.has_directions:
        rev = np.zeros((P, k), bool)
        c = E[ext[:, :-1, 0], ent[:, 1:, 0]].sum(axis=1) if k > 1 else np.zeros(P)
        if problem.closed and k > 1:
            c = c + E[ext[:, -1, 0], ent[:, 0, 0]]
        return c, rev
    firsts = (0,) if fixed_first else (0, 1)
    best_c = np.full(P, np.inf)
    best_r = np.zeros((P, k), bool)
    # closed tours: try both directions of the first task (the closing edge depends on it)
    for d0 in (firsts if problem.closed else (None,)):
        cost = np.zeros((P, 2))
        if d0 is not None:
            cost[:, 1 - d0] = np.inf
        elif fixed_first:
            cost[:, 1] = np.inf
        back = np.zeros((P, k, 2), dtype=np.int8)
        rows = np.arange(P)
        for i in range(1, k):
            # trans[p, a, b] = cost of leaving task i-1 in dir a and entering task i in dir b
            trans = E[ext[:, i - 1, :, None], ent[:, i, None, :]]
            tot = cost[:, :, None] + trans
            back[:, i, :] = np.argmin(tot, axis=1)
            cost = np.take_along_axis(tot, back[:, i, None, :].astype(np.int64), axis=1)[:, 0, :]
        if d0 is not None:
            cost = cost + E[ext[:, -1, :], ent[:, 0, d0][:, None]]
        last = np.argmin(cost, axis=1)
        c = cost[rows, last]
        r = np.zeros((P, k), np.int8)
        r[:, k - 1] = last
        for i in range(k - 1, 0, -1):
            r[:, i - 1] = back[rows, i, r[:, i]]
        better = c < best_c
        best_c = np.where(better, c, best_c)
        best_r[better] = r[better].astype(bool)
    return best_c, best_r
