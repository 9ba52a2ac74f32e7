# ruff: noqa  (a script of the original project, kept as it is)
# sot-talos's tests/appli.py (BSD-2-Clause, CNRS; stack-of-tasks/sot-talos), run in the session after
# prologue_talos.py (`robot`, what roscontrol-sot's prologue gives it: sotshell prologue_talos.py appli_talos.py),
# then the lines sot-talos's tests/test.py sends it. Changed (marked "sotshell:"): the ROS publisher of the
# state is left out (no ROS here).
from dynamic_graph import plug
# from dynamic_graph.ros import RosPublish  # sotshell: no ROS here
from dynamic_graph.sot.core.matrix_util import matrixToTuple
from dynamic_graph.sot.core.meta_tasks_kine import (
    MetaTaskKine6d,
    MetaTaskKineCom,
    gotoNd,
)
from dynamic_graph.sot.core.sot import SOT
from numpy import eye

taskRH = MetaTaskKine6d(
    "rh", robot.dynamic, "rh", robot.OperationalPointsMap["right-wrist"]
)
handMgrip = eye(4)
handMgrip[0:3, 3] = (0.1, 0, 0)
taskRH.opmodif = matrixToTuple(handMgrip)
taskRH.feature.frame("desired")
# --- STATIC COM (if not walking)
taskCom = MetaTaskKineCom(robot.dynamic)
robot.dynamic.com.recompute(0)
taskCom.featureDes.errorIN.value = robot.dynamic.com.value
taskCom.task.controlGain.value = 10

# --- CONTACTS
# define contactLF and contactRF
contactLF = MetaTaskKine6d(
    "contactLF", robot.dynamic, "LF", robot.OperationalPointsMap["left-ankle"]
)
contactLF.feature.frame("desired")
contactLF.gain.setConstant(10)
contactLF.keep()

contactRF = MetaTaskKine6d(
    "contactRF", robot.dynamic, "RF", robot.OperationalPointsMap["right-ankle"]
)
contactRF.feature.frame("desired")
contactRF.gain.setConstant(10)
contactRF.keep()

sot = SOT("sot")
sot.setSize(robot.dynamic.getDimension())
plug(sot.control, robot.device.control)

# sotshell: no ROS here (the state's publisher left out)
# ros_publish_state = RosPublish("ros_publish_state")
# ros_publish_state.add("vector", "state", "/sot_control/state")
# plug(robot.device.state, ros_publish_state.state)
# robot.device.after.addDownsampledSignal("ros_publish_state.trigger", 100)

# target = (0.5,-0.2,1.0)

# addRobotViewer(robot, small=False)
# robot.viewer.updateElementConfig('zmp',target+(0,0,0))

# gotoNd(taskRH,target,'111',(4.9,0.9,0.01,0.9))
sot.push(contactRF.task.name)
sot.push(contactLF.task.name)
sot.push(taskCom.task.name)
robot.device.control.recompute(0)

# tests/test.py, once the graph runs: the hand to its target
target = (0.5, -0.2, 1.0)
gotoNd(taskRH, target, "111", (4.9, 0.9, 0.01, 0.9))
sot.push(taskRH.task.name)
