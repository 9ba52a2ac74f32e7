"""The longest lines: a line of words at the language's limit (MAX_LINE_CHARS) parsed, and a 1 MB line refused
(issue 24: a fuzzed `echo w w w ...` of 1 MB took minutes in Lark, whose cost is per token).

    python -m benchmarks.long_lines --json benchmarks/results/long_lines.json
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from sotshell import Interpreter, SotError  # noqa: E402
from sotshell.language.parser import MAX_LINE_CHARS, parse_script  # noqa: E402


def _best(fn: Any, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def run(repeat: int = 3) -> dict[str, Any]:
    at_limit = "echo " + " ".join(["w"] * ((MAX_LINE_CHARS - 5) // 2))
    megabyte = "echo " + " ".join(["w"] * 500_000)
    it = Interpreter(sink=lambda text: None)

    def refuse() -> None:
        try:
            it.execute(megabyte, "big.sot")
        except SotError:
            return
        raise AssertionError("a 1 MB line was not refused")

    from benchmarks.machine import machine, versions

    return {"benchmark": "long_lines", "max_line_chars": MAX_LINE_CHARS,
            "at_limit_chars": len(at_limit), "at_limit_tokens": len(at_limit.split()),
            "parse_at_limit_s": _best(lambda: parse_script(at_limit + "\n", "long.sot"), repeat),
            "megabyte_chars": len(megabyte), "refuse_megabyte_s": _best(refuse, repeat),
            "load_average_1min": os.getloadavg()[0], "machine": machine(), "versions": versions("lark")}


def table(r: dict[str, Any]) -> str:
    rows = [("the limit (MAX_LINE_CHARS)", f"{r['max_line_chars']:,} characters"),
            (f"a line of {r['at_limit_tokens']:,} words at the limit, parsed", f"{r['parse_at_limit_s']:.3f} s"),
            (f"a line of {r['megabyte_chars']:,} characters, refused (located)",
             f"{r['refuse_megabyte_s'] * 1e3:.2f} ms")]
    return "\n".join(["| what | time |", "|---|---|"] + [f"| {a} | {b} |" for a, b in rows])


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--json", type=Path)
    a = p.parse_args(argv)
    r = run(a.repeat)
    print(table(r))
    if a.json:
        a.json.write_text(json.dumps(r, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
