# SPDX-License-Identifier: BSD-3-Clause
"""The golden states (tests/data/golden/, made by golden_states.py): each built-in case's 50-step OpenMP run in
double and deterministic mode ends in exactly the recorded state. A refactor keeps these bits; a change that
alters results on purpose regenerates them (python3 tests/python/golden_states.py --write) and says why in its
commit."""

from __future__ import annotations

import json

import pytest
from golden_states import CASES, all_names, path_of, run_case


@pytest.mark.parametrize("case", all_names())
def test_final_state_is_the_golden_one(case):
    golden = json.loads(path_of(case).read_text())
    state = run_case(case)
    assert state["settings"] == golden["settings"] and state["precision"] == golden["precision"]
    assert (state["steps"], state["n_particles"]) == (golden["steps"], golden["n_particles"])
    assert state["sha256"] == golden["sha256"], (
        f"{case}: the final state changed (mean fluid position {golden['fluid_mean_pos']} -> "
        f"{state['fluid_mean_pos']}, mean density {golden['fluid_mean_rho']} -> {state['fluid_mean_rho']}); if "
        f"on purpose, regenerate with tests/python/golden_states.py --write and say why in the commit"
    )


def test_every_built_in_case_has_a_golden_state():
    from sphcore import case_names

    assert sorted(CASES) == sorted(case_names())
    for case in CASES:
        assert path_of(case).is_file(), f"no golden state for {case}: run tests/python/golden_states.py --write"


def test_a_changed_state_is_caught(monkeypatch):
    """The comparison can fail: one more step gives another hash."""
    import golden_states

    monkeypatch.setattr(golden_states, "STEPS", golden_states.STEPS + 1)
    assert run_case("still-tank-2d")["sha256"] != json.loads(path_of("still-tank-2d").read_text())["sha256"]
