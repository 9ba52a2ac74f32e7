"""The entities that send steps to the `PatternGenerator` while it walks (sot-pattern-generator, 2007-2010).

`PGManager` (`initPg pg`): starts an on-line walk on a `StepQueue` (the PG's initState, then
`:StartOnLineStepSequencing` with the queue's footprints), sends each new footprint (`addStep`), stops it.
`TimeLine` (StepTimeLine): once every `period` ticks (160, 0.8 s) while started, asks the `StepComputerPos` for a
step (from the fourth one on, the first step changed by the hands), queues it and has the `PGManager` send it;
`state start|stop`; its output `trigger` runs it (refresh it each tick: `OpenHRP.periodicCall addSignal
timeline.trigger`). `NextStepPgSot` is the 2007 all-in-one: the hands' frame, the step, the PG.

The 2010 PG changed a step already planned (ChangeOnLineStep); sotshell's plans are not changed in the preview
window, so a changed step (`changeFirstStep`) shapes the step sent next: its x and θ, and its |y| on the
side of the foot that moves (noted once at `initPg`).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ...errors import ArgError
from ...graph import Arg, Entity, command, types
from ...graph.commands import Int, PathArg, Word
from ._links import linked, need
from .hands import hands_frame, step_from_hands
from .queue import FootPrint, StepQueue, feet_spacing

if TYPE_CHECKING:
    from ...graph.pool import Pool
    from ..pattern_generator import PatternGenerator
    from .hands import StepComputerPos

_STATES = ("start", "stop")



def _state_command(entity: Any, state: str | None, stopping: str) -> str | None:
    """`state start|stop` of the 2010 stepping entities (the state machine runs it at the next tick); no
    argument: the state."""
    if state is None:
        return f"state = {entity.state}"
    if state not in _STATES:
        raise ArgError(f"{entity.name}.state: expected start or stop, got '{state}'")
    entity.state = "starting" if state == "start" else stopping
    return None


class _SendsToPg(Entity):
    """An entity that sends steps to a pattern generator (`initPg`): the link drawn and forgotten with it."""

    pg: Entity | None = None

    def forget(self, other: Entity) -> None:
        super().forget(other)
        if other is self.pg:
            self.pg = None

    def graph_links(self) -> list[tuple[Entity, str]]:
        return [(self.pg, "pg")] if self.pg is not None else []


class PGManager(_SendsToPg):
    """Configures the pattern generator for on-line stepping and sends it the steps of a StepQueue."""

    class_name = "PGManager"
    doc = "sends a StepQueue's steps to the PatternGenerator while it walks: initPg NAME, savesteps"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.pg: PatternGenerator | None = None
        self.sent: list[tuple[float, float, float]] = []
        self._change: FootPrint | None = None

    def _pg(self) -> PatternGenerator:
        return need(self.pg, "pattern generator", "initPg", self.name)  # type: ignore[return-value]

    @command("initPg", Arg("name", Word(), default="pg"), help="The PatternGenerator to drive (default pg).")
    def init_pg(self, name: str = "pg") -> None:
        self.pg = linked(self.pool, name, "PatternGenerator", f"{self.name}.initPg")  # type: ignore[assignment]
        self.pool.session.note(f"{self.name}.initPg: a changed step (changeFirstStep) shapes the step sent next; "
                               "sotshell does not change a step already planned (ChangeOnLineStep)")

    def start_sequence(self, queue: StepQueue) -> None:
        pg = self._pg()
        pg.init_state()
        values = [v for fp in queue.steps for v in (fp.x, fp.y, fp.theta)]
        try:
            pg.start_online(values)
        except ValueError as exc:
            raise ArgError(f"{self.name}: :StartOnLineStepSequencing: {exc}") from None
        self.sent = [(fp.x, fp.y, fp.theta) for fp in queue.steps]
        self._change = None

    def stop_sequence(self, queue: StepQueue) -> None:
        self._pg().stop_online()

    def change_next_step(self, queue: StepQueue) -> float:
        """Keep the queue's change for the step sent next; -1: the step's duration is not changed."""
        self._change = queue.first_change
        return -1.0

    def introduce_step(self, queue: StepQueue) -> None:
        fp = queue.steps[-1]
        x, y, th = fp.x, fp.y, fp.theta
        if self._change is not None:
            c = self._change
            x, y, th = c.x, math.copysign(max(abs(c.y), abs(fp.y)) if abs(c.y) > 0 else abs(fp.y), fp.y), c.theta
            self._change = None
        self._pg().add_step(x, y, th)
        self.sent.append((x, y, th))

    @command("savesteps", Arg("file", PathArg(), default="/tmp/steps.dat"),
             help="Write the steps sent (x y theta per line) to a file (default /tmp/steps.dat).")
    def save_steps(self, path: str = "/tmp/steps.dat") -> None:
        try:
            Path(path).write_text("".join(f"{x:g} {y:g} {th:g}\n" for x, y, th in self.sent))
        except OSError as exc:
            raise ArgError(f"{self.name}.savesteps: cannot write '{path}': {exc.strerror}") from None


class TimeLine(Entity):
    """Every step period, a step from the computer into the queue and to the pattern generator (StepTimeLine)."""

    class_name = "TimeLine"
    aliases = ("StepTimeLine",)
    doc = ("drives on-line stepping: setQueue, setComputer, setPGManager, state start|stop; refresh "
           "'trigger' each tick")
    PERIOD_DEFAULT = 160
    FIRST_STEP_TO_MODIFY = 3

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.queue: StepQueue | None = None
        self.computer: StepComputerPos | None = None
        self.manager: PGManager | None = None
        self.state = "stopped"
        self.period = self.PERIOD_DEFAULT
        self.last_introduction = 0
        self.n_starting = 0
        self.introduced = 0
        self.add_output("trigger", types.INT, self._trigger, always=True,
                        doc="runs the time line at each new time (refresh it every tick)")

    def _trigger(self, t: int) -> int:
        try:
            self._run(t)
        except ArgError as exc:
            self.state = "stopped"
            self.pool.warn(f"{self.name}: tick {t}: {exc}; the time line stops")
        return self.introduced

    def _run(self, t: int) -> None:
        if self.state == "started":
            if self.last_introduction + self.period <= t:
                q = need(self.queue, "queue", "setQueue", self.name)
                c = need(self.computer, "step computer", "setComputer", self.name)
                m = need(self.manager, "PG manager", "setPGManager", self.name)
                if self.n_starting < self.FIRST_STEP_TO_MODIFY:
                    self.n_starting += 1
                else:
                    c.change_first_step(q, t)  # type: ignore[attr-defined]
                    step_time = m.change_next_step(q)  # type: ignore[attr-defined]
                    self.period = self.PERIOD_DEFAULT if step_time < 0 else int((step_time + 0.025) * 200)
                c.next_step(q, t)  # type: ignore[attr-defined]
                m.introduce_step(q)  # type: ignore[attr-defined]
                self.introduced += 1
                self.last_introduction = t
        elif self.state == "starting":
            q = need(self.queue, "queue", "setQueue", self.name)
            m = need(self.manager, "PG manager", "setPGManager", self.name)
            q.start_sequence()  # type: ignore[attr-defined]
            m.start_sequence(q)  # type: ignore[attr-defined]
            self.last_introduction = t - self.period + 1
            self.n_starting = 0
            self.state = "started"
            self.period = self.PERIOD_DEFAULT
        elif self.state == "stopping":
            m = need(self.manager, "PG manager", "setPGManager", self.name)
            m.stop_sequence(self.queue)  # type: ignore[attr-defined]
            self.state = "stopped"

    @command("setQueue", Arg("name", Word(), default="stepqueue"), help="The StepQueue (default stepqueue).")
    def set_queue(self, name: str = "stepqueue") -> None:
        self.queue = linked(self.pool, name, "StepQueue", f"{self.name}.setQueue")  # type: ignore[assignment]

    @command("setComputer", Arg("name", Word(), default="stepcomp"),
             help="The StepComputerPos (default stepcomp).")
    def set_computer(self, name: str = "stepcomp") -> None:
        self.computer = linked(self.pool, name, "StepComputerPos",  # type: ignore[assignment]
                               f"{self.name}.setComputer")

    @command("setPGManager", Arg("name", Word(), default="steppg"), help="The PGManager (default steppg).")
    def set_manager(self, name: str = "steppg") -> None:
        self.manager = linked(self.pool, name, "PGManager", f"{self.name}.setPGManager")  # type: ignore[assignment]

    @command("state", Arg("state", Word(), default=None), help="start | stop the time line; no argument: show it.")
    def state_cmd(self, state: str | None = None) -> str | None:
        return _state_command(self, state, "stopping")

    @command("stepmodificationmode", Arg("mode", Word(), default=None),
             help="change (what a time line does: its queue's first step changed, the default) | add (noted). "
                  "No argument: show it.")
    def modification_mode(self, mode: str | None = None) -> str | None:
        if mode is None:
            return getattr(self, "modification", "change")
        if mode not in ("add", "change"):
            raise ArgError(f"{self.name}.stepmodificationmode: expected add or change, got '{mode}'")
        if mode == "add":
            self.pool.session.note(f"{self.name}: a time line changes its queue's first step and adds the next; "
                                   f"'add' changes nothing of that")
        self.modification = mode
        return None

    def display(self) -> str:
        return (f"sotStepTimeLine <{self.name}>:\n - timeLastIntroduction: {self.last_introduction}\n"
                f" - period: {self.period}\n - state: {self.state}")

    def forget(self, other: Entity) -> None:
        super().forget(other)
        for attr in ("queue", "computer", "manager"):
            if getattr(self, attr) is other:
                setattr(self, attr, None)

    def graph_links(self) -> list[tuple[Entity, str]]:
        links = ((self.queue, "queue"), (self.computer, "computer"), (self.manager, "PG manager"))
        return [(e, label) for e, label in links if e is not None]


class NextStepPgSot(_SendsToPg):
    """The 2007 on-line stepper: every period, the step that follows the hands, sent to the PG (addStep)."""

    class_name = "NextStepPgSot"
    doc = ("on-line steps from the hands to the PatternGenerator: initPg, state start|stop, thisIsZero record, "
           "yZeroStep, mode1d/mode3d, stepmodificationmode; refresh 'trigger' each tick")
    PERIOD_DEFAULT = 160
    drives_pg = True

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        h = types.HOMO
        self.positionLeft = self.add_input("positionLeft", h, doc="the left hand in the world (4x4)")
        self.positionRight = self.add_input("positionRight", h, doc="the right hand in the world (4x4)")
        self.leftfoot = self.add_input("leftfoot", h, doc="the left foot in the world (4x4)")
        self.rightfoot = self.add_input("rightfoot", h, doc="the right foot in the world (4x4)")
        self.contactfoot = self.add_input("contactfoot", types.INT, default=0,
                                          doc="the support foot: 0 left, 1 right (WhichFootUpper.whichFoot); "
                                              "read when the PG has no step planned")
        hands = (self.positionLeft, self.positionRight)
        self.position2handLeft = self.add_output(
            "position2handLeft", h, lambda t: hands_frame(self.positionLeft(t), self.positionRight(t),
                                                          self.leftfoot(t)),
            (self.leftfoot, *hands), doc="the hands' frame seen from the left foot")
        self.position2handRight = self.add_output(
            "position2handRight", h, lambda t: hands_frame(self.positionLeft(t), self.positionRight(t),
                                                           self.rightfoot(t)),
            (self.rightfoot, *hands), doc="the hands' frame seen from the right foot")
        # the frames the steps are computed from, plugged into the two above (2010's NextStep: a script may plug
        # others, or `compute stepper.posrefleft`)
        self.posrefleft = self.add_input("posrefleft", h, doc="the hands' frame from the left foot used for the "
                                                              "steps (plugged into position2handLeft)")
        self.posrefright = self.add_input("posrefright", h, doc="the same from the right foot (plugged into "
                                                                "position2handRight)")
        self.posrefleft.plug(self.position2handLeft)
        self.posrefright.plug(self.position2handRight)
        self.add_output("trigger", types.INT, self._trigger, always=True,
                        doc="runs the stepper at each new time (refresh it every tick)")
        self.pg: PatternGenerator | None = None
        self.state = "stoped"
        self.period = self.PERIOD_DEFAULT
        self.last_introduction = 0
        self.zero_step = round(feet_spacing(pool), 4)
        self.mode = "3d"
        self.modification = "add"
        self.lf_ref0 = np.eye(4)
        self.rf_ref0 = np.eye(4)
        self.footprints: list[tuple[float, float, float]] = []
        self.verbose = False

    def _trigger(self, t: int) -> int:
        try:
            self._run(t)
        except ArgError as exc:
            self.state = "stoped"
            self.pool.warn(f"{self.name}: tick {t}: {exc}; the stepper stops")
        return len(self.footprints)

    def _the_pg(self) -> PatternGenerator | None:
        """The pattern generator driven (NextStepPgSot needs one; NextStep only records the footprints)."""
        if self.pg is None and self.drives_pg:
            need(self.pg, "pattern generator", "initPg", self.name)
        return self.pg

    def _run(self, t: int) -> None:
        if self.state == "starting":
            pg = self._the_pg()
            y0 = self.zero_step
            self.footprints = [(0.0, -y0 / 2, 0.0), (0.0, y0, 0.0), (0.0, -y0, 0.0), (0.0, y0, 0.0)]
            if pg is not None:
                pg.init_state()
                try:
                    pg.start_online([v for fp in self.footprints for v in fp])
                except ValueError as exc:
                    raise ArgError(f":StartOnLineStepSequencing: {exc}") from None
            self.last_introduction = t - self.period + 1
            self.state = "started"
        elif self.state == "started":
            if self.last_introduction + self.period <= t:
                x, y, th = self._next_step(t)
                self.footprints.append((x, y, th))
                if self.verbose:
                    self.pool.emit(f"<T={t}> Introduced a new step: {x:g},{y:g},{th:g}")
                pg = self._the_pg()
                if pg is not None:
                    pg.add_step(x, y, th)
                self.last_introduction = t
        elif self.state == "stoping":
            pg = self._the_pg()
            if pg is not None:
                pg.stop_online()
            self.state = "stoped"

    def _next_step(self, t: int) -> tuple[float, float, float]:
        """NextStep::nextStep: the flying foot where the hands' displacement takes it (in its new frame).

        The step goes after the last footstep planned, so it moves the other foot than that one: the support
        foot of the computation is that footstep's (`contactfoot`, 0 left / 1 right, when nothing is planned).
        """
        planned = self.pg.engine.planned_footsteps() if self.pg is not None else []
        if planned:
            sfoot = 0 if planned[-1].foot == "left" else 1
        elif self.pg is None and len(self.footprints) > 1:  # NextStep alone: the feet alternate
            sfoot = 0 if self.footprints[-1][1] > 0 else 1
        else:
            sfoot = int(self.contactfoot(t))
        if sfoot != 1:
            ff_m_ref, ff_m_ref0 = self.posrefright(t), self.rf_ref0
        else:
            ff_m_ref, ff_m_ref0 = self.posrefleft(t), self.lf_ref0
        x, y, yaw = step_from_hands(sfoot, self.leftfoot(t), self.rightfoot(t), ff_m_ref, ff_m_ref0)
        if self.mode == "1d":
            return x, (-self.zero_step if sfoot != 1 else self.zero_step), 0.0
        if abs(math.degrees(yaw)) < 10.0:
            yaw = 0.0
        c, s = math.cos(yaw), math.sin(yaw)
        return x * c + y * s, -x * s + y * c, math.degrees(yaw)

    @command("initPg", Arg("name", Word(), default="pg"), help="The PatternGenerator to drive (default pg).")
    def init_pg(self, name: str = "pg") -> None:
        self.pg = linked(self.pool, name, "PatternGenerator", f"{self.name}.initPg")  # type: ignore[assignment]

    @command("state", Arg("state", Word(), default=None), help="start | stop the stepper; no argument: show it.")
    def state_cmd(self, state: str | None = None) -> str | None:
        return _state_command(self, state, "stoping")  # (2010's spelling of this entity's state)

    @command("stepmodificationmode", Arg("mode", Word(), default=None),
             help="add (send each step, the default) | change (noted: sent as add). No argument: show it.")
    def modification_mode(self, mode: str | None = None) -> str | None:
        if mode is None:
            return self.modification
        if mode not in ("add", "change"):
            raise ArgError(f"{self.name}.stepmodificationmode: expected add or change, got '{mode}'")
        if mode == "change":
            self.pool.session.note(f"{self.name}: sotshell does not change a step already planned; each step is added")
        self.modification = mode
        return None

    @command("yZeroStep", Arg("y", Word(), default=None), help="The feet spacing of the steps in place (m).")
    def y_zero(self, y: str | None = None) -> str | None:
        if y is None:
            return f"yzero = {self.zero_step:g}"
        try:
            v = float(y)
        except ValueError:
            raise ArgError(f"{self.name}.yZeroStep: expected a number, got '{y}'") from None
        if not v > 0:
            raise ArgError(f"{self.name}.yZeroStep: expected a spacing > 0 m, got {v:g}")
        self.zero_step = v
        return None

    @command("thisIsZero", Arg("what", Word()), help="record: the hands' frames now are the zero; "
             "disp_left / disp_right: show them.")
    def this_is_zero(self, what: str) -> str | None:
        if what == "record":
            t = self.pool.time
            self.rf_ref0 = np.array(self.posrefright.refresh(t), dtype=float)
            self.lf_ref0 = np.array(self.posrefleft.refresh(t), dtype=float)
            return None
        if what in ("disp_left", "disp_right"):
            m = self.lf_ref0 if what == "disp_left" else self.rf_ref0
            return f"zero_{what[5:]} = {m.tolist()}"
        raise ArgError(f"{self.name}.thisIsZero: expected record, disp_left or disp_right, got '{what}'")

    @command("mode1d", help="Steps along x only (the hands' forward motion).")
    def mode1d(self) -> None:
        self.mode = "1d"

    @command("mode3d", help="Steps in x, y and yaw (the default).")
    def mode3d(self) -> None:
        self.mode = "3d"

    @command("verbose", Arg("off", Word(), default=None), help="Print each step introduced (verbose OFF: stop).")
    def set_verbose(self, off: str | None = None) -> None:
        self.verbose = off != "OFF"

    @command("period", Arg("ticks", Int(1), default=None), help="Ticks between two steps (160). No argument: show.")
    def set_period(self, n: int | None = None) -> str | None:
        if n is None:
            return f"period = {self.period}"
        self.period = n
        return None

    def display(self) -> str:
        lines = [f"NextStep <{self.name}>:"]
        lines += [f"({x:g},{y:g},{th:g})" for x, y, th in self.footprints[-4:]]
        return "\n".join(lines)


class NextStep(NextStepPgSot):
    """NextStepPgSot's base (sot-pattern-generator's NextStep): the footprints that follow the hands, every
    period, without a pattern generator (`initPg` makes it send them, as NextStepPgSot)."""

    class_name = "NextStep"
    doc = ("the footprints that follow the hands every period (state start|stop, thisIsZero record, print); "
           "initPg to send them to a PatternGenerator")
    drives_pg = False
