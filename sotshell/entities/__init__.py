"""The standard entity library: maths, features, tasks, the stack, the robot model, devices, walking."""
