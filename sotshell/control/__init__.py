"""Control: the solver (prioritised inverse kinematics, paper eq. 8), the stacked rows, tasks, the stack
of tasks, features and the force-based control of paper IV (eq. 11-14)."""
