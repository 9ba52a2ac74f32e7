"""ExternalForceObserver: the external force on the robot from its measured momentum and its ankles (MuJoCo)."""

from __future__ import annotations

import numpy as np
import pytest

from sotshell import Interpreter
from sotshell.errors import SotError

OBSERVER = """
new Device OpenHRP
new SOT sot
plug sot.control OpenHRP.control
new Dynamic dynMeasured
plug OpenHRP.robotState dynMeasured.position
plug OpenHRP.velocity dynMeasured.velocity
dynMeasured.createOpPoint lf left_foot
dynMeasured.createOpPoint rf right_foot
new ExternalForceObserver obs
plug dynMeasured.momenta obs.momenta
plug dynMeasured.lf obs.leftfoot
plug dynMeasured.rf obs.rightfoot
plug OpenHRP.forceLLEGmean obs.forceLLEG
plug OpenHRP.forceRLEGmean obs.forceRLEG
"""


def _estimates(robot: str, push: str, ticks: int = 200, at: int = 50) -> np.ndarray:
    """The observer's force each tick of a robot standing on its servos (an empty stack: the targets held),
    pushed by ``push`` (`OpenHRP.pushdir` arguments) at tick ``at``."""
    it = Interpreter(robot=robot)
    it.execute(OBSERVER)
    pool = it.pool
    out = []
    for k in range(ticks):
        if k == at:
            it.execute(f"OpenHRP.pushdir {push}")
        it.execute("OpenHRP.play 1")
        out.append(pool.get("obs").signal("force")(pool.time).copy())
    return np.array(out)


@pytest.mark.parametrize("robot, force", [("g1", 20.0), ("talos", 60.0)])
def test_the_push_is_read_from_the_momentum_and_the_ankles(robot, force):
    """Pushed sideways at the chest for 0.2 s, standing: the estimate follows the push within 25 ms (its time
    constant) to 3 %, and reads under 0.5 N before and after it (the ankles' mean over each tick balances the
    momentum to that; one sample per tick would not)."""
    f = _estimates(robot, f"chest {force:g} 90 0.2")
    assert np.abs(f[5:50]).max() < 0.5  # before
    during = f[50 + 15:50 + 40]  # from 75 ms into the push to its end
    assert np.allclose(during[:, 1], force, rtol=0.03)
    assert np.abs(during[:, [0, 2]]).max() < 0.03 * force
    assert np.abs(f[50 + 80:]).max() < 0.5  # 0.2 s after it


def test_a_wrong_input_is_a_located_error_and_the_observer_starts_again():
    it = Interpreter(robot="g1")
    it.execute(OBSERVER)
    it.execute("OpenHRP.play 2")
    it.value("obs.force")
    it.execute("unplug obs.momenta\nset obs.momenta [2](1,2)\nOpenHRP.play 1")
    with pytest.raises(SotError, match=r"obs\.momenta must start with the linear momentum"):
        it.execute("obs.force")
    it.execute("plug dynMeasured.momenta obs.momenta\nunplug obs.forceLLEG\nset obs.forceLLEG [3](0,0,300)\n"
               "OpenHRP.play 1")
    with pytest.raises(SotError, match=r"obs\.forceLLEG must be a vector of size 6, got one of size 3"):
        it.execute("obs.force")
    it.execute("plug OpenHRP.forceLLEGmean obs.forceLLEG\nOpenHRP.play 3")
    assert np.abs(it.value("obs.force")).max() < 0.5  # after the gap the balance starts again: nothing pushes
    with pytest.raises(SotError, match="gain"):
        it.execute("set obs.gain -1")
