"""Inputs the coverage-guided fuzzer bench/fuzz/fuzz_ls.py found, each once a crash (an
exception other than ProgramFileError), now one line naming file and line."""

from __future__ import annotations

import pytest

from olp_core.errors import ProgramFileError
from olp_fanuc.ls_parser import parse_ls

HEAD = ("/PROG  F\n/ATTR\nDEFAULT_GROUP\t= 1,*,*,*,*;\n/MN\n   1:J P[1] 30% FINE    ;\n/POS\nP[1]{\n")
JOINTS = "\tUF : 0, UT : 1,\n\tJ1=     0.000 deg,\tJ2=     0.000 deg,\tJ3=     0.000 deg\n};\n/END\n"


@pytest.mark.parametrize("gp", ["0", "9", "99999999999999999999"])
def test_a_motion_group_outside_1_to_8(gp):
    # fuzz_ls, 5 runs: pydantic ValidationError for GP0
    with pytest.raises(ProgramFileError) as err:
        parse_ls(HEAD + f"   GP{gp}:\n" + JOINTS, "f.LS")
    assert (err.value.line, err.value.column) == (8, 1)
    assert err.value.message == f"GP{gp}: motion groups are GP1..GP8"
