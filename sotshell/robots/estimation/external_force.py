"""`ExternalForceObserver`: the force something outside pushes the robot with, from its momentum and its feet.

The robot's linear momentum p = m·ċ changes by what acts on it: the floor under the feet (the ankle sensors'
forces, in the world), its weight and the rest, the external force F::

    ṗ = f_left + f_right + m·g + F

Differentiating the measured momentum would amplify its noise; the observer (the momentum observer of De Luca
and Mattone, 2005, on the centroidal momentum) integrates instead::

    F̂ = K · (p − p₀ − ∫ (f_left + f_right + m·g + F̂) dt)

so that F̂ follows F as a first-order lag of time constant 1/K (``gain``, 1/s, default 40: 25 ms), with no
derivative taken. Plug ``momenta`` from a `Dynamic` on the measured state *and velocity* (its first three
entries, m·ċ), the ankle wrenches (``forceLLEG``, ``forceRLEG``, in their sensor frames: the device's
``forceLLEGmean``/``forceRLEGmean``, the mean over the tick's physics, which is what moved the robot during it;
one sample per tick, always at the same phase of the servos' motion, leaves G1 walking a steady error of up to
29 N) and the soles' measured poses (``leftfoot``, ``rightfoot``: the sensors' orientations in the world).

Why: a push on a robot that stands or walks on both feet hardly moves it (the soles hold it), so neither the
base's motion nor the ZMP, which the walk itself moves by centimetres, shows it in time; the momentum balance
does within a few ticks. The pattern generator holds a lift-off on it (`pg.externalforce`, the step
adjustment's ``hold_force``): a foot that lifts while the robot is pushed toward the other one leaves it on a
7 cm sole that the push then tips over.

    new Dynamic dynMeasured
    plug OpenHRP.robotState dynMeasured.position
    plug OpenHRP.velocity dynMeasured.velocity
    dynMeasured.createOpPoint lf left_foot
    dynMeasured.createOpPoint rf right_foot
    new ExternalForceObserver pushobserver
    plug dynMeasured.momenta pushobserver.momenta
    plug dynMeasured.lf pushobserver.leftfoot
    plug dynMeasured.rf pushobserver.rightfoot
    plug OpenHRP.forceLLEGmean pushobserver.forceLLEG
    plug OpenHRP.forceRLEGmean pushobserver.forceRLEG
    plug pushobserver.force pg.externalforce

``force`` is F̂ (3, world); the first tick after a start (or a gap in time) starts the integral again, F̂ = 0.
"""

from __future__ import annotations

import math

from typing import TYPE_CHECKING

import numpy as np

from ...errors import ArgError
from ...graph import Entity, types
from ...graph.checks import check_homo, check_size, positive

if TYPE_CHECKING:
    from ...graph.pool import Pool

__all__ = ["ExternalForceObserver"]

GRAVITY = np.array([0.0, 0.0, -9.81])


class ExternalForceObserver(Entity):
    """F̂ = K (p − p₀ − ∫ (f_left + f_right + m g + F̂) dt): the external force from the momentum balance."""

    class_name = "ExternalForceObserver"
    doc = ("the external force on the robot from its linear momentum (momenta, a Dynamic on the measured state "
           "and velocity) and the ankle wrenches (forceLLEG/forceRLEG in the sensor frames, leftfoot/rightfoot "
           "their poses): force = K (p - p0 - integral of (f_l + f_r + m g + force)), gain K (1/s)")

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        from ..dynamic import robot_of

        robot = robot_of(pool)
        if robot is None:
            raise ArgError(f"{name}: ExternalForceObserver needs a robot (its mass): start with --robot")
        self.mass = robot.mass
        self.momenta = self.add_input("momenta", types.VECTOR,
                                      doc="the centroidal momentum (dynMeasured.momenta: m·ċ first)")
        self.forceLLEG = self.add_input("forceLLEG", types.VECTOR, doc="the left ankle's wrench, sensor frame")
        self.forceRLEG = self.add_input("forceRLEG", types.VECTOR, doc="the right ankle's wrench, sensor frame")
        self.leftfoot = self.add_input("leftfoot", types.HOMO, doc="the left sole's measured pose (world)")
        self.rightfoot = self.add_input("rightfoot", types.HOMO, doc="the right sole's measured pose (world)")
        self.gain = self.add_input("gain", types.DOUBLE, default=40.0, validator=positive(f"{name}.gain (1/s)"),
                                   doc="K (1/s): the estimate follows the force with a time constant 1/K")
        self.force = self.add_output("force", types.VECTOR, self._force,
                                     (self.momenta, self.forceLLEG, self.forceRLEG, self.leftfoot, self.rightfoot,
                                      self.gain), always=True,
                                     doc="the external force's estimate (3, world), N")
        self._t: int | None = None
        self._p0 = np.zeros(3)
        self._integral = np.zeros(3)
        self._estimate = np.zeros(3)
        self._weight = self.mass * GRAVITY

    def _force(self, t: int) -> np.ndarray:
        if self._t is not None and t == self._t:
            return self._estimate.copy()
        h = self.momenta(t)
        if h.size < 3:
            raise ArgError(f"{self.name}.momenta must start with the linear momentum (3), got a vector of size "
                           f"{h.size}")
        p = h[:3]
        n = self.name
        left, right = check_homo(self.leftfoot(t), f"{n}.leftfoot"), check_homo(self.rightfoot(t), f"{n}.rightfoot")
        floor = left[:3, :3] @ check_size(self.forceLLEG(t), 6, f"{n}.forceLLEG")[:3]
        floor += right[:3, :3] @ check_size(self.forceRLEG(t), 6, f"{n}.forceRLEG")[:3]
        if self._t is None or t != self._t + 1:  # a start or a gap in time: the balance starts again here
            self._p0[:] = p
            self._integral[:] = 0.0
            self._estimate[:] = 0.0
        else:
            # (on plain floats, the numpy expressions' operations in their order: the same bits, fewer calls)
            dt = self.pool.session.control_period
            k = self.gain(t)
            f, w, est, i0, p0, pp = floor.tolist(), self._weight.tolist(), self._estimate.tolist(), \
                self._integral.tolist(), self._p0.tolist(), p.tolist()
            integral = [i0[j] + (f[j] + w[j] + est[j]) * dt for j in range(3)]
            est = [(pp[j] - p0[j] - integral[j]) * k for j in range(3)]
            self._integral[:] = integral
            self._estimate[:] = est
            if not (math.isfinite(est[0]) and math.isfinite(est[1]) and math.isfinite(est[2])):
                self._t = None
                raise ArgError(f"{self.name}: the estimate is not finite (a momentum or a wrench with nan/inf)")
        self._t = t
        return self._estimate.copy()
