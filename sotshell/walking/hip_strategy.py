"""`HipStrategy`: the upper body rolled toward a sideways push, a feature of one row while it acts.

Why: pushed toward its stance side early in a single support, a robot can step with neither foot (the foot in the
air would cross the stance leg) and its ankles hold the ZMP only up to the sole's edge. Turning the upper body
quickly about the forward axis, toward where the push throws the robot, makes a rate of angular momentum about the
CoM: the ground reaction then passes beyond the sole's edge (the CMP leaves the support polygon, Popovic et al.
2005) and slows the CoM more than the ankles can. The CoM task above keeps the CoM where the walk wants it, so the
turn of the upper body is that angular momentum and nothing else. Measured on G1 (demos/walk-push.sot, 20 N
pushed toward the stance side 85 ms after a lift-off, 91 % of the LIP's bound there): docs/push-map.md.

The lateral offset e of the measured DCM (`dcmerror`, in the heading of `heading`), past a dead band `threshold`,
asks for an offset of the torso's roll joint θ* = −gain·(e ∓ threshold), within ±`max_angle`, reached through a
first-order filter of time constant `time_constant`:

    θ̇ = (θ* − θ) / time_constant,       feature error e_f = q_joint − (q_joint at the start + θ)

The feature has that one row only while it acts (θ* ≠ 0 or |θ| > 1e-4 rad): otherwise none, and the task it is in
leaves the stack's solution exactly as without it (the posture holds the joint then). Its gains are the robot's
`[hip_strategy]` table (robots/*.toml: `joint`, `gain` rad/m, `threshold` m, `max_angle` rad, `time_constant` s);
without one (or with gain 0) it never acts. `gains` shows or sets them.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ArgError
from ..graph import Arg, command, types
from ..graph.checks import check_size
from ..graph.commands import Double
from ..control.features.base import Feature
from .stabilizer import description_of

if TYPE_CHECKING:
    from ..graph.pool import Pool

#: |θ| below this (rad) with nothing asked: the strategy is over and the feature has no row again.
AT_REST = 1e-4
_NO_ROWS = np.zeros(0)


class HipStrategy(Feature):
    """One row, the torso roll joint toward its start plus θ(t), while a sideways DCM offset asks for θ ≠ 0."""

    class_name = "HipStrategy"
    doc = "torso roll toward a sideways push (angular momentum beyond the ankles): a feature, one row while acting"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        from ..robots.dynamic import robot_of

        robot = robot_of(pool)
        self.nv = robot.nv
        desc = description_of(pool)
        gains: dict[str, Any] = dict(desc.hip_strategy) if desc is not None else {}
        self.joint_name = str(gains.get("joint", ""))
        self.index: int | None = None
        if self.joint_name:
            model = robot.model
            if not model.existJointName(self.joint_name):
                raise ArgError(f"{name}: the robot's [hip_strategy] joint '{self.joint_name}' is not one of its joints")
            self.index = model.joints[model.getJointId(self.joint_name)].idx_v
        self.gain = float(gains.get("gain", 0.0))
        self.threshold = float(gains.get("threshold", 0.02))
        self.max_angle = float(gains.get("max_angle", 0.3))
        self.time_constant = float(gains.get("time_constant", 0.05))
        self.dcmerror = self.add_input("dcmerror", types.VECTOR, doc="the measured DCM's offset (stab.dcmerror)")
        self.heading = self.add_input("heading", types.HOMO, default=np.eye(4),
                                      doc="the walk's heading frame (pg.waistattitudematrix); default the world's")
        self.state = self.add_input("state", types.VECTOR, doc="the robot's state (OpenHRP.state)")
        self.theta = 0.0
        self.peak = 0.0
        self.activations = 0
        self._acting = False
        self._q0 = 0.0
        self._t = -1
        self._rows = np.zeros(1)
        self._J = np.zeros((1, self.nv))  # the joint's unit row: the jacobian while it acts, the same every tick
        if self.index is not None:
            self._J[0, self.index] = 1.0
        self._none = np.zeros((0, self.nv))
        self.declare_outputs((self.dcmerror, self.heading, self.state), (self.dcmerror, self.heading, self.state))
        self.error.always = True  # (θ is a filter's state: it moves at every new time, whatever the inputs do)

    jacobian_uses_error = True  # (the rows are those the error decided, once per time)

    def _update(self, t: int) -> None:
        """θ one period further (once per time): the target from the DCM's lateral offset, the filter, the rows."""
        if t == self._t:
            return
        q = check_size(self.state.value, self.nv, f"{self.name}.state")
        e = check_size(self.dcmerror.value, 3, f"{self.name}.dcmerror")
        h = self.heading.value
        first = self._t < 0
        self._t = t
        if self.index is None or self.gain <= 0.0 or first:
            return
        yaw = math.atan2(h[1, 0], h[0, 0])
        lateral = -math.sin(yaw) * e[0] + math.cos(yaw) * e[1]
        past = math.copysign(max(abs(lateral) - self.threshold, 0.0), lateral)
        target = max(-self.max_angle, min(self.max_angle, -self.gain * past))
        if not self._acting and target == 0.0:
            return
        if not self._acting:  # it starts: the joint's angle now is the start
            self._acting = True
            self._q0 = float(q[self.index])
            self.activations += 1
        dt = self.pool.session.control_period
        self.theta += (target - self.theta) * min(1.0, dt / self.time_constant)
        self.peak = max(self.peak, abs(self.theta))
        if target == 0.0 and abs(self.theta) < AT_REST:
            self._acting = False
            self.theta = 0.0

    def _compute_error(self, t: int) -> np.ndarray:
        self._update(t)
        if not self._acting:
            return _NO_ROWS
        self._rows[0] = self.state.value[self.index] - (self._q0 + self.theta)
        return self._rows

    def _compute_jacobian(self, t: int) -> np.ndarray:
        return self._J if self._acting else self._none

    def summary(self) -> dict[str, Any] | None:
        if not self.activations:
            return None
        return {"hip_strategy_activations": self.activations, "hip_strategy_peak_rad": self.peak}

    @command("gains", Arg("gain", Double(), default=None, help="rad of roll per m of DCM offset past the threshold"),
             Arg("threshold", Double(), default=None, help="m"), Arg("max_angle", Double(), default=None, help="rad"),
             Arg("time_constant", Double(), default=None, help="s"),
             help="Show the gains, or set them (gain threshold max_angle time_constant); gain 0: never acts.")
    def set_gains(self, gain: float | None = None, threshold: float | None = None, max_angle: float | None = None,
                  time_constant: float | None = None) -> str | None:
        given = (gain, threshold, max_angle, time_constant)
        if all(v is None for v in given):
            return (f"{self.name}: joint {self.joint_name or '(none)'}, gain {self.gain:g} rad/m, threshold "
                    f"{self.threshold:g} m, max_angle {self.max_angle:g} rad, time_constant {self.time_constant:g} s")
        if any(v is None for v in given):
            raise ArgError(f"{self.name}.gains: give all four (gain threshold max_angle time_constant), or none")
        if gain < 0 or threshold < 0 or max_angle < 0 or not time_constant > 0:
            raise ArgError(f"{self.name}.gains: gain, threshold and max_angle >= 0, time_constant > 0")
        if gain > 0 and self.index is None:
            raise ArgError(f"{self.name}.gains: this robot names no torso roll joint ([hip_strategy] joint)")
        self.gain, self.threshold, self.max_angle, self.time_constant = gain, threshold, max_angle, time_constant
        return None
