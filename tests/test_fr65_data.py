"""The committed FR65 data set (data/fr65): TRIBON file, VRML plates, reproducibility.

The .wld is checked with a small parser written here (independent of olp_tribon), arc
lengths with the inscribed-angle formula (not olp_core.geometry.arcs), and the weld points
against the VRML plates with python-fcl distances.
"""

from __future__ import annotations

import math
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "data" / "fr65"
WLD = DATA / "FR65-74sl.wld"
WRL = DATA / "FR65-74sl.wrl"
GENERATOR = REPO / "tools" / "make_fr65.py"

PLATE_X, PLATE_Y, PLATE_T, MAX_H = 7200.0, 3000.0, 16.0, 800.0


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
    v = [float(c) for c in text.split(",")]
    assert len(v) == 3, text
    return np.array(v)


def parse_wld(text: str) -> tuple[dict[str, tuple[str, str, float, float]], list[W]]:
    joints: dict[str, tuple[str, str, float, float]] = {}
    welds: list[W] = []
    joint = None
    in_seg = False
    for raw in text.splitlines():
        s = raw.strip()
        if m := re.fullmatch(r"(J-\d+);\s*([^;]+);\s*([^;]+);\s*([\d.]+);\s*([\d.]+);", s):
            joint = m[1]
            joints[joint] = (m[2], m[3], float(m[4]), float(m[5]))
        elif m := re.fullmatch(r"(W-\d+);([A-Z]+);([-\d.]+),([-\d.]+),([-\d.]+);([\d.]+);(\d+);([\d.]+);", s):
            welds.append(W(m[1], joint, m[2], (float(m[3]), float(m[4]), float(m[5])), float(m[6]), int(m[7]),
                           float(m[8]), []))
        elif s == "BEGIN_SEGMENT":
            in_seg = True
        elif s == "END_SEGMENT":
            in_seg = False
        elif in_seg:
            m = re.fullmatch(r"(\S+); (\S+) (\S+);", s)
            assert m, f"bad segment line {s!r}"
            mid = _pt(m[2])
            welds[-1].segments.append((_pt(m[1]), None if not mid.any() else mid, _pt(m[3])))
    return joints, welds


def arc_length_mm(a: np.ndarray, m: np.ndarray, b: np.ndarray) -> float:
    """Arc a -> m -> b: the inscribed angle at m is theta, R = |ab| / (2 sin theta), and the
    arc through m spans 2 pi - 2 theta."""
    u, v = a - m, b - m
    theta = math.acos(float(np.dot(u, v) / (np.linalg.norm(u) * np.linalg.norm(v))))
    radius = float(np.linalg.norm(b - a)) / (2.0 * math.sin(theta))
    return radius * (2.0 * math.pi - 2.0 * theta)


def arc_radius_mm(a, m, b) -> float:
    u, v = a - m, b - m
    theta = math.acos(float(np.dot(u, v) / (np.linalg.norm(u) * np.linalg.norm(v))))
    return float(np.linalg.norm(b - a)) / (2.0 * math.sin(theta))


def seg_length(seg) -> float:
    a, m, b = seg
    return float(np.linalg.norm(b - a)) if m is None else arc_length_mm(a, m, b)


@pytest.fixture(scope="module")
def wld():
    return parse_wld(WLD.read_text(encoding="utf-8"))


def test_arc_formula_on_known_arcs():
    # quarter circle R 35 and half circle R 260 (hand values pi R / 2, pi R)
    q = arc_length_mm(np.array([35.0, 0, 0]), np.array([35 * math.sqrt(0.5)] * 2 + [0.0]), np.array([0.0, 35, 0]))
    assert q == pytest.approx(math.pi * 35 / 2, abs=1e-9)
    h = arc_length_mm(np.array([0.0, -260, 0]), np.array([0.0, 0, 260]), np.array([0.0, 260, 0]))
    assert h == pytest.approx(math.pi * 260, abs=1e-9)
    # a 270 deg arc: start (R,0), mid (-R,0) ... end (0,-R)
    big = arc_length_mm(np.array([10.0, 0, 0]), np.array([-10.0, 0, 0]), np.array([0.0, -10, 0]))
    assert big == pytest.approx(1.5 * math.pi * 10, abs=1e-9)


def test_header_and_weld_count(wld):
    text = WLD.read_text(encoding="utf-8")
    lines = text.splitlines()
    assert lines[:3] == ["BEGIN_INFO", "'FR65-74sl';", "BASE 0.0,0.0,0.0,0.0;"]
    assert {"INFO stage=subassembly;", "INFO frames=65-74;", "INFO block=FR65-74sl;"} <= set(lines)
    assert "COND" not in text
    joints, welds = wld
    n = sum(1 for line in lines if line.strip() == "BEGIN_WELD")
    assert n == len(welds) == 138
    assert 100 <= n <= 150
    assert len(joints) == 48
    assert len({w.id for w in welds}) == n


def test_declared_lengths_match_geometry(wld):
    _, welds = wld
    diffs = {w.id: abs(sum(seg_length(s) for s in w.segments) - w.declared) for w in welds}
    assert max(diffs.values()) <= 1.0
    # all to 0.1 mm except the two the "CAD" rounded to whole millimetres
    rounded = sorted(k for k, d in diffs.items() if d > 0.05 + 1e-9)
    assert rounded == ["W-77", "W-93"]
    assert {w.declared for w in welds if w.id in rounded} == {1634.0, 122.0}


def test_segments_chain_and_stay_on_the_block(wld):
    _, welds = wld
    for w in welds:
        for (_, _, end), (start, _, _) in zip(w.segments, w.segments[1:]):
            assert np.array_equal(end, start), w.id
        for seg in w.segments:
            for p in (q for q in seg if q is not None):
                assert 0.0 <= p[0] <= PLATE_X and 0.0 <= p[1] <= PLATE_Y, (w.id, p)
                assert -PLATE_T <= p[2] <= MAX_H, (w.id, p)


def test_torch_legs_and_passes(wld):
    joints, welds = wld
    for w in welds:
        t = np.array(w.torch)
        assert np.linalg.norm(t) == pytest.approx(1.0, abs=1e-3), w.id
        if w.position == "H":
            assert t[2] == -0.707, w.id  # 45 deg down into the fillet
        if w.position == "V" and all(s[1] is None for s in w.segments):
            assert t[2] == 0.0 and abs(t[0]) == abs(t[1]) == 0.707, w.id  # horizontal, 45 deg into the corner
        t_min = min(joints[w.joint][2:])
        assert w.leg == {10.0: 5.0, 12.0: 6.0, 14.0: 7.0}[t_min]
        assert w.passes == (2 if w.leg > 6.0 else 1)
        assert 5.0 <= w.leg <= 8.0


def kind_of(w: W) -> str:
    """The simple geometry of seed 1 §4.2 by this test's own rules."""
    arcs = [s for s in w.segments if s[1] is not None]
    closed = np.array_equal(w.segments[0][0], w.segments[-1][2])
    if closed:
        return "hole"
    if arcs and max(arc_radius_mm(*s) for s in arcs) <= 60.0:
        return "scallop"
    if arcs:
        zs = {p[2] for s in w.segments for p in s if p is not None}
        return "horizontal_curve" if len(zs) == 1 else "other"
    first = w.segments[0]
    d = first[2] - first[0]
    if abs(d[2]) > 0.9 * np.linalg.norm(d):
        return "vertical_line"
    zs = {p[2] for s in w.segments for p in (s[0], s[2])}
    return "horizontal_line" if zs == {0.0} else "other"


def test_seam_kinds(wld):
    _, welds = wld
    kinds = [kind_of(w) for w in welds]
    counts = {k: kinds.count(k) for k in set(kinds)}
    assert counts == {"horizontal_line": 74, "horizontal_curve": 4, "vertical_line": 40, "scallop": 12, "hole": 8}
    for w, k in zip(welds, kinds):
        if k == "hole":
            assert len(w.segments) >= 2 and all(s[1] is not None for s in w.segments)
            assert all(arc_radius_mm(*s) == pytest.approx(260.0, abs=0.2) for s in w.segments)
        if k == "scallop":
            lines = [s for s in w.segments if s[1] is None]
            assert lines and all(seg_length(s) < 20.0 for s in lines)
            assert all(arc_radius_mm(*s) == pytest.approx(35.0, abs=0.2) for s in w.segments if s[1] is not None)
        assert w.position == ("V" if k in ("vertical_line", "hole") else "H"), w.id
    total = sum(seg_length(s) for w in welds for s in w.segments)
    assert total == pytest.approx(89303.0, abs=0.5)


# --------------------------------------------------------------------------- the VRML plates
def parse_wrl(text: str) -> dict[str, tuple[np.ndarray, list[list[int]]]]:
    out = {}
    for m in re.finditer(r"DEF (\S+) Transform \{.*?point \[(.*?)\].*?coordIndex \[(.*?)\]", text, re.S):
        pts = np.array([[float(v) for v in p.split()] for p in m[2].split(",") if p.strip()])
        idx = [int(v) for v in m[3].replace(",", " ").split()]
        faces, cur = [], []
        for i in idx:
            if i == -1:
                faces.append(cur)
                cur = []
            else:
                cur.append(i)
        out[m[1]] = (pts, faces)
    return out


@pytest.fixture(scope="module")
def plates():
    return parse_wrl(WRL.read_text(encoding="utf-8"))


def test_vrml_has_one_def_per_part(wld, plates):
    text = WRL.read_text(encoding="utf-8")
    assert text.startswith("#VRML V2.0 utf8\n")
    joints, _ = wld
    parts = {p for a, b, _, _ in joints.values() for p in (a, b)}
    defs = re.findall(r"DEF (\S+) Transform", text)
    assert len(defs) == len(set(defs)) == 33
    assert set(defs) == parts == set(plates)
    for name, (pts, faces) in plates.items():
        assert all(len(f) >= 3 and max(f) < len(pts) for f in faces), name
    bp, _ = plates["FR65-74-BP"]
    assert len(bp) == 8 and bp.min(axis=0).tolist() == [0.0, 0.0, -16.0] and bp.max(axis=0).tolist() == [
        7200.0, 3000.0, 0.0]
    fl, _ = plates["FR68-FL"]
    assert fl.min(axis=0).tolist() == [2394.0, 150.0, 0.0] and fl.max(axis=0).tolist() == [2406.0, 2850.0, 800.0]


def test_weld_points_lie_on_their_joint_parts(wld, plates):
    """Every weld point touches both parts of its joint (within 0.5 mm); a scallop wrap runs
    on the floor and touches the plate at its ends and the web where it crosses the floor."""
    import fcl  # python-fcl, a core dependency
    objs = {}
    for name, (pts, faces) in plates.items():
        tris = np.array([(f[0], f[k], f[k + 1]) for f in faces for k in range(1, len(f) - 1)])
        bvh = fcl.BVHModel()
        bvh.beginModel(len(pts), len(tris))
        bvh.addSubModel(pts, tris)
        bvh.endModel()
        objs[name] = fcl.CollisionObject(bvh, fcl.Transform())

    def dist(p, part) -> float:
        probe = fcl.CollisionObject(fcl.Sphere(0.01), fcl.Transform(np.asarray(p, float)))
        return fcl.distance(probe, objs[part], fcl.DistanceRequest(), fcl.DistanceResult())

    joints, welds = wld
    for w in welds:
        a, b, _, _ = joints[w.joint]
        points = [p for s in w.segments for p in s if p is not None]
        if kind_of(w) == "scallop":
            assert all(dist(p, a) <= 0.5 for p in points), w.id
            assert dist(points[0], "FR65-74-BP") <= 0.5 and dist(points[-1], "FR65-74-BP") <= 0.5, w.id
            wrap = [s for s in w.segments if s[1] is None]
            assert all(dist(p, b) <= 0.5 for s in wrap for p in (s[0], s[2])), w.id
        else:
            for p in points:
                assert dist(p, a) <= 0.5 and dist(p, b) <= 0.5, (w.id, p)


# --------------------------------------------------------------------------- reproducibility
def test_generator_reproduces_committed_files(tmp_path):
    out = tmp_path / "fr65"
    subprocess.run([sys.executable, str(GENERATOR), "--out", str(out)], check=True, capture_output=True, cwd=REPO)
    for name in ("FR65-74sl.wld", "FR65-74sl.wrl", "README.md"):
        assert (out / name).read_bytes() == (DATA / name).read_bytes(), name


# --------------------------------------------------------------------------- the tribon reader
def test_tribon_reader_reads_fr65_without_warnings():
    from olp_tribon.reader import TribonReader

    reader = TribonReader(TribonReader.Options(geometry="FR65-74sl.wrl", strict_lengths=True))
    block = reader.read(WLD)
    assert reader.warnings == []
    assert block.name == "FR65-74sl"
    assert block.base == (0.0, 0.0, 0.0, 0.0)
    assert block.info["frames"] == "65-74"
    assert len(block.welds()) == 138 and len(block.joints) == 48
    assert len(block.geometry.meshes) == 33
    assert block.geometry.bounds_mm() == ((0.0, 0.0, -16.0), (7200.0, 3000.0, 800.0))
    assert sum(w.length_mm for w in block.welds()) == pytest.approx(89303.0, abs=0.5)
