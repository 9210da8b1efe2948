// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file particle_store.hpp
/// \brief Structure-of-arrays particle storage with spare capacity, stable 64-bit ids and kinds.
///
/// Fields: position, velocity, density, id, kind, plus the stage-start state (pos0, vel0, rho0) that the
/// Runge-Kutta integrator needs. The stage-start buffers double as the scratch space of permute(), since a
/// reorder only happens at a step boundary, before the stage-start state is taken: this is how the store stays
/// under 100 bytes per particle. Effects add scalar fields of their own (fields.hpp: the vorticity viscosity's
/// alpha), each with a spare buffer that is both the permutation's scratch and the next value a pass writes;
/// the store grows, fills, permutes and removes them with the rest.

#include "backend.hpp"
#include "buffer.hpp"
#include "error.hpp"
#include "fields.hpp"
#include "vec.hpp"

#include <algorithm>
#include <string>
#include <vector>

namespace sphcore {
/// Raw pointers to the fields of a store, captured by value in kernels. Valid until the store changes size.
template <class Real, int Dim> struct ParticleView
{
    Vec<Real, Dim>* pos;
    Vec<Real, Dim>* vel;
    Real* rho;
    Vec<Real, Dim>* pos0;
    Vec<Real, Dim>* vel0;
    Real* rho0;
    ParticleId* id;
    Kind* kind;
    Index n;
};

/// dst[j] = src[perm[j]]: one field's gather into the order of a permutation.
template <class T> struct GatherByPermutation
{
    T* dst;
    const T* src;
    const Index* perm;
    SPHCORE_INLINE void operator()(Index j) const { dst[j] = src[perm[j]]; }
};

template <class T> struct FillValue
{
    T* dst;
    T value;
    SPHCORE_INLINE void operator()(Index j) const { dst[j] = value; }
};

template <class Backend, class Real, int Dim> class ParticleStore
{
  public:
    using VecT = Vec<Real, Dim>;
    static_assert(sizeof(VecT) >= sizeof(ParticleId), "permute() passes ids through the pos0 buffer");
    static_assert(sizeof(VecT) >= 2 * sizeof(Index), "the binning keeps a key and a rank per particle in pos0");

    /// A scalar field an effect adds (fields.hpp), with the value new particles start at.
    struct ScalarField
    {
        FieldInfo info;
        Real initial;
        Buffer<Real, Backend> value, spare; ///< the field; scratch of permute() and the next value a pass writes
    };

    explicit ParticleStore(Index capacity = 0) { reserve(capacity); }

    Index size() const { return m_count; }
    Index capacity() const { return m_capacity; }
    /// The id the next inserted particle will get.
    ParticleId next_id() const { return m_next_id; }
    void set_next_id(ParticleId next) { m_next_id = next; }
    /// How many times the storage was reallocated (numpy views taken before then see old memory).
    int reallocations() const { return m_reallocations; }

    /// Grows the capacity to at least `capacity` (never shrinks).
    void reserve(Index capacity)
    {
        require(capacity >= 0, "particle capacity must not be negative");
        if (capacity <= m_capacity)
            return;
        const auto n = static_cast<std::size_t>(capacity);
        m_pos.resize(n);
        m_vel.resize(n);
        m_rho.resize(n);
        m_pos0.resize(n);
        m_vel0.resize(n);
        m_rho0.resize(n);
        m_id.resize(n);
        m_kind.resize(n);
        for (ScalarField& f : m_scalars)
            grow_scalar(f, n);
        m_capacity = capacity;
        ++m_reallocations;
    }

    /// Adds an effect's scalar field (before or after particles: those already held start at `initial`);
    /// returns its index among scalar_fields().
    int add_scalar_field(const FieldInfo& info, Real initial)
    {
        require(info.shape == FieldShape::Scalar, std::string("field ") + info.name + " is not a scalar field");
        for (const ScalarField& f : m_scalars)
            require(std::string(f.info.name) != info.name, std::string("field ") + info.name + " is added twice");
        m_scalars.push_back(ScalarField{info, initial, {}, {}});
        ScalarField& f = m_scalars.back();
        grow_scalar(f, static_cast<std::size_t>(m_capacity));
        return static_cast<int>(m_scalars.size()) - 1;
    }
    std::vector<ScalarField>& scalar_fields() { return m_scalars; }
    const std::vector<ScalarField>& scalar_fields() const { return m_scalars; }
    /// The index of the scalar field `name`, or -1.
    int scalar_index(const std::string& name) const
    {
        for (std::size_t k = 0; k < m_scalars.size(); ++k)
            if (name == m_scalars[k].info.name)
                return static_cast<int>(k);
        return -1;
    }
    /// After a pass wrote field k's next value into its spare buffer: that becomes the value.
    void take_next(int k)
    {
        m_scalars[static_cast<std::size_t>(k)].value.swap(m_scalars[static_cast<std::size_t>(k)].spare);
    }

    /// Appends n particles from host arrays (vel and rho may be null: zero velocity, density rho_default).
    /// New particles get consecutive new ids. Capacity grows by at least half when it runs out, so a steady
    /// inflow reallocates O(log N) times, not every step.
    void append(Index n, const VecT* pos, const VecT* vel, const Real* rho, const Kind* kind,
                Real rho_default = Real(1))
    {
        if (n <= 0)
        {
            require(n == 0, "cannot append a negative number of particles");
            return;
        }
        const Index needed = m_count + n;
        if (needed > m_capacity)
            reserve(std::max<Index>(needed, m_capacity + m_capacity / 2 + 16));
        const auto off = static_cast<std::size_t>(m_count);
        const auto un = static_cast<std::size_t>(n);
        m_pos.copy_from_host(pos, un, off);
        std::vector<VecT> zero_vel;
        if (!vel)
        {
            zero_vel.assign(un, VecT::zero());
            vel = zero_vel.data();
        }
        m_vel.copy_from_host(vel, un, off);
        std::vector<Real> rho_fill;
        if (!rho)
        {
            rho_fill.assign(un, rho_default);
            rho = rho_fill.data();
        }
        m_rho.copy_from_host(rho, un, off);
        m_kind.copy_from_host(kind, un, off);
        std::vector<ParticleId> ids(un);
        for (std::size_t i = 0; i < un; ++i)
            ids[i] = m_next_id++;
        m_id.copy_from_host(ids.data(), un, off);
        for (ScalarField& f : m_scalars) // new particles start at the field's initial value, not at a removed one's
            parallel_for(Backend{}, n, FillValue<Real>{f.value.data() + off, f.initial});
        m_count = needed;
    }

    /// Removes the particles with remove_flag[i] != 0 (a backend array of size()), keeping the order of the
    /// rest. Rare (outflow goes through truncate()), so it allocates its own scratch. Returns where each kept
    /// particle came from (slot j held source[j]), for fields kept outside the store.
    Buffer<Index, Backend> remove_flagged(const Index* remove_flag)
    {
        const Index n = m_count;
        if (n == 0)
            return Buffer<Index, Backend>(1);
        Buffer<Index, Backend> dest_buffer(static_cast<std::size_t>(n));
        Index* dest = dest_buffer.data();
        parallel_for(Backend{}, n, SPHCORE_LAMBDA(Index i) { dest[i] = remove_flag[i] ? 0 : 1; });
        const Index kept = exclusive_scan(Backend{}, dest, dest, n);
        Buffer<Index, Backend> source_buffer(static_cast<std::size_t>(std::max<Index>(kept, 1)));
        Index* source = source_buffer.data();
        parallel_for(
            Backend{}, n, SPHCORE_LAMBDA(Index i) {
                if (!remove_flag[i])
                    source[dest[i]] = i;
            });
        permute(source, kept);
        m_count = kept;
        return source_buffer;
    }

    /// Drops the last n particles (used after binning, which moves particles that left the grid to the end).
    void truncate(Index new_count)
    {
        require(new_count >= 0 && new_count <= m_count, "truncate: new particle count out of range");
        m_count = new_count;
    }

    /// Reorders every field so that slot j holds what was in slot perm[j], j < n_out; ids stay with their
    /// particles. Fields go through the stage-start buffers as scratch. Three loops (a parallel region or a
    /// launch each): the state gathered into the stage-start twins, then ids and kinds through the freed buffers
    /// and back.
    void permute(const Index* perm, Index n_out)
    {
        ParticleView<Real, Dim> v = view();
        parallel_for(
            Backend{}, n_out, SPHCORE_LAMBDA(Index j) {
                const Index from = perm[j];
                v.pos0[j] = v.pos[from];
                v.vel0[j] = v.vel[from];
                v.rho0[j] = v.rho[from];
            });
        m_pos.swap(m_pos0);
        m_vel.swap(m_vel0);
        m_rho.swap(m_rho0);
        // ids and kinds go through the (now free) new pos0 and vel0 buffers, reinterpreted: they are 64-byte
        // aligned on the host and 256-byte aligned on the device, and at least 8 bytes per particle.
        v = view();
        auto* id_tmp = reinterpret_cast<ParticleId*>(v.pos0);
        auto* kind_tmp = reinterpret_cast<Kind*>(v.vel0);
        parallel_for(
            Backend{}, n_out, SPHCORE_LAMBDA(Index j) {
                id_tmp[j] = v.id[perm[j]];
                kind_tmp[j] = v.kind[perm[j]];
            });
        parallel_for(
            Backend{}, n_out, SPHCORE_LAMBDA(Index j) {
                v.id[j] = id_tmp[j];
                v.kind[j] = kind_tmp[j];
            });
        for (ScalarField& f : m_scalars)
        {
            parallel_for(Backend{}, n_out, GatherByPermutation<Real>{f.spare.data(), f.value.data(), perm});
            f.value.swap(f.spare);
        }
    }

    /// `count` indices of scratch in the stage-start positions, which hold nothing between steps (permute()
    /// uses them too): the binning's cell keys and ranks live there, so they cost no memory of their own.
    Index* stage_start_scratch(std::size_t count)
    {
        require(count * sizeof(Index) <= m_pos0.size() * sizeof(VecT),
                "stage_start_scratch: more scratch asked for than the stage-start positions hold");
        return reinterpret_cast<Index*>(m_pos0.data());
    }
    /// The stage-start velocities, free between steps too: the host binning's histograms live there when they fit.
    void* stage_start_velocity_scratch(std::size_t& bytes)
    {
        bytes = m_vel0.size() * sizeof(VecT);
        return m_vel0.data();
    }

    ParticleView<Real, Dim> view()
    {
        return {m_pos.data(),  m_vel.data(), m_rho.data(),  m_pos0.data(), m_vel0.data(),
                m_rho0.data(), m_id.data(),  m_kind.data(), m_count};
    }

    Buffer<VecT, Backend>& pos() { return m_pos; }
    Buffer<VecT, Backend>& vel() { return m_vel; }
    Buffer<Real, Backend>& rho() { return m_rho; }
    Buffer<ParticleId, Backend>& id() { return m_id; }
    Buffer<Kind, Backend>& kind() { return m_kind; }

  private:
    void grow_scalar(ScalarField& f, std::size_t n)
    {
        const std::size_t old = f.value.size();
        f.value.resize(n);
        f.spare.resize(n);
        if (n > old)
            parallel_for(Backend{}, static_cast<Index>(n - old), FillValue<Real>{f.value.data() + old, f.initial});
    }

    Buffer<VecT, Backend> m_pos, m_vel, m_pos0, m_vel0;
    Buffer<Real, Backend> m_rho, m_rho0;
    Buffer<ParticleId, Backend> m_id;
    Buffer<Kind, Backend> m_kind;
    std::vector<ScalarField> m_scalars;
    Index m_count = 0;
    Index m_capacity = 0;
    ParticleId m_next_id = 0;
    int m_reallocations = 0;
};
} // namespace sphcore
