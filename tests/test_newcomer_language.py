"""What a new user hit in the language and at the prompt: no traceback, no internal error, no line split in
two, no slow path; the prompt's commands (proc typed, ls, exit, reset, show, help CLASS with signals)."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

from sotshell import Interpreter, SotError
from sotshell.language.parser import parse_script

ROOT = Path(__file__).resolve().parents[1]
SEPARATORS = ["\x0b", "\x1c", "\x1d", "\x1e", "\x85", "\u2028", "\u2029"]


def sotshell(*args: str, stdin: str | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sotshell.shell.cli", *args], input=stdin, text=True,
                          capture_output=True, cwd=ROOT, timeout=120)


@pytest.mark.parametrize("line,col", [("for i=1:" + "9" * 5000 + " echo i", 5), ("set a.b [" + "9" * 5000 + "](1)", 9),
                                      ("echo [2,3" + "9" * 5000 + "]((1),(2))", 6)])
def test_huge_integers_are_located_errors(err, line, col):
    e = err(line + "\necho after")
    assert e.loc.line == 1 and e.loc.column == col and "too large" in e.message


def test_deeply_nested_procedures_are_an_error_not_a_recursion(err):
    text = "".join(f"{'-> ' * i}proc p{i}\n" for i in range(105)) + "".join(
        f"{'-> ' * i}endproc\n" for i in reversed(range(105)))
    e = err(text)
    assert "nested deeper than 100" in e.message and e.loc.line == 101


@pytest.mark.parametrize("sep", SEPARATORS, ids=[f"U+{ord(c):04X}" for c in SEPARATORS])
def test_a_unicode_line_separator_does_not_split_a_command(it, err, sep):
    e = err(f"new Task ta{sep}skCom")
    assert e.loc.line == 1 and e.loc.column == 12 and f"U+{ord(sep):04X}" in e.message
    assert not it.pool.entities  # nothing ran: neither `new Task ta` nor `skCom`


def test_a_byte_order_mark_is_not_part_of_line_one(it, tmp_path):
    f = tmp_path / "bom.sot"
    f.write_bytes(b"\xef\xbb\xbfnew VectorConstant v\n")
    it.run_file(f)
    assert "v" in it.pool.entities


@pytest.mark.parametrize("data,where,what", [
    ("new Task t\n".encode("utf-16"), (1, 1), "UTF-16"),
    ("echo d\u00e9j\u00e0\n".encode("latin-1"), (1, 7), "not UTF-8"),
    (b"echo ok\n\x00\x01\x02binary", (2, 1), "NUL"),
])
def test_a_file_that_is_not_utf8_text_is_a_located_error(it, tmp_path, data, where, what):
    f = tmp_path / "x.sot"
    f.write_bytes(data)
    with pytest.raises(SotError) as info:
        it.run_file(f)
    assert (info.value.loc.line, info.value.loc.column) == where and what in info.value.message
    with pytest.raises(SotError, match=what):
        it.execute(f"run {f}")
    r = sotshell("--check", str(f))
    assert r.returncode == 1 and what in r.stderr and "Traceback" not in r.stderr


@pytest.mark.parametrize("body", ["raise SystemExit(3)", "raise KeyboardInterrupt", "import nosuchmodule"])
def test_a_plugin_failing_at_import_is_reported(it, tmp_path, body):
    f = tmp_path / "bad.py"
    f.write_text(body + "\n")
    with pytest.raises(SotError, match="failed to load"):
        it.execute(f"loadPlugin {f}")
    assert it.execute("echo still here") == "still here"


def test_a_plugin_whose_register_fails_leaves_the_factory_as_it_was(it, tmp_path):
    f = tmp_path / "half.py"
    f.write_text("from sotshell.graph import Entity\n"
                 "class Half(Entity):\n    class_name = 'Half'\n"
                 "def register(factory):\n    factory.register('Half', Half)\n    raise TypeError('oops')\n")
    before = it.pool.factory.names()
    with pytest.raises(SotError, match="register\\(\\) failed: TypeError: oops"):
        it.execute(f"loadPlugin {f}")
    assert it.pool.factory.names() == before


def test_paths_and_lists_that_cannot_be_read(err):
    assert "internal error" not in err("run ~nosuchuser_xyz/x").message
    assert "not a file" in err("loadPlugins /dev/full").message


def test_slow_paths_are_fast():
    t0 = time.perf_counter()
    parse_script("set a.b [8,8](" + ",".join(["(1,2,3,4,5,6,7,8)"] * 8))  # the last `)` is missing
    from sotshell.language.literals import parse_flags

    assert len(str(parse_flags("#0:999999"))) == 1_000_000
    assert time.perf_counter() - t0 < 5  # was 42 s and 11 s (a guard against a hang, not a speed target)


def test_execute_keeps_only_the_end_of_what_it_printed_already():
    from sotshell.shell import interpreter

    printed = []
    it = Interpreter(sink=printed.append)
    out = it.execute("for i=1:30000 echo " + "x" * 60)
    assert len(printed) == 30000 and len(out) <= interpreter.MAX_KEPT_OUTPUT


def test_a_procedure_can_be_typed_line_by_line():
    r = sotshell("-i", stdin="proc greet who\n-> echo hello who\nendproc\ngreet world\n")
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().endswith("hello world")


def test_piped_lines_with_an_error_exit_non_zero():
    r = sotshell("-i", stdin="echo a\nnope\necho b\n")
    assert r.returncode == 1 and "unknown command 'nope'" in r.stderr and "b" in r.stdout


def test_exit_and_quit(it):
    r = sotshell("-c", "echo a", "-c", "exit 3", "-c", "echo never")
    assert r.returncode == 3 and "never" not in r.stdout
    assert sotshell("-i", stdin="quit\necho never\n").stdout.count("never") == 0


def test_ls_pool_list_show_and_readers(it):
    it.execute("new VectorConstant v\nv.resize 2\nnew Add<vector> a\nplug v.out a.in1")
    listing = "v (VectorConstant)\na (Add<vector>)"
    assert it.execute("ls") == it.execute("pool.list") == it.execute("Pool.list") == listing
    assert it.execute("show v.out") == "v.out at t = 0: [2](0,0)"
    assert "out out (vector) -> a.in1" in it.execute("v.print")


def test_reset_and_destroy_all(it):
    it.execute("new RobotSimu r\nnew VectorConstant v\nproc p\n-> echo p\nendproc")
    it.execute("destroy all")
    assert not it.pool.entities
    it.execute("new VectorConstant v")
    it.execute("reset")
    assert not it.pool.entities and not it.procs and it.pool.time == 0
    it.execute("new VectorConstant v")  # the same script can run again


def test_help_class_lists_the_declared_signals(it):
    text = it.execute("help FeaturePoint6d")
    assert "signals:" in text and "reference" in text and "matrixHomo" in text


def test_plug_with_one_argument_says_what_is_missing(err):
    assert "missing INPUT" in err("plug a.b").message


def test_completion_of_help_topics_and_plug_sources(it):
    it.execute("new Dynamic dyn")
    assert "Task" in it.complete("help T") and "Tracer" in it.complete("help T")
    sources = it.complete("plug dyn.")
    assert "dyn.com" in sources and "dyn.position" not in sources
    assert "dyn.position" in it.complete("plug dyn.com dyn.")
    assert "dyn.createOpPoint" in it.complete("help dyn.cr") and "dyn.com" in it.complete("help dyn.c")
    assert it.complete("help Device.pu") == ["Device.pull", "Device.push", "Device.pushdir"]  # a class's commands
    assert it.complete("help nosuch.x") == []


def test_the_command_line_front_door():
    r = sotshell("--robot", "hrp2", "-c", "echo never")
    assert r.returncode == 2 and "--robot hrp2" in r.stderr and "talos" in r.stderr and "never" not in r.stdout
    r = sotshell("--check", str(ROOT / "demos" / "stand.sot"), str(ROOT / "demos" / "reach.sot"))
    assert r.returncode == 0 and "checked 2 files" in r.stdout and "lines: no error" in r.stdout
    assert "sotshell plot" in sotshell("--help").stdout


def test_the_signal_reference_of_docs_entities_is_in_sync():
    from sotshell.shell import reference

    doc = (ROOT / "docs" / "entities.md").read_text()
    section = reference.markdown(reference.library_factory())
    assert reference.with_reference(doc, section) == doc, "run: python -m sotshell.shell.reference"
    assert "`reference` | in | matrixHomo" in doc


def test_values_print_aligned_with_a_precision(it):
    it.execute("new VectorConstant v\nv.set [3](0.123456789,-12.5,3)")
    assert it.execute("v.out") == "[3](0.123456789,-12.5,3)"  # scripts: the literal form, every digit
    it.execute("precision 3")
    assert it.execute("v.out") == "[3](0.123,-12.5,3)"
    it.execute("dispmat numpy\nnew MatrixConstant m\nm.resize 2 2\nm.eye")
    assert it.execute("v.out") == "[  0.123 -12.5     3.   ]"
    assert it.execute("m.out").splitlines() == ["[[1. 0.]", " [0. 1.]]"]
    assert it.execute("precision") == "3"


@pytest.mark.parametrize("chunk", [1, 2, 3, 5000])
def test_check_in_chunks_finds_what_the_whole_parse_finds(chunk):
    from sotshell.language.parser import check_script

    text = ("echo a\nproc p x\n-> echo x\n-> proc q\n-> -> echo q\n-> endproc\nset a.b [3](1,2)\nendproc\n"
            "-> echo stray\nfor i=1:2 echo i\nproc r\n-> echo r\nnew Task ta\u2029sk\nendproc\n\nendproc\n"
            "proc open\n-> echo never closed\n")
    whole = parse_script(text, "c.sot")
    n, errors = check_script(text, "c.sot", chunk=chunk)
    assert n == len(whole.lines) and errors
    assert [e.format() for e in errors] == [e.format() for e in whole.errors]
