// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file bench_common.hpp
/// \brief Timing and table output shared by the benchmark executables.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace sphcore::bench {
/// Median of repeated timings of f (seconds), after one warm-up call.
template <class F> double median_seconds(int repeats, F&& f)
{
    f();
    std::vector<double> t;
    for (int r = 0; r < repeats; ++r)
    {
        const auto a = std::chrono::steady_clock::now();
        f();
        t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

/// Particle counts from argv (e.g. 1e5 1e6), or the defaults.
inline std::vector<long long> sizes_from_args(int argc, char** argv, std::vector<long long> defaults)
{
    std::vector<long long> n;
    for (int i = 1; i < argc; ++i)
        if (argv[i][0] != '-')
            n.push_back(static_cast<long long>(std::atof(argv[i])));
    return n.empty() ? defaults : n;
}

inline bool has_flag(int argc, char** argv, const std::string& flag)
{
    for (int i = 1; i < argc; ++i)
        if (flag == argv[i])
            return true;
    return false;
}
} // namespace sphcore::bench
