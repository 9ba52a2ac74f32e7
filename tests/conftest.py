import os

import pytest

os.environ.setdefault("MUJOCO_GL", "osmesa")


@pytest.fixture
def it():
    from sotshell import Interpreter

    return Interpreter()


@pytest.fixture
def err(it):
    """Run text that must fail; return the SotError."""
    from sotshell import SotError

    def run(text: str, filename: str = "t.sot"):
        with pytest.raises(SotError) as info:
            it.execute(text, filename)
        return info.value

    return run
