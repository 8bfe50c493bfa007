"""A GLB (binary glTF) of the static scene for web viewers, written with trimesh.

glTF is Y-up by specification: the scene's {W} (Z-up, metres) is rotated −90° about X
at the root (glTF x = X, y = Z, z = −Y). Each part is its own node and mesh with a flat
colour; seams are thin tubes (glTF lines have no portable width).
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np
import trimesh

from olp_core.scene.meshes import Part

Y_UP_FROM_Z_UP = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
"""glTF frame from {W}: a rotation of −90° about X."""


def glb_scene(parts: Sequence[Part]) -> trimesh.Scene:
    """A trimesh scene holding ``parts`` (meshes in {W}, m) in glTF's Y-up frame."""
    scene = trimesh.Scene()
    used: set[str] = set()
    for p in parts:
        name, n = p.name, 2
        while name in used:
            name, n = f"{p.name}_{n}", n + 1
        used.add(name)
        m = p.mesh.copy()
        m.apply_transform(Y_UP_FROM_Z_UP)
        rgba = np.array([*(int(round(255 * c)) for c in p.rgb), 255], np.uint8)
        m.visual = trimesh.visual.ColorVisuals(m, face_colors=np.tile(rgba, (len(m.faces), 1)))
        scene.add_geometry(m, node_name=name, geom_name=name)
    return scene


def write_glb(path: Path, parts: Sequence[Part]) -> None:
    """Write ``parts`` to ``path`` as GLB."""
    data = glb_scene(parts).export(file_type="glb")
    Path(path).write_bytes(data)
