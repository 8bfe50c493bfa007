"""Generate the FR65 data set: a synthetic double-bottom subassembly between frames 65 and 74.

Writes three files (default folder ``data/fr65`` of the repository)::

    FR65-74sl.wld   TRIBON welding information file (seed 1 §4.1, Fig. 10 grammar)
    FR65-74sl.wrl   VRML97 of the block's plates (one DEF per part, IndexedFaceSet, mm)
    README.md       what the block is, its parts, seam counts, how to regenerate

Run ``.venv/bin/python tools/make_fr65.py [--out DIR]``. There is no randomness: every run
writes byte-identical files.

Frame {O} of the block (seed 1, Fig. 4), millimetres: X along the ship, x = 800 mm x (frame - 65)
(frame 65 at x = 0, frame 74 at x = 7200); Y across the ship (0 .. 3000); Z up, with the top
surface of the base (shell) plate at z = 0 (the plate occupies -16 <= z <= 0).

Torch vectors in the file are unit directions *from the torch toward the seam* (written with
three decimals, e.g. 0.707). A fillet on the -y side of a web in an XZ-plane points
(0, +0.707, -0.707): 45 deg down into the corner.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import typer

from olp_core.geometry.arcs import arc_through_points

Vec3 = tuple[float, float, float]
Vec2 = tuple[float, float]

BLOCK = "FR65-74sl"
REPO = Path(__file__).resolve().parents[1]
DEFAULT_OUT = REPO / "data" / "fr65"

# ----------------------------------------------------------------------------- dimensions (mm)
FIRST_FRAME, LAST_FRAME = 65, 74
FRAME_SPACING = 800.0
PLATE_X, PLATE_Y, PLATE_T = 7200.0, 3000.0, 16.0  # base (bottom shell) plate
BASE_PLATE = "FR65-74-BP"

LONG_Y = (750.0, 1500.0, 2250.0)  # longitudinals L1..L3 (web centre planes y = const)
LONG_TW, LONG_H = 12.0, 250.0  # bulb flat HP 250x12: web thickness, height
BULB_TOE_Z, BULB_W = 205.0, 28.0  # bulb starts at z = 205 on the web, projects 28 mm on +y

FLOOR_FRAMES = (66, 68, 70, 72)  # plate floors every other frame
FLOOR_T = {66: 14.0, 68: 12.0, 70: 12.0, 72: 14.0}
FLOOR_H = 800.0
FLOOR_Y0, FLOOR_Y1 = 150.0, 2850.0  # floor ends (150 mm inside the plate edges)
SCALLOP_R = 35.0  # scallop at the foot of each longitudinal (flat side), R 35
SLOT_CLEAR, SLOT_TOP, SLOT_CORNER_R = 38.0, 260.0, 20.0  # slot: web face + 38 on the bulb side
COLLAR_T, COLLAR_Z0, COLLAR_Z1 = 10.0, 50.0, 320.0  # collar plate lapped on floor face B
COLLAR_Y0, COLLAR_Y1 = -26.0, 104.0  # collar extent relative to the web centre, mm
COLLAR_NOTCH_Y, COLLAR_NOTCH_Z0, COLLAR_NOTCH_Z1 = 36.0, 203.0, 252.0  # cut-out round the bulb

HOLE_BAYS = (1125.0, 1875.0)  # lightening-hole centres (y) in the two middle bays
HOLE_Z, HOLE_R = 430.0, 200.0  # Ø 400 lightening hole, centre height
RING_R, RING_T = 260.0, 10.0  # doubler ring Ø 520 / Ø 400 x 10, lapped on floor face A

BRACKET_FRAMES = (67, 69, 71, 73)  # tripping brackets at mid-span, on L2 (flat side)
BRACKET_LONG = 2  # index (1-based) of the longitudinal that carries the brackets
BRACKET_T, BRACKET_FOOT, BRACKET_H, BRACKET_SNIPE = 12.0, 250.0, 200.0, 15.0

WELL_X0, WELL_X1, WELL_Y0, WELL_Y1 = 4400.0, 5200.0, 1675.0, 2075.0  # well coaming, outer face
WELL_R, WELL_T, WELL_H = 100.0, 10.0, 200.0
WELL_PART = "FR71-WC"

#: welds whose declared length the "CAD" writes rounded to the whole millimetre (as Fig. 10's 525)
CAD_ROUNDED = {"FR68-HR1", "FR70-L3-scallop"}

D = math.sqrt(0.5)  # 0.707...


def frame_x(frame: int) -> float:
    """X of a frame in {O}, mm."""
    return (frame - FIRST_FRAME) * FRAME_SPACING


def leg_mm_from_thickness(t_min: float) -> float:
    """Fillet leg length (mm) for the thinner plate ``t_min`` (mm): half of it, 5..8 mm."""
    return float(min(8.0, max(5.0, round(0.5 * t_min))))


def passes_from_leg(leg: float) -> int:
    """Number of passes: one up to a 6 mm leg, two above."""
    return 1 if leg <= 6.0 else 2


# ----------------------------------------------------------------------------- welds and joints
@dataclass
class Seg:
    """A weld segment in {O}, mm; ``mid`` None for a straight segment."""

    start: Vec3
    end: Vec3
    mid: Vec3 | None = None


@dataclass
class WeldSpec:
    """One weld: kind (for the README counts), position code, torch, segments."""

    tag: str
    kind: str  # horizontal_line | horizontal_curve | vertical_line | scallop | hole
    position: str
    torch: Vec3
    segments: list[Seg]


@dataclass
class JointSpec:
    part_a: str
    part_b: str
    t_a: float
    t_b: float
    welds: list[WeldSpec] = field(default_factory=list)


def r1(v: float) -> float:
    """Round to 0.1 mm (no negative zero)."""
    out = round(v, 1)
    return 0.0 if out == 0 else out


def p3(x: float, y: float, z: float) -> Vec3:
    return (r1(x), r1(y), r1(z))


def line(a: Vec3, b: Vec3) -> Seg:
    return Seg(p3(*a), p3(*b))


def arc_yz(x: float, cy: float, cz: float, r: float, a0_deg: float, a1_deg: float) -> Seg:
    """Arc in the plane x = const, centre (cy, cz), from angle a0 to a1 (deg, from +y toward +z)."""
    am = 0.5 * (a0_deg + a1_deg)

    def pt(a: float) -> Vec3:
        t = math.radians(a)
        return p3(x, cy + r * math.cos(t), cz + r * math.sin(t))

    return Seg(pt(a0_deg), pt(a1_deg), pt(am))


def arc_xy(z: float, cx: float, cy: float, r: float, a0_deg: float, a1_deg: float) -> Seg:
    """Arc in the plane z = const, centre (cx, cy), from angle a0 to a1 (deg, from +x toward +y)."""
    am = 0.5 * (a0_deg + a1_deg)

    def pt(a: float) -> Vec3:
        t = math.radians(a)
        return p3(cx + r * math.cos(t), cy + r * math.sin(t), z)

    return Seg(pt(a0_deg), pt(a1_deg), pt(am))


def segment_length_mm(s: Seg) -> float:
    """Length of a segment (mm): chord of a line, arc length of an arc (olp_core arcs)."""
    if s.mid is None:
        return math.dist(s.start, s.end)
    return arc_through_points(s.start, s.mid, s.end).length_mm


def floor_name(frame: int) -> str:
    return f"FR{frame}-FL"


def long_name(k: int) -> str:
    return f"L{k}"


def long_plate_joints() -> list[JointSpec]:
    """Longitudinal-to-base-plate double fillets, split into bays between floors (and brackets)."""
    cuts: list[tuple[float, float]] = [(frame_x(f), FLOOR_T[f]) for f in FLOOR_FRAMES]
    joints = []
    for k, yl in enumerate(LONG_Y, start=1):
        j = JointSpec(BASE_PLATE, long_name(k), PLATE_T, LONG_TW)
        for side, y, torch in (("a", yl - LONG_TW / 2, (0.0, D, -D)), ("b", yl + LONG_TW / 2, (0.0, -D, -D))):
            obstacles = list(cuts)
            if k == BRACKET_LONG and side == "a":
                obstacles += [(frame_x(f), BRACKET_T) for f in BRACKET_FRAMES]
            obstacles.sort()
            stops = [0.0] + [v for x, t in obstacles for v in (x - t / 2, x + t / 2)] + [PLATE_X]
            for n in range(0, len(stops), 2):
                x0, x1 = stops[n], stops[n + 1]
                j.welds.append(WeldSpec(f"L{k}{side}-{n // 2 + 1}", "horizontal_line", "H", torch,
                                        [line((x0, y, 0.0), (x1, y, 0.0))]))
        joints.append(j)
    return joints


def floor_plate_pieces() -> list[tuple[float, float]]:
    """The y ranges (mm) where a floor's bottom edge bears on the base plate."""
    ys = [FLOOR_Y0]
    for yl in LONG_Y:
        ys += [yl - LONG_TW / 2 - SCALLOP_R, yl + LONG_TW / 2 + SLOT_CLEAR]
    ys.append(FLOOR_Y1)
    return [(ys[i], ys[i + 1]) for i in range(0, len(ys), 2)]


def floor_joints(frame: int) -> list[JointSpec]:
    """Joints of one plate floor: to the plate, to each longitudinal (with the scallop wrap),
    collar plates to the longitudinals, doubler rings round the lightening holes."""
    x, t = frame_x(frame), FLOOR_T[frame]
    xa, xb = x - t / 2, x + t / 2  # face A (-x side) and face B (+x side)
    fl = floor_name(frame)
    out = []
    jp = JointSpec(BASE_PLATE, fl, PLATE_T, t)
    for face, xf, torch in (("A", xa, (D, 0.0, -D)), ("B", xb, (-D, 0.0, -D))):
        for n, (y0, y1) in enumerate(floor_plate_pieces(), start=1):
            jp.welds.append(WeldSpec(f"{fl}-{face}{n}", "horizontal_line", "H", torch,
                                     [line((xf, y0, 0.0), (xf, y1, 0.0))]))
    out.append(jp)
    for k, yl in enumerate(LONG_Y, start=1):
        yw = yl - LONG_TW / 2  # the web's flat (-y) face, against which the floor bears
        jl = JointSpec(fl, long_name(k), t, LONG_TW)
        # scallop wrap: round the scallop edge on face A (plate -> web), across the floor
        # thickness at the web (t < 20 mm), back down the scallop edge on face B (web -> plate)
        jl.welds.append(WeldSpec(f"FR{frame}-L{k}-scallop", "scallop", "H", (0.0, D, -D), [
            arc_yz(xa, yw, 0.0, SCALLOP_R, 180.0, 90.0),
            line((xa, yw, SCALLOP_R), (xb, yw, SCALLOP_R)),
            arc_yz(xb, yw, 0.0, SCALLOP_R, 90.0, 180.0),
        ]))
        jl.welds.append(WeldSpec(f"FR{frame}-L{k}-VA", "vertical_line", "V", (D, D, 0.0),
                                 [line((xa, yw, SCALLOP_R), (xa, yw, LONG_H))]))
        jl.welds.append(WeldSpec(f"FR{frame}-L{k}-VB", "vertical_line", "V", (-D, D, 0.0),
                                 [line((xb, yw, SCALLOP_R), (xb, yw, LONG_H))]))
        out.append(jl)
    for k, yl in enumerate(LONG_Y, start=1):
        xc = xb + COLLAR_T  # collar's outer face
        yb = yl + LONG_TW / 2  # the web's bulb-side face
        jc = JointSpec(f"FR{frame}-CP{k}", long_name(k), COLLAR_T, LONG_TW)
        jc.welds.append(WeldSpec(f"FR{frame}-CP{k}-V", "vertical_line", "V", (-D, -D, 0.0),
                                 [line((xc, yb, COLLAR_Z0), (xc, yb, COLLAR_NOTCH_Z0))]))
        out.append(jc)
    for n, yc in enumerate(HOLE_BAYS, start=1):
        ring = f"FR{frame}-HR{n}"
        jr = JointSpec(fl, ring, t, RING_T)
        jr.welds.append(WeldSpec(ring, "hole", "V", (1.0, 0.0, 0.0), [
            arc_yz(xa, yc, HOLE_Z, RING_R, -90.0, 90.0),
            arc_yz(xa, yc, HOLE_Z, RING_R, 90.0, 270.0),
        ]))
        out.append(jr)
    return out


def bracket_joints(frame: int) -> list[JointSpec]:
    """A tripping bracket on the flat side of L2: foot to the plate and edge to the web, each
    one weld wrapped round the bracket toe (across the 12 mm thickness)."""
    x = frame_x(frame)
    xa, xb = x - BRACKET_T / 2, x + BRACKET_T / 2
    yw = LONG_Y[BRACKET_LONG - 1] - LONG_TW / 2
    heel, toe = yw - SCALLOP_R, yw - BRACKET_FOOT
    br = f"FR{frame}-BR{BRACKET_LONG}"
    jp = JointSpec(BASE_PLATE, br, PLATE_T, BRACKET_T)
    jp.welds.append(WeldSpec(f"{br}-foot", "horizontal_line", "H", (D, 0.0, -D), [
        line((xa, heel, 0.0), (xa, toe, 0.0)),
        line((xa, toe, 0.0), (xb, toe, 0.0)),
        line((xb, toe, 0.0), (xb, heel, 0.0)),
    ]))
    jw = JointSpec(br, long_name(BRACKET_LONG), BRACKET_T, LONG_TW)
    jw.welds.append(WeldSpec(f"{br}-web", "vertical_line", "V", (D, D, 0.0), [
        line((xa, yw, SCALLOP_R), (xa, yw, BRACKET_H)),
        line((xa, yw, BRACKET_H), (xb, yw, BRACKET_H)),
        line((xb, yw, BRACKET_H), (xb, yw, SCALLOP_R)),
    ]))
    return [jp, jw]


def well_joint() -> JointSpec:
    """The well coaming's outside fillet: four straight sides and four R 100 corners, CCW."""
    j = JointSpec(BASE_PLATE, WELL_PART, PLATE_T, WELL_T)
    r = WELL_R
    c = [(WELL_X1 - r, WELL_Y0 + r), (WELL_X1 - r, WELL_Y1 - r), (WELL_X0 + r, WELL_Y1 - r), (WELL_X0 + r, WELL_Y0 + r)]
    sides = [
        ((WELL_X0 + r, WELL_Y0), (WELL_X1 - r, WELL_Y0), (0.0, D, -D)),
        ((WELL_X1, WELL_Y0 + r), (WELL_X1, WELL_Y1 - r), (-D, 0.0, -D)),
        ((WELL_X1 - r, WELL_Y1), (WELL_X0 + r, WELL_Y1), (0.0, -D, -D)),
        ((WELL_X0, WELL_Y1 - r), (WELL_X0, WELL_Y0 + r), (D, 0.0, -D)),
    ]
    for n in range(4):
        a, b, torch = sides[n]
        j.welds.append(WeldSpec(f"{WELL_PART}-S{n + 1}", "horizontal_line", "H", torch,
                                [line((a[0], a[1], 0.0), (b[0], b[1], 0.0))]))
        a0 = -90.0 + 90.0 * n
        mid = math.radians(a0 + 45.0)  # the corner's mid direction, outward
        torch_c = (-0.5 * math.copysign(1.0, math.cos(mid)), -0.5 * math.copysign(1.0, math.sin(mid)), -D)
        j.welds.append(WeldSpec(f"{WELL_PART}-C{n + 1}", "horizontal_curve", "H", torch_c,
                                [arc_xy(0.0, c[n][0], c[n][1], r, a0, a0 + 90.0)]))
    return j


def block_joints() -> list[JointSpec]:
    """All joints in the order the block is composed: longitudinals, floors (FR66..72),
    tripping brackets (FR67..73), the well coaming."""
    joints = long_plate_joints()
    for f in FLOOR_FRAMES:
        joints += floor_joints(f)
    for f in BRACKET_FRAMES:
        joints += bracket_joints(f)
    joints.append(well_joint())
    return joints


# ----------------------------------------------------------------------------- the .wld writer
def fmt(v: float) -> str:
    return f"{r1(v):.1f}"


def fmt_point(p: Vec3) -> str:
    return ",".join(fmt(v) for v in p)


def fmt_torch(t: Vec3) -> str:
    """Torch components to three decimals (0.707 for 45 deg), no negative zero."""
    return ",".join(f"{(round(v, 3) or 0.0):.3f}" for v in t)


def weld_length_mm(w: WeldSpec) -> float:
    return sum(segment_length_mm(s) for s in w.segments)


def declared_length_mm(w: WeldSpec) -> float:
    """What the file declares: the geometric length to 0.1 mm, or to 1 mm for CAD_ROUNDED."""
    length = weld_length_mm(w)
    return float(round(length)) if w.tag in CAD_ROUNDED else round(length, 1)


def wld_text(joints: list[JointSpec]) -> str:
    """The TRIBON welding information file for ``joints``."""
    header = ["BEGIN_INFO", f"'{BLOCK}';", "BASE 0.0,0.0,0.0,0.0;",
              "INFO ship=H2105;", f"INFO block={BLOCK};", "INFO stage=subassembly;",
              f"INFO frames={FIRST_FRAME}-{LAST_FRAME};", f"INFO frame_spacing_mm={FRAME_SPACING:.1f};",
              "INFO description=double_bottom_panel_with_floors_and_longitudinals;", "INFO units=mm;"]
    return wld_from_joints(header, joints, declared_length_mm)


def wld_from_joints(header: list[str], joints: list[JointSpec], declared) -> str:
    """A TRIBON welding information file: the ``header`` lines (``BEGIN_INFO``, the quoted
    block name, ``BASE``/``INFO`` lines), then every joint and weld in order, numbered
    J-1.. and W-1..; ``declared(weld)`` gives the declared length (mm); legs and passes
    follow the joint's thinner plate."""
    out = list(header)
    wn = 0
    for jn, j in enumerate(joints, start=1):
        out.append("BEGIN_JOINT")
        out.append(f"J-{jn}; {j.part_a}; {j.part_b}; {fmt(j.t_a)}; {fmt(j.t_b)};")
        leg = leg_mm_from_thickness(min(j.t_a, j.t_b))
        for w in j.welds:
            wn += 1
            out.append("BEGIN_WELD")
            out.append(f"W-{wn};{w.position};{fmt_torch(w.torch)};{fmt(declared(w))};"
                       f"{passes_from_leg(leg)};{fmt(leg)};")
            out.append("  BEGIN_SEGMENT")
            for s in w.segments:
                mid = "0,0,0" if s.mid is None else fmt_point(s.mid)
                out.append(f"  {fmt_point(s.start)}; {mid} {fmt_point(s.end)};")
            out.append("  END_SEGMENT")
            out.append("END_WELD")
        out.append("END_JOINT")
    out.append("END_INFO")
    return "\n".join(out) + "\n"


# ----------------------------------------------------------------------------- plate meshes
# Plates are planar outlines (mm, in a 2-D (u, v) frame of the plate's plane) extruded over
# their thickness. shapely is not installed, so trimesh.creation.extrude_polygon cannot be
# used; the outline is triangulated here by ear clipping after joining each hole to the
# outline with a bridge (a zero-width slit). This is mesh *generation* for a data set.
Ring = list[Vec2]


def ring_area(ring: Ring) -> float:
    """Signed area (mm^2), positive for counter-clockwise."""
    return 0.5 * sum(ring[i - 1][0] * ring[i][1] - ring[i][0] * ring[i - 1][1] for i in range(len(ring)))


def arc_ring(cu: float, cv: float, r: float, a0: float, a1: float, n: int) -> Ring:
    """n + 1 points on an arc from angle a0 to a1 (deg), ends included."""
    return [(cu + r * math.cos(math.radians(a0 + (a1 - a0) * i / n)),
             cv + r * math.sin(math.radians(a0 + (a1 - a0) * i / n))) for i in range(n + 1)]


def circle_ring(cu: float, cv: float, r: float, n: int = 32) -> Ring:
    return arc_ring(cu, cv, r, 0.0, 360.0, n)[:-1]


def _cross(o: Vec2, a: Vec2, b: Vec2) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _segments_cross(p: Vec2, q: Vec2, a: Vec2, b: Vec2) -> bool:
    """Proper crossing of segments pq and ab (touching at shared end points does not count)."""
    if p in (a, b) or q in (a, b):
        return False
    d1, d2 = _cross(a, b, p), _cross(a, b, q)
    d3, d4 = _cross(p, q, a), _cross(p, q, b)
    return (d1 > 0) != (d2 > 0) and (d3 > 0) != (d4 > 0) and 0 not in (d1, d2, d3, d4)


def _inside(pt: Vec2, ring: Ring) -> bool:
    """Even-odd point in polygon."""
    x, y = pt
    inside = False
    for i in range(len(ring)):
        (x0, y0), (x1, y1) = ring[i - 1], ring[i]
        if (y0 > y) != (y1 > y) and x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
            inside = not inside
    return inside


def _edges(ring: Ring) -> list[tuple[Vec2, Vec2]]:
    return [(ring[i - 1], ring[i]) for i in range(len(ring))]


def keyhole_ring(outer: Ring, holes: list[Ring]) -> Ring:
    """One ring (with duplicated bridge points) covering ``outer`` minus ``holes``.

    ``outer`` must be counter-clockwise and each hole clockwise. Each hole is joined to the
    ring by the shortest bridge that crosses no edge and runs inside the polygon.
    """
    ring = list(outer)
    pending = [list(h) for h in holes]
    while pending:
        hole = pending.pop(0)
        others = [e for h in pending for e in _edges(h)]
        best = None
        pairs = sorted(((math.dist(hp, rp), i, j) for i, hp in enumerate(hole) for j, rp in enumerate(ring)))
        for _, i, j in pairs:
            a, b = hole[i], ring[j]
            mid = (0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]))
            if not _inside(mid, ring) or any(_inside(mid, h) for h in pending):
                continue
            if any(_segments_cross(a, b, e0, e1) for e0, e1 in _edges(ring) + _edges(hole) + others):
                continue
            best = (i, j)
            break
        if best is None:
            raise RuntimeError("no bridge found for a hole")
        i, j = best
        ring = ring[: j + 1] + hole[i:] + hole[: i + 1] + ring[j:]
    return ring


def ear_clip(ring: Ring) -> list[tuple[int, int, int]]:
    """Triangles (indices into ``ring``, counter-clockwise) of a simple CCW ring (may have
    the duplicated points of bridges)."""
    idx = list(range(len(ring)))
    tris: list[tuple[int, int, int]] = []
    guard = 0
    while len(idx) > 3:
        n = len(idx)
        for k in range(n):
            ia, ib, ic = idx[k - 1], idx[k], idx[(k + 1) % n]
            a, b, c = ring[ia], ring[ib], ring[ic]
            if _cross(a, b, c) <= 1e-9:
                continue
            blocked = False
            for m in idx:
                p = ring[m]
                if p in (a, b, c):
                    continue
                if _cross(a, b, p) > 0 and _cross(b, c, p) > 0 and _cross(c, a, p) > 0:
                    blocked = True
                    break
            if blocked:
                continue
            tris.append((ia, ib, ic))
            del idx[k]
            break
        else:
            # only degenerate (collinear or slit) vertices left at this corner: drop one
            guard += 1
            if guard > len(ring):
                raise RuntimeError("ear clipping failed")
            for k in range(len(idx)):
                if abs(_cross(ring[idx[k - 1]], ring[idx[k]], ring[idx[(k + 1) % len(idx)]])) <= 1e-9:
                    del idx[k]
                    break
            else:
                raise RuntimeError("ear clipping failed: no ear")
    if _cross(ring[idx[0]], ring[idx[1]], ring[idx[2]]) > 1e-9:
        tris.append((idx[0], idx[1], idx[2]))
    return tris


@dataclass
class PlateMesh:
    """A plate's mesh in {O}, mm: vertices and faces (triangles and quads)."""

    name: str
    vertices: list[Vec3]
    faces: list[tuple[int, ...]]


def extruded_plate(name: str, outer: Ring, holes: list[Ring], origin: Vec3, eu: Vec3, ev: Vec3,
                   w0: float, w1: float) -> PlateMesh:
    """Extrude a planar outline (u, v in mm) between w0 and w1 (mm) along eu x ev.

    A point (u, v, w) maps to origin + u eu + v ev + w (eu x ev). Caps are triangles,
    side walls quads; faces are counter-clockwise seen from outside.
    """
    if ring_area(outer) < 0:
        outer = outer[::-1]
    holes = [h if ring_area(h) < 0 else h[::-1] for h in holes]
    ew = (eu[1] * ev[2] - eu[2] * ev[1], eu[2] * ev[0] - eu[0] * ev[2], eu[0] * ev[1] - eu[1] * ev[0])
    loops = [outer, *holes]
    pts2 = [p for loop in loops for p in loop]
    index = {p: i for i, p in enumerate(pts2)}
    n = len(pts2)

    def to3(p: Vec2, w: float) -> Vec3:
        return tuple(origin[k] + p[0] * eu[k] + p[1] * ev[k] + w * ew[k] for k in range(3))  # type: ignore[return-value]

    verts = [to3(p, w0) for p in pts2] + [to3(p, w1) for p in pts2]
    ring = keyhole_ring(outer, holes)
    tris = ear_clip(ring)
    area = sum(_cross(ring[a], ring[b], ring[c]) / 2 for a, b, c in tris)
    expected = ring_area(outer) + sum(ring_area(h) for h in holes)
    if abs(area - expected) > 1e-6 * abs(expected):
        raise RuntimeError(f"{name}: triangulated area {area} != outline area {expected}")
    faces: list[tuple[int, ...]] = []
    for a, b, c in tris:
        ia, ib, ic = index[ring[a]], index[ring[b]], index[ring[c]]
        faces.append((ia + n, ib + n, ic + n))  # top cap (w1), normal +ew
        faces.append((ic, ib, ia))  # bottom cap (w0), normal -ew
    start = 0
    for loop in loops:
        m = len(loop)
        for i in range(m):
            a, b = start + i, start + (i + 1) % m
            faces.append((a, b, b + n, a + n))
        start += m
    return PlateMesh(name, verts, faces)


YZ = dict(origin=(0.0, 0.0, 0.0), eu=(0.0, 1.0, 0.0), ev=(0.0, 0.0, 1.0))  # u = y, v = z, w = x
XY = dict(origin=(0.0, 0.0, 0.0), eu=(1.0, 0.0, 0.0), ev=(0.0, 1.0, 0.0))  # u = x, v = y, w = z


def base_plate_mesh() -> PlateMesh:
    outer = [(0.0, 0.0), (PLATE_X, 0.0), (PLATE_X, PLATE_Y), (0.0, PLATE_Y)]
    return extruded_plate(BASE_PLATE, outer, [], w0=-PLATE_T, w1=0.0, **XY)


def long_mesh(k: int) -> PlateMesh:
    """Bulb flat HP 250x12: the web plus a bulb on the +y side, extruded along the block."""
    yl, h = LONG_Y[k - 1], LONG_TW / 2
    section = [(yl - h, 0.0), (yl + h, 0.0), (yl + h, BULB_TOE_Z), (yl + h + BULB_W, BULB_TOE_Z + 10.0),
               (yl + h + BULB_W, LONG_H - 5.0), (yl + h + BULB_W - 5.0, LONG_H), (yl - h, LONG_H)]
    return extruded_plate(long_name(k), section, [], w0=0.0, w1=PLATE_X, **YZ)


def floor_outline() -> Ring:
    """The floor's outline in (y, z), CCW: slots with a scallop at each longitudinal."""
    out: Ring = [(FLOOR_Y0, 0.0)]
    for yl in LONG_Y:
        yw = yl - LONG_TW / 2
        ys = yl + LONG_TW / 2 + SLOT_CLEAR
        out += arc_ring(yw, 0.0, SCALLOP_R, 180.0, 90.0, 6)
        out += [(yw, SLOT_TOP), (ys - SLOT_CORNER_R, SLOT_TOP)]
        out += arc_ring(ys - SLOT_CORNER_R, SLOT_TOP - SLOT_CORNER_R, SLOT_CORNER_R, 90.0, 0.0, 4)[1:]
        out.append((ys, 0.0))
    out += [(FLOOR_Y1, 0.0), (FLOOR_Y1, FLOOR_H), (FLOOR_Y0, FLOOR_H)]
    return out


def floor_mesh(frame: int) -> PlateMesh:
    x, t = frame_x(frame), FLOOR_T[frame]
    holes = [circle_ring(yc, HOLE_Z, HOLE_R) for yc in HOLE_BAYS]
    return extruded_plate(floor_name(frame), floor_outline(), holes, w0=x - t / 2, w1=x + t / 2, **YZ)


def collar_mesh(frame: int, k: int) -> PlateMesh:
    """Collar plate lapped on floor face B, closing the slot round the bulb of L<k>."""
    x0 = frame_x(frame) + FLOOR_T[frame] / 2
    yl, yb = LONG_Y[k - 1], LONG_Y[k - 1] + LONG_TW / 2
    outline = [(yb, COLLAR_Z0), (yl + COLLAR_Y1, COLLAR_Z0), (yl + COLLAR_Y1, COLLAR_Z1), (yl + COLLAR_Y0, COLLAR_Z1),
               (yl + COLLAR_Y0, COLLAR_NOTCH_Z1), (yl + COLLAR_NOTCH_Y, COLLAR_NOTCH_Z1),
               (yl + COLLAR_NOTCH_Y, COLLAR_NOTCH_Z0), (yb, COLLAR_NOTCH_Z0)]
    return extruded_plate(f"FR{frame}-CP{k}", outline, [], w0=x0, w1=x0 + COLLAR_T, **YZ)


def ring_mesh(frame: int, n: int) -> PlateMesh:
    """Doubler ring Ø 520 / Ø 400 lapped on floor face A round lightening hole n."""
    x1 = frame_x(frame) - FLOOR_T[frame] / 2
    yc = HOLE_BAYS[n - 1]
    return extruded_plate(f"FR{frame}-HR{n}", circle_ring(yc, HOLE_Z, RING_R), [circle_ring(yc, HOLE_Z, HOLE_R)],
                          w0=x1 - RING_T, w1=x1, **YZ)


def bracket_mesh(frame: int) -> PlateMesh:
    """Triangular tripping bracket 250 x 200 x 12 with heel scallop and sniped toes."""
    x = frame_x(frame)
    yw = LONG_Y[BRACKET_LONG - 1] - LONG_TW / 2
    outline = [(yw - BRACKET_FOOT, 0.0)] + arc_ring(yw, 0.0, SCALLOP_R, 180.0, 90.0, 6) + [
        (yw, BRACKET_H), (yw - BRACKET_SNIPE, BRACKET_H), (yw - BRACKET_FOOT, BRACKET_SNIPE)]
    return extruded_plate(f"FR{frame}-BR{BRACKET_LONG}", outline, [], w0=x - BRACKET_T / 2, w1=x + BRACKET_T / 2, **YZ)


def rounded_rect(x0: float, y0: float, x1: float, y1: float, r: float, n: int = 6) -> Ring:
    out: Ring = []
    for (cx, cy), a0 in (((x1 - r, y0 + r), -90.0), ((x1 - r, y1 - r), 0.0), ((x0 + r, y1 - r), 90.0),
                         ((x0 + r, y0 + r), 180.0)):
        out += arc_ring(cx, cy, r, a0, a0 + 90.0, n)
    return out


def well_mesh() -> PlateMesh:
    """Well coaming: a rounded-rectangle ring 800 x 400 (R 100 outside), 10 thick, 200 high."""
    outer = rounded_rect(WELL_X0, WELL_Y0, WELL_X1, WELL_Y1, WELL_R)
    t = WELL_T
    inner = rounded_rect(WELL_X0 + t, WELL_Y0 + t, WELL_X1 - t, WELL_Y1 - t, WELL_R - t)
    return extruded_plate(WELL_PART, outer, [inner], w0=0.0, w1=WELL_H, **XY)


def block_meshes() -> list[PlateMesh]:
    """Every part of the block, in the order of the joints."""
    meshes = [base_plate_mesh()] + [long_mesh(k) for k in range(1, len(LONG_Y) + 1)]
    for f in FLOOR_FRAMES:
        meshes.append(floor_mesh(f))
        meshes += [collar_mesh(f, k) for k in range(1, len(LONG_Y) + 1)]
        meshes += [ring_mesh(f, n) for n in range(1, len(HOLE_BAYS) + 1)]
    meshes += [bracket_mesh(f) for f in BRACKET_FRAMES]
    meshes.append(well_mesh())
    return meshes


def wrl_text(meshes: list[PlateMesh]) -> str:
    """VRML97: one ``DEF <part> Transform`` with an IndexedFaceSet per plate, mm."""
    out = ["#VRML V2.0 utf8", f"# {BLOCK}: plates of the FR65-74 double-bottom subassembly, frame {{O}}, mm",
           "# generated by tools/make_fr65.py"]
    for m in meshes:
        out.append(f"DEF {m.name} Transform {{")
        out.append("  children [")
        out.append("    Shape {")
        out.append("      geometry IndexedFaceSet {")
        out.append("        coord Coordinate {")
        out.append("          point [")
        out += [f"            {fmt(v[0])} {fmt(v[1])} {fmt(v[2])}," for v in m.vertices]
        out.append("          ]")
        out.append("        }")
        out.append("        coordIndex [")
        out += ["          " + ", ".join(str(i) for i in f) + ", -1," for f in m.faces]
        out.append("        ]")
        out.append("      }")
        out.append("    }")
        out.append("  ]")
        out.append("}")
    return "\n".join(out) + "\n"


# ----------------------------------------------------------------------------- README and CLI
KIND_TITLES = {
    "horizontal_line": "horizontal lines (H)",
    "horizontal_curve": "horizontal curves (H)",
    "vertical_line": "vertical lines (V)",
    "scallop": "scallops (H)",
    "hole": "holes (V)",
}


def seam_summary(joints: list[JointSpec]) -> dict[str, tuple[int, float]]:
    """Per kind: number of welds and their total geometric length (mm)."""
    out: dict[str, tuple[int, float]] = {k: (0, 0.0) for k in KIND_TITLES}
    for j in joints:
        for w in j.welds:
            n, length = out[w.kind]
            out[w.kind] = (n + 1, length + weld_length_mm(w))
    return out


README_TEMPLATE = """# FR65 — a synthetic double-bottom subassembly, frames 65 to 74

`FR65-74sl` is the standard program name of seed 1 (Kim, Hong, Han 2005, §2, Fig. 3). This folder
holds a **synthetic** block of that name, dimensioned like a real gantry-welded bottom-shell
subassembly, for end-to-end runs of olp:

| file | content |
|---|---|
| `FR65-74sl.wld` | TRIBON welding information file (seed 1 §4.1, Fig. 10 grammar; see `plugins/tribon/README.md`) |
| `FR65-74sl.wrl` | VRML97 of the plates: one `DEF <part> Transform` with an `IndexedFaceSet` per part, mm |
| `README.md` | this file |

All three files are written by `tools/make_fr65.py` (no randomness; every run gives the same
bytes). Regenerate with

    .venv/bin/python tools/make_fr65.py            # writes data/fr65/
    .venv/bin/python tools/make_fr65.py --out DIR  # writes elsewhere

`tests/test_fr65_data.py` checks that the committed files are what the generator writes.

## Frame and units

Object frame {{O}} (seed 1 Fig. 4), millimetres and degrees: **X** along the ship, x = 800 × (frame − 65)
(FR65 at x = 0, FR74 at x = 7200); **Y** across (0 … 3000); **Z** up, the **top of the base plate at
z = 0** (the plate itself is −16 ≤ z ≤ 0). `BASE 0.0,0.0,0.0,0.0;` (no offset or rotation of {{O}}).
Torch vectors are unit directions from the torch toward the seam.

## Parts

| part | what | size (mm) |
|---|---|---|
| `FR65-74-BP` | base (bottom shell) plate | 7200 × 3000 × 16 |
| `L1`, `L2`, `L3` | longitudinals, bulb flat HP 250×12 (bulb on +y), full length | y = 750, 1500, 2250 (750 spacing) |
| `FR66-FL`, `FR68-FL`, `FR70-FL`, `FR72-FL` | plate floors every other frame, y 150 … 2850, 800 high \
| t = 14, 12, 12, 14 |
| `FRnn-CPk` | collar plate lapped on the floor's +x face, closing the slot of `Lk` round its bulb | 130 × 270 × 10 |
| `FRnn-HR1`, `FRnn-HR2` | doubler rings round the Ø 400 lightening holes (centre z = 430, y = 1125 / 1875), \
on the floor's −x face | Ø 520 / Ø 400 × 10 |
| `FR67-BR2`, `FR69-BR2`, `FR71-BR2`, `FR73-BR2` | triangular tripping brackets on the flat (−y) side of L2, \
mid-span between floors | 250 × 200 × 12, heel scallop R 35, toes sniped 15 |
| `FR71-WC` | well coaming (suction well) between FR70 and FR72, bay L2–L3 \
| 800 × 400 outside, R 100 corners, 10 thick, 200 high |

Each floor has, at every longitudinal, a slot (web face + 38 mm on the bulb side, 260 high,
top corner R 20) and a **scallop R 35** at the foot of the web's flat side, so that the
longitudinal's fillet passes under the floor. Leg lengths follow the thinner plate
(leg = t/2, 5 … 8 mm: 10 → 5, 12 → 6, 14 → 7 mm); legs above 6 mm take 2 passes. There are
{n_parts} parts, {n_joints} joints and {n_welds} welds; no `COND` lines (the welding conditions come from the
database, seed 1 §2).

## Seams

| kind | welds | total length (mm) |
|---|---:|---:|
{kind_rows}
| **total** | **{n_welds}** | **{total_length:.1f}** |

- **Horizontal lines** — longitudinal-to-plate double fillets, bay by bay between the floors
  (and, on L2's flat side, between the brackets); floor-to-plate double fillets between the
  slots; the four straight sides of the well coaming; the bracket feet. A bracket foot is one
  weld wrapped round the sniped toe: 215 mm on one face, 12 mm across the thickness, 215 mm
  back (seed 1 eq. 8's case 1: l ≤ 20 next to l ≥ 200). Torch 45° down into the fillet.
- **Horizontal curves** — the four R 100 corners of the well coaming (quarter arcs on the plate).
- **Vertical lines** — floor to longitudinal web (both floor faces, z 35 … 250), collar to web
  (z 50 … 203, under the bulb), and each bracket's edge on the web as one weld wrapped round
  the upper toe (165 + 12 + 165 mm). Torch horizontal, 45° into the corner.
- **Scallops** — at each floor/longitudinal crossing the floor's fillets are wrapped round the
  scallop: a quarter arc R 35 on the floor's −x face from the plate up to the web (start, mid,
  end), a straight 12–14 mm piece across the floor thickness at the web, and the quarter arc
  back down on the +x face. The weld starts where the −x floor-to-plate fillet ends and ends
  where the +x one begins. Torch (0, 0.707, −0.707).
- **Holes** — the doubler ring's outer fillet on each floor's −x face: a full circle R 260 given
  as two half-circle arcs (one arc cannot close a circle). Torch along the floor normal (+x).

Declared lengths are the segments' lengths to 0.1 mm, except {rounded} whose declared
lengths are rounded to the whole millimetre, as a CAD system does (within 1 mm).
Collar-to-floor lap fillets and the coaming's inside fillet are manual welds and are not in
the file (the CAD interface lists only the robot's weldable seams, seed 1 §4.1).

The block is synthetic: the layout, scantlings and seam list were chosen to resemble a real
bottom-shell subassembly (frame spacing 800, longitudinal spacing 750, floors every other frame),
not taken from a ship's drawings.
"""


def readme_text(joints: list[JointSpec], meshes: list[PlateMesh]) -> str:
    summary = seam_summary(joints)
    rows = "\n".join(f"| {KIND_TITLES[k]} | {n} | {length:.1f} |" for k, (n, length) in summary.items())
    weld_ids = {w.tag: i for i, w in enumerate((w for j in joints for w in j.welds), start=1)}
    rounded = " and ".join(f"`W-{weld_ids[t]}` ({t})" for t in sorted(CAD_ROUNDED, key=weld_ids.__getitem__))
    return README_TEMPLATE.format(
        n_parts=len(meshes), n_joints=len(joints), n_welds=sum(n for n, _ in summary.values()), kind_rows=rows,
        total_length=sum(length for _, length in summary.values()), rounded=rounded)


def write_fr65(out: Path) -> dict[str, Path]:
    """Write the three files into ``out`` (created if missing); return their paths."""
    joints = block_joints()
    meshes = block_meshes()
    out.mkdir(parents=True, exist_ok=True)
    files = {
        f"{BLOCK}.wld": wld_text(joints),
        f"{BLOCK}.wrl": wrl_text(meshes),
        "README.md": readme_text(joints, meshes),
    }
    paths = {}
    for name, text in files.items():
        path = out / name
        path.write_bytes(text.encode("utf-8"))
        paths[name] = path
    return paths


def main(out: Path = typer.Option(DEFAULT_OUT, "--out", help="output folder", file_okay=False)) -> None:
    """Write FR65-74sl.wld, FR65-74sl.wrl and README.md of the FR65 data set."""
    paths = write_fr65(out)
    summary = seam_summary(block_joints())
    for _name, path in paths.items():
        typer.echo(f"wrote {path} ({path.stat().st_size} bytes)")
    for kind, (n, length) in summary.items():
        typer.echo(f"  {kind:17s} {n:4d} welds {length:10.1f} mm")


if __name__ == "__main__":
    typer.run(main)
