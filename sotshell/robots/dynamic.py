"""`Dynamic`: the robot model entity (paper III-A.7), built on Pinocchio.

Conventions (every feature of this package relies on them):

* `position` is the script state, size nv: x, y, z, roll, pitch, yaw of the free-flyer, then the joints.
* Velocities (the SOT's `control`, `velocity`, `acceleration`, the columns of every Jacobian) live in
  Pinocchio's tangent space: the free-flyer's linear and angular velocity **in the base frame**, then the
  joint rates. `RobotSimu` integrates the control with `pin.integrate`, so J·q̇ is the exact first-order
  motion of what J describes.
* Op-point Jacobians `J<name>` are given, as in the original sot-dynamic, in the **local frame** of the
  op-point (Pinocchio `LOCAL`): rows 0-2 the velocity of the frame's origin in the frame's own axes, rows 3-5
  its angular velocity in the same axes. `createJacobian NAME JOINT world|local_world_aligned` gives the other
  conventions for hand-built features.

Kinematics is evaluated once per tick however many signals are read: the output `kinematics` (depends on
`position`, `ffposition`) runs `computeJointJacobians` and every op-point, CoM and Jacobian output depends on
it (an op-point's placement is then its joint's times the frame's, `updateFramePlacement`). Each of those is
lazy: the CoM Jacobian is computed only when `Jcom` is read, the CRBA only when `inertia` is read, the RNEA
only for `torques` / `zmp`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ..errors import ArgError, did_you_mean
from ..graph import Arg, command, types
from ..graph.commands import Bool, Choice, Word
from ..graph import names_2010
from ..graph.signal import Output
from .model import RobotModel, load_robot
from ..graph.checks import check_size
from .dynamic_2010 import Dynamic2010

if TYPE_CHECKING:
    from ..graph.pool import Pool

_EMPTY = np.zeros(0)
_EMPTY.flags.writeable = False

_FRAMES = {"local": pin.LOCAL, "world": pin.WORLD, "local_world_aligned": pin.LOCAL_WORLD_ALIGNED,
           "aligned": pin.LOCAL_WORLD_ALIGNED}

# Properties of the original sot-dynamic: ComputeCoM is honoured, the others are accepted (lazy signals
# already compute only what is read).
_PROPERTIES = ("ComputeCoM", "ComputeVelocity", "ComputeAcceleration", "ComputeAccelerationCoM",
               "ComputeMomentum", "ComputeZMP", "ComputeBackwardDynamics")


def robot_of(pool: Pool) -> RobotModel:
    """The robot model chosen by `--robot` / `Interpreter(robot=...)` (cached by `load_robot`)."""
    name = pool.session.robot or "talos"
    try:
        return load_robot(name)
    except ValueError as e:
        raise ArgError(f"cannot load robot '{name}': {e}") from None


#: HRP-2's state sizes (`graph/names_2010.py`, with the other 2010 names): an all-zero vector of these sizes is
#: read as the zero state of the robot model, with one note.
HRP2_STATE_SIZES = names_2010.HRP2_STATE_SIZES


class _Size:
    """Input validator: a vector of size n (and, for a Dynamic's state inputs, HRP-2's zero vector read as
    the model's zero, with a note given through `on_hrp2_zero`)."""

    def __init__(self, n: int, who: str, empty_ok: bool = False,
                 on_hrp2_zero: Callable[[str, int], None] | None = None) -> None:
        self.n, self.who, self.empty_ok = n, who, empty_ok
        self.on_hrp2_zero = on_hrp2_zero
        self._zero = np.zeros(n)
        self._zero.flags.writeable = False

    def __call__(self, v: np.ndarray) -> np.ndarray:
        if (self.on_hrp2_zero is not None and v.shape != (self.n,) and v.ndim == 1
                and v.size in HRP2_STATE_SIZES and not v.any()):
            self.on_hrp2_zero(self.who, v.size)
            return self._zero
        return check_size(v, self.n, self.who, self.empty_ok)


class Dynamic(Dynamic2010):
    """The robot's kinematics and dynamics: op-points, CoM, Jacobians, inertia, torques, ZMP."""

    class_name = "Dynamic"
    doc = "robot model (Pinocchio): op-points NAME/JNAME (local-frame Jacobians), com, Jcom, inertia, torques"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.robot = robot_of(pool)
        self.model: pin.Model = self.robot.model
        self.data: pin.Data = self.model.createData()  # kinematics (shared by every op-point)
        self._ddata: pin.Data = self.model.createData()  # dynamics (CRBA, RNEA): never disturbs `data`
        nv = self.nv = self.robot.nv
        self.compute_com = True
        self.properties = {p: True for p in _PROPERTIES}
        self._q = np.array(self.robot.reference_q)
        self._state = np.zeros(nv)
        self._count = 0
        self._zero_v = np.zeros(nv)
        self._zero_v.flags.writeable = False
        self._com = np.zeros(3)
        self._jcom = np.zeros((3, nv))
        self._zmp = np.zeros(3)
        self._inertia = np.zeros((nv, nv))
        self._lower_mask = np.tri(nv, nv, -1, dtype=bool)  # strictly below the diagonal
        self._chol: np.ndarray | None = None  # the Cholesky factor of the inertia of version _chol_version
        self._chol_version = -1
        self._momenta = np.zeros(6)
        self._jmomenta = np.zeros((6, nv))
        self.op_points: dict[str, tuple[int, tuple[str, ...]]] = {}
        # The size checks of `set`, applied again by the outputs to a plugged value (not checked on its way in).
        self._check_ff = _Size(6, f"{name}.ffposition", empty_ok=True)
        self._hrp2_noted: set[str] = set()
        self._check_v = _Size(nv, f"{name}.velocity", on_hrp2_zero=self._hrp2_zero)
        self._check_a = _Size(nv, f"{name}.acceleration", on_hrp2_zero=self._hrp2_zero)
        self._check_q = _Size(nv, f"{name}.position", on_hrp2_zero=self._hrp2_zero)

        self.position = self.add_input("position", types.VECTOR, validator=self._check_q,
                                       doc=f"the state q (size {nv}: xyz, roll-pitch-yaw, joints)")
        self.ffposition = self.add_input("ffposition", types.VECTOR, default=_EMPTY,
                                         validator=self._check_ff,
                                         doc="free-flyer pose (xyz, roll-pitch-yaw), overrides position[:6]")
        self.velocity = self.add_input("velocity", types.VECTOR, default=self._zero_v,
                                       validator=self._check_v,
                                       doc="q̇, tangent space (base velocity in the base frame); default 0")
        self.acceleration = self.add_input("acceleration", types.VECTOR, default=self._zero_v,
                                           validator=self._check_a,
                                           doc="q̈ in the tangent space; default 0")
        self.kinematics = self.add_output("kinematics", types.INT, self._compute_kinematics,
                                          (self.position, self.ffposition),
                                          doc="kinematics passes so far (one per tick: Jacobians, frames)")
        k = (self.kinematics,)
        self.com = self.add_output("com", types.VECTOR, self._compute_com, k, doc="centre of mass (world)")
        self.Jcom = self.add_output("Jcom", types.MATRIX, self._compute_jcom, k, doc="CoM Jacobian (3 x nv)")
        dyn = (self.kinematics, self.velocity, self.acceleration)
        self.zmp = self.add_output("zmp", types.VECTOR, self._compute_zmp, dyn,
                                   doc="ZMP on the floor z = 0 from the Newton-Euler wrench")
        self.inertia = self.add_output("inertia", types.MATRIX, self._compute_inertia, k,
                                       doc="joint-space inertia A(q) (nv x nv, CRBA)")
        self.momenta = self.add_output("momenta", types.VECTOR, self._compute_momenta,
                                       (self.kinematics, self.velocity),
                                       doc="centroidal momentum (linear; angular about the CoM), world axes")
        self.Jmomenta = self.add_output("Jmomenta", types.MATRIX, self._compute_jmomenta, k,
                                        doc="the centroidal momentum matrix A_G(q) (6 x nv): momenta = A_G·q̇")
        self.torques = self.add_output("torques", types.VECTOR, self._compute_torques, dyn,
                                       doc="inverse dynamics tau = RNEA(q, v, a) (free-flyer wrench first)")
        self.upperJl = self.add_output("upperJl", types.VECTOR, None, doc="upper joint limits (state layout)")
        self.lowerJl = self.add_output("lowerJl", types.VECTOR, None, doc="lower joint limits (state layout)")
        self.upperJl.publish(np.array(self.robot.upper_limits_state), pool.time)
        self.lowerJl.publish(np.array(self.robot.lower_limits_state), pool.time)
        self.upperVl = self.add_output("upperVl", types.VECTOR, None, doc="joint velocity limits (state layout)")
        self.lowerVl = self.add_output("lowerVl", types.VECTOR, None, doc="minus upperVl (state layout)")
        self.upperVl.publish(np.array(self.robot.velocity_limits), pool.time)
        self.lowerVl.publish(-np.array(self.robot.velocity_limits), pool.time)
        self.add_2010_signals()

    # -- the one kinematics pass per tick --------------------------------------------------------------
    def _compute_kinematics(self, t: int) -> int:
        """q from the state (and ffposition); joint Jacobians and frame placements, once per tick."""
        s = self.position.value  # position and ffposition are the dependencies: pulled just before
        if s.shape != (self.nv,) and (s := self._check_q_plugged(s)).shape != (self.nv,):
            raise ArgError(f"{self.name}.position must be a vector of size {self.nv} (the state of "
                           f"{self.robot.name}), got one of size {s.size}")
        ff = self.ffposition.value
        q = self._q
        if ff.size:
            ff = self._check_ff(ff)
            st = self._state
            st[:] = s
            st[:6] = ff
            s = st
            given = None
        else:
            src = self.position.source  # a robot that published this state may have its configuration
            given = src.entity.configuration_of(s) if src is not None else None
        if given is not None:
            q[:] = given
        else:
            q[:3] = s[:3]
            q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(s[3:6])).coeffs()  # the state's roll-pitch-yaw
            q[7:] = s[6:]
        # joint placements and Jacobians; a frame's placement is made by the output that reads it (its pose,
        # or getFrameJacobian, which updates it): not every frame of the model each tick
        pin.computeJointJacobians(self.model, self.data, q)
        self._count += 1
        return self._count

    def _check_q_plugged(self, s: np.ndarray) -> np.ndarray:
        """A plugged state of the wrong size: HRP-2's zero vector is the model's zero state, else `s` itself
        (the caller says what is wrong)."""
        try:
            return self._check_q(s)
        except ArgError:
            return s

    def _hrp2_zero(self, who: str, size: int) -> None:
        if who not in self._hrp2_noted:
            self._hrp2_noted.add(who)
            self.pool.session.note(f"{who}: a zero vector of size {size} (HRP-2's state) is read as the zero "
                                   f"state of {self.robot.name} (size {self.nv})")

    @property
    def q(self) -> np.ndarray:
        """Pinocchio configuration of the last kinematics pass (read-only view)."""
        return self._q

    # -- CoM ---------------------------------------------------------------------------------------------
    def _compute_com(self, t: int) -> np.ndarray:
        """c(q) = Σ m_i c_i(q) / m in the world (kept as it was while ComputeCoM is off)."""
        if self.compute_com:
            self._com[:] = pin.centerOfMass(self.model, self.data, pin.POSITION, False)
        return self._com

    def _compute_jcom(self, t: int) -> np.ndarray:
        """Jcom(q) = ∂c/∂q (3 x nv, tangent columns), from the joint Jacobians of the kinematics pass."""
        if self.compute_com:
            self._jcom[:] = pin.jacobianCenterOfMass(self.model, self.data, False)
        return self._jcom

    # -- dynamics (own Data) -------------------------------------------------------------------------------
    def _va(self, t: int, accel: bool) -> tuple[np.ndarray, np.ndarray]:
        v = self._check_v(self.velocity(t))
        if not accel:
            return v, self._zero_v
        return v, self._check_a(self.acceleration(t))

    def _compute_torques(self, t: int) -> np.ndarray:
        """tau = RNEA(q, v, a): the generalised forces, the free-flyer's wrench (base frame) first."""
        v, a = self._va(t, True)
        return pin.rnea(self.model, self._ddata, self._q, v, a).copy()

    def _compute_zmp(self, t: int) -> np.ndarray:
        """ZMP on z = 0: (−n_y, n_x)/f_z of the contact wrench (f, n) at the world origin (from RNEA)."""
        v, a = self._va(t, True)
        tau = pin.rnea(self.model, self._ddata, self._q, v, a)
        w = self.data.oMi[1].act(pin.Force(tau[:6]))  # the base placement of the kinematics pass
        f, n = w.linear, w.angular
        z = self._zmp
        if abs(f[2]) > 1e-9:
            z[0], z[1] = -n[1] / f[2], n[0] / f[2]
        else:  # no vertical load (free fall): the ground projection of the CoM
            c = pin.centerOfMass(self.model, self._ddata, self._q, False)
            z[0], z[1] = c[0], c[1]
        z[2] = 0.0
        return z

    def _compute_inertia(self, t: int) -> np.ndarray:
        """A(q) by the CRBA (Pinocchio fills the upper triangle; made symmetric here)."""
        m = pin.crba(self.model, self._ddata, self._q)
        a = self._inertia
        a[:] = m
        np.copyto(a, a.T, where=self._lower_mask)  # the lower triangle from the upper one (3x cheaper than indices)
        return a

    def cholesky_of(self, sig: Output) -> np.ndarray | None:
        """The upper Cholesky factor S (SᵀS = A) of the `inertia` value computed last, made once per value: the
        tick's one factorisation of A, which every reader weighted by A shares (a WSOT, a MassApparent:
        `control.weighted.cholesky_of`). None for another signal. ValueError when A is not positive definite."""
        if sig is not self.inertia:
            return None
        version = sig.version
        if self._chol_version != version:
            from ..control.weighted import cholesky_upper

            self._chol = cholesky_upper(sig.value)
            self._chol_version = version
        return self._chol

    def _compute_momenta(self, t: int) -> np.ndarray:
        """h_G = A_G(q)·v, the centroidal momentum (linear; angular about the CoM)."""
        v, _ = self._va(t, False)
        h = pin.computeCentroidalMomentum(self.model, self._ddata, self._q, v)
        self._momenta[:] = h.vector
        return self._momenta

    def _compute_jmomenta(self, t: int) -> np.ndarray:
        """A_G(q), the centroidal momentum matrix (Pinocchio's centroidal map: linear rows first, angular about
        the CoM, world axes): a task on its angular rows regulates the angular momentum (resolved momentum)."""
        a = self._jmomenta
        a[:] = pin.computeCentroidalMap(self.model, self._ddata, self._q)
        return a

    # -- op-points -----------------------------------------------------------------------------------------
    def _frame(self, joint: str) -> int:
        try:
            return self.robot.joint_id(joint)
        except ValueError as e:
            raise ArgError(f"{self.name}: {e}") from None

    def _free(self, *names: str) -> None:
        for n in names:
            if n in self.signals:
                raise ArgError(f"{self.name} already has a signal '{n}' (destroyOpPoint {n} first)")
        if len(set(names)) != len(names):
            raise ArgError(f"{self.name}: signal names {names} collide")

    def _pose_fn(self, fid: int) -> Callable[[int], np.ndarray]:
        model, data = self.model, self.data

        def pose(t: int) -> np.ndarray:
            # the frame's placement from its joint's (cheaper than reading data.oMf through the bindings)
            return pin.updateFramePlacement(model, data, fid).homogeneous

        return pose

    def _jac_fn(self, fid: int, frame: pin.ReferenceFrame) -> Callable[[int], np.ndarray]:
        model, data = self.model, self.data

        def jac(t: int) -> np.ndarray:
            return pin.getFrameJacobian(model, data, fid, frame)

        return jac

    def _add_pose(self, name: str, fid: int) -> Output:
        out = self.add_output(name, types.HOMO, self._pose_fn(fid), (self.kinematics,),
                              doc=f"pose of {self.robot.frame_name(fid)} in the world (4x4)")
        out.pure = True  # (one Pinocchio call on the kinematics pass: a compiled stack calls it in place)
        return out

    def _add_jac(self, name: str, fid: int, frame: str) -> Output:
        out = self.add_output(name, types.MATRIX, self._jac_fn(fid, _FRAMES[frame]), (self.kinematics,),
                              doc=f"Jacobian of {self.robot.frame_name(fid)} ({frame} frame, 6 x nv)")
        out.pure = True
        return out

    @command("createOpPoint", Arg("name", Word()),
             Arg("joint", Word(), help="rank (free-flyer 0) or joint/frame name"),
             help="Signals NAME (pose in the world) and JNAME (6 x nv Jacobian, local frame) of a joint.")
    def create_op_point(self, name: str, joint: str) -> None:
        fid = self._frame(joint)
        if self.op_points.get(name, (None,))[0] == fid:  # the same op-point again (two 2010 scripts made it)
            self.pool.session.note(f"{self.name}.createOpPoint {name}: it exists already, on the same joint: "
                                   f"kept as it is")
            return
        self._free(name, "J" + name)
        self._add_pose(name, fid)
        self._add_jac("J" + name, fid, "local")
        self.op_points[name] = (fid, (name, "J" + name))

    @command("createJacobian", Arg("name", Word()), Arg("joint", Word()),
             Arg("frame", Choice("local", "world", "local_world_aligned"), default="local"),
             help="Signal NAME: the 6 x nv Jacobian of a joint/frame (local frame unless told).")
    def create_jacobian(self, name: str, joint: str, frame: str = "local") -> None:
        fid = self._frame(joint)
        self._free(name)
        self._add_jac(name, fid, frame)
        self.op_points[name] = (fid, (name,))

    @command("createPosition", Arg("name", Word()), Arg("joint", Word()),
             help="Signal NAME: the pose of a joint/frame in the world (4x4).")
    def create_position(self, name: str, joint: str) -> None:
        fid = self._frame(joint)
        self._free(name)
        self._add_pose(name, fid)
        self.op_points[name] = (fid, (name,))

    @command("destroyOpPoint", Arg("name", Word()),
             help="Remove the signals made by createOpPoint / createJacobian / createPosition NAME.",
             aliases=("destroyJacobian", "destroyPosition"))
    def destroy_op_point(self, name: str) -> None:
        entry = self.op_points.get(name)
        if entry is None:
            raise ArgError(f"{self.name} has no op-point '{name}'{did_you_mean(name, self.op_points)}")
        for s in entry[1]:
            self.remove_signal(s)
        del self.op_points[name]

    @command("setProperty", Arg("property", Choice(*_PROPERTIES)), Arg("value", Bool()),
             help="ComputeCoM true|false (com/Jcom keep their last value when false); others are accepted.")
    def set_property(self, prop: str, value: bool) -> None:
        self.properties[prop] = value
        if prop == "ComputeCoM":
            self.compute_com = value
            self.com.invalidate()
            self.Jcom.invalidate()

    @command("getProperty", Arg("property", Choice(*_PROPERTIES)), help="Print a property.")
    def get_property(self, prop: str) -> str:
        return "true" if self.properties[prop] else "false"

    @command("ndof", help="The number of degrees of freedom (nv: 6 for the free-flyer + the joints).")
    def ndof(self) -> str:
        return str(self.nv)

    @command("displayOpPoints", help="List the op-points and their frames.")
    def display_op_points(self) -> str:
        return "\n".join(f"{n}: {self.robot.frame_name(fid)} -> {', '.join(sigs)}"
                         for n, (fid, sigs) in self.op_points.items()) or "no op-point"
