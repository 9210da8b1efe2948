# SPDX-License-Identifier: BSD-3-Clause
"""What run.json records about where a run's code came from."""

from __future__ import annotations

import json

from sphcore import load_scene, run_scene


def test_run_json_names_the_commit_a_copied_tree_was_given(tmp_path, monkeypatch):
    """A tree copied without its history (the GPU machine's) names its commit through SPHCORE_GIT_COMMIT, which
    scripts/device_run.sh sets from .devbuild/commit: run.json records it, not the copy's stale HEAD."""
    monkeypatch.setenv("SPHCORE_GIT_COMMIT", "0123456789abcdef0123456789abcdef01234567-dirty")
    scene = load_scene("still-tank-2d", {"t_end": 0.02, "output_interval": 0.0})
    run_scene(scene, tmp_path, progress=False, snapshots=False, checkpoints=False)
    record = json.loads((tmp_path / "run.json").read_text())
    assert record["git_commit"] == "0123456789abcdef0123456789abcdef01234567-dirty"
