# SPDX-License-Identifier: BSD-3-Clause
"""Layer 6, apps: the command line (`sphcore run|info|study`) and the study runner with its metrics."""
