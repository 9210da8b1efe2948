# SPDX-License-Identifier: BSD-3-Clause
"""Run monitors (issue 8, docs/stability.md): what every run watches, the thresholds that stop it, and the
extremes run.json["monitors"] records.

Every step, in the C++ solver: non-finite values and densities outside rho0 (1 +- density_band) (the step's
dt reduction), and a time step below monitor_dt_floor x the acoustic estimate (the onset of a blow-up); these
stop the run as "diverged" with the particle and field (issue 6).
At every gauge sample, on the backend (Solver.monitor(): two reductions, one over wall neighbours):
- energy E = kinetic + gravitational + Tait internal energy + Lennard-Jones wall potential. Its growth above
  its running minimum, E - min E, over the scale rho0 g H V (H the deepest still water, V the fluid volume;
  rho0 v^2/2 V where an expected speed v says more):
  a physical scheme only dissipates, so growth beyond monitor_energy_growth of that scale is a fault. An open
  system (inlets, outlets) checks its budget B = E - E_in - W_buffers + E_out the same way: E_in the energy the
  inlets' new layers brought (Solver.fluid_energy), W_buffers the work of the inlets' buffer zones (the flow work
  of a submerged inlet, summed in the integrator), E_out the energy of the fluid the binning dropped (outlets and
  the domain's edge); its scale takes the larger of the initial and the present fluid volume. Not for scenes
  that feed energy in otherwise (moving walls, driven periodic flows): Scene.energy_budget = False;
- fluid volume sum m / rho against its initial value (monitor_volume_change);
- the most negative signed distance of a fluid particle to the wall surface along the nearest wall
  particle's normal: below -monitor_wall_depth_over_dx dx the particle is through the wall;
- the largest fluid speed against the sound speed: above monitor_mach c0 the weakly compressible model no
  longer holds (this also catches blow-ups of driven flows, which have no energy budget);
- the fluid particles lost through the domain's edge (not through an outlet): beyond monitor_lost_fraction of
  all that entered the run (initial and inflow) the domain box is too small or water leaves where no outlet is.
A broken monitor stops the run (exit code 3, status "stopped") with a diagnosis naming it, the particle, its
position, the step and the time; the last snapshot and checkpoint before it stay as they were."""

from __future__ import annotations

import math


class RunMonitors:
    def __init__(self, scene):
        p = scene.params
        self.scene = scene
        self.energy_on = bool(scene.energy_budget)
        self.energy_growth_max = float(p.get("monitor_energy_growth", 0.05))
        self.volume_change_max = float(p.get("monitor_volume_change", 0.03))
        self.wall_depth_max = float(p.get("monitor_wall_depth_over_dx", 0.25)) * scene.dx
        self.speed_limit = float(p.get("monitor_mach", 1.0)) * scene.sound_speed
        self.lost_max = float(p.get("monitor_lost_fraction", 0.01))
        self.state: dict = {}

    def energy_scale(self, volume: float) -> float:
        """rho0 g H V (or rho0 v^2/2 V for flows driven by a wall or an inflow: Scene.energy_scale)."""
        s = self.scene
        volume = max(volume, s.fluid_mass / s.params["rho0"])  # a scene that starts empty (an inlet fills it)
        return s.params["rho0"] * max(s.energy_scale, 1e-300) * volume

    def first(self, m: dict) -> None:
        """The sample at t = 0: the reference values."""
        self.state = {
            "energy_initial_J": m["energy_J"],
            "energy_min_J": m["energy_J"],
            "energy_max_J": m["energy_J"],
            "energy_growth_max_J": 0.0,
            "energy_scale_J": self.energy_scale(m["volume_m3"]),
            "volume_initial_m3": m["volume_m3"],
            "volume_change_min": 0.0,
            "volume_change_max": 0.0,
            # None until there is fluid (a scene an inlet fills starts empty)
            "density_min": m["density_min"] if m["fluid_count"] else None,
            "density_max": m["density_max"] if m["fluid_count"] else None,
            "wall_distance_min_over_dx": _over(m["wall_distance_min_m"], self.scene.dx),
            "nonfinite_max": m["nonfinite"],
            "speed_max_m_s": 0.0,
            "samples": 0,
            "energy_growth_max_over_scale": 0.0,
        }

    def update(self, m: dict, speed_max: float | None, step: int, time: float) -> dict | None:
        """Adds a sample (Solver.monitor()); returns a diagnosis when a monitor breaks, else None. speed_max:
        the speed the speed monitor checks (None: not checked); the fastest particle's id and position for its
        diagnosis, and the fluid count the volume monitor divides by, come with the sample."""
        s = self.state
        n_fluid = int(m["fluid_count"])
        s["samples"] += 1
        dx = self.scene.dx
        if speed_max is not None:
            s["speed_max_m_s"] = max(s["speed_max_m_s"], speed_max)
        s["nonfinite_max"] = max(s["nonfinite_max"], m["nonfinite"])
        if m["nonfinite"] > 0:
            return None  # the solver's own check stops the next step and names the particle and field
        if n_fluid:
            s["density_min"] = m["density_min"] if s["density_min"] is None else min(s["density_min"], m["density_min"])
            s["density_max"] = m["density_max"] if s["density_max"] is None else max(s["density_max"], m["density_max"])
        # per particle: fluid comes in through inlets and leaves through outlets (or the box); a scene that
        # starts empty compares with the nominal m / rho0
        n0 = len(self.scene.fluid)
        per_particle = s["volume_initial_m3"] / n0 if n0 else self.scene.fluid_mass / self.scene.params["rho0"]
        change = (m["volume_m3"] / n_fluid) / per_particle - 1.0 if n_fluid else 0.0
        s["volume_change_min"] = min(s["volume_change_min"], change)
        s["volume_change_max"] = max(s["volume_change_max"], change)
        depth = _over(m["wall_distance_min_m"], dx)
        if depth is not None:
            old = s["wall_distance_min_over_dx"]
            s["wall_distance_min_over_dx"] = depth if old is None else min(old, depth)
        e = m["energy_J"]
        if "energy_in_J" in m:  # an open system: the budget, what came in and what went out accounted for
            e -= m["energy_in_J"] + m["energy_fed_J"] - m["energy_removed_J"]
            s["energy_scale_J"] = max(s["energy_scale_J"], self.energy_scale(m["volume_m3"]))
            s.update({k: m[k] for k in ("energy_in_J", "energy_fed_J", "energy_removed_J")})
        growth = e - s["energy_min_J"]
        s["energy_growth_max_J"] = max(s["energy_growth_max_J"], growth)
        s["energy_min_J"] = min(s["energy_min_J"], e)
        s["energy_max_J"] = max(s["energy_max_J"], e)
        s["energy_growth_max_over_scale"] = s["energy_growth_max_J"] / s["energy_scale_J"]
        where = {"step": step, "time_s": time}
        if m["wall_distance_min_m"] < -self.wall_depth_max:
            return dict(
                where,
                monitor="wall penetration",
                field="signed wall distance",
                value=m["wall_distance_min_m"],
                threshold=-self.wall_depth_max,
                reading=(
                    f"signed wall distance {m['wall_distance_min_m']:.4g} m ({m['wall_distance_min_m'] / dx:.3g} dx) "
                    f"beyond its limit {-self.wall_depth_max:.4g} m ({-self.wall_depth_max / dx:.3g} dx, dx = {dx:g} m)"
                ),
                particle_id=int(m["wall_distance_id"]),
                position_m=m["wall_distance_position_m"],
            )
        if abs(change) > self.volume_change_max:
            return dict(
                where,
                monitor="fluid volume",
                field="volume change",
                value=change,
                threshold=self.volume_change_max,
                reading=(
                    f"fluid volume per particle changed by {100 * change:+.3g} % of its initial value, beyond "
                    f"+-{100 * self.volume_change_max:.3g} %"
                ),
                particle_id=None,
                position_m=None,
            )
        if self.energy_on and growth > self.energy_growth_max * s["energy_scale_J"]:
            return dict(
                where,
                monitor="energy growth",
                field="energy",
                value=growth / s["energy_scale_J"],
                threshold=self.energy_growth_max,
                reading=(
                    f"{'energy budget (E - in - buffer work + out)' if 'energy_in_J' in m else 'energy'} grew by "
                    f"{growth:.4g} J above its lowest value, {growth / s['energy_scale_J']:.4g} x the "
                    f"energy scale {s['energy_scale_J']:.4g} J (rho0 g H V, or rho0 v^2/2 V for a driven flow), beyond "
                    f"{self.energy_growth_max:.4g} x that scale"
                ),
                particle_id=None,
                position_m=None,
            )
        lost, entered = int(m.get("particles_lost", 0)), n0 + int(m.get("particles_in", 0))
        if lost > self.lost_max * max(entered, 1):
            return dict(
                where,
                monitor="lost particles",
                field="fluid particles lost through the domain's edge / fluid particles that entered",
                value=lost / max(entered, 1),
                threshold=self.lost_max,
                reading=(
                    f"{lost} fluid particles ({100 * lost / max(entered, 1):.3g} % of the {entered} that entered the "
                    f"run) left through the domain's edge, not through an outlet, beyond {100 * self.lost_max:.3g} %: "
                    f"enlarge the domain box or put an outlet where the water leaves"
                ),
                particle_id=None,
                position_m=None,
            )
        if speed_max is not None and speed_max > self.speed_limit:
            return dict(
                where,
                monitor="speed",
                field="speed / sound speed",
                value=speed_max / self.scene.sound_speed,
                threshold=self.speed_limit / self.scene.sound_speed,
                reading=(
                    f"speed {speed_max:.4g} m/s, {speed_max / self.scene.sound_speed:.3g} x the sound speed "
                    f"{self.scene.sound_speed:.4g} m/s, beyond {self.speed_limit:.4g} m/s "
                    f"({self.speed_limit / self.scene.sound_speed:.3g} x)"
                ),
                particle_id=int(m["speed_max_id"]),
                position_m=m["speed_max_position_m"][: self.scene.dim],
            )
        return None

    def summary(self) -> dict:
        out = dict(self.state)
        out["energy_budget_checked"] = self.energy_on
        out["thresholds"] = {
            "energy_growth_over_scale": self.energy_growth_max,
            "volume_change": self.volume_change_max,
            "wall_depth_over_dx": self.wall_depth_max / self.scene.dx,
            "mach": self.speed_limit / self.scene.sound_speed,
        }
        return out


def _over(distance: float, dx: float) -> float | None:
    """distance / dx, or None where no fluid particle has a wall particle within the kernel support."""
    return distance / dx if math.isfinite(distance) else None
