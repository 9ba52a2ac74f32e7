"""A user's plugin: one entity class that doubles a vector."""

from sotshell.graph import Entity, types


class Doubler(Entity):
    class_name = "Doubler"
    doc = "out = 2 in"

    def __init__(self, name, pool):
        super().__init__(name, pool)
        self.sin = self.add_input("in", types.VECTOR)
        self.out = self.add_output("out", types.VECTOR, lambda t: 2 * self.sin(t), (self.sin,))


ENTITY_CLASSES = [Doubler]
