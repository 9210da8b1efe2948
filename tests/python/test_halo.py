# SPDX-License-Identifier: BSD-3-Clause
"""Halo particles (kind 2), the ground of the domain decomposition (issue 13, docs/decomposition.md): a domain
that holds its own fluid, copies of the neighbouring domain's fluid within one kernel support of the cut, and
the walls computes for its own fluid exactly the derivatives the undivided case computes. Halos enter the sums
as fluid and are not integrated: their derivatives are zero and a step leaves them where they are.

Measure: dam-break-2d after 150 steps (a moving free surface across the cut), split at the median x of the
fluid into two domains; one derivative pass in each (deterministic order: each cell by id, the ids kept) against
one pass on the whole state. Bitwise equal with a halo 2h wide; with a halo h wide the particles near the cut
miss neighbours and differ (the test can fail)."""

from __future__ import annotations

import numpy as np
import pytest

from sphcore import load_scene, make_solver

FLUID, WALL, HALO = 0, 1, 2


def fields(solver, dim: int) -> dict:
    ids = solver.field("id", dim)
    order = np.argsort(ids)
    out = {k: solver.field(k, dim)[order] for k in ("pos", "vel", "rho", "kind", "acc", "drho")}
    out["id"] = ids[order]
    return out


@pytest.fixture(scope="module")
def moving_state():
    scene = load_scene("dam-break-2d", {"deterministic": True})
    solver = make_solver(scene)
    solver.advance(1e30, 150)
    return scene, fields(solver, scene.dim)


def derivatives_of(scene, state: dict, keep: np.ndarray, kind: np.ndarray) -> dict:
    """One pass over the particles `keep` (in id order, ids kept) with the given kinds."""
    sub = {k: state[k][keep] for k in ("pos", "vel", "rho", "id")}
    sub["kind"] = kind[keep].astype(np.uint8)
    solver = make_solver(scene, particles=sub)
    solver.evaluate_derivatives()
    return fields(solver, scene.dim)


def split(state: dict, cut: float, halo_width: float):
    """Kinds for the two domains x < cut and x >= cut: own fluid, the other's fluid within halo_width, walls."""
    x, fluid = state["pos"][:, 0], state["kind"] == FLUID
    wall = ~fluid
    domains = []
    for own, near in ((x < cut, (x >= cut) & (x < cut + halo_width)), (x >= cut, (x < cut) & (x >= cut - halo_width))):
        kind = np.where(wall, WALL, np.where(own, FLUID, HALO))
        domains.append((wall | (fluid & (own | near)), kind, fluid & own))
    return domains


@pytest.mark.parametrize("halo_over_h, exact", [(2.0, True), (1.0, False)])
def test_two_domains_with_halos_match_the_whole(moving_state, halo_over_h, exact):
    scene, state = moving_state
    whole = derivatives_of(scene, state, np.ones(len(state["id"]), bool), state["kind"])
    fluid = state["kind"] == FLUID
    cut = float(np.median(state["pos"][fluid, 0]))
    assert np.any(np.abs(whole["acc"][fluid]).sum(axis=1) > 0)
    acc = np.full_like(whole["acc"], np.nan)
    drho = np.full_like(whole["drho"], np.nan)
    halos = 0
    for keep, kind, own in split(state, cut, halo_over_h * scene.h):
        part = derivatives_of(scene, state, keep, kind)
        rows = np.searchsorted(state["id"], part["id"])
        mine = own[rows]
        acc[rows[mine]], drho[rows[mine]] = part["acc"][mine], part["drho"][mine]
        halo = part["kind"] == HALO
        halos += int(halo.sum())
        assert np.all(part["acc"][halo] == 0) and np.all(part["drho"][halo] == 0)
    assert halos > 20  # the cut runs through the water
    assert not np.isnan(acc[fluid]).any()
    same = np.all(acc[fluid] == whole["acc"][fluid], axis=1) & (drho[fluid] == whole["drho"][fluid])
    if exact:
        assert same.all()
    else:
        x = state["pos"][fluid, 0]
        assert not same.all()
        assert np.all(np.abs(x[~same] - cut) < 2 * scene.h)  # only near the cut


def test_halos_are_not_integrated(moving_state):
    scene, state = moving_state
    kind = state["kind"].copy()
    fluid = np.flatnonzero(kind == FLUID)
    kind[fluid[::5]] = HALO
    sub = {k: state[k] for k in ("pos", "vel", "rho", "id")}
    sub["kind"] = kind.astype(np.uint8)
    solver = make_solver(scene, particles=sub)
    solver.advance(1e30, 3)
    after = fields(solver, scene.dim)
    halo = after["kind"] == HALO
    assert halo.sum() == len(fluid[::5])
    assert np.array_equal(after["pos"][halo], state["pos"][halo])
    assert np.array_equal(after["rho"][halo], state["rho"][halo])
    moved = after["kind"] == FLUID
    assert np.any(after["pos"][moved] != state["pos"][moved])


def test_bad_kind_is_refused(moving_state):
    scene, state = moving_state
    sub = {k: state[k][:4] for k in ("pos", "vel", "rho", "id")}
    sub["kind"] = np.array([0, 1, 2, 3], np.uint8)
    with pytest.raises(Exception, match=r"0 \(fluid\), 1 \(wall\) or 2 \(halo\)"):
        make_solver(scene, particles=sub)
