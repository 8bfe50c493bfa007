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
    try:
        scene = trimesh.load(str(path), force="scene")
    except Exception as exc:  # noqa: BLE001 - trimesh raises many types for bad files
        raise CadFileError(f"cannot read the geometry file: {type(exc).__name__}: {exc}", path=source) from None
    out: list[Mesh] = []
    used: set[str] = set()
    for node in scene.graph.nodes_geometry:
        transform, geom_name = scene.graph[node]
        geom = scene.geometry.get(geom_name)
        if not isinstance(geom, trimesh.Trimesh) or len(geom.faces) == 0:
            continue
        pts = trimesh.transform_points(np.asarray(geom.vertices, float), transform) * unit_mm
        name, k = str(node), 2
        while name in used:
            name, k = f"{node}_{k}", k + 1
        used.add(name)
        out.append(Mesh(name=name, vertices=[tuple(map(float, p)) for p in pts],
                        faces=[tuple(map(int, f)) for f in np.asarray(geom.faces, int)]))
    if not out:
        raise CadFileError("the geometry file has no triangle meshes: expected the block's plates", path=source)
    return out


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
    source = source or str(path)
    if not Path(path).is_file():
        raise CadFileError("geometry file not found", path=source)
    if is_vrml_path(path):
        meshes = meshes_from_vrml_file(path, unit_mm=unit_mm, warn=warn, source=source)
    else:
        meshes = meshes_from_trimesh_file(path, unit_mm=unit_mm, source=source)
    return BlockGeometry(source=source, meshes=meshes)
