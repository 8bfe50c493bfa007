"""Issue 13's hostile inputs to the TRIBON reader, its geometry readers and ``olp inspect``:
each is bad input (exit 2), one line naming the file (and line, column) and what was
expected or which limit of docs/limits.md it passes; never a traceback, a hang or ``inf``."""

from __future__ import annotations

import gzip
import os
import struct
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from olp_core.cli import build_app
from olp_core.errors import CadFileError
from olp_tribon.meshes import block_geometry_from_file
from olp_tribon.reader import TribonReader
from olp_tribon.vrml import meshes_from_vrml_file

FIG10 = (Path(__file__).parent / "fixtures" / "fig10.wld").read_text()
SHAPE = "Shape { geometry IndexedFaceSet { coord Coordinate { point [0 0 0 1 0 0 0 1 0] } coordIndex [0 1 2 -1] } }"


def olp(*args):
    return CliRunner().invoke(build_app(), [str(a) for a in args])


def one_error(res) -> str:
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in res.output, res.output
    return lines[0]


def wld(tmp_path, old: str, new: str, name: str = "blk.wld") -> Path:
    assert old in FIG10
    f = tmp_path / name
    f.write_text(FIG10.replace(old, new, 1), encoding="utf-8")
    return f


@pytest.mark.parametrize("old, new, col, message", [
    # 1e308 made `olp inspect` print "inf mm of weld" and exit 0
    ("1836,-25,314", "1e308,-25,314", 3,
     "number '1e308' is out of range: at most 10,000,000 mm in magnitude is accepted (docs/limits.md)"),
    ("1836,-25,314", "99999999999999999999999,-25,314", 3, "number '99999999999999999999999' is out of range"),
    ("1836,-25,314", "1836,-1.00000001e7,314", 8, "is out of range"),
    # non-ASCII digits that float() takes
    ("1836,-25,314", "١٥,-25,314", 3, "expected a number, got '١٥'"),
    ("1836,-25,314", "１836,-25,314", 3, "expected a number, got '１836'"),
    ("1836,-25,314", "1_836,-25,314", 3, "expected a number, got '1_836'"),
])
def test_inspect_refuses_numbers_that_are_not_ascii_or_overflow(tmp_path, old, new, col, message):
    f = wld(tmp_path, old, new)
    res = olp("inspect", f)
    assert res.exit_code == 2
    err = one_error(res)
    assert err.startswith(f"error: {f}:8:{col}: ") and message in err, err


@pytest.mark.parametrize("torch, message", [
    # was normalised to [0, 0, 0]
    ("1e308,1e308,1e308", "number '1e308' is out of range"),
    ("1e-200,1e-200,1e-200", "the torch direction vector '1e-200,1e-200,1e-200' has length zero"),
    ("0,0,0", "has length zero"),
])
def test_a_torch_that_overflows_or_has_no_direction_is_refused_at_its_line(tmp_path, torch, message):
    f = wld(tmp_path, "0.707,-0.036,-0.706", torch)
    res = olp("inspect", f)
    assert res.exit_code == 2
    err = one_error(res)
    assert err.startswith(f"error: {f}:6:7: ") and message in err, err


def test_the_largest_accepted_coordinates_give_finite_lengths(tmp_path):
    f = wld(tmp_path, "1836,-25,314; 0,0,0 1836,500,314;", "-1e7,-1e7,-1e7; 0,0,0 1e7,1e7,1e7;")
    res = olp("inspect", f, "--json")
    assert res.exit_code == 0, res.output
    assert '"length_mm": 34641016.151' in res.stdout


def test_a_fifo_is_not_a_regular_file_and_is_never_opened(tmp_path):
    fifo = tmp_path / "pipe.wld"
    os.mkfifo(fifo)
    for extra in ((), ("--reader", "tribon")):
        t0 = time.perf_counter()
        res = olp("inspect", *extra, fifo)
        assert time.perf_counter() - t0 < 5  # opening a FIFO without a writer would block
        assert res.exit_code == 2
        assert one_error(res) == f"error: {fifo}: not a regular file (a FIFO (named pipe)): expected a CAD file"


@pytest.mark.parametrize("extra", [(), ("--reader", "tribon")])
def test_a_device_is_not_a_regular_file(extra):
    res = olp("inspect", *extra, "/dev/zero")
    assert res.exit_code == 2
    assert one_error(res) == "error: /dev/zero: not a regular file (a character device): expected a CAD file"


def test_a_folder_and_a_missing_file_are_named(tmp_path):
    res = olp("inspect", "--reader", "tribon", tmp_path)
    assert res.exit_code == 2 and one_error(res) == f"error: {tmp_path}: is a folder, expected a CAD file"
    res = olp("inspect", tmp_path / "nope.wld")
    assert res.exit_code == 2 and one_error(res) == f"error: {tmp_path / 'nope.wld'}: file not found"


def test_a_thirty_megabyte_line_is_refused_at_once(tmp_path):
    f = tmp_path / "one.wld"
    f.write_text("BEGIN_INFO " + "x" * 30_000_000)
    t0 = time.perf_counter()
    res = olp("inspect", f)
    assert time.perf_counter() - t0 < 10  # it never returned before
    assert res.exit_code == 2
    assert one_error(res) == (f"error: {f}:1:4097: line is 30,000,011 characters long: at most 4,096 are accepted "
                              "(docs/limits.md)")


def test_a_long_name_is_refused_with_its_limit(tmp_path):
    f = wld(tmp_path, "'S6G9';", "'" + "N" * 300 + "';")
    res = olp("inspect", f)
    assert res.exit_code == 2
    assert one_error(res) == (f"error: {f}:2:1: the block name is 300 characters long: at most 256 are accepted "
                              "(docs/limits.md)")
    f = wld(tmp_path, "W-1;", "W" * 257 + ";", "weld.wld")
    assert "weld id is 257 characters long" in one_error(olp("inspect", f))


def test_a_file_above_the_size_limit_is_refused_before_it_is_read(tmp_path):
    f = tmp_path / "sparse.wld"
    with open(f, "wb") as fh:
        fh.truncate(40 * 2**20)
    res = olp("inspect", "--reader", "tribon", f)
    assert res.exit_code == 2
    assert one_error(res) == (f"error: {f}: file is 40.0 MB: at most 32.0 MB accepted for a TRIBON welding "
                              "information file (docs/limits.md)")


def many_welds(n: int) -> str:
    lines = ["BEGIN_INFO", "'BIG';", "BEGIN_JOINT", "J-1; A; B; 10; 10;"]
    for i in range(n):
        lines += ["BEGIN_WELD", f"W-{i};H;0,0,1;100;", "BEGIN_SEGMENT", f"{i},0,0; 0,0,0 {i},100,0;", "END_SEGMENT",
                  "END_WELD"]
    return "\n".join([*lines, "END_JOINT", "END_INFO"]) + "\n"


def test_the_weld_and_segment_counts_are_limited(tmp_path, monkeypatch):
    import olp_tribon.parser as parser

    monkeypatch.setattr(parser, "MAX_WELDS", 5)
    f = tmp_path / "many.wld"
    f.write_text(many_welds(6))
    res = olp("inspect", f)
    assert res.exit_code == 2
    assert one_error(res) == (f"error: {f}:35:1: more than 5 welds: at most that many are accepted in one file "
                              "(docs/limits.md)")
    monkeypatch.setattr(parser, "MAX_WELDS", 100)
    monkeypatch.setattr(parser, "MAX_SEGMENTS", 3)
    assert f"error: {f}:26:1: more than 3 segments" in one_error(olp("inspect", f))


def test_passes_are_limited(tmp_path):
    f = wld(tmp_path, "-0.706;525;", "-0.706;525;100;")
    assert "expected a whole number of passes from 1 to 99, got '100'" in one_error(olp("inspect", f))


def test_the_text_report_of_many_welds_is_plain_columns_and_quick(tmp_path):
    f = tmp_path / "many.wld"
    f.write_text(many_welds(3000))
    t0 = time.perf_counter()
    res = olp("inspect", f)
    assert res.exit_code == 0, res.output
    assert time.perf_counter() - t0 < 20
    lines = res.stdout.splitlines()
    assert lines[0] == "BIG (tribon): 1 joints, 3000 welds, 300,000.0 mm of weld, 0 plates"
    assert lines[1].split() == ["weld", "joint", "pos", "segments", "length", "(mm)", "declared", "(mm)", "line"]
    assert lines[-1].split() == ["W-2999", "J-1", "H", "line", "100.0", "100.0", "18000"]


# ------------------------------------------------------------------ geometry files
def reader_with(tmp_path, geometry: str) -> tuple[TribonReader, Path]:
    f = tmp_path / "blk.wld"
    f.write_text(FIG10)
    return TribonReader(TribonReader.Options(geometry=geometry)), f


def test_a_corrupt_wrl_gz_is_bad_input_naming_the_file(tmp_path):
    good = gzip.compress(("#VRML V2.0 utf8\n" + SHAPE).encode())
    (tmp_path / "g.wrl.gz").write_bytes(good[:12] + b"\xff" * 8 + good[20:])
    reader, f = reader_with(tmp_path, "g.wrl.gz")
    with pytest.raises(CadFileError) as err:
        reader.read(f)
    assert err.value.exit_code == 2
    assert str(err.value).startswith(f"{tmp_path / 'g.wrl.gz'}: broken gzip-compressed file (Error -3 while "
                                     "decompressing data")
    (tmp_path / "t.wrl.gz").write_bytes(good[:-6])
    with pytest.raises(CadFileError, match="t.wrl.gz: broken gzip-compressed file: the data ends before"):
        meshes_from_vrml_file(tmp_path / "t.wrl.gz")


def test_a_gzip_bomb_is_refused_after_the_inflated_limit(tmp_path):
    f = tmp_path / "bomb.wrl.gz"
    f.write_bytes(gzip.compress(b"#VRML V2.0 utf8\n" + b" " * (17 * 2**20)))
    assert f.stat().st_size < 200_000
    t0 = time.perf_counter()
    with pytest.raises(CadFileError) as err:
        meshes_from_vrml_file(f)
    assert time.perf_counter() - t0 < 10
    assert str(err.value) == (f"{f}: inflates to more than 16.0 MB: at most that is accepted for a VRML97 geometry "
                              "file (docs/limits.md)")


def test_vrml_nested_a_thousand_deep_names_the_line(tmp_path):
    f = tmp_path / "deep.wrl"
    f.write_text("#VRML V2.0 utf8\n" + "Group { children [\n" * 1000 + SHAPE + "\n] }" * 1000 + "\n")
    with pytest.raises(CadFileError) as err:
        meshes_from_vrml_file(f)
    assert err.value.exit_code == 2
    assert str(err.value) == f"{f}:102:1: nodes nested more than 100 deep: at most that is accepted (docs/limits.md)"


def test_a_use_chain_that_multiplies_instances_is_cut_off(tmp_path):
    f = tmp_path / "chain.wrl"
    f.write_text("#VRML V2.0 utf8\nDEF L0 Group { children [ Group { } ] }\n" + "".join(
        f"DEF L{i} Group {{ children [ {' '.join([f'USE L{i - 1}'] * 10)} ] }}\n" for i in range(1, 9)))
    with pytest.raises(CadFileError, match=r"chain.wrl:\d+:\d+: more than 100,000 node instances"):
        meshes_from_vrml_file(f)


def test_vrml_numbers_beyond_the_coordinate_limit_are_refused(tmp_path):
    f = tmp_path / "big.wrl"
    f.write_text("#VRML V2.0 utf8\n" + SHAPE.replace("1 0 0 0 1 0", "1e308 0 0 0 1 0") + "\n")
    with pytest.raises(CadFileError, match=r"big.wrl:2:\d+: number '1e308' in field 'point' of Coordinate is out "
                                           "of range"):
        meshes_from_vrml_file(f)
    f.write_text("#VRML V2.0 utf8\nTransform { scale 1e6 1e6 1e6 children [" + SHAPE.replace("1 0 0", "1e5 0 0")
                 + "] }\n")
    with pytest.raises(CadFileError, match="IndexedFaceSet vertices lie beyond 10,000,000 mm"):
        meshes_from_vrml_file(f)
    f.write_text("#VRML V2.0 utf8\nShape { geometry Box { size [0x" + "f" * 400 + " 1 1] } }\n")
    with pytest.raises(CadFileError, match="a word of 402 characters"):
        meshes_from_vrml_file(f)


def test_a_geometry_path_that_is_a_folder_is_named_a_folder(tmp_path):
    (tmp_path / "plates.stl").mkdir()
    reader, f = reader_with(tmp_path, "plates.stl")
    with pytest.raises(CadFileError) as err:
        reader.read(f)
    assert str(err.value) == f"{tmp_path / 'plates.stl'}: is a folder, expected a geometry file"


def test_a_garbage_stl_is_not_an_stl_and_a_valid_binary_stl_loads(tmp_path):
    (tmp_path / "g.stl").write_bytes(b"\x01" * 1000)
    with pytest.raises(CadFileError) as err:
        block_geometry_from_file(tmp_path / "g.stl")
    assert str(err.value) == (f"{tmp_path / 'g.stl'}: not an STL file: a binary STL of 16,843,009 triangles has "
                              "842,150,534 bytes, this file has 1,000, and it does not start with 'solid' (ASCII STL)")
    (tmp_path / "s.stl").write_bytes(b"solid x\n" + b"\xff" * 10)
    with pytest.raises(CadFileError, match="starts like an ASCII STL but byte 8 is not ASCII"):
        block_geometry_from_file(tmp_path / "s.stl")
    tri = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 100, 0, 0, 0, 100, 0, 0)
    (tmp_path / "ok.stl").write_bytes(b"\0" * 80 + struct.pack("<I", 1) + tri)
    geometry = block_geometry_from_file(tmp_path / "ok.stl")
    assert [len(m.faces) for m in geometry.meshes] == [1]
    assert geometry.bounds_mm() == ((0.0, 0.0, 0.0), (100.0, 100.0, 0.0))


def test_olp_run_names_the_file_and_line_of_a_huge_coordinate(tmp_path):
    # was: ten NumPy RuntimeWarnings with source paths, then exit 1 naming no file or line
    wld(tmp_path, "1836,-25,314", "1e308,-25,314", "big.wld")
    job = tmp_path / "j.yaml"
    job.write_text("name: big\nseed: 1\ncell:\n  robots:\n    - {name: R1, model: fanuc_m6ib}\nstages:\n"
                   "  - {stage: read, use: tribon, input: big.wld}\n  - {stage: classify, use: simple-geometry}\n"
                   "  - {stage: sequence, use: as-read}\n")
    res = olp("run", job, "--out", tmp_path / "out")
    assert res.exit_code == 2
    err = one_error(res)
    assert "big.wld:8:3: number '1e308' is out of range: at most 10,000,000 mm in magnitude" in err, err
    assert "RuntimeWarning" not in res.output and not (tmp_path / "out").exists()
