"""Remote vector signals of a ServerCommand entity (the paper's createOutputVectorSignal /
createInputVectorSignal): outputs a client writes, which the graph reads; inputs the graph feeds, recorded at
every tick as [time stamp in seconds, values...] for clients to read, in time order.

An output holds what the client last wrote; its size is fixed by the first write, and a write is checked
against the inputs it is plugged into before it is accepted, so a wrong size is the client's error and the
tick never sees it. An input's records are kept in a ring buffer (`buffer SIGNAL N`, default 1000).
"""

from __future__ import annotations

import re
from collections import deque
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ArgError
from ..graph import types
from ..graph.signal import Input, Output

if TYPE_CHECKING:
    from ..graph.entity import Entity

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
DEFAULT_BUFFER = 1000


class RemoteInput:
    """An input signal the graph feeds and clients read: its records, oldest first."""

    __slots__ = ("signal", "records", "seq", "read_seq", "warned")

    def __init__(self, signal: Input, buffer: int) -> None:
        self.signal = signal
        self.records: deque[tuple[int, int, np.ndarray]] = deque(maxlen=buffer)  # (seq, tick, record)
        self.seq = 0
        self.read_seq = 0  # the last record readSeqInputVectorSignal returned
        self.warned = False


class RemoteSignals:
    """The remote signals of one entity, by rank (the integer the create calls return)."""

    def __init__(self, entity: Entity) -> None:
        self.entity = entity
        self.outputs: list[Output] = []
        self.inputs: list[RemoteInput] = []

    # -- creation ----------------------------------------------------------------------------------------
    def _check_name(self, name: str) -> None:
        if not _NAME.match(name):
            raise ArgError(f"'{name[:80]}' is not a valid signal name (letters, digits and _, not first a digit)")

    def create_output(self, name: str) -> int:
        """A new output (or the rank of the one already of that name: a client that reconnects)."""
        self._check_name(name)
        for rank, sig in enumerate(self.outputs):
            if sig.name == name:
                return rank
        if name in self.entity.signals:
            raise ArgError(f"{self.entity.name} already has a signal '{name}' (not a remote output)")
        sig = self.entity.add_output(name, types.VECTOR, None, doc="written by a remote client")
        self.outputs.append(sig)
        return len(self.outputs) - 1

    def create_input(self, name: str) -> int:
        self._check_name(name)
        for rank, rin in enumerate(self.inputs):
            if rin.signal.name == name:
                return rank
        if name in self.entity.signals:
            raise ArgError(f"{self.entity.name} already has a signal '{name}' (not a remote input)")
        sig = self.entity.add_input(name, types.VECTOR, doc="recorded each tick for remote clients")
        self.inputs.append(RemoteInput(sig, DEFAULT_BUFFER))
        return len(self.inputs) - 1

    def _output(self, rank: int) -> Output:
        if not 0 <= rank < len(self.outputs):
            raise ArgError(f"no remote output signal of rank {rank} ({len(self.outputs)} created)")
        return self.outputs[rank]

    def _input(self, rank: int) -> RemoteInput:
        if not 0 <= rank < len(self.inputs):
            raise ArgError(f"no remote input signal of rank {rank} ({len(self.inputs)} created)")
        return self.inputs[rank]

    # -- the client writes -------------------------------------------------------------------------------
    def write(self, rank: int, values: Any) -> None:
        """The output's value from now on; checked first (size, finite, what it is plugged into)."""
        sig = self._output(rank)
        v = np.array(values, dtype=float).reshape(-1)
        if sig.value is not None and v.shape != sig.value.shape:
            raise ArgError(f"{sig.fullname} has size {sig.value.size}; got {v.size} values")
        if not np.isfinite(v).all():
            raise ArgError(f"{sig.fullname}: the values contain nan or inf")
        for reader in self.entity.pool.readers_of(sig):
            try:
                reader.check(v)
            except ArgError as e:
                raise ArgError(f"{sig.fullname} is plugged into {reader.fullname}, which refuses these values: "
                               f"{e}") from None
        v.flags.writeable = False
        sig.publish(v, self.entity.pool.time)

    # -- the graph feeds, clients read -------------------------------------------------------------------
    def record(self, t: int, period: float) -> None:
        """Each tick (and each pull of `synchro`): one record per plugged input, at most one per tick."""
        for rin in self.inputs:
            sig = rin.signal
            if not sig.is_set or (rin.records and rin.records[-1][1] >= t):
                continue
            try:
                v = sig(t)
            except (ArgError, ValueError, ArithmeticError) as e:
                if not rin.warned:
                    rin.warned = True
                    self.entity.pool.warn(f"{sig.fullname}: not recorded at tick {t}: {e}")
                continue
            flat = np.ravel(v)
            rec = np.empty(flat.size + 1)
            rec[0] = t * period
            rec[1:] = flat
            rin.seq += 1
            rin.records.append((rin.seq, t, rec))

    def latest(self, rank: int, t: int, period: float) -> np.ndarray:
        """The latest record; before the first one, the value now (stamped now)."""
        rin = self._input(rank)
        if rin.records:
            return rin.records[-1][2]
        v = np.ravel(rin.signal(t))
        return np.concatenate(([t * period], v))

    def since_last_read(self, rank: int) -> list[np.ndarray]:
        """Every record since the last call (of any client), oldest first; those the buffer dropped are lost."""
        rin = self._input(rank)
        out = [rec for seq, _, rec in rin.records if seq > rin.read_seq]
        if rin.records:
            rin.read_seq = rin.records[-1][0]
        return out

    def set_buffer(self, name: str, n: int) -> None:
        for rin in self.inputs:
            if rin.signal.name == name:
                rin.records = deque(rin.records, maxlen=n)
                return
        names = [r.signal.name for r in self.inputs]
        raise ArgError(f"{self.entity.name} has no remote input signal '{name}'"
                       f"{' (' + ', '.join(names) + ')' if names else ' (none created)'}")
