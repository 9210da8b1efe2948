# SPDX-License-Identifier: BSD-3-Clause
"""Boxes after slabs (issue 13, layout.py): the fluid cut level by level at its quantiles. The layout on its own
(every particle owned once, equal counts, halos that hold every neighbour of a box's fluid), then whole cases on
box domains against the undivided run, bitwise: the 2D dam break (dx = a/20) on 2x2 boxes for 600 steps (the column
collapsing across both cuts), with delta-SPH (its wall-band marks on halos next to the walls) for 300, and
still-tank-3d on 2x2 boxes. A periodic axis is cut like any other (its halos reach round the period): the
Poiseuille channel with a plug flow along x on 2 and 3 slabs of the periodic axis and on 2x2 boxes, particles
wrapping round and migrating from the last slab to the first, bitwise. Moving walls are held by every domain:
couette-2d's lid over 2 and 3 domains and through a checkpoint, bitwise. And what cannot be cut is refused: a box
count that is not the domain count, more box levels than axes."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import checkpoint_particles

from sphcore import InputError, load_scene, make_solver, resume_run, run_scene
from sphcore.engine.domains import DomainSet
from sphcore.engine.layout import BoxLayout, parse_boxes


def test_layout_owns_every_point_once_in_equal_shares():
    rng = np.random.default_rng(3)
    pos = rng.random((6000, 3)) * [3.0, 1.0, 0.5]
    pos[:3000, 0] *= 0.2  # a crowded corner: the cuts follow the particles, not the box
    layout = BoxLayout((3, 2, 2), [0, 1, 2], 3, halo_width=0.05)
    layout.balance(pos)
    owner = layout.owners(pos)
    counts = np.bincount(owner, minlength=12)
    assert counts.sum() == len(pos) and counts.min() >= 499 and counts.max() <= 501
    for d in range(12):
        inside = np.all((pos >= layout.lo[d]) & (pos < layout.hi[d]), axis=1)  # the box, from its corners
        assert np.array_equal(inside, owner == d)
        near = layout.near(pos, d)
        assert np.all(near[inside])  # the owned are among the near
        # every point within the halo width of an owned point (per axis) is near the box
        own = pos[inside]
        close = np.any(np.all(np.abs(pos[:, None, :] - own[None, ::25, :]) < 0.05, axis=2), axis=1)
        assert np.all(near[close])


def test_parse_boxes():
    assert parse_boxes("2x2") == (2, 2) and parse_boxes("4X2x1") == (4, 2, 1)
    for bad in ("2y", "0x2", "", "1x1x1x1"):
        with pytest.raises(InputError):
            parse_boxes(bad)


def whole_run(case: str, steps: int, **overrides):
    scene = load_scene(case, dict({"deterministic": True, "output_interval": 0.0}, **overrides))
    solver = make_solver(scene)
    solver.advance(1e30, steps)
    order = np.argsort(solver.field("id", scene.dim))
    return solver.time, {k: solver.field(k, scene.dim)[order] for k in ("pos", "vel", "rho", "kind")}


@pytest.mark.parametrize(
    "case,steps,boxes,overrides",
    [
        ("dam-break-2d", 600, (2, 2), {"dx": 0.05715 / 20}),
        ("dam-break-2d", 300, (2, 2), {"dx": 0.05715 / 20, "density_treatment": "delta"}),
        ("still-tank-3d", 60, (2, 2), {"alpha": 0.1}),
    ],
)
def test_boxes_match_the_undivided_run(case, steps, boxes, overrides):
    time, whole = whole_run(case, steps, **overrides)
    scene = load_scene(case, dict({"deterministic": True, "output_interval": 0.0}, **overrides))
    domains = DomainSet(scene, int(np.prod(boxes)), boxes=boxes)
    domains.advance(1e30, steps)
    state = domains.state()
    assert domains.time == time
    for k in ("pos", "vel", "rho", "kind"):
        assert np.array_equal(state[k], whole[k]), k
    counts = domains.counts()
    assert sum(counts) == len(scene.fluid) and min(counts) > 0
    assert len(np.unique(domains.layout.lo[:, domains.layout.axes[1]])) > 1  # the second level really cuts


def test_what_cannot_be_cut_is_refused():
    with pytest.raises(InputError, match="as many domains"):
        DomainSet(load_scene("dam-break-2d"), 3, boxes=(2, 2))
    with pytest.raises(InputError, match="only 2 axes"):
        DomainSet(load_scene("poiseuille-2d"), 8, boxes=(2, 2, 2))


def test_halos_reach_round_a_periodic_axis():
    """Against brute force: a point is near a box when its distance to the box, along each cut axis the shorter
    way round the period, is below the halo width."""
    rng = np.random.default_rng(5)
    pos = rng.random((4000, 2)) * [1.0, 0.4]
    layout = BoxLayout((3, 2), [0, 1], 2, halo_width=0.06, periods={0: (0.0, 1.0)})
    layout.balance(pos)
    for d in range(6):
        lo, hi = np.maximum(layout.lo[d], [0.0, -np.inf]), np.minimum(layout.hi[d], [1.0, np.inf])
        gap = np.maximum(np.maximum(lo - pos, pos - hi), 0.0)  # per axis, outside the box
        gap_x = np.minimum.reduce(
            [np.maximum(np.maximum(lo[0] - x, x - hi[0]), 0.0) for x in (pos[:, 0], pos[:, 0] - 1.0, pos[:, 0] + 1.0)]
        )
        expected = (gap_x < 0.06) & (gap[:, 1] < 0.06)
        assert np.array_equal(layout.near(pos, d), expected), d
    first = np.argmin(layout.lo[:, 0])  # a box at x = 0 holds halos from the far end
    assert np.any(layout.near(pos, first) & (pos[:, 0] > 0.95))


@pytest.mark.parametrize("n,boxes", [(2, None), (3, None), (4, (2, 2))])
def test_a_periodic_axis_cut_matches_the_undivided_run(n, boxes):
    """poiseuille-2d, 48 dx long, with a plug flow of 0.02 m/s along its periodic x for 400 steps: 40 particles
    wrap round; cut along x (and z for boxes) it is bitwise the undivided run."""
    params = {"deterministic": True, "output_interval": 0.0, "periodic_length_over_dx": 48, "body_force": 3.0}

    def scene():
        s = load_scene("poiseuille-2d", params)
        s.fluid_vel = np.tile([0.02, 0.0], (len(s.fluid), 1))
        return s

    solver = make_solver(scene())
    solver.advance(1e30, 400)
    order = np.argsort(solver.field("id", 2))
    fluid = solver.field("kind", 2)[order] == 0
    assert np.sum(solver.field("pos", 2)[order][fluid, 0] < scene().fluid[:, 0] - 1e-9) > 0  # some wrapped round
    domains = DomainSet(scene(), n, axis=0 if boxes is None else None, boxes=boxes)
    assert 0 in domains.layout.axes
    domains.advance(1e30, 400)
    state = domains.state()
    assert domains.migrated > 0
    for k in ("id", "pos", "vel", "rho"):
        assert np.array_equal(state[k], solver.field(k, 2)[order]), k


def test_moving_walls_over_domains(tmp_path):
    """couette-2d (its lid moves along the periodic x) for 300 steps on 2 slabs across the plates and 3 along the
    lid's motion, and 150 steps on 2 resumed from their checkpoint on 3: bitwise the undivided run, the walls
    where the undivided run moved them."""
    params = {"deterministic": True, "output_interval": 0.0, "periodic_length_over_dx": 24}
    solver = make_solver(load_scene("couette-2d", params))
    solver.advance(1e30, 300)
    order = np.argsort(solver.field("id", 2))
    whole = {k: solver.field(k, 2)[order] for k in ("id", "kind", "pos", "vel", "rho")}
    scene = load_scene("couette-2d", params)
    start = np.concatenate([scene.fluid, scene.walls])
    assert np.any(whole["pos"][whole["kind"] == 1] != start[len(scene.fluid) :])  # the lid moved
    for n, axis in ((2, 1), (3, 0)):
        domains = DomainSet(load_scene("couette-2d", params), n, axis=axis)
        domains.advance(1e30, 300)
        state = domains.state()
        for k in whole:
            assert np.array_equal(state[k], whole[k]), (n, k)
    # through the runner's checkpoint: 2 domains to half way, resumed on 3 slabs along the lid's motion
    t_half = float(solver.time) / 2
    run_scene(load_scene("couette-2d", dict(params, t_end=float(solver.time))), tmp_path / "one", progress=False)
    run_scene(load_scene("couette-2d", dict(params, t_end=t_half)), tmp_path / "resumed", progress=False, domains=2)
    resume_run(tmp_path / "resumed", t_end=float(solver.time), progress=False, domains=3)
    a, b = (checkpoint_particles(tmp_path / d) for d in ("one", "resumed"))
    for k in a:
        assert np.array_equal(a[k], b[k]), ("resumed", k)
