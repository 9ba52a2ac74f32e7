"""`pg.parsecmd`'s sub-commands: the walking commands, the parameters (from the engine's table) and the 2010
options (sot-pattern-generator over jrl-walkgen), declared like commands: help, completion and located errors
come from the declarations.

Each 2010 option either does what it did or is accepted with a located note that says what sotshell does
instead. jrl-walkgen's step stack: `:supportfoot s` pushes the support triple, `:arc x y deg s` the steps of an
arc (StepStackHandler::CreateArcInStepStack, steps of at most 0.15 m, HRP-2's 0.19 m foot spacing replaced by
the robot's), `:pstepseq x y th ...` steps, `:lastsupport` the step that brings the feet side by side,
`:finish` walks the stack. On-line stepping: `:StartOnLineStepSequencing x y th ...` starts a walk on those
steps, `pg.addStep x y th` appends one after the last footstep while walking, `:StopOnLineStepSequencing`
closes.

The functions get the PatternGenerator entity (`Walker`: what they use of it, so that this module sits below
the entity and imports nothing of it) and the values; what they refuse (ArgError, ValueError) is said as
`pg.parsecmd :command: ...` at the command's word.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

from ...errors import ArgError
from ...graph import Arg
from ...graph.commands import Choice, CommandSpec, Double, SubCommands, Word, subcommand
from ..generator import WalkingPatternGenerator
from ..parameters import PARAMETERS, Parameter
from .frames import ZMP_FRAMES

__all__ = ["PARSECMD", "OPTIONS_2010", "STEPSEQ_HELP", "SIGNAL_ALIASES", "ALGORITHMS", "arc_triples", "Walker"]


class Walker(Protocol):
    """What the sub-commands use of the PatternGenerator entity."""

    name: str
    pool: Any
    engine: WalkingPatternGenerator
    zmp_algorithm: str
    step_stack: list[tuple[float, float, float]]
    last_support: int
    frames: Any

    def engine_spacing(self) -> float: ...
    def walk_started(self) -> None: ...
    def start_online(self, values: list[float]) -> None: ...
    def stop_online(self) -> None: ...
    def invalidate(self) -> None: ...
    def advance(self, t: int) -> None: ...
    def sync_period(self) -> None: ...


STEPSEQ_HELP = """\
:stepseq x0 y0 th0  x1 y1 th1 ...   (metres, metres, degrees; the jrl-walkgen convention)
  * the first triple only names the initial support foot: x0 = 0, th0 = 0, and the sign of y0:
    y0 < 0 the right foot supports first (the left foot makes the first step), y0 > 0 the left one;
  * every later triple places the OTHER foot relative to the current support foot, in the new foot's
    heading:  yaw_new = yaw_support + th,  p_new = p_support + Rz(yaw_support + th) (x, y);
    x forward, y to the left: y > 0 moves the left foot, y < 0 the right one (signs alternate);
  * write the closing step yourself (0 +-spacing 0) to end with the feet side by side.
  Talos (feet 0.17 m apart), 3 steps of 0.2 m then the closing step:
    pg.parsecmd :stepseq 0.0 -0.085 0.0  0.2 0.17 0.0  0.2 -0.17 0.0  0.2 0.17 0.0  0.0 -0.17 0.0"""


#: `pg.parsecmd :command args...`: the walking commands, declared like commands (help, completion and
#: located errors come from here); the parameters from the engine's table (`walking.PARAMETERS`: each
#: spelling written once), then the 2010 options (`OPTIONS_2010`). Each function gets the generator and the
#: values; what it refuses (ArgError, ValueError) is said as `pg.parsecmd :command: ...` at the command's word.
PARSECMD = SubCommands(sigil=":", ignore_case=True, optional=True, label="command", epilog=STEPSEQ_HELP)
_UNIT_ARG = {"s": "seconds", "m": "metres", "deg": "degrees"}


def _parameter(name: str, param: Parameter) -> None:
    def run(pg: Walker, value: Any) -> None:
        pg.engine.set_parameter(name, value)

    arg = Arg(_UNIT_ARG[param.unit], Double()) if param.unit else Arg("mode", Word())  # (walkmode: the engine reads it)
    PARSECMD.add(CommandSpec(":" + param.spelling, (arg,), param.help, run))


for _name, _param in PARAMETERS.items():
    _parameter(_name, _param)


@subcommand(PARSECMD, ":stepseq", Arg("steps", Double(), rest=True, default=(), help="x y th ..."),
            help="walk these relative footsteps (see below)")
def _stepseq(pg: Walker, values: list[float]) -> None:
    values = list(values)
    if not values:
        raise ArgError(f"give the footsteps x y th ...\n{STEPSEQ_HELP}")
    if len(values) >= 6 and values[:3] == [0.0, 0.0, 0.0]:
        # 2010 scripts wrote 0 0 0 first: the support is the foot the next step does not move
        values[1] = -math.copysign(0.5 * pg.engine_spacing(), values[4])
    pg.engine.walk_stepseq(values)
    pg.walk_started()


def _walk_at(pg: Walker, vx: float, vy: float, w: float) -> None:
    was = pg.engine.in_process
    pg.engine.set_velocity(vx, vy, w)
    if pg.engine.in_process and not was:
        pg.walk_started()


_VELOCITY = (Arg("vx", Double(), help="m/s"), Arg("vy", Double(), help="m/s"), Arg("w", Double(), help="rad/s"))
PARSECMD.add(CommandSpec(":setVelReference", _VELOCITY, "walk at vx, vy (m/s, robot frame) turning at w (rad/s), "
                         "steps planned on line; 0 0 0 stops", _walk_at))
PARSECMD.add(CommandSpec(":HerdtOnline", _VELOCITY, "the same as :setVelReference (jrl-walkgen's on-line mode)",
                         _walk_at))


@subcommand(PARSECMD, ":stop", help="finish the current step, close, stand (as pg.stop)")
def _stop(pg: Walker) -> None:
    pg.engine.stop()




#: 2010 spellings of the PatternGenerator's signals -> sotshell's
SIGNAL_ALIASES = {
    "leftfootcurrentpos": "leftfootcurrent",
    "rightfootcurrentpos": "rightfootcurrent",
    "com": "comcurrent",
    "dcomref": "comrefvel",
    "LeftFootRef": "leftfootref",
    "RightFootRef": "rightfootref",
    "ZMPRef": "zmpref",
}

ALGORITHMS = ("Kajita", "PBW", "Morisawa", "Herdt", "HerdtOnline", "HerdtStepPos", "Naveau", "Dimitrov",
              "Wieber")
_ARC_STEP = 0.15  # jrl-walkgen's longest step along an arc (m)


def arc_triples(x: float, y: float, arc_deg: float, support_foot: int, spacing: float,
                step_max: float = _ARC_STEP) -> tuple[list[tuple[float, float, float]], int]:
    """The relative steps (degrees) of jrl-walkgen's `:arc x y arc_deg SupportFoot`, and the sign of the next
    foot to move afterwards. The radius is |(x, y)|, the centre to the left when y > 0 (x < 0: backwards);
    `support_foot` (+1 / -1) is the sign of the first step's y (the foot that moves first)."""
    r = math.hypot(x, y)
    if r < 1e-9:
        raise ValueError("the radius |(x, y)| must be > 0")
    total = math.radians(arc_deg)
    n = int(math.floor(total * r / step_max))
    last = total * r - n * step_max
    omega = step_max / r
    last_omega = total - omega * n
    direction = -1.0
    if x < 0:
        last, direction = -last, 1.0
    if y < 0:
        omega, last_omega = -omega, -last_omega
    half = 0.5 * spacing
    out: list[tuple[float, float, float]] = []
    ok = 0.0
    s = float(support_foot)
    for w in [omega] * n + ([last_omega] if last != 0.0 else []):
        okp, ok = ok, ok + w
        c, sn, cp, sp = math.cos(ok), math.sin(ok), math.cos(okp), math.sin(okp)
        lx = (r + direction * s * half) * sn - (r - direction * s * half) * sp
        ly = -((r + direction * s * half) * c - (r - direction * s * half) * cp)
        out.append((c * lx + sn * ly, -sn * lx + c * ly, math.degrees(w)))
        s = -s
    return out, int(s)


#: The 2010 `parsecmd` options, declared like commands (the PatternGenerator's `parsecmd` table takes them
#: in after its own): their arguments typed, so that counts, numbers and choices are checked, located, by
#: the declaration; each function gets the generator and the values, and raises ArgError / ValueError for
#: what it refuses (the message is prefixed with `pg.parsecmd :option` and located at the option's word).
OPTIONS_2010 = SubCommands(sigil=":", ignore_case=True, label="command")
_NUMBERS = {1: ("value",), 3: ("a", "b", "c"), 4: ("a", "b", "c", "d")}


def _doubles(*names: str) -> tuple[Arg, ...]:
    return tuple(Arg(n, Double()) for n in names)


def _noted(name: str, n: int, help: str, text: str, numeric: bool = True) -> None:
    """An option accepted with a note (its n arguments numbers, unless `numeric` is False)."""
    args = _doubles(*_NUMBERS[n]) if numeric else (Arg("value", Word()),)

    def run(pg: Walker, *values: Any) -> None:
        pg.pool.session.note(f"{pg.name}.parsecmd :{name}: {text}")

    OPTIONS_2010.add(CommandSpec(":" + name, args, help, run))


@subcommand(OPTIONS_2010, ":SetAlgoForZmpTrajectory", Arg("name", Choice(*ALGORITHMS)),
            help="the ZMP trajectory algorithm (sotshell: Kajita's preview control; the others are accepted "
                 "with a note)")
def _algo(pg: Walker, name: str) -> None:
    pg.zmp_algorithm = name
    if name != "Kajita":
        pg.pool.session.note(f"{pg.name}.parsecmd :SetAlgoForZmpTrajectory: sotshell's pattern generator is "
                             f"Kajita's ZMP preview control (2003) whatever the algorithm; {name}'s trajectories "
                             f"are not generated")


@subcommand(OPTIONS_2010, ":previewcontroltime", Arg("seconds", Double()),
            help="the preview window of the preview control, s")
def _preview_time(pg: Walker, seconds: float) -> None:
    pg.engine.set_preview_time(seconds)


@subcommand(OPTIONS_2010, ":samplingperiod", Arg("seconds", Double()),
            help="the generator's period (sotshell: the robot's; another is noted)")
def _sampling(pg: Walker, dt: float) -> None:
    if not dt > 0:
        raise ArgError(f"expected a period > 0 s, got {dt:g}")
    pg.sync_period()
    if abs(dt - pg.engine.dt) > 1e-12:
        pg.pool.session.note(f"{pg.name}.parsecmd :samplingperiod: the pattern generator runs at the robot's "
                             f"period, {pg.engine.dt:g} s (the robot's timestep); {dt:g} s is not used")


@subcommand(OPTIONS_2010, ":SetZMPFrame", Arg("frame", Choice(*ZMP_FRAMES)),
            help="zmpref in the world (default) or in the waist frame (local)")
def _zmp_frame(pg: Walker, frame: str) -> None:
    pg.frames.zmp = frame
    pg.invalidate()


_STEP_OVER = "the step-over mode (walk mode 2) does not exist in sotshell: ignored"
_noted("numberstepsbeforestop", 1, "steps in place before an on-line walk stops (jrl-walkgen): noted",
       "sotshell's on-line walk stops after the steps under way (:StopOnLineStepSequencing); the count is not used")
_noted("LimitsFeasibility", 1, "step-over feasibility limit (walk mode 2): noted, ignored", _STEP_OVER)
_noted("ZMPShiftParameters", 4, "ZMP shifts within the sole during a step: noted, ignored",
       "sotshell keeps the ZMP reference on the sole centre during single support (no shift)")
_noted("TimeDistributeParameters", 4, "step-over timing (walk mode 2): noted, ignored", _STEP_OVER)
_noted("TimeDistributionParameters", 4, "the same (jrl-walkgen's other spelling)", _STEP_OVER)
_noted("UpperBodyMotionParameters", 3, "step-over upper-body motion: noted, ignored",
       "no upper-body motion is generated: the upper body follows the script's own tasks")
_noted("armparameters", 1, "arm swing gain: noted, ignored",
       "no arm swing is generated: the arms follow the script's own tasks")


@subcommand(OPTIONS_2010, ":onlinechangestepframe", Arg("frame", Choice("relative", "absolute")),
            help="frame of steps changed on line (relative)")
def _change_frame(pg: Walker, frame: str) -> None:
    if frame == "absolute":
        pg.pool.session.note(f"{pg.name}.parsecmd :onlinechangestepframe: steps added on line (addStep) are "
                             "relative to the previous footstep in sotshell, as with 'relative'")


_noted("SetAutoFirstStep", 1, "automatic first step: noted",
       "the first step is the one the script gives (no automatic first step)", numeric=False)


def _side(s: float, what: str) -> float:
    if s not in (1.0, -1.0):
        raise ArgError(f"{what} must be 1 (the left foot supports first) or -1 (the right one), got {s:g}")
    return s


@subcommand(OPTIONS_2010, ":supportfoot", Arg("side", Double(), help="1 left, -1 right"),
            help="step stack: the initial support foot (1 left, -1 right)")
def _support_foot(pg: Walker, s: float) -> None:
    pg.step_stack.append((0.0, _side(s, "the support foot") * 0.5 * pg.engine_spacing(), 0.0))


@subcommand(OPTIONS_2010, ":arc", *_doubles("x", "y", "deg"), Arg("s", Double(), help="1 or -1"),
            help="step stack: the steps of an arc of radius |(x, y)|, deg degrees, first step's side s")
def _arc(pg: Walker, x: float, y: float, deg: float, s: float) -> None:
    steps, nxt = arc_triples(x, y, deg, int(_side(s, "SupportFoot")), pg.engine_spacing())
    pg.step_stack.extend(steps)
    pg.last_support = nxt


@subcommand(OPTIONS_2010, ":pstepseq", Arg("steps", Double(), rest=True, help="x y th ..."),
            help="step stack: these steps (relative, degrees)")
def _pstepseq(pg: Walker, values: list[float]) -> None:
    if len(values) % 3:
        raise ArgError(f"expected triples x y theta, got {len(values)} numbers")
    for k in range(0, len(values), 3):
        x, y, th = values[k:k + 3]
        pg.step_stack.append((x, y, th))
        pg.last_support = -1 if y > 0 else 1


@subcommand(OPTIONS_2010, ":lastsupport", help="step stack: the step that brings the feet side by side")
def _last_support(pg: Walker) -> None:
    pg.step_stack.append((0.0, pg.last_support * pg.engine_spacing(), 0.0))


@subcommand(OPTIONS_2010, ":finish", help="walk the step stack")
def _finish(pg: Walker) -> None:
    stack = list(pg.step_stack)
    if not stack:
        raise ArgError("the step stack is empty (:supportfoot, :arc, :pstepseq, :lastsupport fill it)")
    x0, y0, th0 = stack[0]
    if not (x0 == 0.0 and th0 == 0.0 and abs(abs(y0) - 0.5 * pg.engine_spacing()) < 1e-9):
        # no :supportfoot: the first step's side names the foot that moves
        stack.insert(0, (0.0, -math.copysign(0.5 * pg.engine_spacing(), y0), 0.0))
    pg.engine.walk_stepseq([v for tr in stack for v in tr])
    pg.step_stack.clear()
    pg.walk_started()


@subcommand(OPTIONS_2010, ":StartOnLineStepSequencing", Arg("steps", Double(), rest=True, default=(),
                                                             help="x y th ..."),
            help="walk these steps; pg.addStep appends more while walking")
def _start_online(pg: Walker, values: list[float]) -> None:
    values = list(values) or [v for tr in pg.step_stack for v in tr]  # none: the stack filled before
    if not values:
        raise ArgError("give the first steps x y th ... (the first names the support foot)")
    pg.start_online(values)


@subcommand(OPTIONS_2010, ":addstandardonlinestep", *_doubles("x", "y", "th"),
            help="append a step while walking on line (as pg.addStep)")
def _add_standard(pg: Walker, x: float, y: float, th: float) -> None:
    pg.advance(pg.pool.time)
    pg.engine.add_steps([x, y, th])


@subcommand(OPTIONS_2010, ":StopOnLineStepSequencing", help="finish the steps under way and close (on-line stepping)")
def _stop_online(pg: Walker) -> None:
    pg.stop_online()


@subcommand(OPTIONS_2010, ":HerdtOnlineStepPos", *_doubles("vx", "vy", "w"),
            help="walk at this velocity (as :HerdtOnline; noted)")
def _herdt_pos(pg: Walker, vx: float, vy: float, w: float) -> None:
    was = pg.engine.in_process
    pg.engine.set_velocity(vx, vy, w)
    if pg.engine.in_process and not was:
        pg.walk_started()
    pg.pool.session.note(f"{pg.name}.parsecmd :HerdtOnlineStepPos: walks at this velocity as :HerdtOnline; "
                         "sotshell places the steps itself (no step positions are optimised)")


@subcommand(OPTIONS_2010, ":setfeetconstraint", Arg("axes", Choice("XY", "xy")), *_doubles("x", "y"),
            help="Herdt's MPC: the security margins of the ZMP inside the soles, m (noted)")
def _feet_constraint(pg: Walker, axes: str, x: float, y: float) -> None:
    if x < 0 or y < 0:
        raise ArgError(f"the margins must be >= 0 m, got {x:g} and {y:g}")
    pg.pool.session.note(f"{pg.name}.parsecmd :setfeetconstraint: margins of Herdt's MPC (jrl-walkgen); sotshell's "
                         f"preview control keeps the ZMP reference on the sole centres, and the step adjustment "
                         f"its own limits (robots/*.toml [step_adjustment]): {x:g} x {y:g} m is not used")


@subcommand(OPTIONS_2010, ":setstepspositions", Arg("steps", Double(), rest=True, help="x y th ..."),
            help="Herdt's StepPos: the step positions to follow on line (noted)")
def _steps_positions(pg: Walker, values: list[float]) -> None:
    if not values or len(values) % 3:
        raise ArgError(f"expected triples x y theta, got {len(values)} numbers")
    pg.pool.session.note(f"{pg.name}.parsecmd :setstepspositions: the {len(values) // 3} positions of Herdt's "
                         f"StepPos are not used: the velocity mode (:HerdtOnline, :HerdtOnlineStepPos) places the "
                         f"steps itself; pg.addStep or :StartOnLineStepSequencing walks given steps")


PARSECMD.extend(OPTIONS_2010)
