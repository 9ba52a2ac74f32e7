"""The robot's kinematic and dynamic model (Pinocchio), with the script state layout at its boundary.

Scripts see a state of size nv: x, y, z, roll, pitch, yaw of the free-flyer, then the joints in Pinocchio's
order (the historical SoT layout). Everything inside uses Pinocchio's configuration q (size nq, quaternion
x, y, z, w); `state_to_q` / `q_to_state` convert at the boundary.
"""

from __future__ import annotations

import difflib
from functools import lru_cache
from pathlib import Path

import numpy as np
import pinocchio as pin

from sotshell.robots.description import RobotDescription, load_description

__all__ = ["RobotModel", "load_robot"]


def _unknown_frame(name: str, known: list[str]) -> ValueError:
    close = difflib.get_close_matches(name, known, n=5, cutoff=0.5)
    hint = f"; closest: {', '.join(close)}" if close else ""
    return ValueError(f"unknown joint or frame {name!r}{hint}")


class RobotModel:
    """A robot: Pinocchio model with a free-flyer, reference posture, frames by name or rank, limits."""

    def __init__(self, description: RobotDescription) -> None:
        self.description = description
        self.name = description.name
        model = pin.buildModelFromUrdf(str(description.urdf), pin.JointModelFreeFlyer())
        model.name = description.name
        self.model: pin.Model = model
        self._check_joints()
        self._add_extra_frames()
        self.data: pin.Data = model.createData()
        self.nq: int = model.nq
        self.nv: int = model.nv
        #: Actuated joints in Pinocchio's order (the order of the state's joint part and of the servos).
        self.actuated_joint_names: tuple[str, ...] = tuple(model.names[2:])
        self.njoints: int = len(self.actuated_joint_names)
        self.mass: float = float(pin.computeTotalMass(model))
        self.named_frames: dict[str, str] = description.frame_map
        used = [(f"frames.{k}", v) for k, v in self.named_frames.items()]
        used += [("feet.left", description.feet.left), ("feet.right", description.feet.right)]
        used += [(f"ft_sensors.{s.name}.frame", s.frame) for s in description.ft_sensors]
        used += [("imu.frame", description.imu_frame), ("root_link", description.root_link)]
        for key, target in used:
            if not model.existFrame(target):
                close = difflib.get_close_matches(target, [f.name for f in model.frames], n=3, cutoff=0.5)
                hint = f" (closest: {', '.join(close)})" if close else ""
                raise ValueError(f"{description.source}: {key} = {target!r} is not a frame of the URDF{hint}")

        inf = np.full(6, np.inf)
        self.lower_limits_state: np.ndarray = np.concatenate([-inf, model.lowerPositionLimit[7:]])
        self.upper_limits_state: np.ndarray = np.concatenate([inf, model.upperPositionLimit[7:]])
        self.velocity_limits: np.ndarray = np.concatenate([inf, model.velocityLimit[6:]])
        self.effort_limits: np.ndarray = np.concatenate([inf, model.effortLimit[6:]])
        #: Joint position limits in Pinocchio's configuration layout (free-flyer unbounded).
        self.lower_limits_q: np.ndarray = np.concatenate([np.full(7, -np.inf), model.lowerPositionLimit[7:]])
        self.upper_limits_q: np.ndarray = np.concatenate([np.full(7, np.inf), model.upperPositionLimit[7:]])
        for arr in (
            self.lower_limits_state,
            self.upper_limits_state,
            self.velocity_limits,
            self.effort_limits,
            self.lower_limits_q,
            self.upper_limits_q,
        ):
            arr.flags.writeable = False

        self.reference_q: np.ndarray = self._reference_configuration()
        self.reference_q.flags.writeable = False
        self.reference_state: np.ndarray = self.q_to_state(self.reference_q)
        self.reference_state.flags.writeable = False

    # -- construction -------------------------------------------------------------------------------------

    def _check_joints(self) -> None:
        m = self.model
        if m.names[1] != "root_joint":  # pragma: no cover - buildModelFromUrdf names the free-flyer
            raise ValueError(f"expected the free-flyer as joint 1, got {m.names[1]!r}")
        for j in range(2, m.njoints):
            if m.joints[j].nq != 1 or m.joints[j].nv != 1:
                raise ValueError(
                    f"{self.description.urdf}: joint {m.names[j]!r} has nq={m.joints[j].nq}, "
                    f"nv={m.joints[j].nv}; the state layout expects 1-DoF joints only"
                )

    def _add_extra_frames(self) -> None:
        m = self.model
        for e in self.description.extra_frames:
            if not m.existFrame(e.parent):
                raise _unknown_frame(e.parent, [f.name for f in m.frames])
            if m.existFrame(e.name):
                raise ValueError(
                    f"{self.description.source}: extra frame {e.name!r} already exists in the URDF"
                )
            pid = m.getFrameId(e.parent)
            parent = m.frames[pid]
            local = pin.SE3(pin.rpy.rpyToMatrix(*e.rpy), np.array(e.xyz))
            m.addFrame(
                pin.Frame(e.name, parent.parentJoint, pid, parent.placement * local, pin.FrameType.OP_FRAME)
            )

    def _reference_configuration(self) -> np.ndarray:
        """The reference posture with the base placed so that both soles touch z = 0."""
        m, d = self.model, self.description
        if d.srdf_state:
            pin.loadReferenceConfigurations(m, str(d.srdf), False)
            if d.srdf_state not in m.referenceConfigurations:
                known = list(m.referenceConfigurations.keys())
                raise ValueError(f"{d.srdf}: no group state {d.srdf_state!r}; known: {', '.join(known)}")
            q = np.array(m.referenceConfigurations[d.srdf_state], dtype=float)
        else:
            q = pin.neutral(m)
            q[:7] = [0, 0, 0, 0, 0, 0, 1]
        for jname, value in d.posture_joints:
            if not m.existJointName(jname):
                raise _unknown_frame(jname, list(m.names))
            q[m.idx_qs[m.getJointId(jname)]] = value
        q[7:] = np.clip(q[7:], m.lowerPositionLimit[7:], m.upperPositionLimit[7:])
        pin.framesForwardKinematics(m, self.data, q)
        soles = [self.data.oMf[m.getFrameId(f)].translation[2] for f in (d.feet.left, d.feet.right)]
        q[2] -= float(np.mean(soles))
        return q

    # -- state layout ------------------------------------------------------------------------------------

    def state_to_q(self, state: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Script state (x, y, z, roll, pitch, yaw, joints; size nv) -> Pinocchio configuration (size nq)."""
        s = np.asarray(state, dtype=float)
        if s.shape != (self.nv,):
            raise ValueError(
                f"expected a state vector of size {self.nv} (x y z roll pitch yaw + "
                f"{self.njoints} joints), got shape {s.shape}"
            )
        q = np.empty(self.nq) if out is None else out
        q[:3] = s[:3]
        q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(s[3], s[4], s[5])).coeffs()
        q[7:] = s[6:]
        return q

    def integrate(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """q ⊕ v (`pin.integrate`: the free-flyer on SE(3)); a new configuration."""
        return pin.integrate(self.model, q, v)

    def unit_q_to_state(self, q: np.ndarray) -> np.ndarray:
        """`q_to_state` of a configuration known to be valid (size nq, unit quaternion: what `pin.integrate`
        returns), without the checks: the integration of every tick."""
        s = np.empty(self.nv)
        s[:3] = q[:3]
        s[3:6] = pin.rpy.matrixToRpy(pin.XYZQUATToSE3(q[:7]).rotation)
        s[6:] = q[7:]
        return s

    def q_to_state(self, q: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Pinocchio configuration (size nq, quaternion x y z w) -> script state (size nv, roll pitch yaw)."""
        qq = np.asarray(q, dtype=float)
        if qq.shape != (self.nq,):
            raise ValueError(f"expected a configuration of size {self.nq}, got shape {qq.shape}")
        s = np.empty(self.nv) if out is None else out
        s[:3] = qq[:3]
        base = qq[:7]
        quat = qq[3:7]
        if abs(quat.dot(quat) - 1.0) > 1e-12:  # (pin.integrate keeps it unit: the common case)
            base = base.copy()
            base[3:] /= np.linalg.norm(quat)
        # (XYZQUATToSE3: the cheapest quaternion -> matrix call of Pinocchio's bindings)
        s[3:6] = pin.rpy.matrixToRpy(pin.XYZQUATToSE3(base).rotation)
        s[6:] = qq[7:]
        return s

    # -- frames ------------------------------------------------------------------------------------------

    def joint_id(self, spec: str | int) -> int:
        """Pinocchio frame id for a joint rank (free-flyer = rank 0), a joint or frame name, or a named frame.

        A rank r is pin joint r + 1 and maps to that joint's frame, so `createOpPoint rleg 6` works as in
        old scripts.
        """
        m = self.model
        if isinstance(spec, (bool, np.bool_)):
            raise ValueError(f"expected a joint rank or a joint/frame name, got {spec!r}")
        if isinstance(spec, str) and spec.strip().lstrip("+").isdigit():
            spec = int(spec)
        if isinstance(spec, (int, np.integer)):
            rank = int(spec)
            if not 0 <= rank < m.njoints - 1:
                raise ValueError(
                    f"joint rank {rank} out of range: expected 0 (free-flyer) to {m.njoints - 2}"
                )
            return m.getFrameId(m.names[rank + 1], pin.FrameType.JOINT)
        if not isinstance(spec, str):
            raise ValueError(f"expected a joint rank or a joint/frame name, got {spec!r}")
        name = self.named_frames.get(spec, spec)
        if m.existFrame(name):
            return m.getFrameId(name)
        known = list(self.named_frames) + [f.name for f in m.frames]
        raise _unknown_frame(spec, known)

    def frame_name(self, frame_id: int) -> str:
        """Name of a Pinocchio frame id."""
        return self.model.frames[frame_id].name

    def rank_of(self, joint_name: str) -> int:
        """The rank of a joint (free-flyer 0), the inverse of `joint_id` for ranks."""
        if not self.model.existJointName(joint_name):
            raise _unknown_frame(joint_name, list(self.model.names))
        return self.model.getJointId(joint_name) - 1

    def frame_placement(self, q: np.ndarray, spec: str | int) -> pin.SE3:
        """World placement of a frame for configuration q (runs forward kinematics on `self.data`)."""
        fid = self.joint_id(spec)
        pin.forwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        return pin.updateFramePlacement(self.model, self.data, fid).copy()

    def __repr__(self) -> str:
        return f"RobotModel({self.name!r}, nq={self.nq}, nv={self.nv}, mass={self.mass:.2f} kg)"


@lru_cache(maxsize=8)
def _load(source: Path) -> RobotModel:
    return RobotModel(load_description(str(source)))


def load_robot(name_or_path: str) -> RobotModel:
    """The robot model for "talos", "g1" or a user's toml path, built once per description file."""
    return _load(load_description(name_or_path).source)
