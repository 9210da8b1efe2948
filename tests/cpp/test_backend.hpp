// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
/// \file test_backend.hpp
/// \brief Backend primitives against a serial reference on random data (sizes 0, 1, odd, large).
/// Written once; compiled for every backend with TestBackend set (see CMakeLists.txt here).
#include "check.hpp"
#include "sphcore/buffer.hpp"

#include <algorithm>
#include <numeric>
#include <random>

namespace sphcore::test {
inline const std::vector<Index> sizes = {0, 1, 2, 7, 4095, 4097, 100003, 1 << 20};

template <class B> void backend_parallel_for()
{
    for (Index n : sizes)
    {
        Buffer<Index, B> out(static_cast<std::size_t>(n) + 1);
        Index* o = out.data();
        parallel_for(B{}, n, SPHCORE_LAMBDA(Index i) { o[i] = 3 * i + 1; });
        std::vector<Index> h(static_cast<std::size_t>(n));
        out.copy_to_host(h.data(), h.size());
        bool ok = true;
        for (Index i = 0; i < n; ++i)
            ok = ok && h[i] == 3 * i + 1;
        SPHCORE_CHECK(ok);
    }
}

template <class B> void backend_reduce()
{
    std::mt19937 rng(42);
    for (Index n : sizes)
    {
        std::vector<double> h(static_cast<std::size_t>(n));
        std::uniform_real_distribution<double> u(-1, 1);
        for (auto& x : h)
            x = u(rng);
        Buffer<double, B> d(h.size());
        d.copy_from_host(h.data(), h.size());
        const double* p = d.data();
        const double sum = reduce(B{}, n, 0.0, SumOp<double>{}, SPHCORE_LAMBDA(Index i) { return p[i]; });
        const double mx = reduce(B{}, n, -1e300, MaxOp<double>{}, SPHCORE_LAMBDA(Index i) { return p[i]; });
        const double mn = reduce(B{}, n, 1e300, MinOp<double>{}, SPHCORE_LAMBDA(Index i) { return p[i]; });
        const Index count =
            reduce(B{}, n, Index(0), SumOp<Index>{}, SPHCORE_LAMBDA(Index i)->Index { return p[i] > 0; });
        double ref_sum = 0, ref_max = -1e300, ref_min = 1e300;
        Index ref_count = 0;
        for (double x : h)
        {
            ref_sum += x;
            ref_max = std::max(ref_max, x);
            ref_min = std::min(ref_min, x);
            ref_count += x > 0;
        }
        SPHCORE_CHECK_CLOSE(sum, ref_sum, 1e-9 * (1 + n));
        SPHCORE_CHECK(mx == ref_max);
        SPHCORE_CHECK(mn == ref_min);
        SPHCORE_CHECK(count == ref_count);
        // Deterministic: the same input gives bitwise the same sum.
        const double again = reduce(B{}, n, 0.0, SumOp<double>{}, SPHCORE_LAMBDA(Index i) { return p[i]; });
        SPHCORE_CHECK(again == sum);
    }
}

template <class B> void backend_scan()
{
    std::mt19937 rng(7);
    for (Index n : sizes)
    {
        std::vector<Index> h(static_cast<std::size_t>(n));
        for (auto& x : h)
            x = static_cast<Index>(rng() % 5);
        Buffer<Index, B> d(h.size() + 1), out(h.size() + 1);
        d.copy_from_host(h.data(), h.size());
        const Index total = exclusive_scan(B{}, d.data(), out.data(), n);
        std::vector<Index> got(h.size());
        out.copy_to_host(got.data(), got.size());
        Index s = 0;
        bool ok = true;
        for (Index i = 0; i < n; ++i)
        {
            ok = ok && got[i] == s;
            s += h[i];
        }
        SPHCORE_CHECK(ok);
        SPHCORE_CHECK(total == s);
        // In place.
        exclusive_scan(B{}, d.data(), d.data(), n);
        std::vector<Index> inplace(h.size());
        d.copy_to_host(inplace.data(), inplace.size());
        SPHCORE_CHECK(inplace == got);
    }
}

template <class B> void backend_sorts()
{
    std::mt19937 rng(11);
    for (Index n : sizes)
    {
        const Index nkeys = 1 + static_cast<Index>(n / 3);
        std::vector<Index> key(static_cast<std::size_t>(n));
        for (auto& k : key)
            k = static_cast<Index>(rng() % nkeys);
        Buffer<Index, B> dkey(key.size() + 1), rank(key.size() + 1), perm(key.size() + 1),
            start(static_cast<std::size_t>(nkeys) + 1);
        dkey.copy_from_host(key.data(), key.size());
        counting_sort(B{}, dkey.data(), n, nkeys, start.data(), rank.data(), perm.data());
        std::vector<Index> p(key.size()), st(static_cast<std::size_t>(nkeys) + 1);
        perm.copy_to_host(p.data(), p.size());
        start.copy_to_host(st.data(), st.size());
        // perm is a permutation, sorted by key, and bins start where the reference says.
        std::vector<Index> seen(p);
        std::sort(seen.begin(), seen.end());
        bool is_perm = true;
        for (Index i = 0; i < n; ++i)
            is_perm = is_perm && seen[i] == i;
        SPHCORE_CHECK(is_perm);
        bool sorted = true;
        for (Index j = 1; j < n; ++j)
            sorted = sorted && key[p[j - 1]] <= key[p[j]];
        SPHCORE_CHECK(sorted);
        std::vector<Index> count(static_cast<std::size_t>(nkeys) + 1, 0);
        for (Index k : key)
            ++count[k + 1];
        std::partial_sum(count.begin(), count.end(), count.begin());
        SPHCORE_CHECK(st == count);
        if (std::is_same_v<B, Host>)
        {
            bool stable = true;
            for (Index j = 1; j < n; ++j)
                stable = stable && (key[p[j - 1]] < key[p[j]] || p[j - 1] < p[j]);
            SPHCORE_CHECK(stable);
        }
        // Radix sort of pairs gives the same keys in order and values that follow them.
        Buffer<Index, B> rkey(key.size() + 1), rval(key.size() + 1);
        rkey.copy_from_host(key.data(), key.size());
        Index* rv = rval.data();
        parallel_for(B{}, n, SPHCORE_LAMBDA(Index i) { rv[i] = i; });
        radix_sort_pairs(B{}, rkey.data(), rval.data(), n, 31);
        std::vector<Index> sk(key.size()), sv(key.size());
        rkey.copy_to_host(sk.data(), sk.size());
        rval.copy_to_host(sv.data(), sv.size());
        bool radix_ok = true;
        for (Index j = 0; j < n; ++j)
            radix_ok = radix_ok && key[sv[j]] == sk[j] &&
                       (j == 0 || (sk[j - 1] < sk[j] || (sk[j - 1] == sk[j] && sv[j - 1] < sv[j])));
        SPHCORE_CHECK(radix_ok);
    }
}

/// reduce() allocates nothing per call: its partial results live in kept scratch (on CUDA it used to allocate and
/// free device memory on every call, a synchronising cudaMalloc/cudaFree pair per reduction).
template <class B> void backend_reduce_allocates_nothing()
{
    const Index n = 100003;
    Buffer<double, B> d(static_cast<std::size_t>(n));
    double* p = d.data();
    parallel_for(B{}, n, SPHCORE_LAMBDA(Index i) { p[i] = 0.5 * i; });
    auto counter = std::make_shared<MemoryCounter>();
    MemoryScope counted(counter);
    (void)reduce(B{}, n, 0.0, SumOp<double>{}, SPHCORE_LAMBDA(Index i) { return p[i]; }); // may grow scratch once
    const std::int64_t before = counter->stats().allocations;
    double total = 0;
    for (int k = 0; k < 50; ++k)
        total += reduce(B{}, n, 0.0, SumOp<double>{}, SPHCORE_LAMBDA(Index i) { return p[i]; });
    SPHCORE_CHECK(counter->stats().allocations == before);
    SPHCORE_CHECK_CLOSE(total, 50 * 0.5 * double(n) * double(n - 1) / 2, 1e-6 * total);
}

/// Buffers charge the innermost scope's counter and credit it back when freed, wherever they are freed.
template <class B> void backend_memory_counted()
{
    auto outer = std::make_shared<MemoryCounter>(), inner = std::make_shared<MemoryCounter>();
    MemoryScope a(outer);
    Buffer<float, B> x(1000);
    {
        MemoryScope b(inner);
        Buffer<double, B> y(500);
        SPHCORE_CHECK(inner->stats().current_bytes == 4000 && outer->stats().current_bytes == 4000);
        x.resize(2000); // charged to the inner scope now; the old 4000 bytes go back to the outer
        SPHCORE_CHECK(inner->stats().current_bytes == 12000 && outer->stats().current_bytes == 0);
        SPHCORE_CHECK(inner->stats().peak_bytes == 12000);
    }
    SPHCORE_CHECK(inner->stats().current_bytes == 8000); // y freed, x still held
    x = Buffer<float, B>();
    SPHCORE_CHECK(inner->stats().current_bytes == 0 && inner->stats().allocations == 2);
    SPHCORE_CHECK(outer->stats().peak_bytes == 4000);
}

SPHCORE_TEST("parallel_for", backend_parallel_for<TestBackend>);
SPHCORE_TEST("reduce allocates nothing per call", backend_reduce_allocates_nothing<TestBackend>);
SPHCORE_TEST("buffers charge their scope's memory counter", backend_memory_counted<TestBackend>);
SPHCORE_TEST("reduce", backend_reduce<TestBackend>);
SPHCORE_TEST("exclusive_scan", backend_scan<TestBackend>);
SPHCORE_TEST("counting_sort and radix_sort_pairs", backend_sorts<TestBackend>);
} // namespace sphcore::test
