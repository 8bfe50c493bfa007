"""Fuzz the joints-csv reader (seed 2's joint configurations): bytes → table.

Only :class:`~olp_core.errors.CadFileError` is an expected outcome; anything else is a
crash. ``python bench/fuzz/fuzz_joints_csv.py --seconds 180``.
"""

from __future__ import annotations

import atheris

from _harness import main

with atheris.instrument_imports(include=["olp_fanuc.joints_reader", "olp_core.limits"]):
    from olp_core.errors import CadFileError
    from olp_fanuc.joints_reader import joint_table_from_bytes


def one_input(data: bytes) -> None:
    try:
        joint_table_from_bytes(data, "fuzz.csv", 6)
    except CadFileError:
        pass


if __name__ == "__main__":
    main("joints_csv", one_input)
