"""The served process's exit (issue 24): stopped by SIGTERM, with or without a connected client (one streaming
at 100 Hz among them), it exits 0 with its summary written, cycle after cycle. The 200-cycle run is
`python -m benchmarks.serve_cycles` (benchmarks/results/serve_cycles.json); here a short one."""

from __future__ import annotations

import subprocess
import sys

import pytest

from benchmarks import serve_cycles


def _orb_installed() -> bool:
    from sotshell.remote.orb import OrbMissing, prefix

    try:
        prefix()
    except OrbMissing:
        return False
    return True


pytestmark = pytest.mark.skipif(not _orb_installed(), reason="the CORBA extra (pip install -e '.[corba]') is "
                                                             "not installed")


@pytest.mark.slow
def test_serve_stop_cycles_exit_0_with_their_summary():
    r = serve_cycles.run(8)
    assert r["exit_0_with_summary"] == r["cycles"] == 8, r["failures"]
    assert r["by_kind"] == {"without a client": "4/4", "with a client": "4/4"}


def test_a_process_that_served_ends_by_exit_now_with_its_status_and_output():
    """A session that made an ORB (a script's ServerCommand) leaves through _exit_now: with the status asked
    for (`exit 3`, though the caller below ignores main's return), everything printed, the ORB destroyed."""
    code = ("import sys; from sotshell.shell.cli import main; sys.argv = ['sotshell', '-c', 'new RobotSimu r', "
            "'-c', 'new ServerCommand coshell', '-c', 'coshell.start', '-c', 'echo bye', '-c', 'exit 3']; main(); "
            "print('not reached')")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 3, p.stderr
    assert "bye" in p.stdout and "not reached" not in p.stdout
