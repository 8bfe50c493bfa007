"""Which of many configurations the lower bounds alone prove free: one compiled call over
all of them, for a caller (a controller emulator) that asks :func:`violations_at` at many
samples of a move, most of them far from the plates.

A configuration is **proven free** when, with the very same computations
:func:`~olp_core.check.clearance_query.violations_at` starts with (the compiled
forward kinematics of :class:`~olp_core.collision.chain.GeometryChain`, the plate bounds
of :func:`~olp_core.collision.bounds.plate_bounds`, the self-pair bounds of
:func:`~olp_core.collision.bounds.pair_bounds`, the same thresholds), no geometry–plate
pair and no checked self pair is left for fcl to measure: ``violations_at`` then returns
nothing there. Every other configuration is left to ``violations_at`` (the bounds are
conservative: "not proven" says nothing about a violation). No sample is skipped that
is not proven free, no clearance is loosened.

Units: joint values deg / mm (URDF convention); bounds and clearances metres.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Sequence

import numpy as np

from olp_core.collision.bounds import _extent, _plate_gap2, pair_bound
from olp_core.collision.chain import _poses

if TYPE_CHECKING:
    from olp_core.collision.world import CollisionWorld


def _jit(fn):
    from numba import njit

    return njit(cache=True, nogil=True)(fn)


def _free_rows_py(pos, parent, placement, kind, axis, column, scale, home, world, geom_joint, geom_placement,
                  kinds, params, radii, lo, hi, node_lo, node_hi, node_kids, node_tris, root, tri_lo, tri_hi,
                  refine_m, objs, thr, pi, pj, cutoff, band, poses, out):
    """out[k] = True where no bound of row k of ``pos`` is at or below its threshold:
    geometry ``objs[g]`` against each plate (``thr[g]``, as ``plate_bounds`` computes the
    bound) and self pair (``pi[n]``, ``pj[n]``) (``band``, as ``pair_bounds`` with
    ``cutoff``)."""
    refine2 = refine_m * refine_m
    for k in range(pos.shape[0]):
        _poses(pos[k], parent, placement, kind, axis, column, scale, home, world, geom_joint, geom_placement, poses)
        free = True
        for gi in range(objs.shape[0]):
            g = objs[gi]
            r = poses[g, :3, :3]
            sx = _extent(kinds[g], params[g], r, 1.0, 0.0, 0.0)
            sy = _extent(kinds[g], params[g], r, 0.0, 1.0, 0.0)
            sz = _extent(kinds[g], params[g], r, 0.0, 0.0, 1.0)
            cx, cy, cz = poses[g, 0, 3], poses[g, 1, 3], poses[g, 2, 3]
            for p in range(lo.shape[0]):
                d = np.sqrt(_plate_gap2(cx, cy, cz, sx, sy, sz, p, lo, hi, node_lo, node_hi, node_kids, node_tris,
                                        root, tri_lo, tri_hi, refine2, np.inf))
                if d <= thr[gi]:
                    free = False
                    break
            if not free:
                break
        if free:
            for n in range(pi.shape[0]):
                i, j = pi[n], pj[n]
                if pair_bound(poses[i], kinds[i], params[i], radii[i], poses[j], kinds[j], params[j], radii[j],
                              cutoff) <= band:
                    free = False
                    break
        out[k] = free


_free_rows = _jit(_free_rows_py)


def free_configurations(world: "CollisionWorld", robot: str, q_samples_urdf, *, tip_may_touch: bool | None = None,
                        joint_names: Sequence[str] | None = None, sensing: bool = False) -> np.ndarray:
    """Bools (n,): True where :func:`~olp_core.check.clearance_query.violations_at` of
    ``robot`` at that row of ``q_samples_urdf`` (n, dof; URDF deg / mm) with the same
    ``tip_may_touch`` and ``sensing`` is proven to find nothing by its bounds alone (no
    pair left for fcl); False where it must be asked."""
    from olp_core.check.sweep import BAND_M, REFINE_M, _prepared
    from olp_core.errors import RobotModelError

    q = np.ascontiguousarray(np.atleast_2d(np.asarray(q_samples_urdf, float)))
    names = list(joint_names) if joint_names is not None else list(world.robot(robot).joint_names)
    if q.shape[1] != len(names):
        raise ValueError(f"{q.shape[1]} joint values per sample for robot {robot}'s {len(names)} joints")
    out = np.zeros(len(q), bool)
    if not len(q):
        return out
    try:
        g, rob, pairs, _ = _prepared(world, robot, names)
    except (RobotModelError, ValueError) as exc:
        raise RobotModelError(f"robot {robot}: clearances need the collision bounds: {exc}") from exc
    clr = world.geometry_clearances_m(robot, sensing)
    if world._plates:
        # the tool's geometries (last) first: near a plate most often, they end a row's test soonest
        objs = np.array([i for i in range(rob.n) if i != g.tip or tip_may_touch is not True][::-1], np.int64)
        arrays = world.plate_boxes.arrays
    else:
        from olp_core.collision.bounds import PlateBoxes

        objs = np.zeros(0, np.int64)
        arrays = PlateBoxes([]).arrays
    thr = np.ascontiguousarray(np.maximum(clr[objs], BAND_M), float)
    refine = max(REFINE_M, float(clr.max(initial=0.0)) + 0.005)
    pi = np.array([x for x, _ in pairs], np.int64)
    pj = np.array([y for _, y in pairs], np.int64)
    ch = rob.chain
    _free_rows(q, ch.parent, ch.placement, ch.kind, ch.axis, ch.column, ch.scale, ch.home, ch.world, ch.geom_joint,
               ch.geom_placement, rob.kinds, rob.params, rob.radii, *arrays, refine, objs, thr, pi, pj, REFINE_M,
               BAND_M, np.empty((rob.n, 4, 4)), out)
    return out

