// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
/// \file test_store.hpp
/// \brief Particle store: insert, remove, grow past capacity, ids unique, permute keeps fields with ids.
#include "check.hpp"
#include "sphcore/particle_store.hpp"

#include <algorithm>
#include <random>
#include <set>

namespace sphcore::test {
template <class B> std::vector<Vec<double, 3>> host_positions(ParticleStore<B, double, 3>& s)
{
    std::vector<Vec<double, 3>> x(static_cast<std::size_t>(s.size()));
    s.pos().copy_to_host(x.data(), x.size());
    return x;
}
template <class B> std::vector<ParticleId> host_ids(ParticleStore<B, double, 3>& s)
{
    std::vector<ParticleId> id(static_cast<std::size_t>(s.size()));
    s.id().copy_to_host(id.data(), id.size());
    return id;
}

template <class B> void store_insert_remove_grow()
{
    ParticleStore<B, double, 3> s(4);
    SPHCORE_CHECK(s.size() == 0 && s.capacity() == 4);
    std::vector<Vec<double, 3>> x(10);
    std::vector<Kind> k(10, Kind::Fluid);
    for (int i = 0; i < 10; ++i)
        x[i] = {{double(i), 2.0 * i, 0.5}};
    s.append(3, x.data(), nullptr, nullptr, k.data(), 1000.0);
    SPHCORE_CHECK(s.size() == 3 && s.capacity() == 4);
    const int reallocs = s.reallocations();
    s.append(7, x.data() + 3, nullptr, nullptr, k.data(), 1000.0); // past capacity
    SPHCORE_CHECK(s.size() == 10 && s.capacity() >= 10);
    SPHCORE_CHECK(s.reallocations() == reallocs + 1);
    auto ids = host_ids(s);
    auto pos = host_positions(s);
    bool ok = true;
    for (int i = 0; i < 10; ++i)
        ok = ok && ids[i] == ParticleId(i) && pos[i][0] == double(i) && pos[i][1] == 2.0 * i;
    SPHCORE_CHECK(ok);
    // Densities default to the given value, velocities to zero.
    std::vector<double> rho(10);
    s.rho().copy_to_host(rho.data(), 10);
    SPHCORE_CHECK(std::all_of(rho.begin(), rho.end(), [](double r) { return r == 1000.0; }));

    // Remove every third particle: the others keep order and ids.
    std::vector<Index> flag(10);
    for (int i = 0; i < 10; ++i)
        flag[i] = (i % 3 == 0);
    Buffer<Index, B> dflag(10);
    dflag.copy_from_host(flag.data(), 10);
    s.remove_flagged(dflag.data());
    SPHCORE_CHECK(s.size() == 6);
    ids = host_ids(s);
    pos = host_positions(s);
    const std::vector<ParticleId> expect = {1, 2, 4, 5, 7, 8};
    SPHCORE_CHECK(ids == expect);
    ok = true;
    for (int j = 0; j < 6; ++j)
        ok = ok && pos[j][0] == double(expect[j]);
    SPHCORE_CHECK(ok);

    // New particles never reuse ids.
    s.append(2, x.data(), nullptr, nullptr, k.data(), 1000.0);
    ids = host_ids(s);
    std::set<ParticleId> unique(ids.begin(), ids.end());
    SPHCORE_CHECK(unique.size() == ids.size());
    SPHCORE_CHECK(ids[6] == 10 && ids[7] == 11);

    // Many small inserts reallocate O(log n) times.
    const int before = s.reallocations();
    for (int i = 0; i < 2000; ++i)
        s.append(1, x.data(), nullptr, nullptr, k.data(), 1000.0);
    SPHCORE_CHECK(s.reallocations() - before < 20);
    SPHCORE_CHECK_THROWS(s.append(-1, x.data(), nullptr, nullptr, k.data()), InputError);
}

template <class B> void store_permute_keeps_ids()
{
    const Index n = 1001;
    ParticleStore<B, double, 3> s;
    std::vector<Vec<double, 3>> x(n), v(n);
    std::vector<double> rho(n);
    std::vector<Kind> k(n);
    for (Index i = 0; i < n; ++i)
    {
        x[i] = {{double(i), 0, 0}};
        v[i] = {{0, double(i), 0}};
        rho[i] = 1000 + i;
        k[i] = i % 2 ? Kind::Wall : Kind::Fluid;
    }
    s.append(n, x.data(), v.data(), rho.data(), k.data());
    std::vector<Index> perm(n);
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), std::mt19937(3));
    Buffer<Index, B> dperm(n);
    dperm.copy_from_host(perm.data(), n);
    s.permute(dperm.data(), n);
    auto ids = host_ids(s);
    auto pos = host_positions(s);
    std::vector<Vec<double, 3>> vel(n);
    s.vel().copy_to_host(vel.data(), n);
    std::vector<double> r(n);
    s.rho().copy_to_host(r.data(), n);
    std::vector<Kind> kk(n);
    s.kind().copy_to_host(kk.data(), n);
    bool ok = true;
    for (Index j = 0; j < n; ++j)
    {
        const auto id = static_cast<Index>(ids[j]);
        ok = ok && id == perm[j] && pos[j][0] == double(id) && vel[j][1] == double(id) && r[j] == 1000 + id &&
             kk[j] == (id % 2 ? Kind::Wall : Kind::Fluid);
    }
    SPHCORE_CHECK(ok);
}

SPHCORE_TEST("store insert, remove, grow, unique ids", store_insert_remove_grow<TestBackend>);
SPHCORE_TEST("store permute keeps every field with its id", store_permute_keeps_ids<TestBackend>);
} // namespace sphcore::test
