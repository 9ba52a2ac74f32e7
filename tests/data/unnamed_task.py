"""A task type as a new one is written: no `class_name` of its own (its name is its registration's)."""

from sotshell.control.task import Task


class CappedTask(Task):
    """ė* = −min(λ, 1)·e: a gain capped at 1."""

    def law(self, t):
        return -min(self.controlGain.value, 1.0), None
