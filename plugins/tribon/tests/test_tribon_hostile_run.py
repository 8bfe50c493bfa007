"""Issue 13's geometry findings as a user meets them: ``olp run JOB --out OUT`` with a job
whose TRIBON reader names a damaged geometry file. Each is exit 2, one line naming the
stage and the file (and the line and column where there is one), no traceback, and no
output folder (nothing half-written)."""

from __future__ import annotations

import gzip
from pathlib import Path

import pytest
from typer.testing import CliRunner

from olp_core.cli import build_app

FIXTURES = Path(__file__).parent / "fixtures"
SHAPE = "Shape { geometry IndexedFaceSet { coord Coordinate { point [0 0 0 1 0 0 0 1 0] } coordIndex [0 1 2 -1] } }"
STAGE = "error: stage 'read' (tribon, plugin 'tribon'): "


def corrupt_gz(f: Path) -> None:
    good = gzip.compress(("#VRML V2.0 utf8\n" + SHAPE + "\n").encode())
    f.write_bytes(good[:20] + b"\x00" * 10 + good[30:])


def deep_vrml(f: Path) -> None:
    f.write_text("#VRML V2.0 utf8\n" + "Group { children [ " * 1000 + SHAPE + " ] }" * 1000 + "\n")


def garbage_stl(f: Path) -> None:
    f.write_bytes(b"solid \xff\xfe garbage" * 50)


def gzip_bomb(f: Path) -> None:
    with gzip.open(f, "wb", compresslevel=9) as fh:
        fh.write(b"#VRML V2.0 utf8\n")
        for _ in range(20):
            fh.write(b" " * (1 << 20))


@pytest.mark.parametrize("geometry, make, message", [
    # was exit 1: 'Error -3 while decompressing data'
    ("bad.wrl.gz", corrupt_gz, "bad.wrl.gz: broken gzip-compressed file (Error -3 while decompressing data: "
                               "incorrect data check); expected a VRML97 geometry file"),
    # was exit 1: 'maximum recursion depth exceeded'
    ("deep.wrl", deep_vrml, "deep.wrl:2:1901: nodes nested more than 100 deep: at most that is accepted "
                            "(docs/limits.md)"),
    # was 'geometry file not found'
    ("plates.wrl", Path.mkdir, "plates.wrl: is a folder, expected a geometry file"),
    # was ModuleNotFoundError: No module named 'charset_normalizer'
    ("s.stl", garbage_stl, "s.stl: not an STL file: it starts like an ASCII STL but byte 6 is not ASCII"),
    # 20 KB inflating to 20 MB (the 1.5 MB -> 1.5 GB took 27 s and 4.6 GB before exit 2)
    ("bomb.wrl.gz", gzip_bomb, "bomb.wrl.gz: inflates to more than 16.0 MB: at most that is accepted for a VRML97 "
                               "geometry file (docs/limits.md)"),
])
def test_olp_run_with_a_damaged_geometry_file_is_one_line_and_no_output(tmp_path, geometry, make, message):
    (tmp_path / "b.wld").write_text((FIXTURES / "fig10.wld").read_text())
    make(tmp_path / geometry)
    job = tmp_path / "j.yaml"
    job.write_text("name: g\nseed: 1\ncell:\n  robots:\n    - {name: R1, model: fanuc_m6ib}\nstages:\n"
                   f"  - {{stage: read, use: tribon, input: b.wld, options: {{geometry: {geometry}}}}}\n"
                   "  - {stage: classify, use: simple-geometry}\n  - {stage: sequence, use: as-read}\n")
    res = CliRunner().invoke(build_app(), ["run", str(job), "--out", str(tmp_path / "out")])
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output and res.stdout == ""
    assert res.stderr.splitlines() == [STAGE + str(tmp_path / message)]
    assert not (tmp_path / "out").exists() and not list(tmp_path.glob(".out.tmp-*"))
