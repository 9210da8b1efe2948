// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file error.hpp
/// \brief Error types. The bindings map InputError to Python's ValueError and the rest to RuntimeError.

#include <stdexcept>
#include <string>

namespace sphcore {
/// Bad input from the user: the message says what is wrong and how to fix it.
struct InputError : std::invalid_argument
{
    using std::invalid_argument::invalid_argument;
};

/// A failure of the machine or library (CUDA error, allocation failure).
struct RuntimeError : std::runtime_error
{
    using std::runtime_error::runtime_error;
};

/// Throws InputError when a condition on user input does not hold.
inline void require(bool ok, const std::string& message)
{
    if (!ok)
        throw InputError(message);
}
} // namespace sphcore
