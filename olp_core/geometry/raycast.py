"""Rays against a block's triangles: the first plate a touch search meets.

Shared by the planner (which checks that a planned touch search meets the plates it is
meant for, :mod:`olp_core.plan.touch_pairs`) and the controller emulators (which find the
contact on the "real", deviated block). Ray–triangle tests are trimesh's
(:func:`trimesh.ray.ray_triangle.ray_triangle_id`); its broad phase normally needs the
optional ``rtree`` package, and :class:`TriangleBoundsIndex` stands in for it with numpy.

Units: mm; directions are unit vectors.
"""

from __future__ import annotations

import numpy as np


class TriangleBoundsIndex:
    """Broad phase for :func:`trimesh.ray.ray_triangle.ray_triangle_id`: the triangles
    whose axis-aligned bounds overlap a query box (the part of an ``rtree.Index`` it uses).

    Parameters
    ----------
    triangles : ndarray, shape (n, 3, 3)
        Triangle corners, mm.
    """

    def __init__(self, triangles: np.ndarray) -> None:
        self._lo = triangles.min(axis=1)
        self._hi = triangles.max(axis=1)
        self.bounds = np.concatenate([self._lo.min(axis=0), self._hi.max(axis=0)]) if len(triangles) else \
            np.zeros(6)

    def intersection(self, box: np.ndarray) -> np.ndarray:
        """Indices of triangles whose bounds overlap ``box`` = (xmin, ymin, zmin, xmax, ymax, zmax)."""
        box = np.asarray(box, float)
        ok = np.all(self._lo <= box[3:], axis=1) & np.all(self._hi >= box[:3], axis=1)
        return np.nonzero(ok)[0]


def triangle_normals(tris: np.ndarray) -> np.ndarray:
    """Unit normals of triangles ``(n, 3, 3)``, shape (n, 3)."""
    if not len(tris):
        return np.zeros((0, 3))
    n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    return n / np.linalg.norm(n, axis=1)[:, None]


class BlockRays:
    """A block's triangles in {W} with their normals and broad phase, for first-hit queries.

    Parameters
    ----------
    triangles : ndarray, shape (n, 3, 3)
        Triangle corners in {W}, mm; degenerate (zero-area) triangles are dropped.
    """

    def __init__(self, triangles: np.ndarray) -> None:
        tris = np.asarray(triangles, float).reshape(-1, 3, 3)
        area2 = np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1)
        self.triangles = tris[area2 > 1e-9]
        self.normals = triangle_normals(self.triangles)
        self.index = TriangleBoundsIndex(self.triangles) if len(self.triangles) else None

    @classmethod
    def from_block(cls, block, placement) -> "BlockRays":
        """The triangles of ``block.geometry.meshes`` ({O}, mm) placed in {W} by ``placement``
        (:class:`olp_core.domain.Placement`: translation mm, rotation about Z deg)."""
        from olp_core.geometry.placement import matrix_from_placement

        t = np.asarray(matrix_from_placement(placement), float)
        tris = [np.asarray(m.vertices, float)[np.asarray(m.faces, int)] for m in block.geometry.meshes
                if m.faces and m.vertices]
        tri_o = np.concatenate(tris, axis=0) if tris else np.zeros((0, 3, 3))
        return cls(tri_o @ t[:3, :3].T + t[:3, 3])

    def first_hits(self, origins, direction, max_mm: float) -> tuple[np.ndarray, np.ndarray]:
        """First triangle along ``direction`` from each of ``origins`` within ``max_mm``.

        Parameters
        ----------
        origins : array_like, shape (m, 3)
            Ray starts, mm in {W}.
        direction : array_like, shape (3,)
            Unit direction shared by all rays.
        max_mm : float
            Longest distance searched, mm.

        Returns
        -------
        distance : ndarray, shape (m,)
            Distance to the first hit, mm (``inf`` where nothing is hit).
        triangle : ndarray of int, shape (m,)
            Index of the triangle hit (``-1`` where nothing is hit).
        """
        from trimesh.ray.ray_triangle import ray_triangle_id

        o = np.asarray(origins, float).reshape(-1, 3)
        d = np.asarray(direction, float).reshape(3)
        dist = np.full(len(o), np.inf)
        tri = np.full(len(o), -1, np.int64)
        if self.index is None or not len(o):
            return dist, tri
        dirs = np.broadcast_to(d, o.shape).copy()
        tri_ids, ray_ids, locations = ray_triangle_id(self.triangles, o, dirs, triangles_normal=self.normals,
                                                      tree=self.index, multiple_hits=True)
        if not len(locations):
            return dist, tri
        t = np.einsum("ij,j->i", np.asarray(locations) - o[ray_ids], d)
        ok = (t >= -1e-9) & (t <= max_mm + 1e-9)
        for k in np.nonzero(ok)[0][np.argsort(t[ok], kind="stable")][::-1]:  # nearest written last
            dist[ray_ids[k]] = t[k]
            tri[ray_ids[k]] = tri_ids[k]
        return dist, tri
