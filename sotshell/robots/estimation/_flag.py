"""The `fromSensor` switch the 2010 estimators share: `fromSensor [true|false]` (no argument: print it),
and the later `setFromSensor` / `getFromSensor`."""

from __future__ import annotations

from ...errors import ArgError
from ...graph import Arg, Entity, command
from ...graph.commands import Bool, Word


class FromSensorFlag(Entity):
    """A base with the `fromSensor` flag; `on_flag_changed` invalidates the outputs."""

    from_sensor: bool = True

    @command("fromSensor", Arg("value", Word(), default=None),
             help="true: use the IMU attitude; false: the model only. No argument: show the flag.")
    def _from_sensor(self, value: str | None = None) -> str | None:
        if value is None:
            return f"fromSensor = {'true' if self.from_sensor else 'false'}"
        if value not in ("true", "false"):
            raise ArgError(f"{self.name}.fromSensor: expected true or false, got '{value}'")
        self._set_flag(value == "true")
        return None

    @command("setFromSensor", Arg("value", Bool()), help="Set the fromSensor flag (the later spelling).")
    def _set_from_sensor(self, value: bool) -> None:
        self._set_flag(value)

    @command("getFromSensor", help="The fromSensor flag (the later spelling).")
    def _get_from_sensor(self) -> str:
        return "true" if self.from_sensor else "false"

    def _set_flag(self, value: bool) -> None:
        self.from_sensor = value
        self.invalidate()
