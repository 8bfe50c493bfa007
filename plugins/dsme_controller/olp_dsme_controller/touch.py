"""Touch sensing against the block: the emulator's "real" block and ray casting.

A shipyard block never lies exactly where the drawing says. The emulator keeps two
poses of the block's meshes (given in the object frame {O}, mm):

- the *CAD* pose: the cell's placement of {O} in {W} (seed 1 eq. 13: translation and
  rotation about Z);
- the *real* pose: the CAD pose moved by a :class:`Deviation` — a translation
  ``(x_mm, y_mm, z_mm)`` along the axes of {W} and a rotation ``rz_deg`` about the
  vertical axis through the CAD origin of {O}::

      p_real = Rz(rz) · (p_cad − o_cad) + o_cad + t        (all in {W}, mm)

A touch search (``RTOUCH``) moves the wire tip from the TCP along a direction for at
most ``L`` mm until it meets a plate. The emulator finds the contact by casting that
ray against the real meshes (:func:`trimesh.ray.ray_triangle.ray_triangle_id`), and the
contact the program was planned for by casting the same ray against the CAD meshes.
Their difference, along the search direction, is the deviation the touch found; the
interpreter turns it into the shift that corrects the following points.

The ray queries are the core's (:class:`olp_core.geometry.raycast.BlockRays`, the same
the planner uses to check that a planned search meets the plates it is meant for).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from olp_core.errors import UserInputError
from olp_core.geometry.raycast import BlockRays

MAX_TRIANGLES = 2_000_000
"""Bound on the triangles of one block, to keep a block transfer's memory bounded."""


@dataclass(frozen=True)
class Deviation:
    """Pose of the real block relative to its CAD pose: mm along {W}, degrees about Z through o_cad."""

    x_mm: float = 0.0
    y_mm: float = 0.0
    z_mm: float = 0.0
    rz_deg: float = 0.0

    def __post_init__(self) -> None:
        for k in ("x_mm", "y_mm", "z_mm", "rz_deg"):
            v = getattr(self, k)
            if not math.isfinite(v):
                raise ValueError(f"deviation {k} must be finite")

    def as_dict(self) -> dict[str, float]:
        return {"x_mm": self.x_mm, "y_mm": self.y_mm, "z_mm": self.z_mm, "rz_deg": self.rz_deg}

    @property
    def is_zero(self) -> bool:
        return self.x_mm == self.y_mm == self.z_mm == self.rz_deg == 0.0

    @classmethod
    def parse(cls, text: str) -> "Deviation":
        """``"dx,dy,dz[,rz]"`` (mm, mm, mm, deg) → Deviation; raises ValueError."""
        vals = [float(v) for v in text.replace(" ", "").split(",") if v != ""]
        if len(vals) not in (3, 4):
            raise ValueError("a deviation is 'dx,dy,dz' or 'dx,dy,dz,rz' (mm, deg)")
        return cls(*vals)


def rz_matrix(deg: float) -> np.ndarray:
    """Rotation about Z by ``deg`` degrees, shape (3, 3)."""
    a = math.radians(deg)
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass
class TouchResult:
    """One touch search.

    Attributes
    ----------
    origin, direction : tuple of 3 floats
        Search start (TCP, mm in {W}) and unit direction.
    found_mm : float or None
        Distance to the contact on the real block, mm (``None``: nothing within the search length).
    nominal_mm : float or None
        Distance to the contact on the CAD block, mm.
    """

    origin: tuple[float, float, float]
    direction: tuple[float, float, float]
    max_mm: float
    found_mm: float | None
    nominal_mm: float | None
    injected_mm: float | None = None
    """The injected translation seen along the direction at the real contact,
    ``(t · n) / (d · n)`` with n the touched plate's normal, mm (rotations not included)."""

    @property
    def contact(self) -> tuple[float, float, float] | None:
        if self.found_mm is None:
            return None
        return tuple(float(o + self.found_mm * d) for o, d in zip(self.origin, self.direction))  # type: ignore

    @property
    def deviation_mm(self) -> float | None:
        """Found minus planned contact distance along the direction, mm."""
        if self.found_mm is None or self.nominal_mm is None:
            return None
        return self.found_mm - self.nominal_mm


class BlockWorld:
    """The block as the emulator sees it: CAD meshes, their placement and the real deviation.

    Parameters
    ----------
    meshes : list of (name, vertices (n, 3) mm in {O}, faces (m, 3) int)
    placement : (x_mm, y_mm, z_mm, rz_deg)
        {O} in {W} as planned (the cell's placement).
    deviation : Deviation
        Real pose relative to the CAD pose.
    name : str
    """

    def __init__(self, meshes: list[tuple[str, np.ndarray, np.ndarray]],
                 placement: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0),
                 deviation: Deviation | None = None, name: str = "block") -> None:
        self.name = name
        self.meshes = meshes
        self.placement = tuple(float(v) for v in placement)
        self.deviation = deviation or Deviation()
        tris = [v[f] for _, v, f in meshes if len(f)]
        tri_o = np.concatenate(tris, axis=0) if tris else np.zeros((0, 3, 3))
        origin = np.array(self.placement[:3])
        self._cad = BlockRays(tri_o @ rz_matrix(self.placement[3]).T + origin)
        self.triangle_count = int(len(self._cad.triangles))
        d = self.deviation
        self._real = BlockRays((self._cad.triangles - origin) @ rz_matrix(d.rz_deg).T + origin
                               + np.array([d.x_mm, d.y_mm, d.z_mm]))

    def with_deviation(self, deviation: Deviation) -> "BlockWorld":
        return BlockWorld(self.meshes, self.placement, deviation, self.name)

    def summary(self) -> dict[str, Any]:
        return {"name": self.name, "meshes": len(self.meshes), "triangles": self.triangle_count,
                "placement": list(self.placement), "deviation": self.deviation.as_dict()}

    @staticmethod
    def _first_hit(rays: BlockRays, origin: np.ndarray, direction: np.ndarray,
                   max_mm: float) -> tuple[float, int] | None:
        """(distance mm, triangle index) of the first plate along the ray within ``max_mm``."""
        dist, tri = rays.first_hits(origin[None, :], direction, max_mm)
        return None if tri[0] < 0 else (float(dist[0]), int(tri[0]))

    def touch(self, origin_mm: Any, direction: Any, max_mm: float) -> TouchResult:
        """Search from ``origin_mm`` (TCP in {W}, mm) along ``direction`` for at most ``max_mm``.

        Returns
        -------
        TouchResult
            Distances to the first plate on the real and on the CAD block, and the
            injected deviation seen along the direction.
        """
        o = np.asarray(origin_mm, float).reshape(3)
        d = np.asarray(direction, float).reshape(3)
        n = float(np.linalg.norm(d))
        if n == 0.0:
            raise ValueError("touch direction is the zero vector")
        d = d / n
        found = self._first_hit(self._real, o, d, max_mm)
        # the planned contact may lie a little beyond the search length (the block is nearer
        # or farther than drawn); search the CAD block over twice the length
        nominal = self._first_hit(self._cad, o, d, 2.0 * max_mm)
        injected = None
        if found is not None:
            normal = self._real.normals[found[1]]
            dn = float(normal @ d)
            t = np.array([self.deviation.x_mm, self.deviation.y_mm, self.deviation.z_mm])
            injected = float(t @ normal) / dn if abs(dn) > 1e-12 else None
        return TouchResult(tuple(map(float, o)), tuple(map(float, d)), float(max_mm),
                           None if found is None else found[0], None if nominal is None else nominal[0], injected)


# --------------------------------------------------------------------------------------
# the block on the wire
# --------------------------------------------------------------------------------------


def block_json(block: Any, placement: Any, deviation: Deviation | None = None) -> bytes:
    """The ``block`` part of a block transfer.

    Parameters
    ----------
    block : olp_core.domain.Block
        Its ``geometry.meshes`` ({O}, mm) are sent.
    placement : olp_core.domain.Placement
        {O} in {W} (the cell's placement).
    deviation : Deviation, optional
        The real block's offset to inject (an emulator feature; a real controller ignores it).

    Returns
    -------
    bytes
        Compact UTF-8 JSON, deterministic for equal inputs.
    """
    doc: dict[str, Any] = {
        "name": block.name,
        "placement": {"x_mm": placement.x_mm, "y_mm": placement.y_mm, "z_mm": placement.z_mm,
                      "rz_deg": placement.rz_deg},
        "meshes": [{"name": m.name, "vertices": [list(v) for v in m.vertices], "faces": [list(f) for f in m.faces]}
                   for m in block.geometry.meshes],
    }
    if deviation is not None and not deviation.is_zero:
        doc["deviation"] = deviation.as_dict()
    return json.dumps(doc, separators=(",", ":")).encode("utf-8")


def block_world_from_json(data: bytes) -> BlockWorld:
    """Parse and validate the ``block`` part of a block transfer.

    Raises
    ------
    UserInputError
        When it is not JSON, a mesh is malformed (face index out of range, non-finite
        vertex) or it has more than :data:`MAX_TRIANGLES` triangles.
    """
    try:
        doc = json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, ValueError) as exc:
        raise UserInputError(f"block geometry is not UTF-8 JSON: {exc}", path="block") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("meshes"), list):
        raise UserInputError("block geometry must be an object with a 'meshes' list", path="block")
    meshes = []
    total = 0
    for i, m in enumerate(doc["meshes"]):
        try:
            v = np.asarray(m["vertices"], dtype=float).reshape(-1, 3)
            f = np.asarray(m["faces"], dtype=np.int64).reshape(-1, 3)
        except (KeyError, TypeError, ValueError):
            raise UserInputError(f"mesh {i}: needs 'vertices' (n × 3 mm) and 'faces' (m × 3 indices)",
                                 path="block") from None
        if not np.all(np.isfinite(v)):
            raise UserInputError(f"mesh {i}: vertices must be finite numbers", path="block")
        if len(f) and (f.min() < 0 or f.max() >= len(v)):
            raise UserInputError(f"mesh {i}: a face indexes a vertex that does not exist", path="block")
        total += len(f)
        if total > MAX_TRIANGLES:
            raise UserInputError(f"block has more than {MAX_TRIANGLES} triangles", path="block")
        meshes.append((str(m.get("name", f"mesh{i}")), v, f))
    try:
        pl = doc.get("placement") or {}
        placement = tuple(float(pl.get(k, 0.0)) for k in ("x_mm", "y_mm", "z_mm", "rz_deg"))
        dv = doc.get("deviation") or {}
        deviation = Deviation(**{k: float(dv.get(k, 0.0)) for k in ("x_mm", "y_mm", "z_mm", "rz_deg")})
    except (TypeError, ValueError, AttributeError):
        raise UserInputError("block 'placement'/'deviation' need numbers x_mm, y_mm, z_mm, rz_deg",
                             path="block") from None
    if not all(math.isfinite(p) for p in placement):
        raise UserInputError("block placement must be finite", path="block")
    return BlockWorld(meshes, placement, deviation, name=str(doc.get("name", "block")))
