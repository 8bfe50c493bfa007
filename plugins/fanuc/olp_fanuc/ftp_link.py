"""The ``fanuc-ftp`` controller link: upload .LS programs to a FANUC controller by FTP.

A controller with the ASCII Program Loader (R796; R507 "ASCII Upload" on older ones)
turns an .LS file stored into ``MD:`` into a TP program (FANUC digest §5.1). The link

1. connects to ``host:port`` (stdlib :mod:`ftplib`, ``timeout_s`` per operation) and logs
   in (``user`` / ``password``; FANUC controllers commonly take a blank user and
   password, RPI's library uses ``robot``); the password may come from the environment
   (``password_env``) so it need not be written into the job file;
2. changes to the target ``device`` (``md:`` by default);
3. stores every ``.LS`` file of the write stage as text (``STOR`` via ``storlines``, CRLF
   lines, as the controller expects ASCII programs).

Failures:

- a **55x reply** to ``STOR`` (550–553) is the controller refusing the program: it is
  selected, running or paused ("in use"), write-protected, or the loader is missing
  (digest §5.2). It is not retried; the link reports it in ``RobotRun.errors`` with the
  reply text and a hint, warns, and goes on with the next program;
- ``530`` (login refused) raises :class:`~olp_core.errors.ControllerError`;
- connection refused or reset, timeouts and 4xx replies are transient: the link retries
  up to ``attempts`` times, waiting ``backoff_s``, doubling up to ``backoff_max_s``; a
  controller that never answers raises :class:`~olp_core.errors.ControllerError`.

Uploading does not run the program (digest §5.1): ``RobotRun.executed`` stays False.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

from pydantic import Field

from olp_core.stages import ControllerLink, Options

if TYPE_CHECKING:
    from olp_core.stages import LinkInputs
    import ftplib

    from olp_core.context import StageContext
    from olp_core.stages import LinkReport

REFUSAL_HINT = ("the controller refused the program: it is selected, running or paused on the controller "
                "(program in use), write-protected, or the ASCII Program Loader option is missing")


class UploadResult:
    """What happened to one file: ``ok``, the server's ``reply`` and the ``attempts`` used."""

    def __init__(self, name: str, ok: bool, reply: str, attempts: int) -> None:
        self.name, self.ok, self.reply, self.attempts = name, ok, reply, attempts


class FtpUploader:
    """Stores text files on an FTP server with retries and backoff.

    Parameters
    ----------
    host, port : the controller's address.
    user, password : login ("" and "" = anonymous as FANUC controllers take it).
    device : directory to change to before storing (``md:``); "" stays in the login dir.
    timeout_s : socket timeout of every operation, s.
    attempts : tries per connection or file for transient failures (≥ 1).
    backoff_s, backoff_max_s : first wait between tries and its cap, s (doubles each try).
    sleep : the wait function (tests pass a recorder).
    """

    def __init__(self, host: str, port: int = 21, *, user: str = "", password: str = "", device: str = "md:",
                 timeout_s: float = 10.0, attempts: int = 3, backoff_s: float = 0.5, backoff_max_s: float = 5.0,
                 passive: bool = True, sleep=None) -> None:
        import time

        self.host, self.port, self.user, self.password, self.device = host, int(port), user, password, device
        self.timeout_s, self.attempts = float(timeout_s), max(1, int(attempts))
        self.backoff_s, self.backoff_max_s, self.passive = float(backoff_s), float(backoff_max_s), passive
        self.sleep = sleep or time.sleep
        self.ftp: ftplib.FTP | None = None
        self.waits: list[float] = []

    @property
    def endpoint(self) -> str:
        return f"ftp://{self.host}:{self.port}/{self.device}"

    def _wait(self, k: int) -> None:
        w = min(self.backoff_s * (2 ** k), self.backoff_max_s)
        self.waits.append(w)
        self.sleep(w)

    def connect(self) -> None:
        """Connect, log in and change to the device, retrying transient failures."""
        import ftplib

        from olp_core.errors import ControllerError

        last: BaseException | None = None
        for k in range(self.attempts):
            ftp = ftplib.FTP(timeout=self.timeout_s)
            try:
                ftp.connect(self.host, self.port, timeout=self.timeout_s)
                ftp.login(self.user, self.password)
                ftp.set_pasv(self.passive)
                if self.device:
                    ftp.cwd(self.device)
                self.ftp = ftp
                return
            except ftplib.error_perm as exc:
                _close(ftp)
                code = str(exc)[:3]
                if code == "530":
                    raise ControllerError(f"{self.endpoint}: login refused for user {self.user!r}: {exc}") from None
                if code.startswith("55"):
                    raise ControllerError(f"{self.endpoint}: device {self.device!r} refused: {exc}") from None
                raise ControllerError(f"{self.endpoint}: {exc}") from None
            except (OSError, EOFError, ftplib.error_temp, ftplib.error_reply, ftplib.error_proto) as exc:
                _close(ftp)
                last = exc
                if k + 1 < self.attempts:
                    self._wait(k)
        raise ControllerError(f"{self.endpoint}: no answer after {self.attempts} attempts "
                              f"(timeout {self.timeout_s:g} s): {_describe(last)}")

    def close(self) -> None:
        if self.ftp is not None:
            try:
                self.ftp.quit()
            except Exception:  # noqa: BLE001 - the connection is going away anyway
                self.ftp.close()
            self.ftp = None

    def store_text(self, name: str, text: str) -> UploadResult:
        """Store ``text`` as file ``name``; 55x refusals are returned, not raised.

        Transient failures (timeouts, resets, 4xx) reconnect and retry; when every try
        failed a :class:`ControllerError` is raised.
        """
        import ftplib
        import io

        from olp_core.errors import ControllerError

        last: BaseException | None = None
        for k in range(self.attempts):
            if self.ftp is None:
                self.connect()
            assert self.ftp is not None
            try:
                data = io.BytesIO(text.replace("\r\n", "\n").encode("ascii"))
                reply = self.ftp.storlines(f"STOR {name}", data)
                return UploadResult(name, True, reply, k + 1)
            except ftplib.error_perm as exc:
                return UploadResult(name, False, str(exc), k + 1)
            except (OSError, EOFError, ftplib.error_temp, ftplib.error_reply, ftplib.error_proto) as exc:
                last = exc
                _close(self.ftp)
                self.ftp = None
                if k + 1 < self.attempts:
                    self._wait(k)
        raise ControllerError(f"{self.endpoint}: storing {name} failed after {self.attempts} attempts: "
                              f"{_describe(last)}")


def _close(ftp) -> None:
    try:
        ftp.close()
    except Exception:  # noqa: BLE001
        pass


def _describe(exc: BaseException | None) -> str:
    if exc is None:
        return "no reply"
    if isinstance(exc, TimeoutError) or type(exc).__name__ == "timeout":
        return "timed out"
    return f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__


class FanucFtpLink(ControllerLink):
    """Uploads the .LS programs to a FANUC controller by FTP (ASCII Program Loader)."""

    class Options(Options):
        host: str = Field("127.0.0.1", min_length=1, description="controller address")
        port: int = Field(21, ge=1, le=65535)
        user: str = Field("", description="FTP user (blank is common on FANUC controllers)")
        password: str = Field("", description="FTP password (prefer password_env)")
        password_env: str | None = Field(None, description="environment variable holding the password")
        device: str = Field("md:", description="target device/directory: md: converts .LS into TP programs")
        timeout_s: float = Field(10.0, gt=0, le=600)
        attempts: int = Field(3, ge=1, le=20, description="tries for transient failures")
        backoff_s: float = Field(0.5, ge=0, le=60)
        backoff_max_s: float = Field(5.0, ge=0, le=600)
        passive: bool = True

    def uploader(self) -> FtpUploader:
        from olp_core.errors import UserInputError

        o = self.options
        password = o.password
        if o.password_env:
            if o.password_env not in os.environ:
                raise UserInputError(f"environment variable {o.password_env} (password_env) is not set")
            password = os.environ[o.password_env]
        return FtpUploader(o.host, o.port, user=o.user, password=password, device=o.device, timeout_s=o.timeout_s,
                           attempts=o.attempts, backoff_s=o.backoff_s, backoff_max_s=o.backoff_max_s,
                           passive=o.passive)

    def run(self, inputs: "LinkInputs", ctx: "StageContext") -> "LinkReport":
        from olp_core.stages import LinkReport, RobotRun

        programs = inputs.programs
        up = self.uploader()
        runs = []
        try:
            for wp in programs.written:
                files = [f for f in wp.files if f.upper().endswith(".LS")]
                run = RobotRun(robot=wp.robot, program=wp.name, extra={"files": [], "attempts": 0})
                ok = bool(files)
                for rel in files:
                    path = ctx.out_dir / rel
                    name = path.name
                    res = up.store_text(name, path.read_text(encoding="ascii"))
                    run.extra["files"].append({"file": name, "ok": res.ok, "reply": res.reply})
                    run.extra["attempts"] += res.attempts
                    if not res.ok:
                        ok = False
                        msg = f"{name}: {res.reply} — {REFUSAL_HINT}"
                        run.errors.append(msg)
                        ctx.warn(f"{up.endpoint}: {msg}")
                run.transferred = ok
                runs.append(run)
        finally:
            up.close()
        return LinkReport(link="fanuc-ftp", endpoint=up.endpoint, robots=runs,
                          extra={"retry_waits_s": up.waits})
