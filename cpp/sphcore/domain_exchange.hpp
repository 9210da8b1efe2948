// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file domain_exchange.hpp
/// \brief What a driver of several domains moves (docs/decomposition.md), selected and packed on the device:
/// the mobile rows (fluid and halos), the fluid another box now holds (take_migrants), the fluid near another box
/// (halo_rows, halo_plan), a sample of the fluid by id hash (sample_fluid), and packed rows in and out (pos, vel,
/// rho, then every exchanged scalar field of the store: the vorticity viscosity's alpha). The walls stay resident.

#include "exchange_kernels.hpp"
#include "solver_core.hpp"

#include <algorithm>
#include <string>
#include <vector>

namespace sphcore {
template <class Backend, class Real, int Dim> class DomainExchange
{
  public:
    using Core = SolverCore<Backend, Real, Dim>;
    using VecT = Vec<Real, Dim>;

    explicit DomainExchange(Core& core) : m_core(core) {}

    /// The packed row's columns: pos, vel, rho, then the exchanged scalar fields, as (name, width).
    std::vector<std::pair<std::string, int>> packed_fields() const
    {
        std::vector<std::pair<std::string, int>> out = {{"pos", Dim}, {"vel", Dim}, {"rho", 1}};
        for (const auto& f : m_core.store.scalar_fields())
            if (f.info.exchanged)
                out.emplace_back(f.info.name, 1);
        return out;
    }
    int packed_width() const
    {
        int w = 2 * Dim + 1;
        for (const auto& f : m_core.store.scalar_fields())
            w += f.info.exchanged ? 1 : 0;
        return w;
    }

    /// The rows of the fluid and halo particles, in store order; found once per change of the store.
    Index mobile_count()
    {
        mobile_rows();
        return m_mobile_count;
    }

    /// src[rows[j]] for the mobile rows, on the host.
    template <class T> void copy_mobile(const Buffer<T, Backend>& src, T* out)
    {
        const Index m = mobile_count();
        Buffer<T, Backend> gathered(static_cast<std::size_t>(std::max<Index>(m, 1)));
        parallel_for(Backend{}, m, GatherRows<T>{gathered.data(), src.data(), m_mobile_rows.data()});
        gathered.copy_to_host(out, static_cast<std::size_t>(m));
    }

    void pack_mobile(Index k, const Index* at, double* out)
    {
        const Index count = at != nullptr ? k : mobile_count();
        const Buffer<Index, Backend> picked = mobile_picks(count, at, "pack_mobile");
        Buffer<Index, Backend> rows(static_cast<std::size_t>(std::max<Index>(count, 1)));
        parallel_for(Backend{}, count,
                     MobileToStoreRows{m_mobile_rows.data(), at != nullptr ? picked.data() : nullptr, rows.data()});
        pack_rows(rows.data(), count).copy_to_host(out, static_cast<std::size_t>(count) * packed_width());
    }

    void unpack_mobile(Index k, const Index* at, const double* in)
    {
        const Buffer<Index, Backend> picked = mobile_picks(k, at, "unpack_mobile");
        const int w = packed_width();
        const std::size_t values = static_cast<std::size_t>(k) * static_cast<std::size_t>(w);
        Buffer<double, Backend> packed(std::max<std::size_t>(values, 1));
        packed.copy_from_host(in, values);
        parallel_for(Backend{}, k,
                     UnpackRows<Real, Dim>{m_core.store.view(), scalars(), m_mobile_rows.data(), picked.data(), w,
                                           packed.data()});
    }

    DomainRows take_migrants(const BoxArgs& b)
    {
        DomainRows out;
        const Index n = m_core.store.size();
        Buffer<double, Backend> lo, hi;
        const DomainBoxes<Dim> g = device_boxes(b, lo, hi);
        Buffer<Index, Backend> dest(static_cast<std::size_t>(std::max<Index>(n, 1)));
        Buffer<Index, Backend> flag(static_cast<std::size_t>(std::max<Index>(n, 1)));
        parallel_for(Backend{}, n, MigrantDestination<Real, Dim>{m_core.store.view(), g, b.self, dest.data()});
        for (int d = 0; d < b.count; ++d)
        {
            if (d == b.self)
            {
                out.counts.push_back(0);
                continue;
            }
            parallel_for(Backend{}, n, FlagDestination{dest.data(), d, true, flag.data()});
            append_flagged(flag.data(), n, out);
        }
        parallel_for(Backend{}, n, FlagDestination{dest.data(), -1, false, flag.data()});
        const Buffer<Index, Backend> kept = m_core.store.remove_flagged(flag.data()); // effect fields with them
        (void)kept;
        m_core.store_changed();
        return out;
    }

    DomainRows halo_rows(const BoxArgs& b)
    {
        DomainRows out;
        const Index n = m_core.store.size();
        Buffer<double, Backend> lo, hi;
        const DomainBoxes<Dim> g = device_boxes(b, lo, hi);
        Buffer<Index, Backend> flag(static_cast<std::size_t>(std::max<Index>(n, 1)));
        for (int d = 0; d < b.count; ++d)
        {
            if (d == b.self)
            {
                out.counts.push_back(0);
                continue;
            }
            parallel_for(Backend{}, n, FlagFluidNear<Real, Dim>{m_core.store.view(), g, d, flag.data()});
            append_flagged(flag.data(), n, out);
        }
        return out;
    }

    HaloPlanRows halo_plan(const BoxArgs& b)
    {
        HaloPlanRows out;
        const Index n = m_core.store.size();
        mobile_rows(); // fills m_mobile_slot: a mobile row's position in the mobile order
        Buffer<double, Backend> lo, hi;
        const DomainBoxes<Dim> g = device_boxes(b, lo, hi);
        Buffer<Index, Backend> flag(static_cast<std::size_t>(std::max<Index>(n, 1)));
        for (int d = 0; d < b.count; ++d)
        {
            if (d == b.self)
            {
                out.counts.push_back(0);
                continue;
            }
            parallel_for(Backend{}, n, FlagFluidNear<Real, Dim>{m_core.store.view(), g, d, flag.data()});
            out.counts.push_back(append_mobile_selection(flag.data(), n, out.at, out.ids));
        }
        parallel_for(Backend{}, n, FlagKind{m_core.store.view().kind, Kind::Halo, flag.data()});
        append_mobile_selection(flag.data(), n, out.halo_at, out.halo_ids);
        return out;
    }

    DomainRows sample_fluid(std::uint64_t stride)
    {
        DomainRows out;
        const Index n = m_core.store.size();
        Buffer<Index, Backend> flag(static_cast<std::size_t>(std::max<Index>(n, 1)));
        const auto view = m_core.store.view();
        parallel_for(Backend{}, n, FlagSample{view.id, view.kind, stride > 0 ? stride : 1, flag.data()});
        append_flagged(flag.data(), n, out);
        return out;
    }

    /// Appends k packed rows with their ids as fluid or halos through append(k, pos, vel, rho, kinds, ids) (the
    /// solver's own), then the exchanged fields from the rows.
    template <class Append>
    void add_mobile(Index k, const double* rows, const ParticleId* ids, Kind kind, Append append)
    {
        require(kind != Kind::Wall, "add_mobile: fluid or halo rows only (walls stay resident)");
        const int w = packed_width();
        std::vector<double> pos(static_cast<std::size_t>(k) * Dim), vel(pos.size()), rho(static_cast<std::size_t>(k));
        for (Index j = 0; j < k; ++j)
        {
            const double* o = rows + static_cast<std::size_t>(j) * w;
            for (int c = 0; c < Dim; ++c)
            {
                pos[static_cast<std::size_t>(j) * Dim + c] = o[c];
                vel[static_cast<std::size_t>(j) * Dim + c] = o[Dim + c];
            }
            rho[static_cast<std::size_t>(j)] = o[2 * Dim];
        }
        const Index first = m_core.store.size();
        const std::vector<std::uint8_t> kinds(static_cast<std::size_t>(k), static_cast<std::uint8_t>(kind));
        append(k, pos.data(), vel.data(), rho.data(), kinds.data(), ids);
        const PackedScalars<Real> s = scalars();
        if (s.count > 0 && k > 0)
        {
            const std::size_t values = static_cast<std::size_t>(k) * static_cast<std::size_t>(w);
            Buffer<double, Backend> packed(values);
            packed.copy_from_host(rows, values);
            parallel_for(Backend{}, k, UnpackScalarsFrom<Real>{s, packed.data(), w, 2 * Dim + 1, first});
        }
    }

  private:
    /// The exchanged scalar fields of the store, in the order of packed_fields().
    PackedScalars<Real> scalars()
    {
        PackedScalars<Real> s;
        for (auto& f : m_core.store.scalar_fields())
            if (f.info.exchanged)
            {
                require(s.count < max_packed_scalars, "more exchanged fields than a packed row holds");
                s.field[s.count++] = f.value.data();
            }
        return s;
    }

    void mobile_rows()
    {
        if (m_version == m_core.store_version && m_mobile_count >= 0)
            return;
        const Index n = m_core.store.size();
        const auto need = static_cast<std::size_t>(std::max<Index>(n, 1));
        if (m_mobile_rows.size() < need) // grow only: the count changes every step
        {
            m_mobile_rows.resize(need + need / 2);
            m_mobile_slot.resize(need + need / 2);
        }
        const Kind* kind = m_core.store.view().kind;
        parallel_for(Backend{}, n, FlagMobile{kind, m_mobile_slot.data()});
        m_mobile_count = exclusive_scan(Backend{}, m_mobile_slot.data(), m_mobile_slot.data(), n);
        parallel_for(Backend{}, n, ScatterMobile{kind, m_mobile_slot.data(), m_mobile_rows.data()});
        m_version = m_core.store_version;
    }

    /// Store rows rows[0..k) packed on the backend: pos, vel, rho (and the exchanged fields) per row, as doubles.
    Buffer<double, Backend> pack_rows(const Index* rows, Index k)
    {
        const int w = packed_width();
        Buffer<double, Backend> packed(std::max<std::size_t>(static_cast<std::size_t>(k) * w, 1));
        parallel_for(Backend{}, k, PackRows<Real, Dim>{m_core.store.view(), scalars(), rows, w, packed.data()});
        return packed;
    }

    /// The boxes on the backend (their corners copied into lo and hi), with this solver's periodic axes.
    DomainBoxes<Dim> device_boxes(const BoxArgs& b, Buffer<double, Backend>& lo, Buffer<double, Backend>& hi) const
    {
        require(b.count >= 1 && b.self >= 0 && b.self < b.count && b.lo != nullptr && b.hi != nullptr,
                "domain boxes: give the corners of at least one box and this domain's index among them");
        const auto corners = static_cast<std::size_t>(b.count) * Dim;
        lo.resize(corners);
        hi.resize(corners);
        lo.copy_from_host(b.lo, corners);
        hi.copy_from_host(b.hi, corners);
        DomainBoxes<Dim> g;
        g.lo = lo.data();
        g.hi = hi.data();
        g.count = b.count;
        g.width = b.width;
        for (int a = 0; a < Dim; ++a)
        {
            g.periodic[a] = m_core.config.periodic[a];
            g.period_lo[a] = m_core.config.lo[a];
            g.period_hi[a] = m_core.config.hi[a];
        }
        return g;
    }

    /// The rows i < n with flag[i] != 0, in order, on the backend (flag is overwritten); k is how many.
    Buffer<Index, Backend> flagged_rows(Index* flag, Index n, Index& k)
    {
        k = exclusive_scan(Backend{}, flag, flag, n);
        Buffer<Index, Backend> rows(static_cast<std::size_t>(std::max<Index>(k, 1)));
        // the scan leaves the flags as slots: row i is selected when its slot differs from the next one's
        parallel_for(Backend{}, n, ScatterFlagged{flag, n, k, rows.data()});
        return rows;
    }

    /// Host copy of ids[rows[j]] for j < k, appended to `out`.
    void append_ids(const Index* rows, Index k, std::vector<ParticleId>& out)
    {
        Buffer<ParticleId, Backend> ids(static_cast<std::size_t>(std::max<Index>(k, 1)));
        parallel_for(Backend{}, k, GatherRows<ParticleId>{ids.data(), m_core.store.view().id, rows});
        const std::size_t first = out.size();
        out.resize(first + static_cast<std::size_t>(k));
        ids.copy_to_host(out.data() + first, static_cast<std::size_t>(k));
    }

    /// Appends to `out` the rows i with flag[i] != 0 (flag: n entries, overwritten), packed, and their ids.
    void append_flagged(Index* flag, Index n, DomainRows& out)
    {
        Index k = 0;
        const Buffer<Index, Backend> rows = flagged_rows(flag, n, k);
        out.counts.push_back(k);
        if (k == 0)
            return;
        const std::size_t values = static_cast<std::size_t>(k) * packed_width(), first = out.rows.size();
        out.rows.resize(first + values);
        pack_rows(rows.data(), k).copy_to_host(out.rows.data() + first, values);
        append_ids(rows.data(), k, out.ids);
    }

    /// Appends the mobile positions and ids of the rows i with flag[i] != 0 (flag: n entries, overwritten);
    /// returns how many. Needs mobile_rows() current.
    Index append_mobile_selection(Index* flag, Index n, std::vector<Index>& at, std::vector<ParticleId>& ids)
    {
        Index k = 0;
        const Buffer<Index, Backend> rows = flagged_rows(flag, n, k);
        if (k == 0)
            return 0;
        Buffer<Index, Backend> where(static_cast<std::size_t>(k));
        parallel_for(Backend{}, k, GatherRows<Index>{where.data(), m_mobile_slot.data(), rows.data()});
        const std::size_t first = at.size();
        at.resize(first + static_cast<std::size_t>(k));
        where.copy_to_host(at.data() + first, static_cast<std::size_t>(k));
        append_ids(rows.data(), k, ids);
        return k;
    }

    /// The positions at[0..k) in the mobile order on the backend, each checked to be one (null: none needed).
    Buffer<Index, Backend> mobile_picks(Index k, const Index* at, const char* who)
    {
        const Index m = mobile_count();
        Buffer<Index, Backend> picked(static_cast<std::size_t>(std::max<Index>(at != nullptr ? k : 0, 1)));
        if (at == nullptr)
            return picked;
        for (Index j = 0; j < k; ++j)
            require(at[j] >= 0 && at[j] < m, std::string(who) + ": row " + std::to_string(at[j]) +
                                                 " is not one of the " + std::to_string(m) + " fluid and halo rows");
        picked.copy_from_host(at, static_cast<std::size_t>(k));
        return picked;
    }

    Core& m_core;
    Buffer<Index, Backend> m_mobile_rows, m_mobile_slot; ///< the fluid and halo rows (mobile_rows) and scratch
    Index m_mobile_count = -1;
    std::uint64_t m_version = 0; ///< the store version m_mobile_rows describe
};
} // namespace sphcore
