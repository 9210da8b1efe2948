# SPDX-License-Identifier: BSD-3-Clause
"""The solver interface over domains (issue 13), so that `sphcore run --domains N` and `--mpi` run the runner's
loop unchanged: gauges, snapshots, checkpoints, monitors, inlets and outlets, run.json (runner._Run).

DomainSolver wraps a `Domains` (domains.py) and answers what the runner asks a `_core` solver, for all domains
together and alike on every rank: fields are gathered in id order; the monitors' sums and extremes are combined;
a probe is read by the domain whose slab holds it (its halos hold every particle within a support of it), a
discharge section and a force patch are summed over the domains' own fluid; the fluid balance counts each
domain's outlet and lost particles. Only the first rank writes files (`is_root`); every rank runs the same loop,
so every collective call is made by all of them in the same order.
"""

from __future__ import annotations

import numpy as np

from ..model.errors import InputError
from ..model.scene import Scene
from .domains import FLUID, Domains, LocalTransport, MpiTransport

#: how the monitors of several domains combine: sums, and extremes carrying their particle's id (and position)
_SUMS = (
    "kinetic_J",
    "potential_J",
    "internal_J",
    "wall_J",
    "energy_J",
    "volume_m3",
    "nonfinite",
    "near_wall",
    "fluid_count",
)
_EXTREMES = {
    "density_min": (min, ("density_min_id",)),
    "density_max": (max, ("density_max_id",)),
    "wall_distance_min_m": (min, ("wall_distance_id", "wall_distance_position_m")),
    "speed_max_m_s": (max, ("speed_max_id", "speed_max_position_m")),
}


def combine_monitors(samples: list[dict]) -> dict:
    """One monitor sample of several domains' samples (each over its own fluid)."""
    live = [m for m in samples if m["fluid_count"] > 0] or samples[:1]
    out = {k: sum(m[k] for m in samples) for k in _SUMS}
    for key, (pick, carried) in _EXTREMES.items():
        best = pick(live, key=lambda m: m[key])
        out[key] = best[key]
        for c in carried:
            out[c] = best[c]
    return out


class DomainSolver:
    """A `_core` solver's interface over domains; see the module docstring."""

    def __init__(self, domains: Domains):
        self.d = domains
        self.dim = domains.dim
        first = domains.solvers[0]
        self.kernel_name = first.kernel_name
        self.is_root = domains.local[0] == 0
        self.n_domains = domains.n
        self._base = {"out": 0, "lost": 0, "force_passes": 0, "energy_removed_J": 0.0, "energy_fed_J": 0.0}
        self._cache: tuple | None = None
        self._gauges = np.zeros((0, domains.dim))  # the probe points (set_gauges)

    # ---- the clock ----------------------------------------------------------------------------------------
    @property
    def time(self) -> float:
        return self.d.time

    @property
    def steps(self) -> int:
        return self.d.steps

    @property
    def size(self) -> int:
        return self._totals()[0] + len(self.d._walls["id"])

    def advance(self, t_target: float, max_steps: int = 1 << 62) -> int:
        done = 0
        while self.d.time < t_target and done < max_steps and self.d.diverged is None:
            if not self.d.step():
                break
            done += 1
        return done

    def divergence(self) -> dict | None:
        return self.d.diverged

    def dt_stats(self) -> dict:
        """The run's time-step history: every domain's solver records the smallest dt of all (Domains.step)."""
        return self.d.solvers[0].dt_stats()

    def phase_times(self) -> dict:
        """This process's domains' phase times, summed (the halo exchanges are not in them)."""
        times = [s.phase_times() for s in self.d.solvers]
        return {k: sum(t[k] for t in times) for k in times[0]}

    def set_profiling(self, on: bool) -> None:
        for s in self.d.solvers:
            s.set_profiling(on)

    def any_rank(self, flag: bool) -> bool:
        """True on every rank when flag is true on any (collective): for decisions taken by a rank's clock."""
        return self.d.transport.min([0.0 if flag else 1.0]) == 0.0

    def fluid_counts(self) -> list[int]:
        """The fluid each domain holds now, over all domains (the load balance; run.json's domain_fluid_counts)."""
        return [int(c) for c in self.d.counts()]

    def migrated(self) -> int:
        """Fluid particles that moved between domains over the run, all processes together."""
        return int(sum(int(m[0]) for m in self.d.transport.gather([np.array([self.d.migrated], np.int64)])))

    # ---- counters (restart) -------------------------------------------------------------------------------
    def _totals(self) -> tuple[int, int, int, float, float]:
        """(fluid particles, out, lost, energy removed J, energy fed J) over all domains: one collective gather (the
        counts are exact in float64)."""
        mine = np.array(
            [
                sum(self.d.local_counts()),
                sum(s.particles_out for s in self.d.solvers),
                sum(s.particles_lost for s in self.d.solvers),
                sum(s.energy_removed for s in self.d.solvers),
                sum(s.energy_fed for s in self.d.solvers),
            ],
            dtype=float,
        )
        total = np.sum(self.d.transport.gather([mine]), axis=0)
        return int(total[0]), int(total[1]), int(total[2]), float(total[3]), float(total[4])

    @property
    def particles_out(self) -> int:
        return self._base["out"] + self._totals()[1]

    @property
    def particles_lost(self) -> int:
        return self._base["lost"] + self._totals()[2]

    @property
    def energy_removed(self) -> float:
        return self._base["energy_removed_J"] + self._totals()[3]

    @property
    def energy_fed(self) -> float:
        return self._base["energy_fed_J"] + self._totals()[4]

    def fluid_energy(self, pos, vel, rho) -> float:
        """The energy of fluid particles at these states (J): a pure function of the scene, alike on every domain."""
        return self.d.solvers[0].fluid_energy(pos, vel, rho)

    def fields(self) -> list[dict]:
        """The fields each domain's solver holds (they are alike)."""
        return self.d.solvers[0].fields()

    def memory(self) -> dict:
        """The domains' counted memory, summed over every domain (on every rank): current bytes, the sum of each
        domain's high-water mark (an upper bound of their simultaneous peak), allocations, capacity."""
        keys = ("current_bytes", "peak_bytes", "allocations", "capacity")
        mine = np.array([sum(int(s.memory()[k]) for s in self.d.solvers) for k in keys], dtype=np.int64)
        total = np.sum(self.d.transport.gather([mine]), axis=0)
        return {k: int(v) for k, v in zip(keys, total)}

    @property
    def force_passes(self) -> int:
        return self._base["force_passes"] + 3 * self.d.steps

    def counters(self) -> dict:
        _, out, lost, removed, fed = self._totals()
        dt = {k: v for k, v in self.d.solvers[0].counters().items() if k.startswith("dt_")}
        return {
            "time": self.d.time,
            "steps": self.d.steps,
            "force_passes": self.force_passes,
            "next_id": self.d.next_id,
            "lost": self._base["lost"] + lost,
            "out": self._base["out"] + out,
            "energy_removed_J": self._base["energy_removed_J"] + removed,
            "energy_fed_J": self._base["energy_fed_J"] + fed,
        } | dt

    def restore_counters(self, c: dict) -> None:
        self.d.time, self.d.steps = float(c["time"]), int(c["steps"])
        self.d.next_id = int(c["next_id"])
        self._base = {
            "out": int(c.get("out", 0)),
            "lost": int(c["lost"]),
            "force_passes": int(c["force_passes"]) - 3 * int(c["steps"]),
            "energy_removed_J": float(c.get("energy_removed_J", 0.0)),
            "energy_fed_J": float(c.get("energy_fed_J", 0.0)),
        }
        for s in self.d.solvers:  # the clock and the dt history; the counts of the run so far stay in _base
            s.restore_counters(dict(c, lost=0, out=0, force_passes=0, energy_removed_J=0.0, energy_fed_J=0.0))

    # ---- fields -------------------------------------------------------------------------------------------
    def field(self, name: str, dim: int) -> np.ndarray:
        """A field of all particles in id order, gathered on the first rank (one gather per step for all fields);
        empty on the others, which write nothing."""
        key = (self.d.steps, self.d.next_id)
        if self._cache is None or self._cache[0] != key:
            self._cache = (key, self.d.output_state(root_only=True))
        state = self._cache[1]
        if name not in state:
            raise InputError(f"field {name!r} is not available over domains (pos, vel, rho, pressure, id, kind)")
        return state[name]

    def add_particles(self, pos, vel, rho, kind) -> None:
        if np.any(np.asarray(kind) != FLUID):
            raise InputError("over domains only fluid particles can be added (an inlet's layers)")
        self.d.add_fluid(np.asarray(pos, float), np.asarray(vel, float), np.asarray(rho, float))
        self._cache = None

    def set_wall_normals(self, first_id: int, normals: np.ndarray) -> None:
        for s in self.d.solvers:
            s.set_wall_normals(first_id, normals)

    def set_inflow_buffers(self, rows: list[float]) -> None:
        for s in self.d.solvers:
            s.set_inflow_buffers(rows)

    # ---- monitors and gauges ------------------------------------------------------------------------------
    def monitor(self) -> dict:
        mine = [s.monitor() for s in self.d.solvers]
        return combine_monitors([m for part in self.d.transport.gather([mine]) for m in part])

    def set_gauges(self, probes: np.ndarray, sections: list, patches: list) -> None:
        self._gauges = np.asarray(probes, float).reshape(-1, self.dim)
        for s in self.d.solvers:
            s.set_gauges(probes, sections, patches)

    def sample_gauges(self) -> dict:
        """Probes from the domain whose box holds them; discharge and force summed over the domains."""
        self.d.refresh_halos()
        mine = [(d, s.sample_gauges()) for d, s in zip(self.d.local, self.d.solvers)]
        every = dict(x for part in self.d.transport.gather([mine]) for x in part)
        domains = sorted(every)
        per_domain = np.stack([every[d]["probes"].reshape(-1, self.dim + 2) for d in domains])
        owner = self.d.owners(self._gauges)
        return {
            "probes": per_domain[owner, np.arange(len(owner))].reshape(-1),
            "discharge": np.sum([every[d]["discharge"] for d in domains], axis=0),
            "force": np.sum([every[d]["force"] for d in domains], axis=0),
        }


def make_domain_solver(
    scene: Scene,
    backend: str,
    precision: str,
    domains: int | None = None,
    mpi: bool = False,
    particles: dict | None = None,
    boxes: tuple[int, ...] | None = None,
) -> DomainSolver:
    """`domains` domains in this process, or (mpi) one per MPI rank; slabs, or boxes of that shape
    (layout.py); from the scene's particles or a checkpoint's."""
    if mpi:
        try:
            transport = MpiTransport()
        except ImportError:
            raise InputError(
                "--mpi needs mpi4py (pip install mpi4py, with an MPI such as Open MPI installed) and "
                "a launch under mpirun"
            ) from None
    else:
        if domains is None and boxes is not None:
            domains = int(np.prod(boxes))
        if domains is None or int(domains) < 1:
            raise InputError(f"--domains must be at least 1 (got {domains})")
        transport = LocalTransport(int(domains))
    return DomainSolver(Domains(scene, transport, backend, precision, particles=particles, boxes=boxes))
