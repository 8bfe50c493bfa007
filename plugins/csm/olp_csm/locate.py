"""Seed 2's eq. (2) and the surface near a target, in the robot's nominal base frame (mm).

- :func:`locate_spot`: the 3-D position of a laser spot seen by n_c ≥ 2 cameras, the
  minimiser of φ_i = Σ_j |(x_c, y_c)^(j) − f(X; C^(j))|². For fixed C, f is linear in X
  (seed 2 calls it a linear estimation), so it is one linear least-squares solve; one
  camera gives rank 2 and no position.
- :func:`image_ray`: the line of points a camera model maps onto one image point.
- :func:`fit_local_surface` / :func:`intersect_ray`: a plane or a quadric fitted to the
  located spots near a target, and where a camera's ray meets it, with its normal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from olp_csm.view_model import projection_rows, view_direction


def locate_spot(views, image_px) -> tuple[np.ndarray, float]:
    """Eq. (2): the spot's position (3,) mm from its image points ``image_px`` (n_c, 2) in
    cameras with view parameters ``views`` (n_c, 6); and the rms image residual, px.
    Raises ValueError with fewer than two cameras or parallel views."""
    c = np.asarray(views, float).reshape(-1, 6)
    uv = np.asarray(image_px, float).reshape(-1, 2)
    if len(c) < 2:
        raise ValueError(f"seen by {len(c)} camera(s): eq. (2) needs at least two")
    a = np.vstack([projection_rows(ci) for ci in c])
    b = (uv - c[:, 4:6]).ravel()
    x, _, rank, _ = np.linalg.lstsq(a, b, rcond=None)
    if rank < 3:
        raise ValueError("the cameras that see it look along the same direction (rank < 3)")
    return x, float(np.sqrt(np.mean((a @ x - b) ** 2)))


def image_ray(view, image_px) -> tuple[np.ndarray, np.ndarray]:
    """The points X with f(X; C) = ``image_px``: (a point on the line, its unit direction,
    pointing from the camera into the scene)."""
    r = projection_rows(view)
    rhs = np.asarray(image_px, float) - np.asarray(view[4:6], float)
    x0 = np.linalg.lstsq(r, rhs, rcond=None)[0]
    return x0, view_direction(view)


def distance_to_line(points_mm, x0, d) -> np.ndarray:
    """Distances (k,) mm of points from the line through ``x0`` along unit ``d``."""
    rel = np.asarray(points_mm, float).reshape(-1, 3) - x0
    return np.linalg.norm(rel - np.outer(rel @ d, d), axis=1)


@dataclass(frozen=True)
class LocalSurface:
    """z' = h(x', y') in a frame at ``origin`` with axes ``axes`` (rows e1, e2, n; n the
    best plane's normal, pointing toward the cameras); ``coef`` of 1, x', y', x'², x'y', y'²
    (the last three zero for a plane); ``rms_mm``: fit residual."""

    origin: np.ndarray
    axes: np.ndarray
    coef: np.ndarray
    rms_mm: float
    kind: str

    def height(self, xy) -> tuple[np.ndarray, np.ndarray]:
        """h and its gradient (k, 2) at local (x', y') (k, 2)."""
        x, y = xy[:, 0], xy[:, 1]
        c = self.coef
        h = c[0] + c[1] * x + c[2] * y + c[3] * x * x + c[4] * x * y + c[5] * y * y
        g = np.column_stack([c[1] + 2 * c[3] * x + c[4] * y, c[2] + c[4] * x + 2 * c[5] * y])
        return h, g


def fit_local_surface(points_mm, toward, kind: str = "quadric") -> LocalSurface:
    """A plane (``kind="plane"``, ≥ 3 points) or quadric (≥ 6 points) through located spots
    (k, 3) mm; its normal is turned to point along ``toward`` (e.g. minus a view direction)."""
    p = np.asarray(points_mm, float).reshape(-1, 3)
    o = p.mean(axis=0)
    _, _, vt = np.linalg.svd(p - o)
    n = vt[2] if np.dot(vt[2], toward) >= 0 else -vt[2]
    e1 = vt[0]
    e2 = np.cross(n, e1)
    axes = np.array([e1, e2, n])
    loc = (p - o) @ axes.T
    x, y, z = loc[:, 0], loc[:, 1], loc[:, 2]
    if kind == "quadric":
        a = np.column_stack([np.ones_like(x), x, y, x * x, x * y, y * y])
    else:
        a = np.column_stack([np.ones_like(x), x, y])
    coef = np.linalg.lstsq(a, z, rcond=None)[0]
    rms = float(np.sqrt(np.mean((a @ coef - z) ** 2)))
    return LocalSurface(o, axes, np.concatenate([coef, np.zeros(6 - len(coef))]), rms, kind)


def intersect_ray(surface: LocalSurface, x0, d, iterations: int = 20) -> tuple[np.ndarray, np.ndarray]:
    """Where the line (``x0``, ``d``) meets the surface: the point (3,) mm and the surface's
    unit normal there (toward the cameras). Raises ValueError when it misses."""
    lo = (np.asarray(x0, float) - surface.origin) @ surface.axes.T
    ld = np.asarray(d, float) @ surface.axes.T
    if abs(ld[2]) < 1e-9:
        raise ValueError("the camera ray runs parallel to the surface")
    t = -lo[2] / ld[2]
    for _ in range(iterations):
        q = lo + t * ld
        h, g = surface.height(q[None, :2])
        f = q[2] - h[0]
        df = ld[2] - g[0] @ ld[:2]
        if abs(df) < 1e-12:
            raise ValueError("the camera ray grazes the surface")
        step = f / df
        t -= step
        if abs(step) < 1e-10:
            break
    q = lo + t * ld
    _, g = surface.height(q[None, :2])
    n_loc = np.array([-g[0, 0], -g[0, 1], 1.0])
    n = n_loc @ surface.axes
    return surface.origin + q @ surface.axes, n / np.linalg.norm(n)
