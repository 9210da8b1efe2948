# SPDX-License-Identifier: BSD-3-Clause
"""Exceptions. Bad input raises InputError (a ValueError) before anything is run or written; the C++ core's
own input errors arrive as CoreInputError (an InputError), failures of the machine as RuntimeError. Only
InputError gives the CLI's exit code 2: any other ValueError is a bug and is reported as one (exit 1). A file that
cannot be written (a full disk, a read-only folder) raises OutputError, exit code 1, naming what to do next."""


class SphcoreError(Exception):
    """Base of sphcore's own exceptions."""


class InputError(SphcoreError, ValueError):
    """The input is wrong; the message says what and how to fix it. The CLI exits with code 2."""


class CoreInputError(InputError):
    """An input error found by the C++ core (sphcore._core raises it for its C++ InputError)."""


class BackendNotAvailableError(InputError):
    """A backend (e.g. cuda) was asked for but is not in this build or has no device."""


class DivergedError(SphcoreError):
    """The run diverged; `diagnosis` says where (step, time, particle, field). The CLI exits with code 3."""

    def __init__(self, message: str, diagnosis: dict):
        super().__init__(message)
        self.diagnosis = diagnosis


class OutputError(SphcoreError):
    """A file of the run could not be written (a full disk, a file-size limit, a read-only folder): `path` and
    `cause` say which and why; the run loop adds where the last checkpoint is (`hint`). The file's previous version
    is untouched (every write is atomic). The CLI exits with code 1."""

    def __init__(self, path, cause: str, hint: str = ""):
        self.path, self.cause, self.hint = path, cause, hint
        super().__init__(f"cannot write {path}: {cause}" + (f"; {hint}" if hint else ""))

    def with_hint(self, hint: str) -> "OutputError":
        return OutputError(self.path, self.cause, hint)
