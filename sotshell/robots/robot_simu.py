"""`RobotSimu`: the kinematic robot (the paper's OpenHRP entity without physics), and `RobotBase`, the control
loop every device shares (the MuJoCo `Device` subclasses it and overrides `advance`).

    new RobotSimu OpenHRP
    plug sot.control OpenHRP.control
    plug OpenHRP.state dyn.position
    OpenHRP.play 400                   # 2 s at 5 ms

One tick: `pool.time += 1`; pull `control` (q̇, size nv, Pinocchio tangent: base velocity in the base frame)
at the new time, so the whole graph is evaluated once from the state of the previous tick; state ← state ⊕
control·dt (`pin.integrate` on the Pinocchio configuration, free-flyer included, then back to the script
layout xyz + roll-pitch-yaw + joints); publish `state` at the new time; refresh the periodic signals, run the
periodic commands; call `after_tick(t)` on every entity that has it (the Tracer).
An error inside a tick (unplugged control, bad size, NaN) stops `play` / the background loop with a message
and leaves time and state as they were before that tick.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ..errors import ArgError, SotError
from ..graph import Arg, command, types
from ..graph.commands import (Bool, CommandSpec, Double, Int, SignalArg, Size, SubCommands, Text, Vector,
                              subcommand)
from ..graph.signal import Signal
from .hardware import RobotHardware
from .tick_loop import TickLoop

if TYPE_CHECKING:
    from ..graph.pool import Pool
    from .model import RobotModel

DEFAULT_DT = 0.005
#: The control periods a robot accepts (s): a tick of 1 µs to 1 s.
MIN_PERIOD, MAX_PERIOD = 1e-6, 1.0


def check_finite_state(state: np.ndarray, who: str) -> None:
    """Refuse a state with nan or inf (no non-finite value ever reaches a robot's state)."""
    # (the dot is finite for every finite state below 1e154: one dot, the elementwise test only to decide)
    if not math.isfinite(state.dot(state)) and not np.isfinite(state).all():
        raise ArgError(f"{who}: the new state would contain nan or inf (the control is too large)")


def fault_text(e: BaseException) -> str:
    """A fault of the graph in words, with the signal whose computation raised it where the graph knows it."""
    where = getattr(e, "sot_signal", None)
    text = str(e) if isinstance(e, (ArgError, SotError)) else f"{type(e).__name__}: {e}"
    if isinstance(e, SotError):
        text = e.message
    if isinstance(e, RecursionError):
        text = "the signals form a dependency loop"
    if where and where not in text:
        return f"{where} failed: {text}"
    return text


class PeriodicCall:
    """Signals to refresh and commands to run each tick (`periodicCall addSignal e.sig | addCmd "..."`)."""

    def __init__(self, owner: RobotBase, label: str) -> None:
        self.owner = owner
        self.label = label
        self.signals: list[Signal] = []
        self.commands: list[tuple[str, Callable[[], None]]] = []

    def run(self, t: int) -> None:
        entities = self.owner.pool.entities
        for s in self.signals:
            if entities.get(s.entity.name) is not s.entity or s.entity.signals.get(s.name) is not s:
                self.signals.remove(s)  # its entity was destroyed (or the signal removed)
                return self.run(t)
            s.refresh(t)  # recomputed from what changed this tick (the new state included)
        for line, run in self.commands:
            try:
                run()
            except SotError as e:
                raise ArgError(f"periodic command '{line}': {e.message}") from None


#: The sub-commands of `periodicCall` / `periodicCallBefore`, declared like commands.
PERIODIC = SubCommands()


@subcommand(PERIODIC, "addSignal", Arg("signal", SignalArg()), help="Refresh SIGNAL each tick.")
def _add_signal(calls: PeriodicCall, sig: Signal) -> None:
    if sig in calls.signals:  # (dynamic-graph's PeriodicCall kept its signals by name: a second add replaced it)
        calls.owner.pool.session.note(f"{sig.fullname} is already refreshed each tick: refreshed once, as before")
        return
    calls.signals.append(sig)


@subcommand(PERIODIC, "rmSignal", Arg("signal", SignalArg()), help="Stop refreshing SIGNAL.")
def _rm_signal(calls: PeriodicCall, sig: Signal) -> None:
    if sig not in calls.signals:
        raise ArgError(f"{sig.fullname} is not refreshed each tick (see periodicCall print)")
    calls.signals.remove(sig)


@subcommand(PERIODIC, "addCmd", Arg("command", Text(), rest=True),
            help='Run a line of script each tick (quote it: addCmd "sot.display").')
def _add_cmd(calls: PeriodicCall, words: list[str]) -> None:
    line = " ".join(words)
    compile_line = calls.owner.pool.session.compile_line
    if compile_line is None:
        raise ArgError("periodic commands need an interpreter (this pool has none)")
    fname = f"<{calls.owner.name}.{calls.label} {len(calls.commands) + 1}>"
    calls.commands.append((line, compile_line(line, fname)))


@subcommand(PERIODIC, "rmCmd", Arg("command", Text(), rest=True), help="Stop running that line.")
def _rm_cmd(calls: PeriodicCall, words: list[str]) -> None:
    line = " ".join(words)
    for i, (ln, _) in enumerate(calls.commands):
        if ln == line:
            del calls.commands[i]
            return
    raise ArgError(f"no periodic command '{line}' (see periodicCall print)")


@subcommand(PERIODIC, "clear", help="Remove every signal and command.")
def _clear(calls: PeriodicCall) -> None:
    calls.signals.clear()
    calls.commands.clear()


@subcommand(PERIODIC, "print", help="List the signals and commands.")
def _print(calls: PeriodicCall) -> str:
    lines = [f"{calls.label}: {len(calls.signals)} signal(s), {len(calls.commands)} command(s)"]
    lines += [f"  signal {s.fullname}" for s in calls.signals]
    lines += [f"  cmd {line}" for line, _ in calls.commands]
    return "\n".join(lines)


#: The kinds of hold (`FaultHold`): a fault of the graph in the background loop, a control with nan/inf.
FAULT, NONFINITE = "fault", "nonfinite"


class FaultHold:
    """The one fault hold of a robot (RobotSimu and the MuJoCo Device alike): while the control cannot be
    applied, the robot holds its last finite command (zero velocity), with one warning when the hold begins
    and one note when the control is applied again. Two kinds, counted apart: `FAULT` (the background loop
    holds any fault of the graph, so that a typo does not drop the robot) and `NONFINITE` (a control with
    nan/inf, which a Device holds even in `play`)."""

    #: per kind: what stays while held, when the hold ends, what the note says then
    TEXTS = {
        FAULT: ("the robot stays where it is", "the control computes again",
                "the control computes again ({n} tick(s) held so far); the robot follows it"),
        NONFINITE: ("the joints stay", "it is finite again",
                    "the control is finite again ({n} tick(s) held so far)"),
    }

    def __init__(self, robot: RobotBase) -> None:
        self.robot = robot
        self.reason: str | None = None
        self.kind: str | None = None
        self.ticks = {FAULT: 0, NONFINITE: 0}

    def hold(self, t: int, kind: str, reason: str) -> None:
        """Tick t is held for `reason`: counted, warned when a hold of this kind begins."""
        self.ticks[kind] += 1
        if self.kind != kind:
            self.reason, self.kind = reason, kind
            stays, until, _ = self.TEXTS[kind]
            self.robot.pool.warn(f"{self.robot.name}: tick {t}: {reason}; holding the last finite command "
                                 f"({stays}) until {until}")

    def release(self, t: int) -> None:
        """Tick t applied its control: a hold ends, with a note."""
        kind = self.kind
        if kind is not None:
            self.reason = self.kind = None
            self.robot.pool.emit(f"{self.robot.name}: tick {t}: " + self.TEXTS[kind][2].format(n=self.ticks[kind]))

    def clear(self) -> None:
        """The robot was put somewhere else (`set`): no hold goes on, nothing said."""
        self.reason = self.kind = None


class RobotBase(RobotHardware):
    """A robot device: its tick, `periodicCall`, `after_tick`; `play`, `start`/`stop` on its `TickLoop`
    (`robots/tick_loop.py`: the pacing, the background thread, the pacing's figures).

    A subclass overrides `advance(t, control)` (integration, physics; it must publish `state` at time t and
    leave everything unchanged when it raises) and may override `initial_state()`.
    """

    kind = "device"
    #: Whether a tick whose periodic commands fail after the step can be taken back (the state is all there
    #: is: kinematic); a simulator's physics cannot, and says that the state was updated.
    can_undo_tick = True

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.dt = DEFAULT_DT
        self._q: np.ndarray | None = None  # the Pinocchio configuration of `_q_of`, the state published last
        self._q_of: np.ndarray | None = None
        self.realtime = False
        self.robot: RobotModel | None = self._load_robot()
        self.control = self.add_input("control", types.VECTOR, validator=self._check_control,
                                      doc="q̇ (size nv), e.g. from sot.control")
        self.state = self.add_output("state", types.VECTOR, None,
                                     doc="q: xyz, roll-pitch-yaw, joints (integrated control)")
        self.state.publish(self.initial_state(), pool.time)
        self.add_hardware_signals()
        self.previousState = self.add_output("previousState", types.VECTOR, None,
                                             doc="the state before the last tick (2010: previousState)")
        self.previousState.publish(self.state.value, pool.time)
        self.previousControl = self.add_output("previousControl", types.VECTOR, self._previous_control,
                                               (self.previousState,),
                                               doc="the control applied at the last tick (zeros before)")
        self._last_u: np.ndarray | None = None
        self._track_u = False  # the control is kept (copied) each tick once previousControl has been read
        # what a device records of each tick once its state is published (RobotSimu, for its ZMP): None
        # while nothing needs it, so that a tick pays one test
        self.after_advance: Callable[[int, np.ndarray], None] | None = None
        self.before = PeriodicCall(self, "periodicCallBefore")
        self.after = PeriodicCall(self, "periodicCall")
        self.loop = TickLoop(self)
        self.ticks = 0
        self.fault_hold = FaultHold(self)
        self._zero: np.ndarray | None = None
        self._applied: np.ndarray | None = None  # the control applied by the last tick (for after_advance)
        self._after_key: tuple | None = None
        self._after_list: list[Callable[[int], None]] = []

    # -- to be overridden ----------------------------------------------------------------------------------
    def _load_robot(self) -> RobotModel:
        from .dynamic import robot_of

        return robot_of(self.pool)

    def initial_state(self) -> np.ndarray:
        """The robot's reference posture (`reference_state`), or zeros when there is no robot."""
        if self.robot is None:
            return np.zeros(0)
        return np.array(self.robot.reference_state, dtype=float)

    def integrate(self, state: np.ndarray, control: np.ndarray, dt: float) -> np.ndarray:
        """state ⊕ control·dt: `pin.integrate` on the configuration (free-flyer on SE(3)); plain Euler after
        a `resize` to a size that is not the robot's."""
        robot = self.robot
        if robot is None or state.shape[0] != robot.nv:
            return state + control * dt
        # The configuration of the state published last is kept (that state is read-only, so it cannot have
        # changed): no roll-pitch-yaw -> quaternion conversion per tick.
        q = self._q if state is self._q_of else robot.state_to_q(state)
        q = robot.integrate(q, control * dt)
        new = robot.unit_q_to_state(q)
        new.flags.writeable = False
        q.flags.writeable = False
        self._q, self._q_of = q, new
        return new

    def configuration_of(self, state: np.ndarray) -> np.ndarray | None:
        """The Pinocchio configuration (size nq, read-only) of `state` when it is the state this robot
        published last (kept beside it; that state is read-only), else None: a reader such as `Dynamic`
        spares the roll-pitch-yaw -> quaternion conversion."""
        return self._q if state is self._q_of else None

    def advance(self, t: int, control: np.ndarray) -> None:
        """One period: integrate the control and publish the new state at time t (refused, state unchanged,
        when the new state would not be finite)."""
        new = self.integrate(self.state.value, control, self.dt)
        check_finite_state(new, self.name)
        self.state.publish(new, t)

    def _previous_control(self, t: int) -> np.ndarray:
        self._track_u = True
        if self._last_u is None or self._last_u.shape != self.state.value.shape:
            return np.zeros(self.state.value.shape[0])
        return self._last_u.copy()


    # -- the robot's own inputs, checked at the command (stopped or running) -----------------------------
    def _check_control(self, u: Any) -> Any:
        """A control given by `set` has the state's size and is finite (a plugged one is checked each tick)."""
        n = self.state.value.shape[0]
        if not isinstance(u, np.ndarray) or u.shape != (n,):
            raise ArgError(f"{self.name}.control is q̇, a vector of size {n} (the state's), got one of size "
                           f"{np.size(u)}")
        if not np.isfinite(u).all():
            raise ArgError(f"{self.name}.control contains nan or inf")
        return u

    def set_output(self, sig: Signal, value: Any) -> bool:
        """`set ROBOT.state V` is `ROBOT.set V` (its size and values checked now, not at the next tick)."""
        if sig is not self.state:
            return False
        try:
            self.set_state(value)
        except ArgError as e:
            if self.loop.running:  # (said as the shell's guard says it of every refused command)
                raise ArgError(f"refused while {self.name} runs: {e}") from None
            raise
        return True

    # -- one tick ------------------------------------------------------------------------------------------
    def _pull_control(self, t: int) -> np.ndarray:
        """The control at time t, pulled (the whole graph under it is evaluated); a Device times it."""
        return self.control(t)

    def _read_control(self, t: int) -> np.ndarray:
        """The control, pulled and checked: plugged, of the state's size (raises ArgError otherwise)."""
        if not self.control.is_set:
            raise ArgError(f"{self.name}.control is not plugged (plug sot.control {self.name}.control)")
        u = self._pull_control(t)
        n = self.state.value.shape[0]
        if not isinstance(u, np.ndarray) or u.shape != (n,):
            size = u.size if isinstance(u, np.ndarray) else "?"
            raise ArgError(f"{self.name}.control has size {size} but the state has size {n}")
        return u

    #: Whether a control with nan/inf is held (zero velocity, one warning) even outside the background loop
    #: (the Device: its servos must never see one) rather than an error of the tick (RobotSimu's `play`).
    holds_nonfinite_control = False

    def _apply_control(self, t: int, hold: bool) -> np.ndarray:
        """Read the control and advance with it; the one fault hold of every robot: a control with nan/inf
        (`holds_nonfinite_control`) and, with `hold` (the background loop), any fault of the graph or of the
        advance make the robot hold its last finite command instead (`FaultHold`). Returns the control
        applied."""
        try:
            u = self._read_control(t)
            # (u·u is finite for every finite u below 1e154: one dot instead of an elementwise test, which
            # only decides when the dot is not finite)
            if not math.isfinite(u.dot(u)) and not np.isfinite(u).all():
                if self.holds_nonfinite_control:
                    bad = int(np.count_nonzero(~np.isfinite(u)))
                    return self._held(t, NONFINITE, f"the control has {bad} nan/inf value(s)")
                raise ArgError(f"{self.name}.control contains nan or inf")
            self.advance(t, u)
        except Exception as e:  # noqa: BLE001 - any fault of the graph is held, a bug of an entity included
            if not hold:
                raise
            return self._held(t, FAULT, fault_text(e))
        self.fault_hold.release(t)
        return u

    def _held(self, t: int, kind: str, reason: str) -> np.ndarray:
        """A held tick: the hold counted (warned once), the robot advanced by zero velocity."""
        self.fault_hold.hold(t, kind, reason)
        u = self._held_control()
        self.advance(t, u)
        return u

    @property
    def hold_reason(self) -> str | None:
        """Why the robot holds its last finite command now (None: it follows its control)."""
        return self.fault_hold.reason

    @property
    def held_ticks(self) -> int:
        """The ticks held for a fault of the background loop so far."""
        return self.fault_hold.ticks[FAULT]

    def _after_steps(self) -> list[Callable[[int], None]]:
        """The one ordered list of what runs after a tick's state is published: the robot's own record
        (`after_advance`), the `periodicCall` signals and commands, each entity's `after_tick` (tracer,
        pattern generator: `Pool.after_tick_hooks`), the session's listeners and services. Made again only
        when one of its sources changed (each is a list kept by its owner: compared by identity)."""
        hooks = self.pool.after_tick_hooks()
        listeners = self.pool.session.tick_listeners()
        own = self.after_advance
        key = self._after_key
        if key is None or key[0] is not own or key[1] is not hooks or key[2] is not listeners:
            steps: list[Callable[[int], None]] = []
            if own is not None:
                steps.append(lambda t: own(t, self._applied))
            steps.append(self.after.run)
            steps += hooks
            steps += listeners
            self._after_list = steps
            self._after_key = (own, hooks, listeners)
        return self._after_list

    def tick(self, hold: bool = False) -> int:
        """Advance one control period; returns the new time. Raises ArgError (time and state unchanged).

        With `hold` (the background loop), a control that cannot be computed, or that would make the state
        non-finite, is not an error: the robot holds the last finite command (zero velocity: it stays where
        it is), a warning names the entity and signal that failed, and the loop goes on; the first tick whose
        control computes again ends the hold, with a note (`_apply_control`, `FaultHold`)."""
        pool = self.pool
        old = pool.time
        t = old + 1
        pool.time = t
        prev = self.previousState.value, self.previousState.time, self._last_u  # (references: no copy)
        try:
            self.before.run(t)
            before = self.state.value
            u = self._apply_control(t, hold)
            self.previousState.publish(before, t)
            if self._track_u:
                self._last_u = np.array(u, dtype=float)
        except (ArgError, ValueError, ArithmeticError, np.linalg.LinAlgError) as e:
            pool.time = old
            raise ArgError(f"{self.name}: tick {t}: {e}") from None
        except BaseException:
            pool.time = old
            raise
        self.ticks += 1
        self._applied = u
        try:
            for step in self._after_steps():
                step(t)
        except (ArgError, ValueError, ArithmeticError, np.linalg.LinAlgError, OSError) as e:
            if not self.can_undo_tick:
                raise ArgError(f"{self.name}: tick {t} (after the state was updated): {e}") from None
            # A periodic command after the step failed: the tick is taken back (state, clock, counts), so
            # that a failed `inc` leaves the robot where it was.
            self.state.publish(before, old)
            self.previousState.publish(prev[0], prev[1])
            self._last_u = prev[2]
            self.ticks -= 1
            pool.time = old
            raise ArgError(f"{self.name}: tick {t}: {e} (the tick is undone: the state is that of time "
                           f"{old})") from None
        return t

    def _held_control(self) -> np.ndarray:
        """What a held tick applies: zero velocity (the last finite command: the joints stay)."""
        n = self.state.value.shape[0]
        z = self._zero
        if z is None or z.shape[0] != n:
            z = self._zero = np.zeros(n)
        return z

    def control_problem(self) -> str | None:
        """Why the next tick's control would fail, or None: the control pulled now, as the next tick will pull
        it (from the state published last), checked for its size and that it keeps the state finite. The
        shell asks this after a command while the loop runs, and refuses the command when it breaks it."""
        if not self.control.is_set:
            return f"{self.name}.control would be unplugged"
        try:
            u = self.control.refresh(self.pool.time)
            n = self.state.value.shape[0]
            if not isinstance(u, np.ndarray) or u.shape != (n,):
                size = u.size if isinstance(u, np.ndarray) else type(u).__name__
                return f"{self.control.source.fullname if self.control.source else self.control.fullname} " \
                       f"would have size {size} but {self.name}'s state has size {n}"
            if not np.isfinite(u).all():
                return f"{self.name}.control would contain nan or inf"
            if not np.isfinite(self.state.value + u * self.dt).all():
                return f"{self.name}.control would make the state non-finite"
        except Exception as e:  # noqa: BLE001 - whatever the pull raises is the answer
            return fault_text(e)
        return None

    # -- commands ------------------------------------------------------------------------------------------
    def _not_running(self, what: str) -> None:
        if self.loop.running:
            raise ArgError(f"{self.name}.{what}: the loop is running; {self.name}.stop first")

    @command("inc", help="One tick: time + 1, pull the control, integrate, publish the state.")
    def inc(self) -> None:
        self._not_running("inc")
        self.tick()

    @command("play", Arg("ticks", Int(0), default=None),
             help="Run N ticks now (as fast as possible unless realtime; a Device stops if the robot falls); no N: "
                  "start, as OpenHRP's play did.")
    def play(self, n: int | None = None) -> None:
        if n is None:
            return self.start()
        self._not_running("play")
        self.loop.play(n, self.realtime)

    @property
    def dt(self) -> float:
        return self._dt

    @dt.setter
    def dt(self, value: float) -> None:
        self._dt = value
        self.pool.session.control_period = value  # what every entity that integrates over time reads

    # -- play, timestep, set, resize: declared here once; a robot overrides the hooks below ------------------
    def _period_rule(self) -> str:
        """What else a period must be, in words, for the range error (a Device: a multiple of its physics step)."""
        return ""

    def _set_period(self, dt: float) -> None:
        """Make dt (checked to be in range) the control period; a Device checks it against its physics."""
        self.dt = dt

    @command("timestep", Arg("dt", Double(), default=None),
             help="The control period in seconds (default 0.005; on MuJoCo a multiple of the physics step); no "
                  "argument: show it.")
    def timestep(self, dt: float | None = None) -> str | None:
        if dt is None:
            return f"{self.dt:g}"
        if not (MIN_PERIOD <= dt <= MAX_PERIOD):
            raise ArgError(f"{self.name}.timestep: expected a period between {MIN_PERIOD:g} and {MAX_PERIOD:g} s"
                           f"{self._period_rule()}, got {dt:g}")
        self._set_period(dt)
        return None

    @command("realtime", Arg("on", Bool()), help="Pace `play` at one tick per period (start always is).")
    def set_realtime(self, on: bool) -> None:
        self.realtime = on

    def _resize_to(self, n: int) -> None:
        """A state of size n (not the present one, not HRP-2's): the robot's reference posture when n is its
        nv, else zeros (the present state's first values kept), integrated by plain Euler."""
        cur = self.state.value
        if self.robot is not None and n == self.robot.nv:
            v = self.initial_state()
        else:
            v = np.zeros(n)
            k = min(n, cur.shape[0])
            v[:k] = cur[:k]
        self.state.publish(v, self.pool.time)

    @command("resize", Arg("n", Size(1)),
             help="The state size (the robot's nv: its reference posture; another size: zeros, plain Euler; a "
                  "Device keeps its robot's size).")
    def resize(self, n: int) -> None:
        self._not_running("resize")
        if self.state.value.shape[0] == n:
            return
        if self._hrp2_size(n, "resize"):
            return
        self._resize_to(n)

    #: Whether `set` waits for the background loop to be stopped (a Device: the simulator is reset).
    set_needs_stop = False

    def _place(self, state: np.ndarray) -> None:
        """Put the robot at `state` (checked: the state's size, finite; a copy): publish it (a Device resets
        its simulator there, at rest)."""
        self.state.publish(state, self.pool.time)

    @command("set", Arg("state", Vector()),
             help="Set the state (size nv: xyz, roll-pitch-yaw, joints); a Device puts the robot there, at rest.")
    def set_state(self, v: np.ndarray) -> None:
        n = self.state.value.shape[0]
        if v.shape != (n,) and self._hrp2_size(v.size, "set"):
            return
        if self.set_needs_stop:
            self._not_running("set")
        if v.shape != (n,):
            layout = (f" (xyz, roll-pitch-yaw and {n - 6} joints)" if self.robot is not None and n == self.robot.nv
                      else "")
            raise ArgError(f"{self.name}.set: the state has size {n}{layout}, got a vector of size {v.size}")
        if not np.all(np.isfinite(v)):
            raise ArgError(f"{self.name}.set: the state contains nan or inf")
        self._place(np.array(v, dtype=float))

    def _hrp2_size(self, n: int, what: str) -> bool:
        """A 2010 script's HRP-2 state size (`resize 46`, `set [46](...)`) on a robot with a model: the state
        keeps the model's size and posture, with a note (True); another size: False (the caller decides)."""
        from .dynamic import HRP2_STATE_SIZES

        if self.robot is None or n not in HRP2_STATE_SIZES or self.state.value.shape[0] != self.robot.nv:
            return False
        kept = "size" if what == "resize" else "posture"
        self.pool.session.note(f"{self.name}.{what}: {n} is HRP-2's state size; the state of {self.robot.name} "
                               f"has size {self.robot.nv} (6 + {self.robot.nv - 6} joints): it keeps its {kept}")
        return True

    @command("start", help="Tick in the background, one tick per period (paced); the prompt stays usable.",
             reads_only=True)
    def start(self) -> None:
        self._not_running("start")
        self.loop.start()

    @command("stop", help="Stop the background loop (and say how many of its ticks were late).", reads_only=True)
    def stop(self) -> None:
        self.loop.stop()

    def finish(self) -> None:
        """The session ends: a background loop stops at its next tick."""
        if self.running:
            self.stop()

    @property
    def running(self) -> bool:
        return self.loop.running

    @property
    def loop_thread(self) -> threading.Thread | None:
        """The thread of the background loop (None when it is not running)."""
        return self.loop.thread

    @property
    def last_error(self) -> str | None:
        """Why the background loop stopped, if a tick failed."""
        return self.loop.last_error

    @command("periodicCall", subcommands=PERIODIC, aliases=("periodicCallAfter",),
             help="Each tick, after the state: addSignal SIG, addCmd \"line\", rmSignal, rmCmd, clear, print")
    def periodic_call(self, spec: CommandSpec, args: list, word: object) -> str | None:
        return spec.fn(self.after, *args)

    @command("periodicCallBefore", subcommands=PERIODIC,
             help="Each tick, before the control is pulled: the same sub-commands as periodicCall.")
    def periodic_call_before(self, spec: CommandSpec, args: list, word: object) -> str | None:
        return spec.fn(self.before, *args)

    def on_destroy(self) -> None:
        self.stop()

    def display(self) -> str:
        state = "running" if self.running else "stopped"
        return super().display() + f"\n  dt = {self.dt:g} s, time = {self.pool.time}, loop {state}" + \
            (f"\n  last error: {self.last_error}" if self.last_error else "")


class RobotSimu(RobotBase):
    """The kinematic robot: state ← state ⊕ control·dt each tick (no physics)."""

    class_name = "RobotSimu"
    doc = ("kinematic robot: integrates control (q̇) into state each tick; play, start/stop, periodicCall; "
           "attitude (a perfect IMU), zmp, previousState, forceRARM/forceLARM (no contact: 0)")

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        from .robot_signals import KinematicZmp

        self._kzmp = KinematicZmp(self.robot) if self.robot is not None else None
        self.attitudeIN = self.add_input("attitudeIN", types.VECTOR, default=np.zeros(0),
                                         doc="2010: the attitude the robot is told (roll, pitch, yaw; e.g. "
                                             "pg.waistattitude); while given, `attitude` is it")
        self.attitude = self.add_output("attitude", types.MATRIX, self._attitude, (self.state, self.attitudeIN),
                                        doc="the base orientation (3x3, world from base): a perfect IMU "
                                            "(or attitudeIN when given)")
        self.zmp = self.add_input("zmp", types.VECTOR, np.zeros(3), fallback=self._zmp_kinematic,
                                  doc="2010: the ZMP reference sent to the robot (plug pg.zmpref OpenHRP.zmp); "
                                      "unplugged: the ZMP of the kinematic motion (Newton-Euler)")
        self.zmp.on_change = self._zmp_needs_recording
        self._zmp_last = np.zeros(3)  # what zmppreviouscontroller (RobotHardware) gives: see _zmp_previous
        # the Device's measurements, perfect on the kinematic robot: a script written for one runs on the other
        self.robotState = self.add_output("robotState", types.VECTOR, lambda t: self.state.value, (self.state,),
                                          doc="the measured state: the state itself (the Device's robotState)")
        self.velocity = self.add_output("velocity", types.VECTOR, self._previous_control, (self.previousState,),
                                        doc="the measured q̇: the control of the last tick (the Device's velocity)")
        zero = np.zeros(6)
        zero.flags.writeable = False
        for sig in ("forceRARM", "forceLARM"):
            self.add_output(sig, types.VECTOR, None,
                            doc="the wrist's force/torque: no contact in the kinematic robot, so 0 (6)")
            self.signals[sig].publish(zero, pool.time)

    def _attitude(self, t: int) -> np.ndarray:
        a = self.attitudeIN.value
        if a.size == 3:
            return pin.rpy.rpyToMatrix(float(a[0]), float(a[1]), float(a[2]))
        if a.size:
            raise ArgError(f"{self.name}.attitudeIN must be roll, pitch, yaw (3), got a vector of size {a.size}")
        s = self.state.value
        if s.shape[0] < 6:
            return np.eye(3)
        return pin.rpy.rpyToMatrix(float(s[3]), float(s[4]), float(s[5]))

    def _zmp_kinematic(self, t: int) -> np.ndarray:
        if self._kzmp is None:
            return np.zeros(3)
        z = self._kzmp(self.state.value, self.dt)
        if self.after_advance is None:
            self._zmp_needs_recording()
        return z

    def _zmp_previous(self, t: int) -> np.ndarray:
        """The zmp input of the previous tick (2010's zmppreviouscontroller)."""
        return self._zmp_last.copy()

    def _record_zmp(self, t: int, control: np.ndarray) -> None:
        """After a tick: the control (for the kinematic ZMP, once read) and the zmp input (for
        zmppreviouscontroller, while given)."""
        k = self._kzmp
        if k is not None and k.tracking and control.shape == k.v.shape:
            k.record(control)
        if self.zmp.is_set:
            z = self.zmp(t)
            if z.shape == (3,):
                self._zmp_last[:] = z

    def _zmp_needs_recording(self, _sig: object = None) -> None:
        k = self._kzmp
        on = self.zmp.is_set or (k is not None and k.tracking)
        self.after_advance = self._record_zmp if on else None
