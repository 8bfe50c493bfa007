"""``olp tribon synth``: a stiffened panel written as .wld + .wrl and read back by the reader
with the weld count, weld lengths and plate thicknesses asked for."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from olp_core.cli import build_app
from olp_core.context import StageContext
from olp_core.domain import Cell, RobotMount
from olp_core.plugins import load_plugins
from olp_core.stages import ReadInputs
from olp_tribon.reader import TribonReader
from olp_tribon.synth import PanelSpec, expected_totals, write_panel

PANELS = Path(__file__).resolve().parents[3] / "data" / "panels"
runner = CliRunner()


def tribon_only():
    """The core's built-ins and this plugin (nothing else installed is loaded)."""
    import olp_tribon.plugin

    return load_plugins(entry_points=False, extra=[("tribon", olp_tribon.plugin)])


def read(wld: Path, tmp_path: Path):
    reader = TribonReader(TribonReader.Options(geometry=wld.with_suffix(".wrl").name, strict_lengths=True))
    ctx = StageContext(cell=Cell(robots=[RobotMount(name="r1", model="any")]), out_dir=tmp_path / "out")
    return reader.run(ReadInputs(path=wld), ctx), reader.warnings


@pytest.mark.parametrize("length, width, n, m, welds, total", [
    # 2 n (m + 1) bar fillets + 2 m (n + 1) web fillets + 4 n m vertical corners
    # lengths: bars 2 n (L - m 10); webs 2 m (W - n (10 + 2 * 30)); corners 4 n m (200 - 30)
    (6000.0, 3000.0, 4, 3, 32 + 30 + 48, 2 * 4 * (6000 - 30) + 2 * 3 * (3000 - 4 * 70) + 48 * 170),  # 72240
    (4800.0, 2400.0, 4, 3, 110, 2 * 4 * (4800 - 30) + 2 * 3 * (2400 - 280) + 48 * 170),  # 59040
    (2000.0, 1200.0, 1, 1, 4 + 4 + 4, 2 * (2000 - 10) + 2 * (1200 - 70) + 4 * 170),  # 7000
    (3000.0, 900.0, 2, 0, 4, 2 * 2 * 3000),  # no webs: each bar two full-length fillets
])
def test_a_generated_panel_reads_back_as_asked(tmp_path, length, width, n, m, welds, total):
    spec = PanelSpec(name="PX", length_mm=length, width_mm=width, longitudinals=n, webs=m)
    wld, wrl = write_panel(spec, tmp_path)
    block, warnings = read(wld, tmp_path)
    assert warnings == []
    assert len(block.welds()) == welds == expected_totals(spec)["welds"]
    assert sum(w.length_mm for w in block.welds()) == pytest.approx(total, abs=1e-6)
    assert expected_totals(spec)["total_mm"] == pytest.approx(total)
    assert {p.name: p.thickness_mm for p in block.parts} == {
        "PX-DP": 12.0, **{f"L{i}": 10.0 for i in range(1, n + 1)}, **{f"T{j}": 10.0 for j in range(1, m + 1)}}
    # one mesh per part, spanning the plate and the webs' height
    meshes = block.geometry.meshes
    assert len(meshes) == 1 + n + m
    xs, ys, zs = zip(*(v for mesh in meshes for v in mesh.vertices))
    assert (min(xs), max(xs), min(ys), max(ys), min(zs)) == (0.0, length, 0.0, width, -12.0)
    assert max(zs) == (400.0 if m else 200.0)
    by_pos = {}
    for w in block.welds():
        by_pos.setdefault(w.position, []).append(w)
    assert len(by_pos.get("V", [])) == 4 * n * m
    # vertical corners: torch horizontal, 45 deg into the corner; fillets on the plate 45 deg down
    assert all(abs(w.torch[2]) < 1e-9 and abs(abs(w.torch[0]) - abs(w.torch[1])) < 1e-9 for w in by_pos.get("V", []))
    assert all(w.torch[2] < -0.7 for w in by_pos["H"])


def test_the_committed_panels_are_what_the_command_writes(tmp_path):
    app = build_app(tribon_only)
    for args in (["--length-mm", "6000", "--width-mm", "3000", "--name", "P1"],
                 ["--length-mm", "4800", "--width-mm", "2400", "--name", "P2"]):
        res = runner.invoke(app, ["tribon", "synth", *args, "--longitudinals", "4", "--webs", "3",
                                  "-o", str(tmp_path)])
        assert res.exit_code == 0, res.output
        assert "110 welds" in res.stdout
    for name in ("P1.wld", "P1.wrl", "P2.wld", "P2.wrl"):
        assert (tmp_path / name).read_bytes() == (PANELS / name).read_bytes(), name


def test_an_impossible_panel_is_one_line_exit_2(tmp_path):
    app = build_app(tribon_only)
    res = runner.invoke(app, ["tribon", "synth", "--width-mm", "300", "--longitudinals", "4", "-o", str(tmp_path)])
    assert res.exit_code == 2
    assert res.stderr.strip() == "error: stiffened panel 'PANEL': 4 longitudinals do not fit across 300.0 mm"
    assert not any(tmp_path.iterdir())
