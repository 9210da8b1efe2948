// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file kernels.hpp
/// \brief Smoothing kernels. Each kernel is a small struct of precomputed constants with
///   W(r)             the kernel value,
///   grad_factor(r)   (dW/dr) / r, so that the gradient is grad_a W_ab = grad_factor(r) * r_ab
///                    (no division by r: well defined at r -> 0 for Wendland),
/// and a support of 2h. This is the reference family: a new kernel follows the same shape.

#include "config.hpp"

namespace sphcore {
/// Wendland C2 (Wendland 1995): W = sigma (1 - q/2)^4 (2q + 1), q = r/h < 2.
/// sigma = 7/(4 pi h^2) in 2D, 21/(16 pi h^3) in 3D. Positive everywhere in its support (no pairing instability).
template <class Real, int Dim> struct WendlandC2
{
    static constexpr const char* name = "wendland";
    Real inv_h, sigma, grad_coef;

    static WendlandC2 make(Real h)
    {
        const double pi = 3.14159265358979323846;
        const double hd = h;
        const double s = Dim == 2 ? 7.0 / (4.0 * pi * hd * hd) : 21.0 / (16.0 * pi * hd * hd * hd);
        return {Real(1.0 / hd), Real(s), Real(-5.0 * s / (hd * hd))};
    }
    SPHCORE_INLINE Real W(Real r) const
    {
        const Real q = r * inv_h;
        if (q >= Real(2))
            return Real(0);
        const Real t = Real(1) - Real(0.5) * q;
        const Real t2 = t * t;
        return sigma * t2 * t2 * (Real(2) * q + Real(1));
    }
    SPHCORE_INLINE Real grad_factor(Real r) const
    {
        const Real q = r * inv_h;
        if (q >= Real(2))
            return Real(0);
        const Real t = Real(1) - Real(0.5) * q;
        return grad_coef * t * t * t;
    }
};

/// Cubic B-spline (Monaghan & Lattanzio 1985), support 2h.
/// sigma = 10/(7 pi h^2) in 2D, 1/(pi h^3) in 3D.
template <class Real, int Dim> struct CubicSpline
{
    static constexpr const char* name = "cubic";
    Real inv_h, sigma, grad_coef;

    static CubicSpline make(Real h)
    {
        const double pi = 3.14159265358979323846;
        const double hd = h;
        const double s = Dim == 2 ? 10.0 / (7.0 * pi * hd * hd) : 1.0 / (pi * hd * hd * hd);
        return {Real(1.0 / hd), Real(s), Real(s / (hd * hd))};
    }
    SPHCORE_INLINE Real W(Real r) const
    {
        const Real q = r * inv_h;
        if (q >= Real(2))
            return Real(0);
        if (q < Real(1))
            return sigma * (Real(1) - Real(1.5) * q * q + Real(0.75) * q * q * q);
        const Real t = Real(2) - q;
        return sigma * Real(0.25) * t * t * t;
    }
    SPHCORE_INLINE Real grad_factor(Real r) const
    {
        const Real q = r * inv_h;
        if (q >= Real(2))
            return Real(0);
        if (q < Real(1))
            return grad_coef * (Real(-3) + Real(2.25) * q);
        const Real t = Real(2) - q;
        // q >= 1 here, so the division is safe.
        return grad_coef * Real(-0.75) * t * t / q;
    }
};

/// The kernel axis's choices (effects.json): wendland, cubic.
struct KernelWendland
{
    template <class Real, int Dim> using type = WendlandC2<Real, Dim>;
};
struct KernelCubic
{
    template <class Real, int Dim> using type = CubicSpline<Real, Dim>;
};
} // namespace sphcore
