"""The Python scripts of the SoT run by sotshell: sot-talos's kinetalos.py (only its URDF lines changed) on
the kinematic Talos and on MuJoCo, the same graph from Python and from .sot (the same control), and
`sotshell script.py` / `run script.py` from the command line and from a .sot script."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sotshell import Interpreter, SotError
from sotshell.dynamic_graph.runner import run_python

ROOT = Path(__file__).resolve().parents[1]
KINETALOS = ROOT / "tests" / "data" / "python" / "kinetalos.py"
TARGET = np.array([0.5, -0.2, 1.0])


@pytest.fixture(autouse=True)
def fresh_face():
    import sotshell.dynamic_graph as dg

    dg.reset()
    yield
    dg.reset()


def _kinetalos(device: str, ticks: int = 3000, settle: str = "on"):
    """kinetalos.py run as it is, then its own `runner(n)` loop (increment + display) for `ticks` ticks."""
    it = Interpreter(sink=print)
    g = run_python(it, KINETALOS, {"device": device, "settle": settle})
    feet0 = (it.value("TALOS_dynamic.LF").copy(), it.value("TALOS_dynamic.RF").copy())
    import sotshell.dynamic_graph as dg

    dg.install()  # (the runner's display: Pinocchio 2's, given under the hook)
    try:
        g["runner"](ticks)
    finally:
        dg.uninstall()
    hand = g["taskRH"].feature.position.value[:3, 3]  # the hand with its grip offset (opmodif)
    feet = (it.value("TALOS_dynamic.LF"), it.value("TALOS_dynamic.RF"))
    return it, g, hand, max(float(np.abs(a - b).max()) for a, b in zip(feet, feet0))


def test_kinetalos_on_the_kinematic_talos(capsys):
    it, g, hand, feet = _kinetalos("kinematic")
    assert np.linalg.norm(hand - TARGET) < 1e-3
    assert feet < 1e-6
    assert g["robot"].device.className == "RobotSimu"
    assert it.pool.time == 3000
    out = capsys.readouterr().out
    assert "ROS package talos_description: example-robot-data's copy" in out
    assert "runs as the session's talos (nv 38)" in out  # the 50-DoF model given, read by joint names
    # kinetalos.py's contacts hold the ankle-pitch frames (its map: 'left-ankle': 'leg_left_5_joint'): the
    # ankle roll joints below them are free, and the stack rolls the model's soles 20 mrad as it reaches
    names = it.pool.get("TALOS_device").robot.actuated_joint_names
    state = it.value("TALOS_device.state")[6:]
    for side in ("left", "right"):
        roll = state[names.index(f"leg_{side}_6_joint")]
        assert 0.01 < abs(roll) < 0.05  # (20 mrad here, from 0)


def _measured(it) -> None:
    """A second Dynamic on the simulated robot's measured configuration: its hand and its soles."""
    it.execute("new Dynamic measured\nplug TALOS_device.robotState measured.position\n"
               "measured.createOpPoint rh arm_right_7_joint\nmeasured.createOpPoint lf leg_left_sole_fix_joint\n"
               "measured.createOpPoint rf leg_right_sole_fix_joint")


GRIP = np.eye(4)
GRIP[0, 3] = 0.1  # kinetalos's handMgrip


def _measured_hand(it) -> np.ndarray:
    return (it.value("measured.rh") @ GRIP)[:3, 3]


def _soles(it) -> tuple[np.ndarray, np.ndarray]:
    return it.value("measured.lf").copy(), it.value("measured.rf").copy()


def _sole_motion(m0: np.ndarray, m: np.ndarray) -> tuple[float, float]:
    """How far a measured sole moved (m) and turned (rad) from m0."""
    import pinocchio as pin

    return float(np.linalg.norm(m[:3, 3] - m0[:3, 3])), float(np.linalg.norm(pin.log3(m0[:3, :3].T @ m[:3, :3])))


def test_kinetalos_on_mujoco_starts_from_the_robot_standing_at_rest():
    """On MuJoCo the Python face starts the script's state where the robot stands at rest on its feet (the
    device's `settle` after `set`, as a real robot's device starts from its sensors): the contact and CoM
    references kinetalos.py takes are where the simulated feet and CoM are. The state is then the
    position-controlled robot's reference: it reaches the target as on the kinematic robot, the model's
    feet still to 1e-6; the measured hand ends 2.1 mm from the target (4.5 mm from the unsettled start)."""
    it = Interpreter(sink=print)
    g = run_python(it, KINETALOS, {"device": "mujoco"})
    device = it.pool.get("TALOS_device")
    # the state at the start is the measured configuration, the clock at 0, the robot at rest
    assert it.pool.time == 0 and device.settled is not None
    assert np.array_equal(it.value("TALOS_device.robotState"), it.value("TALOS_device.state"))
    assert np.abs(it.value("TALOS_device.velocity")).max() < 1e-5
    settled = device.summary()["settle"]
    assert 1e-3 < settled["base_turned_rad"] < 5e-3  # the soles' compliance: the base tilts as it settles
    _measured(it)
    soles0 = _reach(it, g)
    assert not device.fell
    # the measured robot: its hand within 2.5 mm (2.1 here: not the 1 mm of the target; the script's contacts
    # leave the ankle-roll joints free, the stack rolls the model's soles 5.4 mrad, the robot tilts 2.5 mrad
    # on the real ones, and a tilt θ moves the hand ~θ · 1 m: the next test), its soles held
    measured = np.linalg.norm(_measured_hand(it) - TARGET)
    assert measured < 2.5e-3
    for m0, m in zip(soles0, _soles(it)):
        moved, turned = _sole_motion(m0, m)
        assert moved < 3e-4 and turned < 3e-3  # (0.09 / 0.19 mm, 1.9 / 2.3 mrad here)


def _reach(it: Interpreter, g: dict, ticks: int = 3000) -> list:
    """kinetalos.py's loop run `ticks` times under the hook: the controller's (the state's) hand at the target,
    the model's feet held to 1e-6. Returns the measured soles before the loop."""
    import sotshell.dynamic_graph as dg

    soles0 = _soles(it)
    feet0 = (it.value("TALOS_dynamic.LF").copy(), it.value("TALOS_dynamic.RF").copy())
    dg.install()
    try:
        g["runner"](ticks)
    finally:
        dg.uninstall()
    assert np.linalg.norm(g["taskRH"].feature.position.value[:3, 3] - TARGET) < 1e-3
    for a, b in zip((it.value("TALOS_dynamic.LF"), it.value("TALOS_dynamic.RF")), feet0):
        assert np.abs(a - b).max() < 1e-6
    return soles0


def test_kinetalos_on_mujoco_the_settled_start_halves_the_measured_hand_error():
    """The same script from the pose given, in the air (`--param settle=off`, the `.sot` demos' start):
    the robot settles under the controller, which integrates its state open loop from the unsettled
    pose, and the measured hand ends 4.5 mm off, twice the settled start's."""
    it, g, hand, feet = _kinetalos("mujoco", settle="off")
    assert np.linalg.norm(hand - TARGET) < 1e-3 and feet < 1e-6
    device = it.pool.get("TALOS_device")
    assert device.settled is None and "settle" not in device.summary() and not device.fell
    _measured(it)
    unsettled = np.linalg.norm(_measured_hand(it) - TARGET)
    assert 3.5e-3 < unsettled < 6e-3  # (4.5 mm)


def test_kinetalos_with_its_contacts_on_the_soles_reaches_within_1_mm_measured_from_the_settled_start(tmp_path):
    """What is left of the unchanged script's 2.1 mm: its contacts hold the ankle-pitch frames
    (leg_*_5_joint), so the stack rolls the model's soles about the free ankle-roll joints (5.4 mrad from the
    settled start on MuJoCo, 20 mrad on the kinematic robot); on the floor the soles roll 1.85 mrad into
    their contact, and the robot above them tilts 2.5 mrad from the model. With the two lines of
    its map on the ankle-roll joints (leg_*_6_joint, as sot-talos's own Talos class maps them), the
    settled start brings the measured hand within 1 mm (0.53 mm here; 2.25 mm from the pose given)."""
    text = KINETALOS.read_text()
    for side in ("left", "right"):
        line = f'"{side}-ankle": "leg_{side}_5_joint",'
        assert text.count(line) == 1
        text = text.replace(line, f'"{side}-ankle": "leg_{side}_6_joint",')
    script = tmp_path / "kinetalos_soles.py"
    script.write_text(text)
    figures = {}
    for settle in ("on", "off"):
        import sotshell.dynamic_graph as dg

        dg.reset()
        it = Interpreter(sink=print)
        g = run_python(it, script, {"device": "mujoco", "settle": settle})
        _measured(it)
        soles0 = _reach(it, g)
        assert not it.pool.get("TALOS_device").fell
        figures[settle] = (np.linalg.norm(_measured_hand(it) - TARGET),
                           [_sole_motion(m0, m) for m0, m in zip(soles0, _soles(it))])
    hand, soles = figures["on"]
    assert hand < 1e-3  # the target, on the measured robot
    for moved, turned in soles:
        assert moved < 3e-4 and turned < 1.5e-3  # (0.10 / 0.24 mm; 0.86 mrad, in yaw)
    assert figures["off"][0] > 1.5e-3  # (2.25 mm: the unsettled start's references are not where the feet are)


def test_kinetalos_on_mujoco_closed_on_the_measured_robot_brings_the_measured_hand_within_1_mm():
    """Why the measured hand of kinetalos.py on MuJoCo ends 4.5 mm away, and what brings it within 1 mm.

    The Python face builds the `.sot` demos' graph (demos/reach.sot, stand.sot: `plug OpenHRP.state
    dyn.position`, nothing in `ffposition`): the controller is open loop on its integrated state, and the
    simulated robot leans on its compliant soles (each sole tilts 2.5-3.6 mrad under the load), so its hand
    stays ~4.5 mm off (reach.sot's measured hands end 3.9 and 6.5 mm off the same way). Closing the loop on
    the measured robot (`robotState` into the Dynamic) with the contacts' references of tick 0 leaves the hand
    3.6 mm off: the soles cannot reach the pose they had before they settled, and the contacts, above the
    hand in the stack, fight the floor. With the contacts and the CoM re-taken where the robot settled, the
    measured hand converges."""
    it, g, hand, feet = _kinetalos("mujoco", ticks=500, settle="off")  # kinetalos's own open-loop reach
    robot = g["robot"]
    device, dynamic = it.pool.get("TALOS_device"), it.pool.get("TALOS_dynamic")
    # the graph of the .sot demos: the integrated state into the Dynamic, no base estimate
    assert dynamic.position.source is device.state
    assert dynamic.ffposition.source is None and dynamic.ffposition.value.size == 0
    it.execute("new Dynamic measured\nplug TALOS_device.robotState measured.position\n"
               "measured.createOpPoint rh arm_right_7_joint\nmeasured.createOpPoint lf leg_left_sole_fix_joint\n"
               "measured.createOpPoint rf leg_right_sole_fix_joint")
    grip = np.eye(4)
    grip[0, 3] = 0.1
    open_loop = np.linalg.norm((it.value("measured.rh") @ grip)[:3, 3] - TARGET)
    assert np.linalg.norm(hand - TARGET) < 1e-3 and 3e-3 < open_loop < 6e-3  # the state there, the robot not
    # closed on the measured robot, contacts and CoM re-taken on it
    import sotshell.dynamic_graph as dg

    dg.plug(robot.device.robotState, robot.dynamic.position)
    g["contactLF"].keep()
    g["contactRF"].keep()
    robot.dynamic.com.recompute(it.pool.time + 1)
    g["taskCom"].featureDes.errorIN.value = robot.dynamic.com.value
    soles0 = (it.value("measured.lf").copy(), it.value("measured.rf").copy())
    dg.install()
    try:
        g["runner"](1000)
    finally:
        dg.uninstall()
    measured = (it.value("measured.rh") @ grip)[:3, 3]
    assert np.linalg.norm(measured - TARGET) < 1e-3  # (0.1 mm here)
    # the soles held where they settled: a sole rotation θ moves the hand ~θ·1 m, so 0.5 mrad / 0.5 mm keep
    # the soles from accounting for the hand's millimetre (0.1 mrad and 0.01 mm here)
    for m0, m in zip(soles0, (it.value("measured.lf"), it.value("measured.rf"))):
        assert np.linalg.norm(m[:3, 3] - m0[:3, 3]) < 5e-4
        assert np.abs(m[:3, :3] - m0[:3, :3]).max() < 5e-4
    assert not device.fell

# -- sot-talos's appli.py after the prologue, in one session ------------------------------------------------
@pytest.mark.parametrize("device", ["kinematic", "mujoco"])
def test_appli_after_the_prologue_reaches_with_the_feet_held(device):
    it = Interpreter()
    run_python(it, KINETALOS.with_name("prologue_talos.py"), {"device": device})
    g = run_python(it, KINETALOS.with_name("appli_talos.py"))  # `robot` is the prologue's
    assert g["robot"].device.name == "PYRENE"
    assert g["robot"].device.className == ("Device" if device == "mujoco" else "RobotSimu")
    feet0 = it.value("talos_dynamic.LF").copy()
    it.execute("PYRENE.play 3000")
    assert np.linalg.norm(g["taskRH"].feature.position.value[:3, 3] - TARGET) < 1e-3
    assert np.abs(it.value("talos_dynamic.LF") - feet0).max() < 1e-6
    assert device == "kinematic" or not it.pool.get("PYRENE").fell


# -- the same graph from Python and from .sot -------------------------------------------------------------
def test_the_same_graph_from_python_and_from_sot_gives_the_same_control(capsys):
    got = {}
    for suffix in (".sot", ".py"):
        it = Interpreter()
        path = ROOT / "demos" / f"reach-kinematic{suffix}"
        if suffix == ".py":
            run_python(it, path)
        else:
            it.run_file(path)
        assert it.pool.time == 1200
        got[suffix] = (it.value("sot.control"), it.value("OpenHRP.state"), it.value("dyn.lh"))
    for a, b in zip(got[".sot"], got[".py"]):
        assert np.abs(a - b).max() <= 1e-12
    assert np.abs(got[".py"][0]).max() > 1e-6  # a control that still moves the robot: a real comparison
    assert "left hand: [0.25" in capsys.readouterr().out


# -- the command line ---------------------------------------------------------------------------------------
def _sotshell(*args: str, cwd: Path = ROOT, stdin: str | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sotshell.shell.cli", *args], text=True, capture_output=True,
                          cwd=cwd, timeout=300, input=stdin)


def test_sotshell_runs_a_python_script_and_locates_its_errors(tmp_path):
    good = tmp_path / "good.py"
    good.write_text("from dynamic_graph.sot.core import RobotSimu\nr = RobotSimu('r')\n"
                    "r.control.value = [0.0] * 38\nr.increment(0.005)\n"
                    "print('time', r.state.time, r.className)\n")
    r = _sotshell(str(good), "--param", "device=mujoco")
    assert r.returncode == 0, r.stderr
    assert "time 1 Device" in r.stdout
    bad = tmp_path / "bad.py"
    bad.write_text("from dynamic_graph.sot.core import Task\nt = Task('t')\nt.add('noFeature')\n")
    r = _sotshell(str(bad))
    assert r.returncode == 1
    assert f"{bad}:3:1: error: t.add: argument FEATURE: entity 'noFeature' does not exist" in r.stderr
    assert "Traceback" not in r.stderr
    r = _sotshell(str(good), "--param", "device=wheels")
    assert r.returncode == 1 and "device=wheels: expected one of kinematic, mujoco" in r.stderr
    r = _sotshell(str(good), "--param", "device=mujoco", "--param", "settle=maybe")
    assert r.returncode == 1 and "settle=maybe: expected on or off" in r.stderr


def test_sotshell_settles_the_mujoco_robot_after_set_and_says_so_in_the_summary(tmp_path):
    """`device.set` on MuJoCo: the robot settles on its feet (a note at the script's line, the summary's
    `settle`); `--param settle=off`: the pose given, no `settle` in the summary."""
    script = tmp_path / "stand.py"
    script.write_text("from dynamic_graph.sot.core import Device\nd = Device('d')\n"
                      "d.set(d.state.value)\nd.control.value = [0.0] * 38\nd.increment(0.005)\n")
    out = tmp_path / "on.json"
    r = _sotshell(str(script), "--param", "device=mujoco", "--summary", str(out))
    assert r.returncode == 0, r.stderr
    assert f"{script}:3:1: note: d.settle: the robot came to rest on its feet" in r.stdout + r.stderr
    import json

    settled = json.loads(out.read_text())["settle"]
    assert 0 < settled["physics_s"] < 5 and settled["base_turned_rad"] > 0
    off = tmp_path / "off.json"
    r = _sotshell(str(script), "--param", "device=mujoco", "--param", "settle=off", "--summary", str(off))
    assert r.returncode == 0, r.stderr
    assert "settle" not in (r.stdout + r.stderr) and "settle" not in json.loads(off.read_text())


def test_run_accepts_a_python_script_in_a_sot_script_and_at_the_prompt(tmp_path):
    py = tmp_path / "make.py"
    py.write_text("from dynamic_graph.sot.core import VectorConstant\nVectorConstant('v').sout.value = (1, 2)\n")
    sot = tmp_path / "main.sot"
    sot.write_text("run make.py\nv.sout\n")
    r = _sotshell(str(sot))
    assert r.returncode == 0, r.stderr
    assert "[2](1,2)" in r.stdout
    r = _sotshell(stdin=f"run {py}\nv.sout\n")
    assert "[2](1,2)" in r.stdout
    with pytest.raises(SotError):
        run_python(Interpreter(), tmp_path / "missing.py")


def test_the_python_face_benchmark_runs():
    sys.path.insert(0, str(ROOT))
    from benchmarks import bench_python_face

    res = bench_python_face.run(quick=True)
    assert set(res["tick_us_median"]) == {"sot", "sot_again", "python", "python_increment"}
    assert 0.5 < res["python_over_sot"] < 2.0  # (the 5 % target is the benchmark's, on a quiet machine)


def test_check_reads_a_python_script_as_python(tmp_path):
    r = _sotshell("--check", str(KINETALOS), str(ROOT / "demos" / "reach-kinematic.py"))
    assert r.returncode == 0, r.stderr
    bad = tmp_path / "bad.py"
    bad.write_text("from dynamic_graph.sot.core import SOT, SmoothReach\nimport dynamic_graph.sot.nothing\n")
    r = _sotshell("--check", str(bad))
    assert r.returncode == 1
    assert f"{bad}:1:1: error: ImportError: sotshell has no entity class 'SmoothReach'" in r.stderr
    assert f"{bad}:2:1: error: ImportError: No module named 'dynamic_graph.sot.nothing'" in r.stderr
    bad.write_text("x = (\n")
    r = _sotshell("--check", str(bad))
    assert r.returncode == 1 and f"{bad}:1:5: error: SyntaxError: '(' was never closed" in r.stderr


# -- sot-dyninv's kinesimple.py, on Talos: the HQP from Python --------------------------------------------
KINESIMPLE = ROOT / "tests" / "data" / "python" / "kinesimple_talos.py"


def test_kinesimple_style_script_holds_the_joint_limits_and_the_support_box_and_reaches():
    """A script in the style of sot-dyninv's kinesimple.py (TaskJointLimits, TaskInequality on the CoM,
    SolverKine, GainAdaptive.set(0.1, 0.1, 125e3), TracerRealTime) from `dynamic_graph.sot.dyninv`: the
    hand reaches its target; the CoM, pulled out of its support box by the task below, stops on the box's
    sides; a far target brings joints onto their limits, which hold; the feet stay."""
    it = Interpreter(sink=print)
    g = run_python(it, KINESIMPLE, {})
    assert it.pool.get("sot").class_name == "SolverKine"
    assert type(g["taskJL"]).__name__ == "TaskJointLimits" and type(g["taskSupport"]).__name__ == "TaskInequality"
    robot = it.pool.get("robot").robot
    lower, upper = robot.lower_limits_state, robot.upper_limits_state
    feet0 = (it.value("dyn.lf").copy(), it.value("dyn.rf").copy())
    import sotshell.dynamic_graph as dg

    def run(n: int) -> float:
        """n ticks; the furthest any joint went beyond a limit (rad; negative: inside them all)."""
        worst = -np.inf
        for _ in range(n):
            g["inc"]()
            s = it.value("robot.state")[6:]
            worst = max(worst, float(np.max(np.maximum(lower[6:] - s, s - upper[6:]))))
        return worst

    def feet() -> float:
        return max(float(np.abs(it.value(f"dyn.{f}") - f0).max()) for f, f0 in zip(("lf", "rf"), feet0))

    def hand_error(target) -> tuple[float, float]:
        m = g["taskRH"].feature.position.value
        return float(np.linalg.norm(m[:3, 3] - target[:3, 3])), float(np.abs(m[:3, :3] - target[:3, :3]).max())

    dg.install()
    try:
        # the script's own reach: 0.35 m forward, 0.45 m to the right, its orientation kept
        assert run(1200) < 1e-6
        pos, rot = hand_error(g["rhTarget"])
        assert pos < 1e-3 and rot < 1e-3  # (0.18 mm)
        assert feet() < 2e-4  # (the contacts' gain 0.1 of kinesimple: 3e-5 here)
        # the CoM pulled out of the support box (0.05, 0.06 m) by the CoM task, below the box's inequality
        g["comref"].value = (0.12, -0.12, 0.87)
        assert run(1000) < 1e-6
        com = it.value("dyn.com")
        assert abs(com[0] - 0.05) < 1e-4 and abs(com[1] + 0.06) < 1e-4  # on the box's sides, not beyond
        assert abs(com[2] - 0.87) < 1e-3  # z, not bounded, where the task wants it
        # a far target: joints on their limits (held there), the hand reaching it all the same
        far = g["rhTarget"].copy()
        far[:3, 3] = (0.45, -0.6, 1.2)
        g["taskRH"].ref = far
        assert run(1500) < 1e-6
        s = it.value("robot.state")
        at_limit = [robot.actuated_joint_names[i] for i in np.where(np.minimum(s - lower, upper - s)[6:] < 1e-6)[0]]
        assert "leg_left_1_joint" in at_limit
        assert hand_error(far)[0] < 1e-3 and feet() < 2e-4
        assert np.linalg.norm(it.value("dyn.com")[:2] - (0.05, -0.06)) < 1e-4
    finally:
        dg.uninstall()
    # the real-time tracer's buffers, written by its dump
    g["dump"]()
    names = sorted(p.name for p in Path(g["traceDir"]).iterdir())
    assert names == ["dyn_com.dat", "dyn_comerror.dat", "dyn_qn.dat", "dyn_sot-control.dat", "dyn_state.dat"]
    assert len((Path(g["traceDir"]) / "dyn_com.dat").read_text().splitlines()) >= 3700
