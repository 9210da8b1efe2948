# SPDX-License-Identifier: BSD-3-Clause
"""Atomic file writes: write to a temporary name in the same folder, then rename over the target, so a run
killed at any moment leaves the previous file intact."""

from __future__ import annotations

import contextlib
import errno
import io
import json
import os
import signal
import tempfile
from pathlib import Path

import h5py
import numpy as np

from ..model.errors import InputError, OutputError


@contextlib.contextmanager
def atomic_path(target: str | os.PathLike):
    """Yields a temporary path next to target; on success renames it over target, on error removes it. A write
    the system refuses (a full disk, a file-size limit, a read-only folder: an OSError) becomes OutputError naming
    the file and the cause; the old file stays as it was. HDF5 files come through atomic_h5, so HDF5 never writes
    to the disk itself."""
    target = Path(target)
    try:
        fd, tmp = tempfile.mkstemp(prefix="." + target.name + ".", suffix=".tmp", dir=target.parent)
        os.fchmod(fd, 0o666 & ~_umask())  # mkstemp makes 0600 files; outputs follow the umask like any file
        os.close(fd)
    except OSError as exc:
        raise OutputError(target, exc.strerror or str(exc)) from None
    try:
        yield Path(tmp)
        _fault_injection(target)
        os.replace(tmp, target)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise OutputError(target, exc.strerror or str(exc)) from None
        raise


@contextlib.contextmanager
def atomic_h5(target: str | os.PathLike):
    """Yields an h5py.File that is written whole in memory and then to target through atomic_path. HDF5 itself
    never meets a failing disk: a full disk once left h5py holding a file it could not close, and the process
    crashed at exit (SIGSEGV); here a refused write is a plain OSError, so OutputError. The price: the file's
    image in host memory while it is written (a snapshot: about 37 bytes per particle in float)."""
    buffer = io.BytesIO()
    with h5py.File(buffer, "w") as f:
        yield f
    with atomic_path(target) as tmp, open(tmp, "wb") as out:
        out.write(buffer.getbuffer())


def make_writable_folder(folder: Path, what: str = "output folder") -> None:
    """Creates the folder (and its parents) and proves it writable; InputError (exit code 2) if not."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / ".sphcore-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise InputError(f"cannot write to the {what} {folder}: {exc.strerror}; choose a writable --out") from None


_writes: dict[str, int] = {}


def _fault_injection(target: Path) -> None:
    """For the tests of a killed run: SPHCORE_TEST_KILL_BEFORE_RENAME=NAME:K kills this process with SIGKILL
    when the K-th write of a file called NAME is complete but not yet renamed over the old one. For the tests of
    a full disk: SPHCORE_TEST_FAIL_WRITE=NAME:K[:ERRNO] makes that write fail as the system would (ENOSPC by
    default, or the errno named, e.g. EROFS)."""
    failing = os.environ.get("SPHCORE_TEST_FAIL_WRITE")
    if failing:
        name, count, *code = failing.split(":")
        if target.name == name:
            key = "fail:" + name
            _writes[key] = _writes.get(key, 0) + 1
            if _writes[key] == int(count):
                number = getattr(errno, code[0]) if code else errno.ENOSPC
                raise OSError(number, os.strerror(number), str(target))
    spec = os.environ.get("SPHCORE_TEST_KILL_BEFORE_RENAME")
    if not spec:
        return
    name, _, count = spec.rpartition(":")
    if target.name != name:
        return
    _writes[name] = _writes.get(name, 0) + 1
    if _writes[name] == int(count):
        os.kill(os.getpid(), signal.SIGKILL)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text(target: str | os.PathLike, text: str) -> None:
    with atomic_path(target) as tmp:
        tmp.write_text(text)


def write_json(target: str | os.PathLike, data: dict) -> None:
    write_text(target, json.dumps(data, indent=2, sort_keys=False, default=_json_default, allow_nan=False) + "\n")


def _json_default(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"cannot write {type(value).__name__} to JSON")
