"""Property tests (hypothesis) of the DSME program files and the link's frame decoder
(issue 13): generated standard programs read back to what was written and format to the
same text again; mutated or cut programs raise only ProgramFileError; any byte stream fed
to the frame decoder gives messages or ProtocolError, nothing else. Skipped where
hypothesis is not installed (it is in the test extra: pip install -e .[test])."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

pytest.importorskip("hypothesis")

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from olp_core.errors import ProgramFileError  # noqa: E402
from olp_dsme_controller import protocol as P  # noqa: E402
from olp_dsme_controller.job import format_job, parse_job  # noqa: E402
from olp_dsme_controller.program_files import program_from_texts  # noqa: E402
from olp_dsme_controller.standard import standard_program_texts  # noqa: E402

SETTINGS = settings(max_examples=int(os.environ.get("OLP_HYPOTHESIS_EXAMPLES", "100")), deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])
FIXTURES = Path(__file__).parent / "fixtures"
JOB = FIXTURES / "S6G9_RX.job"  # a job program olp wrote (tribon fig10, one gantry robot)

mm = st.integers(-99_999, 99_999).map(lambda k: k / 10)  # mm with the rule file's one decimal
deg = st.integers(-1800, 1800).map(lambda k: k / 10)
speed = st.integers(1, 9999).map(lambda k: k / 10)  # mm/s


@st.composite
def programs(draw):
    """(parts as bytes, the rule numbers and speeds written) of a valid standard program."""
    n = draw(st.integers(1, 12))
    names = [f"T{k:02d}" for k in range(1, n + 1)]
    rule, rpy, pgm, written = [":P.rule"], [":P.rpy"], [":P.pgm", "001 RHOME V=050.0(%) HF=1"], {}
    for k, name in enumerate(names, 2):
        xyz = draw(st.tuples(mm, mm, mm))
        r, p, y = draw(st.tuples(deg, deg, deg))
        v = draw(speed)
        rule.append(f"{name} G52 {xyz[0]:.1f} {xyz[1]:.1f} {xyz[2]:.1f}")
        rpy.append(f"{name} = {r:.1f} {p:.1f} {y:.1f} 1 1")
        pgm.append(f"{k:03d} RMOVL {name} V={v:05.1f} PL={draw(st.integers(0, 9))}")
        written[name] = (xyz, (r, p, y), v)
    pgm.append(f"{n + 2:03d} END")
    parts = {key: ("\n".join(lines) + "\n").encode() for key, lines in (("pgm", pgm), ("rpy", rpy), ("rule", rule))}
    return parts, written


@SETTINGS
@given(programs())
def test_a_generated_program_reads_back_to_what_was_written(case):
    parts, written = case
    program = program_from_texts("P", parts)
    assert {e.name: e.position_mm() for e in program.rule.entries} == {k: w[0] for k, w in written.items()}
    assert {e.name: e.rpy_deg for e in program.rpy.entries} == {k: w[1] for k, w in written.items()}
    speeds = [float(i.args()["speed_mm_s"]) for i in program.pgm.instructions if i.mnemonic == "RMOVL"]
    assert speeds == [w[2] for w in written.values()]
    texts = standard_program_texts(program)
    again = program_from_texts("P", {k: v.encode() for k, v in texts.items()})
    assert again == program and standard_program_texts(again) == texts


@SETTINGS
@given(programs(), st.data())
def test_a_mutated_or_cut_program_raises_only_program_file_errors(case, data):
    parts, _ = case
    part = data.draw(st.sampled_from(["pgm", "rpy", "rule"]))
    raw = bytearray(parts[part])
    for _ in range(data.draw(st.integers(1, 4))):
        k = data.draw(st.integers(0, len(raw) - 1))
        raw[k] = data.draw(st.integers(0, 255))
    raw = raw[:data.draw(st.integers(0, len(raw)))]
    try:
        program_from_texts("P", {**parts, part: bytes(raw)})
    except ProgramFileError as exc:
        assert str(exc).startswith(f"P.{part}") or str(exc).startswith("P.")


@SETTINGS
@given(st.binary(max_size=400), st.data())
def test_a_mutated_job_raises_only_program_file_errors(noise, data):
    text = JOB.read_text()
    k = data.draw(st.integers(0, len(text)))
    try:
        job = parse_job(text[:k] + noise.decode("latin-1") + text[k + data.draw(st.integers(0, 40)):], "X.job")
    except ProgramFileError as exc:
        assert str(exc).startswith("X.job")
        return
    once = parse_job(format_job(job), "X.job")  # numbers in the writer's spelling (0.1 mm)
    assert parse_job(format_job(once), "X.job") == once


def test_a_job_with_more_decimals_than_the_writer_s_is_normalised_once():
    # found by bench/fuzz/fuzz_dsme_program.py: W=0.2222... read back as 0.2 after formatting
    text = JOB.read_text()
    head, cond, rest = text.partition("COND C01 ")
    first, _, tail = rest.partition(" PASS=")
    fields = [f if not f.startswith("W=") else "W=0." + "2" * 60 for f in first.split()]
    job = parse_job(head + cond + " ".join(fields) + " PASS=" + tail, "X.job")
    assert job.conditions[0].weave_mm == pytest.approx(0.2222222222222222)
    once = parse_job(format_job(job), "X.job")
    assert once.conditions[0].weave_mm == 0.2
    assert format_job(parse_job(format_job(once), "X.job")) == format_job(once)


@SETTINGS
@given(st.lists(st.one_of(st.binary(max_size=60),
                          st.dictionaries(st.text(max_size=6), st.integers() | st.text(max_size=8), max_size=4)
                          .map(lambda d: P.encode_frame({"type": "ping", **d}))), max_size=6),
       st.integers(1, 9))
def test_any_byte_stream_gives_messages_or_protocol_errors(pieces, step):
    stream = b"".join(pieces)
    buf = P.FrameBuffer(max_frame_bytes=4096)
    for k in range(0, len(stream), step):
        buf.feed(stream[k:k + step])
    while True:
        try:
            msg = buf.next_message()
        except P.ProtocolError as exc:
            if exc.fatal:
                return
            continue
        if msg is None:
            return
        assert isinstance(msg["type"], str)
