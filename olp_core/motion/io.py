"""Trajectory files: the compact columnar NPZ (format 2), or JSON for short ones.

One format for every sampled trajectory the project writes: the checker's simulation
(``check/<robot>.trajectory.npz``) and a controller's executed trace
(``link/<robot>.trace.npz``). The schema is documented in ``docs/trajectory-format.md``;
in short, the file is a zip (``numpy.load`` opens it) of

- ``meta.json``: ``format`` (``"olp-trajectory"``), ``version`` (2), ``robot``, ``model``,
  ``dt_s``, ``samples`` (K), ``joint_names``, ``joint_units`` (or null), ``units``,
  ``segments``, ``seams``, and ``columns`` (each column's member, dtype and codec);
- one ``.npy`` member per column: ``time_s``, ``joint_00`` … (one per joint, URDF
  convention, deg/mm), ``arc_on``, ``line``, ``seam`` (index into ``seams``, -1 = travel).

Joint values and times are float64 and **lossless**: each column is stored as the first
differences of exact integers — micro-units (``delta-decimal``, scale 1e6) when every value
is a multiple of 1e-6 (a controller trace rounded to 6 decimals), else the float64 bit
patterns (``delta-bits``) — split into 8 byte planes, which deflate well because smooth
motion changes only the low bytes. :func:`read_trajectory` decodes them back bit for bit.

:func:`write_trajectory` writes ``<stem><suffix>.json`` up to ``json_max_samples`` samples
and ``<stem><suffix>.npz`` beyond (``fmt="auto"``); both are byte-identical for the same
input. :func:`read_trajectory` also reads the earlier forms a user's old output folder
holds: format-1 NPZ (``positions.npy`` float64) and the JSON ``Trajectory``
(``*.trajectory.json``, ``link/*.trace.json``).
"""

from __future__ import annotations

import io
import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from olp_core.errors import UserInputError
from olp_core.motion.trajectory import SAMPLE_S, Trajectory, TrajectorySegment

JSON_MAX_SAMPLES = 20000
"""``fmt="auto"`` writes JSON up to this many samples (about 5 minutes at 16 ms)."""

FORMAT = "olp-trajectory"
VERSION = 2
DECIMAL_SCALE = 1e6
"""``delta-decimal`` stores values as integer multiples of 1/DECIMAL_SCALE (1e-6 deg / mm)."""

_ZIP_DATE = (1980, 1, 1, 0, 0, 0)
_MAX_EXACT = float(2 ** 52)


@dataclass
class SampledTrajectory:
    """A :class:`Trajectory` held as numpy arrays: ``positions`` (K, n) in the URDF
    convention (deg, mm), ``arc_on`` (K,) bool, ``line`` (K,) int, every ``dt_s`` s;
    ``joint_units`` the unit of each joint (``deg``/``mm``) when known."""

    robot: str
    model: str
    joint_names: list[str]
    positions: np.ndarray
    arc_on: np.ndarray
    line: np.ndarray
    dt_s: float = SAMPLE_S
    segments: list[TrajectorySegment] = field(default_factory=list)
    joint_units: list[str] | None = None

    @property
    def duration_s(self) -> float:
        return max(0, len(self.positions) - 1) * self.dt_s

    @property
    def time_s(self) -> np.ndarray:
        """(K,) float64: the time of each sample, ``k · dt_s``, s."""
        return np.arange(len(self.positions), dtype=np.float64) * self.dt_s

    def seam_labels(self) -> tuple[list[str], np.ndarray]:
        """The seams of ``segments`` in order of first appearance, and per sample the index
        of the seam its ``line`` belongs to (int16, -1 for travel or an unknown line)."""
        seam_of_line = {s.line: s.seam for s in self.segments}
        names: list[str] = []
        index: dict[str, int] = {}
        for s in self.segments:
            if s.seam is not None and s.seam not in index:
                index[s.seam] = len(names)
                names.append(s.seam)
        values, which = np.unique(np.asarray(self.line, np.int64), return_inverse=True)
        seam_of_value = [seam_of_line.get(int(v)) for v in values]
        table = np.array([-1 if s is None else index[s] for s in seam_of_value], np.int16)
        return names, table[which.ravel()] if len(values) else np.zeros(0, np.int16)

    def to_model(self) -> Trajectory:
        return Trajectory(robot=self.robot, model=self.model, dt_s=self.dt_s, joint_names=list(self.joint_names),
                          positions=self.positions.tolist(), arc_on=[bool(a) for a in self.arc_on],
                          line=[int(x) for x in self.line], segments=list(self.segments))

    @classmethod
    def from_model(cls, t: Trajectory) -> "SampledTrajectory":
        k = len(t.positions)
        return cls(t.robot, t.model, list(t.joint_names), np.asarray(t.positions, float).reshape(k, len(t.joint_names)),
                   np.asarray(t.arc_on if t.arc_on else [False] * k, bool),
                   np.asarray(t.line if t.line else [0] * k, np.int64), t.dt_s, list(t.segments))


def joint_units_from_urdf(urdf: str, joint_names: list[str]) -> list[str] | None:
    """``mm`` for each prismatic joint of ``urdf`` (URDF XML text), ``deg`` for the
    others; None when a name is not a joint of the URDF or the text is not XML."""
    import xml.etree.ElementTree as ET

    try:
        kinds = {j.get("name"): j.get("type") for j in ET.fromstring(urdf).iter("joint")}
    except ET.ParseError:
        return None
    if any(n not in kinds for n in joint_names):
        return None
    return ["mm" if kinds[n] == "prismatic" else "deg" for n in joint_names]


# ------------------------------------------------------------------------------ codecs
def _planes(deltas: np.ndarray) -> np.ndarray:
    """(K,) int64 → (8, K) uint8: byte plane b holds byte b (little-endian) of every value."""
    return np.ascontiguousarray(deltas.astype("<i8").view(np.uint8).reshape(-1, 8).T)


def _unplanes(planes: np.ndarray) -> np.ndarray:
    """(8, K) uint8 → (K,) int64, the inverse of :func:`_planes`."""
    return np.ascontiguousarray(planes.T).view("<i8").ravel().astype(np.int64)


def _delta(ints: np.ndarray) -> np.ndarray:
    """First differences (the first value against 0), wrapping in int64."""
    out = ints.copy()
    out[1:] = ints[1:] - ints[:-1]
    return out


def encode_float_column(values: np.ndarray) -> tuple[dict, dict[str, np.ndarray]]:
    """A float64 column (K,) as its codec description and arrays, losslessly.

    ``delta-decimal`` when every value is an integer multiple of 1e-6 that float64
    division reproduces bit for bit (negative zeros are kept in a ``negzero`` mask), else
    ``delta-bits`` (first differences of the IEEE-754 bit patterns). The arrays are the
    (8, K) byte planes of the int64 differences (key ``planes``) and, for
    ``delta-decimal`` with negative zeros, the (K,) bool mask (key ``negzero``)."""
    v = np.ascontiguousarray(values, np.float64)
    with np.errstate(invalid="ignore", over="ignore"):
        scaled = np.rint(v * DECIMAL_SCALE)
    if len(v) and np.isfinite(scaled).all() and np.abs(scaled).max() < _MAX_EXACT:
        ints = scaled.astype(np.int64)
        back = ints / DECIMAL_SCALE
        negzero = (v == 0.0) & np.signbit(v)
        back[negzero] = -0.0
        if np.array_equal(back.view(np.int64), v.view(np.int64)):
            codec: dict = {"codec": "delta-decimal", "scale": DECIMAL_SCALE}
            arrays = {"planes": _planes(_delta(ints))}
            if negzero.any():
                arrays["negzero"] = negzero
            return codec, arrays
    return {"codec": "delta-bits"}, {"planes": _planes(_delta(v.view(np.int64)))}


def decode_float_column(codec: dict, arrays: dict[str, np.ndarray]) -> np.ndarray:
    """The float64 column (K,) that :func:`encode_float_column` encoded."""
    ints = np.cumsum(_unplanes(arrays["planes"]), dtype=np.int64)
    if codec["codec"] == "delta-bits":
        return ints.view(np.float64)
    if codec["codec"] == "delta-decimal":
        out = ints / float(codec["scale"])
        if "negzero" in arrays:
            out[np.asarray(arrays["negzero"], bool)] = -0.0
        return out
    raise ValueError(f"unknown column codec {codec['codec']!r}")


def _npy_bytes(a: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.lib.format.write_array(buf, np.ascontiguousarray(a), allow_pickle=False)
    return buf.getvalue()


def _write_zip(path: Path, members: list[tuple[str, bytes]]) -> None:
    """A deterministic zip (fixed dates and modes, deflate level 6), written to a
    temporary name and moved into place so no half-written file is left."""
    tmp = path.with_name(path.name + ".part")
    with zipfile.ZipFile(tmp, "w") as zf:
        for name, data in members:
            info = zipfile.ZipInfo(name, date_time=_ZIP_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            zf.writestr(info, data, compresslevel=6)
    tmp.replace(path)


def _npz_members(traj: SampledTrajectory) -> list[tuple[str, bytes]]:
    positions = np.asarray(traj.positions, np.float64).reshape(len(traj.positions), len(traj.joint_names))
    k = len(positions)
    arrays: list[tuple[str, np.ndarray]] = []
    columns: dict[str, dict] = {}

    def float_column(name: str, values: np.ndarray, unit: str) -> None:
        codec, arrs = encode_float_column(values)
        columns[name] = {"dtype": "float64", "unit": unit, **codec,
                         "members": {key: f"{name}.{key}.npy" if key != "planes" else f"{name}.npy" for key in arrs}}
        for key, arr in arrs.items():
            arrays.append((columns[name]["members"][key], arr))

    float_column("time_s", traj.time_s, "s")
    units = traj.joint_units or [None] * len(traj.joint_names)
    for j, name in enumerate(traj.joint_names):
        float_column(f"joint_{j:02d}", positions[:, j], units[j] or "deg|mm")
        columns[f"joint_{j:02d}"]["joint"] = name
    seams, seam_index = traj.seam_labels()
    for name, arr, dtype in (("arc_on", np.asarray(traj.arc_on, bool), "bool"),
                             ("line", np.asarray(traj.line, np.int32), "int32"),
                             ("seam", seam_index, "int16")):
        if len(arr) != k:
            raise ValueError(f"trajectory column {name} has {len(arr)} values for {k} samples")
        columns[name] = {"dtype": dtype, "codec": "plain", "members": {"values": f"{name}.npy"}}
        arrays.append((f"{name}.npy", arr))
    meta = {"format": FORMAT, "version": VERSION, "robot": traj.robot, "model": traj.model, "dt_s": traj.dt_s,
            "samples": k, "joint_names": list(traj.joint_names),
            "joint_units": list(traj.joint_units) if traj.joint_units else None,
            "units": {"time": "s", "joints": "URDF convention: deg for revolute joints, mm for prismatic ones"},
            "segments": [s.model_dump() for s in traj.segments], "seams": seams, "columns": columns}
    return [("meta.json", json.dumps(meta, sort_keys=True).encode("utf-8"))] + [(n, _npy_bytes(a)) for n, a in arrays]


def write_trajectory(traj: SampledTrajectory, stem: Path, fmt: str = "auto",
                     json_max_samples: int = JSON_MAX_SAMPLES, suffix: str = ".trajectory") -> Path:
    """Write ``traj`` to ``<stem><suffix>.json`` or ``<stem><suffix>.npz`` (see the module
    doc); returns the path written. ``fmt`` is ``auto``, ``json`` or ``npz``; ``suffix``
    is ``.trajectory`` for a simulation, ``.trace`` for a controller's executed trace."""
    if fmt not in ("auto", "json", "npz"):
        raise UserInputError(f"trajectory format must be auto, json or npz, not {fmt!r}")
    stem = Path(stem)
    if fmt == "json" or (fmt == "auto" and len(traj.positions) <= json_max_samples):
        path = stem.with_name(stem.name + suffix + ".json")
        path.write_text(traj.to_model().model_dump_json(), encoding="utf-8")
        return path
    path = stem.with_name(stem.name + suffix + ".npz")
    _write_zip(path, _npz_members(traj))
    return path


# ------------------------------------------------------------------------------ reading
class TrajectoryVersionError(ValueError):
    """A trajectory file of a format version this olp does not read."""


def check_format_version(meta: dict) -> int:
    """The format version of a trajectory NPZ's ``meta.json`` (1: the NPZ of olp before
    the columnar format, without ``format``/``version``); raises
    :class:`TrajectoryVersionError` for any other version."""
    if meta.get("format") != FORMAT:
        if "format" in meta or "version" in meta or "positions" in meta:
            raise TrajectoryVersionError(f"not an {FORMAT} file (format {meta.get('format')!r})")
        return 1
    if meta.get("version") != VERSION:
        raise TrajectoryVersionError(f"{FORMAT} format version {meta.get('version')!r}; "
                                     f"this olp reads version {VERSION} (and the version-1 NPZ of earlier olp)")
    return VERSION


def _read_v2(zf: zipfile.ZipFile, meta: dict) -> SampledTrajectory:
    k = int(meta["samples"])
    cols = meta["columns"]

    def arrays(name: str) -> dict[str, np.ndarray]:
        out = {key: np.load(io.BytesIO(zf.read(member)), allow_pickle=False)
               for key, member in cols[name]["members"].items()}
        for key, arr in out.items():
            if arr.shape[-1] != k:
                raise ValueError(f"column {name} ({key}) has {arr.shape[-1]} values for {k} samples")
        return out

    names = list(meta["joint_names"])
    positions = np.empty((k, len(names)), np.float64)
    for j in range(len(names)):
        col = f"joint_{j:02d}"
        positions[:, j] = decode_float_column(cols[col], arrays(col))
    dt = float(meta["dt_s"])
    time_s = decode_float_column(cols["time_s"], arrays("time_s"))
    if k and np.abs(time_s - np.arange(k) * dt).max() > 1e-6:
        raise ValueError(f"its time_s column is not sampled every dt_s = {dt} s")
    return SampledTrajectory(meta["robot"], meta["model"], names, positions,
                             arrays("arc_on")["values"].astype(bool), arrays("line")["values"].astype(np.int64), dt,
                             [TrajectorySegment.model_validate(s) for s in meta.get("segments", [])],
                             list(meta["joint_units"]) if meta.get("joint_units") else None)


def _read_v1(zf: zipfile.ZipFile, meta: dict) -> SampledTrajectory:
    arrs = {n: np.load(io.BytesIO(zf.read(f"{n}.npy")), allow_pickle=False) for n in ("positions", "arc_on", "line")}
    return SampledTrajectory(meta["robot"], meta["model"], list(meta["joint_names"]), arrs["positions"],
                             arrs["arc_on"].astype(bool), arrs["line"].astype(np.int64), float(meta["dt_s"]),
                             [TrajectorySegment.model_validate(s) for s in meta.get("segments", [])])


def read_trajectory_meta(path: str | Path) -> dict:
    """The ``meta.json`` of a trajectory NPZ, or the JSON ``Trajectory``'s fields but the
    sample lists (``robot``, ``model``, ``dt_s``, ``joint_names``); raises what
    :func:`read_trajectory` raises."""
    path = Path(path)
    try:
        if path.suffix.lower() == ".npz":
            with zipfile.ZipFile(path) as zf:
                meta = json.loads(zf.read("meta.json"))
            check_format_version(meta)
            return meta
        data = json.loads(path.read_text(encoding="utf-8"))
        return {k: data[k] for k in ("robot", "model", "dt_s", "joint_names") if k in data}
    except TrajectoryVersionError as exc:
        raise UserInputError(str(exc), path=path) from None
    except (OSError, KeyError, ValueError, zipfile.BadZipFile) as exc:
        raise UserInputError(f"not a readable trajectory file: {_reason(exc)}", path=path) from None


def read_trajectory(path: str | Path) -> SampledTrajectory:
    """Read a trajectory or trace file into a :class:`SampledTrajectory`.

    Receives the path of a ``.npz`` (format 2, or the format 1 of earlier olp versions)
    or ``.json`` (a :class:`Trajectory`, as earlier versions wrote ``link/*.trace.json``).
    Returns the samples bit for bit as written. Raises :class:`UserInputError` naming the
    file when it is missing, not a trajectory, or of a newer format version."""
    path = Path(path)
    try:
        if path.suffix.lower() == ".npz":
            with zipfile.ZipFile(path) as zf:
                meta = json.loads(zf.read("meta.json"))
                if check_format_version(meta) == VERSION:
                    return _read_v2(zf, meta)
                return _read_v1(zf, meta)
        return SampledTrajectory.from_model(Trajectory.model_validate_json(path.read_text(encoding="utf-8")))
    except TrajectoryVersionError as exc:
        raise UserInputError(str(exc), path=path) from None
    except (OSError, KeyError, ValueError, TypeError, zipfile.BadZipFile) as exc:
        raise UserInputError(f"not a readable trajectory file: {_reason(exc)}", path=path) from None


def _reason(exc: BaseException) -> str:
    """One line saying why a file did not read (an OSError's strerror, a missing member, the
    first line of a validation error)."""
    if isinstance(exc, OSError) and exc.strerror:
        return exc.strerror
    if isinstance(exc, KeyError):
        key = str(exc.args[0]) if exc.args else ""
        return key if " " in key else f"no {key!r} in it"
    text = str(exc).strip().splitlines()
    return " ".join(text[:2]) if text else type(exc).__name__


def trajectory_summary(path: str | Path) -> dict:
    """What a trajectory or trace file holds, for ``olp trajectory FILE``: its format and
    version, robot, model, samples, sampling period and duration (s), arc-on time (s), the
    program lines it passes, and per joint its unit and range (deg/mm). Raises what
    :func:`read_trajectory` raises."""
    path = Path(path)
    traj = read_trajectory(path)
    if path.suffix.lower() == ".npz":
        version = check_format_version(read_trajectory_meta(path))
        fmt = f"{FORMAT} {version}" if version == VERSION else "olp NPZ 1"
    else:
        fmt = "olp trajectory JSON"
    pos = np.asarray(traj.positions, float).reshape(len(traj.positions), len(traj.joint_names))
    units = traj.joint_units or [None] * len(traj.joint_names)
    return {"file": str(path), "format": fmt, "robot": traj.robot, "model": traj.model, "samples": len(pos),
            "dt_s": traj.dt_s, "duration_s": round(traj.duration_s, 6),
            "arc_on_s": round(float(np.count_nonzero(traj.arc_on)) * traj.dt_s, 6),
            "lines": int(len(np.unique(traj.line))) if len(traj.line) else 0,
            "joints": [{"name": n, "unit": u, "min": float(pos[:, j].min()) if len(pos) else None,
                        "max": float(pos[:, j].max()) if len(pos) else None}
                       for j, (n, u) in enumerate(zip(traj.joint_names, units))]}
