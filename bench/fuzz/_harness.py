"""What every fuzz harness of bench/fuzz/ shares: its command line and the libFuzzer run.

``python bench/fuzz/fuzz_X.py --seconds 180`` runs the parser's harness for 180 s with
the committed corpus ``bench/fuzz/corpus/X/`` as seeds. New corpus entries go to a
scratch folder (``--work``, default a temporary one), never into the committed corpus;
a crash (any exception other than the parser's own error class) is written to
``<work>/crash-*`` and ends the run with libFuzzer's exit code. ``--runs N`` stops after N
inputs instead. libFuzzer prints the executions (``#N DONE ... exec/s``) at the end.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path
from typing import Callable

HERE = Path(__file__).resolve().parent


def main(name: str, one_input: Callable[[bytes], None]) -> None:
    """Parse the command line and fuzz ``one_input`` with the corpus of ``name``."""
    import atheris

    ap = argparse.ArgumentParser(description=f"coverage-guided fuzzing of the {name} parser (atheris)")
    ap.add_argument("--seconds", type=int, default=60, help="run for this many seconds (default 60)")
    ap.add_argument("--runs", type=int, default=None, help="stop after this many inputs")
    ap.add_argument("--work", type=Path, default=None, help="folder for new corpus entries and crashes")
    ap.add_argument("--max-len", type=int, default=8192, help="longest input, bytes")
    args = ap.parse_args()
    work = args.work or Path(tempfile.mkdtemp(prefix=f"olp-fuzz-{name}-"))
    (work / "corpus").mkdir(parents=True, exist_ok=True)
    seeds = HERE / "corpus" / name
    argv = [sys.argv[0], str(work / "corpus"), str(seeds), f"-max_total_time={args.seconds}",
            f"-max_len={args.max_len}", "-timeout=20", "-rss_limit_mb=3072", f"-artifact_prefix={work}/",
            "-print_final_stats=1"]
    if args.runs is not None:
        argv.append(f"-runs={args.runs}")
    print(f"fuzzing {name} for {args.seconds} s; work folder {work}", file=sys.stderr)
    atheris.Setup(argv, one_input)
    atheris.Fuzz()
