"""Property tests (hypothesis) of the ``olp sequence`` CSV reader: generated tables read
back; mutated ones raise only :class:`UserInputError`."""

from __future__ import annotations

import os

import pytest

pytest.importorskip("hypothesis")

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from olp_core.errors import UserInputError  # noqa: E402
from olp_ga.csvinput import read_task_csv  # noqa: E402

SETTINGS = settings(max_examples=int(os.environ.get("OLP_HYPOTHESIS_EXAMPLES", "60")), deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])
VALUE = st.floats(min_value=-1e7, max_value=1e7, allow_nan=False, allow_infinity=False)
INTERESTING = ",\"'#\n\r\t 0123456789.-+eExyz" + "\x00\u0661\uff11\ufeff"


@SETTINGS
@given(data=st.data())
def test_a_generated_table_reads_back(data, tmp_path_factory):
    d = data.draw(st.integers(2, 4))
    rows = data.draw(st.lists(st.lists(VALUE, min_size=d, max_size=d), min_size=1, max_size=10))
    cols = ["x", "y", "z", "w"][:d]
    f = tmp_path_factory.mktemp("csv") / "t.csv"
    f.write_text("# points\nid," + ",".join(cols) + "\n" + "".join(
        f"p{k}," + ",".join(repr(v) for v in r) + "\n" for k, r in enumerate(rows)))
    table = read_task_csv(f)
    assert table.values == rows and table.columns == cols
    assert table.labels == [f"p{k}" for k in range(len(rows))] and table.lines == list(range(3, 3 + len(rows)))


@SETTINGS
@given(data=st.data())
def test_a_mutated_table_raises_only_user_input_errors(data, tmp_path_factory):
    rows = data.draw(st.lists(st.lists(VALUE, min_size=3, max_size=3), min_size=1, max_size=6))
    text = "x,y,z,region\n" + "".join(",".join(repr(v) for v in r) + ",1\n" for r in rows)
    for _ in range(data.draw(st.integers(1, 4))):
        i = data.draw(st.integers(0, len(text)))
        j = data.draw(st.integers(i, min(len(text), i + 20)))
        if data.draw(st.booleans()):
            text = text[:i] + text[j:]
        else:
            text = text[:i] + data.draw(st.text(alphabet=INTERESTING, min_size=1, max_size=6)) + text[i:]
    f = tmp_path_factory.mktemp("csv") / "m.csv"
    f.write_bytes(text.encode("utf-8"))
    try:
        table = read_task_csv(f)
    except UserInputError as exc:
        assert exc.exit_code == 2 and str(f) in str(exc)
        return
    assert all(abs(v) <= 1e7 for r in table.values for v in r)
