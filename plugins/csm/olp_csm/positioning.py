"""Camera-space manipulation of seed 2 §II end to end: designated image points → robot
configurations, each scored against the rig's truth.

1. Global view parameters per camera (eq. 1) from the pre-planned samples.
2. Every laser spot seen by ≥ 2 cameras located (eq. 2); a spot seen by one camera is
   left out with that reason; the located spots whose image in the polygon's camera lies
   outside the operator's polygon are dropped (reported as a count).
3. Per target (a click on one camera's image): outside the polygon → left out. Else the
   click's ray meets the surface fitted to the spots near it (a first estimate P0); the
   robot approaches P0 (8 sample poses), the view parameters are refitted with weights
   toward P0 (the weighted update), the spots near the target are located again with
   them and the surface and the ray give P and its normal (two passes, each centred on the
   last P); D and eq. (3) give Θ.
   Too few spots near the ray, or no reachable configuration → left out, with the reason.
4. Truth: where the tool truly goes at Θ (the true base, not the nominal one) against the
   dot's true centre (mm), the tool axis against the true normal (deg), and the tip's true
   image against the click (px, camera space as in seed 2).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from olp_csm.joints import eq3_configuration, surface_frame
from olp_csm.locate import distance_to_line, fit_local_surface, image_ray, intersect_ray, locate_spot
from olp_csm.polygon import inside_polygon
from olp_csm.rig import APPROACH, SAMPLES
from olp_csm.sampling import (Samples, approach_poses, configurations, preplanned_poses, sample_weights,
                              take_samples)
from olp_csm.view_model import CoplanarSamplesError, fit_view_parameters, project


MIN_GLOBAL_SAMPLES = 12
"""Fewest pre-planned tool samples each camera must see for the global view parameters."""

MIN_LOCAL_SUPPORT = 4.0
"""Least summed weight of the samples a camera sees near a target for its weighted update."""


@dataclass(frozen=True)
class CsmSettings:
    """How the estimator works (mm): the operator's sampling volume (x, y, z, half sizes),
    the weighting radius and floor of the weighted update, the radius around the click's
    ray within which spots characterise the surface, the fewest spots, the surface model."""

    sample_box_mm: tuple[float, float, float, float, float, float] = (1000.0, 0.0, -130.0, 180.0, 150.0, 90.0)
    weight_radius_mm: float = 25.0
    weight_floor: float = 1e-5
    surface_radius_mm: float = 45.0
    min_spots: int = 6
    surface_model: str = "quadric"
    frame_arm_mm: float = 50.0
    passes: int = 2


@dataclass
class Target:
    label: str
    camera: int  # 0-based
    click_px: tuple[float, float]
    status: str = "ok"  # ok, left_out
    reason: str = ""
    joints_deg: list[float] | None = None
    point_mm: list[float] | None = None  # estimated, nominal base frame
    spots: int = 0
    eq3_residual_px: float | None = None
    error_mm: float | None = None
    error_xyz_mm: list[float] | None = None
    axis_error_deg: float | None = None
    camera_error_px: float | None = None
    nominal_error_mm: float | None = None  # the tool sent by the nominal model to the true dot


@dataclass
class CsmResult:
    targets: list[Target]
    global_views: np.ndarray
    global_rms_px: list[float]
    samples: int
    spots_total: int
    spots_one_camera: list[str] = field(default_factory=list)
    spots_unseen: int = 0
    spots_outside_polygon: int = 0
    spots_kept: int = 0


def fit_all(samples: Samples, weights=None, starts=None) -> tuple[np.ndarray, list[float]]:
    """View parameters (n_c, 6) and rms px of every camera from the samples it sees."""
    views, rms = [], []
    for j in range(samples.image_px.shape[0]):
        m = samples.seen[j]
        w = None if weights is None else weights[m]
        c, r = fit_view_parameters(samples.nominal_mm[m], samples.image_px[j, m], w,
                                   None if starts is None else starts[j])
        views.append(c)
        rms.append(r)
    return np.array(views), rms


def locate_spots(views, image_px, seen, subset) -> dict[int, np.ndarray]:
    """Eq. (2) for the spots ``subset`` (indices) seen by ≥ 2 cameras."""
    out = {}
    for i in subset:
        cams = np.flatnonzero(seen[:, i])
        if len(cams) >= 2:
            try:
                out[i], _ = locate_spot(views[cams], image_px[cams, i])
            except ValueError:  # the cameras that see it look along one direction: no position
                continue
    return out


def surface_at(view, click, spots_mm, toward, st: CsmSettings):
    """(P, n, spots used) where the click's ray meets the surface of the spots near it;
    or a reason string."""
    x0, d = image_ray(view, click)
    ids = list(spots_mm)
    if not ids:
        return "no located laser spots"
    pts = np.array([spots_mm[i] for i in ids])
    near = distance_to_line(pts, x0, d) <= st.surface_radius_mm
    if near.sum() < st.min_spots:
        return (f"{int(near.sum())} located laser spot(s) within {st.surface_radius_mm:g} mm of its ray, "
                f"{st.min_spots} needed to characterise the surface")
    kind = st.surface_model if near.sum() >= 10 else "plane"
    spread = np.linalg.svd(pts[near] - pts[near].mean(axis=0), compute_uv=False)[1] / np.sqrt(near.sum())
    if spread < 0.2 * st.surface_radius_mm:
        return f"the laser spots near it lie nearly on a line ({spread:.1f} mm across): no surface normal"
    surf = fit_local_surface(pts[near], toward, kind)
    try:
        p, n = intersect_ray(surf, x0, d)
    except ValueError as exc:
        return str(exc)
    return p, n, [ids[k] for k in np.flatnonzero(near)]


def position_targets(rig, solver, labels, cameras, clicks_px, polygon_px, polygon_camera: int,
                     settings: CsmSettings | None = None, progress=None) -> CsmResult:
    """Configurations for the designated image points (see the module docstring).

    ``labels`` (dot numbers for scoring against the sheet; others are not scored),
    ``cameras`` (0-based camera of each click), ``clicks_px`` (k, 2), the operator's
    ``polygon_px`` on camera ``polygon_camera``. ``solver``: a RobotSolver of the nominal
    model at the base frame."""
    from olp_core.errors import UnreachableError

    st = settings or CsmSettings()
    home = solver.home()
    base = take_samples(rig, solver, configurations(solver, preplanned_poses(st.sample_box_mm), home),
                        rig.rng(SAMPLES))
    for j in range(base.seen.shape[0]):
        if base.seen[j].sum() < MIN_GLOBAL_SAMPLES:
            from olp_core.errors import UserInputError

            raise UserInputError(f"camera {j + 1} sees {int(base.seen[j].sum())} of the {len(base)} pre-planned tool "
                                 f"samples, {MIN_GLOBAL_SAMPLES} needed: the sampling volume "
                                 f"{st.sample_box_mm} mm must lie in every camera's view")
    try:
        views, rms = fit_all(base)
    except CoplanarSamplesError as exc:
        from olp_core.errors import UserInputError

        raise UserInputError(f"the pre-planned samples (sample_box_mm {st.sample_box_mm}): {exc}") from None
    spot_ids, spot_uv, spot_seen = rig.spot_images()
    n_seen = spot_seen.sum(axis=0)
    one = [spot_ids[i] for i in np.flatnonzero(n_seen == 1)]
    located = locate_spots(views, spot_uv, spot_seen, range(len(spot_ids)))
    keep = {i: p for i, p in located.items()
            if inside_polygon(project(views[polygon_camera], p), polygon_px)[0]}
    result = CsmResult([], views, rms, len(base), len(spot_ids), one, int((n_seen == 0).sum()),
                       len(located) - len(keep), len(keep))
    dot_labels, dot_true, dot_normal = rig.dots()
    truth = {lab: (p, n) for lab, p, n in zip(dot_labels, dot_true, dot_normal)}
    inside = inside_polygon(clicks_px, polygon_px) if len(clicks_px) else np.zeros(0, bool)
    q_prev = home
    for k, (label, cam, click) in enumerate(zip(labels, cameras, np.asarray(clicks_px, float))):
        if progress is not None:
            progress(k, len(labels))
        tg = Target(str(label), int(cam), (float(click[0]), float(click[1])))
        result.targets.append(tg)
        if cam == polygon_camera and not inside[k]:
            tg.status, tg.reason = "left_out", "outside the operator's polygon"
            continue
        # only spots the clicked camera sees: one hidden behind the surface lies on the same ray
        visible = {i: p for i, p in keep.items() if spot_seen[cam, i]}
        if cam != polygon_camera:  # where on the surface the click is, tested against the polygon
            pre = surface_at(views[cam], click, {i: p for i, p in located.items() if spot_seen[cam, i]},
                             -_view_dir(views[cam]), st)
            if not isinstance(pre, str) and not inside_polygon(project(views[polygon_camera], pre[0]),
                                                               polygon_px)[0]:
                tg.status, tg.reason = "left_out", "outside the operator's polygon"
                continue
        first = surface_at(views[cam], click, visible, -_view_dir(views[cam]), st)
        if isinstance(first, str):
            tg.status, tg.reason = "left_out", first
            continue
        p0, n0, _ = first
        second, pool_views = None, views
        for n_pass in range(st.passes):
            d0 = surface_frame(p0, n0)
            near = take_samples(rig, solver, configurations(solver, approach_poses(p0, d0[:3, :3]), q_prev),
                                rig.rng(APPROACH, k, n_pass))
            if len(near) == 0:
                second = _reach_reason(solver, d0, q_prev)
                break
            pool = base + near
            w = sample_weights(pool, p0, st.weight_radius_mm, st.weight_floor)
            local, _ = fit_all(pool, w, pool_views)
            support = np.array([w[pool.seen[j]].sum() for j in range(len(local))])
            usable = support >= MIN_LOCAL_SUPPORT
            if not usable[cam] or usable.sum() < 2:
                blind = ", ".join(str(j + 1) for j in np.flatnonzero(~usable))
                second = (f"camera(s) {blind} see too few tool samples near it (weighted update needs "
                          f"{MIN_LOCAL_SUPPORT:g} full-weight samples per camera, two cameras at least)")
                break
            near_ids = [i for i, p in visible.items() if np.linalg.norm(p - p0) <= 2.5 * st.surface_radius_mm]
            relocated = locate_spots(local, spot_uv, spot_seen & usable[:, None], near_ids)
            second = surface_at(local[cam], click, relocated, -_view_dir(local[cam]), st)
            if isinstance(second, str):
                break
            p0, n0, _ = second
            pool_views = local  # the next pass continues from this update
        if isinstance(second, str):
            tg.status, tg.reason = "left_out", second
            continue
        p, n, used = second
        if cam != polygon_camera and not inside_polygon(project(local[polygon_camera], p), polygon_px)[0]:
            tg.status, tg.reason = "left_out", "outside the operator's polygon"
            continue
        d = surface_frame(p, n)
        try:
            q_ik = solver.solve(d, q_prev).best
        except UnreachableError as exc:
            tg.status, tg.reason = "left_out", f"out of the arm's reach: {exc}"
            continue
        q, resid = eq3_configuration(solver.kin, local, d, q_ik, st.frame_arm_mm)
        bad = solver.kin.limit_violations(q)
        if bad:
            tg.status, tg.reason = "left_out", "out of the arm's reach: " + "; ".join(bad)
            continue
        q_prev = q
        tg.joints_deg = [float(v) for v in q]
        tg.point_mm = [float(v) for v in p]
        tg.spots = len(used)
        tg.eq3_residual_px = resid
        if tg.label in truth:
            score(rig, solver, tg, *truth[tg.label])
    return result


def _view_dir(view) -> np.ndarray:
    from olp_csm.view_model import view_direction

    return view_direction(view)


def _reach_reason(solver, pose, q_near) -> str:
    from olp_core.errors import UnreachableError

    try:
        solver.solve(pose, q_near)
    except UnreachableError as exc:
        return f"out of the arm's reach: {exc}"
    return "out of the arm's reach: none of the approach poses near it can be reached"


def score(rig, solver, tg: Target, dot_mm, dot_normal) -> None:
    """Fill the target's errors against the rig's truth."""
    t = rig.true_tcp_pose(solver.kin, tg.joints_deg)
    tip, axis = t[:3, 3], t[:3, 2]
    e = tip - dot_mm
    tg.error_mm = float(np.linalg.norm(e))
    tg.error_xyz_mm = [float(v) for v in e]
    tg.axis_error_deg = float(np.degrees(np.arccos(np.clip(-axis @ dot_normal, -1.0, 1.0))))
    uv_tip, _ = rig.cameras[tg.camera].project(tip)
    uv_dot, _ = rig.cameras[tg.camera].project(dot_mm)
    tg.camera_error_px = float(np.linalg.norm(uv_tip[0] - uv_dot[0]))
    tg.nominal_error_mm = nominal_model_error_mm(rig, solver, dot_mm, dot_normal, tg.joints_deg)


def nominal_model_error_mm(rig, solver, dot_mm, dot_normal, q_near) -> float | None:
    """How far the tool truly lands when the nominal model alone is sent to the dot's true
    pose (an off-line program without vision); None when that pose is out of reach."""
    from olp_core.errors import UnreachableError

    try:
        q = solver.solve(surface_frame(dot_mm, dot_normal), q_near).best
    except UnreachableError:
        return None
    return float(np.linalg.norm(rig.true_tcp_pose(solver.kin, q)[:3, 3] - dot_mm))
