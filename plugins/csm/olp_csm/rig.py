"""The simulated camera rig with a known truth (no cameras are attached to this project).

What is in it (mm and degrees; the rig's true frame is the robot's true base frame):

- 2 or 3 :class:`~olp_csm.pinhole.PinholeCamera` s (640 × 480 px, the DT3155's RS-170
  format; focal length 4,000 px; radial distortion k1, k2; 2.5 m from the panel) looking
  at the panel from three sides;
- a :class:`~olp_csm.surfaces.Panel` (flat, or curved with a 600 mm radius) on a floor,
  and seed 2's 10 × 13 dot sheet on it (20 mm pitch);
- a laser projector with seed 2's 7 × 7 beam matrix on a pan/tilt unit, aimed in turn at
  a 4 × 3 raster of aim points across the panel (so every dot has spots around it);
  the spot ids (aim, row, column) give the correspondence between cameras;
- visual features ("cues") on the FANUC's tool, at fixed offsets in the TCP frame;
- the robot's **true** base differs from the nominal model's by a rigid error
  (``base_error_mm``, ``base_error_deg``): the estimator sees only images and the
  nominal kinematics, as on a real, uncalibrated cell; optionally J2 and J3 also sag
  (``droop_deg``, :meth:`Rig.true_joints`), seed 2's load change;
- pixel noise (Gaussian, ``noise_px`` per axis) on every observation, and on the
  operator's clicks (``click_noise_px``).

Every random draw comes from ``numpy.random.default_rng([seed, purpose, ...])``: the same
seed gives the same rig, samples, spots and clicks whatever is asked first.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from olp_csm.pinhole import PinholeCamera
from olp_csm.surfaces import DotSheet, Panel

SAMPLES, SPOTS, CLICKS, APPROACH, BASE, JITTER = 1, 2, 3, 4, 5, 6
"""Purposes of the rig's random streams."""

CUES_TCP_MM = ((0.0, 0.0, -5.0), (25.0, 0.0, -10.0), (0.0, 25.0, -15.0), (-20.0, -15.0, -20.0))
"""The tool's visual features in the TCP frame, mm (z along the torch tip: negative = up the torch)."""

CAMERA_VIEWS = ((0.0, 55.0, 1.00), (75.0, 45.0, 0.96), (-75.0, 45.0, 1.04))
"""Per camera: azimuth (deg, about z from +x), elevation (deg), and a factor on k1."""


@dataclass(frozen=True)
class RigSpec:
    """What the rig is: every figure has a default; ``seed`` draws noise and base error."""

    seed: int = 2
    surface: str = "plane"  # "plane" or "curved"
    cameras: int = 3
    noise_px: float = 0.3
    click_noise_px: float | None = None  # default: noise_px
    base_error_mm: float = 2.0
    base_error_deg: float = 0.2
    droop_deg: float = 0.0  # link compliance: J2, J3 sag this much at full reach (see Rig.true_joints)
    panel_centre_mm: tuple[float, float, float] = (1000.0, 0.0, -250.0)
    camera_distance_mm: float = 2500.0
    focal_px: float = 4000.0
    k1: float = -0.25
    k2: float = 0.10
    spot_pitch_mm: float = 20.0

    def click_noise(self) -> float:
        return self.noise_px if self.click_noise_px is None else self.click_noise_px


def rotation_about(axis, angle_rad: float) -> np.ndarray:
    """3×3 rotation about unit ``axis`` (Rodrigues)."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle_rad) * k + (1 - np.cos(angle_rad)) * k @ k


@dataclass
class Rig:
    spec: RigSpec
    cameras: list[PinholeCamera]
    panel: Panel
    sheet: DotSheet
    projector_mm: np.ndarray
    aims_mm: np.ndarray
    true_from_nominal: np.ndarray  # 4×4: true base frame from the nominal model's
    cues_tcp_mm: np.ndarray = field(default_factory=lambda: np.array(CUES_TCP_MM))

    # ------------------------------------------------------------------ randomness
    def rng(self, *purpose: int) -> np.random.Generator:
        """The random stream of one purpose (same seed, same draws, in any call order)."""
        return np.random.default_rng([int(self.spec.seed), *map(int, purpose)])

    # ------------------------------------------------------------------ robot truth
    def to_true(self, nominal_mm) -> np.ndarray:
        """Rig (true) positions (k, 3) of points given in the nominal model's base frame."""
        p = np.asarray(nominal_mm, float).reshape(-1, 3)
        return p @ self.true_from_nominal[:3, :3].T + self.true_from_nominal[:3, 3]

    def true_joints(self, q_deg) -> np.ndarray:
        """The joint angles the arm truly takes when commanded ``q_deg`` (FANUC degrees): J2
        and J3 sag under gravity by ``droop_deg`` × a gravity factor (J2: the sine of the upper
        arm's lean from vertical; J3: the cosine of the forearm's angle from horizontal). A
        plausible compliance model, not a measured one; 0 by default."""
        q = np.array(q_deg, float)
        d = self.spec.droop_deg
        if d:
            q[1] += d * np.sin(np.radians(q[1]))
            q[2] -= d * np.cos(np.radians(q[2]))
        return q

    def true_tcp_pose(self, kin, q_deg) -> np.ndarray:
        """Where the TCP truly is (4×4, mm, the rig's true frame) at the commanded ``q_deg``."""
        return self.true_from_nominal @ kin.tcp_pose(self.true_joints(q_deg))

    # ------------------------------------------------------------------ observations
    def observe(self, true_mm, stream: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Noisy image points (cameras, k, 2) px and seen flags (cameras, k) of true points."""
        uv, seen = zip(*(c.project(true_mm) for c in self.cameras))
        uv = np.array(uv)
        seen = np.array(seen) & ~np.array([self.occluded(c, true_mm) for c in self.cameras]).reshape(len(uv), -1)
        return uv + stream.normal(0.0, self.spec.noise_px, uv.shape), seen

    def occluded(self, camera: PinholeCamera, true_mm) -> np.ndarray:
        """Whether the panel hides each point (k, 3) from ``camera`` (a spot on the floor
        behind it)."""
        p = np.asarray(true_mm, float).reshape(-1, 3)
        if len(p) == 0:
            return np.zeros(0, bool)
        o = np.asarray(camera.position_mm)
        hit, on = self.panel.hit(o, p - o)
        return on & (np.linalg.norm(hit - o, axis=1) < np.linalg.norm(p - o, axis=1) - 0.5)

    def dots(self) -> tuple[list[str], np.ndarray, np.ndarray]:
        """Dot labels (1..130), true centres (k, 3) mm and outward normals (k, 3)."""
        s, t = self.sheet.panel_coordinates()
        return [str(i + 1) for i in range(len(s))], self.panel.point(s, t), self.panel.normal(s, t)

    def laser_spots(self) -> tuple[list[str], np.ndarray, np.ndarray]:
        """Spot ids ``A<aim>-<row>-<col>``, true positions (k, 3) mm, and on-panel flags
        (False: the beam missed the panel and lit the floor)."""
        ids, dirs = [], []
        src = self.projector_mm
        for a, aim in enumerate(self.aims_mm):
            fwd = (aim - src) / np.linalg.norm(aim - src)
            side = np.cross(fwd, [0.0, 0.0, 1.0])
            side /= np.linalg.norm(side)
            up = np.cross(side, fwd)
            step = self.spec.spot_pitch_mm / np.linalg.norm(aim - src)  # rad between beams
            for i in range(7):
                for j in range(7):
                    d = rotation_about(up, (j - 3) * step) @ rotation_about(side, (i - 3) * step) @ fwd
                    ids.append(f"A{a + 1}-{i + 1}-{j + 1}")
                    dirs.append(d)
        pts, on = self.panel.hit(src, np.array(dirs))
        return ids, pts, on

    def spot_images(self) -> tuple[list[str], np.ndarray, np.ndarray]:
        """Spot ids, their noisy image points (cameras, k, 2) px and seen flags (cameras, k)."""
        ids, pts, _ = self.laser_spots()
        uv, seen = self.observe(pts, self.rng(SPOTS))
        return ids, uv, seen

    def dot_clicks(self, camera: int = 0) -> tuple[list[str], np.ndarray, np.ndarray]:
        """The operator's clicks on the dot centres in camera ``camera`` (0-based): labels,
        image points (k, 2) px with click noise, and whether each dot is in the image."""
        labels, pts, _ = self.dots()
        uv, seen = self.cameras[camera].project(pts)
        return labels, uv + self.rng(CLICKS).normal(0.0, self.spec.click_noise(), uv.shape), seen

    def operator_polygon(self, camera: int = 0, inset_mm: float = 10.0) -> np.ndarray:
        """The polygon the operator draws around the panel in camera ``camera``: the panel's
        outline ``inset_mm`` inside its edges, projected (k, 2) px."""
        uv, _ = self.cameras[camera].project(self.panel.outline(inset_mm))
        return uv


def build_rig(spec: RigSpec | None = None) -> Rig:
    """The rig of ``spec`` (see the module docstring)."""
    spec = spec or RigSpec()
    if spec.surface not in ("plane", "curved"):
        raise ValueError(f"surface must be 'plane' or 'curved', not {spec.surface!r}")
    if not 2 <= spec.cameras <= 3:
        raise ValueError(f"the rig has 2 or 3 cameras, not {spec.cameras}")
    centre = np.asarray(spec.panel_centre_mm, float)
    panel = Panel(spec.surface, tuple(centre), 170.0, 140.0)
    look = centre + np.array([0.0, 0.0, 60.0])
    jitter = np.random.default_rng([spec.seed, JITTER]).uniform(-2.0, 2.0, (3, 2))
    cams = [PinholeCamera.looking_at(f"camera {i + 1}", look, az + jitter[i, 0], el + jitter[i, 1],
                                     spec.camera_distance_mm, focal_px=spec.focal_px, k1=spec.k1 * kf, k2=spec.k2)
            for i, (az, el, kf) in enumerate(CAMERA_VIEWS[:spec.cameras])]
    aims = np.array([[centre[0] + s, centre[1] + t, centre[2]] for t in (-100.0, 0.0, 100.0)
                     for s in (-150.0, -50.0, 50.0, 150.0)])
    b = np.random.default_rng([spec.seed, BASE])
    axis_t, axis_r = b.normal(size=3), b.normal(size=3)
    e = np.eye(4)
    e[:3, :3] = rotation_about(axis_r, np.radians(spec.base_error_deg))
    e[:3, 3] = spec.base_error_mm * axis_t / np.linalg.norm(axis_t)
    projector = centre + np.array([-150.0, 250.0, 900.0])
    return Rig(spec, cams, panel, DotSheet(), projector, aims, e)
