// SPDX-License-Identifier: BSD-3-Clause
// Copyright (c) 2026 the sphcore developers
/// \file module.cpp
/// \brief The extension module sphcore._core. C++ InputError arrives in Python as sphcore.CoreInputError
/// (an InputError, hence a ValueError), other std::runtime_error as RuntimeError; sphcore/model/errors.py documents
/// both.
#include "bindings.hpp"
#include "sphcore/error.hpp"

namespace py = pybind11;

namespace {
/// sphcore.CoreInputError, or a ValueError subclass of this module's own when the module is loaded
/// outside the package (a build tree): a new reference, kept for the life of the process.
PyObject* input_error_type()
{
    try
    {
        py::object type = py::module_::import("sphcore.model.errors").attr("CoreInputError");
        return type.release().ptr();
    }
    catch (const py::error_already_set&)
    {
        PyErr_Clear();
        return PyErr_NewException("_core.CoreInputError", PyExc_ValueError, nullptr);
    }
}
} // namespace

PYBIND11_MODULE(_core, m)
{
    m.doc() = "sphcore C++ core: particle store, neighbour grid, solvers";
    static PyObject* const input_error = input_error_type();
    m.attr("CoreInputError") = py::handle(input_error);
    py::register_exception_translator([](std::exception_ptr p) {
        try
        {
            if (p)
                std::rethrow_exception(p);
        }
        catch (const sphcore::InputError& e)
        {
            PyErr_SetString(input_error, e.what());
        }
    });
    sphcore::bindings::bind_build_info(m);
    sphcore::bindings::bind_particles(m);
    sphcore::bindings::bind_grid(m);
    sphcore::bindings::bind_solver(m);
    sphcore::bindings::bind_domains(m);
    sphcore::bindings::bind_formulas(m);
}
