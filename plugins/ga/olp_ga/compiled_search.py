"""Compiled seam-level local search and iterated local search (numba).

The same cluster sequences as :mod:`olp_ga.clusters` (a cluster is a seam's two
endpoint nodes, a point task, the open path's dummy node ``Z`` or the depot ``Z`` +
start task; the cluster at position 0 is pinned: it never moves and never flips), but
searched move by move in compiled code instead of in vectorised numpy batches. The
numpy search paid a few milliseconds of array overhead per local search; here a local
search after a kick takes 10–20 µs on 150 seams, so the iterated local search makes
50,000–100,000 kicks a second, which is what closes the last percent to LKH.

With ``IN[p]``/``OUT[p]`` the node where the cluster at position ``p`` is entered/left
and ``e_p = C[OUT[p], IN[p+1]]`` (positions modulo ``K``):

- **2-opt** removing ``e_i`` and ``e_j`` (``i < j``): reverse positions ``i+1 .. j``
  and flip every seam in them; new edges ``(OUT_i, OUT_j)`` and ``(IN_{i+1},
  IN_{j+1})``. With ``j = i + 1`` it is a single seam's flip.
- **Or-opt**: move the chain of ``1 .. or_max`` clusters at positions ``s .. e`` into
  edge ``e_j``, forward or reversed (every seam in it flipped).
- **directions by dynamic programming**: the cheapest orientation of every cluster
  for the fixed order, exact, after every local search.

Candidates come from neighbour lists (:func:`olp_ga.clusters.nearest_endpoints`): a
move is tried when one of its new edges joins an endpoint to a near neighbour cheaper
than the edge it replaces. On an open path, where ``Z`` costs 0 to everything and is
nobody's neighbour, the moves that give the path a new first or last task are tried
apart: for the active cluster, the 2-opts with one of ``Z``'s edges that end at it and
the Or-opt of its chains into one of ``Z``'s edges; and, since any move can shift the
path ends, a scan of every prefix and suffix reversal and every single cluster moved to
either end (O(K)) whenever the queue runs empty. The search takes the best improving
move of each active cluster, with a queue of active clusters ("don't-look bits").

The kick of the iterated local search is a segment swap ``A B C D → A C B D``: the two
swapped segments at most ``seg_max`` clusters long (the double bridge, kept local), or
(with probability ``near_rate``) cut after a cluster and two of its near neighbours'
clusters, wherever they lie in the sequence (the new edges are short); or on an open
path, with probability ``rotate_rate``, a rotation that joins the old path ends and
cuts at a random edge (new ends). A kicked sequence replaces the current one when it
is no dearer. A kick makes no pass over the whole sequence's edges: its cost change is
the kick's own delta plus those of the moves applied after it; a move that gives an
open path a new end activates the clusters near the new ends (their neighbour lists
find most end moves, the 2-opt from the first or last task trying every near
neighbour since its edge to ``Z`` costs 0), and the full end-move scan and the
directions DP run every ``max(K, 200)`` kicks and on the result.

Random numbers come from numba's own generator, seeded per call, so the same seed
gives the same result. Costs are in the metric's unit (mm, degrees or seconds).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from olp_ga.clusters import Clusters, nearest_endpoints


@njit(cache=True)
def _state(first, last, o, fl, pos, IN, OUT):
    K = o.size
    for p in range(K):
        c = o[p]
        pos[c] = p
        if fl[c]:
            IN[p] = last[c]
            OUT[p] = first[c]
        else:
            IN[p] = first[c]
            OUT[p] = last[c]


@njit(cache=True)
def _cost(C, IN, OUT):
    K = IN.size
    s = 0.0
    for p in range(K - 1):
        s += C[OUT[p], IN[p + 1]]
    return s + C[OUT[K - 1], IN[0]]


@njit(cache=True)
def _push(c, queue, inq, qh, qn):
    """Append cluster ``c`` to the circular queue (head ``qh[0]``, length ``qn[0]``)."""
    if not inq[c]:
        K = queue.size
        queue[(qh[0] + qn[0]) % K] = c
        qn[0] += 1
        inq[c] = True


@njit(cache=True)
def _reverse(o, fl, pos, IN, OUT, i, j):
    """2-opt: reverse positions ``i+1 .. j`` and flip every cluster in them."""
    a = i + 1
    b = j
    while a < b:
        ca = o[a]
        cb = o[b]
        o[a] = cb
        o[b] = ca
        ia = IN[a]
        oa = OUT[a]
        IN[a] = OUT[b]
        OUT[a] = IN[b]
        IN[b] = oa
        OUT[b] = ia
        pos[cb] = a
        pos[ca] = b
        fl[ca] = not fl[ca]
        fl[cb] = not fl[cb]
        a += 1
        b -= 1
    if a == b:
        c = o[a]
        t = IN[a]
        IN[a] = OUT[a]
        OUT[a] = t
        fl[c] = not fl[c]


@njit(cache=True)
def _move_chain(o, fl, pos, IN, OUT, s, e, j, rev, bo, bi, bu):
    """Or-opt: move positions ``s .. e`` into edge ``e_j`` (``j`` outside ``s-1 .. e``)."""
    L = e - s + 1
    for t in range(L):
        src = e - t if rev else s + t
        bo[t] = o[src]
        if rev:
            bi[t] = OUT[src]
            bu[t] = IN[src]
            fl[o[src]] = not fl[o[src]]
        else:
            bi[t] = IN[src]
            bu[t] = OUT[src]
    if j > e:
        for p in range(e + 1, j + 1):
            o[p - L] = o[p]
            IN[p - L] = IN[p]
            OUT[p - L] = OUT[p]
            pos[o[p - L]] = p - L
        start = j - L + 1
    else:
        for p in range(s - 1, j, -1):
            o[p + L] = o[p]
            IN[p + L] = IN[p]
            OUT[p + L] = OUT[p]
            pos[o[p + L]] = p + L
        start = j + 1
    for t in range(L):
        o[start + t] = bo[t]
        IN[start + t] = bi[t]
        OUT[start + t] = bu[t]
        pos[bo[t]] = start + t


@njit(cache=True)
def _two_opt_delta(C, IN, OUT, i, j):
    """Cost change of the 2-opt removing edges ``e_i`` and ``e_j`` (``i < j``)."""
    K = IN.size
    return (C[OUT[i], OUT[j]] + C[IN[i + 1], IN[(j + 1) % K]] - C[OUT[i], IN[i + 1]]
            - C[OUT[j], IN[(j + 1) % K]])


@njit(cache=True)
def _insertion_delta(C, IN, OUT, j, x, y, rev, g0):
    """Cost change of moving a chain with end nodes ``x`` (first) and ``y`` (last), whose
    removal saves ``g0``, into edge ``e_j`` (walked ``y .. x`` when ``rev``)."""
    oj = OUT[j]
    ij = IN[(j + 1) % IN.size]
    add = C[oj, y] + C[x, ij] if rev else C[oj, x] + C[y, ij]
    return add - C[oj, ij] - g0


@njit(cache=True)
def _best_insertion(C, near, NC, cluster_of, pos, IN, OUT, s, e, g0, has_z, eps):
    """Cheapest edge ``e_j`` to insert the removed chain ``s .. e`` into, and its delta.

    ``g0`` is what removing the chain saves. Candidate edges are those next to a near
    neighbour of either chain end cheaper than ``g0`` (and ``Z``'s two edges on an open
    path). Returns ``(delta, j, rev)``; ``delta`` is ``inf`` when there is none.
    """
    K = IN.size
    nk = near.shape[1]
    x = IN[s]
    y = OUT[e]
    best = np.inf
    bj = 0
    brev = False
    for end in range(2):
        u = x if end == 0 else y
        done = False  # the neighbours come cheapest first: past the first too dear, all are
        for t in range(nk + 2):
            if t < nk:
                if done:
                    continue
                v = near[u, t]
                if v < 0 or NC[u, t] >= g0 - eps:
                    done = True
                    continue
                q = pos[cluster_of[v]]
                if q >= s and q <= e:
                    continue
                if OUT[q] == v:
                    jj = q
                    rev = end == 1  # u enters the chain after v
                elif IN[q] == v:
                    jj = (q - 1) % K
                    rev = end == 0  # u leaves the chain before v
                else:
                    continue
            else:
                if not has_z:
                    break
                jj = 0 if t == nk else K - 1
                rev = end == (0 if t == nk else 1)
            if jj >= s - 1 and jj <= e:
                continue
            d = _insertion_delta(C, IN, OUT, jj, x, y, rev, g0)
            if d < best:
                best = d
                bj = jj
                brev = rev
    return best, bj, brev


@njit(cache=True)
def _best_move(C, near, NC, cluster_of, o, pos, IN, OUT, c, has_z, or_max, eps):
    """Best improving move involving cluster ``c``.

    Returns ``(delta, kind, a, b, j, rev)``: kind 0 none, 1 2-opt removing ``e_a``,
    ``e_b`` (``a < b``), 2 Or-opt of positions ``a .. b`` into ``e_j``.
    """
    K = o.size
    p = pos[c]
    best = -eps
    kind = 0
    ra = 0
    rb = 0
    rj = 0
    rrev = False
    nk = near.shape[1]
    # ---- 2-opt, from OUT[p] (edge e_p) and from IN[p] (edge e_{p-1})
    for side in range(2):
        if side == 0:
            a = OUT[p]
            ea = C[a, IN[(p + 1) % K]]
        else:
            a = IN[p]
            ea = C[OUT[(p - 1) % K], a]
        for t in range(nk):
            v = near[a, t]
            if v < 0:
                break
            g1 = ea - NC[a, t]
            if g1 <= eps and not (has_z and ((side == 1 and p == 1) or (side == 0 and p == K - 1))):
                break
            # (the first / last task of an open path: its edge to Z costs 0, so a 2-opt
            # giving the path a new end is tried with every near neighbour)
            q = pos[cluster_of[v]]
            if side == 0:
                if OUT[q] != v or q == p:
                    continue
                i = min(p, q)
                jj = max(p, q)
            else:
                if IN[q] != v or q == p:
                    continue
                i = min((p - 1) % K, (q - 1) % K)
                jj = max((p - 1) % K, (q - 1) % K)
            d = _two_opt_delta(C, IN, OUT, i, jj)
            if d < best:
                best = d
                kind = 1
                ra = i
                rb = jj
    if has_z and p >= 1:
        # the cluster at p as the new last task (reverse p .. K-1) or first (reverse 1 .. p),
        # or reverse what lies beyond it towards either end
        for w in range(4):
            if w == 0:
                i, jj = p - 1, K - 1
            elif w == 1:
                i, jj = p, K - 1
            elif w == 2:
                i, jj = 0, p
            else:
                i, jj = 0, p - 1
            if i >= jj:
                continue
            d = _two_opt_delta(C, IN, OUT, i, jj)
            if d < best:
                best = d
                kind = 1
                ra = i
                rb = jj
    # ---- Or-opt: chains of 1 .. or_max clusters starting or ending at p
    if p >= 1:
        for L in range(1, or_max + 1):
            if L > K - 3:
                break
            for end_at_p in range(2):
                if end_at_p == 0:
                    s = p
                    e = p + L - 1
                else:
                    if L == 1:
                        continue
                    s = p - L + 1
                    e = p
                if s < 1 or e > K - 1:
                    continue
                x = IN[s]
                y = OUT[e]
                pv = OUT[s - 1]
                nx = IN[(e + 1) % K]
                g0 = C[pv, x] + C[y, nx] - C[pv, nx]
                if g0 <= eps:
                    continue
                d, jj, rev = _best_insertion(C, near, NC, cluster_of, pos, IN, OUT, s, e, g0, has_z, eps)
                if d < best:
                    best = d
                    kind = 2
                    ra = s
                    rb = e
                    rj = jj
                    rrev = rev
    return best, kind, ra, rb, rj, rrev


@njit(cache=True)
def _end_move(C, o, IN, OUT, or_max, eps):
    """Best improving move that changes an open path's first or last task, scanning all.

    Every prefix reversal (2-opt removing ``e_0`` and ``e_j``) and suffix reversal
    (``e_i`` and ``e_{K-1}``), and every single cluster moved into ``e_0`` or ``e_{K-1}``
    either way round (longer chains are tried from their active ends by
    :func:`_best_move`). These deltas depend on the path ends, which every move
    elsewhere can shift, so no neighbour list or active queue covers them; a full scan
    is O(K). Returns ``(delta, kind, a, b, j, rev)`` as :func:`_best_move`.
    """
    K = o.size
    best = -eps
    kind = 0
    ra = 0
    rb = 0
    rj = 0
    rrev = False
    for q in range(1, K - 1):
        for w in range(2):
            i = 0 if w == 0 else q
            jj = q if w == 0 else K - 1
            d = _two_opt_delta(C, IN, OUT, i, jj)
            if d < best:
                best = d
                kind = 1
                ra = i
                rb = jj
    for L in range(1, min(or_max, 1) + 1):
        if L > K - 3:
            break
        for s in range(1, K - L + 1):
            e = s + L - 1
            x = IN[s]
            y = OUT[e]
            pv = OUT[s - 1]
            nx = IN[(e + 1) % K]
            g0 = C[pv, x] + C[y, nx] - C[pv, nx]
            for jj in (0, K - 1):
                if jj >= s - 1 and jj <= e:
                    continue
                for r in range(2):
                    d = _insertion_delta(C, IN, OUT, jj, x, y, r == 1, g0)
                    if d < best:
                        best = d
                        kind = 2
                        ra = s
                        rb = e
                        rj = jj
                        rrev = r == 1
    return best, kind, ra, rb, rj, rrev


@njit(cache=True)
def _apply(o, fl, pos, IN, OUT, kind, a, b, j, rev, queue, inq, qh, qn, bo, bi, bu):
    """Apply a move of :func:`_best_move` and activate the clusters at its changed edges."""
    K = o.size
    if kind == 1:
        for q in (a, a + 1, b, (b + 1) % K):
            _push(o[q], queue, inq, qh, qn)
        _reverse(o, fl, pos, IN, OUT, a, b)
    else:
        for q in (a - 1, a, b, (b + 1) % K, j, (j + 1) % K):
            _push(o[q], queue, inq, qh, qn)
        _move_chain(o, fl, pos, IN, OUT, a, b, j, rev, bo, bi, bu)


@njit(cache=True)
def _local_search(C, near, NC, cluster_of, o, fl, pos, IN, OUT, queue, inq, qh, qn, has_z, or_max, eps, bo, bi,
                  bu, end_scan):
    """Apply improving moves until no active cluster has one and (open path, ``end_scan``)
    no end move improves; returns the summed cost change (metric unit, ``<= 0``).

    Without ``end_scan`` (the kicks of the iterated local search) no O(K) pass is made:
    a move that gives an open path a new first or last task activates the clusters near
    the new ends instead, whose neighbour lists find most end moves.
    """
    K = o.size
    total = 0.0
    while True:
        while qn[0] > 0:
            c = queue[qh[0]]
            qh[0] = (qh[0] + 1) % K
            qn[0] -= 1
            inq[c] = False
            d, kind, a, b, j, rev = _best_move(C, near, NC, cluster_of, o, pos, IN, OUT, c, has_z, or_max, eps)
            if kind == 0:
                continue
            f1 = o[1]
            l1 = o[K - 1]
            _apply(o, fl, pos, IN, OUT, kind, a, b, j, rev, queue, inq, qh, qn, bo, bi, bu)
            total += d
            _push(c, queue, inq, qh, qn)
            if has_z and (o[1] != f1 or o[K - 1] != l1):
                _push(o[1], queue, inq, qh, qn)
                _push(o[K - 1], queue, inq, qh, qn)
                _push_near(near, cluster_of, IN[1], queue, inq, qh, qn)
                _push_near(near, cluster_of, OUT[K - 1], queue, inq, qh, qn)
        if not has_z or not end_scan:
            return total
        d, kind, a, b, j, rev = _end_move(C, o, IN, OUT, or_max, eps)
        if kind == 0:
            return total
        _apply(o, fl, pos, IN, OUT, kind, a, b, j, rev, queue, inq, qh, qn, bo, bi, bu)
        total += d


@njit(cache=True)
def _push_near(near, cluster_of, u, queue, inq, qh, qn):
    """Activate the clusters of ``u``'s near endpoints."""
    for t in range(near.shape[1]):
        v = near[u, t]
        if v < 0:
            break
        _push(cluster_of[v], queue, inq, qh, qn)


@njit(cache=True)
def _cheaper(a, b):
    """``(a, 0)`` when ``a <= b``, else ``(b, 1)``: the cheaper of two DP states and which."""
    if a <= b:
        return a, 0
    return b, 1


@njit(cache=True)
def _dp_flips(C, first, last, canflip, o, fl, st0, st1, back):
    """Cheapest orientations for the fixed cyclic order ``o``; writes ``fl``, returns the cost.

    The pinned cluster (position 0) is tried both ways when it can flip (closed tours);
    when its flipped state wins, positions 1 .. K-1 are reversed and every state
    inverted (the same tour walked the other way), so it stays forward.
    """
    K = o.size
    inf = np.inf
    best = inf
    best_s0 = 0
    c0p = o[0]
    for s0 in range(2):
        if s0 == 1 and not canflip[c0p]:
            break
        c0 = 0.0 if s0 == 0 else inf
        c1 = inf if s0 == 0 else 0.0
        for p in range(1, K):
            cp = o[p - 1]
            cn = o[p]
            o0 = last[cp]
            o1 = first[cp]
            i0 = first[cn]
            i1 = last[cn]
            n0, back[p, 0] = _cheaper(c0 + C[o0, i0], c1 + C[o1, i0])
            if canflip[cn]:
                n1, back[p, 1] = _cheaper(c0 + C[o0, i1], c1 + C[o1, i1])
            else:
                n1, back[p, 1] = inf, 0
            c0 = n0
            c1 = n1
        cl = o[K - 1]
        ins0 = first[c0p] if s0 == 0 else last[c0p]
        fin, s = _cheaper(c0 + C[last[cl], ins0], c1 + C[first[cl], ins0])
        if fin < best:
            best = fin
            best_s0 = s0
            st = st0 if s0 == 0 else st1
            st[K - 1] = s
            for p in range(K - 1, 0, -1):
                s = back[p, s]
                st[p - 1] = s
    st = st0 if best_s0 == 0 else st1
    if st[0] == 1:
        # walk the other way round: reverse positions 1 .. K-1, invert states
        a = 1
        b = K - 1
        while a < b:
            t = o[a]
            o[a] = o[b]
            o[b] = t
            u = st[a]
            st[a] = st[b]
            st[b] = u
            a += 1
            b -= 1
        for p in range(K):
            st[p] = 1 - st[p]
    for p in range(K):
        fl[o[p]] = st[p] == 1
    return best


@njit(cache=True)
def _kick(C, near, NC, cluster_of, first, last, pos, IN, OUT, o, fl, K, seg_max, has_z, rotate_rate, near_rate, bo,
          tq):
    """Segment swap (or, on open paths, a rotation) of ``o`` in place.

    ``IN``/``OUT`` are the entry/exit nodes of ``o`` before the kick. Writes the
    clusters at the cuts to ``tq``; returns their number and the cost change of the
    kick (metric unit).
    """
    if has_z and np.random.random() < rotate_rate:
        x = np.random.randint(1, K - 1)  # new order: 0, x+1 .. K-1, 1 .. x
        d = (C[OUT[0], IN[x + 1]] + C[OUT[K - 1], IN[1]] + C[OUT[x], IN[0]]
             - C[OUT[0], IN[1]] - C[OUT[x], IN[x + 1]] - C[OUT[K - 1], IN[0]])
        tq[0] = o[1]
        tq[1] = o[x]
        tq[2] = o[x + 1]
        tq[3] = o[K - 1]
        n = 0
        for p in range(x + 1, K):
            bo[n] = o[p]
            n += 1
        for p in range(1, x + 1):
            bo[n] = o[p]
            n += 1
        for p in range(1, K):
            o[p] = bo[p - 1]
        return 4, d
    a = -1
    if np.random.random() < near_rate:
        # cut after three clusters close in space (one and two of its near neighbours'):
        # the new edges are short, so the kicked sequence is rarely much dearer
        nk = near.shape[1]
        p1 = np.random.randint(0, K)
        v2 = near[OUT[p1], np.random.randint(0, nk)]
        v3 = near[IN[p1], np.random.randint(0, nk)]
        p2 = pos[cluster_of[v2]] if v2 >= 0 else p1
        p3 = pos[cluster_of[v3]] if v3 >= 0 else p1
        if p1 != p2 and p2 != p3 and p1 != p3:
            a = min(p1, min(p2, p3))
            c = max(p1, max(p2, p3))
            b = p1 + p2 + p3 - a - c
    if a < 0:
        m = min(seg_max, (K - 1) // 2)
        l1 = np.random.randint(1, m + 1)
        l2 = np.random.randint(1, m + 1)
        a = np.random.randint(0, K - l1 - l2)  # cut after a, b = a + l1, c = b + l2 <= K - 1
        b = a + l1
        c = b + l2
    c1 = (c + 1) % K
    d = (C[OUT[a], IN[b + 1]] + C[OUT[c], IN[a + 1]] + C[OUT[b], IN[c1]]
         - C[OUT[a], IN[a + 1]] - C[OUT[b], IN[b + 1]] - C[OUT[c], IN[c1]])
    tq[0] = o[a]
    tq[1] = o[a + 1]
    tq[2] = o[b]
    tq[3] = o[b + 1]
    tq[4] = o[c]
    tq[5] = o[c1]
    n = 0
    for p in range(b + 1, c + 1):
        bo[n] = o[p]
        n += 1
    for p in range(a + 1, b + 1):
        bo[n] = o[p]
        n += 1
    for p in range(n):
        o[a + 1 + p] = bo[p]
    return 6, d


@njit(cache=True)
def ils(C, near, NC, cluster_of, first, last, canflip, has_z, o, fl, active, n_kicks, seed, or_max, seg_max,
        rotate_rate, near_rate, eps):
    """Local search from ``active`` clusters, then ``n_kicks`` kicks of iterated local search.

    Parameters
    ----------
    C : float64 (N, N)
        Node cost (metric unit).
    near : int64 (N, k)
        Near endpoint nodes of other clusters, ``-1`` pads.
    NC : float64 (N, k)
        ``C[u, near[u, t]]`` (``inf`` at the pads).
    cluster_of : int64 (N,)
    first, last : int64 (K,)
        Entry and exit node of each cluster when not flipped.
    canflip : bool (K,)
        Seams (two distinct end nodes) other than the pinned depot.
    has_z : bool
        Open path: the pinned cluster holds ``Z``.
    o : int64 (K,)
        Cluster order, pinned cluster first (modified in place to the result).
    fl : bool (K,)
        Orientation per cluster id (modified in place).
    active : int64 (m,)
        Clusters to start the first local search from.
    n_kicks : int
    seed : int
        Seed of numba's generator for this call.
    or_max : int
        Longest chain moved by Or-opt.
    seg_max : int
        Longest segment of a segment-swap kick (clusters).
    rotate_rate : float
        Open paths: probability that a kick picks new path ends instead.
    near_rate : float
        Probability that a segment swap cuts after three clusters close in space
        (a cluster and two of its near neighbours') instead of after three nearby positions.
    eps : float
        Smallest improvement taken (metric unit).

    Returns
    -------
    float
        Cost of the returned sequence (metric unit).
    """
    np.random.seed(seed)
    K = o.size
    pos = np.empty(K, np.int64)
    IN = np.empty(K, np.int64)
    OUT = np.empty(K, np.int64)
    queue = np.empty(K, np.int64)
    inq = np.zeros(K, np.bool_)
    qh = np.zeros(1, np.int64)
    qn = np.zeros(1, np.int64)
    bo = np.empty(K, np.int64)
    bi = np.empty(K, np.int64)
    bu = np.empty(K, np.int64)
    st0 = np.zeros(K, np.int64)
    st1 = np.zeros(K, np.int64)
    back = np.zeros((K, 2), np.int64)
    tq = np.empty(6, np.int64)
    if K < 4:
        _state(first, last, o, fl, pos, IN, OUT)
        return _cost(C, IN, OUT)
    _state(first, last, o, fl, pos, IN, OUT)
    for c in active:
        _push(c, queue, inq, qh, qn)
    cur = _improve(C, near, NC, cluster_of, first, last, canflip, has_z, o, fl, pos, IN, OUT, queue, inq, qh, qn,
                   or_max, eps, bo, bi, bu, st0, st1, back)
    # kicks: the kick and its local search change the cost by deltas summed as they are
    # applied, so a kick costs no pass over the whole sequence's edges; the end moves'
    # full scan and the directions DP run every max(K, 200) kicks and on the result
    P0 = pos.copy()
    I0 = IN.copy()
    O0 = OUT.copy()
    o2 = o.copy()
    f2 = fl.copy()
    polish_every = max(K, 200)
    for it in range(n_kicks):
        nt, dk = _kick(C, near, NC, cluster_of, first, last, P0, I0, O0, o2, f2, K, seg_max, has_z, rotate_rate,
                       near_rate, bo, tq)
        _state(first, last, o2, f2, pos, IN, OUT)
        for t in range(nt):
            _push(tq[t], queue, inq, qh, qn)
        d = dk + _local_search(C, near, NC, cluster_of, o2, f2, pos, IN, OUT, queue, inq, qh, qn, has_z, or_max, eps,
                               bo, bi, bu, False)
        if d <= eps:
            o[:] = o2
            fl[:] = f2
            P0[:] = pos
            I0[:] = IN
            O0[:] = OUT
            cur += d
        else:
            o2[:] = o
            f2[:] = fl
        if (it + 1) % polish_every == 0 and it + 1 < n_kicks:
            pos[:] = P0
            IN[:] = I0
            OUT[:] = O0
            cur = _improve(C, near, NC, cluster_of, first, last, canflip, has_z, o, fl, pos, IN, OUT, queue, inq, qh,
                           qn, or_max, eps, bo, bi, bu, st0, st1, back)
            o2[:] = o
            f2[:] = fl
            P0[:] = pos
            I0[:] = IN
            O0[:] = OUT
    if n_kicks > 0:
        pos[:] = P0
        IN[:] = I0
        OUT[:] = O0
        cur = _improve(C, near, NC, cluster_of, first, last, canflip, has_z, o, fl, pos, IN, OUT, queue, inq, qh, qn,
                       or_max, eps, bo, bi, bu, st0, st1, back)
    return cur


@njit(cache=True)
def _improve(C, near, NC, cluster_of, first, last, canflip, has_z, o, fl, pos, IN, OUT, queue, inq, qh, qn, or_max,
             eps, bo, bi, bu, st0, st1, back):
    """Local search, then the directions DP, repeated while the DP finds cheaper directions."""
    K = o.size
    _local_search(C, near, NC, cluster_of, o, fl, pos, IN, OUT, queue, inq, qh, qn, has_z, or_max, eps, bo, bi, bu,
                  True)
    cur = _cost(C, IN, OUT)
    for _ in range(20):
        d = _dp_flips(C, first, last, canflip, o, fl, st0, st1, back)
        if not d < cur - eps:
            _state(first, last, o, fl, pos, IN, OUT)
            return _cost(C, IN, OUT)
        # the DP may have walked the tour the other way: rebuild, re-examine what changed
        old_in = IN.copy()
        _state(first, last, o, fl, pos, IN, OUT)
        for p in range(K):
            if IN[p] != old_in[p]:
                _push(o[p], queue, inq, qh, qn)
        _local_search(C, near, NC, cluster_of, o, fl, pos, IN, OUT, queue, inq, qh, qn, has_z, or_max, eps, bo,
                      bi, bu, True)
        cur = _cost(C, IN, OUT)
    return cur


class ClusterSearch:
    """The compiled search bound to one set of clusters.

    Parameters
    ----------
    cl : olp_ga.clusters.Clusters
    near_k : int
        Neighbour-list length (endpoint nodes of other clusters).
    or_max : int
        Longest chain moved by Or-opt (1–3 clusters).
    seg_max : int
        Longest segment (clusters) of a segment-swap kick.
    rotate_rate : float
        Open paths: probability that a kick picks new path ends instead.
    """

    def __init__(self, cl: Clusters, near_k: int = 8, or_max: int = 3, seg_max: int = 50,
                 rotate_rate: float = 0.05, near_rate: float = 0.5) -> None:
        self.cl = cl
        self.near_rate = float(near_rate)
        self.K = cl.K
        self.C = np.ascontiguousarray(cl.C, dtype=np.float64)
        self.near = np.ascontiguousarray(nearest_endpoints(cl, near_k), dtype=np.int64)
        # the costs to the near endpoints, in a small array the pruning tests read
        # instead of the (N, N) matrix (whose rows do not stay in the cache)
        self.NC = np.where(self.near >= 0, np.take_along_axis(self.C, np.maximum(self.near, 0), axis=1), np.inf)
        self.canflip = cl.first != cl.last
        self.canflip[cl.pinned] = bool(self.canflip[cl.pinned]) and cl.z is None
        self.has_z = cl.z is not None
        self.or_max = max(0, min(or_max, self.K - 3))
        self.seg_max = max(1, int(seg_max))
        self.rotate_rate = float(rotate_rate)
        self.eps = 1e-9 * max(1.0, float(np.abs(self.C).max()) if self.C.size else 1.0)

    def run(self, order, flip, active=None, kicks: int = 0, seed: int = 0):
        """Local search from the ``active`` clusters (default all), then ``kicks`` ILS steps.

        Returns ``(order, flip, cost)``: new arrays, the cost in the metric's unit.
        """
        o = np.array(order, np.int64)
        f = np.array(flip, np.bool_)
        act = np.arange(self.K, dtype=np.int64) if active is None else np.asarray(list(active), np.int64)
        c = ils(self.C, self.near, self.NC, self.cl.cluster_of, self.cl.first, self.cl.last, self.canflip, self.has_z,
                o, f,
                act, int(kicks), int(seed), self.or_max, self.seg_max, self.rotate_rate, self.near_rate, self.eps)
        return o, f, float(c)

    def directions(self, order):
        """Cheapest orientation of every cluster for the fixed cyclic ``order`` (exact DP).

        Returns ``(cost, order, flip)``; ``order`` comes back walked the other way round
        (behind the pinned cluster) when that lets a closed tour keep the pinned cluster
        forward.
        """
        o = np.array(order, np.int64)
        K = o.size
        f = np.zeros(self.K, np.bool_)
        c = _dp_flips(self.C, self.cl.first, self.cl.last, self.canflip, o, f, np.zeros(K, np.int64),
                      np.zeros(K, np.int64), np.zeros((K, 2), np.int64))
        return float(c), o, f

    def best_move(self, order, flip, cluster: int):
        """The best improving move of ``cluster`` (see :func:`apply_move`), or ``None``.

        Returns ``(delta, kind, a, b, j, rev)``: kind 1 is the 2-opt removing edges
        ``e_a`` and ``e_b``, kind 2 the Or-opt of positions ``a .. b`` into edge ``e_j``
        (reversed when ``rev``); ``delta`` in the metric's unit.
        """
        o, f, pos, IN, OUT = self._arrays(order, flip)
        d, kind, a, b, j, rev = _best_move(self.C, self.near, self.NC, self.cl.cluster_of, o, pos, IN, OUT,
                                           int(cluster), self.has_z, self.or_max, self.eps)
        return None if kind == 0 else (float(d), int(kind), int(a), int(b), int(j), bool(rev))

    def apply_move(self, order, flip, move):
        """Apply a move of :meth:`best_move`; returns the new ``(order, flip, cost)``."""
        o, f, pos, IN, OUT = self._arrays(order, flip)
        _, kind, a, b, j, rev = move
        if kind == 1:
            _reverse(o, f, pos, IN, OUT, a, b)
        else:
            buf = [np.empty(self.K, np.int64) for _ in range(3)]
            _move_chain(o, f, pos, IN, OUT, a, b, j, rev, *buf)
        return o, f, float(_cost(self.C, IN, OUT))

    def kick(self, order, flip, seed: int = 0):
        """One kick of the ILS on a copy; returns ``(order, flip, clusters at the cuts)``."""
        o = np.array(order, np.int64)
        f = np.array(flip, np.bool_)
        tq = np.empty(6, np.int64)
        n, _ = _seeded_kick(self.C, self.near, self.NC, self.cl.cluster_of, self.cl.first, self.cl.last, o, f, self.K,
                            self.seg_max, self.has_z, self.rotate_rate, self.near_rate, np.empty(self.K, np.int64),
                            tq, int(seed))
        return o, f, tq[:n].tolist()

    def cost(self, order, flip) -> float:
        """Cost of a cluster sequence (metric unit)."""
        _, _, _, IN, OUT = self._arrays(order, flip)
        return float(_cost(self.C, IN, OUT))

    def _arrays(self, order, flip):
        o = np.array(order, np.int64)
        f = np.array(flip, np.bool_)
        pos = np.empty(self.K, np.int64)
        IN = np.empty(self.K, np.int64)
        OUT = np.empty(self.K, np.int64)
        _state(self.cl.first, self.cl.last, o, f, pos, IN, OUT)
        return o, f, pos, IN, OUT


@njit(cache=True)
def _seeded_kick(C, near, NC, cluster_of, first, last, o, fl, K, seg_max, has_z, rotate_rate, near_rate, bo, tq,
                 seed):
    np.random.seed(seed)
    pos = np.empty(K, np.int64)
    IN = np.empty(K, np.int64)
    OUT = np.empty(K, np.int64)
    _state(first, last, o, fl, pos, IN, OUT)
    return _kick(C, near, NC, cluster_of, first, last, pos, IN, OUT, o, fl, K, seg_max, has_z, rotate_rate, near_rate,
                 bo, tq)
