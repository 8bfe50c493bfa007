"""Property tests (hypothesis) of the TRIBON welding-information reader and the VRML reader:
generated valid files read back to what was written; mutated files (bytes deleted,
inserted, repeated, lines swapped, the file cut) raise only :class:`CadFileError`."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

pytest.importorskip("hypothesis")

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from olp_core.errors import CadFileError  # noqa: E402
from olp_tribon.reader import TribonReader, block_from_text  # noqa: E402
from olp_tribon.records import KEYWORDS  # noqa: E402
from olp_tribon.vrml import meshes_from_vrml_file, meshes_from_vrml_text  # noqa: E402

SETTINGS = settings(max_examples=int(os.environ.get("OLP_HYPOTHESIS_EXAMPLES", "60")), deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])
"""60 examples per property in the suite; OLP_HYPOTHESIS_EXAMPLES=5000 for a long hunt."""

NAME = st.text(alphabet="ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_.", min_size=1,
               max_size=12).filter(lambda s: s.split("-")[0].split(".")[0].upper() not in KEYWORDS
                                   and not s.upper().startswith(("BEGIN_", "END_")))
"""A name; the format's keywords (and words starting BEGIN_ or END_) start keyword lines."""
COORD = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)
POSITIVE = st.floats(min_value=0.01, max_value=1e4, allow_nan=False, allow_infinity=False)
INTERESTING = ";,' \n\t\r0123456789.-+eE" + "BEGIN_END_WELD" + "\x00\x1b\u0661\uff11\u00e9\ufeff"


@st.composite
def segment(draw):
    """``(start, mid or None, end)``: a straight segment or an arc through three points."""
    if draw(st.booleans()):
        start = tuple(draw(COORD) for _ in range(3))
        end = tuple(draw(COORD) for _ in range(3))
        return start, None, end
    c = np.array([draw(COORD) for _ in range(3)]) * 1e-2
    r = draw(st.floats(min_value=10.0, max_value=2000.0))
    a = draw(st.floats(min_value=0.3, max_value=3.0))
    pts = [tuple(float(v) for v in c + r * np.array([math.cos(t), math.sin(t), 0.0])) for t in (0.0, a / 2, a)]
    if all(v == 0.0 for v in pts[1]):
        return pts[0], None, pts[2]
    return pts[0], pts[1], pts[2]


@st.composite
def block_spec(draw):
    """A block as plain data: name, base and joints with welds and segments."""
    joints = []
    for jid in draw(st.lists(NAME, min_size=1, max_size=3, unique=True)):
        welds = []
        for wid in draw(st.lists(NAME, min_size=1, max_size=3, unique=True)):
            torch = draw(st.tuples(COORD, COORD, COORD).filter(lambda v: math.hypot(*v) > 1e-3))
            welds.append({"id": wid, "position": draw(st.sampled_from(["H", "V", "F", "OH"])), "torch": torch,
                          "declared": draw(st.none() | POSITIVE), "passes": draw(st.integers(1, 9)),
                          "segments": draw(st.lists(segment(), min_size=1, max_size=3))})
        joints.append({"id": jid, "parts": (draw(NAME), draw(NAME)), "thickness": (draw(POSITIVE), draw(POSITIVE)),
                       "welds": welds})
    base = draw(st.none() | st.tuples(COORD, COORD, COORD, st.floats(-180, 180)))
    return {"name": draw(NAME), "base": base, "joints": joints}


def num(v: float) -> str:
    return repr(float(v))


def wld_text(spec, newline: str = "\n") -> str:
    """The welding-information text of ``spec`` (numbers written with ``repr``)."""
    out = ["BEGIN_INFO", f"'{spec['name']}';"]
    if spec["base"] is not None:
        out.append("BASE " + ",".join(num(v) for v in spec["base"]) + ";")
    for j in spec["joints"]:
        out += ["BEGIN_JOINT", f"{j['id']}; {j['parts'][0]}; {j['parts'][1]}; {num(j['thickness'][0])}; "
                               f"{num(j['thickness'][1])};"]
        for w in j["welds"]:
            declared = "" if w["declared"] is None else num(w["declared"])
            out += ["BEGIN_WELD", f"{w['id']};{w['position']};{','.join(num(v) for v in w['torch'])};{declared};"
                                  f"{w['passes']};"]
            out.append("  BEGIN_SEGMENT")
            for s, m, e in w["segments"]:
                mid = "0,0,0" if m is None else ",".join(num(v) for v in m)
                out.append(f"  {','.join(num(v) for v in s)}; {mid} {','.join(num(v) for v in e)};")
            out += ["  END_SEGMENT", "END_WELD"]
        out.append("END_JOINT")
    out.append("END_INFO")
    return newline.join(out) + newline


def is_degenerate(spec) -> bool:
    """True when an arc of ``spec`` is too flat for the reader (it refuses collinear points)."""
    from olp_core.geometry.arcs import DegenerateArcError, arc_through_points

    for j in spec["joints"]:
        for w in j["welds"]:
            for s, m, e in w["segments"]:
                if m is not None:
                    try:
                        arc_through_points(s, m, e)
                    except DegenerateArcError:
                        return True
    return False


@SETTINGS
@given(block_spec(), st.sampled_from(["\n", "\r\n", "\r"]))
def test_a_generated_file_reads_back_as_written(spec, newline):
    if is_degenerate(spec):
        return
    block = block_from_text(wld_text(spec, newline), source="gen.wld")
    assert block.name == spec["name"]
    assert block.base == (None if spec["base"] is None else tuple(spec["base"]))
    assert [j.id for j in block.joints] == [j["id"] for j in spec["joints"]]
    for j, js in zip(block.joints, spec["joints"]):
        assert (j.part_a, j.part_b) == js["parts"]
        assert (j.thickness_a_mm, j.thickness_b_mm) == js["thickness"]
        assert [w.id for w in j.welds] == [w["id"] for w in js["welds"]]
        for w, ws in zip(j.welds, js["welds"]):
            n = math.sqrt(sum(v * v for v in ws["torch"]))
            assert np.allclose(w.torch, np.asarray(ws["torch"]) / n, rtol=0, atol=1e-12)
            assert w.declared_length_mm == ws["declared"] and w.passes == ws["passes"]
            assert w.position == ws["position"]
            assert [(s.start, s.mid, s.end) for s in w.segments] == [
                (tuple(s), None if m is None else tuple(m), tuple(e)) for s, m, e in ws["segments"]]
            assert math.isfinite(w.length_mm)


@st.composite
def mutated(draw, text: str) -> str:
    """``text`` with one to four edits: a slice deleted, characters inserted, a slice
    repeated, two lines swapped, or the text cut."""
    for _ in range(draw(st.integers(1, 4))):
        n = len(text)
        kind = draw(st.sampled_from(["delete", "insert", "repeat", "swap", "cut"]))
        i = draw(st.integers(0, n))
        j = draw(st.integers(i, min(n, i + 40)))
        if kind == "delete":
            text = text[:i] + text[j:]
        elif kind == "insert":
            text = text[:i] + draw(st.text(alphabet=INTERESTING, min_size=1, max_size=8)) + text[i:]
        elif kind == "repeat":
            text = text[:j] + text[i:j] * draw(st.integers(2, 5)) + text[j:]
        elif kind == "swap":
            lines = text.split("\n")
            a, b = draw(st.integers(0, len(lines) - 1)), draw(st.integers(0, len(lines) - 1))
            lines[a], lines[b] = lines[b], lines[a]
            text = "\n".join(lines)
        else:
            text = text[:i]
    return text


@SETTINGS
@given(data=st.data())
def test_a_mutated_file_raises_only_cad_file_errors(data):
    spec = data.draw(block_spec())
    text = data.draw(mutated(wld_text(spec)))
    try:
        block = block_from_text(text, source="m.wld")
    except CadFileError as exc:
        assert exc.exit_code == 2 and exc.path == "m.wld"
        assert "\n" not in str(exc)
        return
    assert all(math.isfinite(w.length_mm) for w in block.welds())


@SETTINGS
@given(data=st.data())
def test_mutated_bytes_read_from_disk_raise_only_cad_file_errors(data, tmp_path_factory):
    raw = bytearray(wld_text(data.draw(block_spec())).encode("utf-8"))
    for _ in range(data.draw(st.integers(1, 3))):
        k = data.draw(st.integers(0, len(raw)))
        raw[k:k] = data.draw(st.binary(min_size=1, max_size=4))
    f = tmp_path_factory.mktemp("wld") / "b.wld"
    f.write_bytes(bytes(raw))
    try:
        TribonReader().read(f)
    except CadFileError as exc:
        assert exc.exit_code == 2 and str(f) in str(exc)


# ------------------------------------------------------------------ VRML
@st.composite
def vrml_scene(draw):
    """VRML text of one to three Shapes, each a triangle fan in a Transform, and the
    expected vertices of each mesh (mm)."""
    shapes, expected = [], []
    for _ in range(draw(st.integers(1, 3))):
        n = draw(st.integers(3, 6))
        pts = [[draw(st.integers(-10_000, 10_000)) / 8 for _ in range(3)] for _ in range(n)]
        t = [draw(st.integers(-1000, 1000)) for _ in range(3)]
        s = draw(st.sampled_from([1, 2, 0.5]))
        index = " ".join(str(k) for k in range(n))
        point = ", ".join(" ".join(repr(v) for v in p) for p in pts)
        shapes.append(f"Transform {{ translation {t[0]} {t[1]} {t[2]} scale {s} {s} {s} children [ Shape {{ "
                      f"geometry IndexedFaceSet {{ coord Coordinate {{ point [ {point} ] }} coordIndex [ {index} -1 ] "
                      "} } ] }")
        expected.append(np.asarray(pts) * s + np.asarray(t, float))
    return "#VRML V2.0 utf8\n" + "\n".join(shapes) + "\n", expected


@SETTINGS
@given(vrml_scene())
def test_a_generated_vrml_scene_reads_back(scene):
    text, expected = scene
    meshes = meshes_from_vrml_text(text, source="g.wrl")
    assert len(meshes) == len(expected)
    for m, want in zip(meshes, expected):
        assert np.allclose(np.asarray(m.vertices), want, atol=1e-9)
        assert len(m.faces) == len(want) - 2


@SETTINGS
@given(data=st.data())
def test_a_mutated_vrml_file_raises_only_cad_file_errors(data, tmp_path_factory):
    import gzip

    text, _ = data.draw(vrml_scene())
    raw = data.draw(mutated(text)).encode("utf-8", "surrogatepass")
    if data.draw(st.booleans()):
        raw = gzip.compress(raw)
        k = data.draw(st.integers(0, len(raw)))
        raw = raw[:k] + data.draw(st.binary(max_size=4)) + raw[k + 1:]
    f = tmp_path_factory.mktemp("wrl") / ("m.wrl.gz" if raw[:2] == b"\x1f\x8b" else "m.wrl")
    f.write_bytes(raw)
    try:
        meshes = meshes_from_vrml_file(f)
    except CadFileError as exc:
        assert exc.exit_code == 2 and str(f) in str(exc)
        return
    assert all(np.isfinite(np.asarray(m.vertices)).all() for m in meshes)
