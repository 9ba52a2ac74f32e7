"""Every code block of README.md and docs/*.md is run here, so that the front door cannot rot: Python blocks
are executed, shell lines run as written (the install steps are those of .ci/run), the prompt transcript is
typed into a session, and the example error is reproduced word for word. A block of a new kind fails until
it is given a runner below."""

from __future__ import annotations

import contextlib
import io
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from sotshell import Interpreter, SotError

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
_FENCE = re.compile(r"^```([\w-]*)\n(.*?)^```", re.S | re.M)


def blocks() -> list[tuple[str, int, str, str]]:
    """(file, line, language, text) of every fenced block."""
    out = []
    for f in DOCS:
        text = f.read_text()
        for m in _FENCE.finditer(text):
            out.append((f.relative_to(ROOT).as_posix(), text[:m.start()].count("\n") + 1, m.group(1), m.group(2)))
    return out


def kind(lang: str, text: str) -> str:
    if lang == "python":
        return "python"
    if lang == "bash":
        return "shell"
    if lang == "text":
        return "diagram"  # a picture in characters (docs/architecture.md): nothing to run
    if lang == "sot":
        return "script"
    if lang == "console":
        return "commands"
    if text.startswith("$ sotshell"):
        return "transcript"
    if re.match(r"^\S+\.sot:\d+:\d+: error: ", text):
        return "error"
    return "unknown"


BLOCKS = blocks()
IDS = [f"{f}:{line}" for f, line, _, _ in BLOCKS]


def test_there_are_blocks_and_each_has_a_runner():
    assert len(BLOCKS) >= 4
    unknown = [f"{f}:{line}" for f, line, lang, text in BLOCKS if kind(lang, text) == "unknown"]
    assert not unknown, f"code blocks without a runner in tests/test_docs.py: {unknown}"


def _of(k: str) -> list:
    return [pytest.param(b, id=i) for b, i in zip(BLOCKS, IDS) if kind(b[2], b[3]) == k]


#: The URI a documentation block's client connects to: a block naming it runs against a real server of
#: `demos/remote.sot` (on a free port of loopback, put in its place).
DOC_URI = "corbaloc::127.0.0.1:40411/sot"


@contextlib.contextmanager
def _server_for(text: str):
    """A running `sotshell demos/remote.sot --serve` when `text` connects to DOC_URI; the text to run."""
    if DOC_URI not in text:
        yield text
        return
    from sotshell.remote.orb import free_port

    port = free_port("127.0.0.1")
    proc = subprocess.Popen([sys.executable, "-m", "sotshell.shell.cli", str(ROOT / "demos" / "remote.sot"),
                             "--serve", "--endpoint", f"127.0.0.1:{port}"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, cwd=ROOT)
    try:
        for _ in range(400):  # the demo's set-up, then `serving at ...`
            line = proc.stdout.readline()
            if not line or "serving at" in line:
                break
        assert "serving at" in line, proc.stderr.read() if proc.poll() is not None else line
        yield text.replace(DOC_URI, f"corbaloc::127.0.0.1:{port}/sot")
    finally:
        proc.terminate()
        proc.wait(timeout=30)


@pytest.mark.parametrize("block", _of("python"))
def test_python_blocks_run(block):
    buf = io.StringIO()
    with _server_for(block[3]) as text, contextlib.redirect_stdout(buf):
        exec(compile(text, f"{block[0]}:{block[1]}", "exec"), {})
    printed = buf.getvalue()
    # what a `print(...)  # comment` line says it prints, where the comment quotes an exact line
    for line in block[3].splitlines():
        m = re.match(r"\s*print\(.*\)\s*#\s*(<input>.*)$", line)
        if m:
            assert m.group(1) in printed, (m.group(1), printed)
    assert printed.strip()


def _sotshell_exe() -> str:
    return str(Path(sys.executable).with_name("sotshell"))


@pytest.mark.slow
@pytest.mark.parametrize("block", _of("shell"))
def test_shell_lines_run_as_written(block, tmp_path):
    ci = (ROOT / ".ci" / "run").read_text()
    for line in block[3].splitlines():
        steps = [s.strip() for s in line.split("&&")]
        setup = [s for s in steps if not s.startswith(".venv/bin/sotshell") and "pytest" not in s]
        # the environment steps are those CI runs in a clean clone (pip install -e . is the smaller extra)
        for s in setup:
            assert s.replace("pip install -e .", "pip install -q -e '.[test]'") in ci or s in ci, s
        for s in steps:
            if "pytest" in s:
                assert line in ci  # CI runs exactly the README's test command
            elif s.startswith(".venv/bin/sotshell"):
                # run from a directory that has the clone's demos, so that what it writes stays there
                (tmp_path / "demos").symlink_to(ROOT / "demos")
                args = s.split()[1:]
                r = subprocess.run([_sotshell_exe(), *args], cwd=tmp_path, capture_output=True, text=True,
                                   timeout=600)
                assert r.returncode == 0, r.stderr
                assert "warning" not in r.stdout + r.stderr, r.stdout + r.stderr  # a newcomer reads it as a fault
                if "--summary" in args:
                    data = json.loads((tmp_path / args[args.index("--summary") + 1]).read_text())
                    assert data["ticks"] > 0 and data["fell"] is False


@pytest.mark.slow
@pytest.mark.parametrize("block", _of("transcript"))
def test_the_prompt_transcript_runs(block):
    lines = block[3].splitlines()
    first = lines[0].split("#")[0].split()
    assert first[:2] == ["$", "sotshell"] and first[-1] == "-i"
    printed: list[str] = []
    it = Interpreter(robot="talos", sink=printed.append)
    for script in first[2:-1]:
        it.run_file(ROOT / script)
    expected: list[str] = []
    typed = 0
    for ln in lines[1:]:
        if ln.startswith("sot> "):
            printed.clear()
            it.execute(ln[5:], "<stdin>")
            typed += 1
        else:
            expected.append(ln)
    assert typed >= 10
    # the last command's output, task by task: the same tasks, in the same order, with the same rows
    shape = [re.sub(r"\|e\| = [^)]*", "", x) for x in expected]
    got = [re.sub(r"\|e\| = [^)]*", "", x) for x in "\n".join(printed).splitlines()]
    assert got == shape


@pytest.mark.parametrize("block", _of("script"))
def test_script_blocks_parse(block):
    """A ```sot block is script text: it parses without an error."""
    from sotshell.language.parser import parse_script

    script = parse_script(block[3], f"{block[0]}:{block[1]}")
    assert not script.errors, [e.format() for e in script.errors]


@pytest.mark.parametrize("block", _of("commands"))
def test_command_lists_name_what_exists(block):
    """A ```console block lists commands to type: each is sotshell's or python's, and every file of the clone
    it names (a demo, a benchmark) exists."""
    lines = block[3].replace("\\\n", " ").splitlines()  # (a line continued with a backslash is one line)
    typed = [ln[2:] for ln in lines if ln.startswith("$ ")]
    for line in typed or lines:  # (a session: the lines typed after `$ `, the others are what they print)
        words = line.split("#")[0].split()
        if not words:
            continue
        assert words[0] in ("sotshell", "python", "python3", "pip"), line
        for w in words[1:]:
            if "/" in w and w.endswith((".sot", ".py")) and not w.startswith("/"):
                assert (ROOT / w).is_file(), (line, w)


@pytest.mark.parametrize("block", _of("error"))
def test_the_example_error_is_what_sotshell_prints(block, tmp_path):
    text = block[3].rstrip("\n")
    m = re.match(r"^(\S+\.sot):(\d+):(\d+): error: .*'(\w+)' does not exist \(did you mean '(\w+)'\?\)", text)
    assert m, text
    name, line = m.group(1), int(m.group(2))
    source = text.splitlines()[1].strip()
    script = tmp_path / name
    script.write_text(f"new Task {m.group(5)}\n" + "\n" * (line - 2) + source + "\n")
    it = Interpreter()
    with pytest.raises(SotError) as info:
        it.execute(script.read_text(), name)
    assert info.value.format() == text
