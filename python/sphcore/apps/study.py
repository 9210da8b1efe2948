# SPDX-License-Identifier: BSD-3-Clause
"""Accuracy against cost: the study runner (`sphcore study`, docs/accuracy-cost.md).

A study runs one case (built-in or a scene file) under a set of configurations and collects, per run (a
"member"): a metric (an error, sphcore.apps.metrics), the wall time, particle-steps per second, force passes, the
peak host memory, the solver's counted memory, and the full parameter set.

Configurations come from factors, each a parameter (any `--set` key, or `precision` / `backend`) with a list of
values:
- grid: the full factorial, prod(len(values)) runs;
- oat (one factor at a time): the baseline (the first value of every factor) plus each other value of each
  factor with the rest at the baseline, 1 + sum(len(values) - 1) runs.

Every member runs in its own process (`python -m sphcore.apps.study_member`), so a crash, a divergence or a bad value
in one is reported and the others go on; the engine (sphcore.apps.engines: this machine's processes or Dask
distributed) decides where. Up to `jobs` members run at once; OpenMP members get
max(1, cores // jobs) threads each (cores: $OMP_NUM_THREADS if set, else the CPUs this process may use); CUDA
members get one visible GPU each (CUDA_VISIBLE_DEVICES), by default one member per GPU. Timings of members that
ran side by side share the machine's memory bandwidth: compare them with care (jobs = 1 on the CPU is the clean
measurement).

Factor names and values are checked before anything runs (bad input: InputError, the CLI's exit code 2); a
value that only the scene can refuse (e.g. a dx that does not divide a channel) fails its member.

The study folder:
- runs/<member>/: each member's run folder (run.json, gauges.csv, plots) plus member.json (status, peak memory)
  and member.log (its output);
- study.csv: one row per member: member, status, the factor values, metric_name, metric, wall_time_s (run.json's,
  the solver loop), member_time_s (the member process: start-up, scene, loop, report), particle_steps_per_s,
  force_passes, steps, n_particles, peak_host_memory_bytes (the member process's peak resident set),
  memory_peak_bytes (run.json's: every buffer the solver allocated on its backend, counted at its high-water
  mark; on omp it lives in host memory), backend, precision, threads, gpu, worker and host (where it ran: the
  engine's worker, sphcore.apps.engines), pareto,
  run_dir, error (empty for ok members), parameters (JSON: every parameter, backend and precision). A number a
  member did not produce is `nan`;
- study.md: the same as a Markdown table, the plan, the observed orders of convergence, the failed members;
- error_vs_time.png: metric against wall time (log-log) with the Pareto front (no member both faster and more
  accurate) marked;
- error_vs_dx.png: metric against dx (log-log) for each group of members that differ only in dx, with the
  observed order p, the least-squares slope of log(metric) against log(dx);
- study.json: the plan, the machine, the date and commit, and the rows.
Status of a member: ok, diverged, stopped (a monitor), failed (bad input, an error, a crash or a time-out: see
error), metric_failed (the run finished but the metric had nothing to compare).
"""

from __future__ import annotations

import contextlib
import csv
import datetime as _dt
import io
import itertools
import json
import math
import os
import platform
import re
import shutil
import signal
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import _core
from ..cases import lookup
from ..cases.loader import with_preset
from ..engine.backends import check_backend
from ..model.errors import InputError
from ..model.parameters import parse_value, resolve
from ..run.runner import git_commit
from ..support.atomic import make_writable_folder, write_json, write_text
from ..support.plots import pyplot, save_png
from .engines import (
    CHECKPOINT_FILE,
    PARTIAL,
    available_cores,
    eta_text,
    finished,
    found_finished,
    member_folders,
    open_engine,
    plan_engine,
)
from .metrics import DEFAULT_METRIC, METRICS, Metric, from_callable, load_metric_file

RUN_OPTIONS = {"backend": ("omp", "cuda"), "precision": ("float", "double")}
STATUSES = ("ok", "diverged", "stopped", "failed", "metric_failed")
NUMBER_COLUMNS = (
    "metric",
    "wall_time_s",
    "member_time_s",
    "particle_steps_per_s",
    "force_passes",
    "steps",
    "n_particles",
    "peak_host_memory_bytes",
    "memory_peak_bytes",
)


# ---- the plan --------------------------------------------------------------------------------------------
def parse_factors(items: list[str] | None) -> dict[str, list[str]]:
    """["dx=0.01,0.005", "kernel=wendland,cubic"] -> {"dx": ["0.01", "0.005"], "kernel": [...]}."""
    factors: dict[str, list[str]] = {}
    for item in items or []:
        key, sep, values = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise InputError(
                f"factor {item!r}: write KEY=V1,V2,..., e.g. dx=0.002,0.001 (the case comes before --grid / --oat)"
            )
        vals = [v.strip() for v in values.split(",")]
        if not vals or any(v == "" for v in vals):
            raise InputError(f"factor {item!r}: give one or more comma-separated values, e.g. {key}=0.002,0.001")
        if key in factors:
            raise InputError(f"factor {key} is given twice: list all its values once, {key}=V1,V2,...")
        factors[key] = vals
    return factors


def configurations(factors: dict[str, list], mode: str) -> list[dict]:
    """The factor values of every member, in run order. grid: the product (last factor fastest); oat: the
    baseline (first values), then each factor's other values in turn."""
    names = list(factors)
    if mode == "grid":
        return [dict(zip(names, combo)) for combo in itertools.product(*(factors[n] for n in names))]
    if mode == "list":  # an ensemble: member k takes the k-th value of every factor
        return [dict(zip(names, vals)) for vals in zip(*(factors[n] for n in names))]
    if mode == "oat":
        base = {n: factors[n][0] for n in names}
        out = [dict(base)]
        for n in names:
            for v in factors[n][1:]:
                out.append(dict(base, **{n: v}))
        return out
    raise InputError(
        f"mode must be 'grid' (full factorial), 'oat' (one factor at a time) or 'list' (given runs), not {mode!r}"
    )


def describe_plan(factors: dict[str, list], mode: str) -> str:
    counts = {n: len(v) for n, v in factors.items()}
    if not factors:
        return "a single run (no factors)"
    if mode == "list":
        n = len(next(iter(factors.values())))
        return f"a list of {n} run{'s' * (n != 1)} setting {', '.join(factors)}"
    if mode == "grid":
        n = math.prod(counts.values())
        return (
            f"grid (full factorial) of {' x '.join(f'{k} ({c})' for k, c in counts.items())}: "
            f"{' x '.join(map(str, counts.values()))} = {n} run{'s' * (n != 1)}"
        )
    n = 1 + sum(c - 1 for c in counts.values())
    base = ", ".join(f"{k}={_fmt_value(v[0])}" for k, v in factors.items())
    return (
        f"one factor at a time around the baseline {base}: 1 + "
        f"{' + '.join(f'({c} - 1)' for c in counts.values())} = {n} run{'s' * (n != 1)}"
    )


@dataclass
class Member:
    index: int
    name: str
    factors: dict
    overrides: dict  # case parameters (fixed --set values and the member's factor values)
    backend: str
    precision: str
    parameters: dict = field(default_factory=dict)  # resolved (built-in cases) or the overrides (scene files)


def _fmt_value(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def member_name(index: int, factors: dict) -> str:
    tag = "_".join(f"{k}={_fmt_value(v)}" for k, v in factors.items()) or "baseline"
    return f"{index:02d}_" + re.sub(r"[^A-Za-z0-9._=+-]", "-", tag)


def _case_spec(case: str):
    """The parameter spec of a built-in case, None for a scene file."""
    if case.endswith(".py"):
        return None

    module, variant = lookup(case)
    return with_preset(module, variant, {}, case)[0]


def typed_factors(case: str, factors: dict[str, list], overrides: dict, unique: bool = True) -> dict[str, list]:
    """Factor values converted to the parameters' types, names checked; InputError for unknown names, values of
    the wrong type, duplicates (unique: a grid's or one-at-a-time factor), or a factor also given as a fixed
    override."""
    spec = _case_spec(case)
    out: dict[str, list] = {}
    for key, values in factors.items():
        if key in overrides:
            raise InputError(f"{key} is both a factor and a fixed --set value: drop one of them")
        if not isinstance(values, (list, tuple)) or len(values) == 0:
            raise InputError(f"factor {key}: give a non-empty list of values")
        if key in RUN_OPTIONS:
            vals = [str(v) for v in values]
            bad = [v for v in vals if v not in RUN_OPTIONS[key]]
            if bad:
                raise InputError(f"factor {key}: {', '.join(bad)} is not one of {', '.join(RUN_OPTIONS[key])}")
        elif spec is not None:
            if key not in spec:
                raise InputError(
                    f"unknown factor {key} for case {case}: a factor is a --set key of the case "
                    f"(valid keys: {', '.join(sorted(spec))}) or precision or backend"
                )
            default = spec[key].default
            vals = [
                parse_value(key, v, default) if isinstance(v, str) and not isinstance(default, str) else v
                for v in values
            ]
            vals = [
                float(v) if isinstance(default, float) and isinstance(v, int) and not isinstance(v, bool) else v
                for v in vals
            ]
        else:
            vals = list(values)  # a scene file takes its overrides as given (strings from the command line)
        if unique and len(set(map(repr, vals))) != len(vals):
            raise InputError(f"factor {key} lists a value twice: {', '.join(map(_fmt_value, vals))}")
        out[key] = vals
    return out


def plan_members(
    case: str, factors: dict[str, list], mode: str, overrides: dict, backend: str, precision: str
) -> list[Member]:
    """The members, each checked: run options available, parameters valid for a built-in case (resolve)."""

    spec = _case_spec(case)
    if spec is not None:
        resolve(spec, overrides, case)  # the fixed --set values alone: their own message
    members = []
    confs = configurations(factors, mode)
    for i, conf in enumerate(confs):
        b = conf.get("backend", backend)
        p = conf.get("precision", precision)
        check_backend(b, p)
        ov = dict(overrides, **{k: v for k, v in conf.items() if k not in RUN_OPTIONS})
        # one factor at a time: a member is named by the factor it changes (the baseline by nothing)
        tag = {k: v for k, v in conf.items() if v != confs[0][k]} if mode == "oat" else conf
        name = member_name(i, tag)
        if spec is not None:
            try:
                params = resolve(spec, ov, case)
            except InputError as exc:
                raise InputError(f"member {name}: {exc}") from None
        else:
            params = dict(ov)
        members.append(Member(i, name, conf, ov, b, p, params))
    return members


def resolve_metric(metric, case: str) -> Metric:
    """A built-in name, 'path.py:function', a Metric or a callable; None: the case's default metric."""
    if metric is None:
        if case not in DEFAULT_METRIC:
            raise InputError(
                f"case {case} has no built-in metric: give --metric NAME ({', '.join(METRICS)}) or "
                f"--metric-file PATH.py:FUNCTION"
            )
        metric = DEFAULT_METRIC[case]
    if isinstance(metric, Metric):
        return metric
    if callable(metric):
        return from_callable(metric)
    if isinstance(metric, str) and ":" in metric and metric.split(":")[0].endswith(".py"):
        return load_metric_file(metric)
    if metric not in METRICS:
        raise InputError(
            f"unknown metric {metric!r}: built-in metrics are {', '.join(METRICS)} (`sphcore study "
            f"--list-metrics`), or give --metric-file PATH.py:FUNCTION"
        )
    m = METRICS[metric]
    if m.cases and not case.endswith(".py") and case not in m.cases:
        fits = [n for n, x in METRICS.items() if case in x.cases]
        raise InputError(
            f"metric {metric} applies to {', '.join(m.cases)}, not {case}"
            + (f": for {case} use {', '.join(fits)}" if fits else "")
        )
    return m


# ---- machine ---------------------------------------------------------------------------------------------
def visible_gpus() -> list[str]:
    """The device ids a member may get in CUDA_VISIBLE_DEVICES, one per GPU this process sees."""
    n = len(_core.build_info()["gpus"])
    env = os.environ.get("CUDA_VISIBLE_DEVICES")
    ids = [s.strip() for s in env.split(",") if s.strip()] if env else []
    return ids[:n] if len(ids) >= n else [str(i) for i in range(n)]


def machine() -> dict:
    info = _core.build_info()
    return {
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpus_usable": available_cores(),
        "cpus_total": os.cpu_count(),
        "gpus": info["gpus"],
        "python": platform.python_version(),
        "sphcore_version": info["version"],
    }


# ---- running ---------------------------------------------------------------------------------------------
def _nan(value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        return math.nan
    return v


def _last_line(path: Path) -> str:
    try:
        lines = [l for l in path.read_text(errors="replace").splitlines() if l.strip()]
    except OSError:
        return ""
    return lines[-1][:300] if lines else ""


def collect(member: Member, out: Path, metric: Metric, info: dict) -> dict:
    """The study row of a member the engine ran (info: sphcore.apps.engines.execute_member's) or found finished:
    member.json, run.json and the metric."""
    run_dir = out / info["folder"]
    returncode, elapsed, timed_out = info.get("returncode"), info.get("elapsed_s", math.nan), info.get("timed_out")
    row = {"member": member.name, "status": "failed", **member.factors, "metric_name": metric.name}
    for c in NUMBER_COLUMNS:
        row[c] = math.nan
    row.update(
        backend=member.backend,
        precision=member.precision,
        threads=info.get("threads", 1),  # where it ran: the engine's record (sphcore.apps.engines)
        gpu=info.get("gpu") or "none",
        worker=info.get("worker", ""),
        host=info.get("host", ""),
        pareto=False,
        run_dir=str(run_dir.relative_to(out)),
        error="",
    )
    params = dict(member.parameters)
    row["member_time_s"] = elapsed
    result = {}
    try:
        result = json.loads((run_dir / "member.json").read_text())
    except (OSError, ValueError):
        pass
    record = {}
    try:
        record = json.loads((run_dir / "run.json").read_text())
    except (OSError, ValueError):
        pass
    if record:
        params = dict(record.get("parameters", params))
        n = int(record.get("n_fluid", 0)) + int(record.get("n_wall", 0))
        row.update(
            wall_time_s=_nan(record.get("wall_time_s")),
            particle_steps_per_s=_nan(record.get("particle_steps_per_s")),
            force_passes=int(record.get("force_passes", 0)),
            steps=int(record.get("steps", 0)),
            n_particles=n,
            memory_peak_bytes=int(record.get("memory_peak_bytes", 0)),
        )
    if not math.isfinite(row["member_time_s"]):  # found finished (--resume): the process's own clock
        row["member_time_s"] = _nan(result.get("process_time_s"))
    if "peak_host_memory_bytes" in result:
        row["peak_host_memory_bytes"] = int(result["peak_host_memory_bytes"])
    if info.get("lost"):
        row["error"] = info["lost"]
    elif timed_out:
        row["error"] = f"timed out after {elapsed:.0f} s (killed); see {row['run_dir']}/member.log" + (
            "; `sphcore study --resume` continues it from its checkpoint"
            if (run_dir / CHECKPOINT_FILE).is_file()
            else ""
        )
    elif result:
        row["status"] = result.get("status", "failed")
        row["error"] = result.get("error") or ""
    else:
        how = (
            f"was killed by signal {signal.Signals(-returncode).name}"
            if returncode is not None and returncode < 0
            else f"exited with code {returncode}"
        )
        last = _last_line(run_dir / "member.log")
        row["error"] = f"the member process {how} before writing its result" + (f" ({last})" if last else "")
    if row["status"] not in STATUSES:
        row["status"] = "failed"
        row["error"] = row["error"] or f"run.json status {result.get('status')!r}"
    if row["status"] == "ok":
        try:
            value = metric(run_dir)
            value = float(value) if value is not None else math.nan
            if not math.isfinite(value):
                raise ValueError(f"returned {value}")
            row["metric"] = value
        except Exception as exc:
            row["status"] = "metric_failed"
            row["error"] = f"metric {metric.name}: {type(exc).__name__}: {exc}"
    row["parameters"] = dict(params, backend=member.backend, precision=member.precision)
    return row


def run_study(
    case: str,
    factors: dict[str, list] | None = None,
    mode: str = "grid",
    metric=None,
    out: str | os.PathLike | None = None,
    jobs: int | None = None,
    overrides: dict | None = None,
    backend: str = "omp",
    precision: str = "double",
    timeout: float | None = None,
    snapshots: bool = False,
    overwrite: bool = False,
    progress: bool = True,
    dry_run: bool = False,
    stream=None,
    runs: list[dict] | None = None,
    engine="auto",
    scheduler: str | None = None,
    workers_per_gpu: int = 1,
    resume: bool = False,
    gpus: list[str] | None = None,
) -> list[dict]:
    """Runs a study (module docstring) and returns its rows (one dict per member, as study.csv).

    case: a built-in case name or a scene file path. factors: {parameter: [values]} (strings are parsed to the
    parameter's type; `precision` and `backend` may be factors). mode: "grid" or "oat". runs: instead of
    factors, any list of members, each a dict of parameters (mode "list"; an ensemble). metric: a built-in name
    (sphcore.apps.metrics.METRICS), "path.py:function", or a function of the run folder; None: the case's default.
    overrides: fixed parameters of every member. jobs: members at once (default 1 on omp, one per GPU on cuda).
    timeout: seconds a member may run before it is killed (it stays resumable). engine: "auto", "local", "dask"
    (sphcore.apps.engines) or an engine already entered (a calibration's rounds share one); scheduler: a Dask
    scheduler's address; workers_per_gpu: members sharing each GPU of a local Dask cluster; gpus: the device ids
    CUDA members may use (default: every GPU this process sees, visible_gpus). resume: `out` is a
    study folder: run only its members that did not finish (the plan is the folder's own). Raises InputError for
    bad input, before anything is run or written."""
    stream = stream or sys.stdout
    if resume:
        if out is None:
            raise InputError("--resume needs the study folder: sphcore study --resume DIR")
        saved = _saved_plan(Path(out))
        case, factors, mode, overrides = saved["case"], saved["factors"], saved["mode"], saved["overrides"]
        runs, backend, precision = saved.get("runs"), saved.get("backend", backend), saved.get("precision", precision)
        factors = None if runs is not None else factors
        snapshots = saved.get("snapshots", snapshots)
        metric = metric if metric is not None else saved["metric"]["name"]
        timeout = timeout if timeout is not None else saved.get("timeout_s")
    case = str(case)
    if case.endswith(".py"):
        if not Path(case).is_file():
            raise InputError(f"scene file {case} does not exist")
        case = str(Path(case).resolve())
    overrides = dict(overrides or {})
    if runs is not None:
        if factors:
            raise InputError("give either factors (a grid or one factor at a time) or a list of runs, not both")
        mode, factors = "list", _list_factors(runs)
    factors = typed_factors(case, dict(factors or {}), overrides, unique=mode != "list")
    metric = resolve_metric(metric, case)
    members = plan_members(case, factors, mode, overrides, backend, precision)
    uses_cuda = any(m.backend == "cuda" for m in members)
    gpus = check_gpus(gpus) if uses_cuda else []
    owned = not hasattr(engine, "submit")
    if jobs is None:
        jobs = max(1, len(gpus)) if uses_cuda else 1
    if not isinstance(jobs, int) or jobs < 1:
        raise InputError(f"--jobs {jobs}: give a whole number of members to run at once, at least 1")
    if timeout is not None and not (timeout > 0):
        raise InputError(f"--timeout {timeout}: give a positive number of seconds")
    engine_name, jobs, threads = plan_engine(
        engine if owned else engine.name, scheduler, jobs, gpus, workers_per_gpu, uses_cuda, len(members)
    )
    if out is None:
        stem = Path(case).stem if case.endswith(".py") else case
        out = Path("studies") / f"{stem}-{_dt.datetime.now().strftime('%Y%m%d-%H%M%S')}"
    out = Path(out)
    plan = describe_plan(factors, mode)
    if not dry_run and not resume:
        _check_out(out, overwrite)
    runs_dir = out / "runs"
    if not resume:
        for m in members:  # another study's members in this folder (--overwrite): run again
            for folder in member_folders(runs_dir, m.name):
                if folder.exists() and not dry_run:
                    shutil.rmtree(folder)
    done = [m for m in members if finished(runs_dir, m.name)] if resume else []
    to_run = [m for m in members if m not in done]

    def head(where: str) -> str:
        return (
            f"study of {Path(case).name if case.endswith('.py') else case}: {plan}; metric {metric.name}; {where}; "
            f"output in {out}" + (f"; resuming: {len(done)} finished, {len(to_run)} to run" if resume else "")
        )

    if dry_run:
        print(head(f"{jobs} at a time, {engine_name} engine"), file=stream, flush=True)
        for m in members:
            print(f"  {m.name}", file=stream)
        return []
    _make_out(out)
    meta = {
        "case": case,
        "mode": mode,
        "plan": plan,
        "factors": factors,
        "overrides": overrides,
        "runs": [m.factors for m in members] if mode == "list" else None,
        "backend": backend,
        "precision": precision,
        "snapshots": snapshots,
        "metric": {"name": metric.name, "description": metric.description},
        "jobs": jobs,
        "threads_per_member": threads,
        "timeout_s": timeout,
        "engine": engine_name,
        "scheduler": scheduler,
        "machine": machine(),
        "started": _dt.datetime.now().astimezone().isoformat(timespec="seconds"),
        "git_commit": _git_commit(),
        "load_average_start": _load(),
    }
    rows: dict[int, dict] = {}
    for m in done:
        rows[m.index] = collect(m, out, metric, found_finished(runs_dir, m.name))
    ctx = (
        open_engine(engine_name, scheduler, jobs, threads, gpus, workers_per_gpu)
        if owned
        else contextlib.nullcontext(engine)
    )
    with ctx as eng:
        meta["engine_description"] = eng.describe()
        print(head(meta["engine_description"]), file=stream, flush=True)
        by_future = {}
        for m in to_run:
            spec = {
                "name": m.name,
                "case": case,
                "overrides": m.overrides,
                "backend": m.backend,
                "precision": m.precision,
                "snapshots": snapshots,
            }
            by_future[eng.submit(spec, str(runs_dir.resolve()), timeout)] = m
        times: list[float] = []
        for fut in eng.as_completed(list(by_future)):
            m = by_future[fut]
            info = _result(fut, runs_dir, m, out)
            rows[m.index] = row = collect(m, out, metric, info)
            if math.isfinite(row["member_time_s"]):
                times.append(row["member_time_s"])
            if progress:
                left, capacity = len(members) - len(rows), eng.capacity  # a Dask scheduler's answer: once a line
                failed = sum(r["status"] != "ok" for r in rows.values())
                print(
                    f"[{len(rows)}/{len(members)}] {_progress_line(row)} | done {len(rows)}, running "
                    f"{min(left, capacity)}, failed {failed}, ETA {eta_text(times, left, capacity)}",
                    file=stream,
                    flush=True,
                )
            write_outputs(out, [rows[i] for i in sorted(rows)], list(factors), meta, plots=False)
    ordered = [rows[i] for i in sorted(rows)]
    mark_pareto(ordered)
    meta["finished"] = _dt.datetime.now().astimezone().isoformat(timespec="seconds")
    meta["load_average_end"] = _load()
    orders = write_outputs(out, ordered, list(factors), meta, plots=True)
    failed = [r for r in ordered if r["status"] != "ok"]
    summary = f"study finished: {len(ordered) - len(failed)} of {len(ordered)} members ok"
    if failed:
        summary += "; not ok: " + ", ".join(f"{r['member']} ({r['status']})" for r in failed)
        if any((out / r["run_dir"]).name.endswith(PARTIAL) for r in failed):
            summary += (
                f"\nmembers that did not finish run again (from their checkpoint where they have one) with: "
                f"sphcore study --resume {out}"
            )
    for o in orders:
        summary += (
            f"\nobserved order {o['order']:.2f} ({_group_label(o['group'])}, dx {o['dx_min']:.4g}-{o['dx_max']:.4g})"
        )
    print(summary + f"\nresults: {out / 'study.md'}, {out / 'study.csv'}", file=stream, flush=True)
    return ordered


def _list_factors(runs: list[dict]) -> dict[str, list]:
    """A list of runs as factors (their keys, each member's values in order) for typed_factors; every run must
    set the same keys."""
    if not isinstance(runs, (list, tuple)) or not runs or not all(isinstance(r, dict) for r in runs):
        raise InputError("runs: give a non-empty list of dicts of parameters, one per member")
    keys = list(runs[0])
    for i, r in enumerate(runs):
        if set(r) != set(keys):
            raise InputError(f"runs[{i}] sets {sorted(r)}, runs[0] {sorted(keys)}: every run sets the same parameters")
    return {k: [r[k] for r in runs] for k in keys}


def _result(fut, runs_dir: Path, m: Member, out: Path) -> dict:
    """The engine's answer for one member; a Dask worker that died twice (KilledWorker) or a task that raised
    becomes a failed row's info."""
    try:
        return fut.result()
    except Exception as exc:
        final, partial = member_folders(runs_dir, m.name)
        folder = final if final.exists() else partial
        why = (
            "its worker died twice while running it (Dask KilledWorker): reported, not retried again"
            if type(exc).__name__ == "KilledWorker"
            else f"the engine could not run it: {type(exc).__name__}: {exc}"
        )
        return {"folder": str(folder.relative_to(out)), "returncode": None, "lost": why}


def check_gpus(gpus: list[str] | None) -> list[str]:
    """The GPUs a study may use: the given ids (each one this process sees) or every visible one."""
    seen = visible_gpus()
    if gpus is None:
        return seen
    gpus = [str(g).strip() for g in gpus]
    bad = [g for g in gpus if g not in seen]
    if bad or not gpus:
        raise InputError(
            f"--gpus {','.join(gpus)}: give ids among the GPUs this machine shows ({','.join(seen) or 'none'})"
        )
    return gpus


def _saved_plan(out: Path) -> dict:
    try:
        return json.loads((out / "study.json").read_text())
    except (OSError, ValueError) as exc:
        raise InputError(f"--resume {out}: no readable study.json there ({exc}); give the folder of a study") from None


def _load() -> list[float] | None:
    """The machine's 1, 5 and 15 minute load averages (other work on it slows the members)."""
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return None


def _git_commit() -> str | None:
    return git_commit()


def _check_out(out: Path, overwrite: bool) -> None:
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out} is a file, not a folder: choose another --out")
    if out.exists() and any(out.iterdir()) and not overwrite:
        raise InputError(
            f"the study folder {out} exists: choose another --out or add --overwrite (members of this "
            f"plan are run again; other files stay)"
        )


def _make_out(out: Path) -> None:
    make_writable_folder(out, "study folder")


def _progress_line(row: dict) -> str:
    s = f"{row['member']}: {row['status']}"
    if math.isfinite(row["metric"]):
        s += f", {row['metric_name']} {row['metric']:.4g}"
    if math.isfinite(row["wall_time_s"]):
        s += f", {row['wall_time_s']:.3g} s"
    if row["error"]:
        s += f" ({row['error'][:200]})"
    return s


# ---- analysis --------------------------------------------------------------------------------------------
def _ok(row: dict) -> bool:
    return row["status"] == "ok" and math.isfinite(row["metric"]) and math.isfinite(row["wall_time_s"])


def mark_pareto(rows: list[dict]) -> None:
    """pareto = True for ok members that no other ok member beats in both wall time and metric."""
    good = [r for r in rows if _ok(r)]
    for r in rows:
        r["pareto"] = _ok(r) and not any(
            o is not r
            and o["wall_time_s"] <= r["wall_time_s"]
            and o["metric"] <= r["metric"]
            and (o["wall_time_s"] < r["wall_time_s"] or o["metric"] < r["metric"])
            for o in good
        )


def observed_orders(rows: list[dict], factor_names: list[str]) -> list[dict]:
    """For each group of ok members that differ only in dx (at least two dx values, positive metric): the
    least-squares slope p of log(metric) against log(dx), i.e. metric ~ C dx^p."""
    if "dx" not in factor_names:
        return []
    others = [f for f in factor_names if f != "dx"]
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        try:
            dx_ok = float(r["dx"]) > 0
        except (TypeError, ValueError):  # a scene file's own dx that is not a number
            dx_ok = False
        if _ok(r) and r["metric"] > 0 and dx_ok:
            groups.setdefault(tuple((f, r[f]) for f in others), []).append(r)
    out = []
    for key, members in groups.items():
        dxs = sorted({float(r["dx"]) for r in members})
        if len(dxs) < 2:
            continue
        x = np.log([float(r["dx"]) for r in members])
        y = np.log([r["metric"] for r in members])
        slope = float(np.polyfit(x, y, 1)[0])
        out.append(
            {
                "group": dict(key),
                "order": slope,
                "dx_min": dxs[0],
                "dx_max": dxs[-1],
                "members": [r["member"] for r in members],
                "points": sorted((float(r["dx"]), r["metric"]) for r in members),
            }
        )
    return out


def _group_label(group: dict) -> str:
    return ", ".join(f"{k}={_fmt_value(v)}" for k, v in group.items()) or "all members"


# ---- outputs ---------------------------------------------------------------------------------------------
def columns(factor_names: list[str]) -> list[str]:
    fixed = [
        "metric_name",
        *NUMBER_COLUMNS,
        "backend",
        "precision",
        "threads",
        "gpu",
        "worker",
        "host",
        "pareto",
        "run_dir",
        "error",
        "parameters",
    ]
    return ["member", "status", *factor_names, *[c for c in fixed if c not in factor_names]]


def _cell(value) -> str:
    if isinstance(value, dict):
        return json.dumps(value, sort_keys=True, default=str)
    if isinstance(value, float):
        return "nan" if not math.isfinite(value) else f"{value:.9g}"
    return str(value)


def csv_text(rows: list[dict], factor_names: list[str]) -> str:
    cols = columns(factor_names)
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(cols)
    for r in rows:
        w.writerow([("yes" if r[c] else "no") if c == "pareto" else _cell(r.get(c, "")) for c in cols])
    return buf.getvalue()


def _md_num(v, fmt: str) -> str:
    return "–" if not isinstance(v, (int, float)) or not math.isfinite(v) else format(v, fmt)


def markdown(rows: list[dict], factor_names: list[str], meta: dict, orders: list[dict], plots: list[str]) -> str:
    m = meta["metric"]
    lines = [
        f"# Study: {Path(meta['case']).name if meta['case'].endswith('.py') else meta['case']}",
        "",
        f"- plan: {meta['plan']}",
        f"- metric: `{m['name']}`, {m['description']} (smaller is better)",
        f"- fixed parameters: {', '.join(f'{k}={_fmt_value(v)}' for k, v in meta['overrides'].items()) or 'none'}",
        f"- machine: {meta['machine']['cpus_total']} CPUs ({meta['machine']['cpus_usable']} for the study: "
        f"$OMP_NUM_THREADS or the CPUs it may use), "
        f"{meta['machine']['processor']}, {meta['machine']['platform']}"
        + (f", GPUs: {', '.join(meta['machine']['gpus'])}" if meta["machine"]["gpus"] else ", no GPU"),
        f"- {meta['jobs']} member(s) at a time, {meta['threads_per_member']} OpenMP thread(s) each",
        f"- started {meta['started']}"
        + (f", finished {meta['finished']}" if meta.get("finished") else " (in progress)")
        + f", sphcore {meta['machine']['sphcore_version']}, commit {meta['git_commit'] or 'unknown'}",
        f"- load average (1, 5, 15 min) at the start: {meta.get('load_average_start')}"
        + (f", at the end: {meta['load_average_end']}" if meta.get("load_average_end") else ""),
        "",
    ]
    head = [
        "member",
        "status",
        *factor_names,
        m["name"],
        "wall s",
        "particle-steps/s",
        "force passes",
        "particles",
        "peak host MiB",
        "solver memory MiB",
        "Pareto",
    ]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [
            r["member"],
            r["status"],
            *[_fmt_value(r[f]) for f in factor_names],
            _md_num(r["metric"], ".4g"),
            _md_num(r["wall_time_s"], ".3g"),
            _md_num(r["particle_steps_per_s"], ".3g"),
            _md_num(r["force_passes"], ".0f"),
            _md_num(r["n_particles"], ".0f"),
            _md_num(r["peak_host_memory_bytes"] / 2**20, ".0f"),
            _md_num(r["memory_peak_bytes"] / 2**20, ".2f"),
            "yes" if r["pareto"] else "",
        ]
        lines.append("| " + " | ".join(cells) + " |")
    lines += [
        "",
        "Wall time: the solver loop (run.json wall_time_s). Peak host memory: the member process's peak "
        "resident set (Python and libraries included). Solver memory: run.json's memory_peak_bytes, every "
        "buffer the solver allocated on its backend, counted at its high-water mark.",
        "",
    ]
    lines += ["## Observed order of convergence", ""]
    if orders:
        for o in orders:
            pts = ", ".join(f"dx {dx:.4g}: {e:.4g}" for dx, e in o["points"])
            lines.append(
                f"- {_group_label(o['group'])}: **p = {o['order']:.2f}** ({m['name']} ~ dx^p, least squares "
                f"over {len(o['points'])} members: {pts})"
            )
    elif "dx" in factor_names:
        lines.append(
            "- none: fewer than two dx values finished with a positive metric in any group of members that "
            "differ only in dx"
        )
    else:
        lines.append("- none: dx is not a factor of this study")
    failed = [r for r in rows if r["status"] != "ok"]
    if failed:
        lines += ["", "## Members that did not finish ok", ""]
        lines += [f"- {r['member']} ({r['status']}): {r['error']}" for r in failed]
    if plots:
        lines += ["", "## Plots", ""] + [f"![{p}]({p})" for p in plots]
    return "\n".join(lines) + "\n"


def plot_error_vs_time(rows: list[dict], factor_names: list[str], metric_name: str, path: Path) -> str | None:
    good = [r for r in rows if _ok(r) and r["metric"] > 0 and r["wall_time_s"] > 0]
    if not good:
        return None
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.5), dpi=110)
    ax.loglog(
        [r["wall_time_s"] for r in good], [r["metric"] for r in good], "o", color="tab:blue", mfc="none", label="member"
    )
    front = sorted((r for r in good if r["pareto"]), key=lambda r: r["wall_time_s"])
    if front:
        ax.loglog(
            [r["wall_time_s"] for r in front],
            [r["metric"] for r in front],
            "s-",
            color="tab:red",
            ms=7,
            mfc="none",
            label="Pareto front",
        )
    for r in good:
        ax.annotate(
            r["member"].split("_")[0],
            (r["wall_time_s"], r["metric"]),
            textcoords="offset points",
            xytext=(4, 4),
            fontsize=7,
        )
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel(metric_name)
    ax.set_title(f"{metric_name} against wall time (labels: member numbers)", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return save_png(fig, path)


def plot_error_vs_dx(orders: list[dict], metric_name: str, path: Path) -> str | None:
    if not orders:
        return None
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.5), dpi=110)
    for k, o in enumerate(orders):
        dx = np.array([p[0] for p in o["points"]])
        e = np.array([p[1] for p in o["points"]])
        ax.loglog(dx, e, "o", color=f"C{k % 10}", label=f"{_group_label(o['group'])}: p = {o['order']:.2f}")
        fit = np.polyfit(np.log(dx), np.log(e), 1)
        xx = np.array([dx.min(), dx.max()])
        ax.loglog(xx, np.exp(np.polyval(fit, np.log(xx))), "--", color=f"C{k % 10}", lw=0.8)
    ax.set_xlabel("dx (m)")
    ax.set_ylabel(metric_name)
    ax.set_title(f"{metric_name} against dx: observed order p ({metric_name} ~ dx^p)", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return save_png(fig, path)


def write_outputs(
    out: Path, rows: list[dict], factor_names: list[str], meta: dict, plots: bool, suffix: str = ""
) -> list[dict]:
    """study.csv, study.md, study.json and (at the end) the plots; returns the observed orders. A suffix
    (rescore: _<metric>) goes before each file's extension."""
    orders = observed_orders(rows, factor_names)
    names = []
    if plots:
        for name, make in (
            ("error_vs_time", lambda p: plot_error_vs_time(rows, factor_names, meta["metric"]["name"], p)),
            ("error_vs_dx", lambda p: plot_error_vs_dx(orders, meta["metric"]["name"], p)),
        ):
            path = out / f"{name}{suffix}.png"
            path.unlink(missing_ok=True)  # a plot from an earlier study in this folder would mislead
            made = make(path)
            if made:
                names.append(made)
    write_text(out / f"study{suffix}.csv", csv_text(rows, factor_names))
    write_text(out / f"study{suffix}.md", markdown(rows, factor_names, meta, orders, names))
    write_json(
        out / f"study{suffix}.json",
        dict(
            meta,
            orders=orders,
            plots=names,
            rows=[
                {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in r.items()} for r in rows
            ],
        ),
    )
    return orders


def rescore(study_dir: str | os.PathLike, metric, stream=None) -> list[dict]:
    """Scores the members of a finished study with another metric, without running anything: writes
    study_<metric>.csv / .md / .json and the plots with that suffix into the study folder; returns the rows.
    Members that did not finish (diverged, stopped, failed) stay as they were."""
    stream = stream or sys.stdout
    study_dir = Path(study_dir)
    try:
        meta = json.loads((study_dir / "study.json").read_text())
    except (OSError, ValueError) as exc:
        raise InputError(f"--rescore {study_dir}: no readable study.json there ({exc}); give a study folder") from None
    metric = resolve_metric(metric, meta["case"])
    factor_names = list(meta["factors"])
    rows = []
    for r in meta.pop("rows"):
        r = {k: (math.nan if k in NUMBER_COLUMNS and v is None else v) for k, v in r.items()}
        r["metric_name"], r["metric"] = metric.name, math.nan
        if r["status"] in ("ok", "metric_failed"):
            r["status"], r["error"] = "ok", ""
            try:
                value = metric(study_dir / r["run_dir"])
                value = float(value) if value is not None else math.nan
                if not math.isfinite(value):
                    raise ValueError(f"returned {value}")
                r["metric"] = value
            except Exception as exc:
                r["status"], r["error"] = "metric_failed", f"metric {metric.name}: {type(exc).__name__}: {exc}"
        rows.append(r)
    mark_pareto(rows)
    meta = dict(
        meta,
        metric={"name": metric.name, "description": metric.description},
        rescored=_dt.datetime.now().astimezone().isoformat(timespec="seconds"),
    )
    for k in ("orders", "plots"):
        meta.pop(k, None)
    suffix = "_" + re.sub(r"[^A-Za-z0-9._+-]", "-", metric.name)
    orders = write_outputs(study_dir, rows, factor_names, meta, plots=True, suffix=suffix)
    for o in orders:
        print(
            f"observed order {o['order']:.2f} ({_group_label(o['group'])}, dx {o['dx_min']:.4g}-{o['dx_max']:.4g})",
            file=stream,
        )
    print(f"results: {study_dir / f'study{suffix}.md'}", file=stream, flush=True)
    return rows


def read_csv(path: str | os.PathLike) -> list[dict[str, str]]:
    """study.csv as a list of dicts of strings (what a user's script would read)."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def list_metrics() -> str:
    return "\n".join(
        f"{m.name:18s} {m.description}" + (f" [{', '.join(m.cases)}]" if m.cases else "") for m in METRICS.values()
    )


__all__ = [
    "run_study",
    "rescore",
    "configurations",
    "describe_plan",
    "parse_factors",
    "observed_orders",
    "read_csv",
    "list_metrics",
    "Member",
]
