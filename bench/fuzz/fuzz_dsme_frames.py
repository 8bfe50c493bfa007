"""Fuzz the DSME link's frame decoder: a byte stream → :class:`FrameBuffer` → messages, as
the client and the emulator read what arrives on the socket.

Only :class:`~olp_dsme_controller.protocol.ProtocolError` is an expected outcome (a fatal
header error ends the stream, as it ends the connection); anything else is a crash.
``python bench/fuzz/fuzz_dsme_frames.py --seconds 180``.
"""

from __future__ import annotations

import atheris

from _harness import main

with atheris.instrument_imports(include=["olp_dsme_controller.protocol"]):
    from olp_dsme_controller.protocol import FrameBuffer, ProtocolError


def one_input(data: bytes) -> None:
    buf = FrameBuffer(max_frame_bytes=1 << 16)
    # fed in pieces of at most 7 bytes, then the rest: frames cut anywhere
    step = 1 + (data[0] % 7) if data else 1
    for k in range(0, min(len(data), 64), step):
        buf.feed(data[k:k + step])
    buf.feed(data[64:])
    while True:
        try:
            msg = buf.next_message()
        except ProtocolError as exc:
            if exc.fatal:
                return
            continue
        if msg is None:
            return
        assert isinstance(msg, dict) and isinstance(msg["type"], str)


if __name__ == "__main__":
    main("dsme_frames", one_input)
