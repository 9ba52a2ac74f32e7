"""TimeLine (sot-pattern-generator's StepTimeLine): the clock of online stepping. Each period it asks a step
computer for the next step, puts it in a step queue and has a PG manager send it to the pattern generator.

    new TimeLine timeline
    timeline.setQueue stepqueue          # a StepQueue
    timeline.setComputer stepcomp        # a StepComputerPos (or another step computer)
    timeline.setPGManager steppg         # a PGManager
    OpenHRP.periodicCall addSignal timeline.trigger
    timeline.state start                 # ... timeline.state stop

The state machine is 2010's: `start` starts the queue's sequence and the manager's; then every `period` ticks
(160 = 0.8 s at first, then the duration of the step the manager changed, + 25 ms) the computer gives the
next step, which the manager introduces; after the first 3 steps the first step of the queue is also changed
(the computer's correction, which the manager sends as a change of the next step). The three entities
provide these operations as methods of the 2010 names: the queue `startSequence()`, the computer
`nextStep(queue, t)` and `changeFirstStep(queue, t)`, the manager `startSequence(queue)`,
`introduceStep(queue)`, `changeNextStep(queue)` (the step's duration in s, < 0 when none), `stopSequence(queue)`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import Choice, EntityArg

if TYPE_CHECKING:
    from ..graph.pool import Pool

PERIOD_DEFAULT = 160  # ticks: 0.8 s
FIRST_STEP_TO_MODIFY = 3

_NEEDS = {"queue": ("startSequence",), "computer": ("nextStep", "changeFirstStep"),
          "manager": ("startSequence", "introduceStep", "changeNextStep", "stopSequence")}


class TimeLine(Entity):
    """Introduces a step computed online into the pattern generator every period (state start|stop)."""

    class_name = "TimeLine"
    aliases = ("StepTimeLine",)
    doc = "online stepping clock: setQueue, setComputer, setPGManager, state start|stop; plug its trigger"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.queue: Entity | None = None
        self.computer: Entity | None = None
        self.manager: Entity | None = None
        self.state = "stopped"
        self.period = PERIOD_DEFAULT
        self.last_introduction = 0
        self.starting_steps = 0
        self.trigger = self.add_output("trigger", types.INT, self._trigger, always=True,
                                       doc="pulling it advances the time line (once per tick)")

    def _trigger(self, t: int) -> int:
        if self.state == "started":
            if self.last_introduction + self.period <= t:
                if self.starting_steps < FIRST_STEP_TO_MODIFY:
                    self.starting_steps += 1
                else:
                    self.computer.changeFirstStep(self.queue, t)
                    duration = float(self.manager.changeNextStep(self.queue))
                    self.period = PERIOD_DEFAULT if duration < 0 else int((duration + 0.025) * 200.0)
                self.computer.nextStep(self.queue, t)
                self.manager.introduceStep(self.queue)
                self.last_introduction = t
        elif self.state == "starting":
            self.queue.startSequence()
            self.manager.startSequence(self.queue)
            self.last_introduction = t - self.period + 1  # the first step at the next tick
            self.starting_steps = 0
            self.state = "started"
            self.period = PERIOD_DEFAULT
        elif self.state == "stopping":
            self.manager.stopSequence(self.queue)
            self.state = "stopped"
        return t

    def _check(self, role: str, e: Entity) -> Entity:
        missing = [m for m in _NEEDS[role] if not callable(getattr(e, m, None))]
        if missing:
            raise ArgError(f"{self.name}: entity '{e.name}' ({e.class_name}) cannot be the time line's {role}: it "
                           f"has no {', '.join(missing)}")
        return e

    @command("setQueue", Arg("queue", EntityArg()), help="The StepQueue the steps go through.")
    def set_queue(self, e: Entity) -> None:
        self.queue = self._check("queue", e)

    @command("setComputer", Arg("computer", EntityArg()), help="The step computer (StepComputerPos, ...).")
    def set_computer(self, e: Entity) -> None:
        self.computer = self._check("computer", e)

    @command("setPGManager", Arg("manager", EntityArg()), help="The PGManager that sends steps to the PG.")
    def set_manager(self, e: Entity) -> None:
        self.manager = self._check("manager", e)

    @command("state", Arg("state", Choice("start", "stop"), default=None),
             help="Start or stop stepping (no argument: show the state).")
    def set_state(self, what: str | None = None) -> str | None:
        if what is None:
            return f"state = {self.state}"
        if what == "start":
            unset = [r for r, e in (("queue", self.queue), ("computer", self.computer),
                                    ("PG manager", self.manager)) if e is None]
            if unset:
                raise ArgError(f"{self.name} cannot start: no {', '.join(unset)} given (setQueue, setComputer, "
                               f"setPGManager)")
            self.state = "starting"
        elif self.state in ("starting", "started"):
            self.state = "stopping"
        return None

    def forget(self, other: Entity) -> None:
        super().forget(other)
        for attr in ("queue", "computer", "manager"):
            if getattr(self, attr) is other:
                setattr(self, attr, None)
                if self.state != "stopped":
                    self.state = "stopped"

    def display(self) -> str:
        return (f"TimeLine {self.name}: state {self.state}, period {self.period} ticks, last introduction at "
                f"{self.last_introduction}")


CLASSES = [TimeLine]
