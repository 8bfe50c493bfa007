"""Faults of the fanuc-ftp link (issue 13): a controller restarted between two uploads, one
that drops the connection mid-transfer, one that goes away for good, and peers that answer
something that is not FTP. Loopback only; every server and socket closed by the test."""

from __future__ import annotations

import socket
import threading
import time

import pytest

from olp_core.errors import ControllerError
from olp_fanuc.ftp_link import FtpUploader

PROGRAM = "/PROG  A\r\n/ATTR\r\n/MN\r\n   1:  !hello ;\r\n/POS\r\n/END\r\n"


def test_a_controller_restarted_between_two_uploads_gets_the_second_on_a_new_connection(controller_ftp):
    srv = controller_ftp()
    up = FtpUploader("127.0.0.1", srv.port, timeout_s=2.0, attempts=3, backoff_s=0.01)
    up.connect()
    assert up.store_text("FIRST.LS", PROGRAM).ok
    srv.stop()  # the controller restarts: every connection is gone
    again = controller_ftp(port=srv.port)
    res = up.store_text("SECOND.LS", PROGRAM)
    up.close()
    assert res.ok and res.attempts == 2  # the broken connection, then a new one
    assert again.stored == ["SECOND.LS"] and srv.stored == ["FIRST.LS"]
    assert again.file("SECOND.LS").read_text().replace("\r\n", "\n") == PROGRAM.replace("\r\n", "\n")


def test_a_controller_that_goes_away_for_good_is_one_error_naming_it(controller_ftp):
    srv = controller_ftp()
    up = FtpUploader("127.0.0.1", srv.port, timeout_s=0.5, attempts=2, backoff_s=0.01)
    up.connect()
    srv.stop()
    t0 = time.monotonic()
    with pytest.raises(ControllerError, match=rf"ftp://127.0.0.1:{srv.port}/md:: no answer after 2 attempts"):
        up.store_text("LOST.LS", PROGRAM)
    assert time.monotonic() - t0 < 5.0


class ScriptedPeer:
    """A TCP peer that answers each connection with ``replies`` (one per line it receives,
    the first unprompted), then closes it; counts the connections."""

    def __init__(self, replies: list[bytes]) -> None:
        self.replies = replies
        self.connections = 0
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(8)
        self.sock.settimeout(0.05)
        self.port = self.sock.getsockname()[1]
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._serve, daemon=True)
        self._thread.start()

    def _serve(self) -> None:
        while not self._stop.is_set():
            try:
                conn, _ = self.sock.accept()
            except OSError:
                continue
            self.connections += 1
            with conn:
                conn.settimeout(1.0)
                try:
                    for k, reply in enumerate(self.replies):
                        if k:
                            conn.recv(4096)
                        conn.sendall(reply)
                except OSError:
                    pass

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)
        self.sock.close()


@pytest.mark.parametrize("replies, expected", [
    # an HTTP server on the controller's port
    ([b"HTTP/1.1 400 Bad Request\r\n\r\n"], "error_proto"),
    # a banner, then the connection drops at login
    ([b"220 FANUC\r\n"], "EOFError"),
    # a banner, then a reply code that is not FTP's
    ([b"220 FANUC\r\n", b"999 what\r\n"], "error_proto: 999 what"),
])
def test_a_peer_that_does_not_speak_ftp_is_retried_then_named(replies, expected):
    peer = ScriptedPeer(replies)
    try:
        up = FtpUploader("127.0.0.1", peer.port, timeout_s=1.0, attempts=2, backoff_s=0.01)
        with pytest.raises(ControllerError) as err:
            up.connect()
    finally:
        peer.close()
    assert str(err.value).startswith(f"ftp://127.0.0.1:{peer.port}/md:: no answer after 2 attempts (timeout 1 s): ")
    assert expected in str(err.value)
    assert peer.connections == 2


def test_a_connection_dropped_during_the_transfer_is_retried(controller_ftp, monkeypatch):
    srv = controller_ftp()
    up = FtpUploader("127.0.0.1", srv.port, timeout_s=2.0, attempts=3, backoff_s=0.01)
    up.connect()
    first = up.ftp
    real = first.storlines

    def drop_mid_transfer(cmd, fp, callback=None):
        first.sock.shutdown(socket.SHUT_RDWR)  # the control connection dies with the data unsent
        return real(cmd, fp, callback)

    monkeypatch.setattr(first, "storlines", drop_mid_transfer)
    res = up.store_text("DROPPED.LS", PROGRAM)
    up.close()
    assert res.ok and res.attempts == 2 and up.waits == [0.01]
    assert srv.file("DROPPED.LS").read_text().replace("\r\n", "\n") == PROGRAM.replace("\r\n", "\n")
