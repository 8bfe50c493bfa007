"""VRML97 block geometry: ``IndexedFaceSet`` (and ``Box``) shapes → triangle meshes.

Reads the scene graph nodes a CAD exporter writes for plates: ``Transform``
(``translation``, ``rotation``, ``scale``, ``scaleOrientation``, ``center``,
``children``), ``Group``/``Anchor``/``Billboard``/``Collision`` (``children``),
``Switch`` (the ``whichChoice`` child), ``LOD`` (the first level), ``Shape``
(``geometry``), ``IndexedFaceSet`` (``coord Coordinate { point [...] }``,
``coordIndex`` polygons separated by ``-1``, ``ccw``) and ``Box`` (``size``); ``DEF``
names and ``USE`` instances. Polygons are triangulated as fans. Other nodes (lights,
viewpoints, appearance, ``PROTO``/``ROUTE`` statements) are skipped.

Units: VRML97 says metres, but CAD exporters for ship blocks write millimetres, so
file units are taken as mm and multiplied by ``unit_mm`` (use ``unit_mm=1000`` for a
file in metres).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Union

import numpy as np

from olp_core.domain import Mesh
from olp_core.errors import CadFileError
from olp_core.limits import (
    MAX_COORDINATE,
    MAX_MESHES,
    MAX_NESTING,
    MAX_NODE_INSTANCES,
    MAX_TRIANGLES,
    MAX_VRML_BYTES,
    gunzip_capped,
    magnitude_problem,
    regular_file_bytes,
)
from olp_tribon.decoding import text_from_bytes
from olp_tribon.vrml_lexer import Token, vrml_tokens

Warn = Callable[[str], None]


@dataclass
class Node:
    """A parsed VRML node: its type, fields, DEF name and where it starts."""

    type: str
    token: Token
    fields: dict[str, "Value"] = field(default_factory=dict)
    def_name: str | None = None
    field_tokens: dict[str, Token] = field(default_factory=dict)


Value = Union[Node, None, list]  # a node, NULL, or a list of tokens / nodes


class _VrmlParser:
    def __init__(self, tokens: list[Token], source: str | None, last_line: int) -> None:
        self.t = tokens
        self.i = 0
        self.path = source
        self.defs: dict[str, Node] = {}
        self.last_line = last_line
        self.depth = 0

    def error(self, message: str, tok: Token | None) -> CadFileError:
        if tok is None:
            return CadFileError(f"unexpected end of file: {message}", path=self.path, line=self.last_line)
        return CadFileError(message, path=self.path, line=tok.line, column=tok.col)

    def peek(self, k: int = 0) -> Token | None:
        j = self.i + k
        return self.t[j] if j < len(self.t) else None

    def take(self, what: str) -> Token:
        tok = self.peek()
        if tok is None:
            raise self.error(f"expected {what}", None)
        self.i += 1
        return tok

    def expect(self, text: str, what: str | None = None) -> Token:
        tok = self.peek()
        if tok is None or tok.text != text:
            got = "the end of the file" if tok is None else repr(tok.text)
            if tok is None:
                raise self.error(f"expected {what or repr(text)}", None)
            raise self.error(f"expected {what or repr(text)}, got {got}", tok)
        self.i += 1
        return tok

    def word(self, what: str) -> Token:
        tok = self.take(what)
        if tok.kind != "word" or tok.is_number:
            raise self.error(f"expected {what}, got {tok.text!r}", tok)
        return tok

    # ---------------------------------------------------------------- statements
    def scene(self) -> list[Node]:
        nodes: list[Node] = []
        while self.peek() is not None:
            node = self.statement()
            if node is not None:
                nodes.append(node)
        return nodes

    def skip_balanced(self, open_: str, close: str) -> None:
        start = self.expect(open_)
        depth = 1
        while depth:
            tok = self.peek()
            if tok is None:
                raise self.error(f"expected {close!r} to close {open_!r} of line {start.line}", None)
            self.i += 1
            if tok.kind == "punct":
                depth += {open_: 1, close: -1}.get(tok.text, 0)

    def statement(self) -> Node | None:
        """A node statement, or None for ROUTE/PROTO/EXTERNPROTO (skipped)."""
        tok = self.peek()
        assert tok is not None
        if tok.text == "ROUTE":
            self.i += 1
            self.word("a ROUTE source node.event")
            self.expect("TO", "'TO' in ROUTE")
            self.word("a ROUTE target node.event")
            return None
        if tok.text == "PROTO":
            self.i += 1
            self.word("a PROTO name")
            self.skip_balanced("[", "]")
            self.skip_balanced("{", "}")
            return None
        if tok.text == "EXTERNPROTO":
            self.i += 1
            self.word("an EXTERNPROTO name")
            self.skip_balanced("[", "]")
            if self.peek() is not None and self.peek().text == "[":
                self.skip_balanced("[", "]")
            else:
                url = self.take("an EXTERNPROTO url")
                if url.kind != "string":
                    raise self.error(f"expected an EXTERNPROTO url string, got {url.text!r}", url)
            return None
        return self.node()

    def node(self) -> Node | None:
        """``[DEF name] Type { body }``, ``USE name`` or ``NULL``; a node nested more than
        :data:`~olp_core.limits.MAX_NESTING` deep is an error (not a recursion overflow)."""
        tok = self.peek()
        if tok is not None and self.depth >= MAX_NESTING:
            raise self.error(f"nodes nested more than {MAX_NESTING} deep: at most that is accepted "
                             "(docs/limits.md)", tok)
        self.depth += 1
        try:
            return self._node()
        finally:
            self.depth -= 1

    def _node(self) -> Node | None:
        tok = self.take("a node")
        if tok.text == "NULL":
            return None
        if tok.text == "USE":
            name = self.word("a DEF name after USE")
            if name.text not in self.defs:
                raise self.error(f"USE {name.text!r} names no node DEFined before it", name)
            return self.defs[name.text]
        def_name = None
        if tok.text == "DEF":
            def_name = self.word("a name after DEF").text
            tok = self.take("a node type after DEF")
        if tok.kind != "word" or tok.is_number or tok.text in ("TRUE", "FALSE"):
            raise self.error(f"expected a node type (Transform, Shape, IndexedFaceSet, ...), got {tok.text!r}", tok)
        node = Node(tok.text, tok, def_name=def_name)
        if def_name is not None:
            self.defs[def_name] = node
        self.expect("{", f"'{{' after {tok.text}")
        while True:
            nxt = self.peek()
            if nxt is None:
                raise self.error(f"expected '}}' to close {tok.text} of line {tok.line}", None)
            if nxt.text == "}":
                self.i += 1
                return node
            if nxt.text in ("ROUTE", "PROTO", "EXTERNPROTO"):
                self.statement()
                continue
            name = self.word(f"a field name of {tok.text} or '}}'")
            if name.text in ("eventIn", "eventOut"):  # Script interface: type and name
                self.word("an event type")
                self.word("an event name")
                continue
            if name.text in ("field", "exposedField"):
                self.word("a field type")
                name = self.word("a field name")
            if self.peek() is not None and self.peek().text == "IS":
                self.i += 1
                self.word("a PROTO field name after IS")
                continue
            node.fields[name.text] = self.value(name)
            node.field_tokens[name.text] = name

    def value(self, name: Token) -> Value:
        tok = self.peek()
        if tok is None:
            raise self.error(f"expected a value for field {name.text!r}", None)
        if tok.text == "[":
            self.i += 1
            items: list = []
            while True:
                nxt = self.peek()
                if nxt is None:
                    raise self.error(f"expected ']' to close the list of field {name.text!r} (line {tok.line})",
                                     None)
                if nxt.text == "]":
                    self.i += 1
                    return items
                if self.starts_node():
                    n = self.node()
                    if n is not None:
                        items.append(n)
                elif nxt.kind == "string" or nxt.is_number or nxt.text in ("TRUE", "FALSE"):
                    items.append(nxt)
                    self.i += 1
                else:
                    raise self.error(f"expected a number, string or node in field {name.text!r}, got {nxt.text!r}",
                                     nxt)
        if self.starts_node():
            return self.node()
        items = []
        while (nxt := self.peek()) is not None and (nxt.kind == "string" or nxt.is_number
                                                     or nxt.text in ("TRUE", "FALSE")):
            items.append(nxt)
            self.i += 1
        if not items:
            got = repr(tok.text)
            raise self.error(f"expected a value for field {name.text!r}, got {got}", tok)
        return items

    def starts_node(self) -> bool:
        tok = self.peek()
        if tok is None or tok.kind != "word":
            return False
        if tok.text in ("DEF", "USE", "NULL"):
            return True
        nxt = self.peek(1)
        return not tok.is_number and nxt is not None and nxt.text == "{"


# -------------------------------------------------------------------- field values
def _numbers(node: Node, name: str, default: list[float] | None, count: int | None, source: str | None) -> list[float]:
    """Field ``name`` of ``node`` as numbers; ``count`` checks an SF field's size."""
    if name not in node.fields:
        if default is None:
            raise CadFileError(f"{node.type} needs field {name!r}", path=source, line=node.token.line,
                               column=node.token.col)
        return list(default)
    value = node.fields[name]
    where = node.field_tokens[name]
    if not isinstance(value, list) or any(not isinstance(v, Token) or not v.is_number for v in value):
        raise CadFileError(f"expected numbers in field {name!r} of {node.type}", path=source, line=where.line,
                           column=where.col)
    if count is not None and len(value) != count:
        raise CadFileError(f"expected {count} numbers in field {name!r} of {node.type}, got {len(value)}",
                           path=source, line=where.line, column=where.col)
    out = [v.number() for v in value]
    for v, tok in zip(out, value):
        why = magnitude_problem(v, limit=MAX_COORDINATE, unit="file units")
        if why is not None:
            text = tok.text if len(tok.text) <= 40 else tok.text[:37] + "..."
            raise CadFileError(f"number {text!r} in field {name!r} of {node.type} {why}",
                               path=source, line=tok.line, column=tok.col)
    return out


def _bool(node: Node, name: str, default: bool, source: str | None) -> bool:
    value = node.fields.get(name)
    if value is None:
        return default
    if isinstance(value, list) and len(value) == 1 and value[0].text in ("TRUE", "FALSE"):
        return value[0].text == "TRUE"
    where = node.field_tokens[name]
    raise CadFileError(f"expected TRUE or FALSE in field {name!r} of {node.type}", path=source, line=where.line,
                       column=where.col)


def _children(node: Node, name: str = "children") -> list[Node]:
    value = node.fields.get(name)
    if value is None:
        return []
    if isinstance(value, Node):
        return [value]
    return [v for v in value if isinstance(v, Node)]


def transform_matrix(node: Node, source: str | None = None) -> np.ndarray:
    """The 4×4 matrix of a VRML97 ``Transform`` (§6.52):
    ``T · C · R · SR · S · SR⁻¹ · C⁻¹`` (translation and center in file units, rotation
    angles in radians as VRML writes them)."""
    import trimesh.transformations as tf

    t = _numbers(node, "translation", [0, 0, 0], 3, source)
    c = _numbers(node, "center", [0, 0, 0], 3, source)
    r = _numbers(node, "rotation", [0, 0, 1, 0], 4, source)
    s = _numbers(node, "scale", [1, 1, 1], 3, source)
    so = _numbers(node, "scaleOrientation", [0, 0, 1, 0], 4, source)

    def rot(axis_angle: list[float]) -> np.ndarray:
        axis, angle = np.asarray(axis_angle[:3], float), axis_angle[3]
        if angle == 0.0 or not np.any(axis):
            return np.eye(4)
        return tf.rotation_matrix(angle, axis)

    sr = rot(so)
    return (tf.translation_matrix(t) @ tf.translation_matrix(c) @ rot(r) @ sr @ np.diag([*s, 1.0])
            @ sr.T @ tf.translation_matrix(np.negative(c)))


# -------------------------------------------------------------------- meshes
class _MeshCollector:
    def __init__(self, source: str | None, unit_mm: float, warn: Warn) -> None:
        self.path = source
        self.unit = unit_mm
        self.warn = warn
        self.meshes: list[Mesh] = []
        self.names: set[str] = set()
        self.warned: set[str] = set()
        self.instances = 0
        self.triangles = 0

    def warn_once(self, key: str, message: str) -> None:
        if key not in self.warned:
            self.warned.add(key)
            self.warn(message)

    def unique(self, name: str) -> str:
        out, k = name, 2
        while out in self.names:
            out, k = f"{name}_{k}", k + 1
        self.names.add(out)
        return out

    def walk(self, node: Node, matrix: np.ndarray, label: str | None, depth: int = 0) -> None:
        if depth > MAX_NESTING:
            raise CadFileError(f"VRML nodes nested more than {MAX_NESTING} deep (a USE cycle?)", path=self.path,
                               line=node.token.line, column=node.token.col)
        self.instances += 1
        if self.instances > MAX_NODE_INSTANCES:
            raise CadFileError(f"more than {MAX_NODE_INSTANCES:,} node instances (USE repeats nodes): at most that "
                               "many are accepted (docs/limits.md)", path=self.path, line=node.token.line,
                               column=node.token.col)
        label = node.def_name or label
        kind = node.type
        if kind == "Transform":
            m = matrix @ transform_matrix(node, self.path)
            for child in _children(node):
                self.walk(child, m, label, depth + 1)
        elif kind in ("Group", "Anchor", "Billboard", "Collision"):
            for child in _children(node):
                self.walk(child, matrix, label, depth + 1)
        elif kind == "Switch":
            which = int(_numbers(node, "whichChoice", [-1], 1, self.path)[0])
            choices = _children(node, "choice") or _children(node)
            if 0 <= which < len(choices):
                self.walk(choices[which], matrix, label, depth + 1)
        elif kind == "LOD":
            levels = _children(node, "level") or _children(node)
            if levels:
                self.walk(levels[0], matrix, label, depth + 1)
        elif kind == "Shape":
            geometry = node.fields.get("geometry")
            if isinstance(geometry, Node):
                self.shape(geometry, matrix, geometry.def_name or label)
        elif kind == "Inline":
            self.warn_once("Inline", f"{self.path}:{node.token.line}: Inline nodes are not followed; "
                                     "their geometry is missing")

    def shape(self, geometry: Node, matrix: np.ndarray, label: str | None) -> None:
        if geometry.type == "IndexedFaceSet":
            vertices, faces = self.indexed_face_set(geometry)
        elif geometry.type == "Box":
            import trimesh

            size = _numbers(geometry, "size", [2, 2, 2], 3, self.path)
            box = trimesh.creation.box(extents=size)
            vertices, faces = np.asarray(box.vertices, float), np.asarray(box.faces, int)
        else:
            self.warn_once(geometry.type, f"{self.path}:{geometry.token.line}: {geometry.type} geometry is not "
                                          "read (only IndexedFaceSet and Box)")
            return
        if len(faces) == 0:
            return
        where = dict(path=self.path, line=geometry.token.line, column=geometry.token.col)
        self.triangles += len(faces)
        if self.triangles > MAX_TRIANGLES:
            raise CadFileError(f"more than {MAX_TRIANGLES:,} triangles: at most that many are accepted in one "
                               "geometry file (docs/limits.md)", **where)
        if len(self.meshes) >= MAX_MESHES:
            raise CadFileError(f"more than {MAX_MESHES:,} shapes: at most that many meshes are accepted in one "
                               "geometry file (docs/limits.md)", **where)
        with np.errstate(over="ignore", invalid="ignore"):
            homo = np.c_[vertices, np.ones(len(vertices))] @ matrix.T
            pts = homo[:, :3] * self.unit
        if not np.all(np.abs(pts) <= MAX_COORDINATE):  # also catches inf and nan
            raise CadFileError(f"{geometry.type} vertices lie beyond {MAX_COORDINATE:,.0f} mm after the Transform "
                               "chain and the unit (docs/limits.md)", **where)
        name = self.unique(label or f"shape_{len(self.meshes) + 1}")
        self.meshes.append(Mesh(name=name, vertices=[tuple(map(float, p)) for p in pts],
                                faces=[tuple(map(int, f)) for f in faces]))

    def indexed_face_set(self, node: Node) -> tuple[np.ndarray, np.ndarray]:
        coord = node.fields.get("coord")
        if not isinstance(coord, Node) or coord.type != "Coordinate":
            raise CadFileError("IndexedFaceSet needs 'coord Coordinate { point [...] }'", path=self.path,
                               line=node.token.line, column=node.token.col)
        flat = _numbers(coord, "point", [], None, self.path)
        if len(flat) % 3:
            where = coord.field_tokens.get("point", coord.token)
            raise CadFileError(f"Coordinate point needs x y z triples, got {len(flat)} numbers", path=self.path,
                               line=where.line, column=where.col)
        vertices = np.asarray(flat, float).reshape(-1, 3)
        raw = node.fields.get("coordIndex", [])
        if not isinstance(raw, list):
            where = node.field_tokens["coordIndex"]
            raise CadFileError("expected a list of indices in coordIndex", path=self.path, line=where.line,
                               column=where.col)
        ccw = _bool(node, "ccw", True, self.path)
        convex = _bool(node, "convex", True, self.path)
        faces: list[tuple[int, int, int]] = []
        polygon: list[int] = []
        for tok in [*raw, None]:
            if tok is not None:
                if (not isinstance(tok, Token) or not tok.is_number or not math.isfinite(tok.number())
                        or tok.number() != int(tok.number())):
                    where = tok.token if isinstance(tok, Node) else tok
                    raise CadFileError(f"expected an integer index in coordIndex, got {where.text!r}", path=self.path,
                                       line=where.line, column=where.col)
                k = int(tok.number())
                if k >= 0:
                    if k >= len(vertices):
                        raise CadFileError(f"coordIndex {k} is out of range: the Coordinate has {len(vertices)} "
                                           f"points (0..{len(vertices) - 1})", path=self.path, line=tok.line,
                                           column=tok.col)
                    polygon.append(k)
                    continue
                if k != -1:
                    raise CadFileError(f"expected an index >= 0 or -1 in coordIndex, got {k}", path=self.path,
                                       line=tok.line, column=tok.col)
            if polygon:
                if len(polygon) < 3:
                    self.warn_once("short", f"{self.path}: polygons with fewer than 3 points are skipped")
                elif len(polygon) > 3 and not convex:
                    self.warn_once("concave", f"{self.path}: IndexedFaceSet with convex FALSE: polygons are "
                                              "triangulated as fans, which is wrong for concave polygons")
                for a in range(1, len(polygon) - 1):
                    tri = (polygon[0], polygon[a], polygon[a + 1])
                    if len(set(tri)) == 3:
                        faces.append(tri if ccw else (tri[0], tri[2], tri[1]))
            polygon = []
        return vertices, np.asarray(faces, int).reshape(-1, 3)


def meshes_from_vrml_text(text: str, *, source: str | None = None, unit_mm: float = 1.0,
                          warn: Warn | None = None) -> list[Mesh]:
    """The triangle meshes of VRML97 ``text``, one per ``Shape`` instance, in mm.

    Parameters
    ----------
    text : str
        VRML97 text (``#VRML V2.0 utf8`` header; a missing header is accepted).
    source : str, optional
        File name for messages.
    unit_mm : float
        Millimetres per file unit (1.0: the file is in mm; 1000.0: in metres).
    warn : callable, optional
        Receives one-line warnings (skipped node types, ...).

    Returns
    -------
    list of Mesh
        Vertices (n, 3) in mm after the ``Transform`` chain, faces (m, 3) triangles.

    Raises
    ------
    CadFileError
        For malformed VRML (with line and column), VRML 1.0, or a file with no shapes.
    """
    first = text.lstrip("\ufeff").split("\n", 1)[0].strip()
    if first.startswith("#VRML") and not first.startswith("#VRML V2.0"):
        raise CadFileError(f"unsupported VRML version {first!r}: expected '#VRML V2.0 utf8' (VRML97)", path=source,
                           line=1, column=1)
    tokens = vrml_tokens(text, source=source)
    last_line = text.replace("\r\n", "\n").replace("\r", "\n").rstrip("\n").count("\n") + 1
    parser = _VrmlParser(tokens, source, last_line)
    roots = parser.scene()
    collector = _MeshCollector(source, unit_mm, warn or (lambda message: None))
    for root in roots:
        collector.walk(root, np.eye(4), None)
    if not collector.meshes:
        raise CadFileError("the VRML file has no IndexedFaceSet or Box shapes: expected the block's plates",
                           path=source)
    return collector.meshes


def meshes_from_vrml_file(path: str | Path, *, unit_mm: float = 1.0, warn: Warn | None = None,
                          source: str | None = None) -> list[Mesh]:
    """:func:`meshes_from_vrml_text` of a ``.wrl`` file (gzip-compressed files too), mm.

    The file and its inflated text are each at most
    :data:`~olp_core.limits.MAX_VRML_BYTES` (inflated in a stream, so a small file
    that inflates to gigabytes is refused after reading that many bytes)."""
    source = source or str(path)
    data = regular_file_bytes(path, max_bytes=MAX_VRML_BYTES, what="a VRML97 geometry file", error=CadFileError,
                              source=source)
    if data[:2] == b"\x1f\x8b":
        data = gunzip_capped(data, max_bytes=MAX_VRML_BYTES, source=source, what="a VRML97 geometry file",
                             error=CadFileError)
    text = text_from_bytes(data, source=source, expected="a VRML97 file")
    return meshes_from_vrml_text(text, source=source, unit_mm=unit_mm, warn=warn)
