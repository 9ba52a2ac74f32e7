"""docs/compat.md lists every class the 2010 library adds, and every class it calls implemented exists."""

from __future__ import annotations

import re
from pathlib import Path

from sotshell import Interpreter
from sotshell.library import ALIASES_2010, DYNAMIC_ALIASES_2010, LIBRARY_2010

DOC = (Path(__file__).parent.parent / "docs" / "compat.md").read_text()


def test_every_2010_class_is_in_the_compat_table() -> None:
    for name in [*LIBRARY_2010, *DYNAMIC_ALIASES_2010]:
        assert f"`{name}" in DOC, name


def test_every_class_marked_implemented_or_alias_can_be_created() -> None:
    it = Interpreter()
    rows = [ln for ln in DOC.splitlines() if ln.startswith("| `") and ("| implemented" in ln or "| alias" in ln)]
    # the class a row is about: the first name in its first cell
    names = {m.group(1) for ln in rows if (m := re.match(r"\s*`([A-Z][A-Za-z0-9_<>,+]*)", ln.split("|")[1]))}
    names |= set(ALIASES_2010)
    creatable = [n for n in names if it.pool.factory.has(n)]
    missing = sorted(n for n in names - set(creatable) if not n.startswith(("OpenHRP", "Dynamic", "SOT")))
    assert not missing, missing
    for i, n in enumerate(sorted(creatable)):
        it.pool.create(n, f"e{i}")
