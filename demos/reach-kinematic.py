# demos/reach-kinematic.sot written with dynamic-graph-python's API: the same graph, the same control.
#   sotshell demos/reach-kinematic.py                       (also --robot g1)
# The feet stay where they are, the CoM over the feet, the left hand visits three targets (2 s each).
# tests/test_python_scripts.py checks that this script and the .sot give the same control to 1e-12.

import numpy as np

from dynamic_graph import plug
from dynamic_graph.sot.core import SOT, FeatureGeneric, FeaturePoint6d, FeaturePosture, Flags, GainAdaptive, Task
from dynamic_graph.sot.core.robot_simu import RobotSimu
from dynamic_graph.sot.dynamic_pinocchio import DynamicPinocchio

robot = RobotSimu("OpenHRP")
dyn = DynamicPinocchio("dyn")
plug(robot.state, dyn.position)
dyn.createOpPoint("lf", "left_foot")
dyn.createOpPoint("rf", "right_foot")
dyn.createOpPoint("lh", "left_hand")


def hold_foot(pose, jacobian, name):
    """A foot held where it is: a 6-D feature whose desired pose is the current one, in a stiff task."""
    feature = FeaturePoint6d("feature" + name)
    plug(pose, feature.position)
    plug(jacobian, feature.Jq)
    desired = FeaturePoint6d("feature" + name + "Des")
    feature.initSdes(desired.name)
    task = Task("task" + name)
    task.add(feature.name)
    task.controlGain.value = 200
    return task


taskLf = hold_foot(dyn.lf, dyn.Jlf, "Lf")
taskRf = hold_foot(dyn.rf, dyn.Jrf, "Rf")

# The CoM over the middle of the feet (x, y): in Python a flags string's first character is row 0.
featureCom = FeatureGeneric("featureCom")
plug(dyn.com, featureCom.errorIN)
plug(dyn.Jcom, featureCom.jacobianIN)
featureComDes = FeatureGeneric("featureComDes")
featureComDes.errorIN.value = dyn.com.value
featureCom.setReference(featureComDes.name)
featureCom.selec.value = Flags("110")
taskCom = Task("taskCom")
taskCom.add(featureCom.name)
taskCom.controlGain.value = 10

# The left hand: position only, with an adaptive gain.
featureLH = FeaturePoint6d("featureLH")
plug(dyn.lh, featureLH.position)
plug(dyn.Jlh, featureLH.Jq)
featureLH.selec.value = Flags("111000")
taskLH = Task("taskLH")
taskLH.add(featureLH.name)
gainLH = GainAdaptive("gainLH")
gainLH.set(6, 1.5, 30)
plug(taskLH.error, gainLH.error)
plug(gainLH.gain, taskLH.controlGain)

featurePosture = FeaturePosture("featurePosture")
plug(robot.state, featurePosture.state)
featurePosture.posture.value = robot.state.value
taskPosture = Task("taskPosture")
taskPosture.add(featurePosture.name)
taskPosture.controlGain.value = 0.5

sot = SOT("sot")
for task in (taskLf, taskRf, taskCom, taskLH, taskPosture):
    sot.push(task.name)
plug(sot.control, robot.control)


def reach(target):
    pose = np.eye(4)
    pose[:3, 3] = target
    featureLH.reference.value = pose
    robot.play(400)
    print("left hand:", np.round(dyn.lh.value[:3, 3], 4))


reach((0.35, 0.30, 0.95))
reach((0.30, 0.15, 1.15))
reach((0.25, 0.45, 0.70))
print("feet:", np.round(dyn.lf.value[:3, 3], 6), np.round(dyn.rf.value[:3, 3], 6))
