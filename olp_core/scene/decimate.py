"""Which samples of a trajectory the scene keeps: as few as the motion needs, within a
stated error of the TCP.

The scene writes each moving link as a static translate and orient followed by one
time-sampled op of its joint (``rotateX|Y|Z:joint`` in degrees, ``translate:joint``: see
:mod:`olp_core.scene.usd_stage`), so between two kept samples *a* < *b* a USD player shows
exactly the linear interpolation of the joint values. (Not quaternions: USD's xform
evaluation interpolates a time-sampled orient component-wise, which is off by far more than
this bound near the identity.) At a dropped sample *k* the shown configuration differs from
the true one by Δ_j = |q̃_j(k) − q_j(k)| per joint.

The TCP error that Δ causes is bounded without forward kinematics: moving joints one at a
time, a revolute joint j turning by Δ_j moves the TCP by at most ``r_j · Δ_j`` (``r_j`` an
upper bound of the distance from joint j's origin to the TCP: the lengths of the chain's
offsets below j, the travel of the prismatic joints below it, the flange and TCP offsets)
and turns it by Δ_j; a prismatic joint moves it by Δ_j. Hence

- position error ≤ Σ_revolute r_j·Δ_j + Σ_prismatic Δ_j  (mm),
- orientation error ≤ Σ_revolute Δ_j  (deg),

and :func:`kept_samples` keeps the samples (Douglas–Peucker on that bound, vectorised by
level; a long interval whose worst sample lies near one end is also cut in the middle, so
the number of levels stays logarithmic) that hold both below the given tolerances at every dropped sample, with no kept
interval turning a revolute joint by more than :data:`MAX_STEP_DEG` (for a link whose pose
the scene has to write as sampled quaternions). The first and last samples and those given
as ``must_keep`` are always kept.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Sequence

import numpy as np

if TYPE_CHECKING:
    from olp_core.collision.robot_instance import RobotInstance

MAX_STEP_DEG = 90.0
"""Largest change of a revolute joint between two kept samples, deg (slerp takes the short way)."""


def tcp_error_weights(inst: "RobotInstance", joint_names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """Per joint of ``joint_names`` the TCP position error per unit of joint error (mm/deg
    for a revolute joint, mm/mm for a prismatic one) and the orientation error per unit
    (1 deg/deg for a revolute joint, 0 for a prismatic one): see the module docstring.

    A joint that is not on the chain from the root to the flange gets the largest lever of
    the chain (it still moves something the viewer sees)."""
    pm = inst.pin_model
    flange = pm.frames[inst.flange_frame]
    tail_mm = 1000.0 * (float(np.linalg.norm(flange.placement.translation))
                        + float(np.linalg.norm(inst.tcp_in_flange[:3, 3])))
    lever: dict[int, float] = {}
    reach = tail_mm
    j = flange.parentJoint
    while j > 0:
        lever[j] = reach
        reach += 1000.0 * float(np.linalg.norm(pm.jointPlacements[j].translation))
        if _is_prismatic(pm, j):
            iq = pm.joints[j].idx_q
            lo, hi = float(pm.lowerPositionLimit[iq]), float(pm.upperPositionLimit[iq])
            travel = max(abs(lo), abs(hi)) if math.isfinite(lo) and math.isfinite(hi) else 0.0
            reach += 1000.0 * travel
        j = pm.parents[j]
    longest = max(lever.values(), default=tail_mm)
    pos = np.empty(len(joint_names))
    rot = np.empty(len(joint_names))
    for c, name in enumerate(joint_names):
        jid = pm.getJointId(name) if pm.existJointName(name) else 0
        if jid > 0 and _is_prismatic(pm, jid):
            pos[c], rot[c] = 1.0, 0.0
        else:
            pos[c], rot[c] = math.radians(lever.get(jid, longest)), 1.0
    return pos, rot


def _is_prismatic(pm, jid: int) -> bool:
    sn = pm.joints[jid].shortname()
    return sn.startswith("JointModelP") and not sn.startswith("JointModelPlanar")


def interpolation_error(values: np.ndarray, kept: np.ndarray, pos_w: np.ndarray,
                        rot_w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The bound of the TCP error (mm, deg) at every sample of ``values`` (K, n) when only
    the samples ``kept`` (sorted indices, first and last included) are kept and the joints
    are interpolated linearly between them; 0 at the kept samples."""
    values = np.asarray(values, float)
    k = np.arange(len(values))
    seg = np.clip(np.searchsorted(kept, k, side="right") - 1, 0, max(0, len(kept) - 2))
    a, b = kept[seg], kept[np.minimum(seg + 1, len(kept) - 1)]
    span = np.where(b > a, b - a, 1)
    t = ((k - a) / span)[:, None]
    d = np.abs(values[a] + t * (values[b] - values[a]) - values)
    return d @ pos_w, d @ rot_w


def kept_samples(values: np.ndarray, pos_w: np.ndarray, rot_w: np.ndarray, tol_mm: float, tol_deg: float,
                 must_keep: Sequence[int] | np.ndarray = ()) -> np.ndarray:
    """Sorted indices of the samples of ``values`` (K, n joint values, deg/mm) to keep so
    that the TCP error bound of :func:`interpolation_error` stays ≤ ``tol_mm`` and
    ≤ ``tol_deg`` at every sample (see the module docstring); ``pos_w``/``rot_w`` from
    :func:`tcp_error_weights`."""
    values = np.asarray(values, float)
    n = len(values)
    if n <= 2:
        return np.arange(n)
    kept = np.unique(np.concatenate([[0, n - 1], np.asarray(must_keep, np.int64)]))
    kept = kept[(kept >= 0) & (kept < n)]
    revolute = rot_w > 0
    a, b = kept[:-1], kept[1:]
    while len(a):
        inner = b - a - 1
        todo = inner > 0
        a, b, inner = a[todo], b[todo], inner[todo]
        if not len(a):
            break
        seg = np.repeat(np.arange(len(a)), inner)
        starts = np.concatenate([[0], np.cumsum(inner)[:-1]])
        k = np.repeat(a + 1, inner) + (np.arange(len(seg)) - np.repeat(starts, inner))
        ka, kb = a[seg], b[seg]
        t = ((k - ka) / (kb - ka))[:, None]
        d = np.abs(values[ka] + t * (values[kb] - values[ka]) - values[k])
        score = np.maximum(_over(d @ pos_w, tol_mm), _over(d @ rot_w, tol_deg))
        worst = np.maximum.reduceat(score, starts)
        step = np.abs(values[b] - values[a])[:, revolute].max(axis=1) if revolute.any() else np.zeros(len(a))
        split_err = worst > 1.0
        split_step = ~split_err & (step > MAX_STEP_DEG)
        if not (split_err.any() or split_step.any()):
            break
        # the worst sample of each interval that breaks the bound; the middle of one that turns too far
        first = np.flatnonzero((score == worst[seg]) & split_err[seg])
        _, pick = np.unique(seg[first], return_index=True)
        mid = (a + b) // 2
        cut = mid.copy()
        cut[split_err] = k[first[pick]]
        redo = split_err | split_step
        # a cut near an end of a long interval also cuts the middle: the depth stays logarithmic
        # (and on fr65 the more even spacing keeps ~20 % fewer samples than worst-point cuts alone)
        lop = redo & (b - a > 64) & (np.abs(cut - mid) > (b - a) // 4)
        cuts = np.concatenate([a[redo], cut[redo], mid[lop], b[redo]])
        owner = np.concatenate([np.flatnonzero(redo), np.flatnonzero(redo), np.flatnonzero(lop),
                                np.flatnonzero(redo)])
        order = np.lexsort((cuts, owner))
        cuts, owner = cuts[order], owner[order]
        keep = np.ones(len(cuts), bool)
        keep[1:] = (cuts[1:] != cuts[:-1]) | (owner[1:] != owner[:-1])
        cuts, owner = cuts[keep], owner[keep]
        kept = np.union1d(kept, cuts)
        same = owner[1:] == owner[:-1]
        a, b = cuts[:-1][same], cuts[1:][same]
    return kept


def _over(err: np.ndarray, tol: float) -> np.ndarray:
    """``err / tol``, with ``tol`` at least 1e-9 (mm or deg): at tolerance 0 only float
    noise below that counts as no error."""
    return err / max(tol, 1e-9)
