"""Tool-feature samples: the robot moved through poses, the cues' nominal positions from
the forward kinematics beside their images in every camera.

- :func:`preplanned_poses`: the operator's pre-planned poses over a 3-D volume (a
  4 × 4 × 3 grid, tool pointing down, tilted ±8° in turn): the samples of the first,
  global estimate of the view parameters;
- :func:`approach_poses`: 8 poses the robot takes on its way to one target, 3–20 mm
  above it and up to 25 mm beside it: the samples that the weighted update adds near the
  target (seed 2: the view parameters are "continuously updated").

Poses are 4×4 TCP poses in the nominal base frame, mm. Unreachable poses are skipped.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

TOOL_DOWN = np.diag([1.0, -1.0, -1.0])
"""The tool frame pointing straight down (a half turn about the base x axis)."""


@dataclass
class Samples:
    """``nominal_mm`` (k, 3): cue positions by the nominal kinematics; ``image_px``
    (cameras, k, 2); ``seen`` (cameras, k)."""

    nominal_mm: np.ndarray
    image_px: np.ndarray
    seen: np.ndarray

    def __add__(self, other: "Samples") -> "Samples":
        return Samples(np.vstack([self.nominal_mm, other.nominal_mm]),
                       np.concatenate([self.image_px, other.image_px], axis=1),
                       np.concatenate([self.seen, other.seen], axis=1))

    def __len__(self) -> int:
        return len(self.nominal_mm)


def _tilt(rx_deg: float, ry_deg: float) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return Rotation.from_euler("xy", [rx_deg, ry_deg], degrees=True).as_matrix()


def pose(rotation, position_mm) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3], t[:3, 3] = rotation, position_mm
    return t


def preplanned_poses(box_mm) -> list[np.ndarray]:
    """The 48 poses of the sampling volume ``box_mm`` = (x, y, z, half_x, half_y, half_z) mm."""
    cx, cy, cz, hx, hy, hz = box_mm
    out = []
    k = 0
    for z in np.linspace(cz - hz, cz + hz, 3):
        for y in np.linspace(cy - hy, cy + hy, 4):
            for x in np.linspace(cx - hx, cx + hx, 4):
                tilt = ((8.0, 0.0), (0.0, 8.0), (-8.0, 0.0), (0.0, -8.0))[k % 4]
                out.append(pose(_tilt(*tilt) @ TOOL_DOWN, (x, y, z)))
                k += 1
    return out


def approach_poses(target_mm, frame_rotation) -> list[np.ndarray]:
    """8 poses near a target: heights 3–20 mm along the surface normal (minus the
    frame's z), up to 25 mm beside it, the tool in the target's orientation tilted up to ±6°."""
    r = np.asarray(frame_rotation, float)
    normal = -r[:, 2]
    ex, ey = r[:, 0], r[:, 1]
    offsets = ((3, 25, 0), (3, -25, 0), (8, 0, 25), (8, 0, -25), (20, 25, 25), (20, -25, -25),
               (5, 0, 0), (12, 15, -15))
    tilts = ((6, 0), (-6, 0), (0, 6), (0, -6), (6, 6), (-6, -6), (0, 0), (3, -3))
    return [pose(r @ _tilt(*tl), np.asarray(target_mm) + h * normal + a * ex + b * ey)
            for (h, a, b), tl in zip(offsets, tilts)]


def configurations(solver, poses, q_start) -> list[np.ndarray]:
    """IK of each pose (nearest the previous), skipping unreachable ones."""
    from olp_core.errors import UnreachableError

    out, q = [], np.asarray(q_start, float)
    for t in poses:
        try:
            q = solver.solve(t, q).best
        except UnreachableError:
            continue
        out.append(q)
    return out


def take_samples(rig, solver, qs, stream) -> Samples:
    """Move the robot to configurations ``qs`` and image its cues: nominal positions by
    the forward kinematics, images by the rig's cameras (of where the cues truly are)."""
    cues = rig.cues_tcp_mm
    nominal, true = [], []
    for q in qs:
        t = solver.kin.tcp_pose(q)
        nominal.append(cues @ t[:3, :3].T + t[:3, 3])
        tt = rig.true_tcp_pose(solver.kin, q)
        true.append(cues @ tt[:3, :3].T + tt[:3, 3])
    nom = np.vstack(nominal) if nominal else np.zeros((0, 3))
    uv, seen = rig.observe(np.vstack(true) if true else nom, stream)
    return Samples(nom, uv, seen)


def sample_weights(samples: Samples, target_mm, radius_mm: float, floor: float) -> np.ndarray:
    """W_k = floor + exp(−d²/(2 r²)), d = the sample's distance from the target, mm."""
    d2 = np.sum((samples.nominal_mm - np.asarray(target_mm)) ** 2, axis=1)
    return floor + np.exp(-d2 / (2 * radius_mm ** 2))
