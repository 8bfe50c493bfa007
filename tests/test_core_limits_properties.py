"""Property tests (hypothesis) of olp_core.limits: capped gzip inflation round-trips and
raises only UserInputError on corruption; the ASCII-number parser takes only ASCII decimals.
Skipped where hypothesis is not installed (it is in the test extra: pip install -e .[test])."""

from __future__ import annotations

import gzip
import os

import pytest

pytest.importorskip("hypothesis")

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from olp_core.errors import UserInputError  # noqa: E402
from olp_core.limits import ascii_number, gunzip_capped  # noqa: E402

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


@SETTINGS
@given(st.text(max_size=12))
def test_ascii_number_takes_only_ascii_decimal_notation(text):
    v = ascii_number(text)
    if v is not None:
        assert text.strip().isascii() and float(text) == v
        assert "_" not in text and text.strip().lower().lstrip("+-") not in ("nan", "inf", "infinity")
