"""Faults thrown at a running loop (the kinematic RobotSimu and the MuJoCo Device): each is refused at the
command (located, the graph as it was) or held inside the tick (the robot stays, the failing signal named,
recovery by itself once fixed). Either way the loop keeps ticking and the state stays finite."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

from sotshell import Interpreter, SotError

DEMOS = Path(__file__).resolve().parents[1] / "demos"

HAND = """
dyn.createOpPoint lh left_hand
new Compose<RPY+T> lhOffset
set lhOffset.in1 [3](0,0,0)
set lhOffset.in2 [3](0.05,0,0.05)
new Multiply<matrixHomo> lhTarget
plug lhOffset.out lhTarget.in1
copy dyn.lh lhTarget.in2
new FeaturePoint6d featureLh
plug dyn.lh featureLh.position
plug dyn.Jlh featureLh.Jq
set featureLh.selec 000111
new FeaturePoint6d featureLhDes
plug lhTarget.out featureLhDes.position
set featureLh.sdes featureLhDes
new Task taskLh
taskLh.add featureLh
sot.push taskLh
new FeaturePoint6d featureRef
plug dyn.lh featureRef.position
plug dyn.Jlh featureRef.Jq
set featureRef.selec 000111
copy dyn.lh featureRef.reference
new Task taskRef
taskRef.add featureRef
sot.push taskRef
new VectorConstant vc
vc.resize 3
"""

NAN38 = "[38](" + ",".join(["nan"] + ["0"] * 37) + ")"
#: Each command is refused while the loop runs (the message it must contain).
REFUSED = [
    ("set taskCom.controlGain nan", "gain between"),
    ("set taskCom.controlGain inf", "gain between"),
    ("set taskCom.controlGain 1e300", "gain between"),
    ("set taskCom.controlGain -1e300", "gain between"),  # (a negative gain is legal: a force task's -1)
    ("set taskCom.damping -1", "damping between"),
    ("set sot.damping nan", "damping between"),
    ("set sot.damping -1", "damping between"),
    (f"set sot.q0 {NAN38}", "finite"),
    ("set sot.q0 [3](0,0,0)", "size"),
    ("set featureRef.reference [4,4]((1,0,0,nan),(0,1,0,0),(0,0,1,1),(0,0,0,1))", "taskRef"),
    ("set lhOffset.in2 [3](nan,0,0)", "NaN or inf"),
    ("set featureComDes.errorIN [3](nan,0,0.8)", "NaN or inf"),
    ("set featureComDes.errorIN [2](1,2)", "refused while OpenHRP runs"),
    ("set OpenHRP.state [3](1,2,3)", "refused while OpenHRP runs"),
    ("set featureCom.jacobianIN [3,2]((1,0),(0,1),(0,0))", "refused while OpenHRP runs"),
    ("sot.nbJoints 5", "refused while OpenHRP runs"),
    ("sot.nbJoints 99999999999999999999", "integer too large"),
    ("vc.resize 1000000000", "expected an integer <="),
    ("unplug OpenHRP.control", "unplugged"),
    ("destroy dyn", "computed from 'dyn'"),
    ("destroy sot", "computed from 'sot'"),
    ("plug sot.control featureLh.errordotIN", "refused while OpenHRP runs"),
    ("OpenHRP.timestep 1e10", "period between"),
    ("OpenHRP.timestep nan", "period between"),
]


def graph_of(it: Interpreter) -> list:
    """What a command could change: every input's source and constant, outputs' constants, the stack."""
    out = []
    for e in it.pool.entities.values():
        for s in e.signals.values():
            src = getattr(s, "source", None)
            v = s.value if (s.is_input and src is None) or getattr(s, "_constant", False) else None
            out.append((s.fullname, src.fullname if src is not None else None,
                        repr(np.asarray(v).tolist()) if isinstance(v, np.ndarray) else repr(v)))
        out.append((e.name, repr([t.name for t in getattr(e, "stack", [])]), repr(getattr(e, "nb_joints", None))))
    return out


def loop_shell(robot_class: str) -> tuple[Interpreter, list[str], list[str]]:
    warnings: list[str] = []
    printed: list[str] = []
    it = Interpreter(robot="talos", sink=printed.append)
    it.pool.warn = warnings.append
    text = (DEMOS / "stand.sot").read_text()
    graph = text[text.index("new Device OpenHRP"): text.index("OpenHRP.play")]
    it.execute(graph.replace("new Device OpenHRP", f"new {robot_class} OpenHRP") + HAND, "t.sot")
    it.execute("OpenHRP.play 2\nOpenHRP.start")
    return it, warnings, printed


def wait_ticks(it: Interpreter, n: int) -> None:
    t0, deadline = it.pool.time, time.time() + 10
    while it.pool.time < t0 + n and time.time() < deadline:
        time.sleep(0.005)
    assert it.pool.time >= t0 + n, "the loop stopped ticking"


@pytest.fixture(scope="module", params=["RobotSimu", "Device"])
def running(request):
    it, warnings, printed = loop_shell(request.param)
    yield it, warnings, printed
    it.execute("OpenHRP.stop")
    for e in list(it.pool.entities.values()):
        e.on_destroy()


@pytest.mark.parametrize("line,message", REFUSED, ids=[c for c, _ in REFUSED])
def test_a_breaking_command_is_refused_and_the_loop_goes_on(running, line, message):
    it, warnings, _ = running
    robot = it.pool.entities["OpenHRP"]
    wait_ticks(it, 2)
    with it.pool.lock:
        before = graph_of(it)
    with pytest.raises(SotError) as info:
        it.execute(line, "fault.sot")
    e = info.value
    assert e.loc is not None and e.loc.filename == "fault.sot" and e.loc.line == 1, str(e)
    assert message in e.message, e.message
    with it.pool.lock:
        assert graph_of(it) == before
    wait_ticks(it, 3)
    assert robot.running and robot.hold_reason is None and robot.last_error is None
    assert np.isfinite(it.value("OpenHRP.state")).all()
    assert not any("stopped" in w for w in warnings), warnings


def test_a_fault_inside_the_tick_is_held_named_and_recovered_from(running):
    """A periodic command (it runs inside each tick, so nothing can refuse it) feeds a nan into the CoM
    reference: the robot holds its last finite command, a warning names what failed, the loop goes on; once
    the command is removed, the loop recovers by itself."""
    it, warnings, printed = running
    robot = it.pool.entities["OpenHRP"]
    wait_ticks(it, 2)
    good = it.value("featureComDes.errorIN")
    n0 = len(warnings)
    it.execute('OpenHRP.periodicCallBefore addCmd "set featureComDes.errorIN [3](nan,0,0.8)"')
    try:
        _held(it, robot, warnings, n0)
    finally:
        it.execute("OpenHRP.periodicCallBefore clear")
    it.execute(f"set featureComDes.errorIN [3]({','.join(repr(float(x)) for x in good)})")
    wait_ticks(it, 5)
    assert robot.hold_reason is None and any("computes again" in p for p in printed)
    assert np.isfinite(it.value("OpenHRP.state")).all() and robot.running


def _held(it, robot, warnings, n0):
    wait_ticks(it, 5)
    assert robot.running and robot.hold_reason is not None
    new = warnings[n0:]
    assert len(new) == 1 and "holding the last finite command" in new[0] and "NaN" in new[0], new
    held = it.value("OpenHRP.state")
    assert np.isfinite(held).all()
    wait_ticks(it, 3)
    if type(robot).__name__ == "RobotSimu":  # held: the robot does not move
        np.testing.assert_array_equal(it.value("OpenHRP.state"), held)


def test_an_internal_error_of_an_entity_is_held_and_names_the_signal(running):
    it, warnings, printed = running
    robot = it.pool.entities["OpenHRP"]
    feature = it.pool.entities["featureRef"]
    it.execute("sot.up taskRef")  # a good command while running: accepted
    wait_ticks(it, 2)
    n0 = len(warnings)
    with it.pool.lock:  # a bug inside an entity's computation, as a plugin could have
        real = feature.error._fn
        feature.error._fn = lambda t: None.shape  # AttributeError
        feature.error.invalidate()
    try:
        wait_ticks(it, 4)
        assert robot.running and robot.hold_reason is not None
        assert "featureRef.error" in warnings[n0] and "AttributeError" in warnings[n0], warnings[n0:]
    finally:
        with it.pool.lock:
            feature.error._fn = real
            feature.error.invalidate()
    wait_ticks(it, 4)
    assert robot.hold_reason is None
    it.execute("sot.down taskRef")
    assert np.isfinite(it.value("OpenHRP.state")).all()


def test_no_non_finite_value_reaches_the_state_even_from_play():
    """A control that would overflow the state (finite, but 1e300) is refused by the tick: the state stays."""
    it = Interpreter(robot="talos")
    it.execute("new RobotSimu OpenHRP\nnew VectorConstant u\nu.resize 38\nplug u.out OpenHRP.control")
    it.pool.entities["u"].out.publish(np.full(38, 1e300), 0)
    s0 = it.value("OpenHRP.state")
    with pytest.raises(SotError, match="nan or inf"):
        it.execute("OpenHRP.play 3")
    np.testing.assert_array_equal(it.value("OpenHRP.state"), s0)
    assert it.pool.time == 0


def test_a_refused_plug_leaves_the_readers_of_both_signals_right():
    """`plug dyn.Jlh featureCom.jacobianIN` while the robot runs is refused; the rollback goes through the
    graph's own plug bookkeeping, so dyn.Jcom has its reader back and dyn.Jlh has none it did not have."""
    it, _, _ = loop_shell("RobotSimu")
    try:
        jcom, jlh = it.pool.signal("dyn.Jcom"), it.pool.signal("dyn.Jlh")
        target = it.pool.signal("featureCom.jacobianIN")
        readers_jlh = list(jlh.readers)
        assert target in jcom.readers
        with pytest.raises(SotError, match="refused while OpenHRP runs"):
            it.execute("plug dyn.Jlh featureCom.jacobianIN", "fault.sot")
        with it.pool.lock:
            assert target.source is jcom
            assert target in jcom.readers
            assert target not in jlh.readers and jlh.readers == readers_jlh
        wait_ticks(it, 3)
        # the readers drive `destroy`'s unplugging: the rolled-back input still follows dyn.Jcom
        assert np.array_equal(it.value("featureCom.jacobianIN"), it.value("dyn.Jcom"))
    finally:
        it.execute("OpenHRP.stop")
        for e in list(it.pool.entities.values()):
            e.on_destroy()
