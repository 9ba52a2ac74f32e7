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
import time as _time
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgError, SotError, TimeLimit
from ..graph import Arg, Entity, command, types
from ..graph.commands import Bool, Choice, Double, Int, Text, Vector
from ..graph.signal import Signal

if TYPE_CHECKING:
    from ..graph.pool import Pool
    from ..language.parser import Statement
    from ..robot.model import RobotModel

DEFAULT_DT = 0.005


def control_period(pool: Pool) -> float:
    """The period of the robot entity's ticks (s): entities that integrate over time (the pattern generator,
    the stabilizer) read it rather than assume 5 ms."""
    return float(pool.settings.get("period", DEFAULT_DT))
_PERIODIC = ("addSignal", "addCmd", "rmSignal", "rmCmd", "clear", "print")


class PeriodicCall:
    """Signals to refresh and commands to run each tick (`periodicCall addSignal e.sig | addCmd "..."`)."""

    def __init__(self, owner: RobotBase, label: str) -> None:
        self.owner = owner
        self.label = label
        self.signals: list[Signal] = []
        self.commands: list[tuple[str, list[Statement]]] = []

    def run(self, t: int) -> None:
        entities = self.owner.pool.entities
        for s in self.signals:
            if entities.get(s.entity.name) is not s.entity or s.entity.signals.get(s.name) is not s:
                self.signals.remove(s)  # its entity was destroyed (or the signal removed)
                return self.run(t)
            s.refresh(t)  # recomputed from what changed this tick (the new state included)
        if self.commands:
            it = self.owner.pool.settings.get("interpreter")
            for line, statements in self.commands:
                try:
                    for st in statements:
                        it.run_statement(st)
                except SotError as e:
                    raise ArgError(f"periodic command '{line}': {e.message}") from None

    def command(self, pool: Pool, what: str, args: list[str]) -> str | None:
        if what == "print":
            lines = [f"{self.label}: {len(self.signals)} signal(s), {len(self.commands)} command(s)"]
            lines += [f"  signal {s.fullname}" for s in self.signals]
            lines += [f"  cmd {line}" for line, _ in self.commands]
            return "\n".join(lines)
        if what == "clear":
            if args:
                raise ArgError(f"periodicCall clear takes no argument, got '{' '.join(args)}'")
            self.signals.clear()
            self.commands.clear()
            return None
        if what in ("addCmd", "rmCmd"):
            if not args:
                raise ArgError(f"periodicCall {what} needs a command (quote it: addCmd \"sot.display\")")
            line = " ".join(args)
            if what == "rmCmd":
                for i, (ln, _) in enumerate(self.commands):
                    if ln == line:
                        del self.commands[i]
                        return None
                raise ArgError(f"no periodic command '{line}' (see periodicCall print)")
            return self._add_cmd(pool, line)
        if len(args) != 1:
            raise ArgError(f"periodicCall {what} takes one signal (entity.signal), got {len(args)} arguments")
        sig = pool.signal(args[0])
        if what == "addSignal":
            if sig in self.signals:
                raise ArgError(f"{sig.fullname} is already refreshed each tick")
            self.signals.append(sig)
        else:
            if sig not in self.signals:
                raise ArgError(f"{sig.fullname} is not refreshed each tick (see periodicCall print)")
            self.signals.remove(sig)
        return None

    def _add_cmd(self, pool: Pool, line: str) -> None:
        from ..language.parser import parse

        it = pool.settings.get("interpreter")
        if it is None:
            raise ArgError("periodic commands need the interpreter (this pool has none)")
        fname = f"<{self.owner.name}.{self.label} {len(self.commands) + 1}>"
        statements = parse(line, fname)
        it.sources[fname] = [line]
        self.commands.append((line, statements))


class RobotBase(Entity):
    """The loop of a robot device: ticks, `play`, `start`/`stop`, `periodicCall`, `after_tick`.

    A subclass overrides `advance(t, control)` (integration, physics; it must publish `state` at time t and
    leave everything unchanged when it raises) and may override `initial_state()`.
    """

    kind = "device"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.dt = DEFAULT_DT
        self._q: np.ndarray | None = None  # the Pinocchio configuration of `_q_of`, the state published last
        self._q_of: np.ndarray | None = None
        self.realtime = False
        self.robot: RobotModel | None = self._load_robot()
        self.control = self.add_input("control", types.VECTOR, doc="q̇ (size nv), e.g. from sot.control")
        self.state = self.add_output("state", types.VECTOR, None,
                                     doc="q: xyz, roll-pitch-yaw, joints (integrated control)")
        self.state.publish(self.initial_state(), pool.time)
        self.before = PeriodicCall(self, "periodicCallBefore")
        self.after = PeriodicCall(self, "periodicCall")
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self.last_error: str | None = None
        self.ticks = 0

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
        """One period: integrate the control and publish the new state at time t."""
        self.state.publish(self.integrate(self.state.value, control, self.dt), t)

    # -- one tick ------------------------------------------------------------------------------------------
    def _read_control(self, t: int) -> np.ndarray:
        if not self.control.is_set:
            raise ArgError(f"{self.name}.control is not plugged (plug sot.control {self.name}.control)")
        u = self.control(t)
        n = self.state.value.shape[0]
        if u.shape != (n,):
            raise ArgError(f"{self.name}.control has size {u.size} but the state has size {n}")
        # (u·u is finite for every finite u below 1e154: one dot instead of an elementwise test, which only
        # decides when the dot is not finite)
        if not math.isfinite(u.dot(u)) and not np.isfinite(u).all():
            raise ArgError(f"{self.name}.control contains nan or inf")
        return u

    def tick(self) -> int:
        """Advance one control period; returns the new time. Raises ArgError (time and state unchanged)."""
        pool = self.pool
        old = pool.time
        t = old + 1
        pool.time = t
        try:
            self.before.run(t)
            u = self._read_control(t)
            self.advance(t, u)
        except (ArgError, ValueError, ArithmeticError, np.linalg.LinAlgError) as e:
            pool.time = old
            raise ArgError(f"{self.name}: tick {t}: {e}") from None
        except BaseException:
            pool.time = old
            raise
        self.ticks += 1
        try:
            self.after.run(t)
            for hook in pool.after_tick_hooks():
                hook(t)
        except (ArgError, ValueError, ArithmeticError, np.linalg.LinAlgError, OSError) as e:
            raise ArgError(f"{self.name}: tick {t} (after the state was updated): {e}") from None
        return t

    # -- commands ------------------------------------------------------------------------------------------
    def _not_running(self, what: str) -> None:
        if self._thread is not None and self._thread.is_alive():
            raise ArgError(f"{self.name}.{what}: the loop is running; {self.name}.stop first")

    @command("inc", help="One tick: time + 1, pull the control, integrate, publish the state.")
    def inc(self) -> None:
        self._not_running("inc")
        self.tick()

    @command("play", Arg("ticks", Int(0)), help="Run N ticks now (as fast as possible unless realtime).")
    def play(self, n: int) -> None:
        self._not_running("play")
        start = _time.perf_counter()
        time_limit = self.pool.settings.get("deadline")  # a sweep's time limit per run (perf_counter)
        for i in range(n):
            if time_limit is not None and i % 50 == 0 and _time.perf_counter() > time_limit:
                raise TimeLimit(f"{self.name}.play: the run's time limit passed after {i} of {n} ticks")
            try:
                self.tick()
            except ArgError as e:
                raise ArgError(f"{self.name}.play stopped after {i} of {n} ticks: {e}") from None
            if self.realtime:
                delay = start + (i + 1) * self.dt - _time.perf_counter()
                if delay > 0:
                    self._sleep_unlocked(delay)

    def _sleep_unlocked(self, seconds: float) -> None:
        self.pool.sleep_unlocked(seconds)

    @property
    def dt(self) -> float:
        return self._dt

    @dt.setter
    def dt(self, value: float) -> None:
        self._dt = value
        self.pool.settings["period"] = value  # see control_period()

    @command("timestep", Arg("dt", Double(), default=None),
             help="The control period in seconds (default 0.005); no argument: show it.")
    def timestep(self, dt: float | None = None) -> str | None:
        if dt is None:
            return f"{self.dt:g}"
        if not (dt > 0 and math.isfinite(dt)):
            raise ArgError(f"{self.name}.timestep: expected a positive period in seconds, got {dt}")
        self.dt = dt
        return None

    @command("realtime", Arg("on", Bool()), help="Pace `play` at one tick per period (start always is).")
    def set_realtime(self, on: bool) -> None:
        self.realtime = on

    @command("resize", Arg("n", Int(1)),
             help="The state size (the robot's nv: its reference posture; another size: zeros, plain Euler).")
    def resize(self, n: int) -> None:
        self._not_running("resize")
        cur = self.state.value
        if cur.shape[0] == n:
            return
        if self.robot is not None and n == self.robot.nv:
            v = self.initial_state()
        else:
            v = np.zeros(n)
            k = min(n, cur.shape[0])
            v[:k] = cur[:k]
        self.state.publish(v, self.pool.time)

    @command("set", Arg("state", Vector()), help="Set the state (size nv: xyz, roll-pitch-yaw, joints).")
    def set_state(self, v: np.ndarray) -> None:
        n = self.state.value.shape[0]
        if v.shape != (n,):
            raise ArgError(f"{self.name}.set: the state has size {n}, got a vector of size {v.size}")
        if not np.all(np.isfinite(v)):
            raise ArgError(f"{self.name}.set: the state contains nan or inf")
        self.state.publish(np.array(v, dtype=float), self.pool.time)

    @command("start", help="Tick in the background, one tick per period; the prompt stays usable.")
    def start(self) -> None:
        self._not_running("start")
        self._stop.clear()
        self.last_error = None
        self._thread = threading.Thread(target=self._loop, name=f"{self.name}-loop", daemon=True)
        self._thread.start()

    @command("stop", help="Stop the background loop.")
    def stop(self) -> None:
        th = self._thread
        if th is None:
            return
        self._stop.set()
        if th is not threading.current_thread():
            th.join(timeout=5.0)
        self._thread = None

    def finish(self) -> None:
        """The session ends: a background loop stops at its next tick."""
        if self.running:
            self.stop()

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def _loop(self) -> None:
        """The background loop of `start`: one tick per period, each under the pool lock, so that a command
        typed meanwhile runs between two ticks; an error stops the loop with a message."""
        lock = self.pool.lock
        period = self.dt
        nxt = _time.perf_counter()
        while not self._stop.is_set():
            nxt += period
            delay = nxt - _time.perf_counter()
            if delay > 0 and self._stop.wait(delay):
                break
            if not lock.acquire(timeout=0.05):
                continue
            try:
                if self._stop.is_set():
                    break
                t = self.tick()
                nxt = self._paced(t, nxt, period)
            except ArgError as e:
                self._loop_failed(str(e))
                break
            except Exception as e:  # noqa: BLE001 - a bug must not kill the thread silently
                self._loop_failed(f"internal error: {type(e).__name__}: {e}")
                break
            finally:
                lock.release()

    def _paced(self, t: int, deadline: float, period: float) -> float:
        """After tick t of the background loop, the next deadline: a loop far behind (a long command held the
        lock) goes on from now instead of catching up."""
        now = _time.perf_counter()
        return now - period if now - deadline > 10 * period else deadline

    def _loop_failed(self, message: str) -> None:
        self.last_error = message
        self._stop.set()
        try:
            self.pool.warn(f"{self.name} stopped: {message}")
        except Exception:  # noqa: BLE001 - the loop must end cleanly whatever the sink does
            pass

    @command("periodicCall", Arg("what", Choice(*_PERIODIC)), Arg("arg", Text(), rest=True, default=()),
             help="Each tick, after the state: addSignal SIG, addCmd \"line\", rmSignal, rmCmd, clear, print",
             aliases=("periodicCallAfter",))
    def periodic_call(self, what: str, args: list[str]) -> str | None:
        return self.after.command(self.pool, what, list(args))

    @command("periodicCallBefore", Arg("what", Choice(*_PERIODIC)), Arg("arg", Text(), rest=True, default=()),
             help="Each tick, before the control is pulled: the same sub-commands as periodicCall.")
    def periodic_call_before(self, what: str, args: list[str]) -> str | None:
        return self.before.command(self.pool, what, list(args))

    def on_destroy(self) -> None:
        self.stop()

    def display(self) -> str:
        state = "running" if self.running else "stopped"
        return super().display() + f"\n  dt = {self.dt:g} s, time = {self.pool.time}, loop {state}" + \
            (f"\n  last error: {self.last_error}" if self.last_error else "")


class RobotSimu(RobotBase):
    """The kinematic robot: state ← state ⊕ control·dt each tick (no physics)."""

    class_name = "RobotSimu"
    doc = "kinematic robot: integrates control (q̇) into state each tick; play, start/stop, periodicCall"
