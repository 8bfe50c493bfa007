"""Property tests (hypothesis) of the FANUC .LS writer and parser and of the joints-csv
reader: a generated program written by :func:`ls_text` parses back to the same program;
mutated program text raises only :class:`ProgramFileError` (and the checks of a program
that parses raise nothing); generated joint tables read back; mutated ones raise only
:class:`CadFileError`."""

from __future__ import annotations

import os

import pytest

pytest.importorskip("hypothesis")

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from olp_core.errors import CadFileError, ProgramFileError  # noqa: E402
from olp_fanuc.checks import check_program  # noqa: E402
from olp_fanuc.joints_reader import read_joint_table  # noqa: E402
from olp_fanuc.ls_format import FanucConfig, GroupPosition, LsAttributes, LsLine, LsPosition, LsProgram  # noqa: E402
from olp_fanuc.ls_parser import parse_ls, read_ls  # noqa: E402
from olp_fanuc.ls_writer import ls_text  # noqa: E402

SETTINGS = settings(max_examples=int(os.environ.get("OLP_HYPOTHESIS_EXAMPLES", "60")), deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])
"""60 examples per property in the suite; OLP_HYPOTHESIS_EXAMPLES=5000 for a long hunt."""

PROGRAM_NAME = st.from_regex(r"[A-Z][A-Z0-9_]{0,11}", fullmatch=True)
# values the controller's 3-decimal format holds exactly: thousandths, +0.0 for zero
MM = st.integers(-9_999_999, 9_999_999).map(lambda k: round(k / 1000, 3) + 0.0)
DEG = st.integers(-359_999, 359_999).map(lambda k: round(k / 1000, 3) + 0.0)
INTERESTING = ";:,'\"[]{}=%\r\n\t 0123456789.-+/PJLCRXYZWGU" + "\x00\x7f\u00e9"


@st.composite
def instruction(draw, n_positions: int) -> LsLine:
    """One /MN instruction: a motion to a defined position, a comment, a frame, a wait."""
    p = draw(st.integers(1, n_positions))
    kind = draw(st.sampled_from(["J", "L", "C", "comment", "frame", "wait", "call", "empty"]))
    if kind == "J":
        return LsLine(text=f"J P[{p}] {draw(st.integers(1, 100))}% "
                           f"{draw(st.sampled_from(['FINE', 'CNT0', 'CNT50', 'CNT100']))}")
    if kind == "L":
        cont = draw(st.sampled_from([[], ["Arc Start[1]"], ["Arc End[1]"]]))
        return LsLine(text=f"L P[{p}] {draw(st.integers(1, 2000))}mm/sec FINE", continuations=cont)
    if kind == "C":
        q = draw(st.integers(1, n_positions))
        return LsLine(text=f"C P[{p}]", continuations=[f"P[{q}] WELD_SPEED FINE"])
    if kind == "comment":
        return LsLine(text="!" + draw(st.text(alphabet="ABCDEFGHIJ klmnop0123-_", max_size=20)).rstrip())
    if kind == "frame":
        return LsLine(text=draw(st.sampled_from([f"UFRAME_NUM={draw(st.integers(0, 9))}",
                                                  f"UTOOL_NUM={draw(st.integers(1, 10))}"])))
    if kind == "wait":
        return LsLine(text=f"WAIT DI[{draw(st.integers(1, 99))}]=ON")
    if kind == "call":
        return LsLine(text=f"CALL {draw(PROGRAM_NAME)}")
    return LsLine(text="")


@st.composite
def group(draw, number: int) -> GroupPosition:
    uf, ut = draw(st.integers(0, 9)), draw(st.integers(1, 10))
    if number == 1 and draw(st.booleans()):
        config = FanucConfig(flip=draw(st.booleans()), up=draw(st.booleans()), top=draw(st.booleans()),
                             turns=(draw(st.integers(-1, 1)), draw(st.integers(-1, 1)), draw(st.integers(-1, 1))))
        return GroupPosition(group=1, uf=uf, ut=ut, config=config,
                             xyzwpr=(draw(MM), draw(MM), draw(MM), draw(DEG), draw(DEG), draw(DEG)))
    n = draw(st.integers(1, 9))
    units = [draw(st.sampled_from(["deg", "mm"])) for _ in range(n)]
    return GroupPosition(group=number, uf=uf, ut=ut, joints=[draw(MM if u == "mm" else DEG) for u in units],
                         joint_units=units)


@st.composite
def program(draw) -> LsProgram:
    n_pos = draw(st.integers(1, 6))
    two_groups = draw(st.booleans())
    positions = [LsPosition(number=k, comment=draw(st.none() | st.from_regex(r"[A-Z0-9_]{1,8}", fullmatch=True)),
                            groups=[draw(group(1))] + ([draw(group(2))] if two_groups else []))
                 for k in range(1, n_pos + 1)]
    lines = draw(st.lists(instruction(n_pos), min_size=0, max_size=12))
    attr = LsAttributes(comment=draw(st.text(alphabet="ABCDEFGH 0123", max_size=16)).strip(),
                        line_count=len(lines), default_group="1,1,*,*,*" if two_groups else "1,*,*,*,*")
    return LsProgram(name=draw(PROGRAM_NAME), attr=attr, lines=lines, positions=positions)


@SETTINGS
@given(program(), st.sampled_from(["\r\n", "\n"]))
def test_a_written_program_parses_back_to_itself(prog, newline):
    text = ls_text(prog, newline=newline)
    back = parse_ls(text, "gen.LS").program
    assert back.model_dump() == prog.model_dump()
    assert ls_text(back, newline=newline) == text  # and writes the same bytes again


@st.composite
def mutated(draw, text: str) -> str:
    """``text`` with one to four edits: a slice deleted, characters inserted, a slice
    repeated, two lines swapped, or the text cut."""
    for _ in range(draw(st.integers(1, 4))):
        n = len(text)
        kind = draw(st.sampled_from(["delete", "insert", "repeat", "swap", "cut"]))
        i = draw(st.integers(0, n))
        j = draw(st.integers(i, min(n, i + 40)))
        if kind == "delete":
            text = text[:i] + text[j:]
        elif kind == "insert":
            text = text[:i] + draw(st.text(alphabet=INTERESTING, min_size=1, max_size=8)) + text[i:]
        elif kind == "repeat":
            text = text[:j] + text[i:j] * draw(st.integers(2, 5)) + text[j:]
        elif kind == "swap":
            lines = text.split("\n")
            a, b = draw(st.integers(0, len(lines) - 1)), draw(st.integers(0, len(lines) - 1))
            lines[a], lines[b] = lines[b], lines[a]
            text = "\n".join(lines)
        else:
            text = text[:i]
    return text


@SETTINGS
@given(data=st.data())
def test_mutated_program_text_raises_only_program_file_errors(data, tmp_path_factory):
    from olp_fanuc.robot_models import fanuc_m6ib

    text = data.draw(mutated(ls_text(data.draw(program()))))
    f = tmp_path_factory.mktemp("ls") / "M.LS"
    f.write_bytes(text.encode("utf-8"))
    try:
        parsed = read_ls(f)
    except ProgramFileError as exc:
        assert exc.exit_code == 2 and str(f) in str(exc) and "\n" not in str(exc)
        return
    for q in check_program(parsed, fanuc_m6ib()):  # the checks of anything that parses never raise
        assert q.severity in ("error", "warning") and q.message


# ------------------------------------------------------------------ joints-csv
ROW = st.lists(DEG, min_size=6, max_size=6)


def joints_csv(rows: list[list[float]], labels: list[str]) -> str:
    head = "# generated\npoint,j1,j2,j3,j4,j5,j6\n"
    return head + "".join(f"{lab}," + ",".join(repr(v) for v in r) + "\n" for lab, r in zip(labels, rows))


@SETTINGS
@given(data=st.data())
def test_a_generated_joint_table_reads_back(data, tmp_path_factory):
    rows = data.draw(st.lists(ROW, min_size=1, max_size=8))
    labels = data.draw(st.lists(st.from_regex(r"[A-Za-z0-9]{1,6}", fullmatch=True), min_size=len(rows),
                                max_size=len(rows), unique=True))
    f = tmp_path_factory.mktemp("j") / "j.csv"
    f.write_text(joints_csv(rows, labels))
    table = read_joint_table(f, 6)
    assert table.joints == rows and table.labels == labels and table.comments == ["generated"]
    assert table.lines == list(range(3, 3 + len(rows)))


@SETTINGS
@given(data=st.data())
def test_a_mutated_joint_table_raises_only_cad_file_errors(data, tmp_path_factory):
    rows = data.draw(st.lists(ROW, min_size=1, max_size=5))
    text = data.draw(mutated(joints_csv(rows, [f"P{k}" for k in range(len(rows))])))
    f = tmp_path_factory.mktemp("j") / "j.csv"
    f.write_bytes(text.encode("utf-8"))
    try:
        table = read_joint_table(f, 6)
    except CadFileError as exc:
        assert exc.exit_code == 2 and str(f) in str(exc)
        return
    assert all(len(q) == 6 and all(abs(v) <= 1e7 for v in q) for q in table.joints)
