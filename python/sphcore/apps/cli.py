# SPDX-License-Identifier: BSD-3-Clause
"""The `sphcore` command (CONTRACT.md): run, info, study, calibrate-friction. Exit codes: 0 finished, 2 bad input
(one paragraph, no traceback, nothing written), 3 diverged, 1 anything else (a calibration that did not converge:
its folder and last line say why)."""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import sys
import time
import warnings
from pathlib import Path

from .. import _core
from ..cases import case_names
from ..cases.loader import load_scene
from ..engine.backends import check_backend, planned_bytes, planned_particles
from ..engine.layout import parse_boxes
from ..engine.solver import make_solver
from ..model.effect_sets import cache_listing
from ..model.errors import DivergedError, InputError, OutputError
from ..model.parameters import parse_overrides
from ..run.runner import resume_run, run_scene
from ..support.atomic import make_writable_folder
from .calibrate import calibrate_friction, sweep_friction
from .engines import ENGINES
from .probe import probe, read_gauges
from .study import list_metrics, parse_factors, rescore, run_study


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="sphcore", description="Weakly compressible SPH for hydraulic engineering.")
    sub = ap.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a built-in case or a scene file")
    run.add_argument("case", nargs="?", help="built-in case name (see `sphcore info`) or path of a Python scene file")
    run.add_argument(
        "--resume",
        metavar="DIR",
        help="continue the run in DIR from its checkpoint.h5 (only --set t_end=T may change, to extend it)",
    )
    run.add_argument("--out", help="output folder (default runs/CASE-YYYYmmdd-HHMMSS)")
    run.add_argument("--backend", choices=("omp", "cuda"), help="default omp (a resumed run keeps its own)")
    run.add_argument("--precision", choices=("float", "double"), help="default double (a resumed run keeps its own)")
    run.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a case parameter")
    run.add_argument("--overwrite", action="store_true", help="write into an existing --out folder")
    run.add_argument("--quiet", action="store_true", help="no progress output")
    run.add_argument(
        "--domains",
        type=int,
        metavar="N",
        help="split the run into N slab domains in this process "
        "(docs/decomposition.md; the result is the undivided run's)",
    )
    run.add_argument(
        "--boxes",
        metavar="NXxNY[xNZ]",
        help="cut boxes instead of slabs, e.g. 2x2 (4 domains; with --mpi as many ranks)",
    )
    run.add_argument(
        "--mpi",
        action="store_true",
        help="one slab domain per MPI rank: launch as `mpirun -n N python -m sphcore run CASE --mpi` (needs mpi4py)",
    )
    info = sub.add_parser("info", help="what this build contains; with a case, its size and cost")
    info.add_argument("case", nargs="?")
    info.add_argument("--set", action="append", metavar="KEY=VALUE")
    info.add_argument(
        "--measure",
        choices=("omp", "cuda"),
        help="time a few steps on this backend to estimate the run time from a measured rate",
    )
    study = sub.add_parser(
        "study", help="accuracy against cost: run a case under several configurations (docs/accuracy-cost.md)"
    )
    study.add_argument("case", nargs="?", help="built-in case name or path of a Python scene file")
    plan = study.add_mutually_exclusive_group()
    plan.add_argument(
        "--grid", nargs="+", metavar="KEY=V1,V2", help="full factorial of these factors (prod of the value counts runs)"
    )
    plan.add_argument(
        "--oat",
        nargs="+",
        metavar="KEY=V1,V2",
        help="one factor at a time around the baseline (the first values): 1 + sum(count - 1) runs",
    )
    study.add_argument("--metric", help="built-in metric (see --list-metrics; default: the case's)")
    study.add_argument(
        "--metric-file",
        metavar="PATH.py:FUNCTION",
        help="your own metric: a function of the run folder returning an error",
    )
    study.add_argument("--set", action="append", metavar="KEY=VALUE", help="fixed parameter of every member")
    study.add_argument("--out", help="study folder (default studies/CASE-YYYYmmdd-HHMMSS)")
    study.add_argument("--jobs", type=int, help="members at once (default 1 on omp, one per GPU on cuda)")
    study.add_argument("--backend", choices=("omp", "cuda"), default="omp")
    study.add_argument("--precision", choices=("float", "double"), default="double")
    study.add_argument("--timeout", type=float, metavar="S", help="kill a member after S seconds (failed)")
    study.add_argument("--snapshots", action="store_true", help="keep the members' particle snapshots (off)")
    study.add_argument("--overwrite", action="store_true", help="write into an existing study folder")
    study.add_argument("--dry-run", action="store_true", help="print the plan and stop")
    study.add_argument("--list-metrics", action="store_true", help="list the built-in metrics and stop")
    study.add_argument(
        "--rescore",
        metavar="DIR",
        help="score the members of the study in DIR with --metric or --metric-file, running nothing",
    )
    study.add_argument("--quiet", action="store_true", help="no line per finished member")
    study.add_argument(
        "--resume", metavar="DIR", help="run the members of the study in DIR that did not finish (its own plan)"
    )
    add_engine_options(study)
    cal = sub.add_parser(
        "calibrate-friction",
        help="find the wall friction C_rough that gives Manning's n in a straight channel (docs/friction.md)",
    )
    cal.add_argument("--n", type=float, required=True, dest="manning_n", help="target Manning n (s/m^(1/3))")
    cal.add_argument("--q", type=float, dest="unit_discharge", help="unit discharge q (m^2/s)")
    cal.add_argument("--slope", type=float, required=True, help="bed slope S0")
    cal.add_argument(
        "--width",
        type=float,
        metavar="B",
        help="a rectangular channel B m wide with side walls (friction-channel-3d; q = Q / B); default: a wide 2D one",
    )
    cal.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="a parameter of the channel (dx, h_over_dx, wall_dx_over_dx, ...)",
    )
    cal.add_argument("--out", help="calibration folder (default calibrations/friction-YYYYmmdd-HHMMSS)")
    cal.add_argument("--jobs", type=int, default=1, help="members at once (default 1)")
    cal.add_argument("--backend", choices=("omp", "cuda"), default="omp")
    cal.add_argument("--precision", choices=("float", "double"), default="double")
    cal.add_argument("--tol", type=float, default=0.05, help="largest |mean acceleration / (g S0)| accepted (0.05)")
    cal.add_argument("--max-members", type=int, default=12, help="most members the search may run (12)")
    cal.add_argument("--timeout", type=float, metavar="S", help="kill a member after S seconds (failed)")
    cal.add_argument(
        "--verify", type=float, metavar="Q2", help="also run the calibrated C_rough at unit discharge Q2 (no re-tuning)"
    )
    cal.add_argument(
        "--sweep-q",
        metavar="Q1,Q2,...",
        help="calibrate at each of these unit discharges (C_rough against q at fixed n and dx): sweep.csv, sweep.png",
    )
    cal.add_argument(
        "--confirm", type=float, default=0.0, metavar="T", help="also run the calibrated channel for T s (steady state)"
    )
    cal.add_argument("--overwrite", action="store_true", help="write into an existing folder")
    add_engine_options(cal)
    pr = sub.add_parser(
        "probe",
        help="gauges on a finished run: levels, velocities, pressures, discharges and forces from its snapshots "
        "(docs/gauges.md)",
    )
    pr.add_argument("run_dir", help="the run's folder (with run.json and particles/)")
    pr.add_argument(
        "--gauges",
        metavar="FILE.json",
        help='a list of gauges, e.g. [{"type": "level", "name": "g1", "point": [0.5]}] (default: the scene\'s own)',
    )
    pr.add_argument("--out", help="where probe.csv, envelope.csv and the plots go (default RUN_DIR/probe)")
    pr.add_argument("--scene", help="the scene file of a run made from one, when run.json does not name it")
    pr.add_argument("--no-plots", action="store_true", help="write the CSV files only")
    return ap


def _bad_input(message: str) -> int:
    print(f"sphcore: error: {message}", file=sys.stderr)
    return 2


def _cmd_resume(args) -> int:
    overrides = parse_overrides(args.set)
    other = sorted(set(overrides) - {"t_end"})
    if other:
        raise InputError(
            f"--resume continues a run with its own parameters; only t_end can change (to extend it), "
            f"not {', '.join(other)}: start a new run with another --out to change them"
        )
    t_end = None
    if "t_end" in overrides:
        try:
            t_end = float(overrides["t_end"])
        except ValueError:
            raise InputError(f"--set t_end={overrides['t_end']}: expected a number of seconds") from None
    case = str(Path(args.case).resolve()) if args.case and args.case.endswith(".py") else args.case
    record = resume_run(
        args.resume,
        t_end=t_end,
        progress=not args.quiet,
        case=case,
        backend=args.backend,
        precision=args.precision,
        domains=args.domains,
        mpi=args.mpi,
        boxes=_boxes(args),
    )
    if _is_root(args):
        _print_summary(record, Path(args.resume))
    return 0


def _print_summary(record: dict, out: Path) -> None:
    summary = (
        f"{record['case']}: {record['steps']} steps to t = {record['t_end_s']:.4g} s in "
        f"{record['wall_time_s']:.1f} s ({record['particle_steps_per_s']:.3g} particle-steps/s); "
        f"output in {out}"
    )
    front = record.get("validation", {}).get("front")
    if front and front["rms_rel_error"] is not None:
        unshifted = front.get("rms_rel_error_unshifted")
        summary += (
            f"\nfront vs {front['reference']}: RMS error {front['rms_rel_error'] * 100:.1f} % after a shift "
            f"dT = {front['shift_T']:+.3f}"
            + (
                f" ({unshifted * 100:.1f} % unshifted)"
                if unshifted is not None
                else " (unshifted: too few of the experiment's points inside the run)"
            )
        )
    print(summary)


def _boxes(args):
    """--domains, --boxes and --mpi checked together (a new run and a resumed one alike); the boxes, or None."""
    if args.domains is not None and args.domains < 1:
        raise InputError(f"--domains {args.domains}: give at least 1")
    if args.domains is not None and args.mpi:
        raise InputError("--domains and --mpi: give one (under mpirun, --mpi makes one domain per rank)")
    boxes = parse_boxes(args.boxes) if args.boxes else None
    if boxes is not None and args.domains is not None and args.domains != int(math.prod(boxes)):
        raise InputError(
            f"--boxes {args.boxes} makes {math.prod(boxes)} domains, --domains says {args.domains}: give one of them"
        )
    return boxes


def _is_root(args) -> bool:
    if not args.mpi:
        return True
    from mpi4py import MPI

    return MPI.COMM_WORLD.Get_rank() == 0


def _on_root(args, action):
    """action() on the first MPI rank only (the others get its result, or its InputError), or here without --mpi."""
    if not args.mpi:
        return action()
    try:
        from mpi4py import MPI
    except ImportError:
        raise InputError(
            "--mpi needs mpi4py (pip install mpi4py, with an MPI such as Open MPI) and a launch under mpirun"
        ) from None
    comm = MPI.COMM_WORLD
    result = None
    if comm.Get_rank() == 0:
        try:
            result = ("ok", action())
        except InputError as e:
            result = ("error", str(e))
    result = comm.bcast(result, root=0)
    if result[0] == "error":
        raise InputError(result[1])
    return result[1]


def _cmd_run(args) -> int:
    if args.resume:
        return _cmd_resume(args)
    if not args.case:
        raise InputError(
            "sphcore run needs a CASE (a built-in case, see `sphcore info`, or a scene file), or --resume DIR"
        )
    args.backend = args.backend or "omp"
    args.precision = args.precision or "double"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scene = load_scene(args.case, parse_overrides(args.set))
    for w in caught:
        print(f"sphcore: warning: {w.message}", file=sys.stderr)
    check_backend(args.backend, args.precision)
    boxes = _boxes(args)

    def prepare_folder():
        if args.out:
            out = Path(args.out)
        else:
            stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
            out = Path("runs") / f"{Path(args.case).stem if args.case.endswith('.py') else args.case}-{stamp}"
        if out.exists() and not out.is_dir():
            raise InputError(f"--out {out} is a file, not a folder: choose another --out")
        if out.exists() and not args.overwrite:
            hint = f", or continue it with --resume {out}" if (out / "checkpoint.h5").exists() else ""
            raise InputError(f"the output folder {out} exists: choose another --out or add --overwrite{hint}")
        created = [d for d in (out, *out.parents) if not d.exists()]  # what mkdir makes, innermost first
        make_writable_folder(out)
        return out, created

    out, created = _on_root(args, prepare_folder)  # over MPI: one folder, made by the first rank
    source = str(Path(args.case).resolve()) if args.case.endswith(".py") else args.case
    try:
        record = run_scene(
            scene,
            out,
            backend=args.backend,
            precision=args.precision,
            progress=not args.quiet,
            source=source,
            domains=args.domains,
            mpi=args.mpi,
            boxes=boxes,
        )
    except InputError:  # the C++ core refused the scene before it ran: leave no empty folders behind
        for d in created if _is_root(args) else []:
            if not d.is_dir() or any(d.iterdir()):
                break
            d.rmdir()
        raise
    if _is_root(args):
        _print_summary(record, out)
    return 0


def _cmd_info(args) -> int:
    info = _core.build_info()
    if not args.case:
        # the sets built on demand for this build (engine/effect_sets.py), beside the compiled ones
        cache = cache_listing()
        compiled = [n for n in info["effect_sets"] if n not in cache["sets"]]
        print(json.dumps(dict(info, effect_sets=compiled, effect_sets_cached=cache, cases=case_names()), indent=2))
        return 0

    scene = load_scene(args.case, parse_overrides(args.set))
    t_end = scene.params["t_end"]
    # inlets add particles: the most the run can hold is the start plus all that comes in by t_end
    n, n_inflow = planned_particles(scene)
    dt = scene.estimated_dt()
    steps = t_end / dt

    def plan_bytes(precision: str) -> int:
        return planned_bytes(scene, "omp", precision, n)

    out = {
        "case": scene.case,
        "n_fluid": len(scene.fluid),
        "n_wall": len(scene.walls),
        "n_inflow_by_t_end": n_inflow,
        "sound_speed_m_s": scene.sound_speed,
        "h_m": scene.h,
        "estimated_dt_s": dt,
        "estimated_steps": int(steps),
        # the buffers the solver will allocate for these particles, from the same sizes as its allocations
        # (memory_plan; a run records what it counted as memory_peak_bytes): store, grid, effects, scratch
        "estimated_memory_MiB": {p: round(plan_bytes(p) / 2**20, 3) for p in ("float", "double")},
        "estimated_bytes_per_particle": {p: round(plan_bytes(p) / max(n, 1), 1) for p in ("float", "double")},
        "estimated_run_time_s_at_1e7_particle_steps_per_s": n * steps / 1e7,
        "parameters": scene.params,
    }
    if args.measure:
        out["measured"] = _measure(scene, args.measure, n * steps)
    print(json.dumps(out, indent=2))
    return 0


def _measure(scene, backend: str, particle_steps: float) -> dict:
    """Particle-steps per second of a few steps of the case on a backend, and the run time it implies."""

    solver = make_solver(scene, backend, "double")
    solver.advance(1e30, 2)  # first steps pay for allocation and first-touch
    start = time.perf_counter()
    steps = solver.advance(1e30, 5)
    wall = time.perf_counter() - start
    rate = steps * solver.size / wall if wall > 0 else 0.0
    return {
        "backend": backend,
        "precision": "double",
        "steps_timed": int(steps),
        "particle_steps_per_s": rate,
        "estimated_run_time_s": particle_steps / rate if rate > 0 else None,
    }


def add_engine_options(p) -> None:
    """Where the members of a study or a calibration run (sphcore.apps.engines, docs/ensembles.md)."""
    p.add_argument(
        "--engine",
        choices=ENGINES,
        default="auto",
        help="where members run: dask (Dask distributed), local (processes here); auto: dask if installed and "
        "more than one member runs at once",
    )
    p.add_argument(
        "--scheduler", metavar="ADDRESS", help="a running Dask scheduler: tcp://host:8786 or its --scheduler-file JSON"
    )
    p.add_argument(
        "--workers-per-gpu", type=int, default=1, metavar="K", help="members sharing each GPU of a local Dask cluster"
    )
    p.add_argument("--gpus", metavar="IDS", help="the GPUs CUDA members may use, e.g. 0,1 (default: every visible)")


def _engine_args(args) -> dict:
    gpus = [g for g in args.gpus.split(",") if g.strip()] if args.gpus else None
    return dict(engine=args.engine, scheduler=args.scheduler, workers_per_gpu=args.workers_per_gpu, gpus=gpus)


def _cmd_study(args) -> int:
    if args.list_metrics:
        print(list_metrics())
        return 0
    if args.metric and args.metric_file:
        raise InputError("give --metric NAME or --metric-file PATH.py:FUNCTION, not both")
    if args.rescore:
        if not (args.metric or args.metric_file):
            raise InputError("--rescore DIR needs the metric to score with: --metric NAME or --metric-file PATH.py:F")
        rescore(args.rescore, args.metric_file or args.metric)
        return 0
    if args.resume:
        if args.case or args.grid or args.oat:
            raise InputError("--resume DIR runs the plan saved in DIR: drop the case and its factors")
        rows = run_study(
            None,
            metric=args.metric_file or args.metric,
            out=args.resume,
            jobs=args.jobs,
            timeout=args.timeout,
            progress=not args.quiet,
            resume=True,
            **_engine_args(args),
        )
        return 0 if all(r["status"] == "ok" for r in rows) else 1
    if not args.case:
        raise InputError(
            "sphcore study needs a CASE (a built-in case, see `sphcore info`, or a scene file) and "
            "factors: --grid KEY=V1,V2 ... or --oat KEY=V1,V2 ..."
        )
    mode = "oat" if args.oat else "grid"
    factors = parse_factors(args.oat or args.grid)
    run_study(
        args.case,
        factors,
        mode=mode,
        metric=args.metric_file or args.metric,
        out=args.out,
        jobs=args.jobs,
        overrides=parse_overrides(args.set),
        backend=args.backend,
        precision=args.precision,
        timeout=args.timeout,
        snapshots=args.snapshots,
        overwrite=args.overwrite,
        progress=not args.quiet,
        dry_run=args.dry_run,
        **_engine_args(args),
    )
    return 0


def _cmd_calibrate(args) -> int:
    common = dict(
        overrides=parse_overrides(args.set),
        backend=args.backend,
        precision=args.precision,
        jobs=args.jobs,
        tol=args.tol,
        max_members=args.max_members,
        timeout=args.timeout,
        overwrite=args.overwrite,
        width=args.width,
        **_engine_args(args),
    )
    if args.sweep_q:
        try:
            qs = [float(v) for v in args.sweep_q.split(",") if v.strip()]
        except ValueError:
            raise InputError(
                f"--sweep-q {args.sweep_q}: give unit discharges separated by commas, e.g. 0.5,1,2"
            ) from None
        sweep_friction(args.manning_n, qs, args.slope, out=args.out, **common)
        return 0
    if args.unit_discharge is None:
        raise InputError("calibrate-friction needs the unit discharge: --q Q (m^2/s), or --sweep-q Q1,Q2,...")
    result = calibrate_friction(
        args.manning_n,
        args.unit_discharge,
        args.slope,
        out=args.out,
        verify_discharge=args.verify,
        confirm_time=args.confirm,
        **common,
    )
    return 0 if result["c_rough"] is not None else 1


def _cmd_probe(args) -> int:
    gauges = read_gauges(Path(args.gauges)) if args.gauges else None
    result = probe(Path(args.run_dir), gauges, Path(args.out) if args.out else None, args.scene, not args.no_plots)
    n = len(result["t_s"])
    print(
        f"probe: {len(result['columns'])} columns at {n} snapshots (t = {result['t_s'][0]:.4g} ... "
        f"{result['t_s'][-1]:.4g} s) in {result['out']}: probe.csv, envelope.csv"
        + ("" if args.no_plots else ", probe.png")
    )
    return 0


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "run":
            return _cmd_run(args)
        if args.command == "study":
            return _cmd_study(args)
        if args.command == "calibrate-friction":
            return _cmd_calibrate(args)
        if args.command == "probe":
            return _cmd_probe(args)
        return _cmd_info(args)
    except InputError as exc:
        return _bad_input(str(exc))
    except DivergedError as exc:
        word = "stopped" if "monitor" in exc.diagnosis else "diverged"
        print(f"sphcore: {word}: {exc}", file=sys.stderr)
        return 3
    except OutputError as exc:  # a full disk, a file-size limit, a read-only folder: where the run stands
        print(f"sphcore: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("sphcore: interrupted", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
