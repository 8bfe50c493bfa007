"""Text of an :class:`~olp_fanuc.ls_format.LsProgram` in the controller's export layout.

Layout (FANUC digest §1): ``/PROG  NAME`` (two spaces); /ATTR keys padded with TABs to
column 16 (two TABs for keys shorter than 8 characters, one otherwise); /MN lines
numbered ``%4d:``, motion lines directly after the colon, other instructions after two
spaces, continuation lines ``    :  ...``, every instruction ended by ``;`` (after four
spaces for motion instructions, one otherwise; the empty line is ``   n:   ;``); /POS
with ``'%9.3f'`` Cartesian values and ``'%10.3f'`` joint values in the controller's
number format (:func:`~olp_fanuc.ls_format.fanuc_number`); CRLF line endings as
controller exports have them.
"""

from __future__ import annotations

from olp_fanuc.ls_format import GroupPosition, LsAttributes, LsLine, LsPosition, LsProgram, fanuc_number

MAX_LINES = 9999
"""Highest line number the writer emits (beyond it the controller's behaviour is unknown)."""


def _key(key: str) -> str:
    return key + ("\t\t" if len(key) < 8 else "\t") + "= "


def attr_lines(a: LsAttributes) -> list[str]:
    """The /ATTR block's lines (without the ``/ATTR`` header)."""
    out = [
        f"{_key('OWNER')}{a.owner};",
        f'{_key("COMMENT")}"{a.comment}";',
        f"{_key('PROG_SIZE')}{a.prog_size};",
    ]
    for key, stamp in (("CREATE", a.create), ("MODIFIED", a.modified)):
        date, time = stamp.split(" ")
        out.append(f"{_key(key)}DATE {date}  TIME {time};")
    out += [
        f"{_key('FILE_NAME')}{a.file_name};",
        f"{_key('VERSION')}{a.version};",
        f"{_key('LINE_COUNT')}{a.line_count};",
        f"{_key('MEMORY_SIZE')}{a.memory_size};",
        f"{_key('PROTECT')}{a.protect};",
    ]
    for i, (k, v) in enumerate(a.tcd):
        head = "TCD:  " if i == 0 else "      "
        end = ";" if i == len(a.tcd) - 1 else ","
        out.append(f"{head}{k}\t= {v}{end}")
    out += [f"{_key('DEFAULT_GROUP')}{a.default_group};", f"{_key('CONTROL_CODE')}{a.control_code};"]
    out += [f"{_key(k)}{v};" for k, v in a.extra]
    return out


def mn_lines(lines: list[LsLine]) -> list[str]:
    """The numbered /MN lines (``%4d:``), continuation lines included."""
    if len(lines) > MAX_LINES:
        raise ValueError(f"{len(lines)} program lines: the writer numbers at most {MAX_LINES}")
    out: list[str] = []
    for n, line in enumerate(lines, start=1):
        motion = line.is_motion
        first = f"{n:4d}:" + (line.text if motion else "  " + line.text)
        body = [first] + [f"    :  {c}" for c in line.continuations]
        body[-1] = body[-1] + ("    ;" if motion else " ;")
        out += body
    return out


def group_lines(g: GroupPosition) -> list[str]:
    """The lines of one ``GPk:`` block of a position."""
    out = [f"   GP{g.group}:"]
    if g.xyzwpr is not None:
        assert g.config is not None
        x, y, z, w, p, r = g.xyzwpr
        out.append(f"\tUF : {g.uf}, UT : {g.ut},\t\tCONFIG : '{g.config.text()}',")
        out.append(f"\tX = {fanuc_number(x, 9)}  mm,\tY = {fanuc_number(y, 9)}  mm,\tZ = {fanuc_number(z, 9)}  mm,")
        out.append(f"\tW = {fanuc_number(w, 9)} deg,\tP = {fanuc_number(p, 9)} deg,\tR = {fanuc_number(r, 9)} deg")
        return out
    assert g.joints is not None and g.joint_units is not None
    out.append(f"\tUF : {g.uf}, UT : {g.ut},\t")
    items = [f"J{i + 1}={fanuc_number(v, 10)} {'deg' if u == 'deg' else ' mm'}"
             for i, (v, u) in enumerate(zip(g.joints, g.joint_units))]
    rows = [items[i:i + 3] for i in range(0, len(items), 3)]
    for k, row in enumerate(rows):
        out.append("\t" + ",\t".join(row) + ("," if k < len(rows) - 1 else ""))
    return out


def pos_lines(positions: list[LsPosition]) -> list[str]:
    """The /POS block's lines (without the ``/POS`` header)."""
    out: list[str] = []
    for p in positions:
        label = f"{p.number}" if p.comment is None else f'{p.number}:"{p.comment}"'
        out.append(f"P[{label}]{{")
        for g in p.groups:
            out += group_lines(g)
        out.append("};")
    return out


def ls_lines(program: LsProgram) -> list[str]:
    """Every line of the program text, in order."""
    head = f"/PROG  {program.name}" + (f"\t  {program.kind}" if program.kind else "")
    out = [head, "/ATTR", *attr_lines(program.attr)]
    if program.appl is not None:
        out += ["/APPL", *program.appl]
    out += ["/MN", *mn_lines(program.lines), "/POS", *pos_lines(program.positions), "/END"]
    return out


def ls_text(program: LsProgram, newline: str = "\r\n") -> str:
    """The program as .LS text; lines end with ``newline`` (CRLF by default)."""
    return newline.join(ls_lines(program)) + newline
