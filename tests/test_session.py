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
    # (native: the compiled kernels' builder and loader, a leaf over disk_cache: the graph's pull loop is one)
    "graph": {"errors", "language", "native"},
    # (disk_cache: where the compiled MuJoCo models and kernels are kept, a leaf)
    **{p: {"errors", "disk_cache", "native", "language", "graph"} | ENTITY_LAYER for p in ENTITY_LAYER},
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


# The whole picture, bottom up (docs/architecture.md): each top-level package or module of sotshell sits in one
# layer and imports only its own layer and those below; the command line (`sotshell/cli.py`) sits above all.
LAYERS: list[set[str]] = [
    {"errors", "hosts", "blas", "disk_cache", "native"},  # leaves: the located errors, the loopback test, the BLAS
    # policy, the disk cache's directory, the compiled kernels' builder (over disk_cache)
    {"language"},
    {"graph"},
    ENTITY_LAYER,
    {"library"},  # the class registry (names the entity modules as strings, imported when a class is used)
    {"shell"},
    {"remote", "web", "sweep", "dynamic_graph"},  # the services of a session, and the Python face (docs/python.md)
    {"cli"},  # the entry point
]
#: The package's own `__init__` re-exports the Interpreter (lazily) and the errors.
PACKAGE_INIT = {"errors", "shell"}


def _layer_of(name: str) -> int:
    return next(i for i, group in enumerate(LAYERS) if name in group)


def test_every_package_sits_in_a_layer():
    names = {p.stem for p in PKG.iterdir() if (p.suffix == ".py" and p.stem != "__init__")
             or (p.is_dir() and (p / "__init__.py").is_file())}
    placed = set().union(*LAYERS)
    assert names <= placed, sorted(names - placed)


def test_every_layer_imports_downward_only():
    for f in PKG.rglob("*.py"):
        rel = f.relative_to(PKG)
        if rel == Path("__init__.py"):
            used = {m.split(".")[1] for m in module_imports(f, _modules())}
            assert used <= PACKAGE_INIT, f"sotshell/__init__.py imports {sorted(used - PACKAGE_INIT)}"
            continue
        name = rel.parts[0].removesuffix(".py")
        if rel == Path("shell", "cli.py"):  # the old module path of the command line: it only forwards to it
            continue
        layer = _layer_of(name)
        imported = imported_packages(f) - {"__version__"}
        wrong = sorted(p for p in imported if p != name and _layer_of(p) > layer)
        assert not wrong, f"{rel} (layer {sorted(LAYERS[layer])}) imports {wrong}, above it"


#: Import circles allowed to remain outside the graph's kernel: none (the robot entity and its tick loop, the
#: Device and its run figures, the pattern generator and its 2010 base class were the last ones).
PENDING_CIRCLES: list[set[str]] = []
#: The graph's kernel: Signal, Entity, Pool, commands and types know one another (dynamic-graph's core).
KERNEL = {f"sotshell.graph.{m}" for m in ("commands", "entity", "pool", "signal", "types")}


def module_imports(f: Path, modules: set[str]) -> set[str]:
    """The sotshell modules that file `f` imports, anywhere in it (a function's import and a TYPE_CHECKING one
    included: each is a dependency of the code's design), relative imports resolved."""
    parts = f.relative_to(PKG.parent).with_suffix("").parts
    me = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
    pkg = list(parts[:-1])
    out = set()
    for node in ast.walk(ast.parse(f.read_text())):
        if isinstance(node, ast.ImportFrom):
            base = (pkg[: len(pkg) - (node.level - 1)] + (node.module.split(".") if node.module else [])
                    if node.level else (node.module or "").split("."))
            name = ".".join(base)
            for a in node.names:
                out.add(f"{name}.{a.name}" if f"{name}.{a.name}" in modules else name)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return {m for m in out if m in modules and m != me}


def _files() -> dict[str, Path]:
    files = {}
    for f in PKG.rglob("*.py"):
        parts = f.relative_to(PKG.parent).with_suffix("").parts
        files[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = f
    return files


def _modules() -> set[str]:
    return set(_files())


def import_circles() -> list[set[str]]:
    """The strongly connected components (more than one module) of the import graph of sotshell's modules."""
    files = _files()
    graph = {m: module_imports(f, set(files)) for m, f in files.items()}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    circles: list[set[str]] = []
    for root in graph:  # Tarjan's algorithm, iterative
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            v, children = work[-1]
            w = next(children, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                elif w in on_stack:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = set()
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    comp.add(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    circles.append(comp)
    return circles


def test_no_import_circle_above_the_graph_kernel():
    circles = [c for c in import_circles() if not c <= KERNEL]
    unexpected = [sorted(c) for c in circles if c not in PENDING_CIRCLES]
    assert not unexpected, unexpected
    # a pending circle that is gone must leave the list (so that it cannot come back unseen)
    gone = [sorted(c) for c in PENDING_CIRCLES if c not in circles]
    assert not gone, f"no longer circles, remove them from PENDING_CIRCLES: {gone}"


def test_the_circle_finder_finds_a_circle(tmp_path):
    """(The finder itself: a circle made of two modules that import each other is found.)"""
    a, b = PKG / "graph" / "pool.py", PKG / "graph" / "entity.py"
    assert "sotshell.graph.entity" in module_imports(a, {"sotshell.graph.entity", "sotshell.graph.pool"})
    assert "sotshell.graph.pool" in module_imports(b, {"sotshell.graph.entity", "sotshell.graph.pool"})
    assert any(c >= {"sotshell.graph.pool", "sotshell.graph.entity"} for c in import_circles())
