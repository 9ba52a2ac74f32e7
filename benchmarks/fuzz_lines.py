"""Fuzzed command lines against a graph that is a real stack (kinematic Talos): every line either runs or
fails with a located SotError, never an escaping exception nor an "internal error"; a failing single command
leaves the graph as it was; no line hangs.

    python benchmarks/fuzz_lines.py --lines 100000 --json benchmarks/results/fuzz_lines.json

Lines come from three generators, with a fixed seed: token soups from the language's vocabulary and the
graph's own names, mutations of the demos' lines, and raw text with the characters that break parsers
(control characters, Unicode line separators, huge numbers, unbalanced brackets). A line taking longer than
`--hang` seconds counts as a hang (and is interrupted as Ctrl-C would: SIGALRM raises KeyboardInterrupt).
Each `--fresh` lines the graph is built again (successful `destroy`s would empty it).
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import json
import os
import random
import signal
import sys
import tempfile
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from collections.abc import Iterator
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from sotshell import Interpreter, SotError  # noqa: E402
from sotshell.graph.signal import Input  # noqa: E402
from sotshell.language.parser import Command, parse_script  # noqa: E402

SETUP = (ROOT / "demos" / "reach-kinematic.sot").read_text().split("proc reach target")[0] + """
new VectorConstant vc
vc.resize 3
new Add<vector> add
plug vc.out add.in1
set add.in2 [3](1,2,3)
new Selec<vector> sel
plug add.out sel.in
sel.selec 0 2
new MatrixConstant mc
mc.resize 2 2
new Tracer tr
new WSOT wsot
new FeaturePoint6dRelative featureRel
proc twice x
-> echo x
-> echo x
endproc
"""

LITERALS = ["[3](1,2,3)", "[2](1,2)", "[3](1,2)", "[38](" + ",".join("0" * 38) + ")", "[2,2]((1,0),(0,1))",
            "[4,4]((1,0,0,0.3),(0,1,0,0.35),(0,0,1,1),(0,0,0,1))", "[4,4]((1,0,0,nan),(0,1,0,0),(0,0,1,1),(0,0,0,1))",
            "[2,2]((1,0),(0,1)", "[3](1,,2)", "[0]()", "1", "-1", "0", "0.5", "1e300", "-1e-300", "nan", "inf", "-inf",
            "#2:5", "#!0:2", "#3:", "...1", "0011", "000111", '"quoted text"', '""', "true", "false",
            "9" * 30, "-" + "9" * 25, "1" * 5000, "[" + "9" * 40 + "](1)", "#0:" + "9" * 20, "x" * 300]
WEIRD = ["\x0b", "\x0c", "\x1c", "\x1d", "\x1e", "\x85", "\u2028", "\u2029", "\ufeff", "\x00", "\t", "\r", "\u00e9",
         "\U0001f916", "\\", '"', "[", "]", "(", ")", ",", "#", "->", ":", "=", ".", "~", "$", "'"]
CORPUS_FILES = ["paper.sot", "reach-kinematic.sot", "graph.sot", "stand.sot", "walk-graph.sot"]
#: What the fuzzer does not type: commands that run the robot or wait (their time is what the user asked for).
UNTYPED = {"play", "inc", "start", "sleep", "OpenHRP.play", "OpenHRP.inc", "OpenHRP.start", "run", "import",
           "exit", "quit"}


def vocabulary(it: Interpreter) -> list[str]:
    """Builtins, classes, the graph's entities, their commands and signals, literals."""
    from sotshell.shell.builtins import BUILTINS

    words = [w for w in BUILTINS if w not in UNTYPED] + ["proc", "endproc", "for", "->", "Pool.list", "pool.help"]
    words += it.pool.factory.names()
    for name, e in it.pool.entities.items():
        words.append(name)
        words += [f"{name}.{c}" for c in e.commands() if c not in UNTYPED and f"{name}.{c}" not in UNTYPED]
        words += [f"{name}.{s}" for s in e.signals]
    return words + LITERALS + ["i=1:3", "i=3:1", "x", "nosuch", "nosuch.sig", "a.b", ".", "..", "dyn.", ".com"]


def corpus() -> list[str]:
    lines = []
    for f in CORPUS_FILES:
        for ln in (ROOT / "demos" / f).read_text().splitlines():
            head = ln.split()[0] if ln.split() else ""
            if ln.strip() and not ln.startswith("#") and not any(u in head for u in ("play", "start", "run", "import")):
                lines.append(ln)
    return lines


class Lines:
    """The generators, in turns, from one seed."""

    def __init__(self, seed: int, vocab: list[str], corpus_lines: list[str]) -> None:
        self.rng = random.Random(seed)
        self.vocab = vocab
        self.corpus = corpus_lines

    def soup(self) -> str:
        r = self.rng
        return " ".join(r.choice(self.vocab) for _ in range(r.randint(1, 6)))

    def mutation(self) -> str:
        r = self.rng
        line = r.choice(self.corpus)
        for _ in range(r.randint(1, 3)):
            pos = r.randint(0, len(line))
            op = r.random()
            if op < 0.4:
                line = line[:pos] + r.choice(WEIRD + LITERALS[:12]) + line[pos:]
            elif op < 0.7:
                line = line[:pos] + line[pos + r.randint(1, 5):]
            else:
                words = line.split(" ")
                words[r.randrange(len(words))] = r.choice(self.vocab)
                line = " ".join(words)
        return line

    def command(self) -> str:
        """A well-formed command on the graph's own names, with arguments of the right kind or not."""
        r = self.rng
        sig = [w for w in self.vocab if "." in w and not w.startswith(".")]
        head = r.choice(["set", "plug", "unplug", "get", "compute", "copy", "freeze", "setflag", "squeeze",
                         "signalTime", "show", "destroy", "new", "help", "entity"])
        if head == "entity":
            return f"{r.choice(sig)} " + " ".join(r.choice(self.vocab) for _ in range(r.randint(0, 3)))
        if head == "new":
            return f"new {r.choice(self.vocab)} {r.choice(['e' + str(r.randint(0, 9)), r.choice(self.vocab)])}"
        n = {"set": 2, "plug": 2, "copy": 2, "squeeze": 3, "setflag": 2}.get(head, 1)
        args = [r.choice(sig) for _ in range(n)]
        if head in ("set", "setflag"):
            args[-1] = r.choice(LITERALS)
        return " ".join([head, *args])

    def raw(self) -> str:
        r = self.rng
        alphabet = WEIRD + list("abcdefghijklmnopqrstuvwxyz.0123456789 []()#,") + ["set ", "plug ", "new "]
        return "".join(r.choice(alphabet) for _ in range(r.randint(1, 40)))

    def __next__(self) -> str:
        x = self.rng.random()
        line = (self.soup() if x < 0.3 else self.command() if x < 0.6 else self.mutation() if x < 0.9
                else self.raw())
        words = line.split()
        if words and (words[0] in UNTYPED or any(w.endswith((".play", ".inc", ".start")) for w in words[:1])):
            line = "echo " + line  # typed as text
        if words and words[0] == "for":  # a for loop of at most a few iterations
            line = line.replace("9" * 30, "3").replace("1" * 5000, "3")
        return line


def fingerprint(it: Interpreter) -> str:
    """What a failed command must not change: entities, plugs, constants, stacks, features, procedures, the
    clock, the registered classes."""
    h = hashlib.blake2b(digest_size=16)
    for name, e in it.pool.entities.items():
        h.update(f"{name}:{e.class_name};".encode())
        for s in e.signals.values():
            if isinstance(s, Input):
                src = s.source.fullname if s.source is not None else None
                v = s.value if src is None else None
                if getattr(s, "fallback", None) is not None and not s.is_set:
                    v = None  # (a FallbackInput neither plugged nor set holds what it computed: OpenHRP.zmp)
            else:
                src, v = None, s.value if getattr(s, "_constant", False) or s._fn is None else None
            h.update(f"{s.name}<{src}|{s.is_set if isinstance(s, Input) else ''}".encode())
            if hasattr(v, "tobytes"):
                h.update(v.tobytes() + str(v.shape).encode())
            elif v is not None:
                h.update(getattr(v, "name", str(v)).encode())
        for attr in ("stack", "features", "constraints"):
            h.update(repr([x.name for x in getattr(e, attr, [])]).encode())
        h.update(repr(getattr(e, "nb_joints", None)).encode())
    h.update(repr(sorted(it.procs)).encode())
    # the clock (a failed `compute X T` must not move it) and the classes (nor a refused `loadPlugin` add one)
    h.update(f"t={it.pool.time};{','.join(it.pool.factory.names())}".encode())
    return h.hexdigest()


def located(e: SotError, it: Interpreter) -> bool:
    """Whether the error points into text that was run: a known source, a line of it, a column on that line."""
    loc = e.loc
    if loc is None:
        return False
    lines = it.sources.get(loc.filename)
    if lines is None or not (1 <= loc.line <= len(lines)):
        return False
    return 1 <= loc.column <= len(lines[loc.line - 1]) + 1


def single_command(line: str) -> bool:
    """A line that is one command (not a loop, a procedure, or a command that runs others)."""
    try:
        sts = parse_script(line, "<probe>").statements
    except Exception:  # noqa: BLE001 - a parser failure is judged by the run itself
        return False
    return (len(sts) == 1 and isinstance(sts[0], Command)
            and sts[0].head.text not in ("try", "chrono", "twice", "holdFoot"))


class _Hang(KeyboardInterrupt):
    """SIGALRM after --hang seconds: a line interrupted as Ctrl-C would."""


def _alarm(signum: int, frame: Any) -> None:
    raise _Hang()


@dataclass
class Result:
    lines: int = 0
    ok: int = 0
    errors: int = 0
    escaped: int = 0
    internal: int = 0
    mislocated: int = 0
    changed: int = 0
    hangs: int = 0
    slowest_s: float = 0.0
    slowest_line: str = ""
    examples: dict[str, list[str]] = field(default_factory=dict)

    def note(self, kind: str, line: str, detail: str) -> None:
        ex = self.examples.setdefault(kind, [])
        if len(ex) < 5:
            ex.append(f"{line[:120]!r} -> {detail[:200]}")


def judge(it: Interpreter, line: str, res: Result, hang_s: float) -> None:
    """Run one line and count what happened."""
    res.lines += 1
    single = single_command(line)
    before = fingerprint(it) if single else None
    t0 = time.perf_counter()
    if hang_s > 0:
        signal.setitimer(signal.ITIMER_REAL, hang_s)
    try:
        it.execute(line, "fuzz.sot")
        res.ok += 1
    except _Hang:
        res.hangs += 1
        res.note("hangs", line, "interrupted")
    except SotError as e:
        res.errors += 1
        if "internal error" in e.message:
            res.internal += 1
            res.note("internal", line, e.message)
        elif not located(e, it):
            res.mislocated += 1
            res.note("mislocated", line, f"{e.loc}: {e.message}")
        elif single and fingerprint(it) != before:
            res.changed += 1
            res.note("changed", line, e.message)
    except BaseException as e:  # noqa: BLE001 - what the fuzzer is looking for
        res.escaped += 1
        res.note("escaped", line, f"{type(e).__name__}: {e}")
    finally:
        if hang_s > 0:
            signal.setitimer(signal.ITIMER_REAL, 0)
    dt = time.perf_counter() - t0
    if dt > res.slowest_s:
        res.slowest_s, res.slowest_line = dt, line[:200]


def close(it: Interpreter) -> None:
    """Close every entity (a tracer writes its files then), where the fuzz runs."""
    for e in list(it.pool.entities.values()):
        try:
            e.on_destroy()
        except Exception:  # noqa: BLE001 - closing a fuzzed graph: what it did is judged already
            pass


def fresh() -> Interpreter:
    it = Interpreter(robot="talos", sink=lambda text: None)
    it.pool.warn = lambda text: None
    it.execute(SETUP, "<setup>")
    return it


def run(n: int, seed: int = 0, fresh_every: int = 500, hang_s: float = 10.0) -> dict[str, Any]:
    """`n` lines, run in a temporary directory (what they write, `writegraph x`, `tr.open y`, lands there)."""
    with tempfile.TemporaryDirectory(prefix="sotshell-fuzz-") as d, in_directory(d):
        return _run(n, seed, fresh_every, hang_s)


@contextlib.contextmanager
def in_directory(d: str | Path) -> Iterator[None]:
    """Work in `d`, then back where we were (contextlib.chdir is Python 3.11's)."""
    old = os.getcwd()
    os.chdir(d)
    try:
        yield
    finally:
        os.chdir(old)


def _run(n: int, seed: int, fresh_every: int, hang_s: float) -> dict[str, Any]:
    if hang_s > 0:
        signal.signal(signal.SIGALRM, _alarm)
    res = Result()
    it = fresh()
    gen = Lines(seed, vocabulary(it), corpus())
    kinds: Counter[str] = Counter()
    t0 = time.perf_counter()
    for i in range(n):
        if i and i % fresh_every == 0:
            close(it)
            it = fresh()
        line = next(gen)
        kinds[line.split()[0] if line.split() else "(blank)"] += 1
        judge(it, line, res, hang_s)
    wall = time.perf_counter() - t0
    close(it)
    from benchmarks.machine import machine, versions

    return {"benchmark": "fuzz_lines", "seed": seed, "lines": res.lines, "ran_ok": res.ok, "sot_errors": res.errors,
            "escaping_exceptions": res.escaped, "internal_errors": res.internal, "mislocated_errors": res.mislocated,
            "failed_single_commands_that_changed_the_graph": res.changed, "hangs": res.hangs,
            "hang_threshold_s": hang_s, "slowest_line_s": res.slowest_s,
            "slowest_line": res.slowest_line, "wall_s": wall,
            "lines_per_s": res.lines / wall if wall else None, "examples": res.examples,
            "machine": machine(), "versions": versions("lark", "numpy", "pin", "mujoco")}


def table(r: dict[str, Any]) -> str:
    rows = [("lines", r["lines"]), ("ran without error", r["ran_ok"]), ("located SotError", r["sot_errors"]),
            ("escaping exceptions", r["escaping_exceptions"]), ("internal errors", r["internal_errors"]),
            ("mislocated errors", r["mislocated_errors"]),
            ("failed single commands that changed the graph", r["failed_single_commands_that_changed_the_graph"]),
            (f"hangs (> {r['hang_threshold_s']:g} s)", r["hangs"]),
            ("slowest line", f"{r['slowest_line_s']:.3f} s: `{r['slowest_line'][:60]!r}`"),
            ("wall time", f"{r['wall_s']:.1f} s ({r['lines_per_s']:.0f} lines/s)")]
    out = ["| what | count |", "|---|---|"] + [f"| {a} | {b} |" for a, b in rows]
    for kind, ex in r["examples"].items():
        out += [f"{kind}:"] + [f"  {x}" for x in ex]
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--lines", type=int, default=100_000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--fresh", type=int, default=500, help="build the graph again every N lines")
    p.add_argument("--hang", type=float, default=10.0, help="seconds after which a line counts as a hang")
    p.add_argument("--json", type=Path, help="write the result here")
    a = p.parse_args(argv)
    if a.json:
        a.json = a.json.resolve()
    r = run(a.lines, a.seed, a.fresh, a.hang)
    text = table(r)
    print(text)
    if a.json:
        a.json.write_text(json.dumps(r, indent=2) + "\n")
        a.json.with_suffix(".txt").write_text(text + "\n")
    bad = (r["escaping_exceptions"] + r["internal_errors"] + r["mislocated_errors"] + r["hangs"]
           + r["failed_single_commands_that_changed_the_graph"])
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
