# SPDX-License-Identifier: BSD-3-Clause
"""Case parameters: the defaults every case shares, parsing of `--set KEY=VALUE`, and validation with
messages that say what is wrong and how to fix it. A parameter the C++ solver takes as it is (alpha, nu, the
Lennard-Jones exponents, ...) has C++'s default (sphcore._core.SolverConfig), and the effect choices are the
vocabulary of cpp/sphcore/effects.json (sphcore._core.effect_vocabulary()): neither is written here. Parameters in
the scene's own units (ratios to dx, to g H) have their defaults here."""

from __future__ import annotations

import dataclasses
import json
import math
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from .. import _core
from .errors import InputError

#: C++'s defaults: the one home of a solver setting's default (physics_params.hpp)
_SOLVER = _core.SolverConfig()
#: axis -> (choices, default) of the effect vocabulary
EFFECT_AXES = {a["axis"]: (tuple(c["name"] for c in a["choices"]), a["default"]) for a in _core.effect_vocabulary()}
#: the parameters the effect choices add, as effects.json declares them (name -> its entry)
EFFECT_PARAMETERS = {q["name"]: q for a in _core.effect_vocabulary() for c in a["choices"] for q in c["parameters"]}


@dataclass(frozen=True)
class Parameter:
    default: Any
    help: str
    check: Callable[[Any], str | None] | None = None  # returns an error message or None
    choices: tuple | None = None


def _is_nan(value) -> bool:
    return isinstance(value, float) and math.isnan(value)


def positive(value) -> str | None:
    if _is_nan(value):
        return "is not a number (NaN): give a positive finite number"
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        return "must be a positive finite number"
    return None


def non_negative(value) -> str | None:
    if _is_nan(value):
        return "is not a number (NaN): give zero or a positive finite number"
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
        return "must be zero or a positive finite number"
    return None


def in_range(lo: float, hi: float) -> Callable[[Any], str | None]:
    def check(value):
        if _is_nan(value):
            return f"is not a number (NaN): give a number in [{lo}, {hi}]"
        if not (isinstance(value, (int, float)) and math.isfinite(value) and lo <= value <= hi):
            return f"must lie in [{lo}, {hi}]"
        return None

    return check


H_OVER_DX_RANGE = (1.0, 3.0)


def smoothing_ratio(value) -> str | None:
    """h_over_dx: h below dx leaves a particle too few neighbours; above 3 dx the kernel smooths over many
    spacings and the neighbour count (and cost) grows as (h/dx)^d."""
    lo, hi = H_OVER_DX_RANGE
    msg = in_range(lo, hi)(value)
    if msg is None or _is_nan(value) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return msg
    if value < lo:
        return (
            f"makes h = {value:g} dx, too small for dx: each particle sees too few neighbours for the kernel "
            f"sums; give h_over_dx in [{lo}, {hi}] (1.5 is the default)"
        )
    return (
        f"makes h = {value:g} dx, too large for dx: the kernel smooths over {2 * value:g} spacings and the "
        f"neighbour count grows as (h/dx)^d; give h_over_dx in [{lo}, {hi}] (1.5 is the default)"
    )


#: Parameters every case accepts. Cases override defaults (dx, t_end, output and gauge intervals).
COMMON = {
    "dx": Parameter(0.01, "initial particle spacing (m)", positive),
    "t_end": Parameter(1.0, "simulated time to reach (s)", positive),
    "h_over_dx": Parameter(1.5, "smoothing length over dx (1 to 3; consistency suffers below 1.5)", smoothing_ratio),
    "kernel": Parameter(EFFECT_AXES["kernel"][1], "smoothing kernel", choices=EFFECT_AXES["kernel"][0]),
    "dt_preset": Parameter(
        "default", "time-step criteria: default (conservative) or paper (METHOD.md eq. 9)", choices=("default", "paper")
    ),
    "dt_acoustic_coef": Parameter(0.0, "override the preset's acoustic coefficient (0: preset)", non_negative),
    "dt_force_coef": Parameter(0.0, "override the preset's force coefficient (0: preset)", non_negative),
    "dt_fixed": Parameter(0.0, "fixed time step in s (0: variable)", non_negative),
    "dt_viscous_coef": Parameter(
        0.125,
        "viscosity=laminar: dt <= coef h^2 / nu (Morris et al. 1997), on top of the preset's criteria",
        in_range(0.001, 1.0),
    ),
    "alpha": Parameter(
        _SOLVER.alpha,
        "artificial viscosity alpha (METHOD.md: 0.01 for free-surface flows); the base alpha0 of viscosity=vorticity",
        in_range(0.0, 10.0),
    ),
    "beta": Parameter(_SOLVER.beta, "artificial viscosity beta", in_range(0.0, 10.0)),
    # Effects a scene declares (docs/physics.md). They choose the compiled effect set and the solver settings.
    "viscosity": Parameter(
        EFFECT_AXES["viscosity"][1],
        "viscosity model: artificial (Monaghan, one alpha), vorticity (alpha_vor "
        "grows with the local vorticity) or laminar (Morris et al. 1997, nu)",
        choices=EFFECT_AXES["viscosity"][0],
    ),
    "density_treatment": Parameter(
        "none",
        "density noise treatment: none, global (clip to mean +- 2 std, the "
        "paper's filter), hydrostatic (the same on the deviation from the "
        "hydrostatic density) or delta (delta-SPH diffusion)",
        choices=("none", "global", "hydrostatic", "delta"),
    ),
    "wall_band": Parameter(
        _SOLVER.wall_band,
        "density_treatment=hydrostatic and delta leave alone the fluid with a wall "
        "particle inside its kernel support, whose density excess carries the wall's "
        "pressure (docs/physics.md); false: treat all fluid",
    ),
    "wall_band_over_dx": Parameter(
        _SOLVER.wall_band_over_dx, "width of the wall band over dx, from the wall particles", in_range(0.0, 10.0)
    ),
    "shifting": Parameter(
        _SOLVER.shifting,
        "particle shifting after each step: none, or fickian (dr = -D grad C, along the free surface and the "
        "walls near them; docs/stability.md 'Still water')",
        choices=("none", "fickian"),
    ),
    "shift_coef": Parameter(
        _SOLVER.shift_coef, "shifting=fickian: A of D = A h max(|u|, floor c0) dt", in_range(0.0, 100.0)
    ),
    "shift_speed_floor_over_c0": Parameter(
        _SOLVER.shift_speed_floor_over_c0,
        "shifting=fickian: the floor of the speed in D, over c0 (0: Skillen's D = A h |u| dt; 0.1 shifts still water "
        "too, and made long still water worse: docs/physics.md)",
        in_range(0.0, 1.0),
    ),
    "shift_surface_band": Parameter(
        _SOLVER.shift_surface_band,
        "shifting=fickian: a particle whose div r is below dim - this is near the free surface (shifted along it only)",
        in_range(0.0, 3.0),
    ),
    "shift_max_over_dx": Parameter(
        _SOLVER.shift_max_over_dx, "shifting=fickian: the largest shift of one step, over dx", in_range(0.0, 1.0)
    ),
    "friction_calibration": Parameter(
        "",
        "a calibration.json of `sphcore calibrate-friction`: its C_rough for the walls (run.json keeps the file and the "
        "conditions it holds for; docs/friction.md)",
    ),
    "c_s": Parameter(0.0, "sound speed in m/s (0: automatic, c_s_factor x the largest expected speed)", non_negative),
    "c_s_factor": Parameter(10.0, "automatic sound speed over the largest expected speed", in_range(1.0, 100.0)),
    "rho0": Parameter(_SOLVER.rho0, "reference density (kg/m^3)", positive),
    "lj_d0_over_gH": Parameter(5.0, "Lennard-Jones strength d0 over g H_max", positive),
    "lj_r0_over_dx": Parameter(
        0.5, "Lennard-Jones range r0 over dx (fluid starts at least r0 from walls)", in_range(0.1, 2.0)
    ),
    "lj_p1": Parameter(_SOLVER.lj_p1, "Lennard-Jones repulsive exponent", in_range(1, 16)),
    "lj_p2": Parameter(_SOLVER.lj_p2, "Lennard-Jones attractive exponent (p2 < p1)", in_range(0, 15)),
    "wall_dx_over_dx": Parameter(0.5, "wall particle spacing over dx", in_range(0.1, 1.0)),
    "output_interval": Parameter(0.05, "seconds between particle snapshots (0: none)", non_negative),
    "gauge_interval": Parameter(0.002, "seconds between gauge samples", positive),
    "output_vtu": Parameter(False, "also write each snapshot as VTU (meshio) with a particles.pvd collection"),
    "checkpoint_wall_interval": Parameter(
        600.0,
        "also checkpoint after this many seconds of wall time (0: never; a long run killed loses at most this much)",
        non_negative,
    ),
    "checkpoint_interval": Parameter(
        0.0,
        "seconds between checkpoints (0: with every snapshot, and always at the "
        "end; with snapshots off, only at the end)",
        non_negative,
    ),
    # Run monitors (sphcore.engine.monitors, docs/stability.md): a broken one stops the run with exit code 3.
    "monitor_energy_growth": Parameter(
        0.05, "largest growth of the energy above its running minimum, over rho0 g H V", in_range(0.0, 100.0)
    ),
    "monitor_volume_change": Parameter(
        0.03, "largest relative change of the fluid volume sum m/rho", in_range(0.0, 10.0)
    ),
    "monitor_wall_depth_over_dx": Parameter(
        0.25, "deepest a fluid particle may be past the wall particles' surface, over dx", in_range(0.0, 100.0)
    ),
    "monitor_mach": Parameter(
        1.0, "largest fluid speed over the sound speed (weak compressibility needs far less)", in_range(0.01, 100.0)
    ),
    "monitor_lost_fraction": Parameter(
        0.01,
        "largest share of the fluid particles (initial and inflow) lost through the domain's edge, not an outlet",
        in_range(0.0, 1.0),
    ),
    "monitor_dt_floor": Parameter(
        0.01,
        "smallest variable dt over the acoustic estimate (a collapse of the force criterion is a blow-up)",
        in_range(0.0, 1.0),
    ),
    "deterministic": Parameter(
        _SOLVER.deterministic, "order particles in each cell by id (bitwise-reproducible GPU runs)"
    ),
    "cells_per_support": Parameter(
        _SOLVER.cells_per_support,
        "grid cells per kernel support 2h: 1, 2 or 3 (the same neighbours; a speed setting, benchmarks/RESULTS.md)",
        choices=(1, 2, 3),
    ),
    "clip_rows": Parameter(
        _SOLVER.clip_rows, "skip the rows of grid cells beyond the support (the same neighbours; false for timings)"
    ),
}

#: (acoustic, force) coefficients of the time step: the default is C++'s; the paper's is METHOD.md eq. 9


def _effect_parameter(q: dict) -> "Parameter":
    check = positive if q["positive"] else in_range(q["min"], q["max"])
    return Parameter(q["default"], q["doc"], check)


#: the effect choices' parameters (alpha_max, c_vorticity, nu, c_rough, delta, ...): declared in effects.json,
#: every case accepts them
COMMON.update({name: _effect_parameter(q) for name, q in EFFECT_PARAMETERS.items()})

DT_PRESETS = {"default": (_SOLVER.dt_acoustic_coef, _SOLVER.dt_force_coef), "paper": (1.5, 0.3)}


def intervals(output: float, gauges: float) -> dict[str, Parameter]:
    """A case's own defaults of the snapshot and gauge intervals (their help and checks stay COMMON's)."""
    return {
        "output_interval": dataclasses.replace(COMMON["output_interval"], default=output),
        "gauge_interval": dataclasses.replace(COMMON["gauge_interval"], default=gauges),
    }


def parse_value(key: str, text: str, default: Any) -> Any:
    """Converts the text of `--set key=text` to the type of the default."""
    try:
        if isinstance(default, bool):
            low = text.strip().lower()
            if low in ("1", "true", "yes", "on"):
                return True
            if low in ("0", "false", "no", "off"):
                return False
            raise ValueError
        if isinstance(default, int):
            return int(text)
        if isinstance(default, float):
            return float(text)
        return text
    except ValueError:
        raise InputError(f"--set {key}={text}: expected a {type(default).__name__}") from None


def parse_overrides(items: list[str] | None) -> dict[str, str]:
    out: dict[str, str] = {}
    for item in items or []:
        if "=" not in item:
            raise InputError(f"--set {item!r}: write KEY=VALUE, e.g. --set dx=0.002")
        key, value = item.split("=", 1)
        out[key.strip()] = value.strip()
    return out


def resolve(spec: dict[str, Parameter], overrides: dict[str, Any], case: str) -> dict[str, Any]:
    """Defaults updated with overrides (strings are parsed), each value checked. Unknown keys list the valid ones."""
    unknown = sorted(set(overrides) - set(spec))
    if unknown:
        raise InputError(
            f"unknown parameter{'s' if len(unknown) > 1 else ''} {', '.join(unknown)} for case {case}; "
            f"valid keys: {', '.join(sorted(spec))}"
        )
    values = {}
    for key, p in spec.items():
        v = overrides.get(key, p.default)
        if isinstance(v, str) and not isinstance(p.default, str):
            v = parse_value(key, v, p.default)
        if isinstance(p.default, float) and isinstance(v, int) and not isinstance(v, bool):
            v = float(v)
        if p.choices is not None and v not in p.choices:
            raise InputError(
                f"{key}={v!r} is not valid for case {case}: choose one of {', '.join(map(str, p.choices))}"
            )
        if p.check is not None:
            msg = p.check(v)
            if msg:
                raise InputError(f"{key}={v!r} {msg} ({p.help})")
        values[key] = v
    if values.get("lj_p2", 0) >= values.get("lj_p1", 1):
        raise InputError(
            f"lj_p2={values['lj_p2']} must be smaller than lj_p1={values['lj_p1']} (usually 4, 2 or 12, 4)"
        )
    return values


def friction_calibration(params: dict) -> tuple[dict, dict | None]:
    """The parameters with the C_rough of params["friction_calibration"] (a calibration.json of `sphcore
    calibrate-friction`), and what run.json keeps of it (the file, the value, the conditions), or (params, None)
    when none is named. InputError for a file that cannot be read, holds no calibrated value, or a c_rough given
    beside it; a warning where the run's dx, h/dx or wall spacing differ from the calibration's."""
    name = params.get("friction_calibration") or ""
    if not name:
        return params, None
    path = Path(name)
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise InputError(
            f"friction_calibration={name}: cannot read it as a calibration.json ({type(exc).__name__}: {exc}); give the "
            f"calibration.json that `sphcore calibrate-friction` wrote"
        ) from None
    c = data.get("c_rough") if isinstance(data, dict) else None
    if not isinstance(c, (int, float)) or not math.isfinite(c) or c < 0:
        raise InputError(
            f"friction_calibration={name}: it holds no calibrated C_rough (the calibration did not converge: "
            f"{(data or {}).get('message', 'no message') if isinstance(data, dict) else 'not a calibration'})"
        )
    if params.get("c_rough", 0.0) not in (0.0, c):
        raise InputError(
            f"friction_calibration={name} sets c_rough = {c:g}, and c_rough = {params['c_rough']:g} is given too: give one"
        )
    cond = data.get("conditions", {})
    differ = [
        f"{key} {params[key]:g} (calibrated at {cond[key]:g})"
        for key in ("dx", "h_over_dx", "wall_dx_over_dx")
        if key in cond and key in params and not math.isclose(float(params[key]), float(cond[key]), rel_tol=1e-9)
    ]
    if differ:
        warnings.warn(
            f"friction_calibration={name}: C_rough = {c:g} was calibrated for other conditions: {', '.join(differ)}; "
            f"C_rough depends on them (docs/friction.md)",
            stacklevel=3,
        )
    record = {"file": str(path.resolve()), "c_rough": float(c), "conditions": cond, "differs": differ}
    return dict(params, c_rough=float(c)), record
