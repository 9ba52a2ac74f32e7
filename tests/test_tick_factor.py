"""One factorisation of A(q) per tick, owned by the entity that computed A (issue 20): the WSOT weighted by
`dyn.inertia` and a MassApparent of the same A share it, and two sessions share nothing."""

from __future__ import annotations

import numpy as np

from sotshell import Interpreter
from sotshell.control import weighted

GRAPH = """
new RobotSimu OpenHRP
new Dynamic dyn
plug OpenHRP.state dyn.position
dyn.createOpPoint lh left_hand
new FeaturePoint6d f
plug dyn.lh f.position
plug dyn.Jlh f.Jq
new FeaturePoint6d fd
f.initSdes fd
set fd.position [4,4]((1,0,0,0.3),(0,1,0,0.3),(0,0,1,0.9),(0,0,0,1))
new Task t
t.add f
new WSOT sot
plug dyn.inertia sot.weight
sot.push t
new MassApparent m
plug dyn.Jlh m.jacobian
plug dyn.inertia m.inertia
plug sot.control OpenHRP.control
OpenHRP.periodicCall addSignal m.massInverse
"""


def _counting(monkeypatch) -> list[int]:
    calls = [0]
    real = weighted.cholesky_upper

    def counted(W):
        calls[0] += 1
        return real(W)

    monkeypatch.setattr(weighted, "cholesky_upper", counted)
    return calls


def test_the_wsot_and_a_mass_apparent_share_one_cholesky_per_tick(monkeypatch):
    it = Interpreter(robot="talos")
    it.execute(GRAPH)
    inertia = it.pool.entities["dyn"].inertia
    values = [0]
    real = inertia._fn

    def computed(t):
        values[0] += 1
        return real(t)

    monkeypatch.setattr(inertia, "_fn", computed)
    calls = _counting(monkeypatch)
    it.execute("OpenHRP.play 5")
    # one Cholesky per value of A (the first tick's, then the periodic refresh's of each new state, which the
    # next tick's control reuses), not one per reader: the two readers read each value
    assert calls[0] == values[0] == 6
    # the shared factor is A's: J A⁻¹ Jᵀ as the inverse gives it
    A = it.value("dyn.inertia")
    J = it.value("dyn.Jlh")
    np.testing.assert_allclose(it.value("m.massInverse"), J @ np.linalg.solve(A, J.T), rtol=1e-9, atol=1e-12)


def test_two_sessions_factor_their_own_inertia(monkeypatch):
    """No process-wide cache: a second session's A (another posture) is factored for itself."""
    a, b = Interpreter(robot="talos"), Interpreter(robot="talos")
    a.execute(GRAPH)
    b.execute(GRAPH)
    b.execute("OpenHRP.set " + "[38](" + ",".join(["0"] * 2 + ["1.0"] + ["0"] * 35) + ")")
    a.execute("OpenHRP.play 1")
    b.execute("OpenHRP.play 1")
    calls = _counting(monkeypatch)
    for it in (a, b, a, b):
        it.execute("OpenHRP.play 1")
    assert calls[0] == 4  # one per tick and per session: nothing of a's is taken for b's, nor the reverse
    for it in (a, b):
        A, J = it.value("dyn.inertia"), it.value("dyn.Jlh")
        np.testing.assert_allclose(it.value("m.massInverse"), J @ np.linalg.solve(A, J.T), rtol=1e-9, atol=1e-12)
