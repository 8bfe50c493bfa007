"""Compiled inner loops of the collision sweep (numba): step over the samples that the
lower bounds of :mod:`olp_core.collision.bounds` prove free, without Python per sample.

The sweep (:mod:`olp_core.check.sweep`) hands a loop the state of its proofs (for each
geometry and each self pair, the sample up to which it is proven farther than the
margin) and gets back the first sample where a bound cannot clear something; there it
asks fcl. Motion bounds are cumulative sums along the trajectory: ``cm`` (K, C) holds one
cumulative bound per column and a proof uses a weighted sum of columns (``w``, (C,)).

Units: metres (bounds, motion), the trajectory's deg / mm for joint values.
"""

from __future__ import annotations

import numpy as np

from olp_core.collision.bounds import geometry_plates, pair_bound
from olp_core.collision.chain import _poses


def _jit(fn):
    from numba import njit

    return njit(cache=True, nogil=True)(fn)


def _motion_py(cm, w, k):
    s = 0.0
    for c in range(w.shape[0]):
        if w[c] != 0.0:
            s += w[c] * cm[k, c]
    return s


_motion = _jit(_motion_py)


def _advance_py(cm, w, k, d, margin, band):
    """The first sample after k that a clearance d (m) at k does not prove farther than
    the margin (less the band) along the motion bound ``cm · w``; K when it proves all."""
    if d <= margin + band:
        return k + 1
    target = _motion(cm, w, k) + d - margin - band
    lo, hi = k + 1, cm.shape[0]
    while lo < hi:
        mid = (lo + hi) // 2
        if _motion(cm, w, mid) >= target:
            hi = mid
        else:
            lo = mid + 1
    return lo


advance = _jit(_advance_py)


def _advance2_py(cm_a, w_a, cm_b, w_b, k, d, margin, band):
    """:func:`advance` along the sum of two motion bounds ``cm_a · w_a + cm_b · w_b``."""
    if d <= margin + band:
        return k + 1
    target = _motion(cm_a, w_a, k) + _motion(cm_b, w_b, k) + d - margin - band
    lo, hi = k + 1, cm_a.shape[0]
    while lo < hi:
        mid = (lo + hi) // 2
        if _motion(cm_a, w_a, mid) + _motion(cm_b, w_b, mid) >= target:
            hi = mid
        else:
            lo = mid + 1
    return lo


advance2 = _jit(_advance2_py)


def _renew_py(due, last, k):
    """Whether a proof is bounded again at sample k: it has run out, or more than half of
    it is used up (renewing it with the others keeps the tested samples few)."""
    return due <= k or 2 * (due - k) <= due - last


_renew = _jit(_renew_py)


def _skip_robot_py(k, pos, parent, placement, kind, axis, column, scale, home, world, geom_joint, geom_placement,
                   kinds, params, radii, lo, hi, node_lo, node_hi, node_kids, node_tris, root, tri_lo, tri_hi, refine_m,
                   body, tip, contact, cm, obj_w, due, last, pi, pj, pair_w, due_pair, last_pair, flips, margin, band,
                   clr, poses):
    """From sample k (a sample still to test), test samples with the bounds alone, moving
    each proof forward, until a sample where some bound is at or below the margin (plus
    the band): returns (that sample, or K when the trajectory is covered; samples tested).
    ``clr`` (G,) is each geometry's required clearance to the plates (m): a geometry's
    bound counts less its clearance."""
    n_k = pos.shape[0]
    clear = margin + band
    n_plates = lo.shape[0]
    tested = 0
    while k < n_k:
        tested += 1
        _poses(pos[k], parent, placement, kind, axis, column, scale, home, world, geom_joint, geom_placement, poses)
        at_seam = contact[k]
        if n_plates > 0:
            for bi in range(body.shape[0] + 1):
                if bi < body.shape[0]:
                    g = body[bi]
                elif tip >= 0 and not at_seam:
                    g = tip
                else:
                    break
                if not _renew(due[g], last[g], k):
                    continue
                d = geometry_plates(poses[g], kinds[g], params[g], lo, hi, node_lo, node_hi, node_kids, node_tris,
                                    root, tri_lo, tri_hi, refine_m) - clr[g]
                if d <= clear:
                    if due[g] <= k:
                        return k, tested - 1
                    continue  # still proven here: left to its due sample
                due[g] = advance(cm, obj_w[g], k, d, margin, band)
                last[g] = k
        for n in range(pi.shape[0]):
            if not _renew(due_pair[n], last_pair[n], k):
                continue
            i, j = pi[n], pj[n]
            d = pair_bound(poses[i], kinds[i], params[i], radii[i], poses[j], kinds[j], params[j], radii[j],
                           refine_m)
            if d <= clear:
                if due_pair[n] <= k:
                    return k, tested - 1
                continue
            due_pair[n] = advance(cm, pair_w[n], k, d, margin, band)
            last_pair[n] = k
        nxt = n_k
        if n_plates > 0:
            for bi in range(body.shape[0]):
                if due[body[bi]] < nxt:
                    nxt = due[body[bi]]
            if tip >= 0 and not at_seam and due[tip] < nxt:
                nxt = due[tip]
        for n in range(pi.shape[0]):
            if due_pair[n] < nxt:
                nxt = due_pair[n]
        # never step over a change of the tip rule
        f = np.searchsorted(flips, k, side="right")
        if f < flips.shape[0] and flips[f] < nxt:
            nxt = flips[f]
        if nxt >= n_k and k < n_k - 1:
            nxt = n_k - 1
        k = max(k + 1, nxt)
    return n_k, tested


skip_robot = _jit(_skip_robot_py)


def _skip_robot_pair_py(k, pos_a, pos_b, ca, cb, kinds_a, params_a, radii_a, kinds_b, params_b, radii_b, pi, pj,
                        w_a, w_b, due_pair, last_pair, cm_a, cm_b, margin, band, refine_m, clr, poses_a, poses_b):
    """Robot–robot: from step k, test steps with the bounds alone, moving each pair's
    proof forward, until a step where the bound of a pair (pi, pj) still to prove is at or
    below the margin plus band; returns (that step or the number of steps; steps tested).
    ``ca``/``cb`` are the two chains' arrays as tuples (:class:`GeometryChain` order);
    ``clr`` the clearance (m) the two robots keep: a pair's bound counts less it."""
    n_k = pos_a.shape[0]
    clear = margin + band
    tested = 0
    while k < n_k:
        tested += 1
        _poses(pos_a[k], ca[0], ca[1], ca[2], ca[3], ca[4], ca[5], ca[6], ca[7], ca[8], ca[9], poses_a)
        _poses(pos_b[k], cb[0], cb[1], cb[2], cb[3], cb[4], cb[5], cb[6], cb[7], cb[8], cb[9], poses_b)
        nxt = n_k
        for n in range(pi.shape[0]):
            if _renew(due_pair[n], last_pair[n], k):
                i, j = pi[n], pj[n]
                d = pair_bound(poses_a[i], kinds_a[i], params_a[i], radii_a[i], poses_b[j], kinds_b[j], params_b[j],
                               radii_b[j], refine_m) - clr
                if d > clear:
                    due_pair[n] = advance2(cm_a, w_a[n], cm_b, w_b[n], k, d, margin, band)
                    last_pair[n] = k
                elif due_pair[n] <= k:
                    return k, tested - 1
            if due_pair[n] < nxt:
                nxt = due_pair[n]
        if nxt >= n_k and k < n_k - 1:
            nxt = n_k - 1
        k = max(k + 1, nxt)
    return n_k, tested


skip_robot_pair = _jit(_skip_robot_pair_py)
