# SPDX-License-Identifier: BSD-3-Clause
"""Running a scene: the solver loop with gauges, snapshots, progress, and the run folder of CONTRACT.md
(run.json, gauges.csv, particles.h5/.xdmf, plots)."""

from __future__ import annotations

import contextlib
import math
import os
import subprocess
import sys
import time as _time
from pathlib import Path

import numpy as np

from .. import _core
from ..cases.loader import load_scene
from ..engine.domain_solver import DomainSolver
from ..engine.gauge_set import GaugeSet
from ..engine.inflow import Inflow
from ..engine.monitors import RunMonitors
from ..engine.solver import effect_fields, make_solver, state_of
from ..model.errors import DivergedError, InputError, OutputError
from ..model.gauges import host_gauge_fields
from ..model.scene import Scene
from ..support.atomic import write_json
from .checkpoint import NAME as CHECKPOINT
from .checkpoint import CheckpointError, read_checkpoint, scene_file_hash, write_checkpoint
from .gauge_files import write_gauges_csv, write_gauges_h5
from .snapshots import SnapshotWriter

#: a run's first checkpoint comes after this much wall time at most, whatever its intervals (issue 25)
FIRST_CHECKPOINT_WALL_S = 60.0


def _finite_or_none(value):
    """value with every NaN or infinite float (nested in dicts, lists and tuples) replaced by None."""
    if isinstance(value, dict):
        return {k: _finite_or_none(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return _finite_or_none(value.tolist())
    if isinstance(value, (list, tuple)):
        return [_finite_or_none(v) for v in value]
    if isinstance(value, (float, np.floating)) and not math.isfinite(float(value)):
        return None
    return value


def git_commit() -> str | None:
    """The source tree's commit: SPHCORE_GIT_COMMIT when set (a tree copied without its history, as to the GPU
    machine: scripts/device_run.sh sets it from .devbuild/commit), else `git rev-parse HEAD`, else None."""
    given = os.environ.get("SPHCORE_GIT_COMMIT", "").strip()
    if given:
        return given
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None if out.returncode == 0 else None


class Progress:
    """A progress line on a terminal (simulated time, ETA, particle-steps/s); a log line every few seconds
    otherwise."""

    def __init__(self, t_end: float, enabled: bool = True, stream=None, t_start: float = 0.0, steps_start: int = 0):
        self.t_end = t_end
        self.t_start = t_start  # a resumed run starts part-way: ETA and rate count from here
        self.steps_start = steps_start
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.tty = enabled and hasattr(self.stream, "isatty") and self.stream.isatty()
        self.start = _time.perf_counter()
        self.last = 0.0

    def update(self, t: float, steps: int, n: int, force: bool = False) -> None:
        if not self.enabled:
            return
        now = _time.perf_counter()
        interval = 0.25 if self.tty else 5.0
        if not force and now - self.last < interval:
            return
        self.last = now
        elapsed = now - self.start
        frac = min(1.0, t / self.t_end) if self.t_end > 0 else 1.0
        done = (t - self.t_start) / (self.t_end - self.t_start) if self.t_end > self.t_start else 1.0
        eta = elapsed * (1 - done) / done if done > 0 else float("inf")
        rate = (steps - self.steps_start) * n / elapsed if elapsed > 0 else 0.0
        bar = "#" * int(30 * frac)
        line = (
            f"[{bar:<30}] t = {t:.4f}/{self.t_end:g} s  {frac * 100:5.1f} %  ETA {eta:6.1f} s  "
            f"{rate:.3g} particle-steps/s"
        )
        if self.tty:
            self.stream.write("\r" + line)
            if force:
                self.stream.write("\n")
        else:
            self.stream.write(line + "\n")
        self.stream.flush()


def fluid_volume(scene: Scene, state: dict) -> float:
    """The fluid's volume, sum of m / rho, correctly rounded (math.fsum): the same whatever order the state holds
    the particles in (one process, or the ranks' gathered state)."""
    return math.fsum((scene.fluid_mass / np.asarray(state["fluid_rho"], dtype=float)).tolist())


def run_scene(
    scene: Scene,
    out_dir: str | os.PathLike,
    backend: str = "omp",
    precision: str = "double",
    progress: bool = True,
    snapshots: bool = True,
    checkpoints: bool = True,
    source: str | None = None,
    domains: int | None = None,
    mpi: bool = False,
    boxes: tuple[int, ...] | None = None,
) -> dict:
    """Runs the scene to params['t_end'], writing the run folder. Returns run.json's content. Raises
    DivergedError (after writing run.json with status "diverged") when the run diverges. `source` is the case
    name or scene file the scene came from (default scene.case); a checkpoint records it for `--resume`.
    `domains` / `mpi`: run over that many slab domains in this process, or one per MPI rank (every rank calls
    this alike; the first writes the folder)."""
    out = Path(out_dir)
    solver = make_solver(scene, backend, precision, domains=domains, mpi=mpi, boxes=boxes)
    if not isinstance(solver, DomainSolver) or solver.is_root:
        out.mkdir(parents=True, exist_ok=True)
    run = _Run(scene, out, solver, backend, precision, snapshots, checkpoints, source or scene.case)
    with run.stopping_on_write_errors():
        run.start()
        return run.go(progress)


def resume_run(
    out_dir: str | os.PathLike,
    t_end: float | None = None,
    progress: bool = True,
    case: str | None = None,
    backend: str | None = None,
    precision: str | None = None,
    domains: int | None = None,
    mpi: bool = False,
    boxes: tuple[int, ...] | None = None,
) -> dict:
    """Continues the run in out_dir from its checkpoint.h5 to its t_end (or a larger t_end). On the CPU the
    result is bitwise that of the uninterrupted run. CheckpointError (an InputError) when it cannot."""

    out = Path(out_dir)
    if not out.is_dir():
        raise InputError(f"--resume {out}: no such run folder")
    ck = read_checkpoint(out / CHECKPOINT, _core.build_info()["version"])
    meta = ck.meta
    where = out / CHECKPOINT
    if "source" not in meta:  # Domains.write_checkpoint of sphcore 0.1.0, gone: domains run through the runner
        raise CheckpointError(
            f"{where} was written by Domains.run of an earlier sphcore, which is gone: the runner "
            f"now runs domains (sphcore run {meta.get('case', 'CASE')} --domains N); start the run "
            f"again that way, and its run folders resume on any number of domains"
        )
    if case is not None and case not in (meta["case"], meta["source"]):
        raise CheckpointError(
            f"{where} is a checkpoint of case {meta['case']}, not {case}: resume it without a case "
            f"argument, or give another --out for a new run of {case}"
        )
    for name, given in (("backend", backend), ("precision", precision)):
        if given is not None and given != meta[name]:
            raise CheckpointError(
                f"{where} was written by a {meta[name]} run; a resumed run keeps its {name} to continue "
                f"exactly: drop --{name} {given}"
            )
    source = meta["source"]
    if source.endswith(".py"):
        if not Path(source).is_file():
            raise CheckpointError(f"{where} was made from the scene file {source}, which no longer exists")
        if scene_file_hash(source) != meta["scene_file_sha256"]:
            raise CheckpointError(
                f"the scene file {source} changed since {where} was written: a resumed run needs "
                f"the same scene; restore the file or start a new run"
            )
    params = dict(meta["parameters"])
    time_now = float(ck.counters["time"])
    if t_end is not None:
        params["t_end"] = float(t_end)
    if params["t_end"] <= time_now:
        raise InputError(
            f"the run in {out} already reached t = {time_now:.6g} s (t_end = {params['t_end']:g} s): give "
            f"--set t_end=T with T > {time_now:.6g} to extend it"
        )
    scene = load_scene(source, params)
    changed = sorted(k for k in params if k != "t_end" and scene.params.get(k) != params[k])
    if changed:
        raise CheckpointError(
            f"{where}: the case now resolves {', '.join(changed)} differently; resume with the "
            f"sphcore and scene that wrote it"
        )
    solver = make_solver(
        scene, meta["backend"], meta["precision"], particles=ck.fields, domains=domains, mpi=mpi, boxes=boxes
    )
    solver.restore_counters(ck.counters)
    if solver.kernel_name != meta["kernel"]:
        raise CheckpointError(f"{where} ran the effect set {meta['kernel']}, this build would run {solver.kernel_name}")
    run = _Run(scene, out, solver, meta["backend"], meta["precision"], ck.loop["snapshots_on"], True, source)
    with run.stopping_on_write_errors():
        run.restore(ck)
        return run.go(progress)


class _Run:
    """One run's loop: gauges, snapshots, checkpoints, monitors, and the record that becomes run.json."""

    def __init__(
        self,
        scene: Scene,
        out: Path,
        solver,
        backend: str,
        precision: str,
        snapshots: bool,
        checkpoints: bool,
        source: str,
    ):
        self.scene, self.out, self.solver = scene, out, solver
        self.backend, self.precision, self.source = backend, precision, source
        # over MPI every rank runs this loop alike (the solver's gathers are collective); only the first writes
        self.root = not isinstance(solver, DomainSolver) or solver.is_root
        # exact phase times (a synchronisation at every phase boundary, slower on the GPU): SPHCORE_SYNC_PHASES=1;
        # without it a GPU's phase times are the host's launch times and the kernels' time lands in the phase
        # that waits for them (docs/performance.md)
        self.sync_phases = os.environ.get("SPHCORE_SYNC_PHASES", "0").strip() in ("1", "on", "yes", "true")
        if self.sync_phases:
            solver.set_profiling(True)
        p = scene.params
        self.snapshots_on = bool(snapshots) and p["output_interval"] > 0
        self.checkpoints = checkpoints
        self.extra = effect_fields(solver)
        self.writer = (
            SnapshotWriter(out, scene.dim, precision, self.extra, bool(p.get("output_vtu", False)))
            if self.snapshots_on
            else None
        )
        self.rows: list[dict] = []
        self.monitors = RunMonitors(scene)
        self.end_sample = False  # the last row was taken at t_end, off the gauge schedule
        self.settled_at = None  # when the scene's steady stop held (Scene.steady), if it did
        self.resumes: list[dict] = []
        self.wall_before = 0.0
        self.inflow = Inflow(scene, solver)
        self.gauge_set = GaugeSet(scene)
        self.gauge_fields = host_gauge_fields(scene.gauges)
        self.gauge_set.attach(solver)
        # what identifies the run, for run.json and every checkpoint: found once (git is a subprocess)
        self.version = _core.build_info()["version"]
        self.commit = git_commit()
        self.scene_sha256 = scene_file_hash(source)

    gauge_fields: tuple | None = None  # what the scene's host gauges read (None: a bare callable, all fields)
    #: the time of the checkpoint now in the folder (None: none yet)
    checkpoint_time: float | None = None

    @contextlib.contextmanager
    def stopping_on_write_errors(self):
        """A file that cannot be written (OutputError) stops the run with where its last checkpoint is and how to
        go on, never a traceback."""
        try:
            yield
        except OutputError as exc:
            out = self.out
            if self.checkpoint_time is not None:
                hint = (
                    f"the last checkpoint (t = {self.checkpoint_time:.6g} s) is in {out}; free space and run "
                    f"sphcore run --resume {out}"
                )
            else:
                hint = f"no checkpoint was written yet ({out} keeps what was written); free space and run it again"
            raise exc.with_hint(hint) from None

    def state(self, fields: tuple | None = None) -> dict:
        """The host copy of the solver's fields (all, or only `fields`) with the fluid balance's counters."""
        state = state_of(self.solver, self.scene.dim, self.extra, fields)
        state["particles_in"] = self.inflow.particles_in
        state["particles_out"] = int(self.solver.particles_out)
        state["particles_lost"] = int(self.solver.particles_lost)
        return state

    def check_balance(self, n_now: int, n_in: int, n_out: int, n_lost: int) -> None:
        """n_fluid_initial + particles_in - particles_out - particles_lost == fluid particles now, exactly."""
        expected = len(self.scene.fluid) + n_in - n_out - n_lost
        if n_now != expected:
            raise RuntimeError(
                f"fluid balance broken at t = {float(self.solver.time):.6g} s: {len(self.scene.fluid)} "
                f"initial + {n_in} in - {n_out} out - {n_lost} lost = {expected}, but the store "
                f"holds {n_now} fluid particles"
            )

    # ---- start or restore --------------------------------------------------------------------------------
    def start(self) -> None:
        p = self.scene.params
        # a fresh run into a used folder (--overwrite) must not leave the old run's snapshots or checkpoint behind
        if self.root:
            for old in [
                self.out / CHECKPOINT,
                self.out / "particles.pvd",
                *(self.out / "particles").glob("snapshot_*"),
            ]:
                old.unlink(missing_ok=True)
        state = self.state()
        self.volume_initial = fluid_volume(self.scene, state)
        self.monitors.first(self.solver.monitor())
        self.sample(state)
        # run.json from the start (status "running"): a run killed before its first checkpoint still says what it was
        record = self.record("running", 0.0, state)  # every rank: it reads the solver's (collective) counts
        if self.root:
            write_json(self.out / "run.json", record)
        if self.writer and self.root:
            self.writer.write(0.0, 0, state)
        self.next_gauge = p["gauge_interval"]
        self.next_output = p["output_interval"] if self.writer else math.inf
        self.next_checkpoint = p["checkpoint_interval"] if p["checkpoint_interval"] > 0 else math.inf

    def restore(self, ck) -> None:
        loop = ck.loop
        for stale in list(self.out.glob(".*.tmp")) + list((self.out / "particles").glob(".*.tmp")):
            if self.root:
                stale.unlink(missing_ok=True)  # temporaries of writes a kill interrupted
        self.rows = list(ck.gauge_rows)
        if loop["end_sample"] and self.rows:
            self.rows.pop()  # taken only because that run ended there; the schedule resumes
        self.monitors.state = loop["monitors"]
        self.volume_initial = loop["volume_initial_m3"]
        self.next_gauge, self.next_output, self.next_checkpoint = (
            loop[k] for k in ("next_gauge", "next_output", "next_checkpoint")
        )
        self.wall_before = loop["wall_time_s"]
        self.checkpoint_time = float(self.solver.time)
        if self.inflow:
            self.inflow.restore(loop["inflow"])
        self.resumes = loop["resumes"] + [{"t_s": float(self.solver.time), "step": int(self.solver.steps)}]
        if self.writer:
            self.writer.entries = [list(e) for e in loop["snapshot_entries"]]
            if self.root:
                self.writer.truncate(int(self.solver.steps))

    # ---- the loop ---------------------------------------------------------------------------------------
    def sample(self, state: dict | None = None) -> tuple[dict | None, dict | None]:
        """A gauge row and a monitor evaluation: (the diagnosis of a broken monitor or None, the host copy of
        the fields if one was needed). The monitors and the device gauges are reductions on the backend; the
        fields are copied only for the scene's Python gauges (Scene.gauges)."""
        solver = self.solver
        m = solver.monitor()
        row = {"t_s": float(solver.time)}
        if self.gauge_set:
            row.update(self.gauge_set.sample(solver))
        if self.scene.gauges:
            # only the fields the host gauges name (HostGauge.fields), unless a full copy is at hand; every rank:
            # over MPI the gather is collective
            if state is None and self.gauge_fields is not None:
                gauge_state = self.state(self.gauge_fields)
            else:
                state = state or self.state()
                gauge_state = state
            if self.root:  # and only the first holds the gathered fields
                for gauge in self.scene.gauges:
                    row.update(gauge(gauge_state))
        # the fluid that came in and that left through the box's edge (over MPI each a collective count): read once
        m = dict(m, particles_in=int(self.inflow.particles_in), particles_lost=int(solver.particles_lost))
        if self.inflow or self.scene.outlets:  # the open system's energy budget (over MPI collectives: read once)
            m.update(
                energy_in_J=self.inflow.energy_in,
                energy_fed_J=solver.energy_fed,
                energy_removed_J=solver.energy_removed,
            )
        held = [outlet for outlet in self.scene.outlets if outlet.held]
        if held:  # the level outlets' control: measured and imposed level, gate velocity, at the last step
            for outlet, (level, target, gate) in zip(held, solver.level_outlet_state()):
                row[f"outlet_{outlet.name}_level_m"] = level
                row[f"outlet_{outlet.name}_target_m"] = target
                row[f"outlet_{outlet.name}_gate_m_s"] = gate
        if self.inflow or self.scene.outlets:
            n_out = int(solver.particles_out)
            self.check_balance(int(m["fluid_count"]), m["particles_in"], n_out, m["particles_lost"])
            row["in_n"], row["out_n"], row["lost_n"] = m["particles_in"], n_out, m["particles_lost"]
        self.rows.append(row)
        diagnosis = self.monitors.update(m, float(m["speed_max_m_s"]), int(solver.steps), float(solver.time))
        return diagnosis, state

    def go(self, progress: bool) -> dict:
        solver, p = self.solver, self.scene.params
        t_end = p["t_end"]
        gauge_dt, output_dt, checkpoint_dt = p["gauge_interval"], p["output_interval"], p["checkpoint_interval"]
        bar = Progress(t_end, progress and self.root, t_start=float(solver.time), steps_start=int(solver.steps))
        wall_start = _time.perf_counter()
        wall_every = float(p.get("checkpoint_wall_interval", 0.0))
        last_checkpoint = wall_start
        diagnosis = None
        while solver.time < t_end:
            target = min(self.next_gauge, self.next_output, self.next_checkpoint, t_end)
            solver.advance(min(target, self.inflow.next_time()) if self.inflow else target)
            div = solver.divergence()
            if div is not None:
                diagnosis = dict(div, dt_criterion=solver.dt_stats()["last_criterion"])
                break
            if self.inflow:
                self.inflow.insert()  # the layers due by now, at this step boundary (the same on a resumed run)
            state = None
            if solver.time >= self.next_gauge or solver.time >= t_end:
                diagnosis, state = self.sample()
                if diagnosis is not None:
                    break  # a monitor broke: the last snapshot and checkpoint stay the last good ones
                self.end_sample = solver.time < self.next_gauge
                while self.next_gauge <= solver.time:
                    self.next_gauge += gauge_dt
                if self.steady_now():
                    break  # steady (Scene.steady): the run ends here, as at t_end
            checkpoint_due = solver.time >= self.next_checkpoint
            if self.writer and solver.time >= self.next_output:
                state = state or self.state()
                if self.root:
                    self.writer.write(float(solver.time), int(solver.steps), state)
                while self.next_output <= solver.time:
                    self.next_output += output_dt
                checkpoint_due = checkpoint_due or checkpoint_dt == 0
            while self.next_checkpoint <= solver.time:
                self.next_checkpoint += checkpoint_dt
            now = _time.perf_counter()
            # by the wall clock: every wall_every, and the first one after a minute at most whatever the intervals
            # (a run killed early can be resumed); over MPI the ranks' clocks differ, so they agree on it
            wall_due = (wall_every > 0 and now - last_checkpoint >= wall_every) or (
                self.checkpoint_time is None and now - wall_start >= FIRST_CHECKPOINT_WALL_S
            )
            if isinstance(solver, DomainSolver):
                wall_due = solver.any_rank(wall_due)
            checkpoint_due = checkpoint_due or wall_due
            if self.checkpoints and checkpoint_due and solver.time < t_end:
                self.checkpoint(state or self.state(), wall_start)
                last_checkpoint = now
            bar.update(solver.time, solver.steps, solver.size)
        bar.update(solver.time, solver.steps, solver.size, force=True)
        if diagnosis is None and self.checkpoints:
            self.checkpoint(self.state(), wall_start)
        return self.finish(wall_start, diagnosis)

    def steady_now(self) -> bool:
        """Whether the scene's steady stop (Scene.steady) holds over the window ending at this sample; records when."""
        steady = self.scene.steady
        if steady is None or not self.rows:
            return False
        missing = [c for c in steady.columns if c not in self.rows[-1]]
        if missing:
            raise InputError(
                f"steady stop: the scene's gauges have no column {', '.join(map(repr, missing))}; the columns are "
                f"{', '.join(c for c in self.rows[-1] if c not in ('t_s', 'step'))}"
            )
        # the window's rows and the one before it (which says whether the samples span the window), not every row
        # of the run at every sample
        t1 = float(self.rows[-1]["t_s"])
        k = len(self.rows) - 1
        while k > 0 and self.rows[k - 1]["t_s"] > t1 - steady.window_s + 1e-9:
            k -= 1
        rows = self.rows[max(k - 1, 0) :]
        t = np.array([r["t_s"] for r in rows])
        series = [np.array([r[c] for r in rows]) for c in steady.columns]
        if steady.within(t, series, t1):
            self.settled_at = t1
            return True
        return False

    def steady_record(self) -> dict:
        st = self.scene.steady
        return {
            "columns": list(st.columns),
            "target": st.target,
            "tolerance": st.tolerance,
            "window_s": st.window_s,
            "settled_at_s": self.settled_at,  # None: it did not hold before the run ended
        }

    # ---- output -----------------------------------------------------------------------------------------
    def record(self, status: str, wall: float, final: dict) -> dict:
        scene, solver = self.scene, self.solver
        n_total = len(scene.fluid) + len(scene.walls)
        memory = solver.memory()
        return {
            "status": status,
            "case": scene.case,
            "source": self.source,  # the built-in case's name or the scene file's path (sphcore probe rebuilds it)
            "backend": self.backend,
            "precision": self.precision,
            "kernel": solver.kernel_name,
            "effects": scene.effects,
            "parameters": dict(scene.params),
            **(
                {"friction_calibration": scene.data["friction_calibration"]}
                if "friction_calibration" in scene.data
                else {}
            ),
            **({"steady": self.steady_record()} if scene.steady is not None else {}),
            "n_fluid": int(len(scene.fluid)),
            "n_wall": int(len(scene.walls)),
            "sound_speed_m_s": scene.sound_speed,
            "h_m": scene.h,
            # counted, not estimated: every backend buffer (store, grid, effects, scratch) at its high-water mark
            "memory_peak_bytes": int(memory["peak_bytes"]),
            "memory_bytes_per_particle": memory["peak_bytes"] / max(1, memory["capacity"]),
            "domains": int(solver.n_domains) if isinstance(solver, DomainSolver) else 1,
            **(
                {"domain_fluid_counts": solver.fluid_counts(), "migrated": solver.migrated()}
                if isinstance(solver, DomainSolver)
                else {}
            ),
            "sphcore_version": self.version,
            "git_commit": self.commit,
            "steps": int(solver.steps),
            "t_end_s": float(solver.time),
            "wall_time_s": wall,
            "particle_steps_per_s": solver.steps * n_total / wall if wall > 0 else 0.0,
            "force_passes": int(solver.force_passes),
            "dt": {k: v for k, v in solver.dt_stats().items() if k in ("min_s", "max_s", "mean_s", "limited_by")},
            "phase_times_s": solver.phase_times(),
            "phase_times_synchronised": self.sync_phases or self.backend == "omp",
            "volume_initial_m3": self.volume_initial,
            "volume_final_m3": fluid_volume(scene, final),
            "density_min": self.monitors.state["density_min"],
            "density_max": self.monitors.state["density_max"],
            "particles_in": int(self.inflow.particles_in),
            "particles_out": int(solver.particles_out),
            "particles_lost": int(solver.particles_lost),
            "n_fluid_final": int(np.count_nonzero(final["kind"] == 0)),
            "monitors": self.monitors.summary(),
            "resumed_at": list(self.resumes),
        }

    def write_gauges(self, out: Path) -> None:
        write_gauges_csv(out / "gauges.csv", self.rows)
        if self.gauge_set:
            write_gauges_h5(out / "gauges.h5", self.rows, self.gauge_set)

    def checkpoint(self, state: dict, wall_start: float) -> None:
        """gauges.csv, checkpoint.h5 and run.json (status "running"), each replaced atomically."""
        solver, scene = self.solver, self.scene
        wall = self.wall_before + _time.perf_counter() - wall_start
        record = self.record("running", wall, state)  # every rank: it reads the solver's (collective) counts
        counters = solver.counters()
        if not self.root:
            self.checkpoint_time = float(solver.time)  # the first rank writes it
            return
        self.write_gauges(self.out)
        real = np.float32 if self.precision == "float" else np.float64
        fields = {
            "pos": state["pos"].astype(real),
            "vel": state["vel"].astype(real),
            "rho": state["rho"].astype(real),
            "kind": state["kind"],
            "id": state["id"],
        }
        for name in self.extra:
            fields[name] = state[name].astype(real)
        meta = {
            "case": scene.case,
            "source": self.source,
            "scene_file_sha256": self.scene_sha256,
            "backend": self.backend,
            "precision": self.precision,
            "kernel": solver.kernel_name,
            "dim": scene.dim,
            "parameters": dict(scene.params),
            "sphcore_version": self.version,
        }
        loop = {
            "next_gauge": self.next_gauge,
            "next_output": self.next_output,
            "next_checkpoint": self.next_checkpoint,
            "end_sample": self.end_sample,
            "monitors": self.monitors.state,
            "volume_initial_m3": self.volume_initial,
            "wall_time_s": wall,
            "snapshots_on": self.snapshots_on,
            "resumes": self.resumes,
            "snapshot_entries": self.writer.entries if self.writer else [],
        }
        if self.inflow:
            loop["inflow"] = self.inflow.state()
        write_checkpoint(self.out / CHECKPOINT, meta, counters, loop, fields, self.rows)
        self.checkpoint_time = float(solver.time)
        write_json(self.out / "run.json", record)

    def finish(self, wall_start: float, diagnosis: dict | None) -> dict:
        scene, out = self.scene, self.out
        wall = self.wall_before + _time.perf_counter() - wall_start
        final = self.state()
        status = "ok" if diagnosis is None else ("stopped" if "monitor" in diagnosis else "diverged")
        record = self.record(status, wall, final)
        if diagnosis:
            record["diagnosis"] = diagnosis
        if self.root:
            self.write_gauges(out)
        rows = self.rows
        gauges = {k: np.array([r[k] for r in rows]) for k in rows[0]} if rows else {}
        plots = []
        if not diagnosis and self.root:  # over MPI only the first holds the Python gauges
            for report in scene.reports:
                plots += report(scene, out, gauges)
            if scene.validation is not None:
                # what a short run (one a steady stop ended early) leaves undefined is null, not NaN
                record["validation"] = _finite_or_none(scene.validation(gauges))
        record["plots"] = plots
        if self.root:
            write_json(out / "run.json", record)
        if diagnosis and "monitor" in diagnosis:
            d = diagnosis
            at = (
                f"particle {d['particle_id']} at {d['position_m'][: scene.dim]}: "
                if d["particle_id"] is not None
                else ""
            )
            kept = (
                f"the last checkpoint in {out} (t = {self.checkpoint_time:.6g} s) is from before it"
                if self.checkpoint_time is not None
                else f"no checkpoint was written before it (what {out} holds is from before it)"
            )
            raise DivergedError(
                f"the {d['monitor']} monitor stopped the run at step {d['step']}, t = {d['time_s']:.6g} s: {at}"
                f"{d['reading']} (docs/stability.md); {kept}",
                diagnosis,
            )
        if diagnosis:
            dim = scene.dim
            raise DivergedError(
                f"the run diverged at step {diagnosis['step']}, t = {diagnosis['time_s']:.6g} s: particle "
                f"{diagnosis['particle_id']} at {diagnosis['position_m'][:dim]} has a bad {diagnosis['field']} "
                f"(value {diagnosis['value']:.6g}; last dt limited by {diagnosis['dt_criterion']}); earlier output in "
                f"{out} is intact",
                diagnosis,
            )
        return record
