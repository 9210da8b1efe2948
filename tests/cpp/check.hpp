// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file check.hpp
/// \brief A minimal test harness: SPHCORE_CHECK records a failure with its location and goes on;
/// run_tests() runs every registered case, prints a summary line and returns the exit code.

#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <string>
#include <vector>

namespace sphcore::test {
inline int& failures()
{
    static int f = 0;
    return f;
}
inline std::vector<std::pair<std::string, std::function<void()>>>& registry()
{
    static std::vector<std::pair<std::string, std::function<void()>>> r;
    return r;
}
struct Register
{
    Register(const char* name, std::function<void()> f) { registry().emplace_back(name, std::move(f)); }
};
inline int run_tests(const char* suite)
{
    int cases_failed = 0;
    for (auto& [name, fn] : registry())
    {
        const int before = failures();
        try
        {
            fn();
        }
        catch (const std::exception& e)
        {
            std::printf("  exception in %s: %s\n", name.c_str(), e.what());
            ++failures();
        }
        const bool ok = failures() == before;
        cases_failed += ok ? 0 : 1;
        std::printf("[%s] %s %s\n", ok ? "ok  " : "FAIL", suite, name.c_str());
    }
    std::printf("%d passed, %d failed\n", int(registry().size()) - cases_failed, cases_failed);
    return cases_failed == 0 ? 0 : 1;
}
} // namespace sphcore::test

#define SPHCORE_CHECK(cond)                                                                                            \
    do                                                                                                                 \
    {                                                                                                                  \
        if (!(cond))                                                                                                   \
        {                                                                                                              \
            std::printf("  check failed: %s (%s:%d)\n", #cond, __FILE__, __LINE__);                                    \
            ++::sphcore::test::failures();                                                                             \
        }                                                                                                              \
    } while (0)

#define SPHCORE_CHECK_CLOSE(a, b, tol)                                                                                 \
    do                                                                                                                 \
    {                                                                                                                  \
        const double sphcore_a_ = double(a), sphcore_b_ = double(b);                                                   \
        if (!(std::fabs(sphcore_a_ - sphcore_b_) <= (tol)))                                                            \
        {                                                                                                              \
            std::printf("  check failed: %s = %.12g vs %s = %.12g (tol %g) (%s:%d)\n", #a, sphcore_a_, #b, sphcore_b_, \
                        double(tol), __FILE__, __LINE__);                                                              \
            ++::sphcore::test::failures();                                                                             \
        }                                                                                                              \
    } while (0)

#define SPHCORE_CHECK_THROWS(expr, ExceptionType)                                                                      \
    do                                                                                                                 \
    {                                                                                                                  \
        bool sphcore_thrown_ = false;                                                                                  \
        try                                                                                                            \
        {                                                                                                              \
            expr;                                                                                                      \
        }                                                                                                              \
        catch (const ExceptionType&)                                                                                   \
        {                                                                                                              \
            sphcore_thrown_ = true;                                                                                    \
        }                                                                                                              \
        if (!sphcore_thrown_)                                                                                          \
        {                                                                                                              \
            std::printf("  expected %s from %s (%s:%d)\n", #ExceptionType, #expr, __FILE__, __LINE__);                 \
            ++::sphcore::test::failures();                                                                             \
        }                                                                                                              \
    } while (0)

#define SPHCORE_TEST_CAT2(a, b) a##b
#define SPHCORE_TEST_CAT(a, b) SPHCORE_TEST_CAT2(a, b)
/// Registers fn (a function template instantiated for TestBackend) under a name.
#define SPHCORE_TEST(name, fn) static ::sphcore::test::Register SPHCORE_TEST_CAT(sphcore_reg_, __LINE__)(name, fn)
