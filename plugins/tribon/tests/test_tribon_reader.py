"""The ``tribon`` CAD reader: options, warnings, geometry files, registration."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from pydantic import ValidationError

from olp_core.context import StageContext
from olp_core.domain import Cell, RobotMount
from olp_core.errors import CadFileError
from olp_tribon.reader import TribonReader

FIG10 = (Path(__file__).parent / "fixtures" / "fig10.wld").read_text()

CUBE_WRL = """#VRML V2.0 utf8
DEF plate Shape { geometry IndexedFaceSet {
  coord Coordinate { point [ 1800 -50 0, 1900 -50 0, 1900 550 0, 1800 550 0,
                             1800 -50 400, 1900 -50 400, 1900 550 400, 1800 550 400 ] }
  coordIndex [ 0 3 2 1 -1 4 5 6 7 -1 0 1 5 4 -1 1 2 6 5 -1 2 3 7 6 -1 3 0 4 7 -1 ] } }
"""


def _ctx(tmp_path):
    return StageContext(cell=Cell(robots=[RobotMount(name="r1", model="any")]), out_dir=tmp_path / "out")


def _write(tmp_path, text, name="blk.wld"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_options_defaults_and_validation():
    o = TribonReader.Options()
    assert (o.geometry, o.geometry_unit_mm, o.length_tolerance_mm, o.strict_lengths) == (None, 1.0, 1.0, False)
    with pytest.raises(ValidationError):
        TribonReader.Options(length_tolerence_mm=2)  # typo: unknown keys are errors
    with pytest.raises(ValidationError):
        TribonReader.Options(geometry_unit_mm=0)


def test_declared_length_mismatch_warns_with_file_line(tmp_path):
    p = _write(tmp_path, FIG10.replace(";525;", ";527;"))
    ctx = _ctx(tmp_path)
    reader = TribonReader()
    block = reader.read(p, ctx)
    msg = (f"{p}:6:27: weld 'W-1' of joint 'J-1' declares 527 mm but its segments measure 525.000 mm "
           "(-2.000 mm, tolerance 1 mm)")
    assert reader.warnings == [msg]
    assert ctx.warnings == [msg]
    assert block.welds()[0].declared_length_mm == 527.0


def test_mismatch_within_tolerance_is_silent(tmp_path):
    p = _write(tmp_path, FIG10.replace(";525;", ";527;"))
    reader = TribonReader(TribonReader.Options(length_tolerance_mm=2.0))
    reader.read(p)
    assert reader.warnings == []


def test_strict_lengths_raise(tmp_path):
    p = _write(tmp_path, FIG10.replace(";525;", ";524.5;"))
    reader = TribonReader(TribonReader.Options(strict_lengths=True, length_tolerance_mm=0.25))
    with pytest.raises(CadFileError) as err:
        reader.read(p)
    assert (err.value.line, err.value.column) == (6, 27)
    assert "declares 524.5 mm but its segments measure 525.000 mm" in err.value.message


def test_warnings_reset_per_read(tmp_path):
    bad = _write(tmp_path, FIG10.replace(";525;", ";600;"), "bad.wld")
    good = _write(tmp_path, FIG10, "good.wld")
    reader = TribonReader()
    reader.read(bad)
    assert len(reader.warnings) == 1
    reader.read(good)
    assert reader.warnings == []


def test_segment_gap_and_parser_notes(tmp_path):
    text = FIG10.replace("  1836,-25,314; 0,0,0 1836,500,314;\n",
                         "  1836,-25,314; 0,0,0 1836,500,314;\n  1836,503,314; 0,0,0 1836,503,314;\n")
    text = text.replace("END_JOINT\n", "END_JOINT\nBEGIN_JOINT\nJ-2; 527-FR86A-1; X; 12; 10;\nEND_JOINT\n")
    p = _write(tmp_path, text)
    reader = TribonReader()
    reader.read(p)
    assert reader.warnings == [
        f"{p}:9:3: straight segment of zero length (start equals end)",
        f"{p}:9: segment 2 of weld 'W-1' starts 3.000 mm from the end of segment 1 (tolerance 1 mm)",
        f"{p}:14: joint 'J-2' has no welds",
        f"{p}:14: part '527-FR86A-1' is 12 mm thick here but 15.5 mm at line 4; keeping 15.5 mm",
    ]


def test_vrml_geometry_relative_to_cad_folder(tmp_path):
    (tmp_path / "geo").mkdir()
    (tmp_path / "geo" / "s6g9.wrl").write_text(CUBE_WRL)
    p = _write(tmp_path, FIG10)
    reader = TribonReader(TribonReader.Options(geometry="geo/s6g9.wrl"))
    block = reader.read(p)
    assert reader.warnings == []
    g = block.geometry
    assert g.source == str(tmp_path / "geo" / "s6g9.wrl")
    assert [m.name for m in g.meshes] == ["plate"]
    assert (len(g.meshes[0].vertices), len(g.meshes[0].faces)) == (8, 12)
    assert g.bounds_mm() == ((1800.0, -50.0, 0.0), (1900.0, 550.0, 400.0))


def test_geometry_in_metres_scaled_and_unit_mismatch_warned(tmp_path):
    metres = CUBE_WRL.replace("1800", "1.8").replace("1900", "1.9").replace("-50", "-0.05").replace(
        "550", "0.55").replace("400", "0.4")
    (tmp_path / "m.wrl").write_text(metres)
    p = _write(tmp_path, FIG10)
    block = TribonReader(TribonReader.Options(geometry="m.wrl", geometry_unit_mm=1000.0)).read(p)
    lo, hi = block.geometry.bounds_mm()
    assert lo == pytest.approx((1800.0, -50.0, 0.0), abs=1e-9)
    assert hi == pytest.approx((1900.0, 550.0, 400.0), abs=1e-9)
    reader = TribonReader(TribonReader.Options(geometry="m.wrl"))  # forgot the unit
    reader.read(p)
    assert len(reader.warnings) == 1
    assert reader.warnings[0].startswith(f"{p}:8: weld 'W-1' point (1836, -25, 314) mm lies outside the block "
                                         "geometry")
    assert reader.warnings[0].endswith("check geometry_unit_mm")


@pytest.mark.parametrize("suffix", ["stl", "obj", "ply", "glb"])
def test_trimesh_formats(tmp_path, suffix):
    import numpy as np
    import trimesh

    scene = trimesh.Scene()
    plate = trimesh.creation.box(extents=(600.0, 400.0, 12.0))
    scene.add_geometry(plate, node_name="deck", geom_name="deck",
                       transform=trimesh.transformations.translation_matrix([1836.0, 250.0, 308.0]))
    out = tmp_path / f"s6g9.{suffix}"
    scene.export(out)
    p = _write(tmp_path, FIG10)
    block = TribonReader(TribonReader.Options(geometry=out.name)).read(p)
    meshes = block.geometry.meshes
    assert len(meshes) == 1
    tm = meshes[0].to_trimesh()
    assert len(tm.faces) == 12 and tm.is_watertight
    assert tm.volume == pytest.approx(600.0 * 400.0 * 12.0, rel=1e-6)
    assert np.asarray(block.geometry.bounds_mm()) == pytest.approx(
        np.array([[1536.0, 50.0, 302.0], [2136.0, 450.0, 314.0]]), abs=1e-3)


def test_missing_and_broken_geometry_files(tmp_path):
    p = _write(tmp_path, FIG10)
    with pytest.raises(CadFileError, match=r"nope\.wrl: geometry file not found"):
        TribonReader(TribonReader.Options(geometry="nope.wrl")).read(p)
    (tmp_path / "bad.wrl").write_text("#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { coord Coordinate {\n")
    with pytest.raises(CadFileError) as err:
        TribonReader(TribonReader.Options(geometry="bad.wrl")).read(p)
    assert err.value.path == str(tmp_path / "bad.wrl") and err.value.line == 2
    (tmp_path / "bad.stl").write_bytes(b"solid x\n facet garbage\n")
    with pytest.raises(CadFileError) as err:
        TribonReader(TribonReader.Options(geometry="bad.stl")).read(p)
    assert err.value.path == str(tmp_path / "bad.stl")


def test_registered_as_tribon_cad_reader(monkeypatch):
    from olp_core.plugins import load_plugins

    monkeypatch.setenv("OLP_LOAD_PLUGINS", "tribon")  # only this plugin's entry point
    entry = load_plugins().registry.get("cad_reader", "tribon")
    assert entry.impl is TribonReader
    assert entry.plugin == "tribon"


def test_registering_module_imports_no_heavy_modules():
    code = ("import sys, olp_tribon.plugin, olp_tribon.reader; "
            "from olp_tribon.reader import TribonReader; TribonReader.sniff(b'BEGIN_INFO'); TribonReader.Options(); "
            "print(sorted(m for m in ('numpy', 'trimesh', 'scipy', 'pinocchio', 'pxr') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_same_input_same_block(tmp_path):
    (tmp_path / "g.wrl").write_text(CUBE_WRL)
    p = _write(tmp_path, FIG10)
    r = TribonReader(TribonReader.Options(geometry="g.wrl"))
    assert r.read(p).model_dump_json() == r.read(p).model_dump_json()
