"""Parse time of a synthetic welding information file (not a test).

Usage: python bench/tribon_parse.py [joints] [welds_per_joint]
"""

from __future__ import annotations

import sys
import time

from olp_tribon.reader import block_from_text


def synthetic_text(joints: int, welds: int) -> str:
    """A block with ``joints`` joints of ``welds`` welds, each a line and an arc (mm)."""
    out = ["BEGIN_INFO", "'BENCH';", "BASE 0,0,0,0;"]
    for j in range(joints):
        out += ["BEGIN_JOINT", f"J-{j}; P{j}; P{j + 1}; 12; 14;"]
        for w in range(welds):
            x = 100.0 * w
            out += ["BEGIN_WELD", f"W-{w};H;0.707,0,-0.707;;", "COND 250,28,8;", "  BEGIN_SEGMENT",
                    f"  {x},0,{j}; 0,0,0 {x},500,{j};", f"  {x},500,{j}; {x + 29.289},570.711,{j} {x + 100},600,{j};",
                    "  END_SEGMENT", "END_WELD"]
        out.append("END_JOINT")
    out.append("END_INFO")
    return "\n".join(out) + "\n"


def main() -> None:
    joints = int(sys.argv[1]) if len(sys.argv) > 1 else 100
    welds = int(sys.argv[2]) if len(sys.argv) > 2 else 50
    text = synthetic_text(joints, welds)
    t0 = time.perf_counter()
    block = block_from_text(text)
    dt = time.perf_counter() - t0
    n = len(block.welds())
    print(f"{n} welds, {len(text.splitlines())} lines, {len(text) / 1e6:.2f} MB: {dt:.3f} s "
          f"({1e6 * dt / n:.1f} us/weld)")


if __name__ == "__main__":
    main()
