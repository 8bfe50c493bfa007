"""The committed DECK data set (data/deck): TRIBON file, STL parts, reproducibility.

The .wld is checked with a small parser written here (independent of olp_tribon), lengths
against values computed by hand from the panel's drawing (frame spacing, plate and stiffener
thicknesses, slot and collar sizes), and the weld points against the STL parts with
python-fcl distances.
"""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "data" / "deck"
WLD = DATA / "DK2-P31.wld"
STL = DATA / "DK2-P31.stl"
GENERATOR = REPO / "tools" / "make_deck.py"
FILES = ("DK2-P31.wld", "DK2-P31.stl", "README.md")

N_WELDS, N_JOINTS, N_PARTS = 176, 63, 29
TOTAL_MM = 121916.0  # sum of every weld's segments, mm


# --------------------------------------------------------------------------- a small .wld parser
@dataclass
class W:
    id: str
    joint: str
    position: str
    torch: tuple[float, float, float]
    declared: float
    passes: int
    leg: float
    segments: list[tuple[np.ndarray, np.ndarray | None, np.ndarray]]


def _pt(text: str) -> np.ndarray:
    return np.array([float(c) for c in text.split(",")])


def parse_wld(text: str) -> tuple[dict[str, tuple[str, str, float, float]], list[W]]:
    joints: dict[str, tuple[str, str, float, float]] = {}
    welds: list[W] = []
    joint, in_seg = None, False
    for raw in text.splitlines():
        s = raw.strip()
        if m := re.fullmatch(r"(J-\d+);\s*([^;]+);\s*([^;]+);\s*([\d.]+);\s*([\d.]+);", s):
            joint = m[1]
            joints[joint] = (m[2], m[3], float(m[4]), float(m[5]))
        elif m := re.fullmatch(r"(W-\d+);([A-Z]+);([-\d.]+),([-\d.]+),([-\d.]+);([\d.]+);(\d+);([\d.]+);", s):
            welds.append(W(m[1], joint, m[2], (float(m[3]), float(m[4]), float(m[5])), float(m[6]), int(m[7]),
                           float(m[8]), []))
        elif s in ("BEGIN_SEGMENT", "END_SEGMENT"):
            in_seg = s == "BEGIN_SEGMENT"
        elif in_seg:
            m = re.fullmatch(r"(\S+); (\S+) (\S+);", s)
            assert m, f"bad segment line {s!r}"
            mid = _pt(m[2])
            welds[-1].segments.append((_pt(m[1]), None if not mid.any() else mid, _pt(m[3])))
    return joints, welds


def _inscribed(a, m, b) -> tuple[float, float]:
    """Arc a -> m -> b: (radius, arc length) from the inscribed angle theta at m:
    R = |ab| / (2 sin theta), the arc through m spans 2 pi - 2 theta."""
    u, v = a - m, b - m
    theta = math.acos(float(np.dot(u, v) / (np.linalg.norm(u) * np.linalg.norm(v))))
    radius = float(np.linalg.norm(b - a)) / (2.0 * math.sin(theta))
    return radius, radius * (2.0 * math.pi - 2.0 * theta)


def seg_length(seg) -> float:
    a, m, b = seg
    return float(np.linalg.norm(b - a)) if m is None else _inscribed(a, m, b)[1]


def length(w: W) -> float:
    return sum(seg_length(s) for s in w.segments)


@pytest.fixture(scope="module")
def wld():
    return parse_wld(WLD.read_text(encoding="utf-8"))


def by_joint(wld, part_a: str, part_b: str) -> list[W]:
    joints, welds = wld
    ids = {j for j, (a, b, _, _) in joints.items() if (a, b) == (part_a, part_b)}
    assert len(ids) == 1, (part_a, part_b)
    return [w for w in welds if w.joint in ids]


# --------------------------------------------------------------------------- the file
def test_header_counts_and_declared_lengths(wld):
    lines = WLD.read_text(encoding="utf-8").splitlines()
    assert lines[:3] == ["BEGIN_INFO", "'DK2-P31';", "BASE 0.0,0.0,0.0,0.0;"]
    assert {"INFO stage=panel;", "INFO frames=112-124;", "INFO frame_spacing_mm=700.0;"} <= set(lines)
    joints, welds = wld
    assert len(welds) == sum(1 for s in lines if s.strip() == "BEGIN_WELD") == N_WELDS
    assert 80 <= N_WELDS <= 200
    assert len(joints) == N_JOINTS and len({w.id for w in welds}) == N_WELDS
    assert max(abs(length(w) - w.declared) for w in welds) <= 0.05 + 1e-9
    assert sum(length(w) for w in welds) == pytest.approx(TOTAL_MM, abs=0.5)


def kind_of(w: W) -> str:
    """The simple geometry of seed 1 §4.2 by this test's own rules."""
    arcs = [s for s in w.segments if s[1] is not None]
    if np.array_equal(w.segments[0][0], w.segments[-1][2]):
        return "hole"
    if arcs:
        return "scallop" if max(_inscribed(*s)[0] for s in arcs) <= 60.0 else "curve"
    first = w.segments[0]
    d = first[2] - first[0]
    if abs(d[2]) > 0.9 * np.linalg.norm(d):
        return "vertical_line"
    return "horizontal_line" if {p[2] for s in w.segments for p in (s[0], s[2])} == {0.0} else "other"


def test_seam_kinds_and_lengths_by_kind(wld):
    _, welds = wld
    kinds = [kind_of(w) for w in welds]
    assert {k: kinds.count(k) for k in set(kinds)} == {
        "horizontal_line": 113, "vertical_line": 45, "scallop": 16, "hole": 2}
    total = {k: sum(length(w) for w, kk in zip(welds, kinds) if kk == k) for k in set(kinds)}
    # holes: two full circles R 160
    assert total["hole"] == pytest.approx(2 * 2 * math.pi * 160.0, abs=0.2)
    # scallops: 2 x 60 deg arcs R 35 + the stiffener's thickness; 10 on the longitudinals (10 mm),
    # 2 on each web frame (12, 12, 14 mm); the file's points are to 0.1 mm, so each arc is
    # within 0.03 mm of pi R / 3
    box = 2 * (math.pi * 35.0 / 3.0)
    assert total["scallop"] == pytest.approx(16 * box + 10 * 10.0 + 2 * (12 + 12 + 14), abs=32 * 0.03)
    # vertical: 30 web-to-longitudinal (200), 9 collar (150), 6 bracket edges (365 + 12 + 365)
    assert total["vertical_line"] == pytest.approx(30 * 200 + 9 * 150 + 6 * 742, abs=0.1)
    for w, k in zip(welds, kinds):
        if k == "scallop":
            assert all(_inscribed(*s)[0] == pytest.approx(35.0, abs=0.1) for s in w.segments if s[1] is not None)
            assert [s[1] is None for s in w.segments] == [False, True, False], w.id
        if k == "hole":
            assert all(_inscribed(*s)[0] == pytest.approx(160.0, abs=0.1) for s in w.segments)


def test_longitudinal_fillets_are_the_bays_between_webs_collars_and_the_butt(wld):
    # L1 on the forward plate PL1: flat side (a) 0 .. 1394 (FR114 web 12 mm at x 1400),
    # 1406 .. 4194 (a full bay: 2800 - 12), 4206 .. 5565 (up to the butt scallop R 35 at 5600);
    # bulb side (b) behind the collars (10 mm on the web's +x face): 1416 .. 4194 = 2800 - 12 - 10
    fore = [w for w in by_joint(wld, "PL1", "L1") if kind_of(w) == "horizontal_line"]
    flat = [length(w) for w in fore if w.torch[1] > 0]
    bulb = [length(w) for w in fore if w.torch[1] < 0]
    assert flat == pytest.approx([1394.0, 2800.0 - 12.0, 5600.0 - 35.0 - 4206.0])
    assert bulb == pytest.approx([1394.0, 2800.0 - 12.0 - 10.0, 5600.0 - 35.0 - 4216.0])
    # L2 has no collars: both sides the same; aft of the butt the FR122 web is 14 mm (x 7000)
    aft = [length(w) for w in by_joint(wld, "PL3", "L2") if kind_of(w) == "horizontal_line"]
    assert aft == pytest.approx([7000.0 - 7.0 - 5635.0, 8400.0 - 7007.0] * 2)
    # every longitudinal: the five bays of both sides add up to the panel length less the webs,
    # the butt scallop and (bulb side of L1, L3, L5) the collars
    pairs = {(a, b) for a, b, _, _ in wld[0].values()}
    for k in range(1, 6):
        lines = [w for p in ("PL1", "PL2", "PL3", "PL4") if (p, f"L{k}") in pairs
                 for w in by_joint(wld, p, f"L{k}") if kind_of(w) == "horizontal_line"]
        collars = 3 * 10.0 if k in (1, 3, 5) else 0.0
        assert len(lines) == 10, k
        assert sum(map(length, lines)) == pytest.approx(2 * (8400 - 38 - 70) - collars, abs=0.05), k


def test_web_frame_fillets_stop_at_slots_seam_collars_and_brackets(wld):
    # FR118 (x 4200, 12 mm): face A (-x) is continuous from 0 to 3500 except the five slots
    # (flat face to bulb face + 35: 45 mm each) and the seam scallop (70 mm)
    welds = by_joint(wld, "PL1", "FR118-WF") + by_joint(wld, "PL2", "FR118-WF")
    lines = [w for w in welds if kind_of(w) == "horizontal_line"]
    face_a = [w for w in lines if w.torch[0] > 0]
    face_b = [w for w in lines if w.torch[0] < 0]
    assert sum(map(length, face_a)) == pytest.approx(3500 - 5 * 45 - 70, abs=0.05)
    # face B also loses the collars' 45 mm beyond the slot (L1, L3, L5) and the two 12 mm brackets
    assert sum(map(length, face_b)) == pytest.approx(3500 - 5 * 45 - 70 - 3 * 45 - 2 * 12, abs=0.05)
    assert len(face_a) == 7 and len(face_b) == 9
    assert all(w.segments[0][0][0] == 4194.0 for w in face_a) and all(w.segments[0][0][0] == 4206.0 for w in face_b)


def test_torch_legs_and_passes(wld):
    joints, welds = wld
    for w in welds:
        t = np.array(w.torch)
        assert np.linalg.norm(t) == pytest.approx(1.0, abs=1e-3), w.id
        if w.position == "H":
            assert t[2] == -0.707, w.id
        else:
            assert t[2] == 0.0 and abs(t[0]) == abs(t[1]) == 0.707, w.id
        t_min = min(joints[w.joint][2:])
        assert w.leg == {10.0: 5.0, 12.0: 6.0, 14.0: 7.0}[t_min], w.id
        assert w.passes == (2 if w.leg > 6.0 else 1)
    # the 14 mm web FR122 on the 14 and 16 mm aft plates: 7 mm legs in two passes
    assert {(w.leg, w.passes) for w in by_joint(wld, "PL3", "FR122-WF")} == {(7.0, 2)}


# --------------------------------------------------------------------------- the STL parts
@pytest.fixture(scope="module")
def block():
    from olp_tribon.reader import TribonReader

    reader = TribonReader(TribonReader.Options(geometry="DK2-P31.stl", strict_lengths=True))
    out = reader.read(WLD)
    assert reader.warnings == []
    return out


def test_tribon_reader_reads_the_deck_and_its_stl(block):
    assert block.name == "DK2-P31" and block.base == (0.0, 0.0, 0.0, 0.0)
    assert block.info["frames"] == "112-124"
    assert len(block.welds()) == N_WELDS and len(block.joints) == N_JOINTS
    assert sum(w.length_mm for w in block.welds()) == pytest.approx(TOTAL_MM, abs=0.5)
    names = [m.name for m in block.geometry.meshes]
    assert len(names) == len(set(names)) == N_PARTS
    assert {p for j in block.joints for p in (j.part_a, j.part_b)} == set(names)
    assert block.geometry.bounds_mm() == ((0.0, 0.0, -16.0), (8400.0, 3500.0, 615.0))
    by_name = {m.name: np.asarray(m.vertices) for m in block.geometry.meshes}
    assert by_name["PL3"].min(axis=0).tolist() == [5600.0, 0.0, -16.0]
    assert by_name["FR122-WF"].min(axis=0).tolist() == [6925.0, 0.0, 0.0]  # face flat 150 wide
    assert by_name["L2"].max(axis=0).tolist() == [8400.0, 1079.0, 200.0]  # bulb 24 past the 10 mm web


def test_stl_is_ascii_one_solid_per_part_and_small():
    text = STL.read_text(encoding="ascii")
    solids = re.findall(r"^solid (\S+)$", text, re.M)
    assert len(solids) == N_PARTS and solids[:5] == ["PL1", "PL2", "PL3", "PL4", "L1"]
    assert STL.stat().st_size < 1_000_000


def test_weld_points_lie_on_their_joint_parts(wld, block):
    """Every weld point touches both parts of its joint (within 0.5 mm); a scallop's boxing runs
    on the stiffener and touches the plate at its ends."""
    import fcl  # python-fcl, a core dependency

    objs = {}
    for m in block.geometry.meshes:
        bvh = fcl.BVHModel()
        bvh.beginModel(len(m.vertices), len(m.faces))
        bvh.addSubModel(np.asarray(m.vertices, float), np.asarray(m.faces, int))
        bvh.endModel()
        objs[m.name] = fcl.CollisionObject(bvh, fcl.Transform())

    def dist(p, part) -> float:
        probe = fcl.CollisionObject(fcl.Sphere(0.01), fcl.Transform(np.asarray(p, float)))
        return fcl.distance(probe, objs[part], fcl.DistanceRequest(), fcl.DistanceResult())

    joints, welds = wld
    for w in welds:
        a, b, _, _ = joints[w.joint]
        points = [p for s in w.segments for p in s if p is not None]
        if kind_of(w) == "scallop":
            assert all(dist(p, b) <= 0.5 for p in points), w.id
            assert dist(points[0], a) <= 0.5 and dist(points[-1], a) <= 0.5, w.id
            # up the scallop, off the plate: the arc mid points at 30 deg are 35 sin 30 = 17.5 mm high
            assert min(dist(p, a) for p in points[1:-1]) == pytest.approx(17.5, abs=0.05), w.id
        else:
            for p in points:
                assert dist(p, a) <= 0.5 and dist(p, b) <= 0.5, (w.id, p)


# --------------------------------------------------------------------------- the classifier on it
@pytest.fixture(scope="module")
def seams(block):
    """The job's classify stage: simple-geometry with its default options, the job's cell, one
    seam per weld (the split at the zone borders left out: see the next test)."""
    from olp_core.classify.simple_geometry import SimpleGeometryClassifier
    from olp_core.context import StageContext
    from olp_core.jobs import load_job

    cell = load_job(REPO / "jobs" / "deck.yaml").job.cell
    clf = SimpleGeometryClassifier(SimpleGeometryClassifier.Options(split_at_zones=False))
    return clf.classify(block, StageContext(cell=cell, out_dir=REPO / "nonexistent")).seams


def test_the_longitudinals_crossing_a_zone_border_are_split_there(block, seams):
    """With the default options the 20 straight welds that cross a border between two robots'
    zones (x = 3400 and 5800 mm) become one pass per zone, their lengths summing to the weld's."""
    from olp_core.classify.simple_geometry import SimpleGeometryClassifier
    from olp_core.context import StageContext
    from olp_core.jobs import load_job

    cell = load_job(REPO / "jobs" / "deck.yaml").job.cell
    split = SimpleGeometryClassifier(SimpleGeometryClassifier.Options()).classify(
        block, StageContext(cell=cell, out_dir=REPO / "nonexistent")).seams
    parts = [s for s in split if "/" in s.id]
    whole = {s.id: s for s in seams}
    assert len(split) == 196 and len(parts) == 40 and len({p.id.split("/")[0] for p in parts}) == 20
    for sid in {p.id.split("/")[0] for p in parts}:
        mine = [p for p in parts if p.id.split("/")[0] == sid]
        assert sum(p.length_mm for p in mine) == pytest.approx(whole[sid].length_mm, abs=0.01)
        # each part lies in one zone: its ends on one side of a border, or on it
        for p in mine:
            xs = sorted((p.points[0].position[0], p.points[-1].position[0]))
            assert not any(xs[0] < b < xs[1] for b in (3400.0, 5800.0))


def test_classifier_counts_match_the_files_own_kinds(wld, seams):
    """simple-geometry gives every weld a class, and the same one this test's rules give from the
    file: 113 horizontal lines, 45 vertical lines, 16 scallops, 2 holes, no horizontal curve."""
    joints, welds = wld
    assert [s.id for s in seams] == [w.id for w in welds]
    names = {"horizontal_line": "horizontal_line", "vertical_line": "vertical_line", "scallop": "scallop",
             "hole": "hole", "curve": "horizontal_curve"}
    assert [s.geometry_class.value for s in seams] == [names[kind_of(w)] for w in welds]
    counts: dict[str, int] = {}
    for s in seams:
        counts[s.geometry_class.value] = counts.get(s.geometry_class.value, 0) + 1
    assert counts == {"horizontal_line": 113, "vertical_line": 45, "scallop": 16, "hole": 2}
    assert sum(s.length_mm for s in seams) == pytest.approx(TOTAL_MM, abs=0.5)


def test_torch_case_1_is_exactly_the_bracket_feet(wld, seams):
    """Seed 1's torch case 1 (a short segment between two long ones: the 12 mm wrap round a
    bracket's sniped toe between 365 mm legs) on the six bracket-to-plate welds, no case elsewhere."""
    joints, welds = wld
    feet = {w.id for w in welds
            if joints[w.joint][0].startswith("PL") and joints[w.joint][1].endswith(("-TB1", "-TB2"))}
    assert len(feet) == 6
    assert {s.id for s in seams if s.torch_case is not None} == feet
    assert {s.torch_case for s in seams if s.id in feet} == {1}
    assert [s.length_mm for s in seams if s.id in feet] == pytest.approx([742.0] * 6, abs=0.05)  # 365 + 12 + 365


def test_teaching_points_lie_over_the_placed_panel(seams):
    """The job places {O} at (550, -1750, 0) mm in {W}: every weld point lies inside the placed
    panel, x 550 ... 8950, y -1750 ... 1750, z 0 (the plating) ... 400 (the top of the 400 mm
    tripping brackets' weld on the web; the longitudinals' welds end at 200)."""
    pts = np.array([p.position for s in seams for p in s.points])
    assert pts.min(axis=0).tolist() == pytest.approx([550.0, -1750.0, 0.0], abs=1e-6)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    assert hi[0] <= 8950.0 + 1e-6 and hi[1] <= 1750.0 + 1e-6
    assert hi[2] == pytest.approx(400.0, abs=1e-6) and lo[2] == pytest.approx(0.0, abs=1e-6)


# --------------------------------------------------------------------------- reproducibility
def test_generator_is_deterministic_and_reproduces_committed_files(tmp_path):
    """Two runs with different string-hash seeds (a set or dict ordered by hash would show) write
    the same bytes, and those are the committed files."""
    runs = []
    for n in (1, 2):
        out = tmp_path / f"deck{n}"
        env = {**os.environ, "PYTHONHASHSEED": str(n)}
        subprocess.run([sys.executable, str(GENERATOR), "--out", str(out)], check=True, capture_output=True,
                       cwd=REPO, env=env)
        runs.append({name: (out / name).read_bytes() for name in FILES})
    assert runs[0] == runs[1]
    for name in FILES:
        assert runs[0][name] == (DATA / name).read_bytes(), name
