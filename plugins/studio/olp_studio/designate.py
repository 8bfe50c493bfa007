"""Point designation on a camera image (seed 2): the operator clicks targets in order, and the
vertices of the region-of-interest polygon; the clicks become the designation file the CSM
reader reads (``kind,label,camera,u_px,v_px``, see plugins/csm's README), whose target order is
the "user" order the CSM report puts beside the GA's.

Plain Python, no viser: :class:`ImagePlane` maps a click ray (world coordinates, as the viewer
reports it) to image pixels and back; :class:`DesignationSession` keeps the clicks in order and
writes the file. Pixels: x right, y down, origin the image's top-left corner (continuous: the
centre of pixel column 0 is u = 0.5).

The image plane is drawn the way viser draws ``scene.add_image``: a ``render_width`` x
``render_height`` rectangle centred on the node's origin in its local x-y plane, image x along
local +x and image y along local +y (OpenCV camera convention: the plane is seen from local -z).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

HEADER = "kind,label,camera,u_px,v_px"
KINDS = ("target", "polygon")


def _rotation_from_wxyz(wxyz) -> np.ndarray:
    w, x, y, z = (float(c) for c in wxyz)
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if n == 0.0:
        raise ValueError("a zero quaternion is no rotation")
    w, x, y, z = w / n, x / n, y / n, z / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


@dataclass(frozen=True)
class ImagePlane:
    """An image of ``width_px`` x ``height_px`` pixels drawn ``render_width`` scene units wide
    (height in proportion) at ``position`` with orientation ``wxyz`` (world from local)."""

    width_px: int
    height_px: int
    render_width: float = 1.0
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    wxyz: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)

    @property
    def render_height(self) -> float:
        return self.render_width * self.height_px / self.width_px

    def point_from_pixel(self, u_px: float, v_px: float) -> np.ndarray:
        """The world point (3,) of image point (u, v) in pixels."""
        x = (u_px / self.width_px - 0.5) * self.render_width
        y = (v_px / self.height_px - 0.5) * self.render_height
        return np.asarray(self.position, float) + _rotation_from_wxyz(self.wxyz) @ np.array([x, y, 0.0])

    def pixel_from_ray(self, ray_origin, ray_direction) -> tuple[float, float] | None:
        """Where the ray (world coordinates) meets the image, in pixels; None when it misses the
        image (parallel to the plane, behind the origin, or outside the picture)."""
        rot = _rotation_from_wxyz(self.wxyz)
        o = rot.T @ (np.asarray(ray_origin, float) - np.asarray(self.position, float))
        d = rot.T @ np.asarray(ray_direction, float)
        if abs(d[2]) < 1e-12:
            return None
        t = -o[2] / d[2]
        if t < 0.0:
            return None
        x, y = o[0] + t * d[0], o[1] + t * d[1]
        u = (x / self.render_width + 0.5) * self.width_px
        v = (y / self.render_height + 0.5) * self.height_px
        if not (0.0 <= u <= self.width_px and 0.0 <= v <= self.height_px):
            return None
        return float(u), float(v)

    def viewing_camera(self, fov_deg: float = 50.0, fill: float = 0.9) -> dict:
        """A camera (position, look_at, up, fov in radians) that sees the whole image square on,
        image up on screen up, the image's height filling ``fill`` of the view's height."""
        rot = _rotation_from_wxyz(self.wxyz)
        centre = np.asarray(self.position, float)
        dist = 0.5 * self.render_height / fill / math.tan(math.radians(fov_deg) / 2.0)
        return {"position": tuple(centre - dist * rot[:, 2]), "look_at": tuple(centre),
                "up": tuple(-rot[:, 1]), "fov": math.radians(fov_deg)}


@dataclass
class Click:
    kind: str  # "target" or "polygon"
    label: str
    u_px: float
    v_px: float


@dataclass
class DesignationSession:
    """The operator's clicks on one camera's image, in the order made.

    Targets are labelled 1, 2, ... in click order unless the operator gives a label; polygon
    vertices are numbered in drawing order (the polygon is closed implicitly)."""

    width_px: int
    height_px: int
    camera: int = 1  # 1-based, as in the file
    rig_note: str = ""  # e.g. "seed=2 surface=plane cameras=3": the reader checks it
    clicks: list[Click] = field(default_factory=list)

    def __post_init__(self) -> None:
        if self.camera < 1:
            raise ValueError(f"camera numbers start at 1, not {self.camera}")

    def targets(self) -> list[Click]:
        return [c for c in self.clicks if c.kind == "target"]

    def polygon(self) -> list[Click]:
        return [c for c in self.clicks if c.kind == "polygon"]

    def next_label(self) -> str:
        """The label the next target gets by default: one more than the largest numeric label."""
        nums = [int(c.label) for c in self.targets() if c.label.isdigit()]
        return str(max(nums, default=0) + 1)

    def add(self, kind: str, u_px: float, v_px: float, label: str | None = None) -> Click:
        """Record a click; a bad kind, label or a point off the image raises ValueError."""
        if kind not in KINDS:
            raise ValueError(f"kind must be one of {', '.join(KINDS)}, not {kind!r}")
        if not (0.0 <= u_px <= self.width_px and 0.0 <= v_px <= self.height_px):
            raise ValueError(f"({u_px:.1f}, {v_px:.1f}) px is off the {self.width_px} x {self.height_px} px image")
        if kind == "polygon":
            label = str(len(self.polygon()) + 1)
        else:
            label = (label or "").strip() or self.next_label()
            if any(ch in label for ch in ',"\n\r#'):
                raise ValueError(f"a label may not contain a comma, quote, '#' or line break: {label!r}")
            if label in {c.label for c in self.targets()}:
                raise ValueError(f"target {label!r} is already designated")
        click = Click(kind, label, float(u_px), float(v_px))
        self.clicks.append(click)
        return click

    def undo(self) -> Click | None:
        """Remove the last click (either kind); the removed click, or None when there was none."""
        return self.clicks.pop() if self.clicks else None

    def problem(self) -> str | None:
        """Why the clicks cannot be saved yet, or None (the CSM reader's own conditions)."""
        if not self.targets():
            return "no target designated yet"
        poly = np.array([(c.u_px, c.v_px) for c in self.polygon()], float).reshape(-1, 2)
        if len(poly) < 3:
            return f"the polygon needs at least 3 vertices, it has {len(poly)}"
        x, y = poly[:, 0], poly[:, 1]
        area = 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))
        if area < 1.0:
            return f"the polygon encloses {area:.2f} px², no area"
        return None

    def text(self) -> str:
        """The designation file's text: polygon rows, then target rows in click order."""
        rows = [f"# olp studio designate: points clicked on camera {self.camera}'s image "
                f"({self.width_px} x {self.height_px} px; pixels, x right, y down)"]
        if self.rig_note:
            rows.append(f"# rig: {self.rig_note}")
        rows.append(HEADER)
        rows += [f"polygon,{c.label},{self.camera},{c.u_px:.3f},{c.v_px:.3f}" for c in self.polygon()]
        rows += [f"target,{c.label},{self.camera},{c.u_px:.3f},{c.v_px:.3f}" for c in self.targets()]
        return "\n".join(rows) + "\n"

    def save(self, path: str | Path) -> Path:
        """Write the file whole (a temporary file renamed over ``path``); ValueError when
        :meth:`problem` says it cannot be saved yet (nothing is written then)."""
        why = self.problem()
        if why:
            raise ValueError(why)
        p = Path(path)
        tmp = p.with_name(p.name + ".tmp")
        tmp.write_text(self.text(), encoding="utf-8")
        os.replace(tmp, p)
        return p
