# SPDX-License-Identifier: BSD-3-Clause
"""Memory is counted, not estimated (cpp/sphcore/memory.hpp): every buffer a solver allocates (its store, grid,
effect fields and scratch) is charged to the solver's counter, and memory_plan() lists the same buffers before
anything is allocated. The plan equals the counted high-water mark exactly on the host, whatever the effects;
run.json records what a run counted, and `sphcore info CASE` reports the plan."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import run_cli

from sphcore import _core, load_scene, make_solver, run_scene
from sphcore.model.scene import effect_set_name

CASES = [
    ("dam-break-2d", {"dx": 0.05715 / 10}),
    ("still-tank-3d", {"dx": 0.05}),
    ("dam-break-2d", {"dx": 0.05715 / 10, "viscosity": "vorticity"}),
    ("still-tank-2d", {"dx": 0.05, "density_treatment": "delta"}),
    ("still-tank-2d", {"dx": 0.05, "density_treatment": "hydrostatic"}),
]
IDS = ["dam-break-2d", "still-tank-3d", "vorticity", "delta", "hydrostatic-filter"]


def skip_unless_compiled(overrides: dict) -> None:
    """The plans name the set's buffers: a module built without the set these overrides need (a device build of
    a few sets) cannot even load the scene."""
    diffusion = "delta" if overrides.get("density_treatment") == "delta" else "none"
    name = effect_set_name("wendland", overrides.get("viscosity", "artificial"), "lj", diffusion)
    if name not in _core.build_info()["effect_sets"]:
        pytest.skip(f"this build has no effect set {name}")


def plan_total(scene, precision: str, capacity: int, backend: str = "omp") -> int:
    return sum(
        item["bytes"] for item in _core.memory_plan(scene.solver_config(backend, precision), capacity, len(scene.walls))
    )


@pytest.mark.parametrize("precision", ["float", "double"])
@pytest.mark.parametrize("case,overrides", CASES, ids=IDS)
def test_plan_is_the_counted_peak(case, overrides, precision):
    skip_unless_compiled(overrides)
    scene = load_scene(case, overrides)
    solver = make_solver(scene, "omp", precision)
    solver.advance(1e30, 3)
    m = solver.memory()
    assert m["capacity"] == len(scene.fluid) + len(scene.walls)
    assert m["peak_bytes"] >= m["current_bytes"] > 0
    assert m["peak_bytes"] == plan_total(scene, precision, m["capacity"])
    # every allocation happened while the store and the scratch were set up: stepping on allocates nothing new
    # except the binning's histograms, once per step, where they do not fit in the free stage-start velocities
    plan = _core.memory_plan(scene.solver_config("omp", precision), m["capacity"], len(scene.walls))
    own_histograms = any(item["what"].startswith("binning (histograms") for item in plan)
    before = m["allocations"]
    solver.advance(1e30, 2)
    assert solver.memory()["allocations"] == before + (2 if own_histograms else 0)


def test_effects_cost_what_they_add():
    base = load_scene("still-tank-2d", {})
    n, walls = len(base.fluid) + len(base.walls), len(base.walls)

    def total(overrides):
        return plan_total(load_scene("still-tank-2d", overrides), "double", n)

    plain = total({})
    skip_unless_compiled({"viscosity": "vorticity"})
    skip_unless_compiled({"density_treatment": "delta"})
    assert total({"viscosity": "vorticity"}) - plain == 2 * 8 * n  # two alpha copies of one double each
    assert total({"density_treatment": "delta"}) - plain == n  # the wall band: one byte per particle
    assert total({"density_treatment": "global"}) == plain  # the global filter keeps nothing per particle
    assert plan_total(base, "float", n) < plain
    items = {i["what"]: i["bytes"] for i in _core.memory_plan(base.solver_config("omp", "double"), n, walls)}
    assert items["wall normals"] == walls * 2 * 8


def test_run_json_records_the_counted_peak(tmp_path):
    scene = load_scene("dam-break-2d", {"dx": 0.05715 / 10, "t_end": 0.01})
    record = run_scene(scene, tmp_path, progress=False, snapshots=False, checkpoints=False)
    n = len(scene.fluid) + len(scene.walls)
    assert record["memory_peak_bytes"] == json.loads((tmp_path / "run.json").read_text())["memory_peak_bytes"]
    # the run's gauges add a few probe values to what the plan lists
    assert 0 <= record["memory_peak_bytes"] - plan_total(scene, "double", n) < 4096
    assert record["memory_bytes_per_particle"] == pytest.approx(record["memory_peak_bytes"] / n)


def test_info_reports_the_plan():
    p = run_cli("info", "still-tank-3d", "--set", "dx=0.05", timeout=60)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    scene = load_scene("still-tank-3d", {"dx": 0.05})
    n = len(scene.fluid) + len(scene.walls)
    for precision in ("float", "double"):
        assert out["estimated_memory_MiB"][precision] == pytest.approx(
            plan_total(scene, precision, n) / 2**20, abs=1e-3
        )


def test_plan_refuses_nonsense():
    scene = load_scene("still-tank-2d", {})
    with pytest.raises(ValueError, match="walls"):
        _core.memory_plan(scene.solver_config("omp", "double"), 10, 20)


@pytest.mark.parametrize("precision", ["float", "double"])
def test_binning_between_steps_keeps_each_particle_its_derivatives(precision):
    """The binning's keys and ranks live in the stage-start buffers (no memory of their own); a binning between
    steps (an inlet added particles, then a monitor or gauge needs the grid) moves dv/dt and drho/dt with their
    particles, so a snapshot reads each particle's own."""
    scene = load_scene("dam-break-2d", {"dx": 0.05715 / 10})
    solver = make_solver(scene, "omp", precision)
    assert solver.advance(1.0, 5) == 5
    ids_before = solver.field("id", 2).copy()
    order = np.argsort(ids_before)
    before = {name: solver.field(name, 2)[order] for name in ("acc", "drho", "pos")}
    assert np.abs(before["acc"]).max() > 0
    # A new particle at the low corner of the fluid column sorts before most: every old one changes its slot.
    solver.add_particles(np.array([[0.003, 0.003]]), None, None, np.zeros(1, dtype=np.uint8))
    solver.monitor()  # bins the store
    ids = solver.field("id", 2)
    keep = ids < len(order)
    assert not np.array_equal(ids[keep], ids_before), "the binning did not move the particles: no test"
    after_order = np.argsort(ids[keep])
    for name in ("acc", "drho", "pos"):
        values = solver.field(name, 2)[keep][after_order]
        assert values.tobytes() == before[name].tobytes(), f"{name} did not follow its particles"


def test_host_histograms_live_in_the_stage_start_when_they_fit():
    """The host binning's per-thread histograms (4 bytes x cells x threads) use the free stage-start velocities when
    at least one fits: spheric-2 plans no histogram buffer of its own; a sparse domain (many cells per particle)
    still allocates them."""
    dense = load_scene("spheric-2", {"dx": 0.04})
    n = len(dense.fluid) + len(dense.walls)
    whats = [i["what"] for i in _core.memory_plan(dense.solver_config("omp", "float"), n, len(dense.walls))]
    assert not any(w.startswith("binning (histograms") for w in whats)
    sparse = load_scene("dam-break-2d", {"dx": 0.05715 / 10})
    n = len(sparse.fluid) + len(sparse.walls)
    whats = [i["what"] for i in _core.memory_plan(sparse.solver_config("omp", "float"), n, len(sparse.walls))]
    assert any(w.startswith("binning (histograms") for w in whats)
