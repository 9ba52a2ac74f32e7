"""sot-core's `Flags` (served as `dynamic_graph.sot.core.Flags`): here, below the signals, because setting a
flags signal from a string reads the string as this class does (`signal_base`), and `sot.core` sits above
the signals (its classes come from the class table)."""

from __future__ import annotations

from typing import Any

from ..language import literals as lit


class Flags(lit.Flags):
    """sot-core's Flags: from a string, its first character is row 0 (sot-core 4's reading; the .sot
    language of 2010 reads the last character as row 0), or from a sequence of booleans (item i: row i)."""

    __slots__ = ()

    def __init__(self, flags: Any = "") -> None:
        if isinstance(flags, lit.Flags):
            super().__init__(flags.bits, flags.width, flags.ext)
            return
        if isinstance(flags, str):
            text = flags.strip()
            if any(c not in "01" for c in text):
                raise ValueError(f"Flags: expected a string of 0 and 1, got {flags!r}")
            super().__init__(int(text[::-1], 2) if text else 0, len(text), False)
            return
        items = [bool(x) for x in flags]
        super().__init__(sum(1 << i for i, b in enumerate(items) if b), len(items), False)

    def __repr__(self) -> str:
        text = "".join("1" if self(i) else "0" for i in range(self.width))
        return f"Flags({text!r})"


Flags.__module__ = "sotshell.dynamic_graph.sot.core"  # where scripts import it from (sot-core's place)
