# SPDX-License-Identifier: BSD-3-Clause
"""Issue 7, progress: a bar with simulated time, ETA and particle-steps per second on a terminal; a log line
every few seconds otherwise; none when off. A resumed run counts its ETA and rate from where it resumed."""

from __future__ import annotations

import io
import re

from sphcore.run.runner import Progress


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_log_lines_when_not_a_terminal():
    out = io.StringIO()
    bar = Progress(2.0, True, out)
    bar.start -= 10.0  # ten seconds ago
    bar.update(0.5, 1000, 2000, force=True)
    line = out.getvalue()
    assert line.endswith("\n") and "\r" not in line
    assert "t = 0.5000/2 s" in line and " 25.0 %" in line
    eta = float(re.search(r"ETA\s+([\d.]+) s", line).group(1))
    assert abs(eta - 30.0) < 0.5  # a quarter done in 10 s: 30 s to go
    rate = float(re.search(r"([\d.e+]+) particle-steps/s", line).group(1))
    assert abs(rate - 2e5) / 2e5 < 0.05
    bar.update(0.6, 1100, 2000)  # within 5 s of the last line: nothing
    assert out.getvalue() == line


def test_bar_on_a_terminal_and_off():
    tty = Terminal()
    bar = Progress(1.0, True, tty)
    bar.update(0.5, 10, 10, force=True)
    assert tty.getvalue().startswith("\r[###############") and tty.getvalue().endswith("\n")
    quiet = io.StringIO()
    Progress(1.0, False, quiet).update(0.5, 10, 10, force=True)
    assert quiet.getvalue() == ""


def test_resumed_run_counts_from_where_it_resumed():
    out = io.StringIO()
    bar = Progress(2.0, True, out, t_start=1.0, steps_start=5000)
    bar.start -= 10.0
    bar.update(1.5, 6000, 100, force=True)
    line = out.getvalue()
    assert " 75.0 %" in line  # of the whole run
    eta = float(re.search(r"ETA\s+([\d.]+) s", line).group(1))
    assert abs(eta - 10.0) < 0.5  # half of the resumed part in 10 s
    rate = float(re.search(r"([\d.e+]+) particle-steps/s", line).group(1))
    assert abs(rate - 1e4) / 1e4 < 0.05  # 1000 steps x 100 particles in 10 s
