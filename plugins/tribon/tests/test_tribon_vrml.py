"""VRML97 IndexedFaceSet geometry: transforms, DEF/USE, fans, units, errors."""

from __future__ import annotations

import gzip
import math

import numpy as np
import pytest

from olp_core.errors import CadFileError
from olp_tribon.vrml import meshes_from_vrml_file, meshes_from_vrml_text

# a 100 mm cube centred on the origin, six quads, inside a Transform:
# scale 2, rotation 90 deg about Z, translation (100, 200, 300)
CUBE = """#VRML V2.0 utf8
# a plate of block S6G9
DEF PLATE_T Transform {
  translation 100 200 300
  rotation 0 0 1 1.5707963267948966
  scale 2 2 2
  children [
    DEF cube Shape {
      appearance Appearance { material Material { diffuseColor 0.8 0.8 0.8 } }
      geometry IndexedFaceSet {
        coord Coordinate {
          point [ -50 -50 -50, 50 -50 -50, 50 50 -50, -50 50 -50,
                  -50 -50 50, 50 -50 50, 50 50 50, -50 50 50 ]
        }
        coordIndex [ 0 3 2 1 -1, 4 5 6 7 -1, 0 1 5 4 -1,
                     1 2 6 5 -1, 2 3 7 6 -1, 3 0 4 7 ]
      }
    }
  ]
}
"""


def test_cube_vertices_faces_bounds():
    meshes = meshes_from_vrml_text(CUBE, source="cube.wrl")
    assert len(meshes) == 1
    m = meshes[0]
    assert m.name == "cube"
    assert len(m.vertices) == 8 and len(m.faces) == 12
    # (-50,-50,-50) -> scale (-100,-100,-100) -> Rz(90) (100,-100,-100) -> +T (200,100,200)
    assert m.vertices[0] == pytest.approx((200.0, 100.0, 200.0), abs=1e-9)
    lo, hi = np.min(m.vertices, axis=0), np.max(m.vertices, axis=0)
    assert lo == pytest.approx([0.0, 100.0, 200.0], abs=1e-9)
    assert hi == pytest.approx([200.0, 300.0, 400.0], abs=1e-9)
    # fans of the quads: (0 3 2 1) -> (0 3 2), (0 2 1)
    assert m.faces[:2] == [(0, 3, 2), (0, 2, 1)]
    tm = m.to_trimesh()
    assert tm.is_watertight and tm.is_winding_consistent
    assert tm.volume == pytest.approx(200.0 ** 3, rel=1e-12)  # outward (ccw) faces: positive volume


def _vrml_from_trimesh(mesh, name="plate"):
    pts = ",\n".join(" ".join(repr(float(c)) for c in v) for v in mesh.vertices)
    idx = ",\n".join(" ".join(str(int(i)) for i in f) + " -1" for f in mesh.faces)
    return (f"#VRML V2.0 utf8\nDEF {name} Shape {{ geometry IndexedFaceSet {{\n"
            f" coord Coordinate {{ point [ {pts} ] }}\n coordIndex [ {idx} ]\n}} }}\n")


def test_round_trip_of_a_trimesh_box():
    import trimesh

    box = trimesh.creation.box(extents=(3000.0, 1500.0, 12.5))
    m, = meshes_from_vrml_text(_vrml_from_trimesh(box))
    assert np.array_equal(np.asarray(m.vertices), box.vertices)
    assert np.array_equal(np.asarray(m.faces), box.faces)
    assert (len(m.vertices), len(m.faces)) == (8, 12)
    assert m.to_trimesh().bounds.tolist() == [[-1500.0, -750.0, -6.25], [1500.0, 750.0, 6.25]]


def test_def_use_instances_ccw_units_and_box():
    text = """#VRML V2.0 utf8
Group { children [
  DEF tri Shape { geometry IndexedFaceSet { ccw FALSE
      coord DEF C Coordinate { point [0 0 0, 1 0 0, 0 1 0] } coordIndex [0 1 2] } }
  Transform { translation 0 0 5 children USE tri }
  Transform { center 1 1 0 rotation 0 0 1 3.141592653589793 children [ Shape { geometry Box { size 2 4 6 } } ] }
  DirectionalLight { direction 0 0 -1 }
  Shape { geometry Sphere { radius 3 } }
] }
ROUTE a.b TO c.d
"""
    warnings = []
    meshes = meshes_from_vrml_text(text, unit_mm=1000.0, warn=warnings.append, source="g.wrl")
    assert [m.name for m in meshes] == ["tri", "tri_2", "shape_3"]
    assert meshes[0].faces == [(0, 2, 1)]  # ccw FALSE flipped to counter-clockwise
    assert meshes[1].vertices == [(0.0, 0.0, 5000.0), (1000.0, 0.0, 5000.0), (0.0, 1000.0, 5000.0)]
    box = meshes[2].to_trimesh()
    assert (len(meshes[2].vertices), len(meshes[2].faces)) == (8, 12)
    # rotated 180 deg about the centre (1, 1, 0): the box centred at the origin moves to (2, 2, 0)
    assert box.bounds == pytest.approx(np.array([[1000.0, 0.0, -3000.0], [3000.0, 4000.0, 3000.0]]), abs=1e-9)
    assert warnings == ["g.wrl:8: Sphere geometry is not read (only IndexedFaceSet and Box)"]


def test_scale_orientation_and_nested_transforms():
    text = """#VRML V2.0 utf8
Transform { translation 10 0 0 children
  Transform { scale 2 1 1 scaleOrientation 0 0 1 1.5707963267948966 children
    Shape { geometry IndexedFaceSet { coord Coordinate { point [0 0 0, 1 0 0, 0 1 0] } coordIndex [0 1 2 -1] } }
  }
}
"""
    m, = meshes_from_vrml_text(text)
    # the scale acts along the rotated axes: x stays, y doubles
    assert np.asarray(m.vertices) == pytest.approx(np.array([[10, 0, 0], [11, 0, 0], [10, 2, 0]]), abs=1e-12)


def test_gzip_file_and_crlf(tmp_path):
    p = tmp_path / "cube.wrl.gz"
    p.write_bytes(gzip.compress(CUBE.replace("\n", "\r\n").encode(), mtime=0))
    m, = meshes_from_vrml_file(p)
    assert len(m.faces) == 12


VRML_ERRORS = {
    "index out of range": ("#VRML V2.0 utf8\nShape { geometry IndexedFaceSet {\n coord Coordinate { point [0 0 0, "
                           "1 0 0, 0 1 0] }\n coordIndex [0 1 2 -1 0 2 3] } }\n", 4, 27,
                           "coordIndex 3 is out of range: the Coordinate has 3 points (0..2)"),
    "unclosed node": ("#VRML V2.0 utf8\nShape { geometry IndexedFaceSet {\n coord Coordinate { point [0 0 0] }\n",
                      3, None, "unexpected end of file: expected '}' to close IndexedFaceSet of line 2"),
    "unclosed list": ("#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { coord Coordinate { point [0 0 0\n",
                      2, None, "expected ']' to close the list of field 'point' (line 2)"),
    "points not triples": ("#VRML V2.0 utf8\nShape { geometry IndexedFaceSet {\n coord Coordinate {\n  point [0 0 "
                           "0, 1 0] }\n coordIndex [0 1 2] } }\n", 4, 3,
                           "Coordinate point needs x y z triples, got 5 numbers"),
    "USE of undefined name": ("#VRML V2.0 utf8\nTransform { children [ USE plate ] }\n", 2, 28,
                              "USE 'plate' names no node DEFined before it"),
    "VRML 1.0": ("#VRML V1.0 ascii\nSeparator { }\n", 1, 1, "unsupported VRML version '#VRML V1.0 ascii'"),
    "bad field value": ("#VRML V2.0 utf8\nTransform { translation 1 2 children [] }\n", 2, 13,
                        "expected 3 numbers in field 'translation' of Transform, got 2"),
    "number as node type": ("#VRML V2.0 utf8\n12 { }\n", 2, 1, "expected a node type"),
    "no shapes": ("#VRML V2.0 utf8\nWorldInfo { title \"empty\" }\n", None, None,
                  "the VRML file has no IndexedFaceSet or Box shapes"),
    "non-integer index": ("#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { coord Coordinate { point [0 0 0] }\n"
                          "  coordIndex [0 1.5 2] } }\n", 3, 17, "expected an integer index in coordIndex, got '1.5'"),
    "unterminated string": ("#VRML V2.0 utf8\nWorldInfo { title \"abc\n", 2, 19, "unterminated string"),
}


@pytest.mark.parametrize("name", list(VRML_ERRORS))
def test_vrml_errors(name):
    text, line, col, fragment = VRML_ERRORS[name]
    with pytest.raises(CadFileError) as err:
        meshes_from_vrml_text(text, source="g.wrl")
    e = err.value
    assert (e.path, e.line, e.column) == ("g.wrl", line, col), str(e)
    assert fragment in e.message, e.message


def test_rotation_matrix_matches_axis_angle():
    from olp_tribon.vrml import Node, transform_matrix
    from olp_tribon.vrml_lexer import Token

    def toks(*vals):
        return [Token(repr(v), 1, 1, "word") for v in vals]

    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    n = Node("Transform", Token("Transform", 1, 1, "word"),
             fields={"rotation": toks(1.0, 2.0, 2.0, math.pi / 3)},
             field_tokens={"rotation": Token("rotation", 1, 1, "word")})
    m = transform_matrix(n)
    # Rodrigues: R v = v cos + (k x v) sin + k (k.v)(1 - cos)
    v = np.array([3.0, -1.0, 0.5])
    c, s = math.cos(math.pi / 3), math.sin(math.pi / 3)
    expected = v * c + np.cross(axis, v) * s + axis * np.dot(axis, v) * (1 - c)
    assert m[:3, :3] @ v == pytest.approx(expected, abs=1e-12)
