"""Teaching points along a weld path: positions, travel directions and torch directions.

The CAD file gives one torch vector per weld. It holds at the weld's start; along
the path the torch keeps its attitude relative to the travel direction: it is
carried by the rotation that takes the travel direction at the start to the travel
direction at the point (about the arc's axis along an arc; the smallest rotation
between the two directions at a corner). On a straight weld it is constant. Where
seed 1's case 1 or 2 applies, eqs. 8–9 replace it at the corner's points (see
:func:`oriented_axis`).

Point layout (the forward direction): ``start``; then per segment, for an arc a
``mid`` point (the arc's geometric mid point, half its sweep) and the segment's end
point, which is ``via`` between two segments and ``end`` after the last one. A
writer walks ``segment_kinds``: a line consumes one point (linear move), an arc two
(circular move through ``mid``). At a ``via`` the travel direction is that of the
segment that starts there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from olp_core.classify.shapes import PathPiece


@dataclass(frozen=True)
class PathPoint:
    """A teaching point in {O} before it is placed in {W}.

    ``vertex`` is the index in the weld's vertex chain (segment k starts at vertex k)
    or None for an arc's mid point. ``torch`` and ``travel`` are unit vectors.
    """

    role: str
    position: np.ndarray
    travel: np.ndarray
    torch: np.ndarray
    vertex: int | None


def _rotate(v: np.ndarray, axis: np.ndarray, angle_rad: float) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return Rotation.from_rotvec(axis * angle_rad).apply(v)


def _carry(torch: np.ndarray, t_from: np.ndarray, t_to: np.ndarray) -> np.ndarray:
    """``torch`` rotated by the smallest rotation taking unit ``t_from`` onto unit ``t_to``.

    A reversal (t_to = −t_from) turns by 180° about the vertical component
    orthogonal to ``t_from`` (about +X when ``t_from`` is vertical).
    """
    axis = np.cross(t_from, t_to)
    s = float(np.linalg.norm(axis))
    c = float(np.dot(t_from, t_to))
    if s < 1e-12:
        if c > 0:
            return torch
        up = np.array([0.0, 0.0, 1.0]) - t_from[2] * t_from
        if float(np.linalg.norm(up)) < 1e-9:
            up = np.array([1.0, 0.0, 0.0]) - t_from[0] * t_from
        return _rotate(torch, up / np.linalg.norm(up), np.pi)
    return _rotate(torch, axis / s, float(np.arctan2(s, c)))


def path_points(pieces: list[PathPiece], torch0) -> list[PathPoint]:
    """The weld's teaching points in {O} with travel and carried torch directions.

    Parameters
    ----------
    pieces : list of PathPiece
        The weld path in {O}, mm.
    torch0 : array_like, shape (3,)
        The CAD torch vector (any length > 0), valid at the weld's start.

    Returns
    -------
    list of PathPoint
        ``start``, [``mid``], ``via`` ..., ``end`` as described in the module docstring.
    """
    d = np.asarray(torch0, dtype=float)
    d = d / np.linalg.norm(d)
    t = pieces[0].tangent_at(0.0)
    pts = [PathPoint("start", pieces[0].start, t, d, 0)]
    for k, piece in enumerate(pieces):
        t0 = piece.tangent_at(0.0)
        d = _carry(d, t, t0)
        if piece.arc is not None:
            n, sweep = piece.arc.normal, piece.arc.sweep_rad
            pts.append(PathPoint("mid", piece.arc.point_at(0.5), piece.tangent_at(0.5), _rotate(d, n, 0.5 * sweep),
                                 None))
            d = _rotate(d, n, sweep)
        t = piece.tangent_at(1.0)
        if k + 1 < len(pieces):
            t_next = pieces[k + 1].tangent_at(0.0)
            pts.append(PathPoint("via", piece.end, t_next, _carry(d, t, t_next), k + 1))
        else:
            pts.append(PathPoint("end", piece.end, t, d, k + 1))
    return pts


def oriented_axis(u, reference) -> np.ndarray | None:
    """The unit axis of an eq. 8/9 vector, with the sense that keeps the torch on the CAD torch's side.

    Seed 1 does not say whether u_T points from the torch to the seam or back, and
    eqs. 8–9 rotate about the axes of {O}, so the sign of u_T's z component depends
    on the corner's heading. The corners evaluated lie on the plate (horizontal
    legs), and the CAD torch vector says on which side of the plate the torch is.
    So the sense is chosen whose z component has the sign of ``reference``'s z
    component (torch → seam). When either z component is 0 (within 1e-9) the sense
    with a non-negative dot product with ``reference`` is used; when that is 0 too,
    the sense pointing down (−z).

    Parameters
    ----------
    u : array_like, shape (3,) or None
        u_T1 or u_T2 (any length).
    reference : array_like, shape (3,)
        Unit carried CAD torch direction at the point (torch → seam).

    Returns
    -------
    numpy.ndarray of shape (3,), or None when ``u`` is None or zero.
    """
    if u is None:
        return None
    a = np.asarray(u, dtype=float)
    n = float(np.linalg.norm(a))
    if n < 1e-12:
        return None
    a = a / n
    ref = np.asarray(reference, dtype=float)
    if abs(a[2]) > 1e-9 and abs(ref[2]) > 1e-9:
        return a if (a[2] > 0) == (ref[2] > 0) else -a
    dot = float(np.dot(a, ref))
    if abs(dot) > 1e-9:
        return a if dot > 0 else -a
    return -a if a[2] > 0 else a
