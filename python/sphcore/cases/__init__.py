# SPDX-License-Identifier: BSD-3-Clause
"""Layer 4, cases: the built-in cases (CONTRACT.md) and the loader of cases and scene files. Each case module
provides parameters(variant) (defaults over model.parameters.COMMON) and build(params, variant) -> Scene; a new
case is a module here and its entry in CASES."""

from __future__ import annotations

from ..model.errors import InputError
from . import (
    channel_2d,
    channel_inflow,
    chute,
    dam_break_2d,
    dam_break_3d,
    friction_channel,
    hydraulic_jump,
    plunging_jet,
    spheric_2,
    still_tank,
)

#: case name -> (module, variant)
CASES = {
    "dam-break-2d": (dam_break_2d, "martin-moyce"),
    "dam-break-2d-ko": (dam_break_2d, "koshizuka-oka"),
    "dam-break-3d": (dam_break_3d, "lobovsky"),
    "still-tank-2d": (still_tank, "2d"),
    "still-tank-3d": (still_tank, "3d"),
    "wedge-tank-2d": (still_tank, "wedge"),
    "poiseuille-2d": (channel_2d, "poiseuille"),
    "couette-2d": (channel_2d, "couette"),
    "channel-inflow": (channel_inflow, "2d"),
    "friction-channel-2d": (friction_channel, "2d"),
    "friction-channel-3d": (friction_channel, "3d"),
    "hydraulic-jump": (hydraulic_jump, "2d"),
    "chute": (chute, "2d"),
    "plunging-jet": (plunging_jet, "2d"),
    "spheric-2": (spheric_2, "kleefsman"),
}


def case_names() -> list[str]:
    return sorted(CASES)


def lookup(name: str):
    if name not in CASES:
        raise InputError(
            f"unknown case {name!r}: built-in cases are {', '.join(case_names())}, or give the path "
            f"of a Python scene file"
        )
    return CASES[name]
