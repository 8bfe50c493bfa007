"""The ``tribon`` CAD reader: TRIBON welding information files (seed 1 §4.1, Fig. 10)
plus the block's geometry (VRML97 or any mesh trimesh loads).

This module is imported when the plugin registers, so it imports nothing heavy at
module level: the parser (numpy through :mod:`olp_core.domain`), the VRML reader and
trimesh are imported inside the methods.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import TYPE_CHECKING

from pydantic import Field

from olp_core.errors import CadFileError
from olp_core.stages import CadReader
from olp_core.stages import Options as StageOptions

if TYPE_CHECKING:
    from olp_core.stages import ReadInputs
    from olp_core.context import StageContext
    from olp_core.domain import Block
    from olp_tribon.parser import Note

_EXPECTED = "a TRIBON welding information file"
_SNIFF = re.compile(r"BEGIN_INFO(?![A-Za-z0-9_])", re.IGNORECASE)


def block_from_text(text: str, *, source: str = "<string>") -> "Block":
    """Parse the text of a TRIBON welding information file (no geometry, no length check).

    Parameters
    ----------
    text : str
        The file's text; CRLF, CR or LF line ends; a leading byte-order mark is dropped.
    source : str
        Name used in error messages and stored as ``Block.source``.

    Returns
    -------
    Block
        Joints, welds (unit torch vectors, segments in {O}, mm), parts, ``base``
        (x, y, z in mm, rz in deg) and ``info`` when the file has them.

    Raises
    ------
    CadFileError
        One line naming ``source``, line, column and what was expected.
    """
    from olp_tribon.decoding import checked_text
    from olp_tribon.parser import parse_welding_information

    return parse_welding_information(checked_text(text, source=source, expected=_EXPECTED), source=source).block


def looks_like_welding_information(head: bytes) -> bool:
    """True when ``head`` is text whose first line that is not blank or a ``//``/``#``
    comment starts with ``BEGIN_INFO`` (any case), after an optional byte-order mark."""
    from olp_tribon.decoding import head_text

    text = head_text(head)
    if text is None:
        return False
    for line in re.split(r"\r\n|\r|\n", text):
        s = line.strip()
        if not s or s.startswith(("//", "#")):
            continue
        return _SNIFF.match(s) is not None
    return False


class TribonReader(CadReader):
    """TRIBON welding information file (seed 1 Fig. 10) with VRML/mesh block geometry."""

    class Options(StageOptions):
        """Options of the ``tribon`` reader.

        - ``geometry``: the block's geometry file, relative to the CAD file's folder
          (VRML97 ``.wrl`` or any mesh format trimesh loads); none by default.
        - ``geometry_unit_mm``: millimetres per geometry file unit (1000 for metres).
        - ``length_tolerance_mm``: allowed difference between a weld's declared length
          and the length of its segments, and gap between consecutive segments, mm.
        - ``strict_lengths``: a declared-length mismatch is an error, not a warning.
        """

        geometry: str | None = None
        geometry_unit_mm: float = Field(default=1.0, gt=0)
        length_tolerance_mm: float = Field(default=1.0, ge=0)
        strict_lengths: bool = False

    options: "TribonReader.Options"

    def __init__(self, options: "TribonReader.Options | None" = None) -> None:
        super().__init__(options)
        self.warnings: list[str] = []
        """Warnings of the last :meth:`read`, each ``file:line: message``."""

    @classmethod
    def sniff(cls, head: bytes) -> bool:
        return looks_like_welding_information(head)

    def run(self, inputs: "ReadInputs", ctx: "StageContext | None" = None) -> "Block":
        """Read a welding information file (and the geometry option's file).

        Parameters
        ----------
        inputs : ReadInputs
            ``inputs.path``: the welding information file.
        ctx : StageContext, optional
            Warnings also go to ``ctx.warn``.

        Returns
        -------
        Block
            In the object frame {O}, mm; ``geometry`` filled when the option is set.

        Raises
        ------
        CadFileError
            Bad input (file, line, column); a declared-length mismatch when
            ``strict_lengths``.
        """
        path = inputs.path
        from olp_core.limits import MAX_TEXT_CAD_BYTES, regular_file_bytes
        from olp_tribon.checks import length_mismatches, segment_gaps, welds_outside_geometry
        from olp_tribon.decoding import text_from_bytes
        from olp_tribon.parser import parse_welding_information

        self.warnings = []
        path = Path(path)
        source = str(path)
        data = regular_file_bytes(path, max_bytes=MAX_TEXT_CAD_BYTES, what=_EXPECTED, error=CadFileError)
        text = text_from_bytes(data, source=source, expected=_EXPECTED)
        parsed = parse_welding_information(text, source=source)
        opts = self.options
        mismatches = length_mismatches(parsed, opts.length_tolerance_mm)
        if mismatches and opts.strict_lengths:
            first = mismatches[0]
            raise CadFileError(first.message + " (strict_lengths)", path=source, line=first.line, column=first.col)
        notes = [*parsed.notes, *mismatches, *segment_gaps(parsed, opts.length_tolerance_mm)]
        block = parsed.block
        if opts.geometry:
            from olp_tribon.meshes import block_geometry_from_file

            geometry_path = path.parent / opts.geometry
            block.geometry = block_geometry_from_file(geometry_path, unit_mm=opts.geometry_unit_mm,
                                                      source=str(geometry_path), warn=lambda m: self._warn(m, ctx))
            notes += welds_outside_geometry(parsed, block.geometry)
        for note in sorted(notes, key=lambda n: n.line):
            self._warn(self._located(source, note), ctx)
        return block

    @staticmethod
    def _located(source: str, note: "Note") -> str:
        where = f"{source}:{note.line}" + (f":{note.col}" if note.col is not None else "")
        return f"{where}: {note.message}"

    def _warn(self, message: str, ctx: "StageContext | None") -> None:
        self.warnings.append(message)
        if ctx is not None:
            ctx.warn(message)
