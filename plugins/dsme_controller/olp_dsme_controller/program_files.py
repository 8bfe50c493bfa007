"""Reading and writing DSME programs as files, and parsing one received as bytes.

Every function raises :class:`~olp_core.errors.ProgramFileError` naming the file (and
the line and column where the text is wrong), never an ``OSError``.
"""

from __future__ import annotations

from pathlib import Path

from olp_core.errors import ProgramFileError
from olp_dsme_controller.job import JobProgram, parse_job
from olp_dsme_controller.standard import StandardProgram, parse_pgm, parse_rpy, parse_rule, standard_program_texts


def program_file_bytes(path: Path) -> bytes:
    """The bytes of the program file ``path``: a regular file of at most
    :data:`~olp_core.limits.MAX_PROGRAM_FILE_BYTES` (a folder, FIFO or device is named, never opened)."""
    from olp_core.limits import MAX_PROGRAM_FILE_BYTES, regular_file_bytes

    if Path(path).is_dir():
        raise ProgramFileError("is a folder, not a program file", path=path)
    return regular_file_bytes(path, max_bytes=MAX_PROGRAM_FILE_BYTES, what="a DSME program file",
                              error=ProgramFileError)


def read_text(path: Path) -> str:
    """The UTF-8 text of the file ``path``."""
    try:
        return program_file_bytes(path).decode("utf-8")
    except UnicodeDecodeError as e:
        raise ProgramFileError(f"not UTF-8 text (byte {e.start})", path=path) from None


def read_standard_program(folder: str | Path, name: str) -> StandardProgram:
    """Read ``<folder>/<name>.pgm``, ``.rpy`` and ``.rule``; each header must name ``name``."""
    folder = Path(folder)
    parts = {}
    for ext, parse in (("pgm", parse_pgm), ("rpy", parse_rpy), ("rule", parse_rule)):
        p = folder / f"{name}.{ext}"
        f = parse(read_text(p), p)
        if f.name != name:
            raise ProgramFileError(f"header names {f.name!r}, expected {name!r}", path=p, line=1, column=2)
        parts[ext] = f
    return StandardProgram(name=name, pgm=parts["pgm"], rpy=parts["rpy"], rule=parts["rule"])


def write_standard_program(folder: str | Path, program: StandardProgram) -> list[Path]:
    """Write the three files into ``folder`` (LF line ends, UTF-8); returns their paths."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for ext, text in standard_program_texts(program).items():
        p = folder / f"{program.name}.{ext}"
        p.write_bytes(text.encode("utf-8"))
        out.append(p)
    return out


def read_job_program(path: str | Path) -> JobProgram:
    """Read and parse the ``.job`` file ``path``."""
    path = Path(path)
    return parse_job(read_text(path), path)


def program_from_texts(name: str, parts: dict[str, bytes], *, folder: str | Path | None = None) -> StandardProgram:
    """Parse the three parts of a program as received (UTF-8 bytes) and check that every
    teaching point an instruction uses has an rpy and a rule entry.

    ``folder``: where the parts were read from, named in errors (default: no folder).

    Raises
    ------
    ProgramFileError
        Naming ``<name>.<part>``, the line and column; an undefined teaching point is
        reported at the line of the first instruction that uses it.
    """

    def where(part: str) -> str | Path:
        return f"{name}.{part}" if folder is None else Path(folder) / f"{name}.{part}"

    texts = {}
    for part in ("pgm", "rpy", "rule"):
        path = where(part)
        try:
            texts[part] = parts[part].decode("utf-8")
        except UnicodeDecodeError as exc:
            raise ProgramFileError(f"not UTF-8 text (byte {exc.start})", path=path) from None
    pgm = parse_pgm(texts["pgm"], where("pgm"))
    rpy = parse_rpy(texts["rpy"], where("rpy"))
    rule = parse_rule(texts["rule"], where("rule"))
    for f, ext in ((pgm, "pgm"), (rpy, "rpy"), (rule, "rule")):
        if f.name != name:
            raise ProgramFileError(f"header names {f.name!r}, expected {name!r}", path=where(ext), line=1, column=2)
    program = StandardProgram(name=name, pgm=pgm, rpy=rpy, rule=rule)
    rpy_names = {e.name for e in rpy.entries}
    rule_names = {e.name for e in rule.entries}
    for ins in pgm.instructions:
        for key in ("via", "point"):
            p = ins.args().get(key)
            if p is None:
                continue
            missing = [ext for ext, names in (("rule", rule_names), ("rpy", rpy_names)) if p not in names]
            if missing:
                raise ProgramFileError(f"{ins.mnemonic}: undefined teaching point {p} (no entry in "
                                       f"{' or '.join(f'{name}.{m}' for m in missing)})", path=where("pgm"),
                                       line=ins.line)
    return program
