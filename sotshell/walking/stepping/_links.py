"""Links between stepping entities by name (`setQueue stepqueue`, `initPg pg`), with the 2010 default names."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ...errors import ArgError

if TYPE_CHECKING:
    from ...graph.entity import Entity
    from ...graph.pool import Pool


def linked(pool: Pool, name: str, cls: str, who: str) -> Entity:
    """The entity `name`, which must be a `cls`."""
    e = pool.get(name)
    if not e.is_a(cls):
        raise ArgError(f"{who}: '{name}' is a {e.class_name}, a {cls} is expected")
    return e


def need(e: Entity | None, what: str, cmd: str, who: str) -> Entity:
    if e is None:
        raise ArgError(f"{who}: no {what} set ({who}.{cmd} NAME first)")
    return e
