# SPDX-License-Identifier: BSD-3-Clause
"""The wall friction C_rough calibrated against Manning: `sphcore calibrate-friction` (issue 26,
docs/friction.md).

The objective: the mean acceleration along the bed, over g S0, of the periodic channel `friction-channel-2d` (a
wide channel) or, given a width b, `friction-channel-3d` (a rectangular channel with side walls, Manning's law for
the finite width) started at Manning's uniform flow for the target n (its depth and velocity; cases/friction_channel.py), fitted
after the start-up. It is 0 where the wall's drag at Manning's flow balances gravity's pull, positive for too
little friction, negative for too much. Why this one and not the steady depth: a channel reaches uniform flow
from rest in about V / (g S0) of simulated time (160 s at S0 = 0.1 %), the acceleration is read in about a
second; and a periodic channel's depth is fixed by its volume, so its steady state is read as a velocity, which
`--confirm` does once for the calibrated value. Why periodic: uniform flow without an inlet's or an outlet's
disturbance, at the cost of a few bed lengths (the case refuses Froude numbers above 1.5, where a wide periodic
channel grows roll waves).

The search, in log C_rough, every member a run of the study runner (apps/study.py: its own process, several at
once with jobs > 1): C_rough = 0 first (if even the frictionless wall is too rough, no C_rough reaches the target
n and the search stops saying so), then the force balance's first guess rho g R S0 = (the first row's drag per
wetted area), C_0 = g R S0 r0 / (dx V^2) (R the hydraulic radius: y in the wide channel), then steps of x4 until the objective changes sign, then regula falsi (Illinois) in
log C_rough until |objective| <= tol or the members run out. A member that fails (diverges, a monitor stops it,
no acceleration can be fitted) is reported, and the search stops with what it has. The depth error the
objective implies: the drag of the first row grows as V^2 = q^2 / y^2, so at fixed q a residual f moves the
uniform depth by (1 - f)^(-1/3) - 1 (1.7 % for f = 0.05).

Outputs in the calibration folder: calibration.json (the calibrated C_rough, the conditions it holds for: effect
set, dx, h/dx, wall spacing, n, q, S0; the members, the residual, the implied depth error, and --verify's and
--confirm's results), members.csv (one row per member), objective.png (objective against C_rough), and the
members' runs under rounds/.
"""

from __future__ import annotations

import csv
import datetime as _dt
import io
import json
import math
import sys
from pathlib import Path

import numpy as np

from ..cases.friction_channel import G, manning_normal_depth
from ..cases.loader import load_scene
from ..model.errors import InputError
from ..model.scene import effect_set_name
from ..run.runner import git_commit
from ..support.atomic import make_writable_folder, write_json, write_text
from ..support.plots import pyplot, save_png
from .engines import open_engine, plan_engine
from .metrics import Metric
from .study import check_gpus, run_study

CASE = "friction-channel-2d"
CASE_3D = "friction-channel-3d"


def channel_case(width: float | None) -> str:
    """The calibration channel: the wide 2D one, or the 3D one with side walls b = width apart."""
    return CASE if width is None else CASE_3D


def _objective_metric() -> Metric:
    def metric(run_dir: Path) -> float | None:
        value = _objective(run_dir)
        return None if value is None else abs(value)

    return Metric("friction-acceleration", metric, "|mean acceleration along the bed| over g S0", (CASE, CASE_3D))


def _objective(run_dir: Path) -> float | None:
    record = json.loads((Path(run_dir) / "run.json").read_text())
    value = (record.get("validation") or {}).get("accel_over_gS0")
    return None if value is None else float(value)


def _finite(value) -> float | None:
    try:
        value = float(value)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def implied_depth_error(objective: float) -> float:
    """The uniform depth's relative error that a residual objective f implies at fixed q: (1 - f)^(-1/3) - 1."""
    return (1.0 - objective) ** (-1.0 / 3.0) - 1.0 if objective < 1.0 else math.inf


def first_guess(conditions: dict) -> float:
    """The force balance rho g R S0 = (the first row's drag per wetted area, rho dx C V^2 / r0): C = g R S0 r0 /
    (dx V^2), at Manning's depth and velocity (R = y in the wide channel, b y / (b + 2 y) with side walls)."""
    dx = conditions["dx"]
    y, b = conditions["depth_m"], conditions.get("width_m")
    y = y if b is None else b * y / (b + 2 * y)
    V = conditions["manning_velocity_m_s"]
    r0 = conditions["lj_r0_over_dx"] * dx
    return G * y * math.sin(math.atan(conditions["slope"])) * r0 / (dx * V * V)


class _Search:
    """The members run so far and the bracket they give."""

    def __init__(self, out: Path, overrides: dict, backend: str, precision: str, jobs: int, timeout, stream, engine):
        self.out, self.overrides, self.backend, self.precision = out, overrides, backend, precision
        self.jobs, self.timeout, self.stream, self.engine = jobs, timeout, stream, engine
        self.members: list[dict] = []
        self.rounds = 0

    def run(self, values: list[float], extra: dict | None = None, tag: str = "round") -> list[dict]:
        """Runs one round of members (one per value, side by side up to jobs), returns their rows."""
        self.rounds += 1
        folder = self.out / "rounds" / f"{tag}{self.rounds:02d}"
        rows = run_study(
            channel_case(self.overrides.get("width")),
            {"c_rough": [float(v) for v in values]},
            mode="grid",
            metric=_objective_metric(),
            out=folder,
            jobs=min(self.jobs, len(values)),
            overrides=dict(self.overrides, **(extra or {})),
            backend=self.backend,
            precision=self.precision,
            timeout=self.timeout,
            progress=False,
            overwrite=True,
            stream=io.StringIO(),
            engine=self.engine,
        )
        out = []
        for row in rows:
            run_dir = folder / row["run_dir"]
            value = None
            if row["status"] == "ok":
                try:
                    value = _objective(run_dir)
                except (OSError, ValueError):
                    value = None
            member = {
                "member": len(self.members) + len(out),
                "c_rough": float(row["c_rough"]),
                "objective": value,
                "status": row["status"] if value is not None or row["status"] != "ok" else "no_objective",
                "error": row.get("error", "") or ("" if value is not None else "no acceleration could be fitted"),
                "wall_time_s": _finite(row.get("wall_time_s")),
                "run_dir": str(run_dir.relative_to(self.out)),
            }
            out.append(member)
            good = f"objective {value:+.4f}" if value is not None else f"{member['status']}: {member['error']}"
            print(f"  member {member['member']}: C_rough = {member['c_rough']:.6g}: {good}", file=self.stream)
        self.members.extend(out)
        return out


def calibrate_friction(
    manning_n: float,
    unit_discharge: float,
    slope: float,
    out: str | Path | None = None,
    overrides: dict | None = None,
    backend: str = "omp",
    precision: str = "double",
    jobs: int = 1,
    tol: float = 0.05,
    max_members: int = 12,
    timeout: float | None = None,
    verify_discharge: float | None = None,
    confirm_time: float = 0.0,
    overwrite: bool = False,
    stream=None,
    engine: str = "auto",
    scheduler: str | None = None,
    workers_per_gpu: int = 1,
    gpus: list[str] | None = None,
    width: float | None = None,
) -> dict:
    """Calibrates C_rough for Manning's n at unit discharge q and slope S0 (module docstring), in the wide 2D
    channel or, with `width` (m), in the 3D one with side walls (q = Q / width); `overrides`: the
    channel's other parameters (dx, h_over_dx, wall_dx_over_dx, viscosity, t_end, ...). Returns calibration.json's
    content. verify_discharge: also run the calibrated C_rough at this q and report its objective (no re-tuning).
    confirm_time > 0: also run the calibrated channel for this long and report its mean velocity over the last
    third against Manning's (the steady state's check). engine, scheduler, workers_per_gpu: where the members run
    (sphcore.apps.engines; one engine for all the rounds); gpus: the GPUs its CUDA members may use. Raises InputError for bad input, before running."""
    stream = stream or sys.stdout
    overrides = dict(overrides or {})
    for key in ("c_rough", "manning_n", "unit_discharge", "slope", "width"):
        if key in overrides:
            raise InputError(f"calibrate-friction sets {key} itself: give it as its own option, not as --set")
    if not (0 < tol < 1):
        raise InputError(f"--tol {tol}: give the largest |objective| accepted, between 0 and 1 (e.g. 0.05)")
    if not (isinstance(max_members, int) and max_members >= 3):
        raise InputError(f"--max-members {max_members}: give at least 3 (C_rough = 0, the first guess, a bracket)")
    if not (isinstance(jobs, int) and jobs >= 1):
        raise InputError(f"--jobs {jobs}: give a whole number of members to run at once, at least 1")
    gpus = check_gpus(gpus) if backend == "cuda" else []
    engine, at_once, threads = plan_engine(engine, scheduler, jobs, gpus, workers_per_gpu, backend == "cuda", jobs)
    target = dict(overrides, manning_n=manning_n, unit_discharge=unit_discharge, slope=slope)
    if width is not None:
        target["width"] = width
    case = channel_case(width)
    scene = load_scene(case, dict(target, c_rough=0.0))  # checks every parameter and the flow (Froude)
    p = scene.params
    conditions = {
        "case": case,
        "manning_n": manning_n,
        "unit_discharge": unit_discharge,
        "slope": slope,
        "width_m": scene.data.get("width_m"),
        "normal_depth_m": manning_normal_depth(unit_discharge, manning_n, slope, scene.data.get("width_m")),
        "depth_m": scene.data["depth_m"],
        "manning_velocity_m_s": scene.data["manning_velocity_m_s"],
        "froude": scene.data["froude"],
        "dx": p["dx"],
        "h_over_dx": p["h_over_dx"],
        "wall_dx_over_dx": p["wall_dx_over_dx"],
        "lj_r0_over_dx": p["lj_r0_over_dx"],
        "kernel": p["kernel"],
        "viscosity": scene.viscosity,
        "density_treatment": scene.density_treatment,
        "effect_set": effect_set_name(p["kernel"], scene.viscosity, "lj_friction", scene.diffusion),
        "backend": backend,
        "precision": precision,
        "window_s": [p["accel_window_start"], p["t_end"]],
    }
    if verify_discharge is not None:
        load_scene(case, dict(target, unit_discharge=verify_discharge, c_rough=0.0))  # a bad q fails now
    if out is None:
        out = Path("calibrations") / f"friction-{_dt.datetime.now().strftime('%Y%m%d-%H%M%S')}"
    out = Path(out)
    if out.exists() and any(out.iterdir()) and not overwrite:
        raise InputError(f"{out} exists and is not empty: choose another --out or pass --overwrite")
    make_writable_folder(out)
    print(
        f"calibrate-friction: n = {manning_n:g}, q = {unit_discharge:g} m^2/s, S0 = {slope:g}: Manning's depth "
        f"{conditions['normal_depth_m']:.4g} m (start {conditions['depth_m']:.4g} m, V = "
        f"{conditions['manning_velocity_m_s']:.4g} m/s, F = {conditions['froude']:.2f}); {conditions['effect_set']}, "
        f"dx = {p['dx']:g} m; output in {out}",
        file=stream,
        flush=True,
    )
    with open_engine(engine, scheduler, at_once, threads, gpus, workers_per_gpu) as eng:
        print(f"calibrate-friction: members on {eng.describe()}", file=stream, flush=True)
        search = _Search(out, target, backend, precision, jobs, timeout, stream, eng)
        result = {"conditions": conditions, "tolerance": tol, "max_members": max_members, "git_commit": git_commit()}
        c_rough, message = _search(search, conditions, tol, max_members)
        result.update(c_rough=c_rough, message=message, converged=c_rough is not None and "converged" in message)
        best = _best(search.members)
        if best is not None:
            result["residual"] = best["objective"]
            result["depth_error_implied"] = implied_depth_error(best["objective"])
        result["members"] = search.members
        if c_rough is not None and verify_discharge is not None:
            row = search.run([c_rough], {"unit_discharge": verify_discharge}, tag="verify")[0]
            result["verify"] = {
                "unit_discharge": verify_discharge,
                "objective": row["objective"],
                "depth_error_implied": implied_depth_error(row["objective"]) if row["objective"] is not None else None,
                "status": row["status"],
            }
        if c_rough is not None and confirm_time > 0:
            result["confirm"] = _confirm(search, c_rough, confirm_time, conditions)
    _write(out, result)
    print(f"calibrate-friction: {message}", file=stream, flush=True)
    return result


def _best(members: list[dict]) -> dict | None:
    good = [m for m in members if m["objective"] is not None]
    return min(good, key=lambda m: abs(m["objective"])) if good else None


def _search(search: _Search, conditions: dict, tol: float, max_members: int) -> tuple[float | None, str]:
    """The bracketing and regula falsi of the module docstring; returns (C_rough or None, message)."""

    def failed(rows):
        bad = [m for m in rows if m["objective"] is None]
        if bad:
            m = bad[0]
            return (
                f"member {m['member']} (C_rough = {m['c_rough']:.6g}) {m['status']}: {m['error']}; the search stops "
                f"here ({m['run_dir']} holds its run)"
            )
        return None

    zero = search.run([0.0])[0]
    if failed([zero]):
        return None, failed([zero])
    if abs(zero["objective"]) <= tol:
        return 0.0, f"converged: the frictionless wall already matches n (objective {zero['objective']:+.4f})"
    if zero["objective"] < 0:
        return None, (
            f"no C_rough reaches n = {conditions['manning_n']:g}: even without friction (C_rough = 0) the channel "
            f"decelerates (objective {zero['objective']:+.4f}), so its walls are rougher than n at this dx and wall "
            f"spacing; give a larger n, or a smoother wall (a smaller wall_dx_over_dx) or another dx"
        )
    lo = (0.0, zero["objective"])  # objective > 0: too little friction
    hi = None
    guess = first_guess(conditions)
    values = (
        [guess]
        if search.jobs == 1
        else [guess * 4.0**k for k in range(-(search.jobs // 2), search.jobs - search.jobs // 2)]
    )
    while len(search.members) + len(values) <= max_members:
        rows = search.run(values)
        if failed(rows):
            return None, failed(rows)
        for m in rows:
            if abs(m["objective"]) <= tol:
                return m["c_rough"], _converged(m, search)
            if m["objective"] > 0 and m["c_rough"] > lo[0]:
                lo = (m["c_rough"], m["objective"])
            if m["objective"] < 0 and (hi is None or m["c_rough"] < hi[0]):
                hi = (m["c_rough"], m["objective"])
        if hi is not None and lo[0] < hi[0]:
            break
        values = [max(m["c_rough"] for m in rows) * 4.0]
    else:
        return None, (
            f"no sign change of the objective up to C_rough = {max(m['c_rough'] for m in search.members):.6g} in "
            f"{len(search.members)} members: raise --max-members, or check the channel (members.csv)"
        )
    if hi is None:
        return None, f"the members ran out ({max_members}) before the objective changed sign (members.csv)"
    side = 0
    while len(search.members) < max_members:
        # regula falsi in log C_rough; from the frictionless end, in C_rough itself
        if lo[0] > 0:
            a, b = math.log(lo[0]), math.log(hi[0])
            x = b - hi[1] * (b - a) / (hi[1] - lo[1])
            c = math.exp(x)
        else:
            c = hi[0] * lo[1] / (lo[1] - hi[1])
            c = min(max(c, hi[0] / 64), hi[0] / 2)
        m = search.run([c])[0]
        if failed([m]):
            return None, failed([m])
        if abs(m["objective"]) <= tol:
            return m["c_rough"], _converged(m, search)
        if m["objective"] > 0:
            lo = (c, m["objective"])
            if side == +1:
                hi = (hi[0], hi[1] / 2)  # Illinois: the end kept twice is halved
            side = +1
        else:
            hi = (c, m["objective"])
            if side == -1:
                lo = (lo[0], lo[1] / 2)
            side = -1
        if lo[0] > 0 and hi[0] / lo[0] < 1.01:
            return m["c_rough"], (
                f"the bracket closed to 1 % of C_rough (= {m['c_rough']:.6g}) with objective {m['objective']:+.4f}, "
                f"above the tolerance {tol:g}: the objective is noisier than the tolerance (members.csv)"
            )
    best = _best(search.members)
    return None, (
        f"not converged in {max_members} members: the best, C_rough = {best['c_rough']:.6g}, has objective "
        f"{best['objective']:+.4f} (tolerance {tol:g}); raise --max-members (members.csv)"
    )


def _converged(m: dict, search: _Search) -> str:
    return (
        f"converged: C_rough = {m['c_rough']:.6g} (objective {m['objective']:+.4f}, implied depth error "
        f"{implied_depth_error(m['objective']) * 100:+.2f} %) in {len(search.members)} members"
    )


def _confirm(search: _Search, c_rough: float, t_end: float, conditions: dict) -> dict:
    """One longer run at the calibrated C_rough: the mean velocity over its last third against Manning's."""
    row = search.run([c_rough], {"t_end": t_end, "accel_window_start": 2.0 * t_end / 3.0}, tag="confirm")[0]
    out = {"t_end_s": t_end, "status": row["status"], "objective_last_third": row["objective"]}
    if row["status"] == "ok":
        record = json.loads((search.out / row["run_dir"] / "run.json").read_text())
        v = record["validation"]
        out["velocity_error"] = v.get("velocity_error")
        if v.get("u_mean_m_s"):
            q = conditions["depth_m"] * v["u_mean_m_s"]  # the periodic channel's depth is its volume's
            y_n = manning_normal_depth(q, conditions["manning_n"], conditions["slope"], conditions.get("width_m"))
            out["depth_error"] = conditions["depth_m"] / y_n - 1.0
    return out


def _write(out: Path, result: dict) -> None:
    write_json(out / "calibration.json", result)
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["member", "c_rough", "objective", "status", "wall_time_s", "run_dir", "error"])
    for m in result["members"]:
        w.writerow([m["member"], m["c_rough"], m["objective"], m["status"], m["wall_time_s"], m["run_dir"], m["error"]])
    write_text(out / "members.csv", buf.getvalue())
    good = [m for m in result["members"] if m["objective"] is not None]
    if not good:
        return
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    c = np.array([m["c_rough"] for m in good])
    f = np.array([m["objective"] for m in good])
    order = np.argsort(c)
    ax.plot(c[order], f[order], "o-")
    ax.axhline(0.0, color="k", lw=0.8)
    tol = result["tolerance"]
    ax.axhspan(-tol, tol, color="0.85")
    if result.get("c_rough") is not None:
        ax.axvline(result["c_rough"], color="C3", ls="--", label=f"C_rough = {result['c_rough']:.4g}")
        ax.legend()
    if np.all(c > 0):
        ax.set_xscale("log")
    cond = result["conditions"]
    ax.set_xlabel("C_rough")
    ax.set_ylabel("mean acceleration / (g S0)")
    ax.set_title(
        f"n = {cond['manning_n']:g}, q = {cond['unit_discharge']:g} m^2/s, S0 = {cond['slope']:g}, dx = {cond['dx']:g} m"
    )
    save_png(fig, out / "objective.png")


def sweep_friction(
    manning_n: float, discharges: list[float], slope: float, out=None, overwrite: bool = False, **kw
) -> list[dict]:
    """C_rough against unit discharge at fixed n and dx (the paper's Fig. 9): one calibration per q in
    out/q_<q>/, then sweep.csv and sweep.png in out."""
    if len(discharges) < 2:
        raise InputError("--sweep-q needs at least two unit discharges, e.g. 0.5,1,2")
    stream = kw.get("stream") or sys.stdout
    for q in discharges:  # every q checked before anything runs
        extra = {} if kw.get("width") is None else {"width": kw["width"]}
        load_scene(
            channel_case(kw.get("width")),
            dict(kw.get("overrides") or {}, manning_n=manning_n, unit_discharge=q, slope=slope, **extra),
        )
    if out is None:
        out = Path("calibrations") / f"friction-sweep-{_dt.datetime.now().strftime('%Y%m%d-%H%M%S')}"
    out = Path(out)
    if out.exists() and any(out.iterdir()) and not overwrite:
        raise InputError(f"{out} exists and is not empty: choose another --out or pass --overwrite")
    rows = []
    for q in discharges:
        r = calibrate_friction(manning_n, q, slope, out=out / f"q_{q:g}", overwrite=True, **kw)
        rows.append(
            {
                "unit_discharge": q,
                "c_rough": r["c_rough"],
                "residual": r.get("residual"),
                "members": len(r["members"]),
                "depth_m": r["conditions"]["depth_m"],
                "message": r["message"],
            }
        )
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
    write_text(out / "sweep.csv", buf.getvalue())
    good = [r for r in rows if r["c_rough"] is not None]
    if good:
        plt = pyplot()
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot([r["unit_discharge"] for r in good], [r["c_rough"] for r in good], "o-")
        ax.set_xlabel("unit discharge q (m^2/s)")
        ax.set_ylabel("calibrated C_rough")
        ax.set_title(f"n = {manning_n:g}, S0 = {slope:g}")
        save_png(fig, out / "sweep.png")
    print(f"calibrate-friction: sweep of {len(rows)} discharges in {out} (sweep.csv, sweep.png)", file=stream)
    return rows
