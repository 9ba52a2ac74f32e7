"""The session object: what the shell hands its entities (robot, period, sinks, services), and the layering
it allows (nothing under graph/ or entities/ imports the shell)."""

import ast
from pathlib import Path

import pytest

from sotshell import Interpreter, SotError

PKG = Path(__file__).resolve().parents[1] / "sotshell"


def test_services_and_after_tick_listeners_hear_every_tick():
    it = Interpreter()
    heard: list[int] = []

    class Service:
        closed = False

        def after_tick(self, t: int) -> None:
            heard.append(t)

        def close(self) -> None:
            Service.closed = True

    it.session.add_service("probe", Service())
    also: list[int] = []
    it.session.add_after_tick(also.append)
    it.execute("new RobotSimu OpenHRP\nset OpenHRP.control [38](" + ",".join(["0"] * 38) + ")\nOpenHRP.play 3")
    assert also == [1, 2, 3] and heard == [1, 2, 3]
    assert it.session.service("probe").__class__ is Service
    with pytest.raises(ValueError):
        it.session.add_service("probe", Service())
    it.session.close()
    assert Service.closed


def test_the_control_period_is_the_robots_timestep():
    it = Interpreter()
    it.execute("new RobotSimu OpenHRP\nOpenHRP.timestep 0.002")
    assert it.session.control_period == 0.002


def test_periodic_commands_reach_the_robot_as_a_callback():
    it = Interpreter()
    it.execute("new RobotSimu OpenHRP\nset OpenHRP.control [38](" + ",".join(["0"] * 38) + ")\n"
               "new VectorConstant v\nv.set [1](0)\n"
               "OpenHRP.periodicCall addCmd \"v.set [1](7)\"\nOpenHRP.inc")
    assert it.value("v.out")[0] == 7
    it.execute("OpenHRP.periodicCall clear\nOpenHRP.periodicCall addCmd \"nosuch.thing\"")
    with pytest.raises(SotError, match="periodic command 'nosuch.thing'"):
        it.execute("OpenHRP.inc")


@pytest.mark.parametrize("layer", ["graph", "entities", "language", "robot", "sim", "walking"])
def test_lower_layers_do_not_import_the_shell(layer):
    for f in (PKG / layer).rglob("*.py"):
        tree = ast.parse(f.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                mod = node.module or ""
                assert "shell" not in mod.split("."), f"{f}: imports {mod}"
            elif isinstance(node, ast.Import):
                for a in node.names:
                    assert not a.name.startswith("sotshell.shell"), f"{f}: imports {a.name}"


def test_sub_commands_are_declared_like_commands():
    it = Interpreter()
    it.execute("new RobotSimu OpenHRP")
    with pytest.raises(SotError, match=r"OpenHRP.periodicCall has no sub-command 'addSignl' \(did you mean "
                                       r"'addSignal'\?\)") as e:
        it.execute("OpenHRP.periodicCall addSignl dyn.com")
    assert e.value.loc.column == 22  # located at the sub-command's word
    with pytest.raises(SotError, match=r"OpenHRP.periodicCall addSignal takes 1 argument, got 0"):
        it.execute("OpenHRP.periodicCall addSignal")
    with pytest.raises(SotError, match=r"too many arguments"):
        it.execute("OpenHRP.periodicCall clear now")
    text = it.execute("OpenHRP.help periodicCall")
    assert "addSignal SIGNAL" in text and "rmCmd COMMAND..." in text
    assert it.complete("OpenHRP.periodicCall add") == ["addSignal", "addCmd"]
