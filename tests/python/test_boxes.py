# SPDX-License-Identifier: BSD-3-Clause
"""Boxes after slabs (issue 13, layout.py): the fluid cut level by level at its quantiles. The layout on its own
(every particle owned once, equal counts, halos that hold every neighbour of a box's fluid), then whole cases on
box domains against the undivided run, bitwise: the 2D dam break on 2x2 boxes for 600 steps (the column
collapsing across both cuts), with delta-SPH (its wall-band marks on halos next to the walls) for 300, and
still-tank-3d on 2x2 boxes. And what cannot be cut is refused: a periodic axis, moving walls, a box count that
is not the domain count."""

from __future__ import annotations

import numpy as np
import pytest

from sphcore.cases_loader import load_scene
from sphcore.domains import DomainSet
from sphcore.errors import InputError
from sphcore.layout import BoxLayout, parse_boxes
from sphcore.runner import make_solver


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
        inside = layout.contains(pos, d)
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


@pytest.mark.parametrize("case,steps,boxes,overrides", [
    ("dam-break-2d", 600, (2, 2), {}),
    ("dam-break-2d", 300, (2, 2), {"density_treatment": "delta"}),
    ("still-tank-3d", 60, (2, 2), {"alpha": 0.1}),
])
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
    with pytest.raises(InputError, match="moving walls"):
        DomainSet(load_scene("couette-2d"), 2)
    with pytest.raises(InputError, match="periodic"):
        DomainSet(load_scene("poiseuille-2d"), 2, axis=0)
    with pytest.raises(InputError, match="as many domains"):
        DomainSet(load_scene("dam-break-2d"), 3, boxes=(2, 2))
    with pytest.raises(InputError, match="not periodic"):
        DomainSet(load_scene("poiseuille-2d"), 4, boxes=(2, 2))
