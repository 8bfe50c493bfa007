"""Cluster sequences: the seam-level view of the node model (a GTSP with 2-node clusters).

The node model (:mod:`olp_ga.problem`) turns each seam into two endpoint nodes joined by
a forced edge; a node-level 2-opt or Or-opt would waste half its moves on forced
edges. The search (:mod:`olp_ga.compiled_search`) works on *clusters* instead: a
cluster is a seam (its two endpoint nodes), a point task (one node), the open path's
dummy node ``Z``, or, for an open path with a fixed start, the *depot* ``Z`` followed
by the start task (never flipped). A cyclic sequence of clusters with one orientation
bit each is a closed node tour of the node model; cluster ``order[0]`` (the *pinned*
cluster) never moves and never flips.

Costs are in the metric's unit (mm, degrees or seconds).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from olp_ga.problem import NodeModel



@dataclass
class Clusters:
    """The clusters of a node model (see the module docstring).

    Attributes
    ----------
    C : numpy.ndarray, shape (N, N)
        True node cost (metric unit), the node model's ``C``.
    nodes : list of numpy.ndarray of int
        Node ids of each cluster in forward order.
    first, last : numpy.ndarray of int, shape (K,)
        Entry and exit node of each cluster when not flipped.
    cluster_of : numpy.ndarray of int, shape (N,)
        Cluster of every node.
    pinned : int
        Cluster held at position 0, never flipped.
    z : int or None
        The open path's dummy node (never in a neighbour list).
    """

    C: np.ndarray
    nodes: list
    first: np.ndarray
    last: np.ndarray
    cluster_of: np.ndarray
    pinned: int
    z: int | None

    @property
    def K(self) -> int:
        return int(self.first.size)


def clusters_from_node_model(nm: NodeModel) -> Clusters:
    """Clusters of ``nm``: one per task, plus ``Z`` (alone, or as the depot with the start)."""
    p = nm.problem
    nodes: list[np.ndarray] = []
    task_cluster = np.empty(p.k, np.int64)
    for i in range(p.k):
        e = nm.entry_node(i)
        b = int(nm.partner[e])
        ids = [e] if b < 0 else [e, b]
        task_cluster[i] = len(nodes)
        nodes.append(ids)
    if nm.z is not None:
        if p.start is not None:
            c = int(task_cluster[p.start])
            nodes[c] = [nm.z] + nodes[c]
            pinned = c
        else:
            pinned = len(nodes)
            nodes.append([nm.z])
    else:
        pinned = int(task_cluster[p.start if p.start is not None else 0])
    nodes = [np.asarray(x, np.int64) for x in nodes]
    cluster_of = np.empty(nm.n, np.int64)
    for c, ids in enumerate(nodes):
        cluster_of[ids] = c
    first = np.array([x[0] for x in nodes], np.int64)
    last = np.array([x[-1] for x in nodes], np.int64)
    return Clusters(nm.C, nodes, first, last, cluster_of, pinned, nm.z)


def node_tour_from_clusters(cl: Clusters, order, flip) -> np.ndarray:
    """The closed node tour of a cluster sequence (``flip`` per cluster id)."""
    parts = [cl.nodes[c][::-1] if flip[c] else cl.nodes[c] for c in order]
    return np.concatenate(parts).astype(np.int64)


def clusters_from_node_tour(cl: Clusters, tour) -> tuple[np.ndarray, np.ndarray]:
    """Cluster order (pinned first, forward) and flip per cluster id of a feasible node tour."""
    t = np.asarray(tour, np.int64)
    n = t.size
    pn = cl.nodes[cl.pinned]
    i = int(np.nonzero(t == pn[0])[0][0])
    if pn.size > 1 and t[(i + 1) % n] != pn[1]:
        t = t[::-1]
        i = n - 1 - i
    t = np.roll(t, -i)
    order, flip = [], np.zeros(cl.K, bool)
    j = 0
    while j < n:
        c = int(cl.cluster_of[t[j]])
        order.append(c)
        flip[c] = bool(t[j] != cl.first[c])
        j += cl.nodes[c].size
    return np.asarray(order, np.int64), flip


def nearest_endpoints(cl: Clusters, k: int) -> np.ndarray:
    """``near[u]`` = the ``k`` nearest endpoint nodes of *other* clusters (``-1`` pads), shape (N, k).

    ``Z`` is never a neighbour (it costs 0 to everything) and has none.
    """
    C = cl.C
    n = C.shape[0]
    ends = np.unique(np.concatenate([cl.first, cl.last]))
    if cl.z is not None:
        ends = ends[ends != cl.z]
    near = np.full((n, max(k, 1)), -1, np.int64)
    if ends.size == 0:
        return near
    D = C[np.ix_(ends, ends)].copy()
    same = cl.cluster_of[ends][:, None] == cl.cluster_of[ends][None, :]
    D[same] = np.inf
    kk = min(k, ends.size - 1)
    if kk <= 0:
        return near
    idx = _first_k_stable(D, kk)
    ok = np.isfinite(np.take_along_axis(D, idx, axis=1))
    near[ends, :kk] = np.where(ok, ends[idx], -1)
    return near


def _first_k_stable(D: np.ndarray, k: int) -> np.ndarray:
    """``np.argsort(D, axis=1, kind="stable")[:, :k]`` (the ``k`` smallest of every row,
    ties by column) in O(n²) instead of O(n² log n): partition, then sort the few
    candidates at or below each row's ``k``-th value."""
    n, m = D.shape
    if k >= m or n * m <= 250_000:
        return np.argsort(D, axis=1, kind="stable")[:, :k]
    kth = np.partition(D, k - 1, axis=1)[:, k - 1:k]
    rows, cols = np.nonzero(D <= kth)
    order = np.lexsort((cols, D[rows, cols], rows))
    rows, cols = rows[order], cols[order]
    rank = np.arange(rows.size) - np.searchsorted(rows, rows, side="left")
    return cols[rank < k].reshape(n, k)
