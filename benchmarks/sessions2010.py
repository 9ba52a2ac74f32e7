"""The share of a 2010 session's commands that run: scripts run in order on the kinematic Talos, command by
command as at the C++ shell's prompt (a failing command is counted and the next one runs).

    python -m benchmarks.sessions2010 --json benchmarks/results/sessions2010.json    # the repo's sessions
    python -m benchmarks.sessions2010 simu.sot dyn.sot traces.sot                     # one session of your own

Without files: tests/data/scripts2010's sessions, 01-04 in order as one, each pg_*.sot alone, forms-2010.sot
alone. `${TRACE_REPOSITORY}` is a temporary directory. Each failure is listed with its place.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from sotshell import Interpreter, SotError  # noqa: E402
from sotshell.language.parser import parse_script  # noqa: E402

DATA = ROOT / "tests" / "data" / "scripts2010"


def repo_sessions() -> list[list[Path]]:
    return ([sorted(DATA.glob("[0-9]*.sot"))] + [[p] for p in sorted(DATA.glob("pg_*.sot"))]
            + [[DATA / "forms-2010.sot"]])


def run_session(paths: list[Path]) -> tuple[int, list[str]]:
    """(commands, failures as 'file:line:col: error: ...') of the scripts run in order as one session."""
    it = Interpreter(robot="talos", sink=lambda text: None)
    it.pool.warn = lambda text: None
    total, failures = 0, []
    with tempfile.TemporaryDirectory(prefix="sotshell-2010-") as traces:
        for p in paths:
            text = p.read_text(errors="replace").replace("${TRACE_REPOSITORY}", traces + "/")
            script = parse_script(text, p.name)
            it.sources[p.name] = script.lines
            total += len(script.statements) + len(script.errors)
            failures += [str(e) for e in script.errors]
            for st in script.statements:
                try:
                    it.run_statement(st)
                except SotError as e:
                    failures.append(str(e))
        for e in list(it.pool.entities.values()):
            with contextlib.suppress(Exception):
                e.finish()
            with contextlib.suppress(Exception):
                e.on_destroy()
    return total, failures


def run(sessions: list[list[Path]]) -> dict[str, Any]:
    rows = []
    for paths in sessions:
        old = os.getcwd()
        os.chdir(paths[0].parent)  # (scripts name their files relative to where they are)
        try:
            n, failures = run_session(paths)
        finally:
            os.chdir(old)
        rows.append({"session": " ".join(p.name for p in paths), "commands": n, "failed": len(failures),
                     "failures": failures})
    total = sum(r["commands"] for r in rows)
    failed = sum(r["failed"] for r in rows)
    from benchmarks.machine import machine

    return {"benchmark": "sessions2010", "sessions": rows, "commands": total, "ran": total - failed,
            "share": (total - failed) / total if total else None, "machine": machine()}


def table(r: dict[str, Any]) -> str:
    out = ["| session | commands that run |", "|---|---|"]
    out += [f"| {s['session']} | {s['commands'] - s['failed']} / {s['commands']} |" for s in r["sessions"]]
    out.append(f"| all | {r['ran']} / {r['commands']} ({100 * r['share']:.1f} %) |")
    for s in r["sessions"]:
        out += [f"  {f[:160]}" for f in s["failures"][:20]]
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("files", nargs="*", type=Path, help="one session's scripts, in order (default: the repo's)")
    p.add_argument("--json", type=Path)
    a = p.parse_args(argv)
    sessions = [[f.resolve() for f in a.files]] if a.files else repo_sessions()
    r = run(sessions)
    print(table(r))
    if a.json:
        a.json.write_text(json.dumps(r, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
