# SPDX-License-Identifier: BSD-3-Clause
"""Layer 2, support: writing files so that nothing half-written is left (atomic writes, writable folders) and
figures (matplotlib, imported on first use)."""
