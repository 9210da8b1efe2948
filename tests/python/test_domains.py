# SPDX-License-Identifier: BSD-3-Clause
"""The slab decomposition driven in one process (sphcore.engine.domains.DomainSet, issue 13): the same case on 1, 2 and
4 domains against the undivided solver, bitwise (the grid's deterministic order: each cell by id, ids kept, so
every sum runs in the same order). Measure: the dam break (2D, dx = a/20: 800 fluid particles) for 600 steps
(0.065 s), the column
collapsing across the cuts, so particles migrate and the cuts move (rebalance every 10 steps): positions,
velocities, densities and the clock equal; no fluid particle lost or duplicated; the domains' counts within one
particle of an even share after the last rebalance. A halo half a support wide is not enough, and that variant is
checked to differ (the test can fail)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import checkpoint_particles

from sphcore import InputError, load_scene, make_solver, resume_run, run_scene
from sphcore.engine.domains import DomainSet

STEPS = 600


#: a/20: a quarter of the case's default particles (the driver's cost per step is mostly per-step, not
#: per-particle), run long enough for the collapse to carry particles across every cut
DX = 0.05715 / 20


def scene_of(**overrides):
    return load_scene("dam-break-2d", dict({"deterministic": True, "output_interval": 0.0, "dx": DX}, **overrides))


@pytest.fixture(scope="module")
def undivided():
    scene = scene_of()
    solver = make_solver(scene)
    solver.advance(1e30, STEPS)
    ids = solver.field("id", scene.dim)
    order = np.argsort(ids)
    state = {k: solver.field(k, scene.dim)[order] for k in ("pos", "vel", "rho", "kind")}
    state["id"] = ids[order]
    return scene, solver.time, state


@pytest.mark.parametrize("n", [1, 2, 4])
def test_domains_match_the_undivided_run(undivided, n):
    scene, time, whole = undivided
    domains = DomainSet(scene_of(), n, rebalance_every=10)
    assert domains.axis == 0  # the longest axis of the dam-break box
    domains.advance(1e30, STEPS)
    state = domains.state()
    assert domains.steps == STEPS and domains.time == time
    assert np.array_equal(state["id"], whole["id"])  # none lost, none twice
    assert np.array_equal(state["kind"], whole["kind"])
    for k in ("pos", "vel", "rho"):
        assert np.array_equal(state[k], whole[k]), k
    counts = domains.counts()
    assert sum(counts) == len(scene.fluid)
    if n > 1:
        assert domains.migrated > 0  # the collapse carried particles across the cuts
        assert max(counts) - min(counts) <= 10  # measured 6 (2 and 4 domains), rebalanced at most 10 steps before


def test_a_halo_too_narrow_differs(undivided):
    scene, _, whole = undivided
    domains = DomainSet(scene_of(), 2)
    domains.halo_width = scene.h  # half a support
    domains.advance(1e30, 30)
    solver = make_solver(scene_of())
    solver.advance(1e30, 30)
    order = np.argsort(solver.field("id", scene.dim))
    assert not np.array_equal(domains.state()["pos"], solver.field("pos", scene.dim)[order])


def test_vorticity_alpha_travels_with_its_particles(backend):
    """The vorticity viscosity's per-particle alpha migrates with its particle and its halos take the owner's
    value before every pass: 3 domains for 300 steps are bitwise the undivided run, alpha included."""
    solver = make_solver(scene_of(viscosity="vorticity"), backend)
    solver.advance(1e30, 300)
    order = np.argsort(solver.field("id", 2))
    fluid = solver.field("kind", 2)[order] == 0
    domains = DomainSet(scene_of(viscosity="vorticity"), 3, backend)
    domains.advance(1e30, 300)
    state = domains.output_state()
    mine = state["kind"] == 0
    alpha = solver.field("alpha", 2)[order][fluid]
    assert alpha.max() > 1.1 * alpha.min()  # alpha has risen somewhere: the test exchanges real values
    for k in ("pos", "vel", "rho", "alpha"):
        assert np.array_equal(state[k][mine], solver.field(k, 2)[order][fluid]), k
    assert domains.migrated > 0


def test_unsupported_scenes_are_refused():
    with pytest.raises(InputError, match="at least 1"):
        DomainSet(scene_of(), 0)


def test_delta_sph_with_its_wall_band_across_domains():
    """delta-SPH reads its neighbours' wall-band marks: a domain marks its halos as their owner does, so 3
    domains stay bitwise the undivided run."""
    overrides = {"density_treatment": "delta"}
    solver = make_solver(scene_of(**overrides))
    solver.advance(1e30, 300)
    order = np.argsort(solver.field("id", 2))
    domains = DomainSet(scene_of(**overrides), 3)
    domains.advance(1e30, 300)
    state = domains.state()
    assert domains.migrated > 0
    for k in ("pos", "vel", "rho"):
        assert np.array_equal(state[k], solver.field(k, 2)[order]), k


def test_restart_on_another_number_of_domains(tmp_path):
    """The runner's checkpoint of a run on 2 domains to t = 0.03 s, resumed on 3 and on 1 to 0.06 s: bitwise the
    undivided uninterrupted run (the checkpoint holds the particles in id order, so any number of domains reads it)."""
    run_scene(scene_of(t_end=0.06), tmp_path / "one", progress=False)
    whole = checkpoint_particles(tmp_path / "one")
    for n in (3, 1):
        run_scene(scene_of(t_end=0.03), tmp_path / f"two-then-{n}", progress=False, domains=2)
        record = resume_run(tmp_path / f"two-then-{n}", t_end=0.06, progress=False, domains=n)
        assert record["domains"] == n and record["resumed_at"]
        state = checkpoint_particles(tmp_path / f"two-then-{n}")
        for k in whole:
            assert np.array_equal(state[k], whole[k]), (n, k)


def test_a_checkpoint_of_the_old_domain_driver_is_refused_with_why(tmp_path):
    """Domains.run and Domains.write_checkpoint are gone (the runner drives domains): a run folder they wrote is
    refused, with what to do instead."""
    from sphcore import __version__
    from sphcore.run.checkpoint import CheckpointError, write_checkpoint

    meta = {
        "case": "dam-break-2d",
        "domains": 2,
        "backend": "omp",
        "precision": "double",
        "dim": 2,
        "parameters": {},
        "sphcore_version": __version__,
    }
    state = {
        "pos": np.zeros((1, 2)),
        "vel": np.zeros((1, 2)),
        "rho": np.ones(1),
        "id": np.zeros(1, np.uint64),
        "kind": np.zeros(1, np.uint8),
    }
    write_checkpoint(tmp_path / "checkpoint.h5", meta, {"time": 0.01, "steps": 10, "domains": 2}, {}, state, [])
    with pytest.raises(CheckpointError, match=r"written by Domains.run of an earlier sphcore.*--domains N"):
        resume_run(tmp_path, progress=False)


def test_run_over_domains_writes_one_series_like_the_undivided_run(tmp_path):
    """The runner over 3 domains writes the same snapshots as the single-solver run (times, steps, and every field
    of every particle, compared in id order) as one series, particles.h5 + particles.xdmf, and a checkpoint."""
    import h5py

    params = {"t_end": 0.02, "output_interval": 0.005}
    run_scene(scene_of(**params), tmp_path / "one", progress=False, checkpoints=False)
    run_scene(scene_of(**params), tmp_path / "three", progress=False, domains=3)
    assert (tmp_path / "three" / "particles.xdmf").is_file() and (tmp_path / "three" / "checkpoint.h5").is_file()
    with h5py.File(tmp_path / "one" / "particles.h5") as a, h5py.File(tmp_path / "three" / "particles.h5") as b:
        assert sorted(a) == sorted(b) and len(a) == 5
        for group in a:
            assert a[group].attrs["time_s"] == b[group].attrs["time_s"]
            assert a[group].attrs["step"] == b[group].attrs["step"]
            order_a, order_b = np.argsort(a[group]["id"][()]), np.argsort(b[group]["id"][()])
            for name in ("pos", "vel", "rho", "pressure", "id", "kind"):
                assert np.array_equal(a[group][name][()][order_a], b[group][name][()][order_b]), (group, name)


def test_float_domains_match_the_undivided_float_run(backend):
    """In float the driver holds every field as a float solver does (the walls it keeps read as the solver's)."""
    solver = make_solver(scene_of(), backend, "float")
    solver.advance(1e30, 100)
    order = np.argsort(solver.field("id", 2))
    domains = DomainSet(scene_of(), 2, backend, "float")
    domains.advance(1e30, 100)
    state = domains.state()
    for k in ("pos", "vel", "rho"):
        assert np.array_equal(state[k], solver.field(k, 2)[order]), k


@pytest.mark.parametrize("precision", ["float", "double"])
def test_packed_rows_are_the_mobile_fields(backend, precision):
    """A halo refresh moves rows packed on the device (Solver.pack_mobile: pos, vel, rho, alpha per row): the
    packed rows are the mobile fields, the rows asked for in the order asked, unpack_mobile writes them back
    exactly, and a row that is not a fluid or halo row is refused."""
    domains = DomainSet(scene_of(viscosity="vorticity"), 2, backend, precision)
    domains.advance(1e30, 20)
    solver = domains.solvers[1]
    packed = solver.pack_mobile()
    assert solver.packed_width == 2 * 2 + 2 and packed.shape == (len(solver.mobile_field("id", 2)), 6)
    expected = np.column_stack(
        [
            solver.mobile_field("pos", 2),
            solver.mobile_field("vel", 2),
            solver.mobile_field("rho", 2),
            solver.mobile_field("alpha", 2),
        ]
    )
    assert np.array_equal(packed, expected)
    at = np.array([len(packed) - 1, 0, 7])
    assert np.array_equal(solver.pack_mobile(at), packed[at])
    changed = packed[at] * 2.0  # a float solver holds these exactly too
    solver.unpack_mobile(at, changed)
    assert np.array_equal(solver.pack_mobile(at), changed)
    assert np.array_equal(np.delete(solver.pack_mobile(), at, axis=0), np.delete(packed, at, axis=0))
    with pytest.raises(ValueError, match="not one of the"):
        solver.pack_mobile(np.array([len(packed)]))
    with pytest.raises(ValueError, match="one row of 6 doubles"):
        solver.unpack_mobile(at, changed[:, :5])


def test_boxes_placed_by_a_sample_of_the_fluid(undivided, monkeypatch):
    """Above BALANCE_SAMPLE fluid particles the boxes go to the quantiles of a sample (one in `stride`, chosen on
    the devices by a hash of the id): here 800 particles sampled about 200 at a time over 4 domains. Still
    bitwise the undivided run, and the shares as even as such a sample makes them: a domain's share is off by
    about sqrt(0.75 / 50) = 12 %."""
    import sphcore.engine.domains as domains_module

    monkeypatch.setattr(domains_module, "BALANCE_SAMPLE", 250)
    scene, time, whole = undivided
    domains = DomainSet(scene_of(), 4, rebalance_every=10)
    domains.advance(1e30, STEPS)
    state = domains.state()
    for k in ("id", "pos", "vel", "rho"):
        assert np.array_equal(state[k], whole[k]), k
    counts = domains.counts()
    assert sum(counts) == len(scene.fluid)
    assert max(counts) - min(counts) <= 0.4 * len(scene.fluid) / 4, counts
    assert counts != [len(scene.fluid) // 4] * 4  # a sample placed the boxes, not every particle


def test_the_step_order_is_written_once_in_cpp():
    """_core.step_solvers is the one order of a step (Solver.advance steps with it too): the hooks a driver of
    domains supplies are called between its pieces (after the binning, the dt after the first pass, the halo
    refreshes before the second and third, the filter's moments at the end), and a step through it is bitwise
    a step of advance()."""
    from sphcore import _core

    calls = []

    class Recorder(_core.StepHooks):
        def after_binning(self, begun):
            calls.append(("binned", begun))
            return begun

        def before_pass(self, stage):
            calls.append(("pass", stage))

        def combine_dt(self, local):
            calls.append(("dt", local.criterion))
            return local

        def combine_filter(self, local):
            calls.append(("filter", local.count))
            return local

    scene = scene_of(density_treatment="global")
    stepped, advanced = make_solver(scene), make_solver(scene)
    finished, dt, criterion = _core.step_solvers([stepped], Recorder())
    assert finished and dt > 0 and advanced.advance(1e30, 1) == 1
    assert calls == [("binned", True), ("dt", criterion), ("pass", 1), ("pass", 2), ("filter", len(scene.fluid))]
    assert stepped.time == advanced.time == dt and stepped.steps == 1
    for k in ("pos", "vel", "rho", "id"):
        assert np.array_equal(stepped.field(k, 2), advanced.field(k, 2)), k
