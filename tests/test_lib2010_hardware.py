"""HRP-2 / OpenHRP commands and the small 2010 builtins: each accepted with one located note or doing what it
did; the 2010 plugin file names name the built-in library, an unknown name is still an error."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from sotshell import Interpreter, SotError
from sotshell.graph.plugin_names_2010 import PLUGIN_NAMES_2010
from sotshell.language.literals import format_vector


def test_hardware_commands_give_one_located_note_each(it: Interpreter) -> None:
    out = it.execute("new RobotSimu OpenHRP\nnew DynamicHrp2 dyn\nplug OpenHRP.state dyn.position\n"
                     "OpenHRP.withPseudoTorque 1\nOpenHRP.withPreviousControl 1\ndyn.parse\n"
                     "dyn.setFiles /a/ HRP2.wrl /b/spec.xml\nset dyn.gearRatio [3](1,2,3)\n"
                     "set dyn.inertiaRotor [2](1e-6,2e-6)\nOpenHRP.reinit from mc\nOpenHRP.refstate mc\n"
                     "OpenHRP.withPseudoTorque", "hrp2.sot")
    notes = [ln for ln in out.splitlines() if "note: HRP-2 hardware: ignored in simulation" in ln]
    assert [n.split(":")[1] for n in notes] == ["4", "5", "6", "7", "8", "9", "10", "11"]
    assert out.splitlines()[-1] == "withPseudoTorque = 1"
    assert all(n.startswith("hrp2.sot:") for n in notes)


def test_robot_hardware_signals(it: Interpreter) -> None:
    it.execute("new RobotSimu OpenHRP")
    n = it.value("OpenHRP.state").shape[0]
    assert np.allclose(it.value("OpenHRP.ptorque"), np.zeros(n))
    assert np.allclose(it.value("OpenHRP.motorcontrol"), it.value("OpenHRP.state")[6:])  # the joints
    assert np.allclose(it.value("OpenHRP.zmppreviouscontroller"), np.zeros(3))
    assert np.allclose(it.value("OpenHRP.previouscontrol"), it.value("OpenHRP.state"))
    it.execute("new GripperControl g\nplug OpenHRP.ptorque g.torqueFullIN")  # as the 2010 teleoperation did


def test_set_compute_com_is_compute_com_property(it: Interpreter) -> None:
    it.execute("new RobotSimu OpenHRP\nnew Dynamic dyn\nplug OpenHRP.state dyn.position")
    c0 = it.value("dyn.com")
    it.execute("dyn.setComputeCom 0")
    assert it.execute("dyn.getProperty ComputeCoM") == "false"
    q = it.value("OpenHRP.state").copy()  # (value gives a read-only snapshot)
    q[0] += 0.5
    it.execute(f"OpenHRP.set {format_vector(q)}")
    assert np.allclose(it.value("dyn.com"), c0)  # held while off
    it.execute("dyn.setComputeCom 1")
    assert np.isclose(it.value("dyn.com")[0], c0[0] + 0.5)
    for name in ("Zmp", "Velocity", "Acceleration", "AccelerationCoM", "Momentum", "BackwardDynamics"):
        it.execute(f"dyn.setCompute{name} 0")


def test_create_acceleration_is_j_times_qddot_at_rest(it: Interpreter) -> None:
    it.execute("new RobotSimu OpenHRP\nnew Dynamic dyn\nplug OpenHRP.state dyn.position\n"
               "dyn.createOpPoint rh arm_right_7_joint\ndyn.createAcceleration arh arm_right_7_joint")
    nv = it.value("OpenHRP.state").shape[0]
    a = np.random.default_rng(1).normal(size=nv)
    it.execute(f"set dyn.acceleration {format_vector(a)}")
    assert np.allclose(it.value("dyn.arh"), it.value("dyn.Jrh") @ a)
    with pytest.raises(SotError, match="already has a signal"):
        it.execute("dyn.createAcceleration arh 3")
    it.execute("dyn.destroyOpPoint arh")


def test_dynamic_hrp2_model_classes_are_the_robot_files_dynamic(it: Interpreter) -> None:
    for i, cls in enumerate(("DynamicHrp2_10", "DynamicHrp2", "Dynamic_hrp2_10", "DynamicHrp2_14")):
        it.execute(f"new {cls} d{i}")
        assert it.pool.get(f"d{i}").class_name == "Dynamic"


def test_debugtrace_is_accepted_with_a_note(it: Interpreter) -> None:
    out = it.execute("debugtrace open /tmp/traces.txt", "d.sot")
    assert out.startswith("d.sot:1:1: note: debugtrace")


@pytest.mark.parametrize("name", sorted(PLUGIN_NAMES_2010))
def test_every_2010_plugin_name_loads_the_builtin_library(it: Interpreter, name: str) -> None:
    it.execute(f"loadPlugin {name}.so /opt/openrobots/lib/plugin")
    assert name in it.plugins.loaded


def test_the_2010_plugin_list_file_loads(it: Interpreter, tmp_path) -> None:
    lst = tmp_path / "plugin.txt"
    lst.write_text("shell-functions.so\ntracer-real-time.so\nop-point-modifier.so\nstep-time-line.so\n"
                   "dynamic-hrp2_10.so\nwhich-foot-upper.so\n")
    it.execute(f"loadPlugins {lst}")
    assert {"tracer-real-time", "step-time-line", "dynamic-hrp2_10"} <= set(it.plugins.loaded)


def test_unknown_plugin_name_is_still_an_error(it: Interpreter) -> None:
    with pytest.raises(SotError, match="not found"):
        it.execute("loadPlugin lab-teleoperation-magic.so")


def test_frame_acceleration_uses_pinocchio_classical_terms_with_velocity(it: Interpreter) -> None:
    """With a velocity, the spatial acceleration adds the bias term: checked against Pinocchio directly."""
    it.execute("new RobotSimu OpenHRP\nnew Dynamic dyn\nplug OpenHRP.state dyn.position\n"
               "dyn.createAcceleration al leg_left_6_joint")
    nv = it.value("OpenHRP.state").shape[0]
    rng = np.random.default_rng(2)
    v, a = rng.normal(size=nv), rng.normal(size=nv)
    it.execute(f"set dyn.velocity {format_vector(v)}\nset dyn.acceleration {format_vector(a)}")
    dyn = it.pool.get("dyn")
    data = dyn.model.createData()
    pin.forwardKinematics(dyn.model, data, dyn.q, v, a)
    fid = dyn.robot.joint_id("leg_left_6_joint")
    assert np.allclose(it.value("dyn.al"), pin.getFrameAcceleration(dyn.model, data, fid, pin.LOCAL).vector)


def test_inertia_real_adds_the_rotors(it: Interpreter) -> None:
    it.execute("new RobotSimu OpenHRP\nnew Dynamic dyn\nplug OpenHRP.state dyn.position")
    nv = it.value("OpenHRP.state").shape[0]
    a = it.value("dyn.inertia")
    assert np.allclose(it.value("dyn.inertiaReal"), a)  # no motor data: the inertia itself
    g = np.zeros(nv)
    ir = np.zeros(nv)
    g[10], ir[10] = 200.0, 7e-6
    it.execute(f"set dyn.gearRatio {format_vector(g)}\nset dyn.inertiaRotor {format_vector(ir)}")
    expected = a.copy()
    expected[10, 10] += 200.0**2 * 7e-6
    assert np.allclose(it.value("dyn.inertiaReal"), expected)
    it.execute("set dyn.gearRatio [3](1,2,3)")
    with pytest.raises(SotError, match="inertiaReal"):
        it.value("dyn.inertiaReal")


def test_ptorque_is_mujocos_actuator_torque_on_the_simulated_robot(it: Interpreter) -> None:
    it.execute("new Device OpenHRP")
    nv = it.pool.get("OpenHRP").robot.nv
    it.execute(f"new VectorConstant u\nu.resize {nv}\nplug u.out OpenHRP.control\nOpenHRP.play 20")
    dev = it.pool.get("OpenHRP")
    tau = it.value("OpenHRP.ptorque")
    assert tau.shape == (nv,) and np.all(tau[:6] == 0)
    assert np.allclose(tau[6:], np.take(dev.sim.data.qfrc_actuator, dev.sim.mj.dof_index)[6:])
    knee = 6 + 3  # leg_left_4_joint: the knee carries the robot's weight
    assert abs(tau[knee]) > 1.0
    dev.on_destroy()


def test_ffvelocity_and_ffacceleration_override_the_free_flyer_entries(it: Interpreter) -> None:
    it.execute("new RobotSimu OpenHRP\nnew Dynamic dyn\nplug OpenHRP.state dyn.position\n"
               "dyn.createOpPoint rh arm_right_7_joint\ndyn.createAcceleration arh arm_right_7_joint")
    nv = it.value("OpenHRP.state").shape[0]
    a = np.zeros(nv)
    a[:6] = [0.1, 0.2, -0.3, 0.5, -0.2, 0.1]
    t0 = it.value("dyn.torques")
    it.execute(f"set dyn.ffacceleration {format_vector(a[:6])}")
    assert np.allclose(it.value("dyn.arh"), it.value("dyn.Jrh") @ a)  # as if acceleration[:6] were given
    assert not np.allclose(it.value("dyn.torques"), t0)
    it.execute("set dyn.ffvelocity [6](0,0,0,0,0,0.3)")
    assert not np.allclose(it.value("dyn.momenta"), 0)
    with pytest.raises(SotError, match="6 entries"):
        it.execute("set dyn.ffvelocity [2](1,2)")


def test_openhrp_play_without_ticks_starts_and_pause_stops(it: Interpreter) -> None:
    it.execute("new RobotSimu OpenHRP")
    n = it.value("OpenHRP.state").shape[0]
    it.execute(f"new VectorConstant u\nu.resize {n}\nplug u.out OpenHRP.control\nOpenHRP.play")
    robot = it.pool.get("OpenHRP")
    assert robot.running
    it.execute("sleep 0.1\nOpenHRP.pause")
    assert not robot.running and it.pool.time > 0


def test_2010_shell_functions_synchro_beep_completion(it: Interpreter, tmp_path) -> None:
    it.execute("new RobotSimu OpenHRP\nnew Dynamic dyn")
    assert "note: synchro dyn.com 10" in it.execute("synchro dyn.com 10", "s.sot")
    assert it.execute("beep").endswith("Beep!")
    f = tmp_path / "completion.txt"
    it.execute(f"completion {f}")
    names = f.read_text().split()
    assert "dyn.com" in names and "OpenHRP.play" in names and "dyn" in names
    with pytest.raises(SotError, match="does not exist"):
        it.execute("synchro nosuch.sig")


def test_lab_plugins_are_accepted_with_a_note_their_classes_stay_unknown(it: Interpreter) -> None:
    out = it.execute("loadPlugin task-learning.so /opt/lib/plugin", "lab.sot")
    assert out.startswith("lab.sot:1:1: note: HRP-2 hardware: ignored in simulation (plugin 'task-learning'")
    with pytest.raises(SotError, match="unknown entity class 'TaskLearning'"):
        it.execute("new TaskLearning tlearn")


def test_with_forces_is_accepted_by_the_kinematic_robot_too(it: Interpreter) -> None:
    it.execute("new RobotSimu OpenHRP\nOpenHRP.withForces 2 1\nOpenHRP.withForces 3 off")
    assert it.pool.get("OpenHRP").with_forces == {"forceRLEG": True, "forceLLEG": True, "forceRARM": True,
                                                   "forceLARM": False}
    it.execute("OpenHRP.withForces false")
    assert not any(it.pool.get("OpenHRP").with_forces.values())
    with pytest.raises(SotError, match="the sensor is 0") as e:
        it.execute("OpenHRP.withForces 7 1", "w.sot")
    assert str(e.value.loc).startswith("w.sot:1:")
    assert np.allclose(it.value("OpenHRP.forceRARM"), np.zeros(6))  # no contact: the signal is there, zero


def test_hrp2_state_sizes_keep_the_models_state_with_a_note(it: Interpreter) -> None:
    it.execute("new RobotSimu OpenHRP")
    before = it.value("OpenHRP.state").copy()
    hrp2 = "[46](" + ",".join(["0.1"] * 46) + ")"
    out = it.execute(f"OpenHRP.resize 46\nOpenHRP.set {hrp2}", "hrp2.sot")
    notes = [ln for ln in out.splitlines() if ": note:" in ln]
    assert [n.split(":")[1] for n in notes] == ["1", "2"]
    assert "HRP-2's state size" in notes[0] and "keeps its size" in notes[0]
    assert "keeps its posture" in notes[1]
    np.testing.assert_array_equal(it.value("OpenHRP.state"), before)
    with pytest.raises(SotError, match="the state has size 38"):
        it.execute("OpenHRP.set [5](1,2,3,4,5)")  # not HRP-2's size: still a mistake
    it.execute("OpenHRP.resize 4")  # a robot-less state of another size is still possible (plain Euler)
    assert it.value("OpenHRP.state").shape == (4,)


def test_a_dynamic_reads_hrp2s_zero_vector_as_the_zero_state(it: Interpreter) -> None:
    it.execute("new Dynamic ref\nnew VectorConstant z38\nz38.resize 38\nplug z38.out ref.position")
    out = it.execute("new Dynamic dyn2\nnew VectorConstant zero\nzero.resize 46\nplug zero.out dyn2.position\n"
                     "plug zero.out dyn2.velocity\ndyn2.createOpPoint lh left_hand\ncompute dyn2.lh\n"
                     "compute dyn2.zmp", "z.sot")
    notes = [ln for ln in out.splitlines() if "HRP-2's state" in ln]
    assert len(notes) == 2 and "dyn2.position" in notes[0] and "dyn2.velocity" in notes[1]  # once per input
    assert "z.sot:" in notes[0]
    np.testing.assert_allclose(it.value("dyn2.com"), it.value("ref.com"))
    it.execute("zero.fill 0.5")  # not zero: HRP-2's posture cannot be read on another robot
    with pytest.raises(SotError, match="dyn2.position must be a vector of size 38"):
        it.execute("compute dyn2.com")


def test_hrp2_nb_joints_and_a_repeated_op_point_are_notes(it: Interpreter) -> None:
    out = it.execute("new SOT sot\nsot.nbJoints 36\nnew Dynamic dyn2\ndyn2.createOpPoint 0 22\n"
                     "dyn2.createOpPoint 0 22", "n.sot")
    notes = [ln for ln in out.splitlines() if ": note:" in ln]
    assert notes[0].startswith("n.sot:2:") and "HRP-2's size" in notes[0]
    assert notes[1].startswith("n.sot:5:") and "exists already" in notes[1]
    assert it.pool.get("sot").nb_joints is None  # the stack's size still comes from its tasks (38 on Talos)
    it.execute("sot.nbJoints 12")  # any other size is the script's choice
    assert it.pool.get("sot").nb_joints == 12
    with pytest.raises(SotError, match="already has a signal '0'"):
        it.execute("dyn2.createOpPoint 0 left_hand")  # the same name on another joint is still refused


def test_kalman_2010_spellings_and_constant_acceleration_model_track_a_ramp(it: Interpreter) -> None:
    # a measure moving at constant speed; the 2010 set-up reads the measure's current value
    it.execute("new RobotSimu OpenHRP\nnew VectorConstant z\nz.resize 2\nnew Kalman kf\nplug z.out kf.Ymes\n"
               "compute z.out\nkf.constantAcceleration 0.0001 1000")
    f = it.value("kf.A")
    dt = 0.005
    np.testing.assert_allclose(f[:2, 2:4], dt * np.eye(2))
    np.testing.assert_allclose(f[4:, 4:], np.eye(2))  # the acceleration is kept (2010 had dt²/2 here)
    assert it.value("kf.H").shape == (2, 6) and np.allclose(it.value("kf.R"), 1e-4 * np.eye(2))
    speed = np.array([0.2, -0.1])
    for k in range(1, 401):
        it.execute(f"set z.out {format_vector(speed * k * dt)}")  # the measure of tick k
        it.pool.time = k
        x = it.value("kf.Xest", k)
    np.testing.assert_allclose(x[2:4], speed, atol=2e-3)  # the velocity is estimated
    np.testing.assert_allclose(x[:2], speed * 400 * dt, atol=1e-3)
    with pytest.raises(SotError, match="empty.y' is not plugged"):
        it.execute("new Kalman empty\nempty.constantVelocity 0.1")  # no measure yet: a located message
    with pytest.raises(SotError, match="noises must be finite"):
        it.execute("kf.constantVelocity -1")
