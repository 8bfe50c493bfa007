"""The emulated gantry's vision sensor: the marker readings it would report (seed 1 §5.1).

The sensor sits ``offset_mm`` (300 mm, eq. 11) ahead of the gantry's base frame {B} along
{B}'s x and sees a square field of ``±field_mm`` around its centre. To read a marker the
gantry brings the sensor over the marker's NOMINAL position (the block as the work order
places it); the sensor reports where the TRUE marker (the block as the workers really put
it) lies in its field, ``(x_vision, y_vision)`` in mm, with Gaussian noise of ``sigma_mm``
on each axis. A true marker outside the field is an error (the gantry would have to
search), never a silent reading.

Written out here with its own arithmetic (not the core's calibration), so an emulator →
file → :func:`olp_core.floor.markers.calibrate_block` round trip tests both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from olp_core.domain.cell import Placement
from olp_core.errors import UserInputError
from olp_core.floor.markers import MARKER_LABELS, VISION_OFFSET_MM, MarkerReading

FIELD_HALF_WIDTH_MM = 150.0
"""Half the side of the sensor's square field of view, mm (±150 mm)."""


class MarkerNotInViewError(UserInputError):
    """A true marker lies outside the sensor's field seen from over its nominal position."""


class MarkerOutOfReachError(UserInputError):
    """The gantry cannot bring the sensor over a marker's nominal position."""


def gantry_reach_problem(gantry, x_mm: float, y_mm: float, rz_deg: float) -> str | None:
    """Why the gantry (:class:`olp_core.domain.cell.Gantry`) cannot stand at ``(x_mm, y_mm)``
    turned ``rz_deg``, or ``None``."""
    for what, v, (lo, hi), unit in (("x", x_mm, gantry.span_x_mm, "mm"), ("y", y_mm, gantry.span_y_mm, "mm"),
                                    ("rotation", rz_deg, gantry.rotation_deg, "deg")):
        if not lo <= v <= hi:
            return f"its {what} would be {v:.1f} {unit}, outside the gantry's range [{lo:g}, {hi:g}] {unit}"
    return None


@dataclass(frozen=True)
class VisionSensor:
    """The sensor: ``offset_mm`` ahead of {B} along its x, a ``±field_mm`` square field,
    noise ``sigma_mm`` (one standard deviation per axis), all mm."""

    offset_mm: float = VISION_OFFSET_MM
    field_mm: float = FIELD_HALF_WIDTH_MM
    sigma_mm: float = 0.0

    def __post_init__(self) -> None:
        for name in ("offset_mm", "field_mm", "sigma_mm"):
            v = getattr(self, name)
            if not math.isfinite(v) or v < 0.0 or (name == "field_mm" and v == 0.0):
                raise UserInputError(f"vision sensor {name} = {v!r}: expected a finite number "
                                     f"{'> 0' if name == 'field_mm' else '>= 0'} (mm)")


def _rot(deg: float) -> np.ndarray:
    t = math.radians(deg)
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s], [s, c]])


def world_xy(placement: Placement, points_o_mm) -> np.ndarray:
    """Points of {O} (shape (n, 2), mm) in {W} for a block at ``placement``, mm."""
    p = np.asarray(points_o_mm, dtype=float).reshape(-1, 2)
    return p @ _rot(placement.rz_deg).T + [placement.x_mm, placement.y_mm]


def offset_placement(nominal: Placement, centre_o_mm, dx_mm: float, dy_mm: float, drz_deg: float) -> Placement:
    """The block's true placement: the nominal one turned by ``drz_deg`` about the point
    ``centre_o_mm`` of {O} (the block's centre: a block misplaced by hand turns about its
    middle, see :func:`olp_core.floor.markers.outline_centroid_mm`) and shifted by
    ``(dx_mm, dy_mm)`` in {W}. ``z_mm`` stays nominal."""
    c = world_xy(nominal, centre_o_mm)[0]
    t = np.array([nominal.x_mm, nominal.y_mm])
    t_true = c + _rot(drz_deg) @ (t - c) + [dx_mm, dy_mm]
    rz = nominal.rz_deg + drz_deg
    rz = (rz + 180.0) % 360.0 - 180.0 if not -180.0 < rz <= 180.0 else rz
    return Placement(x_mm=float(t_true[0]), y_mm=float(t_true[1]), z_mm=nominal.z_mm, rz_deg=float(rz) + 0.0)


def sense_markers(design_o_mm, nominal: Placement, true: Placement, *, sensor: VisionSensor | None = None,
                  rng: np.random.Generator | None = None, gantry_rz_deg=0.0,
                  labels: tuple[str, ...] = MARKER_LABELS, block: str = "block",
                  gantry=None) -> list[MarkerReading]:
    """The readings the sensor reports for each marker of a block.

    Parameters
    ----------
    design_o_mm : array_like, shape (n, 2)
        The design markers in {O}, mm, in the order of ``labels``.
    nominal, true : Placement
        Where the work order puts the block, and where it really lies ({O} in {W}).
    sensor : VisionSensor
        Offset, field and noise (default: 300 mm, ±150 mm, no noise).
    rng : numpy.random.Generator
        Draws the noise, two numbers per marker in label order; needed when ``sigma_mm > 0``.
    gantry_rz_deg : float or sequence of float
        The gantry's rotation when it reads each marker, degrees (one for all, or one each).
    gantry : olp_core.domain.cell.Gantry, optional
        The cell's gantry: each pose must lie within its x and y spans and rotation range.

    Raises
    ------
    MarkerNotInViewError
        A true marker outside the field, naming the marker, where it is and the field.
    MarkerOutOfReachError
        The gantry cannot stand where the sensor would be over a marker.
    """
    sensor = sensor or VisionSensor()
    design = np.asarray(design_o_mm, dtype=float).reshape(-1, 2)
    if len(design) != len(labels):
        raise UserInputError(f"{len(design)} design markers for {len(labels)} labels ({', '.join(labels)})")
    rzs = [float(gantry_rz_deg)] * len(labels) if np.ndim(gantry_rz_deg) == 0 else [float(r) for r in gantry_rz_deg]
    if len(rzs) != len(labels):
        raise UserInputError(f"{len(rzs)} gantry rotations for {len(labels)} markers")
    if sensor.sigma_mm > 0.0 and rng is None:
        raise ValueError("sense_markers: noise needs a seeded numpy Generator (rng)")
    nominal_w, true_w = world_xy(nominal, design), world_xy(true, design)
    out = []
    for label, m_nom, m_true, rz in zip(labels, nominal_w, true_w, rzs):
        R = _rot(rz)
        pose = m_nom - R @ [sensor.offset_mm, 0.0]         # the sensor right over the nominal marker
        why = gantry_reach_problem(gantry, pose[0], pose[1], rz) if gantry is not None else None
        if why:
            raise MarkerOutOfReachError(f"{block}: marker {label} at ({m_nom[0]:.1f}, {m_nom[1]:.1f}) mm: the gantry "
                                        f"cannot put the sensor over it: {why}")
        seen = R.T @ (m_true - m_nom)                        # the true marker in the sensor's field
        if not (abs(seen[0]) <= sensor.field_mm and abs(seen[1]) <= sensor.field_mm):
            raise MarkerNotInViewError(
                f"{block}: marker {label} not in view: from over its nominal position ({m_nom[0]:.1f}, "
                f"{m_nom[1]:.1f}) mm the sensor would see it at ({seen[0]:.1f}, {seen[1]:.1f}) mm, outside its "
                f"±{sensor.field_mm:g} mm field (the block is that far off the work order)")
        noise = rng.normal(0.0, sensor.sigma_mm, 2) if sensor.sigma_mm > 0.0 else np.zeros(2)
        v = seen + noise
        out.append(MarkerReading(marker=label, x_vision_mm=float(v[0]) + 0.0, y_vision_mm=float(v[1]) + 0.0,
                                 gantry_x_mm=float(pose[0]) + 0.0, gantry_y_mm=float(pose[1]) + 0.0,
                                 gantry_rz_deg=rz + 0.0))
    return out
