# SPDX-License-Identifier: BSD-3-Clause
"""The cell grid's neighbour search (sphcore._core.neighbour_pairs) against a brute-force O(N^2) search in
numpy: random and lattice inputs, 2D and 3D, periodic or not, points on cell faces, N = 0 and 1, all points in
one cell, domains that are not a whole number of cells; counting and radix binning, plain and deterministic;
on every available backend. Plus counts of outside particles, bad input, and deterministic order."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from sphcore import _core

VARIANTS = [
    pytest.param(det, radix, id=f"{'det' if det else 'plain'}-{'radix' if radix else 'counting'}")
    for det, radix in itertools.product((False, True), (False, True))
]


# ---- brute force, in the grid's own arithmetic ------------------------------------------------------------


def wrapped(pos: np.ndarray, lo, hi, periodic) -> np.ndarray:
    """Positions mapped into [lo, hi) on periodic axes, by the same double operations as GridGeometry::wrap."""
    x = np.array(pos, dtype=float, copy=True)
    for d, per in enumerate(periodic):
        if per:
            length = hi[d] - lo[d]
            u = x[:, d] - lo[d]
            u = u - length * np.floor(u / length)
            u = np.where(u >= length, u - length, u)
            x[:, d] = lo[d] + u
    return x


def brute_force_pairs(pos, lo, hi, radius, periodic) -> set[tuple[int, int]]:
    """All ordered pairs (i, j), i != j, with minimum-image distance < radius; a particle outside the domain
    [lo, hi] on a non-periodic axis has no neighbours and is nobody's neighbour."""
    pos = np.asarray(pos, dtype=float)
    n, dim = pos.shape if pos.ndim == 2 else (0, len(lo))
    if n == 0:
        return set()
    x = wrapped(pos, lo, hi, periodic)
    inside = np.ones(n, dtype=bool)
    for d in range(dim):
        if not periodic[d]:
            inside &= (x[:, d] >= lo[d]) & (x[:, d] <= hi[d])
    r2 = np.zeros((n, n))
    for d in range(dim):
        r = x[:, None, d] - x[None, :, d]
        if periodic[d]:
            length = hi[d] - lo[d]
            half = 0.5 * length
            r = np.where(r > half, r - length, np.where(r < -half, r + length, r))
        r2 = r2 + r * r
    close = (r2 < radius * radius) & inside[:, None] & inside[None, :]
    np.fill_diagonal(close, False)
    i, j = np.nonzero(close)
    return set(zip(i.tolist(), j.tolist()))


def grid_pairs(result) -> set[tuple[int, int]]:
    first = result["first"].astype(np.int64)
    second = result["second"].astype(np.int64)
    pairs = list(zip(first.tolist(), second.tolist()))
    assert len(pairs) == len(set(pairs)), "the grid reported a pair twice"
    return set(pairs)


def expected_cells(length: float, radius: float, periodic: bool) -> int:
    """Cells per axis as make_grid_geometry chooses them."""
    if periodic:
        return int(np.floor(length / radius * (1 + 1e-12)))
    return max(1, int(np.ceil(length / radius * (1 - 1e-12))))


def query(pos, lo, hi, radius, periodic, backend, det, radix, ids=None, cells=1):
    pos = np.asarray(pos, dtype=float).reshape(-1, len(lo))
    return _core.neighbour_pairs(
        pos,
        list(map(float, lo)),
        list(map(float, hi)),
        float(radius),
        [bool(p) for p in periodic],
        backend,
        det,
        radix,
        cells_per_support=cells,
        ids=ids,
    )


def against_the_rows(n: int) -> np.ndarray:
    """Unique ids that run against the row order: with ids equal to the rows a stable binning already orders
    each cell by id, so a test of deterministic mode could not fail on the host."""
    return (3 * (n - np.arange(n))).astype(np.uint64)


def check_against_brute_force(pos, lo, hi, radius, periodic, backend, det, radix, cells=1, ties_either_way=False):
    """ties_either_way: pairs whose distance is the radius to rounding may be found or not (the GPU contracts
    the squared distance's multiply-adds, so a tie of three nonzero components rounds either side of it; such
    a pair adds W(2h) = 0 to every sum)."""
    pos = np.asarray(pos, dtype=float).reshape(-1, len(lo))
    n = len(pos)
    r = query(pos, lo, hi, radius, periodic, backend, det, radix, cells=cells)
    expect = brute_force_pairs(pos, lo, hi, radius, periodic)
    got = grid_pairs(r)
    missing, extra = expect - got, got - expect
    if ties_either_way:
        ties = brute_force_pairs(pos, lo, hi, radius * (1 + 1e-9), periodic) - brute_force_pairs(
            pos, lo, hi, radius * (1 - 1e-9), periodic
        )
        missing, extra = missing - ties, extra - ties
    assert not missing and not extra, (
        f"{len(missing)} pairs missing (e.g. {sorted(missing)[:3]}), "
        f"{len(extra)} extra (e.g. {sorted(extra)[:3]}) of {len(expect)}"
    )
    # symmetric
    assert all((j, i) in got for i, j in got)
    # order is a permutation of the ids; cell_start has 2 total_cells + 2 non-decreasing entries (the fluid's
    # cells, the walls' (empty here), the outside bin)
    order = r["order"].astype(np.int64)
    assert sorted(order.tolist()) == list(range(n))
    cells = int(np.prod([expected_cells(hi[d] - lo[d], radius / cells, periodic[d]) for d in range(len(lo))]))
    cs = r["cell_start"]
    assert len(cs) == 2 * cells + 2
    assert cs[0] == 0 and np.all(np.diff(cs) >= 0)
    assert r["inside"] + r["outside"] == n and r["nan"] == 0
    assert cs[cells] == cs[2 * cells] == r["inside"]
    if det:
        for c in range(2 * cells + 1):
            slice_ = order[cs[c] : cs[c + 1]]
            assert np.all(np.diff(slice_) > 0), f"cell {c} not ordered by id in deterministic mode"
    return r, expect


# ---- against brute force ------------------------------------------------------------------------------


@pytest.mark.parametrize("det,radix", VARIANTS)
@pytest.mark.parametrize("periodic", [False, True], ids=["walls", "periodic"])
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("n", [0, 1, 2, 57, 400])
def test_random_points(backend, dim, periodic, n, det, radix):
    rng = np.random.default_rng(1000 * dim + 10 * n + periodic)
    lo, hi = [-0.3] * dim, [0.7] * dim  # radius 0.23: 5 cells (4.35 whole) or 4 periodic cells of 0.25
    pos = rng.uniform(-0.3, 0.7, size=(n, dim))
    r, expect = check_against_brute_force(pos, lo, hi, 0.23, [periodic] * dim, backend, det, radix)
    if n == 400:
        assert len(expect) > 1000  # the test exercises many pairs
    if n <= 1:
        assert len(r["first"]) == 0


@pytest.mark.parametrize("det,radix", VARIANTS)
@pytest.mark.parametrize("dim", [2, 3])
def test_random_points_wrapped_from_outside_periodic_domain(backend, dim, det, radix):
    rng = np.random.default_rng(7 + dim)
    lo, hi = [0.0] * dim, [1.0] * dim
    pos = rng.uniform(-1.5, 2.5, size=(300, dim))
    r, _ = check_against_brute_force(pos, lo, hi, 0.3, [True] * dim, backend, det, radix)
    assert r["outside"] == 0 and r["inside"] == 300


@pytest.mark.parametrize("det,radix", VARIANTS)
def test_mixed_periodic_axes(backend, det, radix):
    rng = np.random.default_rng(3)
    lo, hi = [0.0, -1.0, 0.0], [1.0, 1.0, 0.9]
    pos = rng.uniform([-0.5, -1.0, 0.0], [1.5, 1.0, 0.9], size=(400, 3))
    check_against_brute_force(pos, lo, hi, 0.27, [True, False, True], backend, det, radix)


@pytest.mark.parametrize("det,radix", VARIANTS)
@pytest.mark.parametrize("periodic", [False, True], ids=["walls", "periodic"])
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("spacing,radius", [(0.1, 0.2), (0.1, 0.15), (0.25, 0.25), (0.125, 0.3)])
def test_lattice_on_cell_faces(backend, dim, periodic, spacing, radius, det, radix):
    # Lattice points on [0, 1]: on cell faces (the cell side is the radius, or 1/n of the periodic length),
    # on the domain boundary x = 0 and (walls) x = 1, and pairs exactly at the radius (excluded: r < radius).
    m = int(round(1.0 / spacing)) + (0 if periodic else 1)
    axis = spacing * np.arange(m)
    pos = np.stack(np.meshgrid(*[axis] * dim, indexing="ij"), axis=-1).reshape(-1, dim)
    r, expect = check_against_brute_force(pos, [0.0] * dim, [1.0] * dim, radius, [periodic] * dim, backend, det, radix)
    assert r["outside"] == 0
    if spacing == radius:
        # exact ties: lattice neighbours at exactly the radius are not neighbours
        assert len(expect) == 0 and len(r["first"]) == 0
    else:
        assert len(expect) > 0


@pytest.mark.parametrize("cells", [2, 3])
@pytest.mark.parametrize("periodic", [False, True], ids=["walls", "periodic"])
@pytest.mark.parametrize("dim", [2, 3])
def test_rows_clipped_to_the_sphere_miss_nothing(backend, dim, periodic, cells):
    """Cells of a half or a third of the radius: the search skips the rows of cells beyond the radius and cuts
    the others to it (GridView::clip) and still finds every pair, of random points (some outside a periodic
    domain) and of lattice points on cell faces with pairs exactly at the radius."""
    rng = np.random.default_rng(20 * dim + cells + periodic)
    lo, hi = [-0.3] * dim, [0.7] * dim
    spread = 0.2 if periodic else 0.0
    pos = rng.uniform(-0.3 - spread, 0.7 + spread, size=(500, dim))
    _, expect = check_against_brute_force(pos, lo, hi, 0.23, [periodic] * dim, backend, False, False, cells)
    assert len(expect) > 1000
    axis = 0.1 * np.arange(10 if periodic else 11)
    lattice = np.stack(np.meshgrid(*[axis] * dim, indexing="ij"), axis=-1).reshape(-1, dim)
    for radius in (0.2, 0.3):  # cells of 0.1 (0.0667, 0.15, 0.1): lattice points on cell faces, ties at 0.2, 0.3
        _, expect = check_against_brute_force(
            lattice, [0.0] * dim, [1.0] * dim, radius, [periodic] * dim, backend, False, False, cells,
            ties_either_way=backend == "cuda",
        )  # fmt: skip
        assert len(expect) > 0


@pytest.mark.parametrize("cells", [1, 2, 3])
@pytest.mark.parametrize("periodic", [False, True], ids=["walls", "periodic"])
@pytest.mark.parametrize("dim", [2, 3])
def test_rows_clipped_after_the_particles_moved_give_the_same_pairs(backend, dim, periodic, cells):
    """After the binning every particle moves, up to a third of a cell (as within a step): the search with the
    rows clipped (the clip grown by the farthest move) finds the same pairs, in the same order, as the whole
    block of cells (deterministic binning: the GPU's plain binning orders a cell's particles as they come)."""
    rng = np.random.default_rng(40 * dim + cells + periodic)
    lo, hi, radius = [-0.3] * dim, [0.7] * dim, 0.23
    pos = rng.uniform(-0.3, 0.7, size=(800, dim))
    moved = pos + rng.uniform(-1, 1, size=pos.shape) * (radius / cells) / (3 * np.sqrt(dim))
    found = [
        _core.neighbour_pairs(
            pos, lo, hi, radius, [periodic] * dim, backend, True, cells_per_support=cells, moved=moved, clip_rows=clip
        )
        for clip in (True, False)
    ]
    assert len(found[0]["first"]) > 2000
    for key in ("first", "second", "order"):
        np.testing.assert_array_equal(found[0][key], found[1][key])


@pytest.mark.parametrize("cells", [1, 2, 3])
@pytest.mark.parametrize("periodic", [False, True], ids=["walls", "periodic"])
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("clip", [True, False], ids=["clipped", "whole-block"])
def test_pairs_after_the_particles_moved_are_all_within_the_radius(backend, dim, periodic, cells, clip):
    """After the binning every particle moves, up to a third of a cell: the search through the stale binning finds
    every pair of the moved positions within the radius (brute force), even where a neighbour's binned cell lies
    one cell beyond the support's reach (cells exactly support / cells wide: no slack). Until 2026-12-22 the query
    visited `reach` cells around its own and missed such pairs (at the support's edge, within the move)."""
    rng = np.random.default_rng(70 * dim + cells + periodic)
    lo, hi, radius = [0.0] * dim, [1.0] * dim, 0.25  # 4 x cells cells of exactly radius / cells
    pos = rng.uniform(0.0, 1.0, size=(900, dim))
    moved = pos + rng.uniform(-1, 1, size=pos.shape) * (radius / cells) / (3 * np.sqrt(dim))
    if periodic:
        moved %= 1.0
    else:
        moved = np.clip(moved, 0.0, 1.0)
    r = _core.neighbour_pairs(
        pos, lo, hi, radius, [periodic] * dim, backend, True, cells_per_support=cells, moved=moved, clip_rows=clip
    )
    d = moved[:, None, :] - moved[None, :, :]
    if periodic:
        d -= np.round(d)
    r2 = (d**2).sum(axis=-1)
    i, j = np.nonzero((r2 < radius**2) & ~np.eye(len(pos), dtype=bool))
    expect = set(zip(i.tolist(), j.tolist()))
    got = set(zip(np.asarray(r["first"]).tolist(), np.asarray(r["second"]).tolist()))
    assert len(expect) > 10_000 and got == expect, (len(expect - got), len(got - expect))


@pytest.mark.parametrize("det,radix", VARIANTS)
@pytest.mark.parametrize("dim", [2, 3])
def test_all_points_in_one_cell(backend, dim, det, radix):
    rng = np.random.default_rng(9)
    pos = rng.uniform(0.50, 0.55, size=(200, dim))
    lo, hi = [0.0] * dim, [1.0] * dim
    r, expect = check_against_brute_force(pos, lo, hi, 0.1, [False] * dim, backend, det, radix)
    assert len(expect) == 200 * 199  # everybody sees everybody
    # a grid of a single cell (radius larger than the domain)
    r, expect = check_against_brute_force(pos, lo, hi, 5.0, [False] * dim, backend, det, radix)
    assert len(r["cell_start"]) == 2 * 1 + 2


@pytest.mark.parametrize("det,radix", VARIANTS)
@pytest.mark.parametrize("dim", [2, 3])
def test_domain_not_whole_number_of_cells(backend, dim, det, radix):
    rng = np.random.default_rng(11)
    lo, hi = [0.0] * dim, [1.0] * dim
    pos = rng.uniform(0.0, 1.0, size=(300, dim))
    pos[:10, 0] = 1.0  # on the upper face: inside
    r, _ = check_against_brute_force(pos, lo, hi, 0.3, [False] * dim, backend, det, radix)  # 4 cells of 0.3
    assert r["inside"] == 300


# ---- outside particles -------------------------------------------------------------------------------


@pytest.mark.parametrize("det,radix", VARIANTS)
def test_outside_particles_counted(backend, det, radix):
    pos = np.array([[0.5, 0.5], [1.5, 0.5], [-0.1, 0.2], [0.7, 0.7], [0.6, 0.6], [-0.05, 0.45], [0.5, 3.0]])
    r, _ = check_against_brute_force(pos, [0, 0], [1, 1], 0.3, [False, False], backend, det, radix)
    assert r["inside"] == 3 and r["outside"] == 4 and r["nan"] == 0
    # the outside ones are at the back of the order
    assert set(r["order"][3:].tolist()) == {1, 2, 5, 6}
    # particle 5 (x = -0.05) is within the radius of particle 0 but outside: no pair
    assert (0, 5) not in grid_pairs(r)
    # periodic axes wrap instead of losing particles
    rp, _ = check_against_brute_force(pos, [0, 0], [1, 1], 0.3, [True, True], backend, det, radix)
    assert rp["inside"] == 7 and rp["outside"] == 0


def test_points_just_above_upper_face_are_outside(backend):
    # lo = 0, hi = 1, radius 0.3: 4 cells, the last one reaching to 1.2. Points at x = 1.05 and 1.1 lie outside
    # the domain and must be counted as outside with no neighbours, like points beyond x = 1.2 are.
    pos = np.array([[0.5, 0.5], [0.95, 0.5], [1.05, 0.55], [1.1, 0.5], [1.25, 0.5]])
    r = query(pos, [0, 0], [1, 1], 0.3, [False, False], backend, False, False)
    assert r["outside"] == 3
    assert grid_pairs(r) == brute_force_pairs(pos, [0, 0], [1, 1], 0.3, [False, False])


# ---- bad input -------------------------------------------------------------------------------------


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_nan_positions_raise(backend, bad):
    pos = np.array([[0.5, 0.5], [0.2, bad], [0.3, 0.3]])
    with pytest.raises(ValueError, match="NaN"):
        query(pos, [0, 0], [1, 1], 0.3, [False, False], backend, False, False)
    with pytest.raises(ValueError):
        query(pos, [0, 0], [1, 1], 0.3, [True, True], backend, True, True)


@pytest.mark.parametrize("radius", [0.0, -0.1, np.nan, np.inf])
def test_bad_radius_raises(backend, radius):
    pos = np.array([[0.5, 0.5]])
    with pytest.raises(ValueError):
        query(pos, [0, 0], [1, 1], radius, [False, False], backend, False, False)


@pytest.mark.parametrize("lo,hi", [([0, 0], [1, 0]), ([0, 0], [0, 1]), ([0, 1], [1, 0.5]), ([0, 0], [1, np.nan])])
def test_zero_or_negative_extent_raises(backend, lo, hi):
    pos = np.array([[0.5, 0.5]])
    with pytest.raises(ValueError, match="extent"):
        query(pos, lo, hi, 0.1, [False, False], backend, False, False)


def test_other_bad_input_raises(backend):
    pos = np.array([[0.5, 0.5]])
    with pytest.raises(ValueError):  # periodic axis shorter than 3 radii
        query(pos, [0, 0], [1, 1], 0.4, [True, False], backend, False, False)
    with pytest.raises(ValueError):  # positions of 4 coordinates
        _core.neighbour_pairs(np.zeros((2, 4)), [0] * 4, [1] * 4, 0.1, [False] * 4, backend)
    with pytest.raises(ValueError):  # lo of the wrong length
        _core.neighbour_pairs(np.zeros((2, 2)), [0, 0, 0], [1, 1], 0.1, [False, False], backend)
    with pytest.raises(ValueError):
        _core.neighbour_pairs(np.zeros((2, 2)), [0, 0], [1, 1], 0.1, [False, False], "no-such-backend")


# ---- deterministic order ---------------------------------------------------------------------------


@pytest.mark.parametrize("radix", [False, True])
def test_deterministic_order_repeats(backend, radix):
    rng = np.random.default_rng(1)
    pos = rng.uniform(0, 1, size=(5000, 3))
    args = (pos, [0, 0, 0], [1, 1, 1], 0.05, [False, False, False], backend, True, radix)
    ids = against_the_rows(len(pos))
    a, b = query(*args, ids=ids), query(*args, ids=ids)
    np.testing.assert_array_equal(a["order"], b["order"])
    np.testing.assert_array_equal(a["cell_start"], b["cell_start"])
    np.testing.assert_array_equal(a["first"], b["first"])
    np.testing.assert_array_equal(a["second"], b["second"])
    # each cell ordered by id, and enough crowded cells for that to mean something
    order, cs = a["order"].astype(np.int64), a["cell_start"]
    counts = np.diff(cs)
    assert np.count_nonzero(counts > 1) > 100
    for c in range(len(cs) - 1):
        assert np.all(np.diff(order[cs[c] : cs[c + 1]]) > 0)
    # the pairs are still the brute-force ones, named by id
    rows = brute_force_pairs(pos, [0, 0, 0], [1, 1, 1], 0.05, [False] * 3)
    assert grid_pairs(a) == {(int(ids[i]), int(ids[j])) for i, j in rows}


@pytest.mark.parametrize("det,radix", VARIANTS)
@pytest.mark.parametrize("dim,periodic", [(2, False), (3, False), (3, True)])
@pytest.mark.parametrize("cells", [1, 2, 3])
def test_walls_in_their_own_block(backend, dim, periodic, cells, det, radix):
    """Walls are binned after the fluid, in a block of cells of their own, and searched within their own radius
    (the pass's r0): every particle's fluid neighbours within the radius and its walls within the wall radius,
    nothing else, and the binned order is the fluid, then the walls, then what is outside."""
    rng = np.random.default_rng(11 + dim + cells)
    n = 1500
    pos = rng.uniform(-0.05, 1.05, size=(n, dim))
    walls = (rng.uniform(size=n) < 0.4).astype(np.uint8)
    lo, hi, radius, wall_radius = [0.0] * dim, [1.0] * dim, 0.12, 0.035
    per = [periodic] * dim
    r = _core.neighbour_pairs(pos, lo, hi, radius, per, backend, det, radix, cells_per_support=cells,
                              walls=walls, wall_radius=wall_radius)  # fmt: skip
    fluid_pairs = brute_force_pairs(pos, lo, hi, radius, per)
    wall_pairs = brute_force_pairs(pos, lo, hi, wall_radius, per)
    expect = {(i, j) for i, j in fluid_pairs if not walls[j]} | {(i, j) for i, j in wall_pairs if walls[j]}
    got = grid_pairs(r)  # random positions: no pair lies at a radius to rounding, so no tie to allow for
    assert not (expect - got) and not (got - expect)
    assert len(expect) > 2 * n and any(walls[j] for _, j in expect)
    order, cs = r["order"].astype(np.int64), r["cell_start"]
    total = (len(cs) - 2) // 2
    inside = r["inside"]
    assert cs[2 * total] == inside and inside + r["outside"] == n
    assert not walls[order[: cs[total]]].any() and walls[order[cs[total] : inside]].all()
    if det:
        for c in range(2 * total + 1):
            assert np.all(np.diff(order[cs[c] : cs[c + 1]]) > 0)


def test_counting_and_radix_agree_in_deterministic_mode(backend):
    rng = np.random.default_rng(2)
    pos = rng.uniform(0, 1, size=(3000, 2))
    ids = against_the_rows(len(pos))
    a = query(pos, [0, 0], [1, 1], 0.04, [True, False], backend, True, False, ids=ids)
    b = query(pos, [0, 0], [1, 1], 0.04, [True, False], backend, True, True, ids=ids)
    np.testing.assert_array_equal(a["order"], b["order"])
    np.testing.assert_array_equal(a["cell_start"], b["cell_start"])
    assert grid_pairs(a) == grid_pairs(b)


@pytest.mark.cuda
@pytest.mark.parametrize("radix", [False, True])
@pytest.mark.parametrize("dim,periodic", [(2, False), (2, True), (3, False), (3, True)])
def test_deterministic_omp_and_cuda_identical(backends, dim, periodic, radix):
    if "cuda" not in backends:
        pytest.skip("no CUDA backend or no visible GPU")
    rng = np.random.default_rng(5)
    pos = rng.uniform(-0.1, 1.1, size=(4000, dim))
    args = (pos, [0.0] * dim, [1.0] * dim, 0.06, [periodic] * dim)
    ids = against_the_rows(len(pos))
    a = query(*args, "omp", True, radix, ids=ids)
    b = query(*args, "cuda", True, radix, ids=ids)
    np.testing.assert_array_equal(a["order"], b["order"])
    np.testing.assert_array_equal(a["cell_start"], b["cell_start"])
    assert (a["inside"], a["outside"]) == (b["inside"], b["outside"])
    assert grid_pairs(a) == grid_pairs(b)
    # the same pair lists, element by element, once sorted
    ka = np.lexsort((a["second"], a["first"]))
    kb = np.lexsort((b["second"], b["first"]))
    np.testing.assert_array_equal(a["first"][ka], b["first"][kb])
    np.testing.assert_array_equal(a["second"][ka], b["second"][kb])
