# SPDX-License-Identifier: BSD-3-Clause
"""The formulas Python needs come from their one home in C++ (bind_formulas.cpp, _core.acoustic_dt): the kernels
integrate to one and their gradient factor is their derivative over r, the hydrostatic density gives back the
hydrostatic pressure through the Tait equation, the Lennard-Jones potential's derivative is the push the pair
loop applies, and the Python callers use them (no copy left)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sphcore import _core
from sphcore.engine.host_gauges import shepard
from sphcore.model import geometry


@pytest.mark.parametrize("kernel", ["wendland", "cubic"])
@pytest.mark.parametrize("dim", [2, 3])
def test_kernels_integrate_to_one_and_their_gradient_is_their_derivative(kernel, dim):
    h = 0.7
    r = np.linspace(0.0, 2 * h, 20001)
    w = np.asarray(_core.kernel_value(kernel, dim, h, r))
    shell = 2 * math.pi * r if dim == 2 else 4 * math.pi * r**2
    assert np.trapezoid(w * shell, r) == pytest.approx(1.0, abs=1e-6)
    assert w[-1] == 0.0 and _core.kernel_value(kernel, dim, h, np.array([2.5 * h]))[0] == 0.0
    mid = r[1:-1]
    derivative = np.gradient(w, r)[1:-1]
    factor = np.asarray(_core.kernel_grad_factor(kernel, dim, h, mid))
    assert np.allclose(factor * mid, derivative, atol=1e-4 * np.abs(derivative).max())


def test_hydrostatic_density_gives_back_the_hydrostatic_pressure():
    rho0, c0, g = 1000.0, 20.0, 9.81
    depth = np.linspace(-0.1, 2.0, 50)
    rho = np.asarray(_core.hydrostatic_density(depth, rho0, c0, g))
    B = rho0 * c0**2 / 7
    pressure = B * ((rho / rho0) ** 7 - 1)
    assert np.allclose(pressure, rho0 * g * np.maximum(depth, 0), rtol=1e-12, atol=1e-9)
    assert np.array_equal(geometry.hydrostatic_density(1.0 - depth, 1.0, rho0, c0, g), rho)


def test_lennard_jones_potential_is_the_push_integrated():
    d0, r0, p1, p2 = 2.0, 0.01, 4, 2
    r = np.linspace(0.3 * r0, 1.2 * r0, 2001)
    phi = np.asarray(_core.lj_potential(r, d0, r0, p1, p2))
    s = r0 / r
    push = np.where(r < r0, d0 * (s**p1 - s**p2) / r**2, 0.0) * r  # the pair loop's factor times |r_ab|
    assert np.allclose(-np.gradient(phi, r)[1:-1], push[1:-1], rtol=2e-3, atol=1e-6 * push.max())
    assert phi[-1] == 0.0 and np.all(phi >= 0)
    with pytest.raises(ValueError, match="p1 > p2"):
        _core.lj_potential(r, d0, r0, 2, 4)


def test_shepard_uses_the_cpp_kernel():
    """Shepard interpolation of a linear field on a lattice is exact, with the kernel C++ evaluates."""
    x, y = np.meshgrid(np.arange(20) * 0.1, np.arange(20) * 0.1)
    pos = np.column_stack([x.ravel(), y.ravel()])
    values = 3 * pos[:, 0] - pos[:, 1]
    got = shepard(np.array([[0.95, 0.95]]), pos, values, np.full(len(pos), 0.01), 0.15)
    assert got[0] == pytest.approx(3 * 0.95 - 0.95, rel=1e-12)
    with pytest.raises(ValueError, match="unknown kernel 'quintic'"):
        _core.kernel_value("quintic", 2, 1.0, np.array([0.5]))
