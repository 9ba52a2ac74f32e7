"""The plugin file names of the 2010 libraries, as `loadPlugin` / the `loadPlugins` list files give them
(`lib/plugin/<name>.so`): each names the built-in library. From the plugin lists of sot-core's, sot-dynamic's,
sot-pattern-generator's and dynamic-graph's CMake files of 2010-2011 and sot-openhrp-scripts' plugin.txt."""

from __future__ import annotations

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
    # sot-core's FIR filter, sot-pattern-generator's sotNextStepOpenHRP.cpp)
    "sotShellFunctions", "sotFIRFilter", "sotNextStepOpenHRP",
})

# The laboratory's own plugins of the HRP-2 experiments (sot-openhrp-scripts' taskLearning): not libraries of the
# Stack of Tasks and not in sotshell. Loading one is accepted with a note; their classes stay unknown.
LAB_PLUGINS_2010 = frozenset({"repro-constraints", "task-learning", "HumanoidRobotSCD", "motion"})
#: Their classes, met in the sessions: `new` of one is accepted with the same note, and makes no entity.
LAB_CLASSES_2010 = frozenset({"ReproConstraints"})
