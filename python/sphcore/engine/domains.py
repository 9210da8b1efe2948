# SPDX-License-Identifier: BSD-3-Clause
"""Domain decomposition (issue 13, docs/decomposition.md), over MPI or in one process.

The scene is cut into slabs along its longest axis, or into boxes level by level (layout.py), one solver per
domain: each holds, on its device, the fluid its box holds, halo copies (kind 2) of the other domains' fluid
within a halo width of its box (round the period on a periodic axis), and the walls within reach of its box. Every
step each domain selects on its device the fluid another box now holds (Solver.take_migrants: particles migrate
with their ids, and their alpha with the vorticity viscosity) and the fluid within a halo width of every other
box (Solver.halo_rows); only those rows cross the host, to the domains that take them (Solver.add_mobile). Every
`rebalance_every` steps the boxes move to the fluid's quantiles (load balance by particle count; of a sample
chosen by id above BALANCE_SAMPLE particles). Then the step runs in pieces: before each of the second and third
derivative passes the halos take their owners' current state (only the halo rows, packed on the device:
Solver.halo_plan, pack_mobile, unpack_mobile), the time step is the smallest of all domains', and a density
filter's moments are summed over all domains. With the grid's deterministic order (each cell by id) the result is
bitwise the undivided run's (tests/python/test_domains.py, test_boxes.py, test_domain_runs.py, tests/mpi/).
The runner drives domains as it drives one solver (`sphcore run --domains/--boxes/--mpi`, run_scene(domains=...)):
domain_solver.py gives them the solver's interface, and this module supplies only what a decomposition adds to
the step, the halo refresh and the smallest time step of all domains (the RK3 order is C++'s, step_solvers).

The algorithm is written once over the domains this process holds and a transport between all domains:
`DomainSet(scene, n)` holds all n in one process (the transport is a copy); `MpiDomains(scene)` holds one per MPI
rank (mpi4py: all-to-all of the migrants and halos, one Alltoallv of doubles per halo refresh, all-reduce of the
time step, gathers). Moving walls are held by every domain. Not yet: device-to-device transfers (CUDA-aware MPI or
NCCL: the rows are staged through the host).
"""

from __future__ import annotations

import math

import numpy as np

from .. import _core
from ..model.errors import InputError
from ..model.scene import Scene, initial_arrays
from .backends import check_backend
from .layout import BoxLayout, default_axes

FLUID, WALL, HALO = 0, 1, 2
#: the boxes are placed at the quantiles of all fluid positions up to this many, of a sample this large above
BALANCE_SAMPLE = 200_000
FIELDS = ("pos", "vel", "rho", "id")


class LocalTransport:
    """All domains in this process: a send to another domain is a copy."""

    def __init__(self, n: int):
        self.size, self.local = n, list(range(n))

    def exchange(self, sends: list[list]) -> list[list]:
        """sends[i][d]: what local domain i sends to domain d; returns recv[i][s] from domain s."""
        return [[sends[s][d] for s in range(self.size)] for d in range(self.size)]

    def exchange_rows(
        self, packed: list[np.ndarray], send_counts: list[list[int]], recv_counts: list[list[int]]
    ) -> list[np.ndarray]:
        """packed[i]: local domain i's rows for every domain in turn (send_counts[i][d] rows for domain d); returns
        for each local domain the rows every domain sent it, in the order of the senders (recv_counts[i][s])."""
        segments = [_segments(c) for c in send_counts]
        out = []
        for d in range(self.size):
            parts = [packed[s][segments[s][d]] for s in range(self.size)]
            if [len(p) for p in parts] != list(recv_counts[d]):
                raise RuntimeError(
                    f"domains: domain {d} expects {list(recv_counts[d])} halo rows from the domains, "
                    f"which send {[len(p) for p in parts]}"
                )
            out.append(np.concatenate(parts))
        return out

    def min(self, values: list[float]) -> float:
        return min(values)

    def gather(self, arrays: list[np.ndarray]) -> list[np.ndarray]:
        return list(arrays)

    def gather_to_root(self, arrays: list) -> list | None:
        """Every domain's item on the first domain's process (here: this one), None elsewhere."""
        return list(arrays)

    def devices(self, gpus: int) -> list[int]:
        """The GPU of each local domain: round robin over the visible ones."""
        return [d % max(1, gpus) for d in self.local]


class MpiTransport:
    """One domain per MPI rank (mpi4py)."""

    def __init__(self, comm=None):
        from mpi4py import MPI

        self.comm = comm if comm is not None else MPI.COMM_WORLD
        self.size, self.local = self.comm.Get_size(), [self.comm.Get_rank()]
        self._min, self._double = MPI.MIN, MPI.DOUBLE

    def exchange(self, sends: list[list]) -> list[list]:
        return [self.comm.alltoall(sends[0])]

    def exchange_rows(
        self, packed: list[np.ndarray], send_counts: list[list[int]], recv_counts: list[list[int]]
    ) -> list[np.ndarray]:
        """One MPI_Alltoallv of the packed rows (doubles, no pickling): the counts are known on both sides."""
        send = np.ascontiguousarray(packed[0], dtype=np.float64)
        width = send.shape[1]
        recv = np.empty((int(sum(recv_counts[0])), width))
        sends = np.asarray(send_counts[0], np.int64) * width
        recvs = np.asarray(recv_counts[0], np.int64) * width
        self.comm.Alltoallv([send, (sends, None), self._double], [recv, (recvs, None), self._double])
        return [recv]

    def min(self, values: list[float]) -> float:
        return self.comm.allreduce(min(values), op=self._min)

    def gather(self, arrays: list[np.ndarray]) -> list[np.ndarray]:
        return self.comm.allgather(arrays[0])

    def gather_to_root(self, arrays: list) -> list | None:
        return self.comm.gather(arrays[0], root=0)

    def devices(self, gpus: int) -> list[int]:
        """One GPU per rank: the rank's index among the ranks of its node, round robin over the node's GPUs."""
        from mpi4py import MPI

        node = self.comm.Split_type(MPI.COMM_TYPE_SHARED)
        local_rank = node.Get_rank()
        node.Free()
        return [local_rank % max(1, gpus)]


def _take(fields: dict, mask: np.ndarray) -> dict:
    return {k: v[mask] for k, v in fields.items()}


def _segments(counts) -> list[slice]:
    """The slices of an array that holds counts[0] items, then counts[1], and so on."""
    ends = np.cumsum(counts, dtype=np.int64)
    return [slice(int(e - c), int(e)) for c, e in zip(counts, ends)]


def _concat(parts: list[dict]) -> dict:
    return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}


class _DomainHooks(_core.StepHooks):
    """What the domains do between the pieces of a step (_core.step_solvers calls it): plan the halo refreshes
    once the stores are in cell order, refresh the halos before the second and third passes (the first refresh of
    a step checks that every row lands on the halo of the same particle), and take the smallest dt and the summed
    density-filter moments of all domains over the transport."""

    def __init__(self, domains: "Domains"):
        super().__init__()
        self.d = domains

    def after_binning(self, begun: bool) -> bool:
        d = self.d
        d._halo_plan = None  # the binning reordered the stores: find the rows now, before a stage moves them
        if begun:
            d._plan()
        return all(d.transport.gather([begun]))

    def before_pass(self, stage: int) -> None:
        self.d._refresh_halos(check=stage == 1)

    def combine_dt(self, local):
        every = self.d.transport.gather([(local.dt, local.criterion)])
        dt, criterion = min(every, key=lambda x: x[0])  # the first smallest, in the domains' order
        return _core.DtChoice(dt, criterion)

    def combine_filter(self, local):
        total = np.sum(self.d.transport.gather([np.array([local.count, local.sum, local.sum2])]), axis=0)
        return _core.FilterMoments(*(float(v) for v in total))


class Domains:
    """The decomposition over a transport; see the module docstring."""

    def __init__(
        self,
        scene: Scene,
        transport,
        backend: str = "omp",
        precision: str = "double",
        axis: int | None = None,
        rebalance_every: int = 10,
        particles: dict | None = None,
        boxes: tuple[int, ...] | None = None,
    ):
        check_backend(backend, precision)
        self.scene, self.dim, self.transport = scene, scene.dim, transport
        self.local = list(transport.local)
        configs = [scene.solver_config(backend, precision) for _ in self.local]
        if backend == "cuda":  # one GPU per domain (per rank under MPI)
            for config, device in zip(configs, transport.devices(len(_core.build_info()["gpus"]))):
                config["device"] = int(device)
        self.solvers = [_core.make_solver(config) for config in configs]
        # the columns of a packed row (pos, vel, rho, then the exchanged fields the effects added, such as the
        # vorticity viscosity's alpha, which travels with its particle and its halo copies), and those fields'
        # values for a particle that has none yet
        self.packed = [tuple(c) for c in self.solvers[0].packed_fields]
        listed = {f["name"]: f for f in self.solvers[0].fields()}
        self.effect_fields = tuple(name for name, _ in self.packed if listed[name]["effect"])
        self._initial = {name: float(listed[name]["initial"]) for name in self.effect_fields}
        self.fields = FIELDS + self.effect_fields
        self.n = transport.size
        shape = (self.n,) if boxes is None else tuple(int(b) for b in boxes)
        if int(np.prod(shape)) != self.n:
            raise InputError(
                f"domains: boxes {'x'.join(map(str, shape))} make {int(np.prod(shape))} domains, not "
                f"{self.n}: give as many domains (MPI ranks) as boxes"
            )
        extent = np.asarray(scene.hi, float) - np.asarray(scene.lo, float)
        axes = default_axes(extent, len(shape)) if axis is None else [int(axis)]
        self.axis = axes[0]
        periods = {a: (float(scene.lo[a]), float(scene.hi[a])) for a in range(self.dim) if scene.periodic[a]}
        # one kernel support plus what a particle can move in a step (far below dx/2): a particle that enters
        # another domain's support during the step is already its halo
        self.layout = BoxLayout(shape, axes, self.dim, 2.0 * scene.h + 0.5 * scene.dx, periods)
        self.rebalance_every = max(1, int(rebalance_every))
        self.steps, self.time = 0, 0.0
        self.diverged: dict | None = None  # what stopped the run, as Solver.divergence() says it
        self.last_dt: tuple[float, str] = (0.0, "acoustic")  # the last step's dt and the criterion that set it
        if particles is not None:  # a runner checkpoint's fields (DomainSolver), any order
            order = np.argsort(particles["id"], kind="stable")
            kind = np.asarray(particles["kind"])[order]
            everything = {k: np.asarray(particles[k])[order] for k in FIELDS}
            for name in self.effect_fields:
                if name in particles:
                    everything[name] = np.asarray(particles[name], float)[order]
        else:
            pos, vel, rho, kind = initial_arrays(scene)
            everything = {"pos": pos, "vel": vel, "rho": rho, "id": np.arange(len(pos), dtype=np.uint64)}
        for name in self.effect_fields:
            if name not in everything:
                everything[name] = np.full(len(everything["id"]), self._initial[name])
        #: the id the next inserted particle gets: as the undivided solver counts (walls and fluid, then inflow)
        self.next_id = int(everything["id"].max()) + 1 if len(everything["id"]) else 0
        self.backend, self.precision = backend, precision
        if precision == "float":  # hold what a float solver holds, so that the walls (kept here) read as its do
            for k in (k for k in self.fields if k != "id"):
                everything[k] = everything[k].astype(np.float32).astype(np.float64)
        wall = kind == WALL
        # Moving walls (couette-2d's lid, a gate): every domain holds all walls, since the ones within reach of a
        # box change as they move; each domain's solver moves them exactly as the undivided one does.
        self._moving_walls = bool(np.any(everything["vel"][wall] != 0))
        self._walls = _take(everything, wall)
        fluid = _take(everything, ~wall)
        self._loaded_walls: list[dict | None] = [None] * len(transport.local)  # what each solver holds resident
        self._rebalance(fluid["pos"])
        owner = self.owners(fluid["pos"])
        for i, d in enumerate(self.local):  # each domain its walls and the fluid its box holds
            self._load_walls(i, d)
            self.solvers[i].add_mobile(*self._pack(_take(fluid, owner == d)), FLUID)
        self._hooks = _DomainHooks(self)
        self.migrated = 0  # fluid particles this process's domains received from others, over the run
        self._exchange_halos()  # so that the state before the first step can be read (output_state)

    # ---- the boxes ------------------------------------------------------------------------------------------
    @property
    def halo_width(self) -> float:
        return self.layout.halo_width

    @halo_width.setter
    def halo_width(self, width: float) -> None:  # a test narrows it to show that too narrow a halo differs
        self.layout.halo_width = float(width)

    def _rebalance(self, fluid_pos: np.ndarray) -> None:
        """New boxes at the quantiles of all domains' fluid (layout.py), and the walls each domain needs."""
        self.layout.balance(fluid_pos)
        if self._moving_walls:  # all walls everywhere, loaded once; the first domain writes them out
            self._near_walls = {d: self._walls for d in self.transport.local}
            self._own_walls = {d: self._walls["id"] if d == 0 else self._walls["id"][:0] for d in self.transport.local}
            return
        w = self._walls["pos"]
        # the walls a domain's fluid and halos can reach: its halos' wall-band marks (delta-SPH reads them) look
        # a band width beyond the halo
        reach = float(self.scene.params.get("wall_band_over_dx", 2.0)) * self.scene.dx + self.scene.dx
        self._near_walls = {d: _take(self._walls, self.layout.near(w, d, reach)) for d in self.transport.local}
        # each wall particle is written out once, by the domain whose box holds it
        owner = self.layout.owners(w)
        self._own_walls = {d: self._walls["id"][owner == d] for d in self.transport.local}
        for i, d in enumerate(self.transport.local):  # keep resident walls where the new box reaches the same ones
            loaded = self._loaded_walls[i]
            if loaded is not None and np.array_equal(loaded["id"], self._near_walls[d]["id"]):
                self._near_walls[d] = loaded

    def owners(self, pos: np.ndarray) -> np.ndarray:
        """The domain whose box holds each position (n x dim)."""
        return self.layout.owners(pos)

    def _load_walls(self, i: int, d: int) -> None:
        """Local domain i (domain d) holds the walls within reach of its box, and nothing else."""
        walls, solver = self._near_walls[d], self.solvers[i]
        solver.clear_particles()
        solver.add_particles_with_ids(
            walls["pos"], walls["vel"], walls["rho"], np.full(len(walls["id"]), WALL, np.uint8), walls["id"]
        )
        self._loaded_walls[i] = walls

    # ---- particles as packed rows (Solver.pack_mobile's layout) ---------------------------------------------
    def _pack(self, f: dict) -> tuple[np.ndarray, np.ndarray]:
        """(rows, ids) of particles given as fields, the columns of Solver.packed_fields."""
        columns = [np.asarray(f[name], float).reshape(len(f["id"]), width) for name, width in self.packed]
        return np.hstack(columns).astype(np.float64), np.asarray(f["id"], np.uint64)

    def _unpack(self, rows: np.ndarray) -> dict:
        """Fields of packed rows (the inverse of _pack, without the ids)."""
        out, at = {}, 0
        for name, width in self.packed:
            out[name] = rows[:, at : at + width] if width > 1 else rows[:, at]
            at += width
        return out

    def _own(self, i: int) -> dict:
        """The fluid local domain i owns, as fields, read from its solver in one packed transfer."""
        solver, w = self.solvers[i], self.dim
        fluid = solver.mobile_field("kind", w) == FLUID
        f = self._unpack(solver.pack_mobile()[fluid])
        f["id"] = solver.mobile_field("id", w)[fluid]
        return f

    def _by_domain(self, counts, rows, ids) -> list:
        """take_migrants' / halo_rows' answer split into (rows, ids) per domain, None where there are none."""
        return [(rows[part], ids[part]) if part.stop > part.start else None for part in _segments(counts)]

    # ---- one step -------------------------------------------------------------------------------------------
    def _rebalance_now(self) -> None:
        """Moves the boxes to the quantiles of all domains' fluid (of a sample of it, chosen by id on the devices,
        above BALANCE_SAMPLE particles); a domain whose box now reaches other walls reloads them (and its fluid)."""
        stride = max(1, math.ceil(sum(self.counts()) / BALANCE_SAMPLE))
        xs = self.transport.gather([np.concatenate([s.sample_fluid(stride)[0][:, : self.dim] for s in self.solvers])])
        self._rebalance(np.concatenate(xs))
        for i, d in enumerate(self.local):
            if self._loaded_walls[i] is not self._near_walls[d]:
                own = self._own(i)
                self._load_walls(i, d)
                self.solvers[i].add_mobile(*self._pack(own), FLUID)

    def _migrate(self) -> None:
        """Every domain drops its halos and hands the fluid that another box now holds to that box's domain,
        selected on its device (Solver.take_migrants); the domains append what they receive."""
        lo, hi = self.layout.lo, self.layout.hi
        sends = [self._by_domain(*s.take_migrants(lo, hi, d)) for d, s in zip(self.local, self.solvers)]
        for solver, parts in zip(self.solvers, self.transport.exchange(sends)):
            parts = [p for p in parts if p is not None]
            if parts:
                ids = np.concatenate([p[1] for p in parts])
                solver.add_mobile(np.concatenate([p[0] for p in parts]), ids, FLUID)
                self.migrated += len(ids)

    def _exchange_halos(self) -> None:
        """Every domain sends the fluid within a halo width of each other box (selected on its device,
        Solver.halo_rows) and appends what it receives as halos; the ids received from each domain are kept for
        the halo refreshes (_plan)."""
        lo, hi, width = self.layout.lo, self.layout.hi, self.layout.halo_width
        sends = [self._by_domain(*s.halo_rows(lo, hi, width, d)) for d, s in zip(self.local, self.solvers)]
        received = self.transport.exchange(sends)
        for solver, parts in zip(self.solvers, received):
            parts = [p for p in parts if p is not None]
            if parts:
                solver.add_mobile(np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts]), HALO)
        self._halo_ids = [[None if p is None else p[1] for p in row] for row in received]
        self._halo_plan = None  # the store changed: rows are found again at the next refresh

    def _plan(self) -> list[dict]:
        """For each local domain, per other domain, where (positions in the mobile order) and which (ids, in id
        order) are the fluid particles it sends there as halos and the halos it holds of that domain's fluid.
        Found on the device once per order of the store, at the positions the halos were chosen at (right after
        each binning or reload; Solver.halo_plan: only these rows cross to the host) and used by every halo refresh
        until the next, which then moves only the halo rows, packed on the device (Solver.pack_mobile /
        unpack_mobile), one transfer each way."""
        if self._halo_plan is not None:
            return self._halo_plan
        lo, hi, width = self.layout.lo, self.layout.hi, self.layout.halo_width
        plans = []
        for i, (d, solver) in enumerate(zip(self.local, self.solvers)):
            counts, at, ids, halo_at, halo_ids = solver.halo_plan(lo, hi, width, d)
            send_rows, send_ids = [], []
            for part in _segments(counts):
                order = np.argsort(ids[part])  # both sides list a domain's halos in id order
                send_rows.append(at[part][order])
                send_ids.append(ids[part][order])
            order = np.argsort(halo_ids)
            recv_rows, recv_ids = [], []
            for wanted in self._halo_ids[i]:
                # the binning dropped what crossed an outlet or left the box: here and, the same particles at the
                # same positions, on their owner's side
                wanted = np.sort(wanted) if wanted is not None else np.zeros(0, np.uint64)
                where = np.minimum(np.searchsorted(halo_ids, wanted, sorter=order), max(len(halo_ids) - 1, 0))
                here = halo_ids[order[where]] == wanted if len(halo_ids) else np.zeros(0, bool)
                recv_rows.append(halo_at[order[where[here]]])
                recv_ids.append(wanted[here])
            plans.append(
                {
                    "send_rows": np.concatenate(send_rows),
                    "send_ids": send_ids,
                    "send_counts": [len(r) for r in send_rows],
                    "recv_rows": np.concatenate(recv_rows),
                    "recv_ids": recv_ids,
                    "recv_counts": [len(r) for r in recv_rows],
                }
            )
        self._halo_plan = plans
        return plans

    def _refresh_halos(self, check: bool = False) -> None:
        """Every halo copy takes its owner's current position, velocity and density (and alpha): each domain packs
        the rows it sends on its device, one exchange of doubles, each unpacks what it received. `check` first
        sends the ids and verifies that every row will land on the halo of the same particle."""
        plans = self._plan()
        if check:
            received = self.transport.exchange([p["send_ids"] for p in plans])
            for i, (plan, got) in enumerate(zip(plans, received)):
                if not all(np.array_equal(g, r) for g, r in zip(got, plan["recv_ids"])):
                    raise RuntimeError(
                        f"domains: the halos domain {self.local[i]} holds are not the particles the "
                        f"other domains send it (holds {plan['recv_counts']}, sent "
                        f"{[len(g) for g in got]})"
                    )
        packed = [solver.pack_mobile(plan["send_rows"]) for solver, plan in zip(self.solvers, plans)]
        received = self.transport.exchange_rows(
            packed, [p["send_counts"] for p in plans], [p["recv_counts"] for p in plans]
        )
        for solver, plan, rows in zip(self.solvers, plans, received):
            if len(rows):
                solver.unpack_mobile(plan["recv_rows"], rows)

    def _first_divergence(self) -> dict | None:
        """The first domain's divergence report of all domains (every rank gets the same), or None."""
        mine = next((d for d in (s.divergence() for s in self.solvers) if d is not None), None)
        return next((d for d in self.transport.gather([mine]) if d is not None), None)

    def step(self) -> bool:
        """One step of every domain; False (and self.diverged set) when a domain diverged, the state then as it
        was before the step's last pieces. The order of the step's pieces is C++'s (_core.step_solvers, the one
        every solver steps with); this driver supplies what happens between them (_DomainHooks): the halo plan
        and refreshes, the smallest dt and the summed filter moments of all domains."""
        if self.steps % self.rebalance_every == 0 and self.n > 1:
            self._rebalance_now()
        self._migrate()
        self._exchange_halos()
        finished, dt, criterion = _core.step_solvers(self.solvers, self._hooks)
        if not finished:
            self.diverged = self._first_divergence() or {
                "field": "time step",
                "particle_id": None,
                "position_m": [0.0, 0.0, 0.0],
                "value": dt,
                "step": self.steps,
                "time_s": self.time,
            }
            return False
        self.last_dt = (dt, criterion)
        self.time += dt
        self.steps += 1
        return True

    def add_fluid(self, pos: np.ndarray, vel: np.ndarray, rho: np.ndarray) -> None:
        """New fluid (an inlet's layer), given alike on every rank: ids counted on as the undivided solver
        does, each particle to the domain whose slab holds it, then every domain reloaded."""
        n = len(pos)
        ids = np.arange(self.next_id, self.next_id + n, dtype=np.uint64)
        self.next_id += n
        new = {"pos": np.asarray(pos, float), "vel": np.asarray(vel, float), "rho": np.asarray(rho, float), "id": ids}
        for name in self.effect_fields:
            new[name] = np.full(n, self._initial[name])
        owner = self.owners(new["pos"])
        for i, d in enumerate(self.local):
            self.solvers[i].add_mobile(*self._pack(_take(new, owner == d)), FLUID)
        self._migrate()  # the halos are rebuilt with the new particles (and what moved since the last step began)
        self._exchange_halos()

    def refresh_halos(self) -> None:
        """After a step the halo copies hold the state before its last stage: the owners' current one, for
        reading gauges."""
        self._refresh_halos()

    def advance(self, t_target: float, max_steps: int) -> int:
        done = 0
        while self.time < t_target and done < max_steps and self.diverged is None:
            if not self.step():
                break
            done += 1
        return done

    def local_counts(self) -> list[int]:
        """Fluid particles owned by each of this process's domains."""
        return [int(np.count_nonzero(s.mobile_field("kind", self.dim) == FLUID)) for s in self.solvers]

    def counts(self) -> list[int]:
        """Fluid particles owned by each domain (all domains, gathered)."""
        mine = np.array(self.local_counts())
        return [int(c) for part in self.transport.gather([mine]) for c in np.atleast_1d(part)]

    def state(self) -> dict:
        """All particles in id order, gathered: the fluid (the owners' copies) and the walls."""
        fluid = _concat([self._own(i) for i in range(len(self.local))])
        gathered = self.transport.gather([fluid])
        fluid = _concat(gathered)
        if len(np.unique(fluid["id"])) != len(fluid["id"]):
            raise RuntimeError("domains: a fluid particle is owned by two domains")
        walls = self._walls
        if self._moving_walls:  # where they are now, as the first domain's solver holds them
            mine = None
            if self.local[0] == 0:
                f = {k: self.solvers[0].field(k, self.dim) for k in self.fields + ("kind",)}
                mine = {k: f[k][f["kind"] == WALL] for k in self.fields}
            walls = next(w for w in self.transport.gather([mine]) if w is not None)
        parts = _concat([fluid, walls])
        kind = np.concatenate([np.zeros(len(fluid["id"]), np.uint8), np.ones(len(walls["id"]), np.uint8)])
        order = np.argsort(parts["id"], kind="stable")
        out = {k: v[order] for k, v in parts.items()}
        out["kind"] = kind[order]
        return out

    # ---- output -------------------------------------------------------------------------------------------
    def output_state(self, root_only: bool = False) -> dict:
        """What a snapshot holds (pos, vel, rho, pressure, id, kind, and the effects' fields), all
        particles in id order, gathered on every rank, or (root_only) on the first only: the others get empty
        arrays, so no rank but the one that writes holds the whole state."""
        parts = []
        names = ("pos", "vel", "rho", "pressure", "id", "kind") + self.effect_fields
        for d, solver in zip(self.local, self.solvers):
            f = {k: solver.field(k, self.dim) for k in names}
            keep = f["kind"] == FLUID
            # each wall particle once, from the domain whose box holds it
            keep |= (f["kind"] == WALL) & np.isin(f["id"], self._own_walls[d])
            parts.append({k: v[keep] for k, v in f.items()})
        mine = {k: np.concatenate([p[k] for p in parts]) for k in names}
        every = self.transport.gather_to_root([mine]) if root_only else self.transport.gather([mine])
        if every is None:
            return {k: v[:0] for k, v in mine.items()}
        out = {k: np.concatenate([e[k] for e in every]) for k in names}
        order = np.argsort(out["id"], kind="stable")
        return {k: v[order] for k, v in out.items()}


def DomainSet(
    scene: Scene,
    n: int,
    backend: str = "omp",
    precision: str = "double",
    axis: int | None = None,
    rebalance_every: int = 10,
    boxes: tuple[int, ...] | None = None,
) -> Domains:
    """All n domains in this process (slabs, or boxes of that shape: prod(boxes) == n)."""
    if n < 1:
        raise InputError(f"domains: the number of domains must be at least 1 (got {n})")
    return Domains(scene, LocalTransport(int(n)), backend, precision, axis, rebalance_every, boxes=boxes)


def MpiDomains(
    scene: Scene,
    comm=None,
    backend: str = "omp",
    precision: str = "double",
    axis: int | None = None,
    rebalance_every: int = 10,
    boxes: tuple[int, ...] | None = None,
) -> Domains:
    """One domain per MPI rank of comm (default MPI.COMM_WORLD); run under mpirun."""
    return Domains(scene, MpiTransport(comm), backend, precision, axis, rebalance_every, boxes=boxes)
