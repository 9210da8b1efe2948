# SPDX-License-Identifier: BSD-3-Clause
"""checkpoint.h5: everything a run needs to continue exactly where it stopped (CONTRACT.md, issue 7).

Written atomically at a step boundary. It holds the particle fields in the store's order (so the first binning
after a resume sorts exactly as the uninterrupted run would), the solver's counters (time, steps, force passes,
id counter, lost particles, the dt history), the effect fields (alpha_vor), the run loop's schedule (next gauge,
snapshot and checkpoint times), the gauge rows so far, the monitors, the snapshot list, and what identifies the
run (format version, sphcore version, case, scene file hash, backend, precision, compiled effect set, every
parameter). Each array carries a CRC-32, so a damaged file is refused rather than resumed from wrong data."""

from __future__ import annotations

import hashlib
import json
import zlib
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from ..model.errors import InputError
from ..support.atomic import atomic_h5

FORMAT = "sphcore-checkpoint"
FORMAT_VERSION = 1
NAME = "checkpoint.h5"


class CheckpointError(InputError):
    """A checkpoint that cannot be resumed: missing, truncated, corrupt, foreign, or from another version or case."""


@dataclass
class Checkpoint:
    meta: dict  # what identifies the run: case, scene file, backend, precision, kernel, dim, parameters, version
    counters: dict  # Solver.counters()
    loop: dict  # the run loop's schedule, monitors, snapshot entries, wall time so far
    fields: dict  # pos, vel, rho, kind, id (and alpha): arrays in store order
    gauge_rows: list


def scene_file_hash(case: str) -> str:
    """sha256 of a scene file (a case given as a path to a .py file), '' for a built-in case."""
    if not case.endswith(".py"):
        return ""
    return hashlib.sha256(Path(case).read_bytes()).hexdigest()


def _crc(values: np.ndarray) -> int:
    return zlib.crc32(np.ascontiguousarray(values).view(np.uint8).reshape(-1))


def write_checkpoint(path: Path, meta: dict, counters: dict, loop: dict, fields: dict, gauge_rows: list) -> None:
    with atomic_h5(path) as f:
        f.attrs["format"] = FORMAT
        f.attrs["format_version"] = FORMAT_VERSION
        for key, value in (("meta", meta), ("counters", counters), ("loop", loop)):
            f.attrs[key] = json.dumps(value)
        group = f.create_group("fields")
        for name, values in fields.items():
            d = group.create_dataset(name, data=values)
            d.attrs["crc32"] = _crc(values)
        rows = np.frombuffer(json.dumps(gauge_rows).encode(), dtype=np.uint8)
        d = f.create_dataset("gauge_rows_json", data=rows)
        d.attrs["crc32"] = _crc(rows)


def read_checkpoint(path: Path, version: str) -> Checkpoint:
    """Reads and checks a checkpoint; CheckpointError (exit code 2) says what is wrong and what to do."""
    path = Path(path)
    again = "start the run again without --resume (or resume from a copy of an intact run folder)"
    if not path.is_file():
        raise CheckpointError(f"{path} does not exist: there is nothing to resume in {path.parent}; {again}")
    try:
        with h5py.File(path, "r") as f:
            if f.attrs.get("format") != FORMAT:
                raise CheckpointError(f"{path} is not a sphcore checkpoint (no '{FORMAT}' mark): {again}")
            file_version = int(f.attrs["format_version"])
            meta, counters, loop = (json.loads(f.attrs[k]) for k in ("meta", "counters", "loop"))
            fields = {}
            for name, d in f["fields"].items():
                values = d[()]
                if _crc(values) != int(d.attrs["crc32"]):
                    raise CheckpointError(f"{path} is corrupt: field '{name}' fails its checksum; {again}")
                fields[name] = values
            rows = f["gauge_rows_json"][()]
            if _crc(rows) != int(f["gauge_rows_json"].attrs["crc32"]):
                raise CheckpointError(f"{path} is corrupt: the gauge rows fail their checksum; {again}")
            gauge_rows = json.loads(rows.tobytes().decode())
    except CheckpointError:
        raise
    except (OSError, KeyError, ValueError, TypeError) as exc:
        raise CheckpointError(f"{path} cannot be read (truncated or corrupt: {exc}); {again}") from None
    if file_version != FORMAT_VERSION:
        raise CheckpointError(
            f"{path} has checkpoint format {file_version}; this sphcore reads format "
            f"{FORMAT_VERSION}: resume with the sphcore that wrote it, or {again}"
        )
    if meta.get("sphcore_version") != version:
        raise CheckpointError(
            f"{path} was written by sphcore {meta.get('sphcore_version')}, this is sphcore {version}: "
            f"a resumed run must use the same version to continue exactly; install "
            f"{meta.get('sphcore_version')} to resume, or {again}"
        )
    missing = {"pos", "vel", "rho", "kind", "id"} - set(fields)
    if missing:
        raise CheckpointError(f"{path} lacks the fields {', '.join(sorted(missing))}; {again}")
    n = len(fields["id"])
    if any(len(v) != n for v in fields.values()) or len(np.unique(fields["id"])) != n:
        raise CheckpointError(f"{path} is inconsistent (field lengths or particle ids); {again}")
    return Checkpoint(meta, counters, loop, fields, gauge_rows)
