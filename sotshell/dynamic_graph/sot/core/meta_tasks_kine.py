"""sot-core's `meta_tasks_kine`: the kinematic meta tasks (a `Task` each) and `gotoNd`."""

from __future__ import annotations

from typing import Any

from ._classes import cls
from .meta_task_6d import MetaTask6d
from .meta_task_posture import MetaTaskKinePosture  # noqa: F401  (found here by some scripts)
from .meta_tasks import MetaTaskCom, goto6d, gotoNd, setGain  # noqa: F401


class MetaTaskKine6d(MetaTask6d):
    """An op-point's 6-D task: `task<name>` on `feature<name>`, its gain `gain<name>`."""


class MetaTaskKineCom(MetaTaskCom):
    """The CoM task: `task<name>` on `feature<name>`."""

    def __init__(self, dyn: Any, name: str = "com") -> None:
        MetaTaskCom.__init__(self, dyn, name)
        self.task = cls("Task")("task" + name)
        self.plugTask()
