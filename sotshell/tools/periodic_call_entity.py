"""PeriodicCallEntity (sot-core): signals refreshed and commands run each time its `trigger` is pulled.

    new PeriodicCallEntity pce
    pce.addSignal dyn.com            # refreshed at each trigger
    pce.addCmd "echo tick"           # run at each trigger
    OpenHRP.periodicCall addSignal pce.trigger     # as 2010 scripts drove it: once per tick
    OpenHRP.periodicCall addSignal pce.trigerOnce  # 2010: run what was added, then forget it

The same sub-commands as a robot's `periodicCall` (the class of both lists is the robot's `PeriodicCall`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..graph import Arg, Entity, command, types
from ..graph.commands import SignalArg, Text
from ..graph.signal import Signal
from ..robots.robot_simu import PERIODIC, PeriodicCall

if TYPE_CHECKING:
    from ..graph.pool import Pool


class PeriodicCallEntity(Entity):
    """A list of signals and commands run whenever `trigger` is pulled (at most once per time)."""

    class_name = "PeriodicCallEntity"
    doc = "signals refreshed and commands run each time its trigger is pulled (addSignal, addCmd, ...)"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.calls = PeriodicCall(self, "periodicCall")
        self.trigger = self.add_output("trigger", types.INT, self._run, always=True,
                                       doc="pulling it refreshes the signals and runs the commands")
        self.trigerOnce = self.add_output("trigerOnce", types.INT, self._run_once, always=True,
                                          doc="2010: pulling it runs the lists once, then forgets them "
                                              "(sot-core's trigerOnce)")

    def _run(self, t: int) -> int:
        self.calls.run(t)
        return t

    def _run_once(self, t: int) -> int:
        """sot-core's trigerOnce: run the signals and commands, then clear both lists (one-shot commands
        queued by `addCmd`, as a script's `next` procedures did)."""
        self.calls.run(t)
        PERIODIC.specs["clear"].fn(self.calls)
        return t

    @command("addSignal", Arg("signal", SignalArg()), help="Refresh a signal at each trigger.")
    def add_signal(self, sig: Signal) -> None:
        PERIODIC.specs["addSignal"].fn(self.calls, sig)

    @command("rmSignal", Arg("signal", SignalArg()), help="Stop refreshing a signal.")
    def rm_signal(self, sig: Signal) -> None:
        PERIODIC.specs["rmSignal"].fn(self.calls, sig)

    @command("addCmd", Arg("line", Text(), rest=True), help="Run a command line at each trigger.")
    def add_cmd(self, words: list[str]) -> None:
        PERIODIC.specs["addCmd"].fn(self.calls, list(words))

    @command("rmCmd", Arg("line", Text(), rest=True), help="Stop running a command line.")
    def rm_cmd(self, words: list[str]) -> None:
        PERIODIC.specs["rmCmd"].fn(self.calls, list(words))

    @command("clear", help="Forget every signal and command.")
    def clear(self) -> None:
        PERIODIC.specs["clear"].fn(self.calls)

    def display(self) -> str:
        return super().display() + "\n" + PERIODIC.specs["print"].fn(self.calls)
