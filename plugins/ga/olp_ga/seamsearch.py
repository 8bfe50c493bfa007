"""Seam-level local search for ordering with direction choice (a GTSP with 2-node clusters).

The node model (:mod:`olp_ga.problem`) turns each seam into two endpoint nodes joined by
a forced edge; a node-level 2-opt or Or-opt then wastes half its moves on forced edges.
Here the search works on *clusters* directly: a cluster is a seam (its two endpoint
nodes), a point task (one node), the open path's dummy node ``Z``, or, for an open path
with a fixed start, the *depot* ``Z`` followed by the start task (never flipped). A
cyclic sequence of clusters with one orientation bit each is a closed node tour of the
node model; cluster ``order[0]`` (the *pinned* cluster) never moves and never flips.

With ``IN[p]``/``OUT[p]`` the node where the cluster at position ``p`` is entered/left,
edge ``e_p = C[OUT[p], IN[p+1]]`` (positions modulo ``K``), the moves are

- **2-opt** ``(i, j)``, ``i < j``: reverse positions ``i+1 .. j`` *and flip every seam
  in them*; ``Δ = C[OUT_i, OUT_j] + C[IN_{i+1}, IN_{j+1}] − e_i − e_j``. With
  ``j = i + 1`` it is the single-seam flip.
- **Or-opt** ``(f, L, j, rev)``: move the chain of ``L = 1..3`` clusters at ``f ..
  l = f+L−1`` into edge ``e_j``, forward or reversed-and-flipped;
  ``Δ = C[OUT_{f−1}, IN_{l+1}] − e_{f−1} − e_l − e_j`` plus
  ``C[OUT_j, IN_f] + C[OUT_l, IN_{j+1}]`` (forward) or
  ``C[OUT_j, OUT_l] + C[IN_f, IN_{j+1}]`` (reversed).
- **or-3opt**: the same Or-opt for chains of any length whose removal joins an endpoint
  of an active edge to one of its nearest endpoints (a segment insertion, the 3-opt
  move a double bridge is made of), and moving the pinned cluster into any edge (on an
  open path: choosing new path ends, ``Δ = C[OUT_{K−1}, IN_1] − e_x``).
- **directions by dynamic programming** (:func:`flips_by_dp`): for a fixed order the best
  orientation of every cluster, exact, a 2-state DP in O(K).

Candidate moves come from neighbour lists (the ``k`` nearest endpoints of other
clusters): a move is tried when one of its new edges joins an endpoint to one of its
near neighbours, plus every move whose new edge touches the pinned cluster (its edges
cost 0 to anything on an open path). All candidates of a step are evaluated at once as
numpy arrays, O(|active| k); the best improving one is applied together with every
other improving one whose span of positions does not overlap (their gains add up), and
the clusters at the changed edges (and those that had an improving move) stay active.

Costs are in the metric's unit (mm, degrees or seconds).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from olp_ga.problem import NodeModel

EPS = 1e-9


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


def cluster_tour_cost(C: np.ndarray, IN: np.ndarray, OUT: np.ndarray) -> float:
    """Cost of the cyclic cluster sequence with entry nodes ``IN`` and exit nodes ``OUT`` (K,)."""
    return float(C[OUT, np.roll(IN, -1)].sum())


def flips_by_dp(cl: Clusters, order) -> tuple[float, np.ndarray, np.ndarray]:
    """Cheapest orientation of every cluster for the fixed cyclic ``order``.

    Exact: a dynamic programme over positions with two states (flipped or not), O(K).
    The pinned cluster at position 0 is tried both ways on a closed tour (on an open
    path it is ``Z`` or the depot, which never flips); when its flipped state wins, the
    same tour is returned walked the other way round, so the pinned cluster stays
    forward.

    Parameters
    ----------
    order : array_like of int, shape (K,)
        Cluster ids, ``order[0] == cl.pinned``.

    Returns
    -------
    cost : float
        Cost of the cyclic sequence with the best orientations (metric unit).
    order : numpy.ndarray of int, shape (K,)
        ``order``, or it reversed behind the pinned cluster.
    flip : numpy.ndarray of bool, shape (K,)
        Best orientation per cluster id.
    """
    o = np.asarray(order, np.int64)
    K = o.size
    flip = np.zeros(cl.K, bool)
    if K < 2:
        return 0.0, o.copy(), flip
    C = cl.C
    ins = np.stack([cl.first[o], cl.last[o]], axis=1)  # (K, 2): entry node per state
    outs = np.stack([cl.last[o], cl.first[o]], axis=1)
    # trans[p, a, b]: leave position p in state a, enter p+1 in state b
    trans = C[outs[:-1, :, None], ins[1:, None, :]].tolist()
    close = C[outs[-1][:, None], ins[0][None, :]].tolist()  # close[a][s0]
    inf = float("inf")
    starts = (0, 1) if cl.z is None and cl.first[o[0]] != cl.last[o[0]] else (0,)
    best, best_states = inf, None
    for s0 in starts:
        c0, c1 = (0.0, inf) if s0 == 0 else (inf, 0.0)
        back = []
        for tr in trans:
            a0 = c0 + tr[0][0]
            b0 = c1 + tr[1][0]
            a1 = c0 + tr[0][1]
            b1 = c1 + tr[1][1]
            back.append((0 if a0 <= b0 else 1, 0 if a1 <= b1 else 1))
            c0, c1 = min(a0, b0), min(a1, b1)
        f0, f1 = c0 + close[0][s0], c1 + close[1][s0]
        s = 0 if f0 <= f1 else 1
        if min(f0, f1) < best:
            best = min(f0, f1)
            states = [s]
            for bk in reversed(back):
                s = bk[s]
                states.append(s)
            best_states = states[::-1]
    st = np.asarray(best_states, bool)
    if st[0]:  # the pinned cluster flipped: walk the tour the other way round
        o = np.concatenate([o[:1], o[1:][::-1]])
        st = np.concatenate([[False], ~st[1:][::-1]])
    flip[o] = st
    return float(best), o, flip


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
    idx = np.argsort(D, axis=1, kind="stable")[:, :kk]
    ok = np.isfinite(np.take_along_axis(D, idx, axis=1))
    near[ends, :kk] = np.where(ok, ends[idx], -1)
    return near


class SeamSearch:
    """2-opt (with flips) + Or-opt (1–3 clusters, optional flip) over a cluster sequence.

    Parameters
    ----------
    cl : Clusters
    near_k : int
        Neighbours per endpoint node.
    or_max : int
        Longest chain moved by Or-opt.
    """

    def __init__(self, cl: Clusters, near_k: int = 10, or_max: int = 3, bridge: bool = True,
                 bridge_k: int = 5) -> None:
        self.cl = cl
        self.C = np.ascontiguousarray(cl.C, dtype=float)
        self.K = cl.K
        self.near = nearest_endpoints(cl, near_k)
        self.or_max = max(0, min(or_max, self.K - 3))
        self.eps = EPS * max(1.0, float(np.abs(self.C).max()) if self.C.size else 1.0)
        self.Ls = np.arange(1, self.or_max + 1)
        self.bridge = bridge
        self.bridge_k = max(1, min(bridge_k, self.near.shape[1]))

    # -- state ---------------------------------------------------------------------
    def state(self, order, flip):
        """Arrays ``(order, flip, pos, IN, OUT)`` of a cluster sequence (copies)."""
        o = np.asarray(order, np.int64).copy()
        f = np.asarray(flip, bool).copy()
        pos = np.empty(self.K, np.int64)
        pos[o] = np.arange(self.K)
        fo = f[o]
        IN = np.where(fo, self.cl.last[o], self.cl.first[o])
        OUT = np.where(fo, self.cl.first[o], self.cl.last[o])
        return o, f, pos, IN, OUT

    def cost(self, order, flip) -> float:
        _, _, _, IN, OUT = self.state(order, flip)
        return cluster_tour_cost(self.C, IN, OUT)

    # -- candidate moves -------------------------------------------------------------
    def _roles(self, v, pos, IN, OUT):
        """Position of node ``v``'s cluster and whether ``v`` is now its exit / entry node."""
        vv = np.where(v >= 0, v, 0)
        q = pos[self.cl.cluster_of[vv]]
        ok = v >= 0
        return q, ok & (OUT[q] == v), ok & (IN[q] == v)

    def _two_opt(self, rows, pos, IN, OUT):
        """2-opt candidates whose removed edge ``e_i`` is one of ``rows``: (delta, lo, hi).

        New edge ``(OUT_i, v)`` with ``v`` a near exit node ``OUT_j``, or ``(IN_{i+1}, v)``
        with ``v = IN_{j+1}``; plus ``j`` at the pinned cluster's two edges.
        """
        K = self.K
        C = self.C
        nr = rows.size
        ab = np.stack([OUT[rows], IN[(rows + 1) % K]], axis=1)  # (nr, 2)
        v = self.near[ab]  # (nr, 2, k)
        q, is_out, is_in = self._roles(v, pos, IN, OUT)
        side_a = np.zeros((1, 2, 1), bool)
        side_a[0, 0, 0] = True
        ok = np.where(side_a, is_out, is_in)
        j = np.where(side_a, q, q - 1) % K
        i = np.broadcast_to(rows[:, None, None], v.shape)
        i_all = np.concatenate([i[ok], rows, rows])
        j_all = np.concatenate([j[ok], np.zeros(nr, np.int64), np.full(nr, K - 1, np.int64)])
        lo = np.minimum(i_all, j_all)
        hi = np.maximum(i_all, j_all)
        keep = lo < hi
        lo, hi = lo[keep], hi[keep]
        h1 = (hi + 1) % K
        ol, oh, il = OUT[lo], OUT[hi], IN[lo + 1]
        ih = IN[h1]
        d = C[ol, oh] + C[il, ih] - C[ol, il] - C[oh, ih]
        return d, lo, hi

    def _or_opt(self, act_pos, rows, pos, IN, OUT):
        """Or-opt candidates: chains starting or ending at an active position (new edges to
        their ends' neighbours, or at the pinned cluster's edges), and chains whose ends
        are near the endpoints of the active edges ``rows``. Returns (delta, f, L, j, rev)."""
        K = self.K
        if self.or_max == 0:
            z = np.zeros(0, np.int64)
            return np.zeros(0), z, z, z, z.astype(bool)
        C, near, Ls = self.C, self.near, self.Ls
        nL = Ls.size
        # -- chains at the active positions
        f = np.concatenate([np.repeat(act_pos, nL), (act_pos[:, None] - Ls[None, :] + 1).ravel()])
        L = np.tile(Ls, 2 * act_pos.size)
        if self.bridge:
            # or-3opt: any chain whose removal joins an active edge's endpoint to one of its
            # nearest nodes (the first ``bridge_k`` of the list), and the chains 1 .. i and
            # i+1 .. K-1 that join it to the pinned cluster (an open path's new start or end)
            ab = np.stack([OUT[rows], IN[(rows + 1) % K]], axis=1)
            v = near[ab][:, :, :self.bridge_k]
            q, is_out, is_in = self._roles(v, pos, IN, OUT)
            R = np.broadcast_to(rows[:, None, None], v.shape)
            a_in = is_in[:, 0, :]  # bridge (OUT_i, IN_q): chain i+1 .. q-1
            b_out = is_out[:, 1, :]  # bridge (OUT_q, IN_{i+1}): chain q+1 .. i
            f = np.concatenate([f, R[:, 0, :][a_in] + 1, q[:, 1, :][b_out] + 1, np.ones_like(rows), rows + 1])
            L = np.concatenate([L, q[:, 0, :][a_in] - R[:, 0, :][a_in] - 1, R[:, 1, :][b_out] - q[:, 1, :][b_out],
                                rows, K - 1 - rows])
        ok = (f >= 1) & (L >= 1) & (L <= K - 3) & (f + L - 1 <= K - 1)
        key = np.unique(f[ok] * K + L[ok])  # each chain once
        f, L = key // K, key % K
        l = f + L - 1
        x = np.stack([IN[f], OUT[l]], axis=1)  # chain ends (start, end)
        v = near[x]  # (nc, 2, k)
        q, is_out, is_in = self._roles(v, pos, IN, OUT)
        # role OUT: j = q; role IN: j = q - 1; rev = (end is start) xor (v is OUT)
        start_end = np.zeros((1, 2, 1), bool)
        start_end[0, 0, 0] = True
        F = np.broadcast_to(f[:, None, None], v.shape)
        LL = np.broadcast_to(L[:, None, None], v.shape)
        SE = np.broadcast_to(start_end, v.shape)
        fA = np.concatenate([F[is_out], F[is_in]])
        LA = np.concatenate([LL[is_out], LL[is_in]])
        jA = np.concatenate([q[is_out], (q[is_in] - 1) % K])
        rA = np.concatenate([~SE[is_out], SE[is_in]])
        # pinned cluster's edges e_0 and e_{K-1}, both ways
        nc = f.size
        fP = np.repeat(f, 4)
        LP = np.repeat(L, 4)
        jP = np.tile(np.array([0, 0, K - 1, K - 1], np.int64), nc)
        rP = np.tile(np.array([False, True, False, True]), nc)
        # -- chains near the active edges' endpoints
        ab = np.stack([OUT[rows], IN[(rows + 1) % K]], axis=1)  # (nr, 2)
        v = near[ab]  # (nr, 2, k)
        q, is_out, is_in = self._roles(v, pos, IN, OUT)
        J = np.broadcast_to(rows[:, None, None], v.shape)
        SA = np.broadcast_to(start_end, v.shape)  # True on side a (OUT_j)
        # role IN: chain starts at q (f = q); role OUT: chain ends at q (f = q - L + 1)
        # rev = (side a) xor (v is IN)
        qi, ji, ri = q[is_in], J[is_in], ~SA[is_in]
        qo, jo, ro = q[is_out], J[is_out], SA[is_out]
        fB = np.concatenate([np.repeat(qi, nL), (qo[:, None] - Ls[None, :] + 1).ravel()])
        LB = np.concatenate([np.tile(Ls, qi.size), np.tile(Ls, qo.size)])
        jB = np.concatenate([np.repeat(ji, nL), np.repeat(jo, nL)])
        rB = np.concatenate([np.repeat(ri, nL), np.repeat(ro, nL)])
        f = np.concatenate([fA, fP, fB])
        L = np.concatenate([LA, LP, LB])
        j = np.concatenate([jA, jP, jB])
        rv = np.concatenate([rA, rP, rB])
        l = f + L - 1
        ok = (f >= 1) & (l <= K - 1) & ((j < f - 1) | (j > l))
        f, L, j, rv, l = f[ok], L[ok], j[ok], rv[ok], l[ok]
        pf = f - 1
        nl = (l + 1) % K
        j1 = (j + 1) % K
        Opf, If, Ol, Inl, Oj, Ij1 = OUT[pf], IN[f], OUT[l], IN[nl], OUT[j], IN[j1]
        base = C[Opf, Inl] - C[Opf, If] - C[Ol, Inl] - C[Oj, Ij1]
        d = base + np.where(rv, C[Oj, Ol] + C[If, Ij1], C[Oj, If] + C[Ol, Ij1])
        if self.bridge and K >= 5 and np.isin(act_pos, (1, K - 1)).any():
            # the pinned cluster's neighbours changed: moving it into any edge e_x (the chain
            # 1 .. x to the end), all x at once; on an open path this re-chooses both path ends
            x = np.arange(1, K - 2)
            e = C[OUT, np.roll(IN, -1)]
            dz = (C[OUT[K - 1], IN[1]] + C[OUT[x], IN[0]] + C[OUT[0], IN[x + 1]] - e[0] - e[K - 1] - e[x])
            d = np.concatenate([d, dz])
            f = np.concatenate([f, np.ones_like(x)])
            L = np.concatenate([L, x])
            j = np.concatenate([j, np.full_like(x, K - 1)])
            rv = np.concatenate([rv, np.zeros(x.size, bool)])
        return d, f, L, j, rv

    # -- applying moves --------------------------------------------------------------
    def apply_two_opt(self, o, fl, pos, IN, OUT, lo: int, hi: int) -> list[int]:
        """Reverse and flip positions ``lo+1 .. hi``; returns the touched clusters."""
        K = self.K
        s = slice(lo + 1, hi + 1)
        seg = o[s][::-1].copy()
        o[s] = seg
        fl[seg] ^= True
        newin = OUT[s][::-1].copy()
        newout = IN[s][::-1].copy()
        IN[s] = newin
        OUT[s] = newout
        pos[seg] = np.arange(lo + 1, hi + 1)
        return [int(o[lo]), int(o[lo + 1]), int(o[hi]), int(o[(hi + 1) % K])]

    def apply_or_opt(self, o, fl, pos, IN, OUT, f: int, L: int, j: int, rv: bool) -> list[int]:
        """Move the chain at ``f .. f+L-1`` into edge ``e_j`` (reversed and flipped if ``rv``)."""
        K = self.K
        chain = o[f:f + L].copy()
        touched = [int(o[f - 1]), int(o[(f + L) % K]), int(o[j]), int(o[(j + 1) % K]), int(chain[0]),
                   int(chain[-1])]
        if rv:
            chain = chain[::-1]
            fl[chain] ^= True
        rest = np.concatenate([o[:f], o[f + L:]])
        jr = j if j < f else j - L
        o[:] = np.concatenate([rest[:jr + 1], chain, rest[jr + 1:]])
        pos[o] = np.arange(K)
        fo = fl[o]
        IN[:] = np.where(fo, self.cl.last[o], self.cl.first[o])
        OUT[:] = np.where(fo, self.cl.first[o], self.cl.last[o])
        return touched

    # -- driver ------------------------------------------------------------------------
    def improve(self, order, flip, active=None, max_moves: int = 100000):
        """Local optimum reached from a cluster sequence.

        Parameters
        ----------
        order : array_like of int, shape (K,)
            Cluster ids, pinned cluster first.
        flip : array_like of bool, shape (K,)
            Orientation per cluster id.
        active : iterable of int, optional
            Clusters to start from (default: all).

        Returns
        -------
        order, flip : numpy.ndarray
        cost : float
            Cost of the returned sequence (metric unit).
        """
        o, fl, pos, IN, OUT = self.state(order, flip)
        K = self.K
        if K < 4:
            return o, fl, cluster_tour_cost(self.C, IN, OUT)
        act = np.arange(K) if active is None else np.unique(np.asarray(list(active), np.int64))
        moves = 0
        eps = self.eps
        while act.size and moves < max_moves:
            ap = np.unique(pos[act])
            rows = np.unique(np.concatenate([ap, (ap - 1) % K]))
            d2, lo, hi = self._two_opt(rows, pos, IN, OUT)
            d3, f, L, j, rv = self._or_opt(ap, rows, pos, IN, OUT)
            g2 = np.nonzero(d2 < -eps)[0]
            g3 = np.nonzero(d3 < -eps)[0]
            if g2.size + g3.size == 0:
                break
            # improving moves, best first; every move changes only positions inside its
            # span [a, b] (ends unchanged), so moves with disjoint spans add up: apply them all
            dd = np.concatenate([d2[g2], d3[g3]])
            sa = np.concatenate([lo[g2], np.minimum(f[g3] - 1, j[g3])])
            sb = np.concatenate([hi[g2] + 1, np.maximum(f[g3] + L[g3], j[g3] + 1)])
            order_ = np.lexsort((np.arange(dd.size), dd))[:64]
            chosen: list[int] = []
            spans: list[tuple[int, int]] = []
            for c in order_.tolist():
                a_, b_ = int(sa[c]), int(sb[c])
                if all(b_ < x or a_ > y for x, y in spans):
                    chosen.append(c)
                    spans.append((a_, b_))
            n2 = g2.size
            # clusters that had an improving candidate stay active
            touched: list[int] = np.concatenate([o[lo[g2]], o[hi[g2]], o[f[g3]]]).tolist()
            for c in sorted(chosen, key=lambda c: -int(sa[c])):  # right to left: spans stay valid
                if c < n2:
                    k2 = int(g2[c])
                    touched += self.apply_two_opt(o, fl, pos, IN, OUT, int(lo[k2]), int(hi[k2]))
                else:
                    k3 = int(g3[c - n2])
                    touched += self.apply_or_opt(o, fl, pos, IN, OUT, int(f[k3]), int(L[k3]), int(j[k3]),
                                                 bool(rv[k3]))
                moves += 1
            act = np.unique(np.asarray(touched, np.int64))
        return o, fl, cluster_tour_cost(self.C, IN, OUT)

    def improve_with_dp(self, order, flip, active=None):
        """:meth:`improve`, then re-optimise all directions by :func:`flips_by_dp`, repeated
        while the DP finds a cheaper orientation."""
        o, fl, c = self.improve(order, flip, active)
        for _ in range(20):
            cd, od, fd = flips_by_dp(self.cl, o)
            if not cd < c - self.eps:
                break
            changed = np.nonzero(fd != fl)[0] if od[1:2].tolist() == o[1:2].tolist() else None
            o, fl, c = self.improve(od, fd, changed)
        return o, fl, c


def segment_kick(order, flip, pos, cl: Clusters, near: np.ndarray, rng) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """Double-bridge kick on a cluster sequence (position 0 stays): A B C D → A C B D.

    The three cuts sit after a random cluster and after two clusters owning near
    neighbours of its endpoints, so segments close in space but far apart in the order
    swap. Directions are kept.

    Parameters
    ----------
    order : numpy.ndarray of int, shape (K,)
    flip : numpy.ndarray of bool, shape (K,)
    pos : numpy.ndarray of int, shape (K,)
        Position of every cluster in ``order``.
    near : numpy.ndarray of int, shape (N, k)
        :func:`nearest_endpoints`.
    rng : numpy.random.Generator

    Returns
    -------
    order, flip : numpy.ndarray
        The kicked sequence.
    touched : list of int
        Clusters at the cuts (to re-examine).
    """
    o = np.asarray(order)
    K = o.size
    if K < 4:
        return o.copy(), np.asarray(flip).copy(), []
    cuts = None
    for _ in range(20):
        c = int(o[rng.integers(1, K)])
        ends = np.unique([cl.first[c], cl.last[c]])
        u = int(ends[rng.integers(ends.size)])
        nb = near[u]
        nb = nb[nb >= 0]
        if nb.size < 2:
            continue
        pick = nb[rng.permutation(nb.size)[:2]]
        cs = np.unique(np.concatenate([[pos[c]], pos[cl.cluster_of[pick]]]))
        if cs.size == 3:
            cuts = cs
            break
    if cuts is None:  # random cuts
        cuts = np.sort(rng.choice(K, size=3, replace=False))
    a, b, c3 = (int(x) for x in cuts)
    new = np.concatenate([o[:a + 1], o[b + 1:c3 + 1], o[a + 1:b + 1], o[c3 + 1:]])
    touched = [int(o[a]), int(o[a + 1]), int(o[b]), int(o[b + 1]), int(o[c3]), int(o[(c3 + 1) % K])]
    return new, np.asarray(flip).copy(), touched


def random_double_bridge(order, flip, rng) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """Random double bridge on a cluster sequence: A B C D E → A D C B E (position 0 stays).

    Four random cuts after positions ``a < b < c < d`` (``d < K − 1``); the three middle
    segments come back in reverse order, each walked forward. All four removed edges
    are replaced (a non-sequential 4-change), unlike the segment swap of
    :func:`segment_kick` (``A C B D``, a single or-3opt move that the local search
    takes straight back). The cuts are random in the whole order, so the kick changes
    the global structure, which the spatially local kicks cannot. Directions are kept.

    Parameters
    ----------
    order : numpy.ndarray of int, shape (K,)
    flip : numpy.ndarray of bool, shape (K,)
    rng : numpy.random.Generator

    Returns
    -------
    order, flip : numpy.ndarray
        The kicked sequence.
    touched : list of int
        Clusters at the cuts (to re-examine).
    """
    o = np.asarray(order)
    K = o.size
    if K < 6:
        return o.copy(), np.asarray(flip).copy(), []
    a, b, c, d = (int(x) for x in np.sort(rng.choice(K - 1, size=4, replace=False)))
    new = np.concatenate([o[:a + 1], o[c + 1:d + 1], o[b + 1:c + 1], o[a + 1:b + 1], o[d + 1:]])
    touched = [int(o[x]) for x in (a, b, c, d)] + [int(o[x + 1]) for x in (a, b, c, d)]
    return new, np.asarray(flip).copy(), touched
