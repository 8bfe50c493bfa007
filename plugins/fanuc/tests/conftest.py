"""A loopback FTP server that behaves like a FANUC controller's (pyftpdlib).

- anonymous login (blank user and password, as FANUC controllers commonly take it) and
  user ``robot`` with password ``fanuc``; wrong passwords get ``530``;
- the device ``md:`` is a directory of the server's root; stored ``.LS`` files land there;
- a program named in ``protected`` is refused with ``550 ... write protected``, one in
  ``busy`` with ``553 ... in use`` (digest §5.2: the controller refuses with 55x);
- started on 127.0.0.1 with an ephemeral port, stopped after the test.
"""

from __future__ import annotations

import socket
import threading
from pathlib import Path

import pytest


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class ControllerFtp:
    def __init__(self, root: Path, port: int = 0, protected=(), busy=()) -> None:
        from pyftpdlib.authorizers import DummyAuthorizer
        from pyftpdlib.handlers import FTPHandler
        from pyftpdlib.servers import FTPServer

        self.root = root
        (root / "md:").mkdir(parents=True, exist_ok=True)
        auth = DummyAuthorizer()
        auth.add_user("robot", "fanuc", str(root), perm="elradfmw")
        auth.add_anonymous(str(root), perm="elradfmw")
        refused_protected = {p.upper() for p in protected}
        refused_busy = {p.upper() for p in busy}
        self.stored: list[str] = []
        stored = self.stored

        class Handler(FTPHandler):
            timeout = 5
            auth_failed_timeout = 0.05

            def ftp_STOR(self, file, mode="w"):
                name = Path(file).name.upper()
                if name in refused_protected:
                    self.respond(f"550 {name}: PROG-011 write protected: protection error")
                    return None
                if name in refused_busy:
                    self.respond(f"553 {name}: program is in use (selected or running)")
                    return None
                stored.append(name)
                return super().ftp_STOR(file, mode)

        Handler.authorizer = auth
        Handler.banner = "FANUC controller FTP (test)"
        self.server = FTPServer(("127.0.0.1", port), Handler)
        self.port = self.server.address[1]
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            self.server.serve_forever(timeout=0.02, blocking=False, handle_exit=False)
        self.server.close_all()

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)

    def file(self, name: str) -> Path:
        return self.root / "md:" / name


@pytest.fixture
def controller_ftp(tmp_path):
    servers = []

    def start(**kw) -> ControllerFtp:
        s = ControllerFtp(tmp_path / f"ftp{len(servers)}", **kw)
        servers.append(s)
        return s

    yield start
    for s in servers:
        s.stop()
