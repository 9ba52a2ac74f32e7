"""The names of the 2010 Stack of Tasks that cut across classes, in one module: the other spellings of the
classes (`Sot`, `OpenHRP`, `DynamicHrp2_10`...), the plugin file names `loadPlugin` accepts as the built-in
library, the signals' old spellings (`sin`/`in`, `sout`/`out`, `triger`), HRP-2's state sizes and the note said
for HRP-2 hardware. Only names (no robotics): the graph's factory and plugins, the library and the robot
entities all read them here.

Where a name comes from: the plugin lists of sot-core's, sot-dynamic's, sot-pattern-generator's and
dynamic-graph's CMake files of 2010-2011 and sot-openhrp-scripts' plugin.txt; the class names of their
factories. (A class's own 2010 signal names, e.g. the pattern generator's, stay with the class.)
"""

from __future__ import annotations

# -- classes ----------------------------------------------------------------------------------------------------

#: Other spellings of the library's classes (alias -> the class's name in `sotshell/library.py`): the later
#: ones, the C++ type names, the HRP-2 variants of the stack and the robot.
CLASS_ALIASES: dict[str, str] = {
    "Selec_of_vector": "Selec<vector>",
    "Sot": "SOT",
    "SotQr": "SOT",
    "DynamicHrp2": "Dynamic",
    "Dynamic_hrp2": "Dynamic",
    "OpenHRP": "Device",
    "StepTimeLine": "TimeLine",
    # the 2010 library's own classes
    "OpPointModifier": "OpPointModifior",
    "Derivator<sotVectorQuaternion>": "Derivator<VectorQuaternion>",
    "Derivator<quaternion>": "Derivator<VectorQuaternion>",
    "FIRFilter<vector,double>": "FIRFilter<Vector,double>",
    "Multiply<matrixrot>": "Multiply<matrixrotation>",
    "Inverse<matrixrot>": "Inverse<matrixrotation>",
    "GripperControlPlugin": "GripperControl",
}

#: DynamicHrp2_10-style model classes: the Dynamic of the robot file (the 2010 HRP-2 variants had their own).
HRP2_MODEL_CLASSES = ("DynamicHrp2_10", "DynamicHrp2_10_old", "Dynamic_hrp2_10", "DynamicHrp2_14")

# -- signals ----------------------------------------------------------------------------------------------------

#: The later spelling of the maths entities' signals (`sin`, `sout`) names the same signals; sot-core 2010
#: spelled `trigger` 'triger'.
SIGNAL_SPELLINGS: dict[str, str] = {"sin": "in", "sin1": "in1", "sin2": "in2", "sout": "out", "in": "sin",
                                    "in1": "sin1", "in2": "sin2", "out": "sout",
                                    "triger": "trigger", "trigger": "triger"}

# -- robots -----------------------------------------------------------------------------------------------------

#: HRP-2's state sizes (6 + 30 joints; 6 + 40 with the hands' joints) that 2010 scripts give a Dynamic
#: (`zero.resize 46`, `plug zero.out dyn2.position`): an all-zero vector of these sizes is read as the zero
#: state of the robot model, with one note (any other vector of a wrong size is still an error).
HRP2_STATE_SIZES = (36, 46)

#: What is said, with the command, of an HRP-2 hardware command or plugin that a simulation ignores.
HARDWARE_NOTE = "HRP-2 hardware: ignored in simulation"

# -- plugins ----------------------------------------------------------------------------------------------------

PLUGIN_NAMES_2010 = frozenset({
    # dynamic-graph
    "shell-functions", "shell-procedure", "tracer", "tracer-real-time", "dynamic-graph",
    # sot-core: sot, maths, tasks, features, tools, control
    "sot", "sot-qr", "sot-h", "weighted-sot", "op-point-modifier", "op-point-modifior", "binary-op", "unary-op",
    "operator", "derivator", "fir-filter", "integrator-abstract", "integrator-euler", "matrix-constant",
    "vector-constant", "vector-to-rotation", "double-constant", "gain-adaptive", "gain-adaptative",
    "gain-hyperbolic", "task", "task-pd", "task-conti", "task-unilateral", "constraint", "feature-point6d",
    "feature-point6d-relative", "feature-vector3", "feature-generic", "feature-joint-limits", "feature-1d",
    "feature-visual-point", "feature-task", "feature-line-distance", "feature-posture", "reader", "time-stamp",
    "timer", "seq-play", "sequencer", "robot-simu", "periodic-call-entity", "motion-period", "neck-limitation",
    "mailbox-vector", "kalman", "joint-limitator", "gripper-control", "com-freezer", "clamp-workspace",
    "binary-int-to-uint", "control-gr", "control-pd", "contiifstream", "sot-core", "math-small-entities",
    # sot-dynamic
    "dynamic", "dynamic-hrp2", "dynamic-hrp2_10", "dynamic-hrp2_10_old", "dynamic-hrp2_14", "angle-estimator",
    "zmpreffromcom", "zmprefFromCom", "force-compensation", "integrator-force", "integrator-force-exact",
    "integrator-force-rk4", "mass-apparent", "waist-attitude-from-sensor", "sot-dynamic",
    # sot-pattern-generator
    "pg", "next-step", "next-step-pg-sot", "pg-manager", "selector", "step-checker", "step-computer-force",
    "step-computer-joystick", "step-computer-pos", "step-observer", "step-queue", "step-time-line",
    "which-foot-upper", "exception-pg", "sot-pattern-generator", "pattern-generator",
    # sot-openhrp and the lab's plugins of the HRP-2 sessions
    "sot-openhrp", "exception-dgm", "distant-shell", "server-abstract", "server-command",
    # the 2008-2009 camel-case file names still loaded by 2010 sessions (dynamic-graph's shell functions,
    # sot-core's FIR filter and SOTH (sotSOTH.cpp), sot-pattern-generator's sotNextStepOpenHRP.cpp)
    "sotShellFunctions", "sotFIRFilter", "sotSOTH", "sotNextStepOpenHRP",
})

#: The laboratory's own plugins of the HRP-2 experiments (sot-openhrp-scripts' taskLearning): not libraries of the
# Stack of Tasks and not in sotshell. Loading one is accepted with a note; their classes stay unknown.
LAB_PLUGINS_2010 = frozenset({"repro-constraints", "task-learning", "HumanoidRobotSCD", "motion",
                              # the human-robot interaction scripts (sot-openhrp-scripts' hri_init, hri/hri)
                              "collision-detector", "lead-follow"})
#: Their classes, met in the sessions: `new` of one is accepted with the same note, and makes no entity.
LAB_CLASSES_2010 = frozenset({"ReproConstraints", "CollisionDetector", "LeadFollow", "Motion"})

#: Every plugin name that names the built-in library (`loadPlugin sot-core.so`, `lib/plugin/dynamic.so`).
LIBRARY_PLUGINS = frozenset({
    "shell-functions", "shell-procedure", "sot-core", "sot", "sot-qr", "feature-generic", "feature-point6d",
    "feature-point6d-relative", "feature-visual-point", "feature-joint-limits", "feature-posture", "feature-vector3",
    "task", "task-pd", "task-conti", "task-unilateral", "gain-adaptive", "gain-hyperbolic", "dynamic", "dynamic-hrp2",
    "dynamic-hrp2_10", "dynamic-romeo", "robot-simu", "device", "openhrp", "pattern-generator", "next-step",
    "tracer", "tracer-real-time", "matrix-constant", "vector-constant", "binary-op", "unary-op", "op-point-modifier",
    "derivator", "integrator-euler", "integrator-abstract", "selector", "math-small-entities", "sot-dynamic",
    "zmprefFromCom", "angle-estimator", "waist-attitude-from-sensor", "force-compensation", "mass-apparent",
    "constraint", "periodic-call", "periodic-call-entity", "clamp-workspace", "motion-period", "visual-point-projecter",
    "sot-pattern-generator", "stabilizer", "mujoco", "pg", "libsot-core", "libdynamic",
    # sot-pattern-generator's and sot-dynamic's estimation and on-line stepping plugins
    "exception-pg", "next-step-pg-sot", "step-queue", "step-computer", "step-computer-pos", "step-observer",
    "step-time-line", "step-checker", "pg-manager", "which-foot-upper", "zmpreffromcom", "kalman",
}) | PLUGIN_NAMES_2010
