"""The `sotshell` command: scripts, -c, --check, exit statuses, the prompt fed from a pipe."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from tests.test_check import PIECES  # (pieces other demos import: checked there)

ROOT = Path(__file__).resolve().parents[1]


def sotshell(*args: str, stdin: str | None = None, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sotshell.shell.cli", *args], input=stdin, text=True,
                          capture_output=True, cwd=cwd or ROOT, timeout=120)


def test_check_reports_every_error_and_fails(tmp_path):
    f = tmp_path / "bad.sot"
    f.write_text("echo ok\nset a.b [3](1,2)\necho fine\nendproc\n")
    r = sotshell("--check", str(f))
    assert r.returncode == 1
    assert f"{f}:2:9: error: vector literal declares size 3 but has 2 entries" in r.stderr
    assert f"{f}:4:1: error: 'endproc' without a 'proc'" in r.stderr
    assert "  set a.b [3](1,2)\n          ^" in r.stderr


def test_check_passes_on_good_files_without_importing_robotics(tmp_path):
    """The resolver imports an entity class only to check the arguments of one of its commands."""
    f = tmp_path / "ok.sot"
    f.write_text("new Dynamic dyn\nnew FeatureGeneric f\nplug dyn.com f.errorIN\n")
    code = (f"import sys; from sotshell.shell.cli import main; rc = main(['--check', {str(f)!r}]); "
            "heavy = {'pinocchio', 'mujoco'} & set(sys.modules); assert not heavy, heavy; sys.exit(rc)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    f.write_text("new Dynamic dyn\ndyn.createOpPoint rleg 6\n")
    assert sotshell("--check", str(f)).returncode == 0


def test_check_missing_file():
    r = sotshell("--check", "does/not/exist.sot")
    assert r.returncode == 1 and "cannot read" in r.stderr


def test_script_error_exit_status_and_message(tmp_path):
    f = tmp_path / "s.sot"
    f.write_text("new VectorConstant taskCom\necho before\ntaskCon.print\necho after\n")
    r = sotshell(str(f))
    assert r.returncode == 1
    assert "before" in r.stdout and "after" not in r.stdout
    assert f"{f}:3:1: error: entity 'taskCon' does not exist (did you mean 'taskCom'?)" in r.stderr
    assert "Traceback" not in r.stderr


def test_an_infinite_bound_at_the_prompt_is_a_located_error_without_numpy_s_warning(tmp_path):
    """The HQP's checks meet inf - inf (a margin set to inf makes an upper bound of -inf): the located error names
    the task, and numpy's RuntimeWarning (a line with a path into sotshell's files) is not shown beside it."""
    root = Path(__file__).resolve().parents[1]
    script = (root / "benchmarks" / "scripts" / "talos-limits.sot").read_text()
    f = tmp_path / "s.sot"
    f.write_text(script + "OpenHRP.inc\nset taskPolygon.margin inf\nOpenHRP.inc\n")
    r = sotshell(str(f))
    assert r.returncode == 1
    assert "error: OpenHRP: tick 2: sot: task taskPolygon: a lower bound of +inf or an upper bound of -inf" in r.stderr
    assert "RuntimeWarning" not in r.stderr and "Traceback" not in r.stderr


def test_lines_and_files_in_order(tmp_path):
    f = tmp_path / "a.sot"
    f.write_text("new VectorConstant v\nv.set [2](1,2)\n")
    r = sotshell(str(f), "-c", "v.out", "-c", "echo done")
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines() == ["[2](1,2)", "done"]


def test_prompt_from_a_pipe_goes_on_after_errors():
    r = sotshell("-i", stdin="new VectorConstant v\nnope\nv.set [1](3)\nv.out\n")
    assert r.returncode == 1  # the lines after the error ran; the status says one failed
    assert "unknown command 'nope'" in r.stderr and r.stdout.strip().endswith("[1](3)")


def test_summary_written(tmp_path):
    out = tmp_path / "s.json"
    r = sotshell("-c", "echo hi", "--summary", str(out))
    assert r.returncode == 0, r.stderr
    data = json.loads(out.read_text())
    assert data["robot"] == "talos" and data["ticks"] == 0 and "tasks" in data


@pytest.mark.parametrize("demo", sorted(p.name for p in (ROOT / "demos").glob("*.sot") if p.name not in PIECES))
def test_every_demo_passes_check(demo):
    r = sotshell("--check", str(ROOT / "demos" / demo))
    assert r.returncode == 0, r.stderr


def test_summary_has_each_task_final_error(tmp_path):
    out = tmp_path / "s.json"
    r = sotshell(str(ROOT / "demos" / "reach-kinematic.sot"), "--summary", str(out))
    assert r.returncode == 0, r.stderr
    data = json.loads(out.read_text())
    assert data["tasks"] and all(isinstance(v, float) for v in data["tasks"].values())
    assert data["ticks"] > 0


def test_one_prompt_loop_groups_piped_lines_into_blocks(monkeypatch):
    """`prompt_loop` (the local prompt's and --connect's): piped lines run one block at a time, a procedure
    from `proc` to `endproc` as one, each named by its first line; a failed block makes it return False."""
    import io

    from rich.console import Console

    from sotshell.shell.prompt import prompt_loop

    monkeypatch.setattr("sys.stdin", io.StringIO("echo a\nproc p\n-> echo b\nendproc\n\np\n"))
    ran: list[tuple[str, str]] = []
    quiet = Console(file=io.StringIO())
    ok = prompt_loop(lambda text, name: ran.append((text, name)) or name != "<stdin:6>", lambda _: [],
                     lambda: "sot> ", "banner", quiet, quiet)
    assert ran == [("echo a", "<stdin:1>"), ("proc p\n-> echo b\nendproc", "<stdin:2>"), ("p", "<stdin:6>")]
    assert ok is False


def test_text_is_printed_as_written_not_as_emoji(tmp_path):
    """rich turns ':warning:' into an emoji unless told not to: the user's text (an echo, a located error, a line
    from the prompt) comes out as written, so that a message, its caret and a grep of the output stay right."""
    f = tmp_path / "colons.sot"
    f.write_text("echo a :warning: b :thumbs_up:\nnew :smile: x\n")
    r = sotshell(str(f))
    assert r.stdout.splitlines()[0] == "a :warning: b :thumbs_up:"
    assert f"{f}:2:" in r.stderr and ":smile:" in r.stderr
    r = sotshell(stdin="echo :rocket:\n")
    assert ":rocket:" in r.stdout
