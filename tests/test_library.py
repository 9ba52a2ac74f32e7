"""The class library (`sotshell/library.py`): a class's name is written once, as its key there."""

from __future__ import annotations

import importlib

from sotshell import Interpreter
from sotshell.graph.pool import class_key
from sotshell.library import LIBRARY, LIBRARY_2010


def test_each_library_class_is_named_by_its_key():
    for name, target in {**LIBRARY, **LIBRARY_2010}.items():
        module, _, attr = target.partition(":")
        cls = getattr(importlib.import_module(module), attr)
        assert class_key(cls.class_name) == class_key(name), (name, cls.class_name)


def test_a_lazy_class_without_a_name_of_its_own_gets_its_registered_name():
    it = Interpreter(robot="talos")
    it.pool.factory.register("CappedTask", "tests.data.unnamed_task:CappedTask")
    it.pool.factory.register("Capped", "tests.data.unnamed_task:CappedTask", own_name="CappedTask")
    it.execute("new Capped t")  # (first looked up by its other spelling: still its own name)
    assert it.pool.get("t").class_name == "CappedTask"
    assert it.execute("Pool.list") == "t (CappedTask)"
    assert it.pool.get("t").is_a("Task")
