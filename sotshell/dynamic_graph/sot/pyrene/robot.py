"""`dynamic_graph.sot.pyrene.robot.Robot`: the Talos of sot-talos at its half-sitting posture.

The half-sitting posture is the one of the session's robot description (example-robot-data's SRDF
`half_sitting`, the soles on the floor), written into the model's configuration by joint name.
"""

from __future__ import annotations

from typing import Any

from ..talos import Talos


class Robot(Talos):
    def defineHalfSitting(self, q: Any) -> None:
        from ....robots.dynamic import robot_of

        own = robot_of(self.dynamic.sot.pool)
        names = list(own.actuated_joint_names)
        ref = own.reference_q
        q[:3] = ref[:3]
        self.setJointValueInConfig(q, names, [float(ref[7 + i]) for i in range(len(names))])
