// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
/// \file test_decomposition.cpp
/// \brief The domain boxes' geometry (issue 13, cpp/sphcore/domain_boxes.hpp), which every domain's solver runs on
/// its device to pick migrants and halos: every position has exactly one owner (a NaN goes to domain 0), and a
/// position is near a box exactly when, on every axis, its distance to the box (the shorter way round on a
/// periodic axis) is below the halo width, against brute force.
#include "check.hpp"
#include "sphcore/domain_boxes.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace sphcore::test {
namespace {
constexpr double inf = std::numeric_limits<double>::infinity();

/// 3 x 2 boxes of [0, 1) x [0, 0.5): three slabs along x, each cut in two along y at its own place.
struct SixBoxes
{
    std::vector<double> lo, hi;
    SixBoxes()
    {
        const double x_cuts[4] = {-inf, 0.3, 0.55, inf};
        const double y_cuts[3] = {0.2, 0.25, 0.31};
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 2; ++j)
            {
                lo.push_back(x_cuts[i]);
                lo.push_back(j == 0 ? -inf : y_cuts[i]);
                hi.push_back(x_cuts[i + 1]);
                hi.push_back(j == 0 ? y_cuts[i] : inf);
            }
    }
    DomainBoxes<2> boxes(bool periodic_x, double width) const
    {
        DomainBoxes<2> g;
        g.lo = lo.data();
        g.hi = hi.data();
        g.count = 6;
        g.width = width;
        g.periodic[0] = periodic_x;
        g.period_lo[0] = 0.0;
        g.period_hi[0] = 1.0;
        return g;
    }
};

/// The distance from x to [l, h) along one axis, round a period of 1 when periodic.
double gap(double x, double l, double h, bool periodic)
{
    const auto outside = [&](double v) { return std::fmax(std::fmax(l - v, v - h), 0.0); };
    if (!periodic)
        return outside(x);
    l = std::fmax(l, 0.0);
    h = std::fmin(h, 1.0);
    return std::fmin(outside(x), std::fmin(outside(x - 1.0), outside(x + 1.0)));
}
} // namespace

void one_owner_each()
{
    const SixBoxes six;
    const DomainBoxes<2> g = six.boxes(false, 0.05);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-0.2, 1.2);
    for (int k = 0; k < 20000; ++k)
    {
        const double x[2] = {u(rng), u(rng) * 0.5};
        int holders = 0;
        for (int d = 0; d < 6; ++d)
            holders += g.contains(d, x) ? 1 : 0;
        SPHCORE_CHECK(holders == 1);
        SPHCORE_CHECK(g.contains(g.owner(x), x));
        SPHCORE_CHECK(g.near(g.owner(x), x)); // the owned are among the near
    }
    const double nan[2] = {std::nan(""), 0.1};
    SPHCORE_CHECK(g.owner(nan) == 0);
}
SPHCORE_TEST("every position has one owner, a NaN domain 0", one_owner_each);

void near_against_brute_force(bool periodic)
{
    const SixBoxes six;
    const double width = 0.06;
    const DomainBoxes<2> g = six.boxes(periodic, width);
    std::mt19937 rng(periodic ? 7 : 5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int round_the_period = 0;
    for (int k = 0; k < 20000; ++k)
    {
        const double x[2] = {u(rng), u(rng) * 0.5};
        for (int d = 0; d < 6; ++d)
        {
            const bool expected = gap(x[0], six.lo[2 * d], six.hi[2 * d], periodic) < width &&
                                  gap(x[1], six.lo[2 * d + 1], six.hi[2 * d + 1], false) < width;
            SPHCORE_CHECK(g.near(d, x) == expected);
            round_the_period += expected && d < 2 && x[0] > 0.94 ? 1 : 0;
        }
    }
    SPHCORE_CHECK((round_the_period > 0) == periodic); // the first slab's halos reach past the far end
}
void near_open()
{
    near_against_brute_force(false);
}
void near_periodic()
{
    near_against_brute_force(true);
}
SPHCORE_TEST("near a box exactly within the halo width of it, against brute force", near_open);
SPHCORE_TEST("the same round a periodic axis", near_periodic);
} // namespace sphcore::test

int main()
{
    return sphcore::test::run_tests("decomposition/omp");
}
