"""`ZmprefFromCom` (sot-dynamic, 2010): a ZMP reference from the CoM, seen from the waist.

    zmpref = waist⁻¹ · (com + dt · dcom, with z = −footHeight)

the CoM one period ahead projected on the ground, in the waist frame (what the HRP-2 stabilizer took). As in
2010, `dt` defaults to 5 ms and `footHeight` to 0.105 m, the height of HRP-2's ankle above the sole where its
world frame was; sotshell's world has z = 0 on the ground: `footHeight 0` there.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...errors import ArgError
from ...graph import Arg, Entity, command, types
from ...graph.commands import Double
from ...graph.checks import check_size

if TYPE_CHECKING:
    from ...graph.pool import Pool


class ZmprefFromCom(Entity):
    """zmpref = waist⁻¹ (com + dt dcom projected at z = −footHeight)."""

    class_name = "ZmprefFromCom"
    doc = "zmpref = waist⁻¹ (com + dt·dcom, z = -footHeight); inputs waist (4x4), com, dcom; dt, footHeight"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.dt = 5e-3
        self.foot_height = 0.105
        self.waist = self.add_input("waist", types.HOMO, doc="the waist in the world, oTw (4x4)")
        self.com = self.add_input("com", types.VECTOR, doc="the CoM (3, world)")
        self.dcom = self.add_input("dcom", types.VECTOR, default=np.zeros(3), doc="its velocity (3); default 0")
        self.zmpref = self.add_output("zmpref", types.VECTOR, self._zmpref, (self.waist, self.com, self.dcom),
                                      doc="the ZMP reference in the waist frame (3)")

    def _zmpref(self, t: int) -> np.ndarray:
        o_t_w = self.waist(t)
        if o_t_w.shape != (4, 4):
            raise ArgError(f"{self.name}.waist must be a 4x4 homogeneous matrix")
        com = check_size(self.com(t), 3, f"{self.name}.com")
        p = com + self.dt * check_size(self.dcom(t), 3, f"{self.name}.dcom")
        p[2] = -self.foot_height
        r = o_t_w[:3, :3]
        return r.T @ (p - o_t_w[:3, 3])

    @command("dt", Arg("dt", Double(), default=None),
             help="The look-ahead period (s, default 0.005); no argument: show it.")
    def _dt(self, dt: float | None = None) -> str | None:
        if dt is None:
            return f"dt = {self.dt:g}"
        if not dt >= 0.0:
            raise ArgError(f"{self.name}.dt: expected a time >= 0 s, got {dt:g}")
        self.dt = dt
        self.invalidate()
        return None

    @command("footHeight", Arg("height", Double(), default=None),
             help="The ground's height below the world origin (m, default 0.105 as HRP-2); no argument: show it.")
    def _foot_height(self, h: float | None = None) -> str | None:
        if h is None:
            return f"footHeight = {self.foot_height:g}"
        if h != h:
            raise ArgError(f"{self.name}.footHeight: expected a number, got nan")
        self.foot_height = h
        self.invalidate()
        return None
