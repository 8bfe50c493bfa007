"""A block's geometry file → :class:`~olp_core.domain.BlockGeometry` (meshes in mm).

VRML97 files (``.wrl``, ``.vrml``, ``.wrz``, ``.wrl.gz``) are read by
:mod:`olp_tribon.vrml`; every other format trimesh loads (STL, OBJ, PLY, OFF, GLB, glTF,
3MF, DAE, ...) goes through ``trimesh.load(..., force="scene")`` and gives one mesh per
geometry instance of the scene, with the scene graph's transform applied.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np

from olp_core.domain import BlockGeometry, Mesh
from olp_core.errors import CadFileError
from olp_core.limits import MAX_COORDINATE, MAX_GEOMETRY_BYTES, MAX_MESHES, MAX_TRIANGLES, regular_file_bytes
from olp_tribon.vrml import meshes_from_vrml_file

VRML_SUFFIXES = (".wrl", ".vrml", ".wrz", ".wrl.gz", ".vrml.gz")


def is_vrml_path(path: str | Path) -> bool:
    """True for a VRML97 file name (case-insensitive suffix)."""
    name = Path(path).name.lower()
    return name.endswith(VRML_SUFFIXES)


def meshes_from_trimesh_file(path: str | Path, *, unit_mm: float = 1.0, source: str | None = None) -> list[Mesh]:
    """One mesh per geometry instance of the file trimesh loads, vertices in mm
    (file units × ``unit_mm``) after the scene graph transforms."""
    import trimesh

    source = source or str(path)
    data = regular_file_bytes(path, max_bytes=MAX_GEOMETRY_BYTES, what="a geometry file", error=CadFileError,
                              source=source)
    kind = Path(path).suffix.lower().lstrip(".")
    if kind == "stl":
        stl_problem(data, source)
    try:
        scene = trimesh.load(str(path), force="scene")  # by path: glTF and OBJ may name files beside it
    except Exception as exc:  # noqa: BLE001 - trimesh raises many types for bad files
        raise CadFileError(f"cannot read the geometry file: {type(exc).__name__}: {exc}", path=source) from None
    out: list[Mesh] = []
    used: set[str] = set()
    triangles = 0
    for node in scene.graph.nodes_geometry:
        transform, geom_name = scene.graph[node]
        geom = scene.geometry.get(geom_name)
        if not isinstance(geom, trimesh.Trimesh) or len(geom.faces) == 0:
            continue
        triangles += len(geom.faces)
        if triangles > MAX_TRIANGLES or len(out) >= MAX_MESHES:
            raise CadFileError(f"more than {MAX_TRIANGLES:,} triangles or {MAX_MESHES:,} meshes: at most that many "
                               "are accepted in one geometry file (docs/limits.md)", path=source)
        with np.errstate(over="ignore", invalid="ignore"):
            pts = trimesh.transform_points(np.asarray(geom.vertices, float), transform) * unit_mm
        if not np.all(np.abs(pts) <= MAX_COORDINATE):
            raise CadFileError(f"mesh {node!r} has vertices beyond {MAX_COORDINATE:,.0f} mm (or not finite) after "
                               "the scene's transforms and the unit (docs/limits.md)", path=source)
        name, k = str(node), 2
        while name in used:
            name, k = f"{node}_{k}", k + 1
        used.add(name)
        out.append(Mesh(name=name, vertices=[tuple(map(float, p)) for p in pts],
                        faces=[tuple(map(int, f)) for f in np.asarray(geom.faces, int)]))
    if not out:
        raise CadFileError("the geometry file has no triangle meshes: expected the block's plates", path=source)
    return out


def stl_problem(data: bytes, source: str) -> None:
    """Raise :class:`CadFileError` unless ``data`` is a binary STL (an 80-byte header, a
    triangle count n and exactly 84 + 50·n bytes) or an ASCII STL (text starting with
    ``solid`` and holding ``facet`` records)."""
    if len(data) >= 84:
        n = int.from_bytes(data[80:84], "little")
        if len(data) == 84 + 50 * n:
            return
    head = data[:4096].lstrip()
    if head[:5].lower() == b"solid":
        try:
            data.decode("ascii")
        except UnicodeDecodeError as exc:
            raise CadFileError(f"not an STL file: it starts like an ASCII STL but byte {exc.start} is not ASCII",
                               path=source) from None
        if b"facet" in data or b"endsolid" in data:
            return
        raise CadFileError("not an STL file: it starts with 'solid' but has no 'facet' records", path=source)
    said = int.from_bytes(data[80:84], "little") if len(data) >= 84 else None
    detail = (f"a binary STL of {said:,} triangles has {84 + 50 * said:,} bytes, this file has {len(data):,}"
              if said is not None else f"it has {len(data)} bytes, fewer than a binary STL's 84-byte header")
    raise CadFileError(f"not an STL file: {detail}, and it does not start with 'solid' (ASCII STL)", path=source)


def block_geometry_from_file(path: str | Path, *, unit_mm: float = 1.0, source: str | None = None,
                             warn: Callable[[str], None] | None = None) -> BlockGeometry:
    """The block geometry in ``path`` (VRML97 or any trimesh format), meshes in mm.

    Parameters
    ----------
    path : path
        The geometry file.
    unit_mm : float
        Millimetres per file unit.
    source : str, optional
        What to record as ``BlockGeometry.source`` and name in messages (default: ``path``).
    warn : callable, optional
        Receives one-line warnings.
    """
    from olp_core.limits import check_regular_file

    source = source or str(path)
    try:
        check_regular_file(path, what="a geometry file", error=CadFileError, source=source)
    except CadFileError as exc:
        if exc.message == "file not found":
            raise CadFileError("geometry file not found", path=source) from None
        raise
    if is_vrml_path(path):
        meshes = meshes_from_vrml_file(path, unit_mm=unit_mm, warn=warn, source=source)
    else:
        meshes = meshes_from_trimesh_file(path, unit_mm=unit_mm, source=source)
    return BlockGeometry(source=source, meshes=meshes)
