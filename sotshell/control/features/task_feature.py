"""`FeatureTask` (sot-core, 2010): a task used as a feature of another task (its error and jacobian).

    new FeatureTask fromHand
    fromHand.task taskLH                 # errorIN <- taskLH.error, jacobianIN <- taskLH.jacobian
    new Task taskBoth
    taskBoth.add fromHand

A `FeatureGeneric` (its `errorIN`, `jacobianIN`, `selec`, `sdes`) whose two inputs are plugged from a task.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ...graph import Arg, Entity, command
from ...graph.commands import EntityArg
from .generic import FeatureGeneric

if TYPE_CHECKING:
    from ...graph.pool import Pool


class FeatureTask(FeatureGeneric):
    """e = the task's error, J = the task's jacobian (a FeatureGeneric plugged from a task)."""

    class_name = "FeatureTask"
    doc = "a feature from a task: task TASK plugs its error and jacobian into errorIN and jacobianIN"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.from_task: Entity | None = None

    @command("task", Arg("task", EntityArg("task")), help="The task whose error and jacobian this feature is.")
    def set_task(self, task: Entity) -> None:
        self.errorIN.plug(task.signals["error"])
        self.jacobianIN.plug(task.signals["jacobian"])
        self.from_task = task

    def display(self) -> str:
        return super().display() + (f"\n  from task {self.from_task.name}" if self.from_task else "")
