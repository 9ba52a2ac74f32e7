"""The session object: what the shell hands its entities (robot, period, sinks, services), and the layering
it allows (layers import downward only; nothing below the shell imports it)."""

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


# The layers, bottom up: a package may import its own layer and the ones below it (docs/architecture.md).
ENTITY_LAYER = {"control", "maths", "robots", "walking", "tools"}
ALLOWED = {
    "language": {"errors"},
    "graph": {"errors", "language"},
    **{p: {"errors", "language", "graph"} | ENTITY_LAYER for p in ENTITY_LAYER},
}


def imported_packages(f: Path) -> set[str]:
    """The sotshell top-level packages (or modules) that file `f` imports, relative imports resolved."""
    parts = f.relative_to(PKG.parent).with_suffix("").parts
    pkg = parts[:-1] if parts[-1] != "__init__" else parts
    out = set()
    for node in ast.walk(ast.parse(f.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = list(pkg[: len(pkg) - (node.level - 1)]) + (node.module.split(".") if node.module else [])
            else:
                base = (node.module or "").split(".")
            if base[0] == "sotshell" and len(base) > 1:
                out.add(base[1])
            elif base == ["sotshell"]:
                out.update(a.name for a in node.names)
        elif isinstance(node, ast.Import):
            out.update(a.name.split(".")[1] for a in node.names if a.name.startswith("sotshell."))
    return out


@pytest.mark.parametrize("layer", sorted(ALLOWED))
def test_layers_import_downward_only(layer):
    assert (PKG / layer).is_dir()
    for f in (PKG / layer).rglob("*.py"):
        wrong = imported_packages(f) - ALLOWED[layer] - {layer}
        assert not wrong, f"{f.relative_to(PKG)} (layer {layer}) imports {sorted(wrong)}"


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
