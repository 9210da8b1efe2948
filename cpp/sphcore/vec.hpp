// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file vec.hpp
/// \brief A small fixed-size vector for 2D and 3D particle arithmetic, usable on host and device.

#include "config.hpp"

#include <cmath>

namespace sphcore {
template <class Real, int Dim> struct Vec
{
    Real c[Dim];

    SPHCORE_INLINE Real& operator[](int i) { return c[i]; }
    SPHCORE_INLINE const Real& operator[](int i) const { return c[i]; }

    SPHCORE_INLINE static Vec zero()
    {
        Vec v;
        for (int i = 0; i < Dim; ++i)
            v.c[i] = Real(0);
        return v;
    }
    SPHCORE_INLINE Vec& operator+=(const Vec& o)
    {
        for (int i = 0; i < Dim; ++i)
            c[i] += o.c[i];
        return *this;
    }
    SPHCORE_INLINE Vec& operator-=(const Vec& o)
    {
        for (int i = 0; i < Dim; ++i)
            c[i] -= o.c[i];
        return *this;
    }
    SPHCORE_INLINE Vec& operator*=(Real s)
    {
        for (int i = 0; i < Dim; ++i)
            c[i] *= s;
        return *this;
    }
};

template <class Real, int Dim> SPHCORE_INLINE Vec<Real, Dim> operator+(Vec<Real, Dim> a, const Vec<Real, Dim>& b)
{
    return a += b;
}
template <class Real, int Dim> SPHCORE_INLINE Vec<Real, Dim> operator-(Vec<Real, Dim> a, const Vec<Real, Dim>& b)
{
    return a -= b;
}
template <class Real, int Dim> SPHCORE_INLINE Vec<Real, Dim> operator*(Vec<Real, Dim> a, Real s)
{
    return a *= s;
}
template <class Real, int Dim> SPHCORE_INLINE Vec<Real, Dim> operator*(Real s, Vec<Real, Dim> a)
{
    return a *= s;
}

template <class Real, int Dim> SPHCORE_INLINE Real dot(const Vec<Real, Dim>& a, const Vec<Real, Dim>& b)
{
    Real s = Real(0);
    for (int i = 0; i < Dim; ++i)
        s += a.c[i] * b.c[i];
    return s;
}
template <class Real, int Dim> SPHCORE_INLINE Real norm2(const Vec<Real, Dim>& a)
{
    return dot(a, a);
}
} // namespace sphcore
