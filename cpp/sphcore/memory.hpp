// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file memory.hpp
/// \brief Memory is counted, not estimated: every Buffer charges the bytes it allocates to a MemoryCounter
/// (current bytes, high-water mark, number of allocations) and gives them back when it frees them.
///
/// Which counter is charged: the one of the innermost MemoryScope on this thread (a solver opens one around
/// each of its public calls, so its store, grid, effect fields and scratch are charged to it), or the
/// process-wide default counter outside any scope. A buffer keeps the counter it charged (a shared pointer), so
/// it is credited back correctly whenever and on whichever thread it is freed, also after its solver is gone
/// (a numpy view can outlive it).

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

namespace sphcore {
/// What a counter has seen.
struct MemoryStats
{
    std::int64_t current_bytes = 0;
    std::int64_t peak_bytes = 0;
    std::int64_t allocations = 0; ///< allocations made so far (a reallocation counts one)
};

class MemoryCounter
{
  public:
    void allocated(std::size_t bytes)
    {
        const auto b = static_cast<std::int64_t>(bytes);
        const std::int64_t now = m_current.fetch_add(b, std::memory_order_relaxed) + b;
        std::int64_t peak = m_peak.load(std::memory_order_relaxed);
        while (now > peak && !m_peak.compare_exchange_weak(peak, now, std::memory_order_relaxed))
        {
        }
        m_allocations.fetch_add(1, std::memory_order_relaxed);
    }
    void released(std::size_t bytes)
    {
        m_current.fetch_sub(static_cast<std::int64_t>(bytes), std::memory_order_relaxed);
    }
    MemoryStats stats() const
    {
        return {m_current.load(std::memory_order_relaxed), m_peak.load(std::memory_order_relaxed),
                m_allocations.load(std::memory_order_relaxed)};
    }
    /// Starts a new high-water mark at the current bytes.
    void reset_peak() { m_peak.store(m_current.load(std::memory_order_relaxed), std::memory_order_relaxed); }

  private:
    std::atomic<std::int64_t> m_current{0}, m_peak{0}, m_allocations{0};
};

namespace detail {
inline std::shared_ptr<MemoryCounter>& scoped_counter()
{
    thread_local std::shared_ptr<MemoryCounter> counter;
    return counter;
}
} // namespace detail

/// The process-wide counter charged outside any MemoryScope.
inline const std::shared_ptr<MemoryCounter>& default_memory_counter()
{
    static const std::shared_ptr<MemoryCounter> counter = std::make_shared<MemoryCounter>();
    return counter;
}

/// The counter a Buffer allocated now charges.
inline std::shared_ptr<MemoryCounter> current_memory_counter()
{
    const auto& c = detail::scoped_counter();
    return c ? c : default_memory_counter();
}

/// While it lives, this thread's allocations are charged to `counter`; scopes nest.
class MemoryScope
{
  public:
    explicit MemoryScope(std::shared_ptr<MemoryCounter> counter) : m_previous(detail::scoped_counter())
    {
        detail::scoped_counter() = std::move(counter);
    }
    ~MemoryScope() { end(); }
    MemoryScope(const MemoryScope&) = delete;
    MemoryScope& operator=(const MemoryScope&) = delete;
    /// Restores the enclosing scope before the destructor would (once).
    void end()
    {
        if (m_active)
            detail::scoped_counter() = std::move(m_previous);
        m_active = false;
    }

  private:
    std::shared_ptr<MemoryCounter> m_previous;
    bool m_active = true;
};
} // namespace sphcore
