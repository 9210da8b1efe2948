# SPDX-License-Identifier: BSD-3-Clause
"""One member of a study (sphcore.apps.study), in its own process: `python -m sphcore.apps.study_member SPEC.json`.

SPEC.json: {"case", "overrides", "backend", "precision", "run_dir", "snapshots", "resume"}. Runs the scene into
run_dir like `sphcore run` (no progress, checkpoints as the case sets them, snapshots only on request), or with
"resume" continues it from run_dir's checkpoint (a member killed part-way: sphcore.apps.engines), and writes
run_dir/member.json:
{"status", "error", "warnings", "peak_host_memory_bytes" (this process's peak resident set, getrusage),
"process_time_s"}. Whatever happens in the run, member.json is written; only a killed process leaves none,
which the study reports from the exit status."""

from __future__ import annotations

import json
import resource
import sys
import time
import traceback
import warnings
from pathlib import Path

from ..cases.loader import load_scene
from ..engine.backends import check_backend
from ..model.errors import DivergedError, InputError
from ..run.runner import resume_run, run_scene
from ..support.atomic import write_json
from .engines import die_with_parent


def peak_rss_bytes() -> int:
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return int(rss if sys.platform == "darwin" else rss * 1024)  # Linux reports KiB, macOS bytes


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    die_with_parent()
    spec = json.loads(Path(argv[0]).read_text())
    out = Path(spec["run_dir"])
    start = time.perf_counter()
    result = {"status": "failed", "error": None, "warnings": []}
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                check_backend(spec["backend"], spec["precision"])
                if spec.get("resume"):
                    record = resume_run(out, progress=False)
                else:
                    record = run_scene(
                        load_scene(spec["case"], spec["overrides"]),
                        out,
                        backend=spec["backend"],
                        precision=spec["precision"],
                        progress=False,
                        snapshots=bool(spec.get("snapshots", False)),
                        checkpoints=True,
                        source=spec["case"],
                    )
                result["status"] = record["status"]
            except DivergedError as exc:
                result["status"] = "stopped" if "monitor" in exc.diagnosis else "diverged"
                result["error"] = str(exc)
            except InputError as exc:  # the Python checks, or the C++ core refusing the scene (CoreInputError)
                result["error"] = f"bad input: {exc}"
            except Exception as exc:
                result["error"] = f"{type(exc).__name__}: {exc}"
                traceback.print_exc()
        result["warnings"] = sorted({str(w.message) for w in caught})
        for w in result["warnings"]:
            print(f"sphcore: warning: {w}", file=sys.stderr)
    finally:
        result["peak_host_memory_bytes"] = peak_rss_bytes()
        result["process_time_s"] = time.perf_counter() - start
        out.mkdir(parents=True, exist_ok=True)
        try:
            write_json(out / "member.json", result)
        except Exception:  # the study reads the exit status instead
            traceback.print_exc()
            return 1
    if result["error"]:
        print(f"sphcore: member {result['status']}: {result['error']}", file=sys.stderr)
    return 0 if result["status"] == "ok" else 3 if result["status"] in ("diverged", "stopped") else 1


if __name__ == "__main__":
    sys.exit(main())
