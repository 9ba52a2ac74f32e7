"""`Entity`: dynamic-graph-python's entity object, on a sotshell entity of the session's pool.

    feature = FeaturePoint6d('featureRh')       # `new FeaturePoint6d featureRh`
    feature.frame('desired')                    # `featureRh.frame desired`: the declared command
    feature.selec.value = '000111'              # `set featureRh.selec 000111`: a signal as an attribute
    task.add(feature.name)                      # the originals' convention: entities by name

Each entity class is a Python class made once from a sotshell class (`entity_class`): its declared
commands are its methods (the Python arguments are bound as the tokens a script would give, so the help,
the checks and the errors are the command's own), its signals are attributes (`SignalBase`). A few methods
of the originals that sotshell spells otherwise are written here, on top of the declared commands
(`setReference`, `keep`, `setByPoint`, `setSize`, `getDimension`, `increment`, `setTransformation`, ...).
"""

from __future__ import annotations

import enum
import math
from typing import Any, ClassVar

import numpy as np

from ..errors import SotError
from ..graph.entity import Entity as SotEntity
from ..graph.signal import Input
from . import _runtime as R
from .layout import adopt_model, on_the_floor, to_session_state
from .signal_base import CommandSignal, SignalBase


class VerbosityLevel(enum.Enum):
    """dynamic-graph's logger levels (accepted; sotshell's notes and errors are always shown)."""

    VERBOSITY_ALL = 8
    VERBOSITY_INFO_WARNING_ERROR = 4
    VERBOSITY_WARNING_ERROR = 2
    VERBOSITY_ERROR = 1
    VERBOSITY_NONE = 0


class Entity:
    """An entity of the session's graph. `Entity(name)` on a subclass creates one (or wraps the one of
    that name and class that exists: a script run twice in one session)."""

    #: The sotshell class this Python class creates (a factory name).
    sot_class: ClassVar[str] = ""
    #: The originals' command names that sotshell spells otherwise (original -> sotshell).
    command_aliases: ClassVar[dict[str, str]] = {}

    def __init__(self, name: str, *args: Any) -> None:
        if args:  # dynamic_graph.Entity(className, name): the original base's own signature
            cls_name, name = name, args[0]
        else:
            cls_name = self.resolved_class()
        if not cls_name:
            raise R.located(ValueError("Entity(class_name, name): give the class of the entity to create"))
        object.__setattr__(self, "_sot", _create(cls_name, str(name)))
        object.__setattr__(self, "_py", {})

    @classmethod
    def resolved_class(cls) -> str:
        return cls.sot_class

    @classmethod
    def _wrap(cls, sot: SotEntity) -> Entity:
        obj = cls.__new__(cls)
        object.__setattr__(obj, "_sot", sot)
        object.__setattr__(obj, "_py", {})
        return obj

    # -- identity --------------------------------------------------------------------------------------
    @property
    def sot(self) -> SotEntity:
        """The sotshell entity behind this one."""
        return self._sot  # type: ignore[attr-defined]

    @property
    def name(self) -> str:
        return self._sot.name  # type: ignore[attr-defined]

    @property
    def className(self) -> str:
        return self._sot.class_name  # type: ignore[attr-defined]

    def __str__(self) -> str:
        return self._sot.display()  # type: ignore[attr-defined]

    def __repr__(self) -> str:
        return f"<{self.className} {self.name!r}>"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Entity) and other._sot is self._sot  # type: ignore[attr-defined]

    def __hash__(self) -> int:
        return id(self._sot)  # type: ignore[attr-defined]

    # -- signals ---------------------------------------------------------------------------------------
    def signal(self, name: str) -> SignalBase:
        return SignalBase(R.run(f"{self.name}.{name}", lambda: self._sot.signal(name)))  # type: ignore[attr-defined]

    def hasSignal(self, name: str) -> bool:
        try:
            self._sot.signal(name)  # type: ignore[attr-defined]  (either spelling of in/sin, out/sout)
        except ValueError:
            return False
        return True

    def signals(self) -> list[SignalBase]:
        return [SignalBase(s) for s in self._sot.signals.values()]  # type: ignore[attr-defined]

    def displaySignals(self) -> None:
        R.session().session.emit("\n".join(str(s) for s in self.signals()))

    # -- commands --------------------------------------------------------------------------------------
    def commands(self) -> tuple[str, ...]:
        return tuple(sorted(self._sot.commands()))  # type: ignore[attr-defined]

    def help(self, comm: str | None = None) -> str:
        cmds = self._sot.commands()  # type: ignore[attr-defined]
        if comm is not None:
            spec = cmds.get(self.command_aliases.get(comm, comm))
            if spec is None:
                raise R.located(ValueError(f"{self.className} has no command '{comm}'"))
            return spec.describe(self.name + ".")
        return "\n".join(spec.usage(self.name + ".") for n, spec in sorted(cmds.items()) if n == spec.name)

    def globalHelp(self) -> str:
        return self.help()

    # logging of dynamic-graph: accepted, without effect (the shell's notes and errors are always said)
    def setLoggerVerbosityLevel(self, level: Any) -> None:
        self._py["verbosity"] = level  # type: ignore[attr-defined]

    def getLoggerVerbosityLevel(self) -> Any:
        return self._py.get("verbosity", VerbosityLevel.VERBOSITY_ALL)  # type: ignore[attr-defined]

    def setTimeSample(self, t: float) -> None:
        self._py["time_sample"] = float(t)  # type: ignore[attr-defined]

    def getTimeSample(self) -> float:
        return self._py.get("time_sample", 0.001)  # type: ignore[attr-defined]

    def setStreamPrintPeriod(self, t: float) -> None:
        self._py["print_period"] = float(t)  # type: ignore[attr-defined]

    def getStreamPrintPeriod(self) -> float:
        return self._py.get("print_period", 0.001)  # type: ignore[attr-defined]

    # -- attributes: commands, then signals ------------------------------------------------------------
    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(name)
        sot = self._sot  # type: ignore[attr-defined]
        cached = self._py.get(("command", name))  # type: ignore[attr-defined]
        if cached is not None:
            return cached
        cmds = sot.commands()
        spec = cmds.get(self.command_aliases.get(name, name))
        if spec is not None:
            prefix = f"{sot.name}."

            def bound(*args: Any) -> Any:
                return R.call_command(sot, spec, args, prefix)

            bound.__name__ = name
            bound.__doc__ = spec.describe(prefix)
            if name in sot.signals:  # a signal of the originals that is a command of sotshell's too
                return CommandSignal(sot.signals[name], bound)
            self._py[("command", name)] = bound  # type: ignore[attr-defined]  (a class's commands are fixed)
            return bound
        if name in sot.signals or name in getattr(sot, "signal_aliases", {}):
            return SignalBase(sot.signal(name))
        try:
            return SignalBase(sot.signal(name))  # the other spelling of `in`/`sin`, `out`/`sout`
        except ValueError:
            pass
        from ..errors import did_you_mean

        raise AttributeError(f"'{sot.name}' ({sot.class_name}) has no command or signal '{name}'"
                             f"{did_you_mean(name, list(cmds) + list(sot.signals))}")

    def __setattr__(self, name: str, value: Any) -> None:
        if name in type(self).__dict__ or any(name in k.__dict__ for k in type(self).__mro__):
            object.__setattr__(self, name, value)
            return
        if name in self._sot.signals:  # type: ignore[attr-defined]
            raise R.located(ValueError(f"'{name}' is a signal of {self.name}: set its value with "
                                       f"{self.name}.{name}.value = ..."))
        object.__setattr__(self, name, value)


def _create(cls_name: str, name: str) -> SotEntity:
    it = R.session()
    pool = it.pool
    existing = pool.entities.get(name)
    if existing is not None:
        try:
            same = pool.factory.lookup(cls_name) is type(existing)
        except Exception:  # noqa: BLE001 - an unknown class: the factory's error below
            same = False
        if same:
            return existing
    return R.run(f"new {cls_name} {name}", lambda: pool.create(cls_name, name))


R.register_word(Entity, lambda e: e.name)  # an entity passed to a command: its name (`_runtime.token_text`)
R.register_graph_value(Entity, lambda e: e.sot)  # an entity set as a signal's value: its sotshell entity


# -- the originals' methods that sotshell spells otherwise ------------------------------------------------
class FeatureMethods(Entity):
    def setReference(self, reference: Any) -> None:
        """The desired feature (sot-core's `setReference NAME`): sotshell's `sdes` input."""
        name = reference.name if isinstance(reference, Entity) else str(reference)
        it = R.session()
        sdes = self.sot.signal("sdes")
        R.run(f"{self.name}.setReference", lambda: sdes.set_value(it.pool.get(name), it.pool.time))

    def getReference(self) -> str:
        sdes = self.sot.signal("sdes")
        return sdes.value.name if sdes.value is not None else ""


class FeaturePoint6dMethods(FeatureMethods):
    def keep(self) -> None:
        """The desired pose becomes the current one (sot-core's FeaturePoint6d::keep)."""
        sdes = self.sot.signal("sdes")
        if not (isinstance(sdes, Input) and sdes.is_set and sdes.value is not None):
            raise R.located(ValueError(f"{self.name}.keep: the feature has no reference (setReference first)"))
        spec = self.sot.commands()["initSdes"]
        R.call_command(self.sot, spec, (sdes.value.name,), f"{self.name}.")


class GainAdaptiveMethods(Entity):
    def setByPoint(self, value_at_0: float, value_at_inf: float, error_ref: float, p: float) -> None:
        """sot-core's initFromPassingPoint: gain(0) = value_at_0, gain(∞) = value_at_inf, and at the error
        norm `error_ref` the excess over value_at_inf is the fraction `p` of its value at 0
        (b = −ln(p)/error_ref): the declared `set g0 ginf tan0` with tan0 = (g0 − g∞)·b."""
        a = float(value_at_0) - float(value_at_inf)
        if a == 0.0:
            return self.setConstant(float(value_at_0))
        if not (error_ref > 0 and 0 < p < 1):
            raise R.located(ValueError(f"{self.name}.setByPoint: expected an error reference > 0 and a "
                                       f"fraction p in (0, 1), got {error_ref} and {p}"))
        b = -math.log(float(p)) / float(error_ref)
        return self.__getattr__("set")(float(value_at_0), float(value_at_inf), a * b)


class SOTMethods(Entity):
    command_aliases: ClassVar[dict[str, str]] = {"remove": "rm"}

    def setSize(self, n: int) -> None:
        """The size of q̇: the robot's nv is the stack's already; another size is `nbJoints`."""
        from ..robots.dynamic import robot_of

        if int(n) == robot_of(self.sot.pool).nv:
            return
        self.__getattr__("nbJoints")(int(n))

    def getSize(self) -> int:
        from ..robots.dynamic import robot_of

        return int(getattr(self.sot, "nb_joints", None) or robot_of(self.sot.pool).nv)


class DynamicMethods(Entity):
    def getDimension(self) -> int:
        """The size of the state and of q̇ (nv: 6 for the free-flyer, then the joints)."""
        return int(self.sot.nv)

    def setModel(self, model: Any) -> None:
        """A Pinocchio model for the robot (sot-dynamic-pinocchio): sotshell's Dynamic runs the session's
        robot model; a model with the same joints is that one, a model with more joints (the full Talos
        for the reduced one) is read through its joint names, with a note (`layout.ModelLayout`)."""
        R.run(f"{self.name}.setModel", lambda: adopt_model(model, self.sot))

    def setData(self, data: Any) -> None:
        """Accepted: the Dynamic keeps its own Pinocchio data for the model."""

    def add_signals(self) -> None:
        """Accepted: every signal of the Dynamic exists from its creation."""

    @property
    def model(self) -> Any:
        return self.sot.model


class RobotMethods(Entity):
    def increment(self, dt: float | None = None) -> None:
        """One control tick (sot-core's Device::increment): a period `dt` other than the robot's becomes
        its period, said once."""
        robot = self.sot
        if dt is not None and abs(float(dt) - robot.dt) > 1e-12:
            R.note_once(f"dt-{robot.name}", f"{robot.name}.increment({dt:g}): the control period becomes "
                        f"{dt:g} s (was {robot.dt:g})")
            self.__getattr__("timestep")(float(dt))
        self.__getattr__("inc")()

    def getTimeStep(self) -> float:
        return float(self.sot.dt)

    @property
    def after(self) -> PeriodicCalls:
        """sot-core's `device.after` (signals refreshed after each tick): sotshell's `periodicCall`."""
        return PeriodicCalls(self, "periodicCall")

    @property
    def before(self) -> PeriodicCalls:
        """sot-core's `device.before`: sotshell's `periodicCallBefore`."""
        return PeriodicCalls(self, "periodicCallBefore")

    def setTimeStep(self, dt: float) -> None:
        self.__getattr__("timestep")(float(dt))

    def set(self, state: Any) -> None:
        """The state, in the script layout (xyz, roll-pitch-yaw, joints); a state of the layout of a
        model given by `setModel` is read through its joint names. On the MuJoCo robot, the robot then
        settles on its feet and the state starts from where it stands at rest (`configure(settle=...)`,
        the device's `settle`): the Python scripts were written for a robot standing when they start."""
        v = to_session_state(self.sot.pool, np.asarray(state, dtype=float))
        mujoco = self.sot.class_name == "Device" and v.shape == (self.sot.robot.nv,)
        if mujoco:
            v = on_the_floor(self.sot, v)
        R.call_command(self.sot, self.sot.commands()["set"], (v,), f"{self.name}.")
        if mujoco and R.STATE.settle:
            try:
                said = R.call_command(self.sot, self.sot.commands()["settle"], (), f"{self.name}.")
            except SotError as e:  # a robot that does not come to rest in the wait
                R.note_once(f"settle-{self.name}", f"{e.message}: the state starts from the pose given, in "
                            f"the air (the Python face's start on MuJoCo, where the robot comes to rest)")
                return
            R.note_once(f"settle-{self.name}", f"{said} (the Python face's start on MuJoCo: a real robot's "
                        f"device starts from its sensors, the robot standing; --param settle=off: not)")

    def _bounds(self, what: str) -> None:
        R.note_once(f"bounds-{what}", f"{self.name}.{what}: sotshell's robot keeps the limits of its model "
                    f"(the URDF's); the bounds given are not used")

    def setPositionBounds(self, lower: Any, upper: Any) -> None:
        self._bounds("setPositionBounds")

    def setVelocityBounds(self, lower: Any, upper: Any) -> None:
        self._bounds("setVelocityBounds")

    def setTorqueBounds(self, lower: Any, upper: Any) -> None:
        self._bounds("setTorqueBounds")

    def setControlInputType(self, kind: str) -> None:
        if str(kind).lower() not in ("velocity", "position"):
            raise R.located(ValueError(f"{self.name}.setControlInputType: sotshell's robots take a velocity "
                                       f"control, got {kind!r}"))

    def setRoot(self, m: Any) -> None:
        raise R.located(ValueError(f"{self.name}.setRoot: not supported (set the state instead)"))


class PeriodicCalls:
    """`device.after` / `device.before`: addSignal, addDownsampledSignal, rmSignal, addCmd on the
    device's declared `periodicCall` / `periodicCallBefore`."""

    def __init__(self, robot: Entity, command: str) -> None:
        self.robot = robot
        self.command = command

    def _do(self, *words: Any) -> Any:
        return self.robot.__getattr__(self.command)(*words)

    def addSignal(self, name: str) -> None:
        self._do("addSignal", name)

    def addDownsampledSignal(self, name: str, period: int) -> None:
        if int(period) != 1:
            R.note_once(f"downsampled-{name}", f"{self.robot.name}.{self.command}: {name} is refreshed every "
                        f"tick, not every {int(period)} (sotshell has no downsampling)")
        self._do("addSignal", name)

    def rmSignal(self, name: str) -> None:
        self._do("rmSignal", name)

    def addCmd(self, line: str) -> None:
        self._do("addCmd", line)


class OpPointModifierMethods(Entity):
    def setTransformation(self, m: Any) -> None:
        self.__getattr__("transfo")(np.asarray(m, dtype=float))

    def getTransformation(self) -> np.ndarray:
        return np.array(self.sot.transformation)


class TracerMethods(Entity):
    command_aliases: ClassVar[dict[str, str]] = {"setBufferSize": "bufferSize"}

    def dump(self) -> None:
        """TracerRealTime's `dump` (its buffers written to the files: the declared `trace`); a Tracer
        writes as it goes."""
        if "trace" in self.sot.commands():
            self.__getattr__("trace")()


#: The Python methods of a sotshell class (by the class's `is_a`: its own name, a base's, its kind).
METHODS: tuple[tuple[str, type[Entity]], ...] = (
    ("FeaturePoint6d", FeaturePoint6dMethods),
    ("FeaturePoint6dRelative", FeaturePoint6dMethods),
    ("feature", FeatureMethods),
    ("GainAdaptive", GainAdaptiveMethods),
    ("SOT", SOTMethods),
    ("Dynamic", DynamicMethods),
    ("device", RobotMethods),
    ("OpPointModifior", OpPointModifierMethods),
    ("Tracer", TracerMethods),
    ("TracerRealTime", TracerMethods),
)
