"""Serve/stop cycles: `sotshell SCRIPT --serve --summary S.json` started, served, stopped by SIGTERM, again and
again; each must exit 0 with its summary written (issue 24: one run of the suite saw the served process abort
at SIGTERM, exit -6, losing its summary and traces).

    python -m benchmarks.serve_cycles --cycles 200 --json benchmarks/results/serve_cycles.json

Each cycle is one of two kinds, in turns: without a client, and with a client that connects, registers, runs
commands and reads a vector, and stays connected (its connection open; every other time writing a remote
signal and reading a vector at about 100 Hz) while the server is told to stop. The served script is
tests/data/corba_server.sot by default (a kinematic Talos ticking in the background under a stack, and a
ServerCommand started by the script); `--script demos/remote.sot` serves the MuJoCo demo. What each failing
cycle printed on stderr is kept (its last lines).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

SCRIPT = ROOT / "tests" / "data" / "corba_server.sot"


def _wait_uri(proc: subprocess.Popen, timeout: float) -> str:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = proc.stdout.readline()  # type: ignore[union-attr]
        if not line:
            if proc.poll() is not None:
                raise RuntimeError("the server exited before serving")
            continue
        m = re.search(r"^serving at (corbaloc::\S+)", line)
        if m:
            return m.group(1)
    raise RuntimeError(f"no URI within {timeout} s")


def _client_work(uri: str, streaming: bool) -> tuple[Any, threading.Event]:
    """Connect, register, run and read; leave the connection open, and (`streaming`) keep writing a remote
    signal and reading a vector at about 100 Hz while the server is stopped, as an operator's client does."""
    from sotshell.remote.client import connect

    c = connect(uri, timeout=10.0)
    c.register_client()
    c.run("echo hello")
    assert c.read_vector("dyn.com").shape == (3,)
    assert "OpenHRP" in c.run_and_read("Pool.list")
    done = threading.Event()
    if streaming:
        rank = c.create_output_vector_signal("target")

        def stream() -> None:
            k = 0
            try:
                while not done.is_set():
                    c.write_output_vector_signal(rank, [k * 1e-3, 0.0, 0.0])
                    c.read_vector("dyn.com")
                    k += 1
                    time.sleep(0.01)
            except Exception:  # noqa: BLE001 - the server stopped under it: any answer or none
                pass

        threading.Thread(target=stream, daemon=True).start()
        time.sleep(0.1)
    return c, done


def cycle(i: int, with_client: bool, tmp: Path, env: dict[str, str], script: Path = SCRIPT) -> dict[str, Any]:
    summary = tmp / f"summary-{i}.json"
    summary.unlink(missing_ok=True)
    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-m", "sotshell.shell.cli", str(script), "--serve", "--summary",
                             str(summary)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
                            env=env)
    client = None
    try:
        uri = _wait_uri(proc, 120)
        if with_client:
            client, done = _client_work(uri, streaming=i % 4 == 1)
        proc.send_signal(signal.SIGTERM)
        try:
            rc = proc.wait(timeout=60)
        except subprocess.TimeoutExpired:
            proc.kill()
            rc = "hang"
    except Exception as e:  # noqa: BLE001 - a cycle that failed to start is counted, with why
        proc.kill()
        proc.wait()
        rc = f"start: {e}"
    stderr = proc.stderr.read() if proc.stderr else ""  # type: ignore[union-attr]
    if client is not None:
        done.set()
        try:
            client.close()
        except Exception:  # noqa: BLE001 - the server is gone
            pass
    ok_summary = False
    if summary.is_file():
        try:
            ok_summary = json.loads(summary.read_text()).get("ticks", -1) >= 0
        except ValueError:
            pass
    return {"cycle": i, "client": with_client, "rc": rc, "summary": ok_summary,
            "wall_s": time.perf_counter() - t0, "stderr": stderr.strip().splitlines()[-5:]}


def run(cycles: int, script: Path = SCRIPT) -> dict[str, Any]:
    env = dict(os.environ, PYTHONUNBUFFERED="1", PYTHONPATH=str(ROOT))
    results = []
    with tempfile.TemporaryDirectory(prefix="sotshell-serve-") as d:
        for i in range(cycles):
            results.append(cycle(i, with_client=i % 2 == 1, tmp=Path(d), env=env, script=script))
            r = results[-1]
            if r["rc"] != 0 or not r["summary"]:
                print(f"cycle {i}: rc {r['rc']}, summary {r['summary']}: {r['stderr']}", flush=True)
    from benchmarks.machine import machine

    good = [r for r in results if r["rc"] == 0 and r["summary"]]
    by_kind = {k: sum(1 for r in results if r["client"] == (k == "with a client")) for k in
               ("without a client", "with a client")}
    good_by_kind = {k: sum(1 for r in good if r["client"] == (k == "with a client")) for k in by_kind}
    return {"benchmark": "serve_cycles", "script": str(script.resolve().relative_to(ROOT)), "cycles": len(results),
            "exit_0_with_summary": len(good), "by_kind": {k: f"{good_by_kind[k]}/{n}" for k, n in by_kind.items()},
            "exit_codes": dict(Counter(str(r["rc"]) for r in results)),
            "failures": [r for r in results if r not in good][:20],
            "mean_cycle_s": sum(r["wall_s"] for r in results) / max(len(results), 1),
            "load": os.getloadavg(), "machine": machine()}


def table(r: dict[str, Any]) -> str:
    rows = [("cycles", r["cycles"]), ("exit 0 with the summary written", r["exit_0_with_summary"]),
            *((f"  {k}", v) for k, v in r["by_kind"].items()), ("exit codes", r["exit_codes"]),
            ("mean cycle", f"{r['mean_cycle_s']:.2f} s"),
            ("load (1, 5, 15 min)", " ".join(f"{x:.1f}" for x in r["load"]))]
    return "\n".join(["| what | count |", "|---|---|"] + [f"| {a} | {b} |" for a, b in rows])


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--cycles", type=int, default=200)
    p.add_argument("--script", type=Path, default=SCRIPT, help="the served script (default %(default)s)")
    p.add_argument("--json", type=Path)
    a = p.parse_args(argv)
    r = run(a.cycles, a.script.resolve())
    text = table(r)
    print(text)
    if a.json:
        a.json.write_text(json.dumps(r, indent=2) + "\n")
        a.json.with_suffix(".txt").write_text(text + "\n")
    return 0 if r["exit_0_with_summary"] == r["cycles"] else 1


if __name__ == "__main__":
    sys.exit(main())
