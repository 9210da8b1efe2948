# SPDX-License-Identifier: BSD-3-Clause
"""Layer 1, model: what a simulation is, before anything runs: parameters (defaults from C++), the Scene and its
builder, geometry, what a scene declares (gauges, inlets, outlets), the reference data, the errors. Imports only
sphcore._core."""
