# SPDX-License-Identifier: BSD-3-Clause
"""Where the members of a study or a calibration run (docs/ensembles.md).

A member always runs in a process of its own, `python -m sphcore.apps.study_member SPEC.json`, so a crash, a
CUDA fault or a divergence costs that member only. It runs in `runs/<member>.partial/`, which becomes
`runs/<member>/` by one rename once the member has written its result (member.json): a member folder without the
suffix is whole, and one killed before its result (a time-out, its worker's death, the study stopped) stays
`.partial` with its last checkpoint, for `sphcore study --resume` to continue it. Of two attempts at one member
(a worker died, the scheduler ran it again elsewhere) only the first to finish is renamed: a member is never
counted twice. The member process dies with the process that started it (Linux: PR_SET_PDEATHSIG), so a killed
worker leaves no orphan writing into the folder of the next attempt.

Engines (`engine=`):
- "local": up to `jobs` member processes at once on this machine (no dependency);
- "dask": Dask distributed (`pip install "sphcore[dask]"`): a running scheduler (`scheduler="tcp://host:8786"`, or
  the JSON file of `dask scheduler --scheduler-file`:
  its workers may be on other hosts sharing the study folder's filesystem), or a local cluster of one worker per
  visible GPU (CUDA_VISIBLE_DEVICES pinned per worker; `workers_per_gpu` > 1 shares a GPU among small members)
  or, on the CPU, `jobs` workers of cores // jobs OpenMP threads each. Each worker runs one member at a time; a
  worker that dies has its member retried once elsewhere (the scheduler's allowed-failures = 1), then reported;
- "auto" (default): "dask" where distributed is installed and more than one member would run at once (or a
  scheduler is given), else "local".
"""

from __future__ import annotations

import concurrent.futures as _cf
import contextlib
import ctypes
import json
import logging
import math
import os
import queue
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

from ..model.errors import InputError
from ..support.atomic import write_json

ENGINES = ("auto", "local", "dask")
PARTIAL = ".partial"
CHECKPOINT_FILE = "checkpoint.h5"
ENGINE_FILE = "engine.json"
#: the environment variable a member process reads to die with the process that started it
PARENT_PID_VARIABLE = "SPHCORE_MEMBER_PARENT_PID"


def dask_available() -> bool:
    try:
        import distributed  # noqa: F401
    except ImportError:
        return False
    return True


def check_engine(engine: str, scheduler: str | None, workers_per_gpu: int, at_once: int = 2) -> str:
    """The engine's name ("local" or "dask") after auto (at_once: the members that would run at once);
    InputError for a bad choice, before anything runs."""
    if engine not in ENGINES:
        raise InputError(f"--engine {engine}: choose one of {', '.join(ENGINES)}")
    if not (isinstance(workers_per_gpu, int) and workers_per_gpu >= 1):
        raise InputError(f"--workers-per-gpu {workers_per_gpu}: give a whole number of members per GPU, at least 1")
    if scheduler and engine == "local":
        raise InputError("--scheduler needs the Dask engine: drop --engine local")
    if engine == "auto":  # Dask where it can spread members: one at a time it would only add its start-up
        engine = "dask" if (scheduler or (at_once > 1 and dask_available())) else "local"
    if engine == "dask" and not dask_available():
        raise InputError(
            'the Dask engine needs Dask distributed: pip install "sphcore[dask]" (or distributed), or use '
            "--engine local"
        )
    return engine


# ---- one member, wherever it runs --------------------------------------------------------------------------
def member_folders(runs_dir: Path, name: str) -> tuple[Path, Path]:
    """(the finished folder, the folder while it runs)."""
    return runs_dir / name, runs_dir / (name + PARTIAL)


def finished(runs_dir: Path, name: str) -> bool:
    final, _ = member_folders(runs_dir, name)
    return (final / "member.json").is_file()


def _member_env(threads: int, gpu: str | None) -> dict:
    env = dict(os.environ)
    env["OMP_NUM_THREADS"] = str(threads)
    env[PARENT_PID_VARIABLE] = str(os.getpid())
    if gpu is not None:
        env["CUDA_VISIBLE_DEVICES"] = gpu
    return env


def _kill(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)  # the member's own session: it and anything it started
    except (ProcessLookupError, PermissionError):
        pass
    proc.wait()


_RUNNING: set[subprocess.Popen] = set()
_RUNNING_LOCK = threading.Lock()


def kill_running() -> None:
    """Kills the member processes this process started and that still run (the study stopped)."""
    with _RUNNING_LOCK:
        procs = list(_RUNNING)
    for p in procs:
        _kill(p)


def execute_member(
    spec: dict, runs_dir: str, timeout: float | None, threads: int | None = None, gpu: str | None = None
) -> dict:
    """Runs one member (spec: case, overrides, backend, precision, snapshots, name) in its own process under
    runs_dir and returns what happened: returncode, elapsed_s, timed_out, folder (relative to runs_dir's
    parent), resumed, host, worker, threads, gpu. threads / gpu: None takes this process's (a Dask worker's)
    OMP_NUM_THREADS and CUDA_VISIBLE_DEVICES."""
    runs = Path(runs_dir)
    name = spec["name"]
    final, partial = member_folders(runs, name)
    info = {
        "host": socket.gethostname(),
        "worker": _worker_name(),
        "threads": int(threads or available_cores()),
        "gpu": gpu if gpu is not None else os.environ.get("CUDA_VISIBLE_DEVICES"),
        "resumed": False,
        "timed_out": False,
        "returncode": 0,
        "elapsed_s": 0.0,
        "duplicate": False,
    }
    if finished(runs, name):  # an earlier attempt finished it (a retry after a worker's death)
        info.update(folder=str(final.relative_to(runs.parent)), duplicate=True)
        return info
    resume = (partial / CHECKPOINT_FILE).is_file()
    if partial.exists() and not resume:
        shutil.rmtree(partial)
    partial.mkdir(parents=True, exist_ok=True)
    member_spec = dict(spec, run_dir=str(partial.resolve()), resume=resume)
    write_json(partial / "member_spec.json", member_spec)
    start = time.perf_counter()
    with open(partial / "member.log", "a") as log:
        if resume:
            log.write(f"sphcore: resuming from {CHECKPOINT_FILE} on {info['host']}\n")
            log.flush()
        proc = subprocess.Popen(
            [sys.executable, "-m", "sphcore.apps.study_member", str(partial / "member_spec.json")],
            stdout=log,
            stderr=subprocess.STDOUT,
            env=_member_env(info["threads"], info["gpu"]),
            start_new_session=True,
        )
        with _RUNNING_LOCK:
            _RUNNING.add(proc)
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            _kill(proc)
            info["timed_out"] = True
        finally:
            if proc.returncode is None:
                _kill(proc)
            with _RUNNING_LOCK:
                _RUNNING.discard(proc)
    info.update(returncode=proc.returncode, elapsed_s=time.perf_counter() - start, resumed=resume)
    write_json(partial / ENGINE_FILE, info)  # where and how long it ran, for a study that finds it finished
    folder = partial
    if (partial / "member.json").is_file() and not info["timed_out"]:
        try:
            os.rename(partial, final)  # whole or not at all; fails if another attempt finished first
            folder = final
        except OSError:
            if finished(runs, name):
                shutil.rmtree(partial, ignore_errors=True)
                folder, info["duplicate"] = final, True
    info["folder"] = str(folder.relative_to(runs.parent))
    return info


def available_cores() -> int:
    """The OpenMP threads this process may use: $OMP_NUM_THREADS if set, else the CPUs it may run on."""
    env = os.environ.get("OMP_NUM_THREADS", "").split(",")[0].strip()
    if env.isdigit() and int(env) > 0:
        return int(env)
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def _worker_name() -> str:
    try:
        from distributed import get_worker

        w = get_worker()
        return str(w.name)
    except (ImportError, ValueError):
        return threading.current_thread().name


def die_with_parent() -> None:
    """Called by a member process first: on Linux, asks the kernel to kill it when the process that started it
    (a study or a Dask worker) dies, and exits at once if that already happened."""
    expected = os.environ.get(PARENT_PID_VARIABLE)
    if not expected or not sys.platform.startswith("linux"):
        return
    with contextlib.suppress(OSError, AttributeError):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG
    if str(os.getppid()) != expected:
        os._exit(137)


# ---- the engines ---------------------------------------------------------------------------------------------
class LocalEngine:
    """Up to jobs members at once on this machine; OpenMP members get `threads` each, CUDA members a GPU each."""

    name = "local"

    def __init__(self, jobs: int, threads: int, gpus: list[str]):
        self.jobs, self.threads, self.gpus = jobs, threads, gpus
        self._pool: _cf.ThreadPoolExecutor | None = None
        self._slots: queue.Queue = queue.Queue()

    def __enter__(self):
        self._pool = _cf.ThreadPoolExecutor(max_workers=self.jobs, thread_name_prefix="local")
        for s in range(self.jobs):
            self._slots.put(s)
        return self

    def __exit__(self, *exc):
        kill_running()
        self._pool.shutdown(wait=True, cancel_futures=True)
        return False

    @property
    def capacity(self) -> int:
        return self.jobs

    def describe(self) -> str:
        return f"{self.jobs} at a time, {self.threads} OpenMP thread{'s' * (self.threads != 1)} each" + (
            f", GPUs {','.join(self.gpus)}" if self.gpus else ""
        )

    def _one(self, spec: dict, runs_dir: str, timeout):
        slot = self._slots.get()
        try:
            gpu = self.gpus[slot % len(self.gpus)] if spec["backend"] == "cuda" and self.gpus else None
            info = execute_member(spec, runs_dir, timeout, self.threads, gpu)
            info["worker"] = f"local-{slot}"
            return info
        finally:
            self._slots.put(slot)

    def submit(self, spec: dict, runs_dir: str, timeout):
        return self._pool.submit(self._one, spec, runs_dir, timeout)

    def as_completed(self, futures):
        return _cf.as_completed(futures)


class DaskEngine:
    """Dask distributed: a running scheduler, or a local cluster made (and closed) here."""

    name = "dask"

    def __init__(
        self,
        scheduler: str | None,
        jobs: int,
        threads: int,
        gpus: list[str],
        workers_per_gpu: int = 1,
    ):
        self.scheduler, self.jobs, self.threads, self.gpus = scheduler, jobs, threads, gpus
        self.workers_per_gpu = workers_per_gpu
        self.cluster = self.client = None
        self.worker_names: list[str] = []
        self.dashboard_on = False

    def __enter__(self):
        import dask
        from distributed import Client, Nanny, Scheduler, SpecCluster

        if self.scheduler:
            try:
                scheduler_file = self.scheduler.endswith(".json") and os.path.isfile(self.scheduler)
                if scheduler_file:  # `dask scheduler --scheduler-file`
                    self.client = Client(scheduler_file=self.scheduler, timeout="20s")
                else:
                    _reachable(self.scheduler)
                    self.client = Client(self.scheduler, timeout="20s")
            except (OSError, TimeoutError) as exc:
                raise InputError(
                    f"--scheduler {self.scheduler}: no Dask scheduler answered ({exc}); start one with "
                    f"`dask scheduler` and workers with `dask worker {self.scheduler}`, or drop --scheduler for a "
                    f"local cluster"
                ) from None
            return self
        if self.gpus:  # one worker per GPU (or several sharing it), pinned through CUDA_VISIBLE_DEVICES
            pins = [g for g in self.gpus for _ in range(self.workers_per_gpu)]
        else:
            pins = [None] * self.jobs
        threads = self.threads if not self.gpus else max(1, available_cores() // len(pins))
        workers = {}
        for i, gpu in enumerate(pins):
            env = {"OMP_NUM_THREADS": str(threads)}
            name = f"cpu-{i}"
            if gpu is not None:
                env["CUDA_VISIBLE_DEVICES"] = gpu
                name = f"gpu{gpu}-{i % self.workers_per_gpu}"
            workers[name] = {
                "cls": Nanny,
                "options": {
                    "nthreads": 1,
                    "env": env,
                    "memory_limit": 0,  # the member's memory lives in its own process
                    "silence_logs": logging.ERROR,
                },
            }
        self.worker_names = list(workers)
        self.dashboard_on = _has_bokeh()
        with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
            self.cluster = SpecCluster(
                workers=workers,
                scheduler={  # any free ports: several studies may run on one machine
                    "cls": Scheduler,
                    "options": {"port": 0, "dashboard": self.dashboard_on, "dashboard_address": ":0"},
                },
                silence_logs=logging.ERROR,
                name="sphcore",
            )
        self.client = Client(self.cluster)
        return self

    def __exit__(self, *exc):
        with contextlib.suppress(Exception):
            self.client.close()
        if self.cluster is not None:
            with contextlib.suppress(Exception):
                self.cluster.close()
        return False

    @property
    def capacity(self) -> int:
        return max(1, sum(self.client.nthreads().values()))

    def describe(self) -> str:
        n = len(self.client.nthreads())
        where = f"scheduler {self.scheduler}" if self.scheduler else "a local cluster"
        s = f"Dask, {where}: {n} worker{'s' * (n != 1)}"
        if self.cluster is not None:
            s += f" ({', '.join(self.worker_names)})"
            if not self.gpus:
                s += f", {self.threads} OpenMP thread{'s' * (self.threads != 1)} each"
        link = self.client.dashboard_link if (self.scheduler or self.dashboard_on) else None
        return s + (f"; dashboard {link}" if link else "; no dashboard (pip install bokeh to see one)")

    def submit(self, spec: dict, runs_dir: str, timeout):
        return self.client.submit(
            execute_member,
            spec,
            runs_dir,
            timeout,
            key=f"member-{spec['name']}-{os.getpid()}-{time.time_ns()}",
            pure=False,
        )

    def as_completed(self, futures):
        from distributed import as_completed

        return as_completed(futures)


def _reachable(address: str) -> None:
    """A quick TCP connection to a tcp:// scheduler address (OSError at once where nothing listens, instead of
    Dask's 20 s time-out)."""
    if not address.startswith("tcp://"):
        return
    host, _, port = address[len("tcp://") :].rpartition(":")
    if port.isdigit():
        socket.create_connection((host.strip("[]") or "127.0.0.1", int(port)), timeout=5).close()


def _has_bokeh() -> bool:
    try:
        import bokeh  # noqa: F401
    except ImportError:
        return False
    return True


def plan_engine(
    engine: str, scheduler: str | None, jobs: int, gpus: list[str], workers_per_gpu: int, cuda: bool, most: int
) -> tuple[str, int, int]:
    """(engine name, members at once, OpenMP threads each) for up to `most` members: CUDA members one per GPU
    (workers_per_gpu sharing one on a local Dask cluster), OpenMP members `jobs` at once on cores // jobs."""
    at_once = max(1, len(gpus)) * workers_per_gpu if cuda else jobs
    name = check_engine(engine, scheduler, workers_per_gpu, min(at_once, most))
    jobs = at_once if name == "dask" and cuda and not scheduler else min(jobs, most)
    return name, jobs, max(1, available_cores() // jobs)


def open_engine(
    engine: str,
    scheduler: str | None,
    jobs: int,
    threads: int,
    gpus: list[str],
    workers_per_gpu: int = 1,
):
    """The engine named by check_engine, not yet entered (use it in a `with`)."""
    if engine == "dask":
        return DaskEngine(scheduler, jobs, threads, gpus, workers_per_gpu)
    return LocalEngine(jobs, threads, gpus)


def eta_text(done_times: list[float], remaining: int, capacity: int) -> str:
    """The time left at the mean member time so far, `capacity` members at once."""
    if not done_times or remaining <= 0:
        return "0:00:00" if remaining <= 0 else "unknown"
    s = math.ceil(sum(done_times) / len(done_times) * math.ceil(remaining / max(1, capacity)))
    return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}"


def found_finished(runs_dir: Path, name: str) -> dict:
    """The engine's info of a member an earlier study finished (its engine.json), as execute_member returns it."""
    final, _ = member_folders(runs_dir, name)
    try:
        info = json.loads((final / ENGINE_FILE).read_text())
    except (OSError, ValueError):
        info = {}
    info["folder"] = str(final.relative_to(runs_dir.parent))
    return info
