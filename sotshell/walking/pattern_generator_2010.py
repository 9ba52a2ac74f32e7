"""What the 2010 `PatternGenerator` (sot-pattern-generator over jrl-walkgen) had beyond sotshell's walking core:
its further signals, its commands, its `parsecmd` options and jrl-walkgen's step stack.

Each 2010 option either does what it did or is accepted with a located note that says what sotshell does
instead (`OPTIONS_2010`, declared like commands with `@subcommand`: typed arguments, help; the
PatternGenerator's `parsecmd` sub-commands take them in, so help, completion and located errors come from
the declarations). The HRP-2 model files (`setVrml`, `setVrmlDir`, `setXmlSpec`, `setXmlRank`,
`setFiles`, `setParamPreview`) are recorded and noted: the model comes from the robot file, and
`buildModel` builds the pattern generator from there.

jrl-walkgen's step stack: `:supportfoot s` pushes the support triple, `:arc x y deg s` the steps of an arc
(StepStackHandler::CreateArcInStepStack, steps of at most 0.15 m, HRP-2's 0.19 m foot spacing replaced by the
robot's), `:pstepseq x y th ...` steps, `:lastsupport` the step that brings the feet side by side, `:finish`
walks the stack. On-line stepping: `:StartOnLineStepSequencing x y th ...` starts a walk on those steps,
`pg.addStep x y th` appends one after the last footstep while walking, `:StopOnLineStepSequencing` closes.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ..errors import ArgError, did_you_mean
from ..graph import Arg, Entity, command, types
from ..graph.commands import Choice, CommandSpec, Double, SubCommands, Text, Word, subcommand
from ..language import literals as lit

if TYPE_CHECKING:
    from .pattern_generator import PatternGenerator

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

FRAMES = ("World", "Egocentered", "LeftFootcentered", "Waistcentered")
ZMP_FRAMES = ("world", "local")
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

    def run(pg: PatternGenerator, *values: Any) -> None:
        pg.pool.session.note(f"{pg.name}.parsecmd :{name}: {text}")

    OPTIONS_2010.add(CommandSpec(":" + name, args, help, run))


@subcommand(OPTIONS_2010, ":SetAlgoForZmpTrajectory", Arg("name", Choice(*ALGORITHMS)),
            help="the ZMP trajectory algorithm (sotshell: Kajita's preview control; the others are accepted "
                 "with a note)")
def _algo(pg: PatternGenerator, name: str) -> None:
    pg.zmp_algorithm = name
    if name != "Kajita":
        pg.pool.session.note(f"{pg.name}.parsecmd :SetAlgoForZmpTrajectory: sotshell's pattern generator is "
                             f"Kajita's ZMP preview control (2003) whatever the algorithm; {name}'s trajectories "
                             f"are not generated")


@subcommand(OPTIONS_2010, ":previewcontroltime", Arg("seconds", Double()),
            help="the preview window of the preview control, s")
def _preview_time(pg: PatternGenerator, seconds: float) -> None:
    pg.engine.set_preview_time(seconds)


@subcommand(OPTIONS_2010, ":samplingperiod", Arg("seconds", Double()),
            help="the generator's period (sotshell: the robot's; another is noted)")
def _sampling(pg: PatternGenerator, dt: float) -> None:
    if not dt > 0:
        raise ArgError(f"expected a period > 0 s, got {dt:g}")
    pg._sync_period()
    if abs(dt - pg.engine.dt) > 1e-12:
        pg.pool.session.note(f"{pg.name}.parsecmd :samplingperiod: the pattern generator runs at the robot's "
                             f"period, {pg.engine.dt:g} s (the robot's timestep); {dt:g} s is not used")


@subcommand(OPTIONS_2010, ":SetZMPFrame", Arg("frame", Choice(*ZMP_FRAMES)),
            help="zmpref in the world (default) or in the waist frame (local)")
def _zmp_frame(pg: PatternGenerator, frame: str) -> None:
    pg.zmp_frame = frame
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
def _change_frame(pg: PatternGenerator, frame: str) -> None:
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
def _support_foot(pg: PatternGenerator, s: float) -> None:
    pg.step_stack.append((0.0, _side(s, "the support foot") * 0.5 * pg.engine_spacing(), 0.0))


@subcommand(OPTIONS_2010, ":arc", *_doubles("x", "y", "deg"), Arg("s", Double(), help="1 or -1"),
            help="step stack: the steps of an arc of radius |(x, y)|, deg degrees, first step's side s")
def _arc(pg: PatternGenerator, x: float, y: float, deg: float, s: float) -> None:
    steps, nxt = arc_triples(x, y, deg, int(_side(s, "SupportFoot")), pg.engine_spacing())
    pg.step_stack.extend(steps)
    pg.last_support = nxt


@subcommand(OPTIONS_2010, ":pstepseq", Arg("steps", Double(), rest=True, help="x y th ..."),
            help="step stack: these steps (relative, degrees)")
def _pstepseq(pg: PatternGenerator, values: list[float]) -> None:
    if len(values) % 3:
        raise ArgError(f"expected triples x y theta, got {len(values)} numbers")
    for k in range(0, len(values), 3):
        x, y, th = values[k:k + 3]
        pg.step_stack.append((x, y, th))
        pg.last_support = -1 if y > 0 else 1


@subcommand(OPTIONS_2010, ":lastsupport", help="step stack: the step that brings the feet side by side")
def _last_support(pg: PatternGenerator) -> None:
    pg.step_stack.append((0.0, pg.last_support * pg.engine_spacing(), 0.0))


@subcommand(OPTIONS_2010, ":finish", help="walk the step stack")
def _finish(pg: PatternGenerator) -> None:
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
def _start_online(pg: PatternGenerator, values: list[float]) -> None:
    values = list(values) or [v for tr in pg.step_stack for v in tr]  # none: the stack filled before
    if not values:
        raise ArgError("give the first steps x y th ... (the first names the support foot)")
    pg.start_online(values)


@subcommand(OPTIONS_2010, ":addstandardonlinestep", *_doubles("x", "y", "th"),
            help="append a step while walking on line (as pg.addStep)")
def _add_standard(pg: PatternGenerator, x: float, y: float, th: float) -> None:
    pg._advance(pg.pool.time)
    pg.engine.add_steps([x, y, th])


@subcommand(OPTIONS_2010, ":StopOnLineStepSequencing", help="finish the steps under way and close (on-line stepping)")
def _stop_online(pg: PatternGenerator) -> None:
    pg.stop_online()


@subcommand(OPTIONS_2010, ":HerdtOnlineStepPos", *_doubles("vx", "vy", "w"),
            help="walk at this velocity (as :HerdtOnline; noted)")
def _herdt_pos(pg: PatternGenerator, vx: float, vy: float, w: float) -> None:
    was = pg.engine.in_process
    pg.engine.set_velocity(vx, vy, w)
    if pg.engine.in_process and not was:
        pg.walk_started()
    pg.pool.session.note(f"{pg.name}.parsecmd :HerdtOnlineStepPos: walks at this velocity as :HerdtOnline; "
                         "sotshell places the steps itself (no step positions are optimised)")


def _homo_dot(pose: np.ndarray, vel: np.ndarray) -> np.ndarray:
    """The 2010 dot-foot matrix: [[ω× R, v], [0 0 0 1]] (world axes; the 1 is sot-pattern-generator's)."""
    out = np.eye(4)
    out[:3, :3] = pin.skew(vel[3:]) @ pose[:3, :3]
    out[:3, 3] = vel[:3]
    return out


class PatternGenerator2010(Entity):
    """The 2010 signals, commands and options of the PatternGenerator (a base of it)."""

    def init_2010(self: PatternGenerator) -> None:
        """Declare the 2010 inputs and outputs (after the entity's own)."""
        e = self.engine
        self.files: dict[str, str] = {}
        self.model_built = False
        self.frame_reference = "World"
        self.zmp_frame = "world"
        self.zmp_algorithm = "Kajita"
        self.step_stack: list[tuple[float, float, float]] = []
        self.last_support = 1
        self.online = False
        self.init_by_real_state = True
        self._support = 1
        nv = self.robot.nv
        self.position = self.add_input("position", types.VECTOR, default=np.zeros(0),
                                       doc="the robot's state (OpenHRP.state): initState starts from it")
        self.motorcontrol = self.add_input("motorcontrol", types.VECTOR, default=np.zeros(0),
                                           doc="the joints commanded now (OpenHRP.previousState or a joint "
                                               "vector): walkingerrorposition is measured from them")
        self.zmppreviouscontroller = self.add_input(
            "zmppreviouscontroller", types.VECTOR, default=np.zeros(3),
            doc="2010: the ZMP of the previous controller; the ZMP reference starts at the CoM as in 2010")

        def out(name: str, stype: types.SignalType, fn: Any, doc: str) -> None:
            self.add_output(name, stype, fn, always=True, doc=doc)

        out("SupportFoot", types.INT, self._support_foot,
            "1 the left foot supports (or will: the ZMP moves onto it), 0 the right one (kept in double support)")
        out("dotleftfootref", types.HOMO, lambda t: self._dot(t, e.left_foot, e.left_foot_vel),
            "d/dt of leftfootref: [[w x R, v], [0 0 0 1]] (world axes)")
        out("dotrightfootref", types.HOMO, lambda t: self._dot(t, e.right_foot, e.right_foot_vel),
            "d/dt of rightfootref: [[w x R, v], [0 0 0 1]] (world axes)")
        self._init_feet = [np.array(e.left_foot), np.array(e.right_foot)]
        self._init_com = np.array(e.com)
        self._init_waist = np.eye(4)
        self.add_output("initleftfootref", types.HOMO, lambda t: self._framed_pose(t, self._init_feet[0]),
                        doc="the left sole at initState")
        self.add_output("initrightfootref", types.HOMO, lambda t: self._framed_pose(t, self._init_feet[1]),
                        doc="the right sole at initState")
        self.add_output("initcomref", types.VECTOR, lambda t: self._init_com.copy(), doc="the CoM at initState")
        self.add_output("initzmpref", types.VECTOR, lambda t: np.array([*self._init_com[:2], 0.0]),
                        doc="the ZMP at initState (the CoM's projection)")
        self.add_output("walkingerrorposition", types.VECTOR, self._walking_error,
                        (self.motorcontrol, self.position), always=True,
                        doc=f"(legsref joints - motorcontrol) / dt: the joint velocity to the walking posture "
                            f"({nv - 6})")
        out("flyingfootref", types.HOMO, self._flying_foot,
            "the foot in the air (in double support: the one that moves next), as leftfootref")
        out("waistposition", types.VECTOR, lambda t: self._framed_pose(t, self._waist(t))[:3, 3].copy(),
            "the waist position in the FrameReference frame")
        self.add_output("initwaistposref", types.VECTOR, lambda t: self._init_waist[:3, 3].copy(),
                        doc="the waist position at initState")
        self.add_output("initwaistattref", types.VECTOR,
                        lambda t: np.asarray(pin.rpy.matrixToRpy(self._init_waist[:3, :3]), dtype=float),
                        doc="the waist attitude at initState (roll, pitch, yaw)")
        out("waistattitudeabsolute", types.VECTOR, self._waist_rpy,
            "the waist orientation in the world, roll pitch yaw (as waistattitude)")
        out("waistpositionabsolute", types.VECTOR, lambda t: self._waist(t)[:3, 3].copy(),
            "the waist position in the world (the legsref free-flyer)")

    # -- signals -------------------------------------------------------------------------------------------
    def signal(self, name: str) -> Any:
        return super().signal(SIGNAL_ALIASES.get(name, name))

    def engine_spacing(self: PatternGenerator) -> float:
        lp, rp = self.engine.left_foot[:3, 3], self.engine.right_foot[:3, 3]
        return float(np.hypot(*(lp - rp)[:2]))

    def _support_foot(self: PatternGenerator, t: int) -> int:
        self._advance(t)
        s = self.engine.support_foot
        if s == "left":
            self._support = 1
        elif s == "right":
            self._support = 0
        return self._support

    def _dot(self: PatternGenerator, t: int, pose: np.ndarray, vel: np.ndarray) -> np.ndarray:
        self._advance(t)
        return _homo_dot(pose, vel)

    def _waist(self: PatternGenerator, t: int) -> np.ndarray:
        state = self.signals["legsref"](t)
        m = np.eye(4)
        m[:3, :3] = pin.rpy.rpyToMatrix(float(state[3]), float(state[4]), float(state[5]))
        m[:3, 3] = state[:3]
        return m

    def _origin_inverse(self: PatternGenerator, t: int) -> np.ndarray | None:
        """The inverse of FrameReference's origin (None in the world frame)."""
        f = self.frame_reference
        if f == "World":
            return None
        e = self.engine
        if f == "Waistcentered":
            o = self._waist(t)
        elif f == "LeftFootcentered" or self._support_foot(t) == 1:
            o = e.left_foot
        else:
            o = e.right_foot
        inv = np.eye(4)
        inv[:3, :3] = o[:3, :3].T
        inv[:3, 3] = -o[:3, :3].T @ o[:3, 3]
        return inv

    def _framed_pose(self: PatternGenerator, t: int, pose: np.ndarray) -> np.ndarray:
        self._advance(t)
        inv = self._origin_inverse(t)
        return pose.copy() if inv is None else inv @ pose

    def _framed_point(self: PatternGenerator, t: int, p: np.ndarray) -> np.ndarray:
        self._advance(t)
        inv = self._origin_inverse(t)
        return p.copy() if inv is None else inv[:3, :3] @ p + inv[:3, 3]

    def _zmp_out(self: PatternGenerator, t: int) -> np.ndarray:
        if self.zmp_frame == "local":
            self._advance(t)
            w = self._waist(t)
            return w[:3, :3].T @ (self.engine.zmp - w[:3, 3])
        return self._framed_point(t, self.engine.zmp)

    def _walking_error(self: PatternGenerator, t: int) -> np.ndarray:
        q = self.signals["legsref"](t)[6:]
        m = self.motorcontrol(t)
        n = q.size
        if m.size == 0:
            pos = self.position(t)
            if pos.size == 0:
                raise ArgError(f"{self.name}.walkingerrorposition: plug {self.name}.motorcontrol (e.g. "
                               f"OpenHRP.previousState) or {self.name}.position")
            m = pos
        if m.size == n + 6:
            m = m[6:]
        if m.size != n:
            raise ArgError(f"{self.name}.motorcontrol must have the {n} joints (or the state of size {n + 6}), "
                           f"got a vector of size {m.size}")
        return (q - m) / self.engine.dt

    def walk_started(self: PatternGenerator) -> None:
        self._walk_started()

    def start_online(self: PatternGenerator, values: list[float]) -> None:
        """:StartOnLineStepSequencing: walk these steps (`:stepseq` triples); addStep appends more."""
        self._advance(self.pool.time)
        self.engine.walk_stepseq(values)
        self.online = True
        self.step_stack.clear()
        self.walk_started()

    def stop_online(self: PatternGenerator) -> None:
        """:StopOnLineStepSequencing: finish the steps committed, close, stand."""
        self._advance(self.pool.time)
        self.online = False
        self.engine.stop()

    def set_init_refs(self: PatternGenerator) -> None:
        e = self.engine
        self._init_feet = [np.array(e.left_foot), np.array(e.right_foot)]
        self._init_com = np.array(e.com)
        # the waist of the legs' IK on the CoM reference (not legscom: nothing else is pulled at initState)
        state = self._legs.solve(e.left_foot, e.right_foot, e.com, e.waist_attitude)
        self._init_waist = np.eye(4)
        self._init_waist[:3, :3] = pin.rpy.rpyToMatrix(float(state[3]), float(state[4]), float(state[5]))
        self._init_waist[:3, 3] = state[:3]

    def _flying_foot(self: PatternGenerator, t: int) -> np.ndarray:
        self._advance(t)
        e = self.engine
        phase = e.contact_phase
        if phase == 0:  # the foot that moves next: the other than the support foot named
            phase = 1 if self._support_foot(t) == 1 else -1
        return self._framed_pose(t, e.right_foot if phase == 1 else e.left_foot)

    # -- the HRP-2 model files ------------------------------------------------------------------------------
    def _file(self, what: str, path: str) -> None:
        self.files[what] = path
        robot = self.robot  # type: ignore[attr-defined]
        self.pool.session.note(f"{self.name}: the model comes from the robot file ({robot.description.source.name}); "
                               f"the {what} '{path}' is not read")

    @command("setVrmlDir", Arg("dir", Text()), help="HRP-2's VRML directory: recorded, noted (the model is the "
             "robot file's).")
    def set_vrml_dir(self, path: str) -> None:
        self._file("VRML directory", path)

    @command("setVrml", Arg("file", Text()), help="HRP-2's VRML main file: recorded, noted.")
    def set_vrml(self, path: str) -> None:
        self._file("VRML main file", path)

    @command("setXmlSpec", Arg("file", Text()), help="HRP-2's specificities file: recorded, noted.")
    def set_xml_spec(self, path: str) -> None:
        self._file("XML specificities file", path)

    @command("setXmlRank", Arg("file", Text()), help="HRP-2's joint rank file: recorded, noted.")
    def set_xml_rank(self, path: str) -> None:
        self._file("XML rank file", path)

    @command("setParamPreview", Arg("file", Text()),
             help="The preview control's parameter file: recorded, noted (the gains are computed).")
    def set_param_preview(self, path: str) -> None:
        self.files["preview control parameters"] = path
        self.pool.session.note(f"{self.name}: the preview gains are computed from the CoM height (Kajita 2003), with "
                               f"a {self.engine.preview_time:g} s window (:previewcontroltime); '{path}' is not read")

    @command("setFiles", Arg("files", Text(), rest=True),
             help="The five files (preview parameters, VRML dir, VRML file, specificities, rank): noted.")
    def set_files(self, paths: list[str]) -> None:
        if len(paths) != 5:
            raise ArgError(f"{self.name}.setFiles takes 5 files (preview parameters, VRML directory, VRML file, "
                           f"specificities, rank), got {len(paths)}")
        for what, p in zip(("preview control parameters", "VRML directory", "VRML main file",
                            "XML specificities file", "XML rank file"), paths, strict=True):
            self.files[what] = p
        self.pool.session.note(f"{self.name}: the model comes from the robot file and the preview gains are computed; "
                               "the files are not read")

    @command("displayFiles", Arg("which", Word(), default=None), help="The files given (recorded only).")
    def display_files(self, which: str | None = None) -> str:
        keys = {"vrmldir": "VRML directory", "xmlspecificity": "XML specificities file",
                "xmlrank": "XML rank file", "vrmlmain": "VRML main file"}
        if which in keys:
            return self.files.get(keys[which], "")
        return "\n".join(f"  - {k}: {v}" for k, v in self.files.items()) or "no file given"

    @command("buildModel", help="Build the pattern generator on the robot file's model (the 2010 VRML files "
             "are not needed).")
    def build_model(self) -> str | None:
        if self.model_built:
            return "  !! Already parsed."
        self.model_built = True
        robot = self.robot  # type: ignore[attr-defined]
        self.pool.session.note(f"{self.name}.buildModel: built on the model of the robot file "
                               f"({robot.description.source.name}, {robot.nv - 6} joints); the VRML/XML files are "
                               "not read")
        return None

    # -- frames and options ---------------------------------------------------------------------------------
    @command("FrameReference", Arg("frame", Word(), default=None),
             help="The frame of comref, zmpref, the feet references: World, Egocentered (the support foot), "
                  "LeftFootcentered, Waistcentered. No argument: show it.")
    def frame_reference_cmd(self, frame: str | None = None) -> str | None:
        if frame is None:
            return self.frame_reference
        if frame not in FRAMES:
            raise ArgError(f"{self.name}.FrameReference: unknown frame '{frame}'{did_you_mean(frame, FRAMES)}; "
                           f"expected one of {', '.join(FRAMES)}")
        self.frame_reference = frame
        self.invalidate()
        return None

    @command("timestep", Arg("dt", Double(), default=None),
             help="The generator's period (the robot's). No argument: show it.")
    def timestep(self, dt: float | None = None) -> str | None:
        self._sync_period()  # type: ignore[attr-defined]
        e = self.engine  # type: ignore[attr-defined]
        if dt is None:
            return f"Timestep: {e.dt:g}"
        if not dt > 0:
            raise ArgError(f"{self.name}.timestep: expected a period > 0 s, got {dt:g}")
        if abs(dt - e.dt) > 1e-12:
            self.pool.session.note(f"{self.name}.timestep: the pattern generator runs at the robot's period, "
                                   f"{e.dt:g} s; {dt:g} s is not used")
        return None

    @command("InitPositionByRealState", Arg("on", Word(), default=None),
             help="initState from the real state (position, the default) or the reference posture.")
    def init_position_by_real_state(self, on: str | None = None) -> str | None:
        if on is None:
            return f"InitPositionByRealState:{int(self.init_by_real_state)}"
        try:
            self.init_by_real_state = lit.parse_bool(on)
        except (ArgError, ValueError):
            raise ArgError(f"{self.name}.InitPositionByRealState: expected 1/0 or true/false, got '{on}'") from None
        return None

    @command("addStep", Arg("x", Double()), Arg("y", Double()), Arg("theta", Double(), default=0.0),
             help="Append a step after the last footstep (relative, degrees), while walking or to start.")
    def add_step(self, x: float, y: float, theta: float = 0.0) -> None:
        pg: PatternGenerator = self  # type: ignore[assignment]
        pg._advance(pg.pool.time)
        was = pg.engine.in_process
        try:
            pg.engine.add_steps([x, y, theta])
        except ValueError as exc:
            raise ArgError(f"{pg.name}.addStep: {exc}") from None
        if not was:
            pg.walk_started()

    @command("addOnLineStep", Arg("x", Double()), Arg("y", Double()), Arg("theta", Double(), default=0.0),
             help="The same as addStep (2010: jrl-walkgen's AddOnLineStep).")
    def add_online_step(self, x: float, y: float, theta: float = 0.0) -> None:
        self.add_step(x, y, theta)

    @command("ChangeNextStep", Arg("time", Double()), Arg("x", Double()), Arg("y", Double()),
             Arg("theta", Double(), default=0.0),
             help="2010: change the next step (ChangeOnLineStep); noted: a planned step is not changed.")
    def change_next_step(self, time: float, x: float, y: float, theta: float = 0.0) -> str:
        self.pool.session.note(f"{self.name}.ChangeNextStep: sotshell does not change a step already planned (the "
                               "preview window would change under way); addStep adds a step after the last one")
        return "-1"

