"""The geometric signature of a block's seams, for the program library
(:mod:`olp_core.plan.library`): which stored block a new one equals up to a rigid motion,
or has the same shape as with other sizes (seed 1 Fig. 3's variable form), and which of
its seams is which.

- **Seam label**: (geometry class, torch case).
- **Canonical frame**: the centroid of all seam end points; x along the principal axis of
  the end points in the xy plane (the eigenvector of their 2×2 covariance with the
  larger eigenvalue), its sign such that the third moment of the points along it is
  positive; z up. A rigid motion of the block in the xy plane and a rotation about z
  moves the frame with the block, so the seams' coordinates in it do not change. Where
  the rule is ambiguous (third moment within :data:`AMBIGUOUS` of 0, or the two
  eigenvalues within :data:`AMBIGUOUS` of each other) the other candidates (x turned by
  180°, and by ±90°) are tried too.
- **Exact match**: the same number of seams, the same sorted multiset of pairwise
  distances of all end points (a cheap invariant, within ``tol_mm``), and a one-to-one
  map of seams with the same label whose end points (either way round) and length agree
  within ``tol_mm`` in the canonical frames.
- **Topology**: the graph whose nodes are the labelled seams and whose edges join two
  seams with end points within :data:`JOIN_MM` of each other, or an end point within it
  of the other seam's line between its ends (a T joint: how seams meet); its hash is a
  Weisfeiler–Lehman hash (3 rounds), independent of file order and of sizes. A
  **variable-form match** is a label-preserving one-to-one map of seams (the least-cost
  assignment of their mid points in the canonical frame scaled to the block's extents,
  so a block stretched along an axis maps onto itself) that carries every edge of the
  graph to an edge.

The **canonical index** of a seam is its place in the order by (label, canonical mid
point rounded to 0.1 mm): the same for every placement and file order of the block.
Units: mm.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from typing import Sequence as Seq

import numpy as np

JOIN_MM = 2.0
"""Seam ends within this distance meet (an edge of the topology graph), mm."""
AMBIGUOUS = 1e-3
"""Relative size below which the canonical frame's sign or axis rule is ambiguous."""


@dataclass(frozen=True)
class SeamShape:
    """One seam as the signature sees it: id, label, end points in {W} and length (mm)."""

    id: str
    label: str
    start: tuple[float, float, float]
    end: tuple[float, float, float]
    length_mm: float


def seam_shapes(seams: Seq) -> list[SeamShape]:
    """The :class:`SeamShape` of each :class:`~olp_core.domain.Seam` (its first and last
    weld point)."""
    return [SeamShape(s.id, f"{s.geometry_class.value}/{s.torch_case or 0}", tuple(s.points[0].position),
                      tuple(s.points[-1].position), float(s.length_mm)) for s in seams]


@dataclass
class BlockSignature:
    """The seams of one block in its canonical frame (see the module)."""

    labels: list[str]
    ids: list[str]
    starts: np.ndarray  # (n, 3) canonical
    ends: np.ndarray
    lengths: np.ndarray
    frame: tuple[float, float, float, float]  # centroid x, y, z (mm) and the x axis' angle in {W}, rad
    alternatives: list[float]  # further x-axis angles to try, rad
    edges: set[tuple[int, int]]

    @property
    def mids(self) -> np.ndarray:
        return 0.5 * (self.starts + self.ends)

    def canonical_order(self) -> list[int]:
        """Seam positions in canonical-index order."""
        m = np.round(self.mids, 1)
        return sorted(range(len(self.ids)), key=lambda i: (self.labels[i], *m[i].tolist(), self.lengths[i]))

    def topology_hash(self) -> str:
        n = len(self.labels)
        nb: list[list[int]] = [[] for _ in range(n)]
        for i, j in self.edges:
            nb[i].append(j)
            nb[j].append(i)
        cur = list(self.labels)
        seen = [sorted(cur)]
        for _ in range(3):
            cur = [hashlib.sha256((cur[i] + "|" + ",".join(sorted(cur[j] for j in nb[i]))).encode()).hexdigest()[:16]
                   for i in range(n)]
            seen.append(sorted(cur))
        return hashlib.sha256(json.dumps([n, len(self.edges), seen]).encode()).hexdigest()

    def signature_hash(self) -> str:
        """A key for identical blocks (lengths and canonical mid points rounded to 1 mm);
        matching within a tolerance is :func:`exact_match`'s."""
        o = self.canonical_order()
        rows = [[self.labels[i], round(float(self.lengths[i])), *np.round(self.mids[i]).astype(int).tolist()]
                for i in o]
        return hashlib.sha256(json.dumps(rows).encode()).hexdigest()

    def to_json(self) -> dict:
        o = self.canonical_order()
        return {"frame": list(self.frame), "alternatives": self.alternatives,
                "seams": [{"label": self.labels[i], "start": self.starts[i].round(4).tolist(),
                           "end": self.ends[i].round(4).tolist(), "length_mm": round(float(self.lengths[i]), 4)}
                          for i in o]}

    @classmethod
    def from_json(cls, d: dict) -> "BlockSignature":
        seams = d["seams"]
        starts = np.array([s["start"] for s in seams], float).reshape(-1, 3)
        ends = np.array([s["end"] for s in seams], float).reshape(-1, 3)
        return cls(labels=[s["label"] for s in seams], ids=[str(k) for k in range(len(seams))], starts=starts,
                   ends=ends, lengths=np.array([s["length_mm"] for s in seams], float), frame=tuple(d["frame"]),
                   alternatives=list(d["alternatives"]), edges=_edges(starts, ends))


def _edges(starts: np.ndarray, ends: np.ndarray) -> set[tuple[int, int]]:
    n = len(starts)
    if n == 0:
        return set()
    pts = np.concatenate([starts, ends])  # point k belongs to seam k % n
    d = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=2)
    a, b = np.nonzero(d <= JOIN_MM)
    out = {(min(i, j), max(i, j)) for i, j in zip((a % n).tolist(), (b % n).tolist()) if i != j}
    # an end on another seam's line between its ends (a T joint)
    seg = ends - starts
    ll = np.maximum(np.einsum("ij,ij->i", seg, seg), 1e-12)
    t = np.clip(np.einsum("kjc,jc->kj", pts[:, None, :] - starts[None], seg) / ll[None], 0.0, 1.0)
    near = np.linalg.norm(pts[:, None, :] - (starts[None] + t[..., None] * seg[None]), axis=2)
    a, b = np.nonzero(near <= JOIN_MM)
    out |= {(min(i, j), max(i, j)) for i, j in zip((a % n).tolist(), b.tolist()) if i != j}
    return out


def _rot(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def block_signature(shapes: Seq[SeamShape]) -> BlockSignature:
    """The signature of a block's seams (see the module)."""
    s = np.array([x.start for x in shapes], float).reshape(-1, 3)
    e = np.array([x.end for x in shapes], float).reshape(-1, 3)
    pts = np.concatenate([s, e])
    c = pts.mean(axis=0) if len(pts) else np.zeros(3)
    xy = pts[:, :2] - c[:2]
    alternatives: list[float] = []
    if len(xy) >= 2:
        w, v = np.linalg.eigh(xy.T @ xy / len(xy))
        u = v[:, 1]
        scale = max(float(w[1]), 1e-12)
        proj = xy @ u
        m3 = float(np.mean(proj ** 3))
        if m3 < 0:
            u = -u
        angle = float(np.arctan2(u[1], u[0]))
        if abs(m3) <= AMBIGUOUS * scale ** 1.5:
            alternatives.append(angle + np.pi)
        if (w[1] - w[0]) <= AMBIGUOUS * scale:
            alternatives += [angle + np.pi / 2, angle - np.pi / 2]
            if angle + np.pi not in alternatives:
                alternatives.append(angle + np.pi)
    else:
        angle = 0.0
    r = _rot(angle)
    cs, ce = (s - c) @ r, (e - c) @ r  # row vectors: R^T p
    return BlockSignature(labels=[x.label for x in shapes], ids=[x.id for x in shapes], starts=cs, ends=ce,
                          lengths=np.array([x.length_mm for x in shapes], float),
                          frame=(float(c[0]), float(c[1]), float(c[2]), angle), alternatives=alternatives,
                          edges=_edges(cs, ce))


def _in_frame(sig: BlockSignature, angle: float) -> tuple[np.ndarray, np.ndarray]:
    """``sig``'s canonical coordinates had its frame's x axis been at ``angle``."""
    r = _rot(sig.frame[3] - angle)  # canonical(angle) = R(a0 - angle)^T-wise: rotate by (a0 - angle)
    return sig.starts @ r.T, sig.ends @ r.T


def _distances(sig: BlockSignature) -> np.ndarray:
    pts = np.concatenate([sig.starts, sig.ends])
    d = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=2)
    return np.sort(d[np.triu_indices(len(pts), 1)])


@dataclass(frozen=True)
class SeamMatch:
    """New seam ``new`` (position in the new signature) is stored seam ``stored``
    (position in the stored one); ``reversed``: its start is the stored seam's end."""

    new: int
    stored: int
    reversed: bool


def exact_match(stored: BlockSignature, new: BlockSignature, tol_mm: float = 0.5) -> list[SeamMatch] | None:
    """The one-to-one map of ``new``'s seams onto ``stored``'s when the blocks are equal up
    to a rigid motion (xy plane, rotation about z) within ``tol_mm``, else None."""
    n = len(new.labels)
    if n != len(stored.labels) or sorted(new.labels) != sorted(stored.labels) or n == 0:
        return None
    if np.max(np.abs(_distances(new) - _distances(stored))) > tol_mm:
        return None
    for angle in [new.frame[3], *new.alternatives]:
        ns, ne = _in_frame(new, angle)
        fwd = np.maximum(np.linalg.norm(ns[:, None] - stored.starts[None], axis=2),
                         np.linalg.norm(ne[:, None] - stored.ends[None], axis=2))
        rev = np.maximum(np.linalg.norm(ns[:, None] - stored.ends[None], axis=2),
                         np.linalg.norm(ne[:, None] - stored.starts[None], axis=2))
        same = (np.array(new.labels)[:, None] == np.array(stored.labels)[None, :]) & (
            np.abs(new.lengths[:, None] - stored.lengths[None, :]) <= tol_mm)
        cost = np.where(same, np.minimum(fwd, rev), np.inf)
        out, used = [], set()
        for i in range(n):
            row = cost[i].copy()
            row[list(used)] = np.inf
            j = int(np.argmin(row))
            if row[j] > tol_mm:
                break
            used.add(j)
            out.append(SeamMatch(i, j, bool(rev[i, j] < fwd[i, j])))
        else:
            return out
    return None


def topology_match(stored: BlockSignature, new: BlockSignature) -> list[SeamMatch] | None:
    """A label-preserving one-to-one map of ``new``'s seams onto ``stored``'s that carries
    every edge of the topology graph to an edge (the variable form: same shape, other
    sizes), else None. Seams are paired by the least-cost assignment of their mid points
    in the canonical frames scaled to each block's extents."""
    from scipy.optimize import linear_sum_assignment

    n = len(new.labels)
    if n != len(stored.labels) or n == 0 or len(new.edges) != len(stored.edges) or \
            sorted(new.labels) != sorted(stored.labels):
        return None

    def scaled(a: np.ndarray, b: np.ndarray, ref: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = ref.min(axis=0), ref.max(axis=0)
        ext = np.where(hi - lo > 1.0, hi - lo, 1.0)
        return (a - lo) / ext, (b - lo) / ext

    both = np.concatenate([stored.starts, stored.ends])
    ss, se = scaled(stored.starts, stored.ends, both)
    best: tuple[float, list[SeamMatch]] | None = None
    for angle in [new.frame[3], *new.alternatives]:
        ns, ne = _in_frame(new, angle)
        ns, ne = scaled(ns, ne, np.concatenate([ns, ne]))
        fwd = np.linalg.norm(ns[:, None] - ss[None], axis=2) + np.linalg.norm(ne[:, None] - se[None], axis=2)
        rev = np.linalg.norm(ns[:, None] - se[None], axis=2) + np.linalg.norm(ne[:, None] - ss[None], axis=2)
        same = np.array(new.labels)[:, None] == np.array(stored.labels)[None, :]
        cost = np.where(same, np.minimum(fwd, rev), 1e9)
        rows, cols = linear_sum_assignment(cost)
        if np.any(cost[rows, cols] >= 1e9):
            continue
        to = dict(zip(rows.tolist(), cols.tolist()))
        if {(min(to[i], to[j]), max(to[i], to[j])) for i, j in new.edges} != stored.edges:
            continue
        total = float(cost[rows, cols].sum())
        if best is None or total < best[0]:
            best = (total, [SeamMatch(i, to[i], bool(rev[i, to[i]] < fwd[i, to[i]])) for i in range(n)])
    return None if best is None else best[1]
