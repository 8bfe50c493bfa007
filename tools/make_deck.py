"""Generate the DECK data set: a synthetic flat deck panel between frames 112 and 124.

Writes three files (default folder ``data/deck`` of the repository)::

    DK2-P31.wld   TRIBON welding information file (seed 1 §4.1, Fig. 10 grammar, as FR65's)
    DK2-P31.stl   ASCII STL of the block's parts: one ``solid <part>`` per part, mm
    README.md     what the block is, its parts, seam counts, how to regenerate

Run ``.venv/bin/python tools/make_deck.py [--out DIR]``. There is no randomness: every run
writes byte-identical files.

The panel is built upside down on the panel line, stiffener side up. Frame {O}, millimetres:
X along the ship, x = 700 mm x (frame - 112) (frame 112 at x = 0, frame 124 at x = 8400);
Y across the ship (0 .. 3500, y = 0 at the outboard edge); Z up, with the stiffener-side
surface of the deck plating at z = 0 (the plates lie below, -t <= z <= 0, flush on top).

Its topology differs from FR65's: five bulb-flat longitudinals run the full length through
slots cut in three deeper transverse web frames (T-bars, prefabricated), the web bears on the
longitudinal's flat side, collar plates close the slots of L1, L3 and L5; the deck plating is
four plates, so each longitudinal has a scallop (mouse hole) at the plate butt and each web
frame one at the strake seam, and the fillets are boxed round them; tripping brackets stand on
the webs' aft faces; two pipe sleeves pass through the plating.

Torch vectors in the file are unit directions *from the torch toward the seam*, written with
three decimals (0.707 for 45 deg), as in ``tools/make_fr65.py``, whose weld records, mesh
extrusion and .wld writer this module imports.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import typer

sys.path.insert(0, str(Path(__file__).resolve().parent))

from make_fr65 import (  # noqa: E402 - the sibling generator, imported from this folder
    D,
    JointSpec,
    PlateMesh,
    Seg,
    WeldSpec,
    arc_ring,
    arc_xy,
    arc_yz,
    circle_ring,
    extruded_plate,
    fmt,
    line,
    p3,
    weld_length_mm,
    wld_from_joints,
)

BLOCK = "DK2-P31"
REPO = Path(__file__).resolve().parents[1]
DEFAULT_OUT = REPO / "data" / "deck"

# ----------------------------------------------------------------------------- dimensions (mm)
FIRST_FRAME, LAST_FRAME, FRAME_SPACING = 112, 124, 700.0
PANEL_X, PANEL_Y = 8400.0, 3500.0
BUTT_X = 5600.0  # plate butt at FR120
SEAM_Y = 1400.0  # strake seam between L2 and L3
#: deck plates: name -> (x0, x1, y0, y1, thickness)
PLATES = {
    "PL1": (0.0, BUTT_X, 0.0, SEAM_Y, 14.0),
    "PL2": (0.0, BUTT_X, SEAM_Y, PANEL_Y, 12.0),
    "PL3": (BUTT_X, PANEL_X, 0.0, SEAM_Y, 16.0),
    "PL4": (BUTT_X, PANEL_X, SEAM_Y, PANEL_Y, 14.0),
}

LONG_Y = (350.0, 1050.0, 1750.0, 2450.0, 3150.0)  # longitudinals L1..L5, web centre planes, 700 spacing
LONG_TW, LONG_H = 10.0, 200.0  # bulb flat HP 200x10
BULB_TOE_Z, BULB_W = 160.0, 24.0  # bulb starts at z = 160 on the web, projects 24 mm on +y

WEB_FRAMES = (114, 118, 122)  # transverse web frames every fourth frame (2800 mm)
WEB_T = {114: 12.0, 118: 12.0, 122: 14.0}
WEB_H, FACE_W, FACE_T = 600.0, 150.0, 15.0  # T 600 x t / 150 x 15, face flat welded in the shop
SLOT_CLEAR, SLOT_TOP, SLOT_CORNER_R = 35.0, 235.0, 15.0  # slot: bulb face + 35, 235 high, top corner R 15
SCALLOP_R, BOX_DEG = 35.0, 60.0  # weld scallop R 35 over a plate weld; boxing runs 60 deg up its edge

COLLAR_LONGS = (1, 3, 5)  # longitudinals whose slots are closed by a collar (on the web's +x face)
COLLAR_T, COLLAR_W, COLLAR_H = 10.0, 80.0, 270.0  # from the bulb face 80 mm along y, 270 high
COLLAR_NOTCH_Y, COLLAR_NOTCH_Z = 27.0, 157.0  # cut-out round the bulb
COLLAR_WELD_Z = 150.0  # collar-to-web fillet ends 10 mm under the bulb toe

BRACKET_Y = (700.0, 2800.0)  # tripping brackets on every web's +x face, mid-bay L1-L2 and L4-L5
BRACKET_T, BRACKET_FOOT, BRACKET_H, BRACKET_SNIPE = 12.0, 400.0, 400.0, 20.0

SLEEVES = {"PS1": (2800.0, 2100.0), "PS2": (6300.0, 712.0)}  # pipe sleeves (centre x, y) through the plating
SLEEVE_R, SLEEVE_T, SLEEVE_H = 160.0, 10.0, 150.0


def frame_x(frame: int) -> float:
    """X of a frame in {O}, mm."""
    return (frame - FIRST_FRAME) * FRAME_SPACING


def web_name(frame: int) -> str:
    return f"FR{frame}-WF"


def long_name(k: int) -> str:
    return f"L{k}"


def plate_at(x: float, y: float) -> str:
    """The deck plate under the point (x, y) mm."""
    for name, (x0, x1, y0, y1, _) in PLATES.items():
        if x0 <= x < x1 and y0 <= y < y1:
            return name
    raise ValueError(f"({x}, {y}) is off the panel")


def plate_t(name: str) -> float:
    return PLATES[name][4]


def arc_xz(y: float, cx: float, cz: float, r: float, a0_deg: float, a1_deg: float) -> Seg:
    """Arc in the plane y = const, centre (cx, cz), from angle a0 to a1 (deg, from +x toward +z)."""

    def pt(a: float):
        t = math.radians(a)
        return p3(cx + r * math.cos(t), y, cz + r * math.sin(t))

    return Seg(pt(a0_deg), pt(a1_deg), pt(0.5 * (a0_deg + a1_deg)))


def split_runs(lo: float, hi: float, gaps: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The pieces of [lo, hi] (mm) outside the sorted, disjoint ``gaps``."""
    out, at = [], lo
    for g0, g1 in sorted(gaps):
        if g0 > at:
            out.append((at, g0))
        at = max(at, g1)
    if hi > at:
        out.append((at, hi))
    return out


# ----------------------------------------------------------------------------- welds and joints
def long_gaps(k: int, side: str) -> list[tuple[float, float]]:
    """Where the fillet of Lk's ``side`` face ("a" flat -y, "b" bulb +y) stops (x ranges, mm):
    the web frames (and the collars behind them on the bulb side) and the butt scallop."""
    gaps = [(BUTT_X - SCALLOP_R, BUTT_X + SCALLOP_R)]
    for f in WEB_FRAMES:
        x, t = frame_x(f), WEB_T[f]
        extra = COLLAR_T if side == "b" and k in COLLAR_LONGS else 0.0
        gaps.append((x - t / 2, x + t / 2 + extra))
    return gaps


def long_joints() -> list[JointSpec]:
    """Longitudinal-to-plate double fillets bay by bay, and the boxing round the butt scallop."""
    joints = []
    for k, yl in enumerate(LONG_Y, start=1):
        ya, yb = yl - LONG_TW / 2, yl + LONG_TW / 2
        fore, aft = plate_at(0.0, yl), plate_at(PANEL_X - 1.0, yl)
        by_plate = {p: JointSpec(p, long_name(k), plate_t(p), LONG_TW) for p in (fore, aft)}
        for side, y, torch in (("a", ya, (0.0, D, -D)), ("b", yb, (0.0, -D, -D))):
            for n, (x0, x1) in enumerate(split_runs(0.0, PANEL_X, long_gaps(k, side)), start=1):
                by_plate[plate_at(x0, yl)].welds.append(WeldSpec(
                    f"L{k}{side}-{n}", "horizontal_line", "H", torch, [line((x0, y, 0.0), (x1, y, 0.0))]))
        # boxing round the mouse hole at the butt: up the scallop edge on the flat face, across
        # the web, back down on the bulb face; one weld on each side of the butt
        top = 180.0 - BOX_DEG
        fwd = arc_xz(ya, BUTT_X, 0.0, SCALLOP_R, 180.0, top)
        back = arc_xz(yb, BUTT_X, 0.0, SCALLOP_R, top, 180.0)
        by_plate[fore].welds.append(WeldSpec(f"L{k}-BS-F", "scallop", "H", (0.0, D, -D),
                                             [fwd, line(fwd.end, back.start), back]))
        fwd = arc_xz(ya, BUTT_X, 0.0, SCALLOP_R, 0.0, BOX_DEG)
        back = arc_xz(yb, BUTT_X, 0.0, SCALLOP_R, BOX_DEG, 0.0)
        by_plate[aft].welds.append(WeldSpec(f"L{k}-BS-A", "scallop", "H", (0.0, D, -D),
                                            [fwd, line(fwd.end, back.start), back]))
        joints += [by_plate[fore], by_plate[aft]]
    return joints


def web_gaps(frame: int, face: str) -> list[tuple[float, float]]:
    """Where the web-to-plate fillet of one face ("A" -x, "B" +x) stops (y ranges, mm): the
    slots, the seam scallop and, on face B, the collars and the tripping brackets."""
    gaps = [(SEAM_Y - SCALLOP_R, SEAM_Y + SCALLOP_R)]
    for k, yl in enumerate(LONG_Y, start=1):
        yb = yl + LONG_TW / 2
        wide = COLLAR_W if face == "B" and k in COLLAR_LONGS else SLOT_CLEAR
        gaps.append((yl - LONG_TW / 2, yb + wide))
    if face == "B":
        gaps += [(y - BRACKET_T / 2, y + BRACKET_T / 2) for y in BRACKET_Y]
    return gaps


def web_joints(frame: int) -> list[JointSpec]:
    """One web frame: fillets to the plates (both faces, between the slots), boxing round the
    seam scallop, vertical fillets to each longitudinal's flat face (both faces), collars."""
    x, t = frame_x(frame), WEB_T[frame]
    xa, xb = x - t / 2, x + t / 2
    wf = web_name(frame)
    inboard, outboard = plate_at(x, 0.0), plate_at(x, PANEL_Y - 1.0)
    by_plate = {p: JointSpec(p, wf, plate_t(p), t) for p in (inboard, outboard)}
    for face, xf, torch in (("A", xa, (D, 0.0, -D)), ("B", xb, (-D, 0.0, -D))):
        for n, (y0, y1) in enumerate(split_runs(0.0, PANEL_Y, web_gaps(frame, face)), start=1):
            by_plate[plate_at(x, y0)].welds.append(WeldSpec(
                f"{wf}-{face}{n}", "horizontal_line", "H", torch, [line((xf, y0, 0.0), (xf, y1, 0.0))]))
    top = 180.0 - BOX_DEG
    fwd = arc_yz(xa, SEAM_Y, 0.0, SCALLOP_R, 180.0, top)
    back = arc_yz(xb, SEAM_Y, 0.0, SCALLOP_R, top, 180.0)
    by_plate[inboard].welds.append(WeldSpec(f"{wf}-SS-O", "scallop", "H", (D, 0.0, -D),
                                            [fwd, line(fwd.end, back.start), back]))
    fwd = arc_yz(xa, SEAM_Y, 0.0, SCALLOP_R, 0.0, BOX_DEG)
    back = arc_yz(xb, SEAM_Y, 0.0, SCALLOP_R, BOX_DEG, 0.0)
    by_plate[outboard].welds.append(WeldSpec(f"{wf}-SS-I", "scallop", "H", (D, 0.0, -D),
                                             [fwd, line(fwd.end, back.start), back]))
    out = [by_plate[inboard], by_plate[outboard]]
    for k, yl in enumerate(LONG_Y, start=1):
        ya = yl - LONG_TW / 2
        jl = JointSpec(wf, long_name(k), t, LONG_TW)
        jl.welds.append(WeldSpec(f"{wf}-L{k}-VA", "vertical_line", "V", (D, D, 0.0),
                                 [line((xa, ya, 0.0), (xa, ya, LONG_H))]))
        jl.welds.append(WeldSpec(f"{wf}-L{k}-VB", "vertical_line", "V", (-D, D, 0.0),
                                 [line((xb, ya, 0.0), (xb, ya, LONG_H))]))
        out.append(jl)
    for k in COLLAR_LONGS:
        yb = LONG_Y[k - 1] + LONG_TW / 2
        xc = xb + COLLAR_T  # the collar's outer face
        collar = f"FR{frame}-CL{k}"
        jv = JointSpec(collar, long_name(k), COLLAR_T, LONG_TW)
        jv.welds.append(WeldSpec(f"{collar}-V", "vertical_line", "V", (-D, -D, 0.0),
                                 [line((xc, yb, 0.0), (xc, yb, COLLAR_WELD_Z))]))
        plate = plate_at(x, yb)
        jp = JointSpec(plate, collar, plate_t(plate), COLLAR_T)
        jp.welds.append(WeldSpec(f"{collar}-F", "horizontal_line", "H", (-D, 0.0, -D),
                                 [line((xc, yb, 0.0), (xc, yb + COLLAR_W, 0.0))]))
        out += [jv, jp]
    return out


def bracket_joints(frame: int, n: int) -> list[JointSpec]:
    """Tripping bracket n on the web's +x face: foot to the plate wrapped round the toe, edge to
    the web wrapped round the upper toe (across the 12 mm thickness each)."""
    xf = frame_x(frame) + WEB_T[frame] / 2
    y = BRACKET_Y[n - 1]
    ya, yb = y - BRACKET_T / 2, y + BRACKET_T / 2
    heel, toe = xf + SCALLOP_R, xf + BRACKET_FOOT
    br = f"FR{frame}-TB{n}"
    plate = plate_at(xf, y)
    jp = JointSpec(plate, br, plate_t(plate), BRACKET_T)
    jp.welds.append(WeldSpec(f"{br}-foot", "horizontal_line", "H", (0.0, D, -D), [
        line((heel, ya, 0.0), (toe, ya, 0.0)), line((toe, ya, 0.0), (toe, yb, 0.0)),
        line((toe, yb, 0.0), (heel, yb, 0.0))]))
    jw = JointSpec(br, web_name(frame), BRACKET_T, WEB_T[frame])
    jw.welds.append(WeldSpec(f"{br}-web", "vertical_line", "V", (-D, D, 0.0), [
        line((xf, ya, SCALLOP_R), (xf, ya, BRACKET_H)), line((xf, ya, BRACKET_H), (xf, yb, BRACKET_H)),
        line((xf, yb, BRACKET_H), (xf, yb, SCALLOP_R))]))
    return [jp, jw]


def sleeve_joint(name: str) -> JointSpec:
    """A pipe sleeve's fillet all round on the plate: two half circles R 160, torch toward the
    sleeve and 45 deg down at the start (+x side)."""
    cx, cy = SLEEVES[name]
    plate = plate_at(cx, cy)
    j = JointSpec(plate, name, plate_t(plate), SLEEVE_T)
    j.welds.append(WeldSpec(name, "hole", "H", (-D, 0.0, -D), [
        arc_xy(0.0, cx, cy, SLEEVE_R, 0.0, 180.0), arc_xy(0.0, cx, cy, SLEEVE_R, 180.0, 360.0)]))
    return j


def block_joints() -> list[JointSpec]:
    """All joints in the order the panel is composed: longitudinals, web frames with their
    collars, tripping brackets, pipe sleeves."""
    joints = long_joints()
    for f in WEB_FRAMES:
        joints += web_joints(f)
    for f in WEB_FRAMES:
        for n in range(1, len(BRACKET_Y) + 1):
            joints += bracket_joints(f, n)
    joints += [sleeve_joint(s) for s in SLEEVES]
    return joints


def wld_text(joints: list[JointSpec]) -> str:
    """The TRIBON welding information file for ``joints`` (declared lengths to 0.1 mm)."""
    header = ["BEGIN_INFO", f"'{BLOCK}';", "BASE 0.0,0.0,0.0,0.0;", "INFO ship=H2105;", f"INFO block={BLOCK};",
              "INFO stage=panel;", f"INFO frames={FIRST_FRAME}-{LAST_FRAME};",
              f"INFO frame_spacing_mm={FRAME_SPACING:.1f};",
              "INFO description=deck_panel_with_longitudinals_and_web_frames;", "INFO units=mm;"]
    return wld_from_joints(header, joints, lambda w: round(weld_length_mm(w), 1))


# ----------------------------------------------------------------------------- part meshes
YZ = dict(origin=(0.0, 0.0, 0.0), eu=(0.0, 1.0, 0.0), ev=(0.0, 0.0, 1.0))  # u = y, v = z, w = x
XY = dict(origin=(0.0, 0.0, 0.0), eu=(1.0, 0.0, 0.0), ev=(0.0, 1.0, 0.0))  # u = x, v = y, w = z
XZ = dict(origin=(0.0, 0.0, 0.0), eu=(1.0, 0.0, 0.0), ev=(0.0, 0.0, 1.0))  # u = x, v = z, w = -y


def merged(name: str, meshes: list[PlateMesh]) -> PlateMesh:
    """One part made of several extrusions (vertices and faces concatenated)."""
    verts, faces = [], []
    for m in meshes:
        faces += [tuple(i + len(verts) for i in f) for f in m.faces]
        verts += m.vertices
    return PlateMesh(name, verts, faces)


def deck_plate_mesh(name: str) -> PlateMesh:
    x0, x1, y0, y1, t = PLATES[name]
    return extruded_plate(name, [(x0, y0), (x1, y0), (x1, y1), (x0, y1)], [], w0=-t, w1=0.0, **XY)


def long_mesh(k: int) -> PlateMesh:
    """HP 200x10: the web (with the butt scallop) in the plane y = yl, plus the bulb on +y."""
    yl, h = LONG_Y[k - 1], LONG_TW / 2
    web = [(0.0, 0.0), *arc_ring(BUTT_X, 0.0, SCALLOP_R, 180.0, 0.0, 8), (PANEL_X, 0.0), (PANEL_X, LONG_H),
           (0.0, LONG_H)]
    web_mesh = extruded_plate(long_name(k), web, [], w0=-(yl + h), w1=-(yl - h), **XZ)
    bulb = [(yl + h, BULB_TOE_Z), (yl + h + BULB_W, BULB_TOE_Z + 10.0), (yl + h + BULB_W, LONG_H - 5.0),
            (yl + h + BULB_W - 5.0, LONG_H), (yl + h, LONG_H)]
    return merged(long_name(k), [web_mesh, extruded_plate("bulb", bulb, [], w0=0.0, w1=PANEL_X, **YZ)])


def web_outline() -> list[tuple[float, float]]:
    """A web frame's outline in (y, z), CCW: a slot at each longitudinal, the seam scallop."""
    out = [(0.0, 0.0)]
    cuts = [("seam", SEAM_Y)] + [("slot", yl) for yl in LONG_Y]
    for kind, y in sorted(cuts, key=lambda c: c[1]):
        if kind == "seam":
            out += arc_ring(y, 0.0, SCALLOP_R, 180.0, 0.0, 8)
            continue
        ya, ys = y - LONG_TW / 2, y + LONG_TW / 2 + SLOT_CLEAR
        out += [(ya, 0.0), (ya, SLOT_TOP), (ys - SLOT_CORNER_R, SLOT_TOP)]
        out += arc_ring(ys - SLOT_CORNER_R, SLOT_TOP - SLOT_CORNER_R, SLOT_CORNER_R, 90.0, 0.0, 4)[1:]
        out.append((ys, 0.0))
    return out + [(PANEL_Y, 0.0), (PANEL_Y, WEB_H), (0.0, WEB_H)]


def web_mesh(frame: int) -> PlateMesh:
    """T-bar web frame: the slotted web plus its face flat (one prefabricated part)."""
    x, t = frame_x(frame), WEB_T[frame]
    web = extruded_plate(web_name(frame), web_outline(), [], w0=x - t / 2, w1=x + t / 2, **YZ)
    face = [(0.0, WEB_H), (PANEL_Y, WEB_H), (PANEL_Y, WEB_H + FACE_T), (0.0, WEB_H + FACE_T)]
    flat = extruded_plate("face", face, [], w0=x - FACE_W / 2, w1=x + FACE_W / 2, **YZ)
    return merged(web_name(frame), [web, flat])


def collar_mesh(frame: int, k: int) -> PlateMesh:
    """Collar on the web's +x face closing the slot of Lk on the bulb side, notched round the bulb."""
    x0 = frame_x(frame) + WEB_T[frame] / 2
    yb = LONG_Y[k - 1] + LONG_TW / 2
    outline = [(yb, 0.0), (yb + COLLAR_W, 0.0), (yb + COLLAR_W, COLLAR_H), (yb + COLLAR_NOTCH_Y, COLLAR_H),
               (yb + COLLAR_NOTCH_Y, COLLAR_NOTCH_Z), (yb, COLLAR_NOTCH_Z)]
    return extruded_plate(f"FR{frame}-CL{k}", outline, [], w0=x0, w1=x0 + COLLAR_T, **YZ)


def bracket_mesh(frame: int, n: int) -> PlateMesh:
    """Triangular tripping bracket 400 x 400 x 12, heel scallop R 35, toes sniped 20."""
    xf = frame_x(frame) + WEB_T[frame] / 2
    y = BRACKET_Y[n - 1]
    outline = [*arc_ring(xf, 0.0, SCALLOP_R, 0.0, 90.0, 6), (xf, BRACKET_H), (xf + BRACKET_SNIPE, BRACKET_H),
               (xf + BRACKET_FOOT, BRACKET_SNIPE), (xf + BRACKET_FOOT, 0.0)]
    return extruded_plate(f"FR{frame}-TB{n}", outline, [], w0=-(y + BRACKET_T / 2), w1=-(y - BRACKET_T / 2), **XZ)


def sleeve_mesh(name: str) -> PlateMesh:
    cx, cy = SLEEVES[name]
    return extruded_plate(name, circle_ring(cx, cy, SLEEVE_R), [circle_ring(cx, cy, SLEEVE_R - SLEEVE_T)],
                          w0=0.0, w1=SLEEVE_H, **XY)


def block_meshes() -> list[PlateMesh]:
    """Every part of the block: plates, longitudinals, web frames, collars, brackets, sleeves."""
    meshes = [deck_plate_mesh(p) for p in PLATES] + [long_mesh(k) for k in range(1, len(LONG_Y) + 1)]
    for f in WEB_FRAMES:
        meshes.append(web_mesh(f))
        meshes += [collar_mesh(f, k) for k in COLLAR_LONGS]
    meshes += [bracket_mesh(f, n) for f in WEB_FRAMES for n in range(1, len(BRACKET_Y) + 1)]
    return meshes + [sleeve_mesh(s) for s in SLEEVES]


def stl_number(v: float) -> str:
    """A coordinate or normal component: at most 4 decimals, no trailing zeros, no negative zero."""
    text = f"{round(v, 4):.4f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def stl_text(meshes: list[PlateMesh]) -> str:
    """ASCII STL, one ``solid <part>`` per mesh (trimesh reads each as a named geometry);
    quads are split into two triangles; vertices to 0.1 mm."""
    out = []
    for m in meshes:
        verts = [tuple(float(fmt(c)) for c in v) for v in m.vertices]
        out.append(f"solid {m.name}")
        for f in m.faces:
            for k in range(1, len(f) - 1):
                a, b, c = verts[f[0]], verts[f[k]], verts[f[k + 1]]
                u = [b[i] - a[i] for i in range(3)]
                w = [c[i] - a[i] for i in range(3)]
                n = (u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0])
                norm = math.sqrt(sum(x * x for x in n))
                if norm < 1e-9:
                    continue  # a sliver of a bridge: no area
                out.append("facet normal " + " ".join(stl_number(x / norm) for x in n))
                out.append("outer loop")
                out += ["vertex " + " ".join(stl_number(x) for x in p) for p in (a, b, c)]
                out.append("endloop")
                out.append("endfacet")
        out.append(f"endsolid {m.name}")
    return "\n".join(out) + "\n"


# ----------------------------------------------------------------------------- README and CLI
KIND_TITLES = {
    "horizontal_line": "horizontal lines (H)",
    "vertical_line": "vertical lines (V)",
    "scallop": "scallops (H)",
    "hole": "holes (H)",
}


def seam_summary(joints: list[JointSpec]) -> dict[str, tuple[int, float]]:
    """Per kind: number of welds and their total geometric length (mm)."""
    out: dict[str, tuple[int, float]] = {k: (0, 0.0) for k in KIND_TITLES}
    for j in joints:
        for w in j.welds:
            n, length = out[w.kind]
            out[w.kind] = (n + 1, length + weld_length_mm(w))
    return out


README_TEMPLATE = (Path(__file__).resolve().parent / "deck_readme.md.in")


def readme_text(joints: list[JointSpec], meshes: list[PlateMesh], stl_triangles: int) -> str:
    summary = seam_summary(joints)
    rows = "\n".join(f"| {KIND_TITLES[k]} | {n} | {length:.1f} |" for k, (n, length) in summary.items())
    return README_TEMPLATE.read_text(encoding="utf-8").format(
        n_parts=len(meshes), n_joints=len(joints), n_welds=sum(n for n, _ in summary.values()), kind_rows=rows,
        total_length=sum(length for _, length in summary.values()), n_triangles=stl_triangles)


def write_deck(out: Path) -> dict[str, Path]:
    """Write the three files into ``out`` (created if missing); return their paths."""
    joints = block_joints()
    meshes = block_meshes()
    stl = stl_text(meshes)
    out.mkdir(parents=True, exist_ok=True)
    files = {
        f"{BLOCK}.wld": wld_text(joints),
        f"{BLOCK}.stl": stl,
        "README.md": readme_text(joints, meshes, stl.count("\nfacet normal")),
    }
    paths = {}
    for name, text in files.items():
        path = out / name
        path.write_bytes(text.encode("utf-8"))
        paths[name] = path
    return paths


def main(out: Path = typer.Option(DEFAULT_OUT, "--out", help="output folder", file_okay=False)) -> None:
    """Write DK2-P31.wld, DK2-P31.stl and README.md of the DECK data set."""
    paths = write_deck(out)
    for path in paths.values():
        typer.echo(f"wrote {path} ({path.stat().st_size} bytes)")
    for kind, (n, length) in seam_summary(block_joints()).items():
        typer.echo(f"  {kind:17s} {n:4d} welds {length:10.1f} mm")


if __name__ == "__main__":
    typer.run(main)
