// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
#pragma once
/// \file field_io.hpp
/// \brief Fields by name, to and from host memory (fields.hpp declares them): every built-in field and every
/// scalar field an effect added to the store, found in one table, copied by its shape (vectors and scalars as
/// doubles, ids as uint64, kinds as uint8), in store order.

#include "solver_core.hpp"

#include <string>
#include <vector>

namespace sphcore {
template <class Backend, class Real, int Dim> class FieldIO
{
  public:
    using Core = SolverCore<Backend, Real, Dim>;
    using VecT = Vec<Real, Dim>;

    explicit FieldIO(Core& core) : m_core(core) {}

    /// The fields this solver holds: the built-in ones, then its effects'.
    std::vector<FieldInfo> fields() const
    {
        std::vector<FieldInfo> out = builtin_fields();
        for (const auto& f : m_core.store.scalar_fields())
        {
            FieldInfo info = f.info;
            info.initial = double(f.initial);
            out.push_back(info);
        }
        return out;
    }

    void copy(const std::string& name, void* out) const
    {
        Core& c = m_core;
        const auto n = static_cast<std::size_t>(c.store.size());
        auto* d = static_cast<double*>(out);
        const int k = c.store.scalar_index(name);
        if (k >= 0)
            scalars_to_doubles(c.store.scalar_fields()[static_cast<std::size_t>(k)].value, n, d);
        else if (name == "pos" || name == "vel" || name == "acc")
            vectors_to_doubles(name == "pos" ? c.store.pos() : name == "vel" ? c.store.vel() : c.acc, n, d);
        else if (name == "rho" || name == "drho")
            scalars_to_doubles(name == "rho" ? c.store.rho() : c.drho, n, d);
        else if (name == "pressure")
        {
            scalars_to_doubles(c.store.rho(), n, d);
            for (std::size_t i = 0; i < n; ++i)
                d[i] = double(c.params.eos.pressure(Real(d[i])));
        }
        else if (name == "id")
            c.store.id().copy_to_host(static_cast<ParticleId*>(out), n);
        else if (name == "kind")
            c.store.kind().copy_to_host(static_cast<Kind*>(out), n);
        else if (name == "alpha") // a set without the vorticity viscosity: every particle has the base alpha
            std::fill(d, d + n, c.config.alpha);
        else
            throw InputError("unknown field '" + name + "': use " + names());
    }

    /// Overwrites a checkpointed field (a restart): from doubles, ids from uint64. A field this solver's effects
    /// do not keep (alpha without the vorticity viscosity) is ignored.
    void set(const std::string& name, const void* in)
    {
        Core& c = m_core;
        const auto n = static_cast<std::size_t>(c.store.size());
        const auto* d = static_cast<const double*>(in);
        const int k = c.store.scalar_index(name);
        if (k >= 0)
            doubles_to_scalars(d, n, c.store.scalar_fields()[static_cast<std::size_t>(k)].value);
        else if (name == "id")
            c.store.id().copy_from_host(static_cast<const ParticleId*>(in), n);
        else if (name == "pos" || name == "vel")
        {
            const std::vector<VecT> tmp = doubles_to_vectors(d, n);
            (name == "pos" ? c.store.pos() : c.store.vel()).copy_from_host(tmp.data(), n);
        }
        else if (name == "rho")
            doubles_to_scalars(d, n, c.store.rho());
        else if (name == "alpha")
            return;
        else
            throw InputError("set_field: field '" + name + "' cannot be set (use id, alpha, pos, vel or rho)");
    }

    /// Host copy of the first n vectors of a backend buffer, as n x Dim doubles.
    static void vectors_to_doubles(const Buffer<VecT, Backend>& buffer, std::size_t n, double* out)
    {
        std::vector<VecT> tmp(n);
        buffer.copy_to_host(tmp.data(), n);
        for (std::size_t i = 0; i < n; ++i)
            for (int k = 0; k < Dim; ++k)
                out[i * Dim + k] = double(tmp[i][k]);
    }

    /// n x Dim doubles as n vectors of this precision.
    static std::vector<VecT> doubles_to_vectors(const double* d, std::size_t n)
    {
        std::vector<VecT> v(n);
        for (std::size_t i = 0; i < n; ++i)
            for (int k = 0; k < Dim; ++k)
                v[i][k] = Real(d[i * Dim + k]);
        return v;
    }

    /// Host copy of the first n values of a backend buffer, as doubles.
    static void scalars_to_doubles(const Buffer<Real, Backend>& buffer, std::size_t n, double* out)
    {
        std::vector<Real> tmp(n);
        buffer.copy_to_host(tmp.data(), n);
        for (std::size_t i = 0; i < n; ++i)
            out[i] = double(tmp[i]);
    }

    static void doubles_to_scalars(const double* d, std::size_t n, Buffer<Real, Backend>& buffer)
    {
        std::vector<Real> tmp(d, d + n);
        buffer.copy_from_host(tmp.data(), n);
    }

  private:
    std::string names() const
    {
        std::string s;
        for (const FieldInfo& f : fields())
            s += (s.empty() ? "" : ", ") + std::string(f.name);
        return s + (m_core.store.scalar_index("alpha") < 0 ? ", alpha" : "");
    }

    Core& m_core;
};
} // namespace sphcore
