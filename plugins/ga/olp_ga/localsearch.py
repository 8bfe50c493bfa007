"""Local search on closed tours: 2-opt and Or-opt, vectorised with numpy.

The search is driven by a queue of *active* nodes (don't-look bits): for a node
``a`` every 2-opt move that removes one of ``a``'s two tour edges, and every Or-opt
move of a segment of 1–3 nodes that starts or ends at ``a`` (reinserted anywhere,
either way round), is evaluated at once as a numpy vector over all positions. The
best improving move is applied and the endpoints of the changed edges become active
again. A kicked or recombined tour therefore only re-examines the few nodes around
its changes.

Costs are those of a symmetric matrix ``D`` (use the node model's ``CM`` so that
forced edges are never broken: every move breaking one has a positive delta).
"""

from __future__ import annotations

from collections import deque

import numpy as np

EPS = 1e-9


def tour_cost(D: np.ndarray, tour: np.ndarray) -> float:
    """Cost of the closed tour ``tour`` (N,) under ``D`` (N, N)."""
    return float(D[tour, np.roll(tour, -1)].sum())


class TourSearch:
    """2-opt + Or-opt local search over the symmetric matrix ``D`` (N, N)."""

    def __init__(self, D: np.ndarray, or_max: int = 3) -> None:
        self.D = np.ascontiguousarray(D, dtype=float)
        self.n = D.shape[0]
        self.or_max = min(or_max, max(self.n - 3, 0))
        self.eps = EPS * max(1.0, float(np.abs(D).max()))
        self._ar = np.arange(self.n)
        self._nxt = np.roll(self._ar, -1)

    # -- moves -------------------------------------------------------------------
    def _best_move(self, t: np.ndarray, pos: np.ndarray, a: int):
        """Best 2-opt or Or-opt move around node ``a`` (one stacked numpy evaluation).

        2-opt rows remove edge (a, succ a) or (pred a, a) and any other edge j; Or-opt
        rows move the segment of length L = 1..3 that starts or ends at ``a`` into edge
        j = (t_j, t_j+1), forward or reversed.

        Returns ``(delta, kind, data)`` with kind 0 = none, 2 = 2-opt ``(e1, e2)``,
        3 = Or-opt ``(first, L, j, reversed)``.
        """
        D, n = self.D, self.n
        i = int(pos[a])
        tn = t[self._nxt]
        dedge = D[t, tn]
        ip = i - 1 if i > 0 else n - 1
        # -- 2-opt: rows (edge e, its first node x, its second node y): new (x, t_j), (y, t_j+1)
        e2 = (i, ip)
        x2 = (a, int(t[ip]))
        y2 = (int(tn[i]), a)
        # -- Or-opt segments (first position f, length L)
        segs = [(i, 1)]
        for L in range(2, self.or_max + 1):
            segs.append((i, L))
            segs.append(((i - L + 1) % n, L))
        f = np.array([s[0] for s in segs])
        Ls = np.array([s[1] for s in segs])
        s0 = t[f]
        sL = t[(f + Ls - 1) % n]
        p = t[(f - 1) % n]
        nx = t[(f + Ls) % n]
        gain = D[p, s0] + D[sL, nx] - D[p, nx]
        X = np.concatenate([np.asarray(x2), s0, sL])  # first new edge (t_j, X)
        Y = np.concatenate([np.asarray(y2), sL, s0])  # second new edge (Y, t_j+1)
        base = np.concatenate([dedge[list(e2)], gain, gain])
        delta = D[X][:, t] + D[Y][:, tn] - dedge[None, :] - base[:, None]
        # forbid degenerate rows: 2-opt with adjacent edges, Or-opt into its own edges
        delta[0, [i, ip, (i + 1) % n]] = np.inf
        delta[1, [ip, (ip - 1) % n, i]] = np.inf
        ns = len(segs)
        for r, (ff, L) in enumerate(segs):
            bad = [(ff + o) % n for o in range(-1, L)]
            delta[2 + r, bad] = np.inf
            delta[2 + ns + r, bad] = np.inf
        flat = int(np.argmin(delta))
        row, j = divmod(flat, n)
        d = float(delta[row, j])
        if not d < -self.eps:
            return 0.0, 0, None
        if row < 2:
            return d, 2, (e2[row], j)
        r = row - 2
        rev = r >= ns
        r = r % ns
        return d, 3, (int(f[r]), int(Ls[r]), j, rev)

    def _apply_two_opt(self, t: np.ndarray, pos: np.ndarray, e1: int, e2: int) -> list[int]:
        """Remove edges at positions e1, e2 and reconnect by reversing the part between."""
        n = self.n
        if e1 > e2:
            e1, e2 = e2, e1
        touched = [int(t[e1]), int(t[(e1 + 1) % n]), int(t[e2]), int(t[(e2 + 1) % n])]
        inner = e2 - e1
        if inner <= n - inner:
            idx = self._ar[e1 + 1:e2 + 1]
        else:  # reverse the complementary side instead (same cycle, fewer nodes)
            idx = np.concatenate([self._ar[e2 + 1:], self._ar[:e1 + 1]])
        vals = t[idx][::-1]
        t[idx] = vals
        pos[vals] = idx
        return touched

    def _apply_or_opt(self, t: np.ndarray, pos: np.ndarray, f: int, L: int, j: int, reverse: bool
                      ) -> list[int]:
        """Move the segment t[f .. f+L-1] into edge (t_j, t_j+1), reversed if asked."""
        n = self.n
        seg = t[(f + self._ar[:L]) % n]
        rest = t[(f + L + self._ar[:n - L]) % n]  # starts at the segment's successor
        q = (j - (f + L)) % n  # position of t_j within rest
        touched = [int(t[(f - 1) % n]), int(t[(f + L) % n]), int(seg[0]), int(seg[-1]), int(t[j]),
                   int(t[(j + 1) % n])]
        ins = seg[::-1] if reverse else seg
        new = np.concatenate([rest[:q + 1], ins, rest[q + 1:]])
        t[:] = new
        pos[new] = self._ar
        return touched

    # -- driver ------------------------------------------------------------------
    def improve(self, tour, active=None, max_moves: int | None = None) -> np.ndarray:
        """Local optimum reached from ``tour`` (N,), examining ``active`` nodes first.

        Parameters
        ----------
        tour : array_like of int, shape (N,)
        active : iterable of int, optional
            Nodes to examine (default: all, in tour order).

        Returns
        -------
        numpy.ndarray of int, shape (N,)
            A tour that no 2-opt or Or-opt move improves.
        """
        t = np.asarray(tour, dtype=np.int64).copy()
        n = self.n
        if n < 5:
            return t
        pos = np.empty(n, dtype=np.int64)
        pos[t] = np.arange(n)
        queue = deque(int(x) for x in (t if active is None else active))
        inq = np.zeros(n, bool)
        inq[list(queue)] = True
        moves = 0
        while queue:
            a = queue.popleft()
            inq[a] = False
            _, kind, data = self._best_move(t, pos, a)
            if kind == 0:
                continue
            if kind == 2:
                touched = self._apply_two_opt(t, pos, *data)
            else:
                touched = self._apply_or_opt(t, pos, *data)
            moves += 1
            for u in touched + [a]:
                if not inq[u]:
                    inq[u] = True
                    queue.append(u)
            if max_moves is not None and moves >= max_moves:
                break
        return t


def double_bridge(tour: np.ndarray, rng, allowed_edges: np.ndarray | None = None,
                  max_span: int | None = None) -> tuple[np.ndarray, list[int]]:
    """Double-bridge kick: split the tour into A B C D and reconnect it as A C B D.

    Parameters
    ----------
    tour : numpy.ndarray of int, shape (N,)
    rng : numpy.random.Generator
    allowed_edges : numpy.ndarray of bool, shape (N,), optional
        ``allowed_edges[i]`` is False where edge (t_i, t_i+1) must not be cut (forced).
    max_span : int, optional
        Keep the three cuts within this many positions (a *local* double bridge).

    Returns
    -------
    tour : numpy.ndarray, shape (N,)
    touched : list of int
        The eight nodes at the cuts (to re-examine).
    """
    n = tour.size
    ok = np.arange(n) if allowed_edges is None else np.nonzero(allowed_edges)[0]
    if ok.size < 4:
        return tour.copy(), []
    # rotate so that the first cut is at the end, then pick three more inside a span
    c0 = int(ok[rng.integers(ok.size)])
    t = np.roll(tour, -(c0 + 1))  # edge (t[-1], t[0]) is the first cut
    okr = (ok - (c0 + 1)) % n
    okr = np.sort(okr[okr < n - 1])
    if max_span is not None and okr.size > 3:
        start = int(okr[rng.integers(okr.size)])
        win = okr[(okr >= start) & (okr < start + max_span)]
        if win.size >= 3:
            okr = win
    if okr.size < 3:
        return tour.copy(), []
    a, b, c = np.sort(rng.choice(okr, size=3, replace=False))
    A, B, Cc, Dd = t[:a + 1], t[a + 1:b + 1], t[b + 1:c + 1], t[c + 1:]
    new = np.concatenate([A, Cc, B, Dd])
    touched = [int(x) for x in (t[0], t[-1], t[a], t[a + 1], t[b], t[b + 1], t[c], t[(c + 1) % n])]
    return new, touched


def near_double_bridge(tour: np.ndarray, pos: np.ndarray, near: np.ndarray, rng,
                       allowed_edges: np.ndarray | None = None) -> tuple[np.ndarray, list[int]]:
    """Double bridge whose three cuts sit next to spatial neighbours.

    A random node ``v`` and two of its ``near[v]`` neighbours give the cut positions,
    so the kick exchanges tour segments that are close in space but may be far apart
    along the tour.

    Parameters
    ----------
    tour, pos : numpy.ndarray of int, shape (N,)
        The tour and each node's position in it.
    near : numpy.ndarray of int, shape (N, K)
        Each node's K nearest nodes.
    allowed_edges : numpy.ndarray of bool, shape (N,), optional
        ``allowed_edges[i]`` False where edge (t_i, t_i+1) is forced.
    """
    n = tour.size
    for _ in range(20):
        v = int(rng.integers(n))
        cand = near[v][rng.permutation(near.shape[1])[:2]]
        cuts = np.unique(np.array([pos[v], pos[cand[0]], pos[cand[1]]]))
        if cuts.size < 3:
            continue
        if allowed_edges is not None:
            cuts = np.array([c if allowed_edges[c] else (c - 1) % n for c in cuts])
            cuts = np.unique(cuts)
            if cuts.size < 3 or not allowed_edges[cuts].all():
                continue
        a, b, c = (int(x) for x in np.sort(cuts))
        if b - a < 1 or c - b < 1:
            continue
        A, B, Cc, Dd = tour[:a + 1], tour[a + 1:b + 1], tour[b + 1:c + 1], tour[c + 1:]
        new = np.concatenate([A, Cc, B, Dd])
        touched = [int(x) for x in (tour[a], tour[a + 1], tour[b], tour[b + 1], tour[c], tour[(c + 1) % n])]
        return new, touched
    return double_bridge(tour, rng, allowed_edges)
