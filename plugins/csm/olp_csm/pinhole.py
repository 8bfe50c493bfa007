"""The rig's true cameras: pinhole projection with radial lens distortion (k1, k2).

The CSM estimator never sees these parameters; they only make the simulated images, so
the orthographic model of eq. (1) meets a real perspective and distortion error, as it
does on seed 2's rig. Positions mm (the rig's true frame), image coordinates px (x right,
y down, origin at the top-left pixel corner).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PinholeCamera:
    """A pinhole camera looking from ``position_mm`` along its optical axis.

    ``rotation``: rows = the camera's x (right), y (down), z (forward) axes in the rig
    frame. ``focal_px``: focal length, px; ``principal_px``: principal point, px;
    ``k1``, ``k2``: radial distortion of the normalised image point
    (x_d = x (1 + k1 r² + k2 r⁴)); ``size_px``: image width, height.
    """

    name: str
    position_mm: tuple[float, float, float]
    rotation: tuple[tuple[float, float, float], ...]
    focal_px: float
    principal_px: tuple[float, float]
    k1: float
    k2: float
    size_px: tuple[int, int] = (640, 480)

    @classmethod
    def looking_at(cls, name: str, target_mm, azimuth_deg: float, elevation_deg: float, distance_mm: float, *,
                   focal_px: float, k1: float, k2: float, size_px=(640, 480)) -> "PinholeCamera":
        """A camera ``distance_mm`` from ``target_mm`` at the given azimuth (about z from +x)
        and elevation, its optical axis through the target, image x horizontal."""
        t = np.asarray(target_mm, float)
        az, el = np.radians(azimuth_deg), np.radians(elevation_deg)
        pos = t + distance_mm * np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        fwd = (t - pos) / np.linalg.norm(t - pos)
        right = np.cross(fwd, [0.0, 0.0, 1.0])
        right /= np.linalg.norm(right)
        down = np.cross(fwd, right)
        rot = tuple(tuple(float(v) for v in r) for r in (right, down, fwd))
        return cls(name, tuple(float(v) for v in pos), rot, float(focal_px),
                   (size_px[0] / 2.0, size_px[1] / 2.0), float(k1), float(k2), tuple(size_px))

    def project(self, points_mm) -> tuple[np.ndarray, np.ndarray]:
        """Image points (k, 2) px of rig points (k, 3) mm, and whether each is seen
        (in front of the camera and inside the image)."""
        p = np.asarray(points_mm, float).reshape(-1, 3)
        xc = (p - np.asarray(self.position_mm)) @ np.asarray(self.rotation).T
        z = xc[:, 2]
        safe = np.where(z > 1e-9, z, 1.0)
        x, y = xc[:, 0] / safe, xc[:, 1] / safe
        r2 = x * x + y * y
        d = 1.0 + self.k1 * r2 + self.k2 * r2 * r2
        uv = np.column_stack([self.focal_px * x * d + self.principal_px[0],
                              self.focal_px * y * d + self.principal_px[1]])
        w, h = self.size_px
        seen = (z > 1e-9) & (uv[:, 0] >= 0) & (uv[:, 0] < w) & (uv[:, 1] >= 0) & (uv[:, 1] < h)
        return uv, seen
