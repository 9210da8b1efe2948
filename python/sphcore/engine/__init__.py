# SPDX-License-Identifier: BSD-3-Clause
"""Layer 3, engine: the solvers a scene runs on: the factory (one C++ solver, or domains behind the same
interface), the domain decomposition, the device gauges and the host ones, the monitors, the inflow."""
