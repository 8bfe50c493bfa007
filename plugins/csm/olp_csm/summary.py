"""The figures of a CSM run (JSON for ``summary.json`` and ``read/csm.json``), the
per-target CSV, and the report's sections built from the JSON alone."""

from __future__ import annotations

import numpy as np

LIST_AT_MOST = 12
"""Ids named on one report line before it says "and N more"."""


def _stats(values) -> dict:
    v = np.asarray([x for x in values if x is not None], float)
    if len(v) == 0:
        return {"n": 0, "mean": None, "std": None, "max": None}
    return {"n": int(len(v)), "mean": round(float(v.mean()), 4), "std": round(float(v.std()), 4),
            "max": round(float(v.max()), 4)}


def joint_travel(q_deg) -> dict:
    """Σ|Δθ| (l1, seed 2 eq. 5 literally) and Σ‖ΔΘ‖ (l2) of consecutive configurations, deg."""
    q = np.asarray(q_deg, float)
    if len(q) < 2:
        return {"l1_deg": 0.0, "l2_deg": 0.0}
    d = np.diff(q, axis=0)
    return {"l1_deg": round(float(np.abs(d).sum()), 3), "l2_deg": round(float(np.linalg.norm(d, axis=1).sum()), 3)}


def csm_summary(res, spec) -> dict:
    ok = [t for t in res.targets if t.status == "ok"]
    return {
        "rig": {"seed": spec.seed, "surface": spec.surface, "cameras": spec.cameras, "noise_px": spec.noise_px,
                "base_error_mm": spec.base_error_mm, "base_error_deg": spec.base_error_deg, "droop_deg": spec.droop_deg,
                "camera_distance_mm": spec.camera_distance_mm, "focal_px": spec.focal_px},
        "targets_designated": len(res.targets), "targets_positioned": len(ok),
        "left_out": [{"label": t.label, "reason": t.reason} for t in res.targets if t.status != "ok"],
        "error_mm": _stats(t.error_mm for t in ok),
        "axis_error_deg": _stats(t.axis_error_deg for t in ok),
        "camera_error_px": _stats(t.camera_error_px for t in ok),
        "eq3_residual_px": _stats(t.eq3_residual_px for t in ok),
        "nominal_model_error_mm": _stats(t.nominal_error_mm for t in ok),
        "global_view_rms_px": [round(float(r), 3) for r in res.global_rms_px],
        "tool_samples": res.samples,
        "spots": {"total": res.spots_total, "unseen": res.spots_unseen, "one_camera": res.spots_one_camera,
                  "outside_polygon": res.spots_outside_polygon, "kept": res.spots_kept},
        "user_order": {"labels": [t.label for t in ok], **joint_travel([t.joints_deg for t in ok])},
        "targets": [{"label": t.label, "status": t.status, "reason": t.reason,
                     "error_mm": _r(t.error_mm), "axis_error_deg": _r(t.axis_error_deg),
                     "camera_error_px": _r(t.camera_error_px), "spots": t.spots} for t in res.targets],
    }


def _r(x: float | None) -> float | None:
    return None if x is None else round(float(x), 4)


def targets_csv(res) -> str:
    rows = ["label,status,reason,error_mm,dx_mm,dy_mm,dz_mm,axis_error_deg,camera_error_px,spots,j1,j2,j3,j4,j5,j6"]
    for t in res.targets:
        if t.status == "ok":
            e = t.error_xyz_mm or [float("nan")] * 3
            err = "" if t.error_mm is None else f"{t.error_mm:.4f}"
            rows.append(",".join([t.label, t.status, "", err, *(f"{v:.4f}" for v in e),
                                  "" if t.axis_error_deg is None else f"{t.axis_error_deg:.4f}",
                                  "" if t.camera_error_px is None else f"{t.camera_error_px:.4f}", str(t.spots),
                                  *(f"{v:.6f}" for v in t.joints_deg)]))
        else:
            rows.append(",".join([t.label, t.status, '"' + t.reason.replace('"', "'") + '"'] + [""] * 13))
    return "\n".join(rows) + "\n"


def _fmt(s: dict, nd: int = 3) -> str:
    if not s.get("n"):
        return "—"
    return f"{s['mean']:.{nd}f} / {s['std']:.{nd}f} / {s['max']:.{nd}f}"


def report_sections(data: dict) -> list:
    """The reader's report sections from its JSON summary."""
    from olp_core.sections import ReportSection, ReportTable

    rig = data["rig"]
    sp = data["spots"]
    rows = [
        ["rig", f"seed {rig['seed']}, {rig['surface']}, {rig['cameras']} cameras, {rig['noise_px']:g} px noise, "
                f"base error {rig['base_error_mm']:g} mm / {rig['base_error_deg']:g} deg"
                + (f", J2/J3 droop {rig['droop_deg']:g} deg" if rig.get("droop_deg") else "")],
        ["targets positioned", f"{data['targets_positioned']} of {data['targets_designated']}"],
        ["positioning error mean / std / max (mm)", _fmt(data["error_mm"])],
        ["tool axis vs true normal mean / std / max (deg)", _fmt(data["axis_error_deg"])],
        ["camera-space error of the tip mean / std / max (px)", _fmt(data["camera_error_px"])],
        ["nominal model alone, error mean (mm)", "—" if not data["nominal_model_error_mm"]["n"]
         else f"{data['nominal_model_error_mm']['mean']:.3f}"],
        ["view parameters, global fit rms (px)", ", ".join(f"{r:.2f}" for r in data["global_view_rms_px"])],
        ["laser spots: total / located and kept / outside polygon / one camera / unseen",
         f"{sp['total']} / {sp['kept']} / {sp['outside_polygon']} / {len(sp['one_camera'])} / {sp['unseen']}"],
        ["user order (designation), joint travel l1 / l2 (deg)",
         f"{data['user_order']['l1_deg']:.3f} / {data['user_order']['l2_deg']:.3f}"],
    ]
    scored = sorted((t for t in data.get("targets", []) if t["error_mm"] is not None),
                    key=lambda t: (-t["error_mm"], t["label"]))
    if scored:
        rows.append(["largest errors (mm)", ", ".join(f"{t['label']}: {t['error_mm']:.3f}" for t in scored[:5])])
    out = [ReportSection(key="csm_positioning", title="Camera-space manipulation (seed 2 §II) against the rig's truth",
                         table=ReportTable(columns=["", "value"], rows=rows, left=["value"],
                                           caption="the GA's order and its joint travel: the point-cycle check"),
                         data=data)]
    lines = [f"target {x['label']}: left out: {x['reason']}" for x in data["left_out"]]
    if sp["one_camera"]:
        ids = sp["one_camera"]
        more = f" and {len(ids) - LIST_AT_MOST} more" if len(ids) > LIST_AT_MOST else ""
        lines.append(f"{len(ids)} laser spot(s) seen by one camera only, not located (eq. 2 needs two): "
                     f"{', '.join(ids[:LIST_AT_MOST])}{more}")
    if lines:
        out.append(ReportSection(key="csm_left_out", title="CSM: left out", lines=lines, style="warning",
                                 data={"targets": data["left_out"], "spots_one_camera": sp["one_camera"]}))
    return out
