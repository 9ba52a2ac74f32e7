"""SeqPlay (sot-core, 2010): play a recorded sequence of postures, one line per tick.

    new SeqPlay seqplay
    seqplay.load motion.pos                          # lines "time q1 q2 ...": the time is not used
    plug seqplay.position featureSeqplayDes.errorIN  # each new tick: the next line's vector

`position` gives the first posture at its first computation, then the next one at each new time, and holds the
last when the sequence is over (sot-core's getNextPosition). A file loaded again is appended, as in 2010.
Every value of a line is read (sot-core's parser dropped a line's last value when no blank followed it).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import PathArg

if TYPE_CHECKING:
    from ..graph.pool import Pool


class SeqPlay(Entity):
    """position: the postures of a loaded file, the next one at each new time, then the last one held."""

    class_name = "SeqPlay"
    doc = "plays the postures of a file (load FILE: lines 'time q1 q2 ...'): position, one line per tick"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.postures: list[np.ndarray] = []
        self.rank = -1  # the line `position` gave last (-1: none yet)
        self.position = self.add_output("position", types.VECTOR, self._next, always=True,
                                        doc="the next posture of the sequence at each new time (the last one "
                                            "held at the end)")

    def _next(self, t: int) -> np.ndarray:
        if not self.postures:
            raise ArgError(f"{self.name}: no sequence loaded (use '{self.name}.load FILE')")
        if self.rank < len(self.postures) - 1:
            self.rank += 1
        return self.postures[self.rank]

    @command("load", Arg("file", PathArg()), help="Append the postures of FILE (lines 'time q1 q2 ...').")
    def load(self, file: str) -> str:
        path = Path(file)
        lines = path.read_text().splitlines()  # a missing file: the OSError becomes a located message
        new: list[np.ndarray] = []  # all lines checked before any is added: a bad file changes nothing
        for k, line in enumerate(lines, 1):
            words = line.split()
            if not words:
                continue
            try:
                values = np.array([float(w) for w in words[1:]])
            except ValueError:
                raise ArgError(f"{self.name}.load: {path}:{k}: not a line of numbers: {line.strip()[:60]!r}") \
                    from None
            if values.size == 0 or not np.all(np.isfinite(values)):
                raise ArgError(f"{self.name}.load: {path}:{k}: expected a time and finite values")
            first = (self.postures or new or [values])[0]
            if values.size != first.size:
                raise ArgError(f"{self.name}.load: {path}:{k}: {values.size} values, but the sequence has "
                               f"{first.size}")
            values.flags.writeable = False
            new.append(values)
        self.postures.extend(new)
        self.position.invalidate()
        return f"{self.name}: {len(new)} postures loaded ({len(self.postures)} in the sequence)"

    @command("rewind", help="Start the sequence again from its first posture.")
    def rewind(self) -> None:
        self.rank = -1
        self.position.invalidate()

    def display(self) -> str:
        where = "not started" if self.rank < 0 else f"at posture {self.rank + 1}"
        return super().display() + f"\n  {len(self.postures)} postures, {where}"
