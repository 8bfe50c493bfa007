"""Seed 2's task frame D and eq. (3): the robot configuration that puts the tool frame on
the surface frame at a target.

D (seed 2 §II): the base frame translated to the target point P and turned about the
axis normal to Z0 and the surface normal n until Z0 coincides with n (the smallest
rotation); the tool must point **into** the surface, so the tool frame is that frame
turned a half turn about its x axis (on a level surface: tool x = base x, tool z down).
This fixes the arm's redundancy for spot and drill tasks.

Eq. (3): γ(Θ) = Σ_j Σ_i |(x_t, y_t)_i^(j) − f(r_i(Θ); C^(j))|², with three non-collinear
tool-frame points r_i (the TCP and points ``arm_mm`` along the tool's x and y axes, nominal
kinematics) and their camera-space targets, the same three points of D in each camera.
With ≥ 2 cameras the minimum is γ = 0 at T_K(Θ) = D; it is started from the inverse
kinematics' branch nearest the previous configuration and returns the camera-space
residual.
"""

from __future__ import annotations

import numpy as np

from olp_csm.rig import rotation_about
from olp_csm.view_model import project


def surface_frame(point_mm, normal) -> np.ndarray:
    """The tool's target pose (4×4, mm) at ``point_mm`` on a surface of outward ``normal``."""
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    z0 = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z0, n)
    s, c = np.linalg.norm(axis), float(np.dot(z0, n))
    r = np.eye(3) if s < 1e-12 else rotation_about(axis / s, float(np.arctan2(s, c)))
    if s < 1e-12 and c < 0:
        r = np.diag([1.0, -1.0, -1.0])
    t = np.eye(4)
    t[:3, :3] = r @ np.diag([1.0, -1.0, -1.0])
    t[:3, 3] = point_mm
    return t


def frame_points(arm_mm: float) -> np.ndarray:
    """The three tool-frame points of eq. (3), mm."""
    return np.array([[0.0, 0.0, 0.0], [arm_mm, 0.0, 0.0], [0.0, arm_mm, 0.0]])


def eq3_configuration(kin, views, target_pose, q_start, arm_mm: float = 50.0) -> tuple[np.ndarray, float]:
    """Eq. (3) from ``q_start`` (controller degrees): the configuration and the rms
    camera-space residual, px. ``kin``: the robot's nominal kinematics; ``views``: C of
    each camera (n_c, 6)."""
    from scipy.optimize import least_squares

    pts = frame_points(arm_mm)
    goal = pts @ target_pose[:3, :3].T + target_pose[:3, 3]
    views = np.asarray(views, float).reshape(-1, 6)
    targets = np.concatenate([project(c, goal) for c in views]).ravel()

    def residuals(q):
        t = kin.tcp_pose(q)
        r = pts @ t[:3, :3].T + t[:3, 3]
        return np.concatenate([project(c, r) for c in views]).ravel() - targets

    res = least_squares(residuals, np.asarray(q_start, float), method="lm", x_scale=1.0, xtol=1e-12, ftol=1e-12)
    return res.x, float(np.sqrt(np.mean(res.fun ** 2)))
