import pytest

import sotshell.robots.sim  # noqa: F401 - chooses MuJoCo's offscreen GL backend (EGL, then OSMesa) before mujoco loads


@pytest.fixture
def renderer():
    """For a test that makes pictures: skipped, with the message that names what to install, only where no
    offscreen GL backend works."""
    from sotshell.robots.sim.gl import gl_problem

    problem = gl_problem()
    if problem is not None:
        pytest.skip(problem)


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
