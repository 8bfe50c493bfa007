"""olp_core.limits: the stream inflater with a cap, the regular-file reader and the
ASCII-number parser: the cases of issue 13 (the property tests are in
test_core_limits_properties.py)."""

from __future__ import annotations

import gzip
import os

import pytest

from olp_core.errors import UserInputError
from olp_core.limits import ascii_number, check_regular_file, gunzip_capped, magnitude_problem, regular_file_bytes

def test_inflating_past_the_cap_stops_there():
    with pytest.raises(UserInputError, match="inflates to more than 1,000 bytes"):
        gunzip_capped(gzip.compress(b"\0" * 10**7), max_bytes=1000, source="g.gz", what="x")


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
