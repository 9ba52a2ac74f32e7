"""Nothing changes but time: every demo's `--summary` figures are those recorded before the tick was compiled.

`tests/data/parity/figures.json` holds, for each run of RUNS (the demos on Talos and G1, the case study played tick by
tick: tests/data/parity/case-study-played.sot), every figure of its run summary but the wall-clock ones (TIMING),
as the code of the commit named in the file gave them. Each run is rerun here in its own process (as a user runs
it) and compared figure by figure to 1e-9 relative: a change of the tick that reorders floating-point operations
drifts a long simulation, and this is where it shows.

    python tests/test_parity.py --record        # write the figures of today's code (names the commit)
    python tests/test_parity.py --record NAME.. --why TEXT   # re-record those runs only, after a change of
                                                # behaviour that is meant (the file says which, when and why)
"""

from __future__ import annotations

import json
import math
import os
import platform
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parent.parent
DEMOS = ROOT / "demos"
FIGURES = ROOT / "tests" / "data" / "parity" / "figures.json"
RTOL = 1e-9

#: name -> (robot, script, slow). Scripts are run from demos/ (the case study imports case-study-graph.sot).
RUNS: dict[str, tuple[str, str, bool]] = {
    "talos-stand": ("talos", "stand.sot", False),
    "talos-reach": ("talos", "reach.sot", False),
    "talos-push": ("talos", "push.sot", False),
    "talos-force": ("talos", "force.sot", False),
    "talos-reach-kinematic": ("talos", "reach-kinematic.sot", False),
    "talos-walk": ("talos", "walk.sot", True),
    "talos-lead-by-hand": ("talos", "lead-by-hand.sot", True),
    "talos-case-study": ("talos", "../tests/data/parity/case-study-played.sot", True),
    "g1-stand": ("g1", "stand.sot", True),
    "g1-reach": ("g1", "reach.sot", True),
    "g1-push": ("g1", "push.sot", True),
    "g1-force": ("g1", "force.sot", True),
    "g1-walk": ("g1", "walk.sot", True),
}

#: The summary's wall-clock figures (they change from run to run): not compared.
TIMING = {"session_wall_time_s", "wall_time_s", "realtime_factor", "compute_time_s", "compute_realtime_factor",
          "late_ticks", "paced_ticks", "worst_lateness_ms", "tick_us"}


def flatten(x: Any, prefix: str = "") -> dict[str, Any]:
    """The summary's leaves by path (a/b/0), the timing ones left out."""
    out: dict[str, Any] = {}
    if isinstance(x, dict):
        for k, v in x.items():
            if k not in TIMING:
                out.update(flatten(v, f"{prefix}/{k}"))
    elif isinstance(x, list):
        for i, v in enumerate(x):
            out.update(flatten(v, f"{prefix}/{i}"))
    else:
        out[prefix] = x
    return out


#: The CPU paths the figures are recorded and compared with, the same on every x86-64 machine with AVX2:
#: OpenBLAS's Haswell kernels and numpy without its AVX-512 loops. A long simulation drifts past 1e-9 when one
#: BLAS kernel or one ufunc rounds otherwise: an Intel Xeon with AVX-512 gave the same code other figures than
#: the AMD EPYC that recorded them (lead-by-hand's final x 0.9373 against 0.9382 m), with these the same bits.
PINNED_CPU = {"OPENBLAS_CORETYPE": "Haswell", "NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR"} \
    if platform.machine().lower() in ("x86_64", "amd64") else {}


def run_summary(name: str, tmp: Path) -> dict[str, Any]:
    robot, script, _ = RUNS[name]
    out = tmp / f"{name}.json"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, (str(ROOT), os.environ.get("PYTHONPATH")))),
               **PINNED_CPU)
    r = subprocess.run([sys.executable, "-m", "sotshell.shell.cli", "--robot", robot, script, "--summary", str(out)],
                       capture_output=True, text=True, timeout=900, cwd=DEMOS, env=env)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    return flatten(json.loads(out.read_text()))


def differences(want: dict[str, Any], got: dict[str, Any]) -> list[str]:
    """The figures that differ (beyond RTOL for numbers), in words."""
    bad = [f"{k}: missing" for k in want if k not in got] + [f"{k}: new figure" for k in got if k not in want]
    for k, w in want.items():
        if k not in got:
            continue
        g = got[k]
        if isinstance(w, float) and isinstance(g, (int, float)) and not isinstance(g, bool):
            if not (w == g or math.isclose(w, g, rel_tol=RTOL, abs_tol=0.0)):
                bad.append(f"{k}: {g!r} != {w!r} (rel {abs(g - w) / max(abs(w), 1e-300):.2e})")
        elif w != g:
            bad.append(f"{k}: {g!r} != {w!r}")
    return bad


def _params() -> list:
    return [pytest.param(n, marks=pytest.mark.slow) if slow else n for n, (_, _, slow) in RUNS.items()]


@pytest.mark.parametrize("name", _params())
def test_summary_figures_are_those_recorded(name, tmp_path):
    recorded = json.loads(FIGURES.read_text())["runs"]
    assert name in recorded, f"no recorded figures for {name} (python tests/test_parity.py --record)"
    bad = differences(recorded[name], run_summary(name, tmp_path))
    assert not bad, f"{name}: {len(bad)} figure(s) changed:\n" + "\n".join(bad[:40])


def test_the_comparison_sees_a_change():
    """A figure off by 1e-8 relative, a new one, a missing one, another flag: each is reported."""
    want = {"/a": 1.0, "/b": 2.0, "/c": True, "/tasks/x": 1e-14}
    got = {"/a": 1.0 + 1e-8, "/c": False, "/d": 0.0, "/tasks/x": 1e-14 * (1 + 1e-10)}
    bad = differences(want, got)
    assert [b.split(":")[0] for b in bad] == ["/b", "/d", "/a", "/c"]
    assert flatten({"wall_time_s": 1.0, "tick_us": {"total": 3.0}, "x": [1, {"y": 2}]}) == {"/x/0": 1, "/x/1/y": 2}


def record(names: list[str] | None = None, why: str | None = None) -> None:
    """Record every run (a new base), or only `names` (a change of behaviour that is meant: `why` says which
    change; the file keeps, for each such run, the commit and the reason)."""
    import tempfile

    commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, cwd=ROOT).stdout.strip()
    dirty = subprocess.run(["git", "status", "--porcelain", "sotshell"], capture_output=True, text=True,
                           cwd=ROOT).stdout.strip()
    if names:
        unknown = sorted(set(names) - set(RUNS))
        if unknown or not why:
            raise SystemExit(f"unknown runs {unknown}" if unknown else "--why TEXT: say which change this records")
        data = json.loads(FIGURES.read_text())
    else:
        data = {"commit": commit, "sotshell_modified": bool(dirty),
                "note": "every figure of each run's --summary but the wall-clock ones, as this commit's code gave "
                        "them", "runs": {}}
    with tempfile.TemporaryDirectory() as tmp:
        for name in names or RUNS:
            print(name, flush=True)
            data["runs"][name] = run_summary(name, Path(tmp))
            if names:
                data.setdefault("rerecorded", {})[name] = {"commit": commit, "sotshell_modified": bool(dirty),
                                                           "why": why}
    FIGURES.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")


if __name__ == "__main__":
    if "--record" in sys.argv:
        args = sys.argv[sys.argv.index("--record") + 1:]
        cut = args.index("--why") if "--why" in args else len(args)
        record(args[:cut], " ".join(args[cut + 1:]) or None)
