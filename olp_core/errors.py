"""The errors olp raises. The CLI turns an :class:`OlpError` into one line and an exit code.

- :class:`UserInputError` (exit 2): a file, job or option the user gave is wrong.
  It carries the file, line and column when known.
- :class:`PluginError` (exit 1): a plugin failed to load or misbehaved; names the plugin.
- :class:`StageError` (exit 1, or 2 when caused by a UserInputError): a stage failed; names
  the stage, the implementation and the plugin that registered it.
- :class:`RunInterrupted` (exit 128 + the signal's number): ``olp run`` stopped by SIGINT,
  SIGTERM or SIGHUP after removing its unfinished output. Not an :class:`OlpError`: it is a
  :class:`SystemExit`, so no ``except Exception`` in a stage swallows it.
"""

from __future__ import annotations

from pathlib import Path


class OlpError(Exception):
    """Base of all olp errors."""

    exit_code = 1


class UserInputError(OlpError):
    """Bad user input: a CAD file, job, program or option. Exit code 2.

    ``str(err)`` is one line: ``file:line:col: message``.
    """

    exit_code = 2

    def __init__(self, message: str, *, path: str | Path | None = None, line: int | None = None,
                 column: int | None = None) -> None:
        self.message = message
        self.path = str(path) if path is not None else None
        self.line = line
        self.column = column
        super().__init__(self.__str__())

    def __str__(self) -> str:
        where = ""
        if self.path:
            where = self.path
            if self.line is not None:
                where += f":{self.line}"
                if self.column is not None:
                    where += f":{self.column}"
            where += ": "
        return f"{where}{self.message}"


class CadFileError(UserInputError):
    """A CAD file could not be read."""


class JobFileError(UserInputError):
    """A job file is malformed or does not validate."""


class ProgramFileError(UserInputError):
    """A robot program file could not be parsed."""


class OptionsError(UserInputError):
    """An implementation's options do not validate."""


class UnknownImplementationError(UserInputError):
    """A job or option names an implementation nobody registered."""


class OutputFolderError(UserInputError):
    """The output folder cannot be used or written: not olp's, full, read-only, ..."""


class SavedArtifactError(UserInputError):
    """A saved artifact (``artifacts/<stage>.json``, read by ``olp run --from``) does not load,
    holds what its stage could not have produced, or disagrees with the other artifacts or
    the job. ``path`` is the artifact as the user named the output folder."""


class PluginError(OlpError):
    """A plugin failed to load or broke the contract. ``plugin`` names it."""

    def __init__(self, plugin: str, message: str) -> None:
        self.plugin = plugin
        super().__init__(f"plugin {plugin!r}: {message}")


class DuplicateImplementationError(PluginError):
    """Two plugins registered the same (kind, name)."""

    def __init__(self, kind: str, name: str, first: str, second: str) -> None:
        self.kind, self.name, self.first, self.second = kind, name, first, second
        OlpError.__init__(
            self, f"{kind} {name!r} is registered twice: by plugin {first!r} and by plugin {second!r}"
        )
        self.plugin = second


class StageError(OlpError):
    """A stage failed. Names the stage, the implementation and its plugin."""

    def __init__(self, stage: str, use: str, plugin: str, cause: BaseException) -> None:
        self.stage, self.use, self.plugin, self.cause = stage, use, plugin, cause
        if isinstance(cause, UserInputError):
            self.exit_code = 2
        msg = str(cause) or type(cause).__name__
        super().__init__(f"stage {stage!r} ({use}, plugin {plugin!r}): {msg}")


class RobotModelError(OlpError):
    """A robot model is malformed or a kinematic request cannot be served."""


class UnreachableError(OlpError):
    """A pose cannot be reached; ``reason`` is one of out_of_reach, joint_limit, singular."""

    def __init__(self, message: str, reason: str) -> None:
        self.reason = reason
        super().__init__(message)


class ControllerError(OlpError):
    """A controller (real or emulated) refused, failed or never answered."""


class RunInterrupted(SystemExit):
    """A run stopped by a signal (SIGINT, SIGTERM, SIGHUP); the exit code is 128 + its number.

    Raised by the signal handler :func:`olp_core.outdir.staged_output` installs, so the
    unfinished output folder is removed on the way out, as for Ctrl-C.
    """

    def __init__(self, signum: int, name: str) -> None:
        self.signum, self.signal_name = signum, name
        super().__init__(128 + signum)
