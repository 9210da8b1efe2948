# SPDX-License-Identifier: BSD-3-Clause
"""What the machine has room for, checked before a lattice or a solver is allocated (issue 25): a dx too small for
the memory ends with the count and the memory it needs (InputError, exit code 2), not with an out-of-memory kill."""

from __future__ import annotations

import os

from .errors import InputError

#: bytes per particle that building a lattice or a wall takes in numpy at its peak: the positions (3 float64) and
#: the meshgrid's and the stack's temporaries of the same size
BUILD_BYTES_PER_PARTICLE = 96


def host_available_bytes() -> int | None:
    """The memory the system can give this process now (Linux: MemAvailable), or None when it does not say."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def gib(n_bytes: float) -> str:
    return f"{n_bytes / 2**30:.3g} GiB"


def check_build_room(count: float, what: str, spacing: float) -> None:
    """Refuses (InputError) a block of `count` particles that the host could not even build."""
    need = float(count) * BUILD_BYTES_PER_PARTICLE
    free = host_available_bytes()
    if free is not None and need > free:
        raise InputError(
            f"{what} at spacing {spacing:g} m would hold {count:,.0f} particles, {gib(need)} to build, but this "
            f"machine has {gib(free)} available: use a larger dx (the count grows as 1/dx^3 in 3D, 1/dx^2 in 2D)"
        )
