"""Fuzz the CSV reader of ``olp sequence``: bytes → task table.

Only :class:`~olp_core.errors.UserInputError` is an expected outcome; anything else is a
crash. ``python bench/fuzz/fuzz_task_csv.py --seconds 180``.
"""

from __future__ import annotations

import atheris

from _harness import main

with atheris.instrument_imports(include=["olp_ga.csvinput", "olp_core.limits"]):
    from olp_core.errors import UserInputError
    from olp_ga.csvinput import task_table_from_bytes


def one_input(data: bytes) -> None:
    try:
        task_table_from_bytes(data, "fuzz.csv")
    except UserInputError:
        pass


if __name__ == "__main__":
    main("task_csv", one_input)
