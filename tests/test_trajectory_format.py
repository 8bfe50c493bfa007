"""The columnar trajectory format of olp_core.motion.io (docs/trajectory-format.md): write →
read returns the float64 values bit for bit, the codecs are the ones documented, smooth motion
packs small, files of another format version are refused in one line (exit 2 at the CLI)."""

from __future__ import annotations

import io
import json
import zipfile

import numpy as np
import pytest

from olp_core.cli import main
from olp_core.errors import UserInputError
from olp_core.motion.io import (DECIMAL_SCALE, FORMAT, VERSION, SampledTrajectory, decode_float_column,
                                encode_float_column, read_trajectory, read_trajectory_meta, write_trajectory)
from olp_core.motion.trajectory import TrajectorySegment

NAMES = ["gantry_x", "gantry_y", "gantry_z"] + [f"j{i}" for i in range(1, 8)]


def smooth(k: int, rounded: bool) -> SampledTrajectory:
    """k samples of 10 joints moving smoothly (a weld at ~6 mm/s and slow wrist motion)."""
    t = np.arange(k) * 0.016
    pos = np.stack([1000 + 6 * t, -500 + 0.5 * np.sin(0.1 * t), 2500 + 0.01 * np.sqrt(t + 1)]
                   + [20 * np.sin(0.05 * t + j) + 10 * j for j in range(7)], axis=1)
    if rounded:
        pos = np.round(pos, 6)
    line = 1 + (np.arange(k) * 7) // k
    segs = [TrajectorySegment(line=1, seam="S1", kind="weld", t0_s=0.0, t1_s=1.0),
            TrajectorySegment(line=2, seam=None, kind="via", t0_s=1.0, t1_s=2.0),
            TrajectorySegment(line=3, seam="S2", kind="weld", t0_s=2.0, t1_s=3.0)]
    return SampledTrajectory("R1", "dsme_gantry_robot", NAMES, pos, (line % 2) == 1, line.astype(np.int64),
                             0.016, segs, ["mm"] * 3 + ["deg"] * 7)


def _meta(path) -> dict:
    with zipfile.ZipFile(path) as zf:
        return json.loads(zf.read("meta.json"))


@pytest.mark.parametrize("rounded, codec", [(True, "delta-decimal"), (False, "delta-bits")])
def test_round_trip_is_bit_exact_float64_with_the_documented_codec(tmp_path, rounded, codec):
    tr = smooth(3000, rounded)
    path = write_trajectory(tr, tmp_path / "R1", "npz", suffix=".trace")
    assert path.name == "R1.trace.npz"
    back = read_trajectory(path)
    assert back.positions.dtype == np.float64 and back.positions.shape == (3000, 10)
    assert np.array_equal(back.positions.view(np.int64), tr.positions.view(np.int64))  # bit for bit
    assert np.array_equal(back.arc_on, tr.arc_on) and np.array_equal(back.line, tr.line)
    assert back.segments == tr.segments and back.joint_units == tr.joint_units
    assert (back.robot, back.model, back.dt_s, back.joint_names) == (tr.robot, tr.model, 0.016, NAMES)
    meta = _meta(path)
    assert (meta["format"], meta["version"], meta["samples"]) == (FORMAT, VERSION, 3000)
    assert {meta["columns"][f"joint_{j:02d}"]["codec"] for j in range(10)} == {codec}
    assert meta["columns"]["joint_03"]["joint"] == "j1" and meta["columns"]["joint_00"]["unit"] == "mm"
    assert meta["columns"]["time_s"]["unit"] == "s"
    assert [meta["columns"][c]["dtype"] for c in ("arc_on", "line", "seam")] == ["bool", "int32", "int16"]
    assert meta["seams"] == ["S1", "S2"]
    seam = np.load(path)["seam"]  # numpy.load reads the plain columns
    assert set(seam[tr.line == 1]) == {0} and set(seam[tr.line == 2]) == {-1} and set(seam[tr.line == 3]) == {1}
    # deterministic: the same trajectory, the same bytes
    assert write_trajectory(tr, tmp_path / "again", "npz", suffix=".trace").read_bytes() == path.read_bytes()


def test_codecs_keep_signed_zeros_extremes_and_non_decimal_values():
    cols = [np.array([0.0, -0.0, 1.5, -2.000001, 123456.789012]),         # decimal, with a negative zero
            np.array([np.pi, -np.e, 1e-300, -1e300, 5e-324, 0.0, np.inf]),  # not decimal: bit patterns
            np.array([0.1 + 0.2, 0.3]),                                     # 0.30000000000000004 is not 6 decimals
            np.zeros(0)]
    expect = ["delta-decimal", "delta-bits", "delta-bits", "delta-bits"]
    for col, name in zip(cols, expect):
        codec, arrays = encode_float_column(col)
        assert codec["codec"] == name
        back = decode_float_column(codec, arrays)
        assert np.array_equal(back.view(np.int64), col.view(np.int64))
    codec, arrays = encode_float_column(cols[0])
    assert codec["scale"] == DECIMAL_SCALE and arrays["negzero"].tolist() == [False, True, False, False, False]
    assert arrays["planes"].shape == (8, 5) and arrays["planes"].dtype == np.uint8


def test_smooth_motion_packs_to_a_fraction_of_raw_float64(tmp_path):
    k = 60000  # 16 min at 16 ms
    raw = k * 10 * 8
    rounded = write_trajectory(smooth(k, True), tmp_path / "a", "npz", suffix=".trace").stat().st_size
    exact = write_trajectory(smooth(k, False), tmp_path / "b", "npz").stat().st_size
    assert rounded < raw / 12 and exact < raw / 2  # measured: 1/14.5 and 1/2.5 (fr65: 1/29 and 1/9)


def _with_meta(path, **changes):
    """Rewrite the NPZ at ``path`` with ``changes`` applied to its meta.json."""
    with zipfile.ZipFile(path) as zf:
        members = {n: zf.read(n) for n in zf.namelist()}
    meta = json.loads(members["meta.json"])
    meta.update(changes)
    members["meta.json"] = json.dumps(meta).encode()
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        for n, data in members.items():
            zf.writestr(n, data)
    path.write_bytes(buf.getvalue())


def test_another_format_version_is_refused_in_one_line(tmp_path, capsys):
    path = write_trajectory(smooth(100, True), tmp_path / "R1", "npz", suffix=".trace")
    _with_meta(path, version=3)
    for read in (read_trajectory, read_trajectory_meta):
        with pytest.raises(UserInputError) as err:
            read(path)
        msg = str(err.value)
        assert msg == (f"{path}: olp-trajectory format version 3; this olp reads version 2 "
                       "(and the version-1 NPZ of earlier olp)")
        assert "\n" not in msg
    with pytest.raises(SystemExit) as ex:
        main(["trajectory", str(path)])
    assert ex.value.code == 2
    err = capsys.readouterr().err
    assert err.strip().splitlines() == [f"error: {msg}"]
    _with_meta(path, format="something-else")
    with pytest.raises(UserInputError, match="not an olp-trajectory file"):
        read_trajectory(path)


def test_cli_summary_and_the_version_1_npz_of_earlier_olp(tmp_path, capsys):
    tr = smooth(500, True)
    path = write_trajectory(tr, tmp_path / "R1", "npz", suffix=".trace")
    with pytest.raises(SystemExit) as ex:
        main(["trajectory", str(path)])
    assert ex.value.code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["format"] == "olp-trajectory 2" and out["samples"] == 500
    assert out["duration_s"] == pytest.approx(499 * 0.016) and out["lines"] == 7
    top = round(1000 + 6 * 499 * 0.016, 6)
    assert out["joints"][0] == {"name": "gantry_x", "unit": "mm", "min": 1000.0, "max": top}
    # version 1 (olp before the columnar format): positions.npy float64, meta without format/version
    old = tmp_path / "old.trajectory.npz"
    buf = io.BytesIO()
    np.save(buf, tr.positions)
    with zipfile.ZipFile(old, "w") as zf:
        zf.writestr("meta.json", json.dumps({"robot": "R1", "model": "m", "dt_s": 0.016, "joint_names": NAMES,
                                             "segments": []}))
        zf.writestr("positions.npy", buf.getvalue())
        for name, arr in (("arc_on", tr.arc_on), ("line", tr.line.astype(np.int32))):
            b = io.BytesIO()
            np.save(b, arr)
            zf.writestr(f"{name}.npy", b.getvalue())
    back = read_trajectory(old)
    assert np.array_equal(back.positions, tr.positions) and np.array_equal(back.line, tr.line)
