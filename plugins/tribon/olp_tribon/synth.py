"""A stiffened panel written as a TRIBON pair: the welding information file (``.wld``) and
the plates' geometry (``.wrl``), both read back by this plugin's reader.

The panel (frame {O}, mm; X along the length, Y across, Z up, the top of the deck plate at
z = 0, the plate −t … 0):

- a deck plate ``<NAME>-DP``, ``length × width × plate_t``;
- ``longitudinals`` flat bars ``L1 … Ln`` (``long_t`` thick, ``long_h`` high), evenly spaced
  across (y = width · i / (n + 1)), the full length;
- ``webs`` transverse webs ``T1 … Tm`` (``web_t`` thick, ``web_h`` high), evenly spaced along
  (x = length · j / (m + 1)), the full width, each with a slot per longitudinal: the web
  fits round the bar (``long_t`` wide, ``long_h`` high) with a scallop (square, ``scallop``
  mm each side of the bar, ``scallop`` high) at its foot.

Welds (fillets, leg = the thinner plate / 2, one pass), with their hand-computable totals:

- longitudinal to plate, both faces, bay by bay between the webs' faces:
  ``2 n (length − m · web_t)``; torch 45° down into the corner (0, ±0.707, −0.707);
- web to plate, both faces, between the scallops: ``2 m (width − n (long_t + 2 scallop))``;
  torch (±0.707, 0, −0.707);
- web to longitudinal, vertical (V), the four corners of each crossing from the scallop's top
  to the bar's top: ``4 n m (long_h − scallop)``; torch horizontal, 45° into the corner.

No randomness: the same arguments write the same bytes.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from olp_core.errors import UserInputError

Vec3 = tuple[float, float, float]
S = 0.707  # a 45° torch component, as TRIBON writes it


@dataclass(frozen=True)
class PanelSpec:
    """A stiffened panel's sizes (mm) and stiffener counts."""

    name: str = "PANEL"
    length_mm: float = 6000.0
    width_mm: float = 3000.0
    longitudinals: int = 4
    webs: int = 3
    plate_t_mm: float = 12.0
    long_t_mm: float = 10.0
    long_h_mm: float = 200.0
    web_t_mm: float = 10.0
    web_h_mm: float = 400.0
    scallop_mm: float = 30.0

    def problems(self) -> list[str]:
        """What makes the panel impossible (empty when it can be built)."""
        out = []
        for f in ("length_mm", "width_mm", "plate_t_mm", "long_t_mm", "long_h_mm", "web_t_mm", "web_h_mm",
                  "scallop_mm"):
            if not getattr(self, f) > 0:
                out.append(f"{f} must be > 0 mm, got {getattr(self, f)}")
        if self.longitudinals < 1 or self.webs < 0:
            out.append("expected at least 1 longitudinal and 0 or more webs")
        if out:
            return out
        if self.web_h_mm <= self.long_h_mm:
            out.append(f"web height {self.web_h_mm} mm must exceed the longitudinals' {self.long_h_mm} mm")
        if self.scallop_mm >= self.long_h_mm:
            out.append(f"scallop {self.scallop_mm} mm must be lower than the longitudinals ({self.long_h_mm} mm)")
        if self.width_mm / (self.longitudinals + 1) <= self.long_t_mm + 2 * self.scallop_mm:
            out.append(f"{self.longitudinals} longitudinals do not fit across {self.width_mm} mm")
        if self.length_mm / (self.webs + 1) <= self.web_t_mm:
            out.append(f"{self.webs} webs do not fit along {self.length_mm} mm")
        return out

    @property
    def plate(self) -> str:
        return f"{self.name}-DP"

    def long_y(self) -> list[float]:
        return [self.width_mm * i / (self.longitudinals + 1) for i in range(1, self.longitudinals + 1)]

    def web_x(self) -> list[float]:
        return [self.length_mm * j / (self.webs + 1) for j in range(1, self.webs + 1)]

    def leg_mm(self, t_a: float, t_b: float) -> float:
        return min(t_a, t_b) / 2.0


@dataclass(frozen=True)
class SynthWeld:
    position: str
    torch: Vec3
    start: Vec3
    end: Vec3

    @property
    def length_mm(self) -> float:
        return sum((b - a) ** 2 for a, b in zip(self.start, self.end)) ** 0.5


@dataclass(frozen=True)
class SynthJoint:
    part_a: str
    part_b: str
    t_a: float
    t_b: float
    welds: tuple[SynthWeld, ...]


def panel_joints(p: PanelSpec) -> list[SynthJoint]:
    """The panel's joints in file order: each longitudinal to the plate, each web to the
    plate, each web to each longitudinal."""
    joints: list[SynthJoint] = []
    xs = p.web_x()
    bays = [0.0, *[v for x in xs for v in (x - p.web_t_mm / 2, x + p.web_t_mm / 2)], p.length_mm]
    for i, y in enumerate(p.long_y(), start=1):
        welds = []
        for side in (-1, 1):  # the bar's −y face, then its +y face
            yf = y + side * p.long_t_mm / 2
            for x0, x1 in zip(bays[0::2], bays[1::2]):
                welds.append(SynthWeld("H", (0.0, -side * S, -S), (x0, yf, 0.0), (x1, yf, 0.0)))
        joints.append(SynthJoint(p.plate, f"L{i}", p.plate_t_mm, p.long_t_mm, tuple(welds)))
    half = p.long_t_mm / 2 + p.scallop_mm
    gaps = [0.0, *[v for y in p.long_y() for v in (y - half, y + half)], p.width_mm]
    for j, x in enumerate(xs, start=1):
        welds = []
        for side in (-1, 1):
            xf = x + side * p.web_t_mm / 2
            for y0, y1 in zip(gaps[0::2], gaps[1::2]):
                welds.append(SynthWeld("H", (-side * S, 0.0, -S), (xf, y0, 0.0), (xf, y1, 0.0)))
        joints.append(SynthJoint(p.plate, f"T{j}", p.plate_t_mm, p.web_t_mm, tuple(welds)))
    for j, x in enumerate(xs, start=1):
        for i, y in enumerate(p.long_y(), start=1):
            welds = []
            for sx in (-1, 1):
                for sy in (-1, 1):
                    c = (x + sx * p.web_t_mm / 2, y + sy * p.long_t_mm / 2)
                    welds.append(SynthWeld("V", (-sx * S, -sy * S, 0.0), (c[0], c[1], p.scallop_mm),
                                           (c[0], c[1], p.long_h_mm)))
            joints.append(SynthJoint(f"T{j}", f"L{i}", p.web_t_mm, p.long_t_mm, tuple(welds)))
    return joints


def expected_totals(p: PanelSpec) -> dict[str, float]:
    """The weld count and lengths (mm) the formulas of the module's docstring give."""
    n, m = p.longitudinals, p.webs
    long_plate = 2 * n * (p.length_mm - m * p.web_t_mm)
    web_plate = 2 * m * (p.width_mm - n * (p.long_t_mm + 2 * p.scallop_mm))
    web_long = 4 * n * m * (p.long_h_mm - p.scallop_mm)
    return {"welds": 2 * n * (m + 1) + 2 * m * (n + 1) + 4 * n * m, "long_plate_mm": long_plate,
            "web_plate_mm": web_plate, "web_long_mm": web_long, "total_mm": long_plate + web_plate + web_long}


def _f(v: float) -> str:
    return f"{v:.1f}"


def _pt(v: Vec3) -> str:
    return ",".join(_f(c) for c in v)


def wld_text(p: PanelSpec) -> str:
    """The welding information file (seed 1 Fig. 10 grammar with BASE and INFO lines)."""
    out = ["BEGIN_INFO", f"'{p.name}';", "BASE 0.0,0.0,0.0,0.0;", f"INFO block={p.name};",
           "INFO description=stiffened_panel;", "INFO generated_by=olp tribon synth;",
           f"INFO length_mm={_f(p.length_mm)};", f"INFO width_mm={_f(p.width_mm)};",
           f"INFO longitudinals={p.longitudinals};", f"INFO webs={p.webs};", "INFO units=mm;"]
    k = 0
    for n, j in enumerate(panel_joints(p), start=1):
        out.append("BEGIN_JOINT")
        out.append(f"J-{n}; {j.part_a}; {j.part_b}; {_f(j.t_a)}; {_f(j.t_b)};")
        for w in j.welds:
            k += 1
            torch = ",".join(f"{c:.3f}" for c in w.torch)
            out += ["BEGIN_WELD", f"W-{k};{w.position};{torch};{_f(w.length_mm)};1;{_f(p.leg_mm(j.t_a, j.t_b))};",
                    "  BEGIN_SEGMENT", f"  {_pt(w.start)}; 0,0,0 {_pt(w.end)};", "  END_SEGMENT", "END_WELD"]
        out.append("END_JOINT")
    out.append("END_INFO")
    return "\n".join(out) + "\n"


Box = tuple[float, float, float, float, float, float]  # x0, x1, y0, y1, z0, z1


def panel_boxes(p: PanelSpec) -> list[tuple[str, list[Box]]]:
    """Each part as boxes (mm): the plate, the bars, and each web as the strip above the bars,
    the pieces between the scallops and the pieces beside each bar above its scallop."""
    parts: list[tuple[str, list[Box]]] = [(p.plate, [(0.0, p.length_mm, 0.0, p.width_mm, -p.plate_t_mm, 0.0)])]
    for i, y in enumerate(p.long_y(), start=1):
        parts.append((f"L{i}", [(0.0, p.length_mm, y - p.long_t_mm / 2, y + p.long_t_mm / 2, 0.0, p.long_h_mm)]))
    half = p.long_t_mm / 2 + p.scallop_mm
    gaps = [0.0, *[v for y in p.long_y() for v in (y - half, y + half)], p.width_mm]
    for j, x in enumerate(p.web_x(), start=1):
        x0, x1 = x - p.web_t_mm / 2, x + p.web_t_mm / 2
        boxes = [(x0, x1, 0.0, p.width_mm, p.long_h_mm, p.web_h_mm)]
        boxes += [(x0, x1, y0, y1, 0.0, p.long_h_mm) for y0, y1 in zip(gaps[0::2], gaps[1::2])]
        for y in p.long_y():
            a, b = y - p.long_t_mm / 2, y + p.long_t_mm / 2
            boxes += [(x0, x1, a - p.scallop_mm, a, p.scallop_mm, p.long_h_mm),
                      (x0, x1, b, b + p.scallop_mm, p.scallop_mm, p.long_h_mm)]
        parts.append((f"T{j}", boxes))
    return parts


_BOX_FACES = ((0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7))


def wrl_text(p: PanelSpec) -> str:
    """VRML97: one ``DEF <part> Transform`` per part, its boxes in one IndexedFaceSet (mm)."""
    out = ["#VRML V2.0 utf8", f"# {p.name}: stiffened panel, frame {{O}}, mm", "# generated by olp tribon synth"]
    for name, boxes in panel_boxes(p):
        points, faces = [], []
        for x0, x1, y0, y1, z0, z1 in boxes:
            base = len(points)
            points += [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0),
                       (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
            faces += [tuple(base + i for i in f) for f in _BOX_FACES]
        out += [f"DEF {name} Transform {{", "  children [", "    Shape {", "      geometry IndexedFaceSet {",
                "        coord Coordinate {", "          point ["]
        out += [f"            {_f(a)} {_f(b)} {_f(c)}," for a, b, c in points]
        out += ["          ]", "        }", "        coordIndex ["]
        out += ["          " + ", ".join(map(str, f)) + ", -1," for f in faces]
        out += ["        ]", "      }", "    }", "  ]", "}"]
    return "\n".join(out) + "\n"


def write_panel(p: PanelSpec, folder: str | Path) -> tuple[Path, Path]:
    """Write ``<name>.wld`` and ``<name>.wrl`` into ``folder`` (made if missing); their paths.

    :raises UserInputError: the panel cannot be built (one line naming what)."""
    problems = p.problems()
    if problems:
        raise UserInputError(f"stiffened panel {p.name!r}: {problems[0]}")
    if not p.name or any(c in p.name for c in "';/\\ \t\n"):
        raise UserInputError(f"--name {p.name!r}: expected a block name without spaces, quotes, ';' or slashes")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    wld, wrl = folder / f"{p.name}.wld", folder / f"{p.name}.wrl"
    wld.write_text(wld_text(p), encoding="utf-8")
    wrl.write_text(wrl_text(p), encoding="utf-8")
    return wld, wrl
