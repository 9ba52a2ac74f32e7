"""The paper's script snippets (section III-B) verbatim, and the two demos built from them."""

from pathlib import Path

import numpy as np
import pytest

from sotshell import Interpreter
from sotshell.graph import Entity
from sotshell.language.literals import parse_matrix

DEMOS = Path(__file__).resolve().parents[1] / "demos"


def test_the_papers_snippets_run_verbatim(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    it = Interpreter(robot="talos")
    # what the snippets take for granted: the robot, its model (twice: `dyn` and `dyn2`), a stack
    it.execute("new RobotSimu OpenHRP\nnew Dynamic dyn\nnew Dynamic dyn2\nplug OpenHRP.state dyn.position\n"
               "plug OpenHRP.state dyn2.position\nnew SOT sot\nplug sot.control OpenHRP.control")
    it.execute("""
new FeatureGeneric featureCom
plug dyn.com featureCom.errorIN
plug dyn.Jcom featureCom.jacobianIN
new FeatureGeneric featureComDes
set featureComDes.errorIN [3](0,-0,0.64)
set featureCom.sdes featureComDes
new Task taskCom
taskCom.add featureCom
sot.push taskCom
dyn2.createOpPoint rleg 6
dyn2.createOpPoint lleg 12
""")
    # the paper plugs `dyn.Jrleg` after creating the op-points on `dyn2`: the same lines on dyn
    it.execute("dyn.createOpPoint rleg 6\ndyn.createOpPoint lleg 12")
    it.execute("""
new FeaturePoint6dRelative featureTwofeet
plug dyn.Jrleg featureTwofeet.Jq
plug dyn.Jlleg featureTwofeet.JqRef
plug dyn.rleg featureTwofeet.position
plug dyn.lleg featureTwofeet.positionRef
""")
    assert set(it.execute("Pool.listFeature").split()) == {"featureCom", "featureComDes", "featureTwofeet"}
    assert it.execute("Pool.listTask") == "taskCom"
    assert "listFeature" in it.execute("Pool.help")
    it.execute("writegraph FileName")
    assert (tmp_path / "FileName").read_text().startswith("digraph")
    # the stack commands of III-B.6
    it.execute("new Task taskTwofeet\ntaskTwofeet.add featureTwofeet\nsot.push taskTwofeet\n"
               "sot.up taskTwofeet")
    assert [t.name for t in it.pool.entities["sot"].stack] == ["taskTwofeet", "taskCom"]
    it.execute("sot.down taskTwofeet\nsot.pop\nsot.rm taskCom")
    assert it.pool.entities["sot"].stack == []
    np.testing.assert_allclose(it.value("featureComDes.errorIN"), [0, 0, 0.64])
    com = it.value("dyn.com")
    np.testing.assert_allclose(it.value("featureCom.error"), com - [0, 0, 0.64])
    # rank 6 and 12 are Talos' leg_left_6 and leg_right_6 (HRP-2's ankles)
    assert it.value("dyn2.rleg")[1, 3] > 0 > it.value("dyn2.lleg")[1, 3]


def test_paper_demo(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    it = Interpreter(robot="talos")
    out = it.run_file(DEMOS / "paper.sot")
    assert it.pool.time == 400
    dot = Path("/tmp/sotshell-paper.dot").read_text()
    assert not (tmp_path / "paper.dot").exists()  # nothing written into the directory it was run from
    assert 'label="sot (stack)"' in dot and '"featureTwofeetDes" -> "featureTwofeet"' in dot
    hand = it.value("dyn.lh")[:3, 3]
    np.testing.assert_allclose(hand, [0.35, 0.3, 0.95], atol=1e-3)
    np.testing.assert_allclose(it.value("dyn.com")[:2], [0, 0], atol=1e-3)
    assert np.abs(it.value("featureLleg.error")).max() < 1e-5
    assert np.abs(it.value("featureTwofeet.error")).max() < 1e-5
    assert "1. taskLleg" in out and "left hand (target 0.35 0.3 0.95):" in out


class FeetWatch(Entity):
    """Records, after every tick, how far the feet are from where they started and where the hand is."""

    class_name = "FeetWatch"

    def __init__(self, name, pool):
        super().__init__(name, pool)
        self.start = None
        self.worst = 0.0

    def after_tick(self, t):
        feet = [self.pool.signal(f"dyn.{f}").refresh(t)[:3, 3] for f in ("lf", "rf")]
        if self.start is None:
            self.start = feet
        self.worst = max(self.worst, *(np.linalg.norm(a - b) for a, b in zip(feet, self.start)))


def test_reach_demo_feet_still_hand_on_each_target():
    it = Interpreter(robot="talos")
    it.pool.factory.register("FeetWatch", FeetWatch)
    text = (DEMOS / "reach-kinematic.sot").read_text()
    head, _, _ = text.partition("reach [4,4]")  # the set-up, then the reaches
    it.execute(head, "reach-kinematic.sot")
    feet0 = [it.value(f"dyn.{f}")[:3, 3] for f in ("lf", "rf")]
    it.execute("new FeetWatch watch")
    out = it.execute(text[len(head):], "reach-kinematic.sot")  # the three reaches, watched tick by tick
    targets = [[0.35, 0.30, 0.95], [0.30, 0.15, 1.15], [0.25, 0.45, 0.70]]
    hands = [parse_matrix(line)[:3, 3] for line in out.splitlines() if line.startswith("[4,4]")][:3]
    assert len(hands) == 3
    for h, target in zip(hands, targets):
        assert np.linalg.norm(h - target) < 1e-3, (h, target)
    watch = it.pool.entities["watch"]
    assert watch.worst < 1e-5, watch.worst
    for f, p0 in zip(("lf", "rf"), feet0):
        assert np.linalg.norm(it.value(f"dyn.{f}")[:3, 3] - p0) < 1e-5
    assert it.pool.time == 1200


@pytest.mark.parametrize("name", ["paper.sot", "reach-kinematic.sot"])
def test_demos_parse(name):
    from sotshell.language.parser import parse_script

    assert parse_script((DEMOS / name).read_text(), name).errors == []
