# SPDX-License-Identifier: BSD-3-Clause
"""A scene: particles, domain, gravity, effects and parameters, validated before it reaches the C++ core,
and turned into the solver's settings (sound speed, smoothing length, wall constants, time-step criteria)."""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .. import _core
from .effect_sets import cached_sets, why_not_buildable
from .errors import InputError
from .gauges import check_gauges
from .geometry import estimate_wall_normals, nearest_point
from .outlets import check_outlets
from .parameters import COMMON, DT_PRESETS, EFFECT_AXES, EFFECT_PARAMETERS, friction_calibration
from .steady import SteadyStop

#: Effects a scene may name, by axis. kernel, viscosity, wall and the delta density treatment choose the compiled
#: effect set (the pair loop); the global and hydrostatic density filters are steps of every set.
KNOWN_EFFECTS = {
    "kernel": EFFECT_AXES["kernel"][0],
    "viscosity": EFFECT_AXES["viscosity"][0],
    "wall": EFFECT_AXES["wall"][0],
    "density": ("none", "global", "hydrostatic") + tuple(c for c in EFFECT_AXES["diffusion"][0] if c != "none"),
}


#: the particle shifting's parameters (a step of every compiled set, physics/particle_shifting.hpp)
SHIFT_PARAMETERS = ("shifting", "shift_coef", "shift_speed_floor_over_c0", "shift_surface_band", "shift_max_over_dx")


def compiled_effect_sets(backend: str = "omp") -> list[str]:
    """Names of the effect sets this build compiled, or loaded, for the backend (sphcore.build_info()'s
    "effect_sets"; "cuda_effect_sets" for the CUDA passes)."""
    info = _core.build_info()
    return list(info.get("cuda_effect_sets", []) if backend == "cuda" else info["effect_sets"])


def effect_set_name(kernel: str, viscosity: str, wall: str, diffusion: str) -> str:
    """The compiled set's name, as build_info() and run.json's "kernel" write it."""
    return f"{kernel}-{viscosity}-{wall}" + ("" if diffusion == "none" else f"-{diffusion}")


@dataclass
class Scene:
    case: str
    dim: int
    params: dict
    lo: np.ndarray
    hi: np.ndarray
    fluid: np.ndarray
    walls: np.ndarray
    gravity: np.ndarray
    depth_max: float  # deepest still water (m): sets the sound speed and the wall constant d0
    speed_expected: float = 0.0  # largest expected speed if larger than sqrt(2 g depth_max) (inflow)
    periodic: tuple = (False, False, False)
    fluid_rho: np.ndarray | None = None
    fluid_vel: np.ndarray | None = None
    # Effects: None takes them from the parameters (viscosity, c_rough, density_treatment); a value given here
    # wins and is written back into params, so run.json's parameters and effects agree.
    viscosity: str | None = None
    wall_model: str | None = None  # "lj", or "lj_friction" when c_rough > 0
    density_treatment: str | None = None
    still_water_level: float | None = None  # z of the still water surface (m): the hydrostatic filter's rho_h(z)
    wall_vel: np.ndarray | None = None  # wall particle velocities (moving walls, e.g. Couette's upper plate)
    wall_energy_scale: float | None = None  # d0 / lj_d0_over_gH (m^2/s^2); None: max(g depth_max, v_expected^2/2)
    wall_normals: np.ndarray | None = None  # unit normals into the fluid, one per wall particle (None: estimated)
    energy_budget: bool = True  # False where energy is fed in (moving walls, driven periodic flows): no energy monitor
    # host gauges: HostGauge(function, fields), computed in Python from the few fields they name (a bare callable
    # (state) -> dict gets every field, a full host copy per sample)
    gauges: list = field(default_factory=list)
    device_gauges: list = field(default_factory=list)  # sphcore.model.gauges gauges, computed on the backend
    reports: list = field(default_factory=list)  # callables (scene, run_dir, gauges) -> list of PNG names
    inlets: list = field(default_factory=list)  # sphcore.Inlet: fluid fed in at a discharge Q(t)
    outlets: list = field(default_factory=list)  # sphcore.Outlet: planes where fluid leaves (particles_out)
    coordinates: str = "z up, x along the flow"
    # A case's comparison with reference data: (gauges: {column: array}) -> dict, written to run.json's
    # "validation" after the run (the built-in cases: the front against the experiment, Q against the inlet's, ...)
    validation: Callable[[dict], dict] | None = None
    probes: dict = field(default_factory=dict)  # named points a case reports on: name -> {"pos": ..., ...}
    data: dict = field(default_factory=dict)  # a case's own values, by name, for its gauges, validation, reports
    # sphcore.SteadyStop: the run ends (status ok) once these gauge columns' window means are within a tolerance
    # of a target, before t_end (run.json's "steady" says when)
    steady: SteadyStop | None = None

    def __setattr__(self, name: str, value) -> None:
        # a declared Scene: a misspelt or undeclared attribute is an error, not a field nobody reads
        if not name.startswith("_") and name not in _FIELDS:
            raise InputError(
                f"Scene has no field {name!r}: its fields are {', '.join(sorted(_FIELDS))} "
                f"(a case's own values go in data or probes, its check of the results in validation)"
            )
        object.__setattr__(self, name, value)

    def __post_init__(self) -> None:
        # Scene files may pass lists: make the arrays numpy arrays (validate() checks their shapes).
        for name in ("lo", "hi", "gravity", "fluid", "walls", "fluid_rho", "fluid_vel", "wall_vel", "wall_normals"):
            value = getattr(self, name)
            if value is not None and not isinstance(value, np.ndarray):
                try:
                    setattr(self, name, np.asarray(value, dtype=float))
                except (TypeError, ValueError):
                    raise InputError(f"scene {self.case}: {name} must be an array of numbers") from None
        if self.walls.size == 0:
            self.walls = self.walls.reshape(0, self.dim)
        self.params, calibration = friction_calibration(self.params)
        if calibration is not None:
            self.data["friction_calibration"] = calibration
        p = self.params
        if self.viscosity is None:
            self.viscosity = p.get("viscosity", "artificial")
        if self.density_treatment is None:
            self.density_treatment = p.get("density_treatment", "none")
        if self.wall_model is None:
            self.wall_model = "lj_friction" if p.get("c_rough", 0.0) > 0 else "lj"
        driven = any(self.periodic[d] and self.gravity[d] != 0 for d in range(self.dim))
        if driven or (self.wall_vel is not None and np.any(np.asarray(self.wall_vel) != 0)):
            self.energy_budget = False  # energy is fed in: the energy monitor does not apply
        if self.inlets:
            # the energy monitor checks the open system's budget (what the inlets bring in is counted)
            # the scene's own inlets, at its spacing where one has none: the user's Inlet objects stay as given
            self.inlets = [inlet if inlet.dx else dataclasses.replace(inlet, dx=self.dx) for inlet in self.inlets]
            self.speed_expected = max(self.speed_expected, self._inflow_speed())
        written = {"viscosity": self.viscosity, "density_treatment": self.density_treatment}
        if any(k in p and p[k] != v for k, v in written.items()):
            self.params = dict(p, **written)

    def _inflow_speed(self) -> float:
        """The fastest inflow water can get: the largest inlet velocity plus the fall from the inlet to the
        bottom of the domain, sqrt(U^2 + 2 g drop); it sets the sound speed with the other speed scales."""
        g = float(np.linalg.norm(self.gravity))
        up = -self.gravity / g if g > 0 else np.zeros(self.dim)
        speed = 0.0
        for inlet in self.inlets:
            if np.shape(inlet.centre) != (self.dim,) or not inlet.dx or len(inlet.layer_points()) == 0:
                continue  # validate() reports it
            u = inlet.q_max / inlet.area
            drop = max(float((inlet.centre - self.lo) @ up), 0.0)
            speed = max(speed, math.sqrt(u * u + 2.0 * g * drop))
        return speed

    # ---- derived quantities -------------------------------------------------------------------------
    @property
    def wall_spacing(self) -> float:
        """The wall particles' spacing, wall_dx_over_dx x dx."""
        return self.params.get("wall_dx_over_dx", 1.0) * self.dx

    @property
    def dx(self) -> float:
        return float(self.params["dx"])

    @property
    def h(self) -> float:
        return self.params["h_over_dx"] * self.dx

    @property
    def g(self) -> float:
        return float(np.linalg.norm(self.gravity))

    @property
    def speed_scale(self) -> float:
        return max(math.sqrt(2.0 * self.g * self.depth_max), self.speed_expected)

    @property
    def sound_speed(self) -> float:
        if self.params["c_s"] > 0:
            return float(self.params["c_s"])
        return self.params["c_s_factor"] * self.speed_scale

    @property
    def energy_scale(self) -> float:
        """The Lennard-Jones strength d0 over lj_d0_over_gH (m^2/s^2): g H_max, or v_expected^2 / 2 when that is
        larger (flows driven by a moving wall or an inflow rather than by gravity)."""
        if self.wall_energy_scale is not None:
            return float(self.wall_energy_scale)
        return max(self.g * self.depth_max, 0.5 * self.speed_expected**2)

    @property
    def fluid_mass(self) -> float:
        return self.params["rho0"] * self.dx**self.dim

    @property
    def effects(self) -> list[str]:
        """What the scene declared, for run.json: kernel, viscosity and wall, and the density treatment and the
        particle shifting unless they are none, e.g. ["kernel:wendland", "viscosity:artificial", "wall:lj", "density:delta"]."""
        out = [f"kernel:{self.params['kernel']}", f"viscosity:{self.viscosity}", f"wall:{self.wall_model}"]
        if self.density_treatment != "none":
            out.append(f"density:{self.density_treatment}")
        if self.params.get("shifting", "none") != "none":
            out.append(f"shifting:{self.params['shifting']}")
        return out

    @property
    def diffusion(self) -> str:
        return "delta" if self.density_treatment == "delta" else "none"

    @property
    def density_filter(self) -> str:
        return self.density_treatment if self.density_treatment in ("global", "hydrostatic") else "none"

    @property
    def c_rough(self) -> float:
        return float(self.params.get("c_rough", 0.0)) if self.wall_model == "lj_friction" else 0.0

    def compiled_wall_model(self, compiled: list[str] | None = None) -> str:
        """The wall axis of the set that runs. A frictionless wall (c_rough = 0) runs the lj_friction set when
        only that one is compiled for the other axes (e.g. wendland-vorticity-lj_friction): with c_rough = 0
        its friction term is exactly zero and the run is the plain lj run, bit for bit (tests/python/
        test_physics_ii.py)."""
        compiled = compiled_effect_sets() if compiled is None else compiled
        k, v, d = self.params["kernel"], self.viscosity, self.diffusion
        if (
            self.wall_model == "lj"
            and self.c_rough == 0.0
            and effect_set_name(k, v, "lj", d) not in compiled
            and effect_set_name(k, v, "lj_friction", d) in compiled
        ):
            return "lj_friction"
        return self.wall_model

    def effect_spec(self) -> str:
        """The set as SPHCORE_EFFECT_SETS names it: kernel:viscosity:wall[:diffusion]."""
        return f"{self.params['kernel']}:{self.viscosity}:{self.compiled_wall_model()}" + (
            f":{self.diffusion}" if self.diffusion != "none" else ""
        )

    def effect_set(self, compiled: list[str] | None = None) -> str:
        """Name of the compiled effect set this scene runs."""
        return effect_set_name(
            self.params["kernel"], self.viscosity, self.compiled_wall_model(compiled), self.diffusion
        )

    def dt_coefficients(self) -> tuple[float, float]:
        acoustic, force = DT_PRESETS[self.params["dt_preset"]]
        if self.params["dt_acoustic_coef"] > 0:
            acoustic = self.params["dt_acoustic_coef"]
        if self.params["dt_force_coef"] > 0:
            force = self.params["dt_force_coef"]
        return acoustic, force

    def dt_force_length(self) -> float:
        """L of the force criterion dt = C sqrt(L / |a|): h in the paper's preset (METHOD.md eq. 9); min(h, r0) by
        default, because the stiffest force is the Lennard-Jones wall's, which varies over r0, not h: with L = h a
        fluid particle started within r0 of a wall makes RK3 unstable for h > 2 dx (test_perturbed_starts.py,
        docs/stability.md)."""
        h = self.h
        if self.params["dt_preset"] == "paper":
            return h
        return min(h, self.params["lj_r0_over_dx"] * self.dx)

    def viscous_dt(self) -> float:
        """The viscous step limit dt <= dt_viscous_coef h^2 / nu of laminar viscosity (inf otherwise): the solver's
        acoustic and force criteria do not contain it, so it reaches the solver as dt_max."""
        if self.viscosity != "laminar":
            return math.inf
        return self.params.get("dt_viscous_coef", 0.125) * self.h**2 / self.params.get("nu", 1e-6)

    def acoustic_dt(self, preset: str | None = None) -> float:
        """The solver's acoustic time step at the expected speed (C++'s formula, _core.acoustic_dt: with the
        vorticity viscosity alpha is its largest, alpha_max), with the scene's coefficients or a preset's."""
        config = _core.SolverConfig(**self._config_values("omp", "double"))
        if preset is not None:
            config.dt_acoustic_coef = DT_PRESETS[preset][0]
        return _core.acoustic_dt(config, self.speed_scale)

    def estimated_dt(self) -> float:
        if self.params["dt_fixed"] > 0:
            return self.params["dt_fixed"]
        return min(self.acoustic_dt(), self.viscous_dt())

    # ---- validation --------------------------------------------------------------------------------
    def validate(self) -> None:
        """Raises InputError with a message that says what is wrong and how to fix it."""
        d = self.dim
        if d not in (2, 3):
            raise InputError(f"scene {self.case}: dim must be 2 or 3, not {d}")
        self._check_parameters()
        for name, arr in (("fluid", self.fluid), ("walls", self.walls)):
            if arr.ndim != 2 or arr.shape[1] != d:
                raise InputError(f"scene {self.case}: {name} positions must be an (n, {d}) array, got {arr.shape}")
            if not np.all(np.isfinite(arr)):
                bad = int(np.argwhere(~np.isfinite(arr))[0][0])
                raise InputError(f"scene {self.case}: {name} position {bad} is NaN or infinite: fix the input arrays")
        if len(self.fluid) == 0 and not self.inlets:
            raise InputError(
                f"scene {self.case} has no fluid particles: the fluid regions are empty or smaller than "
                f"dx = {self.dx} m; give the scene a fluid region at least dx across, or a smaller dx "
                f"(or an inlet that fills it)"
            )
        if self.steady is not None and not isinstance(self.steady, SteadyStop):
            raise InputError(
                f"scene {self.case}: steady must be a sphcore.SteadyStop(columns, target, tolerance, window_s), "
                f"not {type(self.steady).__name__}"
            )
        if np.any(self.hi <= self.lo):
            raise InputError(f"scene {self.case}: the domain box has no extent (lo {self.lo}, hi {self.hi})")
        if np.any(self.hi - self.lo < self.dx):
            raise InputError(
                f"scene {self.case}: dx = {self.dx} m is larger than the domain "
                f"({self.hi - self.lo} m): choose a smaller dx"
            )
        for name, arr in (("fluid", self.fluid), ("wall", self.walls)):
            outside = np.any((arr < self.lo) | (arr > self.hi), axis=1)
            if np.any(outside):
                i = int(np.argmax(outside))
                raise InputError(
                    f"scene {self.case}: {int(outside.sum())} {name} particle(s) lie outside the domain "
                    f"box, the first at {arr[i]}; enlarge the domain (lo {self.lo}, hi {self.hi})"
                )
        if self.fluid_rho is not None:
            rho = self.fluid_rho
            if rho.shape != (len(self.fluid),):
                raise InputError(
                    f"scene {self.case}: fluid density must be one value per fluid particle, shape "
                    f"({len(self.fluid)},), got {rho.shape}: fix fluid_rho"
                )
            bad = ~np.isfinite(rho) | (rho <= 0)
            if np.any(bad):
                i = int(np.argmax(bad))
                raise InputError(
                    f"scene {self.case}: fluid density {i} is {rho[i]}, not a positive finite number "
                    f"({int(bad.sum())} such): fix fluid_rho (or leave it None for rho0)"
                )
        for name, vel, pos in (("fluid", self.fluid_vel, self.fluid), ("wall", self.wall_vel, self.walls)):
            if vel is None:
                continue
            if vel.shape != pos.shape:
                raise InputError(
                    f"scene {self.case}: {name} velocities must be one row per {name} particle, shape "
                    f"{pos.shape}, got {vel.shape}: fix {name}_vel"
                )
            if not np.all(np.isfinite(vel)):
                i = int(np.argwhere(~np.isfinite(vel))[0][0])
                raise InputError(
                    f"scene {self.case}: {name} velocity {i} is NaN or infinite ({vel[i]}): fix "
                    f"{name}_vel (or leave it None for rest)"
                )
        if self.wall_normals is not None:
            wn = np.asarray(self.wall_normals, dtype=float)
            if (
                wn.shape != self.walls.shape
                or not np.all(np.isfinite(wn))
                or np.any(np.abs(np.linalg.norm(wn, axis=1) - 1) > 1e-6)
            ):
                raise InputError(
                    f"scene {self.case}: wall_normals must be unit vectors, one row per wall particle "
                    f"({self.walls.shape}), pointing into the fluid"
                )
        self._check_effects()
        self._check_fluid_wall_clearance()
        for inlet in self.inlets:
            inlet.check(self)
        check_outlets(self)
        check_gauges(self)  # the device gauges: types, names, places
        self._check_sound_speed()
        self._check_dt_preset()

    def _check_parameters(self) -> None:
        """The checks of parameters.COMMON on the scene's values: a scene file may build params without
        parameters.resolve, and a NaN dx or an h too small for dx must not reach the C++ core."""
        for key, spec in COMMON.items():
            if key not in self.params:
                continue
            value = self.params[key]
            if (
                spec.choices is not None
                and value not in spec.choices
                and key not in ("kernel", "viscosity", "density_treatment")
            ):
                raise InputError(
                    f"scene {self.case}: {key}={value!r} is not valid: choose one of "
                    f"{', '.join(map(str, spec.choices))}"
                )
            msg = spec.check(value) if spec.check is not None else None
            if msg:
                raise InputError(f"scene {self.case}: {key}={value!r} {msg} ({spec.help})")

    def _check_effects(self) -> None:
        """Unknown effects, contradictory combinations and effect sets this build lacks are InputErrors that
        name them."""
        p = self.params
        declared = {
            "kernel": p["kernel"],
            "viscosity": self.viscosity,
            "wall": self.wall_model,
            "density": self.density_treatment,
        }
        for axis, value in declared.items():
            if value not in KNOWN_EFFECTS[axis]:
                raise InputError(
                    f"scene {self.case}: unknown {axis} effect {value!r}: choose one of "
                    f"{', '.join(KNOWN_EFFECTS[axis])}"
                )
        c_rough = float(p.get("c_rough", 0.0))
        if self.wall_model == "lj" and c_rough > 0:
            raise InputError(
                f"scene {self.case}: c_rough = {c_rough:g} asks for wall friction but the scene sets "
                f"the frictionless wall model 'lj': set c_rough = 0 or the wall model 'lj_friction'"
            )
        if self.viscosity == "laminar" and p.get("alpha", 0.0) != COMMON["alpha"].default:
            warnings.warn(
                f"scene {self.case}: viscosity=laminar has no artificial viscosity, so alpha = "
                f"{p['alpha']:g} only enters the acoustic time-step criterion",
                UserWarning,
                stacklevel=3,
            )
        if self.viscosity == "vorticity" and p.get("alpha_max", 1.0) < p.get("alpha", 0.0):
            raise InputError(
                f"scene {self.case}: viscosity=vorticity needs alpha_max >= alpha (alpha_max = "
                f"{p['alpha_max']:g}, alpha = {p['alpha']:g})"
            )
        if self.density_treatment == "hydrostatic":
            g = np.asarray(self.gravity, dtype=float)
            if self.g == 0 or np.any(g[:-1] != 0) or g[-1] >= 0:
                raise InputError(
                    f"scene {self.case}: density_treatment=hydrostatic filters the deviation from "
                    f"rho_h(z) under gravity along -z, but gravity is {list(g)}: use "
                    f"density_treatment=delta (it takes any gravity vector) or global"
                )
            if self.still_water_level is None or not math.isfinite(self.still_water_level):
                raise InputError(
                    f"scene {self.case}: density_treatment=hydrostatic needs the still-water level (the "
                    f"scene's still_water_level, z in m), which this scene does not set: use "
                    f"density_treatment=delta or global, or set Scene.still_water_level"
                )
        compiled = compiled_effect_sets()
        name = self.effect_set(compiled)
        # a set neither compiled nor in the cache is built on demand when it can be (engine/effect_sets.py)
        why_not = None if name in compiled or name in cached_sets() else why_not_buildable()
        if why_not is not None:
            wanted = self.effect_spec()
            why = [f"kernel={p['kernel']}", f"viscosity={self.viscosity}"]
            why.append(f"c_rough={c_rough:g}" if self.wall_model == "lj_friction" else "c_rough=0")
            if self.diffusion == "delta":
                why.append("density_treatment=delta")
            raise InputError(
                f"scene {self.case}: {', '.join(why[:-1])} and {why[-1]} need the effect set {name}, which this build "
                f"does not "
                f"compile (compiled: {', '.join(compiled)}), and {why_not}; change one of these parameters, or add "
                f"\"{wanted}\" to the CMake option SPHCORE_EFFECT_SETS and reinstall (README, 'Compiled effect sets')"
            )

    #: The closest a fluid particle may start to a wall particle, over r0. Closer, the Lennard-Jones wall fires it
    #: out at more than 2 sqrt(g H) and the start breaks the volume monitor (docs/stability.md, measured by
    #: test_perturbed_starts.py: at 0.5 r0, 3.2 sqrt(g H) and a 3.5 % volume change).
    MIN_WALL_CLEARANCE = 0.6

    def _check_fluid_wall_clearance(self) -> None:
        if len(self.walls) == 0 or len(self.fluid) == 0:
            return
        p = self.params
        r0 = p["lj_r0_over_dx"] * self.dx
        nearest, _ = nearest_point(self.fluid, self.walls, max(r0, 1e-12))  # inf beyond r0
        worst = int(np.argmin(nearest))
        if nearest[worst] < self.MIN_WALL_CLEARANCE * r0:
            s = min(r0 / max(nearest[worst], 1e-300), 100.0)  # (a particle on a wall particle: "at least")
            d0 = p["lj_d0_over_gH"] * self.energy_scale
            phi = float(_core.lj_potential(r0 / s, d0, r0, int(p["lj_p1"]), int(p["lj_p2"])))  # C++'s potential
            kick = math.sqrt(2 * phi)
            about = "more than" if s == 100.0 else "about"
            raise InputError(
                f"scene {self.case}: fluid overlaps the walls: fluid particle {worst} at {self.fluid[worst]} is "
                f"{nearest[worst]:.3g} m from a wall particle, less than {self.MIN_WALL_CLEARANCE} x the wall range "
                f"r0 = {r0:.3g} m (the wall would fire it out at {about} {kick:.3g} m/s); move the fluid region at "
                f"least r0 away from the walls"
            )

    def _check_dt_preset(self) -> None:
        p = self.params
        if p["dt_preset"] == "paper" and p["dt_fixed"] == 0:
            warnings.warn(
                "dt_preset=paper (acoustic 1.5, force 0.3, METHOD.md eq. 9) is at the measured stability edge of this "
                "scheme: on dam-break-2d at dx = 5 mm the energy grows by 27 % of rho0 g H V by t = 0.6 s and the "
                "energy monitor stops the run (at dx = a/40 to 0.4 s it did not; docs/stability.md, 'Time-step "
                "edge'); the default preset is stable to 3 x its step. Raise monitor_energy_growth to run it anyway",
                UserWarning,
                stacklevel=3,
            )
        if p["dt_fixed"] > 0:
            acoustic = self.acoustic_dt("default")
            limit = min(3 * acoustic, self.viscous_dt())  # 3 x: the measured edge of the default preset
            if p["dt_fixed"] > limit:
                which = "viscous limit" if self.viscous_dt() < 3 * acoustic else "measured acoustic edge"
                warnings.warn(
                    f"dt_fixed = {p['dt_fixed']:.3g} s is {p['dt_fixed'] / limit:.3g} x the {which} {limit:.3g} s: the "
                    f"run will be unstable or wrong; leave dt_fixed = 0 (variable dt) or choose dt_fixed <= {limit:.3g} s",
                    UserWarning,
                    stacklevel=3,
                )

    def _check_sound_speed(self) -> None:
        if self.params["c_s"] > 0 and self.params["c_s"] < 10 * self.speed_scale:
            warnings.warn(
                f"c_s = {self.params['c_s']} m/s is less than 10 x the expected speed {self.speed_scale:.3g} m/s: "
                f"density will vary by more than 1 % and pressures will be noisy; use c_s >= "
                f"{10 * self.speed_scale:.3g} m/s or leave c_s = 0 (automatic)",
                UserWarning,
                stacklevel=3,
            )

    # ---- what the C++ solver gets ---------------------------------------------------------------------
    def _config_values(self, backend: str, precision: str) -> dict:
        """What this scene decides of the C++ SolverConfig, in SI units; everything else keeps C++'s default (a
        scene without a parameter, e.g. nu in a scene file's own parameter set, gets SolverConfig's)."""
        p = self.params
        acoustic, force = self.dt_coefficients()
        d = self.dim
        values = {
            "dim": d,
            "precision": precision,
            "backend": backend,
            "kernel": p["kernel"],
            "viscosity": self.viscosity,
            "wall": self.compiled_wall_model(),
            "diffusion": self.diffusion,
            "lo": [float(x) for x in self.lo],
            "hi": [float(x) for x in self.hi],
            "periodic": [bool(x) for x in self.periodic[:d]],
            "gravity": [float(x) for x in self.gravity],
            "dx": self.dx,
            "h": self.h,
            "rho0": p["rho0"],
            "c0": self.sound_speed,
            "fluid_mass": self.fluid_mass,
            "alpha": p["alpha"],
            "beta": p["beta"],
            "c_rough": self.c_rough,
            "density_filter": self.density_filter,
            "filter_level": float(self.still_water_level) if self.still_water_level is not None else 0.0,
            "lj_d0": p["lj_d0_over_gH"] * self.energy_scale,
            "lj_r0": p["lj_r0_over_dx"] * self.dx,
            "wall_spacing": self.wall_spacing,
            "lj_p1": int(p["lj_p1"]),
            "lj_p2": int(p["lj_p2"]),
            "dt_acoustic_coef": acoustic,
            "dt_force_coef": force,
            "dt_fixed": p["dt_fixed"],
            "deterministic": bool(p["deterministic"]),
            "cells_per_support": int(p["cells_per_support"]),
            "clip_rows": bool(p["clip_rows"]),
        }
        for key in (*EFFECT_PARAMETERS, *SHIFT_PARAMETERS, "wall_band", "wall_band_over_dx"):  # c_rough: the wall
            if key in p and key != "c_rough":  # model decides
                values[key] = p[key]
        if self.outlets:
            values["outlets"] = [outlet.config_row(self) for outlet in self.outlets]
        if math.isfinite(self.viscous_dt()):
            values["dt_max"] = self.viscous_dt()
        values["dt_force_length"] = self.dt_force_length()
        return values

    def solver_config(self, backend: str, precision: str) -> "_core.SolverConfig":
        """The C++ SolverConfig of this scene on a backend and precision."""
        config = _core.SolverConfig(**self._config_values(backend, precision))
        if self.params["dt_fixed"] == 0:
            config.dt_floor = self.params.get("monitor_dt_floor", 0.01) * self.estimated_dt()
        return config

    def wall_normals_or_estimate(self) -> np.ndarray:
        """The scene's wall normals, or normals estimated from the wall particles (geometry.estimate_wall_normals)."""
        if self.wall_normals is not None:
            return np.asarray(self.wall_normals, dtype=float)
        return estimate_wall_normals(self.walls, self.fluid, self.wall_spacing)


_FIELDS = frozenset(f.name for f in dataclasses.fields(Scene))


def initial_arrays(scene: Scene) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(pos, vel, rho, kind) of every particle, fluid first then walls, as Solver.add_particles takes them,
    with the walls' velocities (Scene.wall_vel: a moving wall is carried along at its velocity)."""
    n_f, n_w = len(scene.fluid), len(scene.walls)
    pos = np.concatenate([scene.fluid, scene.walls]).astype(float)
    rho0 = scene.params["rho0"]
    rho = np.concatenate([scene.fluid_rho if scene.fluid_rho is not None else np.full(n_f, rho0), np.full(n_w, rho0)])
    vel = np.zeros_like(pos)
    if scene.fluid_vel is not None:
        vel[:n_f] = scene.fluid_vel
    if scene.wall_vel is not None:
        vel[n_f:] = scene.wall_vel
    kind = np.concatenate([np.zeros(n_f, np.uint8), np.ones(n_w, np.uint8)])
    return pos, vel, rho, kind
