// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
/// \file test_decomposition.cpp
/// \brief Slab decomposition (issue 13, first part): every particle has exactly one owner, the halo sends reach
/// every pair of particles closer than the halo width across a cut (against brute force, periodic too), and
/// rebalancing a dam break's column (all particles in the first quarter) evens the counts.
#include "check.hpp"
#include "sphcore/decomposition.hpp"
#include "sphcore/error.hpp"

#include <random>
#include <set>

namespace sphcore::test
{
void owners_and_halo_against_brute_force(bool periodic)
{
    std::mt19937 rng(periodic ? 5 : 3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double halo = 0.06;
    for (int ranks : {1, 2, 3, 5})
    {
        SlabDecomposition slabs(0, 0.0, 1.0, periodic, ranks, halo);
        std::vector<double> x(3000);
        for (auto& v : x)
            v = u(rng);
        std::vector<int> owned(static_cast<std::size_t>(ranks), 0);
        for (double v : x)
        {
            const int r = slabs.owner(v);
            SPHCORE_CHECK(r >= 0 && r < ranks);
            ++owned[static_cast<std::size_t>(r)];
        }
        int total = 0;
        for (int c : owned)
            total += c;
        SPHCORE_CHECK(total == int(x.size())); // one owner each: none lost, none twice
        // every pair closer than the halo with different owners: each is sent to the other's owner
        bool complete = true, minimal = true;
        for (std::size_t i = 0; i < x.size(); ++i)
        {
            int targets[2];
            const int n = slabs.halo_targets(x[i], targets);
            const std::set<int> sent(targets, targets + n);
            minimal = minimal && !sent.count(slabs.owner(x[i])) && n <= 2;
            for (std::size_t j = 0; j < x.size(); ++j)
            {
                double d = std::fabs(x[i] - x[j]);
                if (periodic)
                    d = std::min(d, 1.0 - d);
                const int rj = slabs.owner(x[j]);
                if (d < halo && rj != slabs.owner(x[i]))
                    complete = complete && sent.count(rj) == 1;
            }
        }
        SPHCORE_CHECK(complete);
        SPHCORE_CHECK(minimal);
    }
}
void owners_and_halo() { owners_and_halo_against_brute_force(false); }
void owners_and_halo_periodic() { owners_and_halo_against_brute_force(true); }
SPHCORE_TEST("one owner per particle; halo sends complete against brute force", owners_and_halo);
SPHCORE_TEST("the same through a periodic axis", owners_and_halo_periodic);

void rebalance_a_dam_break()
{
    // a column in the first quarter of a 1.6 m tank: equal slabs put all of it on the first of 4 ranks
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0.0, 0.4);
    std::vector<double> x(40000);
    for (auto& v : x)
        v = u(rng);
    SlabDecomposition slabs(0, 0.0, 1.6, false, 4, 0.02);
    SPHCORE_CHECK(slabs.owner(0.39) == 0);
    const double balance = slabs.rebalance(x);
    SPHCORE_CHECK(balance < 1.01);
    for (int r = 0; r < 4; ++r)
        SPHCORE_CHECK(slabs.cuts()[r + 1] - slabs.cuts()[r] >= 0.02 - 1e-12); // every slab >= the halo
    SPHCORE_CHECK(slabs.cuts().front() == 0.0 && slabs.cuts().back() == 1.6);
    // all particles in one thin sheet: the slabs keep the halo width, the last ones are empty
    std::vector<double> sheet(1000, 0.1);
    slabs.rebalance(sheet);
    for (int r = 0; r < 4; ++r)
        SPHCORE_CHECK(slabs.cuts()[r + 1] - slabs.cuts()[r] >= 0.02 - 1e-12);
}
SPHCORE_TEST("rebalancing a dam break's column evens the counts; slabs stay >= the halo wide", rebalance_a_dam_break);

void refuses_too_many_ranks()
{
    SPHCORE_CHECK_THROWS(SlabDecomposition(0, 0.0, 0.1, false, 8, 0.02), InputError);
    double lo[3] = {0, 0, 0}, hi[3] = {1.6, 0.6, 0.8};
    SPHCORE_CHECK(longest_axis(lo, hi, 3) == 0);
}
SPHCORE_TEST("a domain too short for the ranks is refused; the slab axis is the longest", refuses_too_many_ranks);
} // namespace sphcore::test

int main() { return sphcore::test::run_tests("decomposition/omp"); }
