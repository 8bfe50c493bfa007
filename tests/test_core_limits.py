"""olp_core.limits: the stream inflater with a cap, the regular-file reader and the
ASCII-number parser (property tests with hypothesis, and the cases of issue 13)."""

from __future__ import annotations

import gzip
import os

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from olp_core.errors import UserInputError
from olp_core.limits import ascii_number, check_regular_file, gunzip_capped, magnitude_problem, regular_file_bytes

SETTINGS = settings(max_examples=int(os.environ.get("OLP_HYPOTHESIS_EXAMPLES", "100")), deadline=None)


@SETTINGS
@given(st.lists(st.binary(max_size=3000), min_size=1, max_size=3))
def test_gzip_members_inflate_to_their_data(parts):
    data = b"".join(gzip.compress(p) for p in parts)
    assert gunzip_capped(data, max_bytes=10_000, source="g.gz", what="x") == b"".join(parts)


@SETTINGS
@given(st.binary(min_size=1, max_size=3000), st.data())
def test_corrupt_gzip_raises_only_user_input_errors(payload, data):
    raw = bytearray(gzip.compress(payload))
    k = data.draw(st.integers(0, len(raw) - 1))
    raw[k] ^= data.draw(st.integers(1, 255))
    cut = data.draw(st.integers(0, len(raw)))
    try:
        out = gunzip_capped(bytes(raw[:cut]), max_bytes=10_000, source="g.gz", what="x")
    except UserInputError as exc:
        assert str(exc).startswith("g.gz: ")
        return
    assert len(out) <= 10_000


def test_inflating_past_the_cap_stops_there():
    with pytest.raises(UserInputError, match="inflates to more than 1,000 bytes"):
        gunzip_capped(gzip.compress(b"\0" * 10**7), max_bytes=1000, source="g.gz", what="x")


@SETTINGS
@given(st.text(max_size=12))
def test_ascii_number_takes_only_ascii_decimal_notation(text):
    v = ascii_number(text)
    if v is not None:
        assert text.strip().isascii() and float(text) == v
        assert "_" not in text and text.strip().lower().lstrip("+-") not in ("nan", "inf", "infinity")


@pytest.mark.parametrize("text, value", [("12", 12.0), ("-1.5", -1.5), (".5", 0.5), ("3e-2", 0.03), (" 7 ", 7.0),
                                         ("١٥", None), ("１836", None), ("1_000", None), ("nan", None), ("inf", None),
                                         ("0x10", None), ("", None), ("1e", None)])
def test_ascii_number_cases(text, value):
    assert ascii_number(text) == value


def test_magnitude_problem():
    assert magnitude_problem(1e7) is None and magnitude_problem(-1e7) is None
    assert magnitude_problem(1.0000001e7) == ("is out of range: at most 10,000,000 mm in magnitude is accepted "
                                              "(docs/limits.md)")
    assert magnitude_problem(float("inf")).startswith("is out of range")
    assert magnitude_problem(float("nan")) == "is not a number"


def test_regular_file_bytes_names_what_is_not_a_regular_file(tmp_path):
    os.mkfifo(tmp_path / "fifo")
    (tmp_path / "f").write_bytes(b"12345")
    cases = {tmp_path / "fifo": "not a regular file (a FIFO (named pipe)): expected a thing",
             tmp_path: "is a folder, expected a thing", tmp_path / "nope": "file not found",
             "/dev/null": "not a regular file (a character device): expected a thing"}
    for path, message in cases.items():
        with pytest.raises(UserInputError) as err:
            regular_file_bytes(path, max_bytes=10, what="a thing")
        assert err.value.message == message
    assert regular_file_bytes(tmp_path / "f", max_bytes=5, what="a thing") == b"12345"
    with pytest.raises(UserInputError, match="file is 5 bytes: at most 4 bytes accepted for a thing"):
        regular_file_bytes(tmp_path / "f", max_bytes=4, what="a thing")
    with pytest.raises(UserInputError, match="cannot read"):
        check_regular_file("a\0b", what="a thing")
