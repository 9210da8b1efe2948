# SPDX-License-Identifier: BSD-3-Clause
"""Layer 5, run: the one run loop (runner.py) for one solver, domains and MPI ranks alike, and what it writes:
run.json, gauges, snapshots, the checkpoint it alone writes and reads back."""
