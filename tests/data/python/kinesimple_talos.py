# ruff: noqa  (a script in the style of the original project's, kept in its style)
# In the style of sot-dyninv's python/kinesimple.py (HRP-2, 2011), written for sotshell's Talos: the same
# graph (a kinematic RobotSimu, the 2011 Dynamic, six-dimensional tasks with an adaptive gain, the CoM as a
# FeatureGeneric, its support polygon as a TaskInequality, the joint limits as a TaskJointLimits, the
# SolverKine, a TracerRealTime), through the Python face's `dynamic_graph.sot.dyninv`. What is not the
# original's: the robot (Talos, its half-sitting posture written out below, as robotSpecific.py wrote
# HRP-2's; the op-points by its joints, where HRP-2's specificities file named them right-wrist...), the tracer's folder (a temporary one, not /tmp/), the targets (Talos's size), the loop (a plain
# function instead of ThreadInterruptibleLoop) and the flags (sot-core 4's reading: the first character is
# row 0, so the CoM's x and y are '110', where 2011's '011' read them from the end; the rows of a list of
# indices by `rows` below: 2011's toFlags took indices, sot-core 4's toFlags is Flags of booleans).
# Run by tests/test_python_scripts.py; `sotshell tests/data/python/kinesimple_talos.py` runs it too.
import tempfile

from numpy import identity

from dynamic_graph import plug
from dynamic_graph.sot.core import FeatureGeneric, Flags, GainAdaptive, RobotSimu, Task
from dynamic_graph.sot.core.meta_task_6d import MetaTask6d
from dynamic_graph.sot.dynamics import Dynamic
from dynamic_graph.sot.dyninv import SolverKine, TaskInequality, TaskJointLimits
from dynamic_graph.tracer_real_time import TracerRealTime

robotDim = 38
halfSitting = (0.0, 0.0, 1.019272, 0.0, 0.0, 0.0,  # free flyer
               0.0, 0.0, -0.411354, 0.859395, -0.448041, -0.001708,  # left leg
               0.0, 0.0, -0.411354, 0.859395, -0.448041, -0.001708,  # right leg
               0.0, 0.006761,  # chest
               0.25847, 0.173046, -0.0002, -0.525366, 0.0, 0.0, 0.1, 0.0,  # left arm, gripper
               -0.25847, -0.173046, 0.0002, -0.525366, 0.0, 0.0, 0.1, 0.0,  # right arm, gripper
               0.0, 0.0)  # head

def rows(indices):
    """The flags of these rows (2011's toFlags(indices), in sot-core 4's Flags of booleans)."""
    indices = list(indices)
    return Flags([i in indices for i in range(max(indices) + 1)])


# --- ROBOT SIMU ---------------------------------------------------------------
robot = RobotSimu("robot")
robot.resize(robotDim)
robot.set(halfSitting)
dt = 5e-3

# --- DYN ----------------------------------------------------------------------
dyn = Dynamic("dyn")
plug(robot.state, dyn.position)
dyn.velocity.value = robotDim * (0.0,)
dyn.acceleration.value = robotDim * (0.0,)
dyn.ffposition.unplug()
dyn.ffvelocity.unplug()
dyn.ffacceleration.unplug()
robot.control.unplug()


# --- Task Dyn -----------------------------------------------------------------
class MetaTaskKine6d(MetaTask6d):
    def createTask(self):
        self.task = Task("task" + self.name)

    def createGain(self):
        self.gain = GainAdaptive("gain" + self.name)
        self.gain.set(0.1, 0.1, 125e3)

    def plugEverything(self):
        self.feature.sdes.value = self.featureDes.name
        plug(self.dyn.signal(self.opPoint), self.feature.signal("position"))
        plug(self.dyn.signal("J" + self.opPoint), self.feature.signal("Jq"))
        self.task.add(self.feature.name)
        plug(self.task.error, self.gain.error)
        plug(self.gain.gain, self.task.controlGain)

    def keep(self):
        self.feature.position.recompute(self.dyn.position.time)
        self.feature.keep()


taskRH = MetaTaskKine6d("rh", dyn, "rh", "arm_right_7_joint")
taskRF = MetaTaskKine6d("rf", dyn, "rf", "leg_right_6_joint")
taskLF = MetaTaskKine6d("lf", dyn, "lf", "leg_left_6_joint")

# --- TASK COM -----------------------------------------------------------------
dyn.setProperty("ComputeCoM", "true")
featureCom = FeatureGeneric("featureCom")
featureComDes = FeatureGeneric("featureComDes")
plug(dyn.com, featureCom.errorIN)
plug(dyn.Jcom, featureCom.jacobianIN)
featureCom.sdes.value = "featureComDes"
dyn.com.recompute(0)
featureComDes.errorIN.value = dyn.com.value
taskCom = Task("taskCom")
taskCom.add("featureCom")
gCom = GainAdaptive("gCom")
plug(taskCom.error, gCom.error)
plug(gCom.gain, taskCom.controlGain)
gCom.set(1, 1, 1)

# --- TASK SUPPORT: the CoM's x and y within a box around the feet ----------------
comMin, comMax = (-0.03, -0.06, 0.0), (0.05, 0.06, 0.0)
featureSupport = FeatureGeneric("featureSupport")
plug(dyn.com, featureSupport.errorIN)
plug(dyn.Jcom, featureSupport.jacobianIN)
taskSupport = TaskInequality("taskSupport")
taskSupport.add(featureSupport.name)
taskSupport.selec.value = "110"
taskSupport.referenceInf.value = comMin
taskSupport.referenceSup.value = comMax
taskSupport.dt.value = dt

# --- TASK POSTURE ---------------------------------------------------------------
featurePosture = FeatureGeneric("featurePosture")
featurePostureDes = FeatureGeneric("featurePostureDes")
plug(dyn.position, featurePosture.errorIN)
featurePosture.sdes.value = "featurePostureDes"
featurePosture.jacobianIN.value = tuple(tuple(r) for r in identity(robotDim).tolist())
featurePostureDes.errorIN.value = dyn.position.value
taskPosture = Task("taskPosture")
taskPosture.add("featurePosture")
gPosture = GainAdaptive("gPosture")
plug(taskPosture.error, gPosture.error)
plug(gPosture.gain, taskPosture.controlGain)
gPosture.set(1, 1, 1)
featurePosture.selec.value = rows(list(range(18, 20)) + list(range(36, 38)))  # chest and head

# --- TASK JL --------------------------------------------------------------------
taskJL = TaskJointLimits("taskJL")
plug(dyn.position, taskJL.position)
plug(dyn.lowerJl, taskJL.referenceInf)
plug(dyn.upperJl, taskJL.referenceSup)
taskJL.dt.value = dt
taskJL.selec.value = rows(range(6, robotDim))

# --- SOT ------------------------------------------------------------------------
sot = SolverKine("sot")
sot.setSize(robotDim)
plug(sot.control, robot.control)


def sot_addContact(sot, metaTask):
    metaTask.keep()
    sot.push(metaTask.task.name)


# --- TRACE ----------------------------------------------------------------------
traceDir = tempfile.mkdtemp(prefix="kinesimple_") + "/"
tr = TracerRealTime("tr")
tr.setBufferSize(10485760)
tr.open(traceDir, "dyn_", ".dat")
tr.start()
robot.after.addSignal("tr.triger")
tr.add("featureCom.error", "comerror")
tr.add("dyn.com", "com")
tr.add("dyn.position", "state")
tr.add("sot.control", "")

# --- RUN ------------------------------------------------------------------------
sot_addContact(sot, taskLF)
sot_addContact(sot, taskRF)
sot.push(taskJL.name)
sot.push(taskSupport.name)
sot.push(taskCom.name)
sot.push(taskRH.task.name)
sot.push(taskPosture.name)
tr.add("taskJL.normalizedPosition", "qn")

# the right hand from where it is, its orientation kept, to a point 0.35 m forward and 0.45 m to the right
taskRH.feature.position.recompute(0)
rhTarget = taskRH.feature.position.value
rhTarget[0:3, 3] = (0.35, -0.45, 1.05)
taskRH.ref = rhTarget
taskRH.gain.setConstant(1)
comref = featureComDes.errorIN


def inc():
    robot.increment(dt)


def run(n):
    for i in range(n):
        inc()


def dump():
    tr.dump()
