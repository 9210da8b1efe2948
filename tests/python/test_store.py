# SPDX-License-Identifier: BSD-3-Clause
"""The host particle store (sphcore._core.ParticleStore2f/2d/3f/3d): append, remove, growth, stable ids,
zero-copy numpy views, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from sphcore import _core

STORES = [
    (_core.ParticleStore2f, 2, np.float32),
    (_core.ParticleStore2d, 2, np.float64),
    (_core.ParticleStore3f, 3, np.float32),
    (_core.ParticleStore3d, 3, np.float64),
]
IDS = ["2f", "2d", "3f", "3d"]


@pytest.fixture(params=STORES, ids=IDS)
def store_type(request):
    return request.param


def positions(n: int, dim: int, start: float = 0.0) -> np.ndarray:
    return start + np.arange(n * dim, dtype=float).reshape(n, dim) / 8.0


def test_dim_and_dtypes(store_type):
    cls, dim, real = store_type
    assert cls.dim == dim
    s = cls(4)
    s.append(positions(3, dim))
    assert s.field("pos").dtype == real and s.field("pos").shape == (3, dim)
    assert s.field("vel").dtype == real and s.field("vel").shape == (3, dim)
    assert s.field("rho").dtype == real and s.field("rho").shape == (3,)
    assert s.field("id").dtype == np.uint64
    assert s.field("kind").dtype == np.uint8


def test_empty_store(store_type):
    cls, dim, _ = store_type
    s = cls()
    assert s.size == 0 and s.capacity == 0 and s.next_id == 0
    assert s.field("pos").shape == (0, dim)
    assert s.field("id").shape == (0,)
    s.append(np.zeros((0, dim)))
    assert s.size == 0 and s.next_id == 0
    s.remove(np.zeros(0, dtype=bool))
    assert s.size == 0


def test_append_values_and_defaults(store_type):
    cls, dim, real = store_type
    s = cls(8)
    pos = positions(3, dim)
    s.append(pos)
    np.testing.assert_array_equal(s.field("pos"), pos.astype(real))
    np.testing.assert_array_equal(s.field("vel"), np.zeros((3, dim)))
    np.testing.assert_array_equal(s.field("rho"), np.full(3, 1000.0))  # the binding's default density
    np.testing.assert_array_equal(s.field("kind"), np.zeros(3))
    np.testing.assert_array_equal(s.field("id"), [0, 1, 2])

    vel = -positions(2, dim)
    rho = np.array([998.0, 1002.5])
    s.append(positions(2, dim, start=10.0), vel=vel, rho=rho, kind=np.array([1, 0], dtype=np.uint8))
    assert s.size == 5 and s.next_id == 5
    np.testing.assert_array_equal(s.field("pos")[3:], positions(2, dim, start=10.0).astype(real))
    np.testing.assert_array_equal(s.field("vel")[3:], vel.astype(real))
    np.testing.assert_array_equal(s.field("rho")[3:], rho.astype(real))
    np.testing.assert_array_equal(s.field("kind"), [0, 0, 0, 1, 0])
    np.testing.assert_array_equal(s.field("id"), [0, 1, 2, 3, 4])


def test_remove_keeps_order_and_ids(store_type):
    cls, dim, real = store_type
    s = cls()
    pos = positions(8, dim)
    kind = np.array([0, 1, 0, 1, 0, 1, 0, 1], dtype=np.uint8)
    s.append(pos, rho=np.arange(8, dtype=float) + 990, kind=kind)
    mask = np.array([True, False, False, True, False, False, False, True])
    s.remove(mask)
    assert s.size == 5
    keep = ~mask
    np.testing.assert_array_equal(s.field("id"), np.nonzero(keep)[0])
    np.testing.assert_array_equal(s.field("pos"), pos[keep].astype(real))
    np.testing.assert_array_equal(s.field("rho"), (np.arange(8) + 990)[keep].astype(real))
    np.testing.assert_array_equal(s.field("kind"), kind[keep])
    # removing nothing changes nothing; removing everything empties the store
    s.remove(np.zeros(5, dtype=bool))
    assert s.size == 5
    s.remove(np.ones(5, dtype=bool))
    assert s.size == 0 and s.field("pos").shape == (0, dim)


def test_ids_never_reused(store_type):
    cls, dim, _ = store_type
    s = cls()
    s.append(positions(4, dim))
    s.remove(np.array([False, False, True, True]))  # drop the newest ids 2 and 3
    assert s.next_id == 4
    s.append(positions(3, dim))
    ids = s.field("id")
    np.testing.assert_array_equal(ids, [0, 1, 4, 5, 6])
    assert len(np.unique(ids)) == len(ids)
    s.remove(np.ones(s.size, dtype=bool))
    s.append(positions(1, dim))
    np.testing.assert_array_equal(s.field("id"), [7])


def test_growth_past_capacity(store_type):
    cls, dim, real = store_type
    s = cls(4)
    assert s.capacity == 4
    realloc0 = s.reallocations
    s.append(positions(3, dim))
    assert s.capacity == 4 and s.reallocations == realloc0
    s.append(positions(5, dim, start=100.0))  # 8 > 4
    assert s.size == 8
    assert s.capacity >= 8
    assert s.reallocations == realloc0 + 1
    # the content survived the move
    np.testing.assert_array_equal(s.field("pos")[:3], positions(3, dim).astype(real))
    np.testing.assert_array_equal(s.field("pos")[3:], positions(5, dim, start=100.0).astype(real))
    np.testing.assert_array_equal(s.field("id"), np.arange(8))
    # a steady inflow reallocates O(log N) times, not once per append (growth >= 1.5x)
    before = s.reallocations
    for k in range(200):
        s.append(positions(1, dim, start=float(k)))
    assert s.size == 208
    assert s.reallocations - before <= 12
    np.testing.assert_array_equal(s.field("id"), np.arange(208))


def test_reserve(store_type):
    cls, dim, _ = store_type
    s = cls()
    s.append(positions(3, dim))
    s.reserve(100)
    assert s.capacity == 100 and s.size == 3
    s.reserve(10)  # never shrinks
    assert s.capacity == 100
    with pytest.raises(ValueError):
        s.reserve(-1)


def test_views_share_memory(store_type):
    cls, dim, real = store_type
    s = cls(16)
    s.append(positions(5, dim))
    for name in ("pos", "vel", "rho", "id", "kind"):
        v1, v2 = s.field(name), s.field(name)
        assert np.shares_memory(v1, v2), f"two views of {name} do not share memory"
    v = s.field("pos")
    v[2, 0] = 42.5
    v[4] = -1.25
    fresh = s.field("pos")
    assert fresh[2, 0] == real(42.5)
    np.testing.assert_array_equal(fresh[4], np.full(dim, -1.25, dtype=real))
    r = s.field("rho")
    r[:] = 777.0
    np.testing.assert_array_equal(s.field("rho"), np.full(5, 777.0, dtype=real))
    vel = s.field("vel")
    vel[1, dim - 1] = 3.0
    assert s.field("vel")[1, dim - 1] == 3.0
    # the store sees the write too: it survives a remove, which moves the data
    s.remove(np.array([True, False, False, False, False]))
    np.testing.assert_array_equal(s.field("pos")[1, 0], real(42.5))
    assert s.field("vel")[0, dim - 1] == 3.0


def test_view_readable_after_reallocation(store_type):
    cls, dim, real = store_type
    s = cls(4)
    s.append(positions(4, dim))
    old = s.field("pos")
    old_ids = s.field("id")
    before = old.copy()
    realloc = s.reallocations
    s.append(positions(50, dim, start=7.0))
    assert s.reallocations > realloc
    # the old view is still valid memory (kept alive by the view) with the old contents
    np.testing.assert_array_equal(old, before.astype(real))
    np.testing.assert_array_equal(old_ids, np.arange(4))
    assert float(old.sum()) == pytest.approx(float(before.sum()))
    old[0, 0] = 123.0  # writing to the orphaned memory must not crash or reach the store
    new = s.field("pos")
    assert new.shape == (54, dim)
    assert not np.shares_memory(old, new)
    np.testing.assert_array_equal(new[:4], before.astype(real))
    # a view survives the store itself
    del s
    assert old[1].tolist() == before[1].astype(real).tolist()


def test_bad_shapes_raise(store_type):
    cls, dim, _ = store_type
    s = cls()
    s.append(positions(2, dim))
    other = 5 - dim  # 3 for a 2D store, 2 for a 3D one
    with pytest.raises(ValueError):
        s.append(np.zeros((3, other)))
    with pytest.raises(ValueError):
        s.append(np.zeros(dim))
    with pytest.raises(ValueError):
        s.append(np.zeros((2, dim, 1)))
    with pytest.raises(ValueError):
        s.append(np.zeros((2, dim)), vel=np.zeros((3, dim)))
    with pytest.raises(ValueError):
        s.append(np.zeros((2, dim)), vel=np.zeros((2, other)))
    with pytest.raises(ValueError):
        s.append(np.zeros((2, dim)), rho=np.zeros(3))
    with pytest.raises(ValueError):
        s.append(np.zeros((2, dim)), kind=np.zeros(1, dtype=np.uint8))
    with pytest.raises(ValueError):
        s.append(np.zeros((2, dim)), kind=np.array([0, 3], dtype=np.uint8))  # 0 fluid, 1 wall, 2 halo
    with pytest.raises(ValueError):
        s.remove(np.zeros(3, dtype=bool))
    with pytest.raises(ValueError):
        s.remove(np.zeros((2, 1), dtype=bool))
    with pytest.raises(ValueError):
        s.field("acc")
    # nothing of the failed calls reached the store
    assert s.size == 2 and s.next_id == 2
    np.testing.assert_array_equal(s.field("id"), [0, 1])
