"""Inputs the coverage-guided fuzzers of bench/fuzz/ found, each once a crash (an exception
other than CadFileError), now one line naming file, line and column."""

from __future__ import annotations

import pytest

from olp_core.errors import CadFileError
from olp_tribon.reader import block_from_text

HEAD = "BEGIN_INFO\n'B1';\nBEGIN_JOINT\nJ1; A; B; 12; 10;\nBEGIN_WELD\nW1;V;0,0,1;;\nBEGIN_SEGMENT\n"
TAIL = "END_SEGMENT\nEND_WELD\nEND_JOINT\nEND_INFO\n"


@pytest.mark.parametrize("segment, col, message", [
    # fuzz_tribon, 131,244 runs: IndexError (a segment line that starts with ';')
    (";  0,100,0; 0,0,0 0,200,0;", 1, "got an empty field"),
    ("0,100,0; ; 0,0,0 0,200,0;", 9, "got an empty field"),
    ("0,100,0 0,0,0 0,200,0;", 9, "expected ';' after the start point"),
])
def test_segment_lines_with_an_empty_field(segment, col, message):
    with pytest.raises(CadFileError) as err:
        block_from_text(HEAD + segment + "\n" + TAIL, source="f.wld")
    assert (err.value.line, err.value.column) == (8, col)
    assert message in err.value.message
