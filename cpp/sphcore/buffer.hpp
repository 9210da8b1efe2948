// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file buffer.hpp
/// \brief Owning arrays on a backend. Buffer<T, Host> holds its memory through a shared_ptr, so numpy
/// views given to Python keep it alive after the buffer reallocates; Buffer<T, Cuda> is a move-only RAII
/// wrapper of cudaMalloc. Copies between host and device are explicit calls. Every allocation is charged to
/// the current MemoryCounter (memory.hpp) and credited back when freed.

#include "backend.hpp"
#include "device_memory.hpp"
#include "error.hpp"
#include "memory.hpp"

#include <algorithm>
#include <cstring>
#include <memory>
#include <new>
#include <utility>

namespace sphcore {
template <class T, class Backend> class Buffer;

/// Host memory, 64-byte aligned, zero-initialised, shareable with numpy.
template <class T> class Buffer<T, Host>
{
  public:
    Buffer() = default;
    explicit Buffer(std::size_t n) { resize(n); }
    Buffer(Buffer&&) noexcept = default;
    Buffer& operator=(Buffer&&) noexcept = default;
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;

    T* data() { return m_data.get(); }
    const T* data() const { return m_data.get(); }
    std::size_t size() const { return m_size; }
    /// The owner of the memory, for numpy arrays that must outlive a reallocation.
    std::shared_ptr<void> owner() const { return m_data; }

    /// Resizes, keeping the first min(old, new) elements; new elements are zero.
    void resize(std::size_t n)
    {
        if (n == m_size)
            return;
        std::shared_ptr<T> fresh = allocate(n);
        if (m_data && n > 0)
            std::memcpy(static_cast<void*>(fresh.get()), m_data.get(), sizeof(T) * std::min(n, m_size));
        m_data = std::move(fresh);
        m_size = n;
    }
    void swap(Buffer& other) noexcept
    {
        std::swap(m_data, other.m_data);
        std::swap(m_size, other.m_size);
    }
    void fill_zero()
    {
        if (m_size)
            std::memset(static_cast<void*>(m_data.get()), 0, sizeof(T) * m_size);
    }

    /// Copies n elements from host memory into this buffer at offset.
    void copy_from_host(const T* src, std::size_t n, std::size_t offset = 0)
    {
        if (n)
            std::memcpy(static_cast<void*>(m_data.get() + offset), src, sizeof(T) * n);
    }
    /// Copies n elements from offset of this buffer into host memory.
    void copy_to_host(T* dst, std::size_t n, std::size_t offset = 0) const
    {
        if (n)
            std::memcpy(static_cast<void*>(dst), m_data.get() + offset, sizeof(T) * n);
    }

  private:
    static std::shared_ptr<T> allocate(std::size_t n)
    {
        if (n == 0)
            return {};
        const std::size_t bytes = sizeof(T) * n;
        void* p = ::operator new(bytes, std::align_val_t(64));
        std::memset(p, 0, bytes);
        std::shared_ptr<MemoryCounter> counter = current_memory_counter();
        counter->allocated(bytes);
        return std::shared_ptr<T>(static_cast<T*>(p), [counter, bytes](T* q) {
            ::operator delete(q, std::align_val_t(64));
            counter->released(bytes);
        });
    }
    std::shared_ptr<T> m_data;
    std::size_t m_size = 0;
};

/// Device memory, zero-initialised, move-only.
template <class T> class Buffer<T, Cuda>
{
  public:
    Buffer() = default;
    explicit Buffer(std::size_t n) { resize(n); }
    Buffer(Buffer&& o) noexcept
        : m_data(std::exchange(o.m_data, nullptr)), m_size(std::exchange(o.m_size, 0)),
          m_counter(std::move(o.m_counter))
    {}
    Buffer& operator=(Buffer&& o) noexcept
    {
        if (this != &o)
        {
            free();
            m_data = std::exchange(o.m_data, nullptr);
            m_size = std::exchange(o.m_size, 0);
            m_counter = std::move(o.m_counter);
        }
        return *this;
    }
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;
    ~Buffer() { free(); }

    T* data() { return m_data; }
    const T* data() const { return m_data; }
    std::size_t size() const { return m_size; }

    void resize(std::size_t n)
    {
        if (n == m_size)
            return;
        T* fresh = n ? static_cast<T*>(cuda::allocate(sizeof(T) * n)) : nullptr;
        std::shared_ptr<MemoryCounter> counter;
        if (n)
        {
            counter = current_memory_counter();
            counter->allocated(sizeof(T) * n);
            cuda::fill_zero(fresh, sizeof(T) * n);
        }
        if (m_data && n)
            cuda::copy_on_device(fresh, m_data, sizeof(T) * std::min(n, m_size));
        free();
        m_data = fresh;
        m_size = n;
        m_counter = std::move(counter);
    }
    void swap(Buffer& other) noexcept
    {
        std::swap(m_data, other.m_data);
        std::swap(m_size, other.m_size);
        std::swap(m_counter, other.m_counter);
    }
    void fill_zero()
    {
        if (m_size)
            cuda::fill_zero(m_data, sizeof(T) * m_size);
    }
    void copy_from_host(const T* src, std::size_t n, std::size_t offset = 0)
    {
        if (n)
            cuda::copy_to_device(m_data + offset, src, sizeof(T) * n);
    }
    void copy_to_host(T* dst, std::size_t n, std::size_t offset = 0) const
    {
        if (n)
            cuda::copy_to_host(dst, m_data + offset, sizeof(T) * n);
    }

  private:
    void free() noexcept
    {
        if (m_data)
        {
            cuda::release(m_data);
            m_counter->released(sizeof(T) * m_size);
        }
        m_data = nullptr;
        m_size = 0;
        m_counter.reset();
    }
    T* m_data = nullptr;
    std::size_t m_size = 0;
    std::shared_ptr<MemoryCounter> m_counter; ///< what the allocation was charged to
};
} // namespace sphcore
