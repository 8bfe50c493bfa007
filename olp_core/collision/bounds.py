"""Lower bounds of distances between collision primitives and plates, compiled (numba).

A bound here is never larger than the true distance, so a bound above the clearance
proves a pair free without an fcl query; only pairs whose bound is at or below the
clearance go to fcl (see :mod:`olp_core.check.sweep`).

How the bounds are made
-----------------------
Each robot geometry is a primitive (sphere, capsule, cylinder, box; a cone is bounded by
its cylinder) with an exact **support function**: its half-extent along a unit direction
``n`` is ``r`` (sphere), ``r + h|a·n|`` (capsule), ``h|a·n| + r√(1-(a·n)²)`` (cylinder),
``Σ hᵢ|eᵢ·n|`` (box). Projected on the three axes of a frame, two convex sets lie
``gᵢ`` apart on axis i (0 where the projections overlap), and every pair of their points
is at least ``√(Σ gᵢ²)`` apart: a lower bound, exact when the sets face each other across
a plane of the frame.

- **geometry vs plate**: plates are triangle meshes (as fcl sees them: surfaces); each
  triangle's axis-aligned box contains it, so the distance to the nearest triangle box
  (in {W}, against the geometry's exact axis-aligned extent) bounds the distance to the
  plate. A plate's own box culls it first; triangles are visited only for plates whose
  box lies within ``refine_m``. Ship plates are axis-aligned slabs in {W}: for a torch
  facing a plate the bound is the exact distance to the face's plane.
- **geometry vs geometry** (self-collision, robot vs robot): the largest of the
  separations in {W}, in either geometry's own frame, and between the bounding spheres.

Units: metres.
"""

from __future__ import annotations

import numpy as np

SPHERE, CAPSULE, CYLINDER, BOX = 0, 1, 2, 3


def shape_table(geometry_objects) -> tuple[np.ndarray, np.ndarray]:
    """Kinds (G,) and parameters (G, 3) of coal primitives (Pinocchio ``GeometryObject`` s):
    sphere ``(r, 0, 0)``, capsule / cylinder / cone ``(r, h, 0)`` (h half the length, axis
    z), box ``(hx, hy, hz)`` (half sides). Raises ValueError for other shapes."""
    kinds, params = [], []
    for go in geometry_objects:
        g = go.geometry
        name = type(g).__name__
        if name == "Sphere":
            kinds.append(SPHERE)
            params.append((float(g.radius), 0.0, 0.0))
        elif name == "Capsule":
            kinds.append(CAPSULE)
            params.append((float(g.radius), float(g.halfLength), 0.0))
        elif name in ("Cylinder", "Cone"):  # a cone lies inside its cylinder
            kinds.append(CYLINDER)
            params.append((float(g.radius), float(g.halfLength), 0.0))
        elif name == "Box":
            kinds.append(BOX)
            params.append(tuple(float(v) for v in g.halfSide))
        else:
            raise ValueError(f"geometry {go.name}: no bound for shape {name}")
    return np.array(kinds, np.int64), np.array(params, float).reshape(-1, 3)


def bounding_radii(kinds: np.ndarray, params: np.ndarray) -> np.ndarray:
    """Radius (G,) of the sphere about each primitive's centre that holds it, metres."""
    out = np.empty(len(kinds))
    for i, (k, p) in enumerate(zip(kinds, params)):
        if k == SPHERE:
            out[i] = p[0]
        elif k == CAPSULE:
            out[i] = p[0] + p[1]
        elif k == CYLINDER:
            out[i] = float(np.hypot(p[0], p[1]))
        else:
            out[i] = float(np.linalg.norm(p))
    return out


class PlateBoxes:
    """Axis-aligned boxes of the plates and a bounding-box tree over each plate's
    triangles, {W}, metres.

    A plate's tree halves its triangles along the longest side of their box until
    :data:`LEAF` remain; a bound descends only into the boxes nearer than the best gap
    found so far.

    Parameters
    ----------
    meshes : sequence of (vertices (n, 3) m, faces (m, 3) int)
        One per plate, in the order of the world's plate objects.
    """

    LEAF = 4

    def __init__(self, meshes) -> None:
        los, his, tlo, thi = [], [], [], []
        n_lo, n_hi, n_kid, n_tri, roots = [], [], [], [], []
        n_t = 0
        for v, f in meshes:
            v = np.asarray(v, float)
            tri = v[np.asarray(f, np.int64).reshape(-1, 3)]  # (m, 3, 3)
            los.append(v.min(axis=0))
            his.append(v.max(axis=0))
            t_lo, t_hi = tri.min(axis=1), tri.max(axis=1)
            order: list[int] = []
            roots.append(self._build(t_lo, t_hi, np.arange(len(tri)), order, n_t, n_lo, n_hi, n_kid, n_tri))
            tlo.append(t_lo[order])
            thi.append(t_hi[order])
            n_t += len(tri)
        self.lo = np.array(los, float).reshape(-1, 3)
        self.hi = np.array(his, float).reshape(-1, 3)
        self.tri_lo = np.concatenate(tlo).reshape(-1, 3) if tlo else np.zeros((0, 3))
        self.tri_hi = np.concatenate(thi).reshape(-1, 3) if thi else np.zeros((0, 3))
        self.node_lo = np.array(n_lo, float).reshape(-1, 3)
        self.node_hi = np.array(n_hi, float).reshape(-1, 3)
        self.node_kids = np.array(n_kid, np.int64).reshape(-1, 2)  # children, (-1, -1) for a leaf
        self.node_tris = np.array(n_tri, np.int64).reshape(-1, 2)  # a leaf's triangle range
        self.root = np.array(roots, np.int64)

    def _build(self, t_lo, t_hi, idx, order, base, n_lo, n_hi, n_kid, n_tri) -> int:
        """Append the tree over triangles ``idx`` (plate-local) and return its root node;
        leaves' triangles go to ``order`` (their global index is ``base`` + position)."""
        node = len(n_lo)
        lo, hi = t_lo[idx].min(axis=0), t_hi[idx].max(axis=0)
        n_lo.append(lo)
        n_hi.append(hi)
        n_kid.append([-1, -1])
        n_tri.append([0, 0])
        if len(idx) <= self.LEAF:
            n_tri[node] = [base + len(order), base + len(order) + len(idx)]
            order.extend(idx.tolist())
            return node
        axis = int(np.argmax(hi - lo))
        centre = 0.5 * (t_lo[idx, axis] + t_hi[idx, axis])
        srt = idx[np.argsort(centre, kind="stable")]
        half = len(srt) // 2
        left = self._build(t_lo, t_hi, srt[:half], order, base, n_lo, n_hi, n_kid, n_tri)
        right = self._build(t_lo, t_hi, srt[half:], order, base, n_lo, n_hi, n_kid, n_tri)
        n_kid[node] = [left, right]
        return node

    def __len__(self) -> int:
        return len(self.lo)

    @property
    def arrays(self) -> tuple:
        """The arrays the compiled bounds take, in their order."""
        return (self.lo, self.hi, self.node_lo, self.node_hi, self.node_kids, self.node_tris, self.root,
                self.tri_lo, self.tri_hi)


def _jit(fn, inline: bool = False):
    from numba import njit

    return njit(cache=True, nogil=True, inline="always" if inline else "never")(fn)


def _extent_py(kind, p, r, dx, dy, dz):
    """Half-extent of a primitive (rotation ``r``: its axes as columns) along the unit
    direction (dx, dy, dz) given in the same frame as ``r``."""
    nx = r[0, 0] * dx + r[1, 0] * dy + r[2, 0] * dz
    ny = r[0, 1] * dx + r[1, 1] * dy + r[2, 1] * dz
    nz = r[0, 2] * dx + r[1, 2] * dy + r[2, 2] * dz
    if kind == 0:
        return p[0]
    if kind == 1:
        return p[0] + p[1] * abs(nz)
    if kind == 2:
        return p[1] * abs(nz) + p[0] * np.sqrt(max(0.0, 1.0 - nz * nz))
    return p[0] * abs(nx) + p[1] * abs(ny) + p[2] * abs(nz)


_extent = _jit(_extent_py, inline=True)


def _gap2_py(cx, cy, cz, sx, sy, sz, lo, hi, i):
    """Squared distance between the box (cx, cy, cz) ± (sx, sy, sz) and box i of lo/hi."""
    d2 = 0.0
    g = max(lo[i, 0] - (cx + sx), (cx - sx) - hi[i, 0])
    if g > 0.0:
        d2 += g * g
    g = max(lo[i, 1] - (cy + sy), (cy - sy) - hi[i, 1])
    if g > 0.0:
        d2 += g * g
    g = max(lo[i, 2] - (cz + sz), (cz - sz) - hi[i, 2])
    if g > 0.0:
        d2 += g * g
    return d2


_gap2 = _jit(_gap2_py, inline=True)


def _plate_gap2_py(cx, cy, cz, sx, sy, sz, p, lo, hi, node_lo, node_hi, node_kids, node_tris, root, tri_lo, tri_hi,
                   refine2, below2):
    """Squared lower bound of the distance between the box c ± s and plate p: the plate's
    box, or within ``refine2`` its nearest triangle box (boxes farther than ``below2``,
    the best found elsewhere, are skipped: the result is then at least ``below2``)."""
    d2 = _gap2(cx, cy, cz, sx, sy, sz, lo, hi, p)
    if d2 > refine2 or d2 >= below2:
        return d2
    best = below2
    stack = np.empty(64, np.int64)
    top = 0
    stack[0] = root[p]
    top = 1
    while top > 0:
        top -= 1
        node = stack[top]
        if _gap2(cx, cy, cz, sx, sy, sz, node_lo, node_hi, node) >= best:
            continue
        a, b = node_kids[node, 0], node_kids[node, 1]
        if a < 0:
            for t in range(node_tris[node, 0], node_tris[node, 1]):
                dt = _gap2(cx, cy, cz, sx, sy, sz, tri_lo, tri_hi, t)
                if dt < best:
                    best = dt
                    if best == 0.0:
                        return 0.0
            continue
        ga = _gap2(cx, cy, cz, sx, sy, sz, node_lo, node_hi, a)
        gb = _gap2(cx, cy, cz, sx, sy, sz, node_lo, node_hi, b)
        if ga <= gb:  # the nearer child is visited first
            if gb < best:
                stack[top] = b
                top += 1
            if ga < best:
                stack[top] = a
                top += 1
        else:
            if ga < best:
                stack[top] = a
                top += 1
            if gb < best:
                stack[top] = b
                top += 1
    return best


_plate_gap2 = _jit(_plate_gap2_py, inline=True)


def _geometry_plates_py(pose, kind, param, lo, hi, node_lo, node_hi, node_kids, node_tris, root, tri_lo, tri_hi,
                        refine_m):
    """Lower bound (m) of the distance between a posed geometry and the nearest plate."""
    r = pose[:3, :3]
    sx = _extent(kind, param, r, 1.0, 0.0, 0.0)
    sy = _extent(kind, param, r, 0.0, 1.0, 0.0)
    sz = _extent(kind, param, r, 0.0, 0.0, 1.0)
    cx, cy, cz = pose[0, 3], pose[1, 3], pose[2, 3]
    best = np.inf
    for p in range(lo.shape[0]):
        d2 = _plate_gap2(cx, cy, cz, sx, sy, sz, p, lo, hi, node_lo, node_hi, node_kids, node_tris, root, tri_lo,
                         tri_hi, refine_m * refine_m, best)
        if d2 < best:
            best = d2
            if best == 0.0:
                break
    return np.sqrt(best)


geometry_plates = _jit(_geometry_plates_py)


def _plate_bounds_py(poses, kinds, params, objs, lo, hi, node_lo, node_hi, node_kids, node_tris, root, tri_lo, tri_hi,
                     refine_m, out):
    """out[g, p] = lower bound (m) of the distance between geometry ``objs[g]`` (pose
    ``poses[objs[g]]``) and plate p: the plate's box distance beyond ``refine_m``, else
    the distance to its nearest triangle box."""
    for gi in range(objs.shape[0]):
        g = objs[gi]
        r = poses[g, :3, :3]
        sx = _extent(kinds[g], params[g], r, 1.0, 0.0, 0.0)
        sy = _extent(kinds[g], params[g], r, 0.0, 1.0, 0.0)
        sz = _extent(kinds[g], params[g], r, 0.0, 0.0, 1.0)
        cx, cy, cz = poses[g, 0, 3], poses[g, 1, 3], poses[g, 2, 3]
        for p in range(lo.shape[0]):
            out[gi, p] = np.sqrt(_plate_gap2(cx, cy, cz, sx, sy, sz, p, lo, hi, node_lo, node_hi, node_kids,
                                             node_tris, root, tri_lo, tri_hi, refine_m * refine_m, np.inf))


plate_bounds = _jit(_plate_bounds_py)


def _frame_gap2_py(pose_a, ka, pa, pose_b, kb, pb, rf, dx, dy, dz):
    """Squared separation of two posed primitives projected on the axes of rotation
    ``rf`` (columns, in {W}); (dx, dy, dz) is b's centre minus a's."""
    ra = pose_a[:3, :3]
    rb = pose_b[:3, :3]
    d2 = 0.0
    for i in range(3):
        fx, fy, fz = rf[0, i], rf[1, i], rf[2, i]
        g = abs(dx * fx + dy * fy + dz * fz) - _extent(ka, pa, ra, fx, fy, fz) - _extent(kb, pb, rb, fx, fy, fz)
        if g > 0.0:
            d2 += g * g
    return d2


_frame_gap2 = _jit(_frame_gap2_py)


def _pair_py(pose_a, ka, pa, rad_a, pose_b, kb, pb, rad_b, cutoff):
    """Lower bound (m) of the distance between two posed primitives: the largest of the
    bounding spheres' distance and the separations along the axes of {W}, of a and of b;
    beyond ``cutoff`` the bounding spheres' distance alone."""
    dx = pose_b[0, 3] - pose_a[0, 3]
    dy = pose_b[1, 3] - pose_a[1, 3]
    dz = pose_b[2, 3] - pose_a[2, 3]
    sphere = np.sqrt(dx * dx + dy * dy + dz * dz) - rad_a - rad_b
    if sphere > cutoff:
        return sphere
    best = sphere * abs(sphere) if sphere > 0.0 else 0.0
    ra = pose_a[:3, :3]
    rb = pose_b[:3, :3]
    # {W}
    d2 = 0.0
    g = abs(dx) - _extent(ka, pa, ra, 1.0, 0.0, 0.0) - _extent(kb, pb, rb, 1.0, 0.0, 0.0)
    if g > 0.0:
        d2 += g * g
    g = abs(dy) - _extent(ka, pa, ra, 0.0, 1.0, 0.0) - _extent(kb, pb, rb, 0.0, 1.0, 0.0)
    if g > 0.0:
        d2 += g * g
    g = abs(dz) - _extent(ka, pa, ra, 0.0, 0.0, 1.0) - _extent(kb, pb, rb, 0.0, 0.0, 1.0)
    if g > 0.0:
        d2 += g * g
    if d2 > best:
        best = d2
    d2 = _frame_gap2(pose_a, ka, pa, pose_b, kb, pb, ra, dx, dy, dz)
    if d2 > best:
        best = d2
    d2 = _frame_gap2(pose_a, ka, pa, pose_b, kb, pb, rb, dx, dy, dz)
    if d2 > best:
        best = d2
    return np.sqrt(best)


pair_bound = _jit(_pair_py)


def _pair_bounds_py(poses_a, kinds_a, params_a, rad_a, poses_b, kinds_b, params_b, rad_b, pi, pj, cutoff, out):
    """out[n] = lower bound (m) of the distance between geometry ``pi[n]`` of a and
    ``pj[n]`` of b (:func:`pair_bound`)."""
    for n in range(pi.shape[0]):
        i, j = pi[n], pj[n]
        out[n] = pair_bound(poses_a[i], kinds_a[i], params_a[i], rad_a[i], poses_b[j], kinds_b[j], params_b[j],
                            rad_b[j], cutoff)


pair_bounds = _jit(_pair_bounds_py)
