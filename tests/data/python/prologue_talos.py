# What sot-talos's roscontrol prologue gives a session: `robot`, the Pyrene Talos on its device.
from dynamic_graph.sot.pyrene.prologue import makeRobot

robot = makeRobot()
