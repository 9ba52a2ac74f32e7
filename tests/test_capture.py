"""The capturability bound (sotshell.walking.capture) and the push map's cells (sotshell.sweep.pushmap)."""

from __future__ import annotations

import json
import math

import pytest

from sotshell.sweep.pushmap import main, smallest_falling_force
from sotshell.walking.capture import CaptureModel, GaitPhase, capture_force, phase_at

TALOS = CaptureModel(mass=90.3, com_height=0.877, sole_length=0.21, sole_width=0.13, foot_spacing=0.17,
                     max_shift=0.15, min_foot_distance=0.14, shortest_swing=0.15, recovery_swing=0.5,
                     recovery_double_support=0.1, shortest_double_support=0.02)


def test_the_phase_of_an_instant():
    assert phase_at(1.0, 2.6, 0.8, 0.2) == GaitPhase("both", pytest.approx(1.6), "left")
    p = phase_at(3.6 + 0.3, 2.6, 0.8, 0.2)  # 0.3 s into the second swing: the right foot, on the left one
    assert p.stance == "left" and p.left == pytest.approx(0.5) and p.next_swing == "right"
    d = phase_at(2.6 + 0.9, 2.6, 0.8, 0.2)  # the double support after the first step
    assert d.stance == "both" and d.left == pytest.approx(0.1) and d.next_swing == "right"


def test_the_ankles_alone_match_the_closed_form():
    """No step (no time left to land one, no shift): the force whose DCM offset the sole's edge just holds."""
    m = CaptureModel(**{**TALOS.__dict__, "max_shift": 0.0})
    w = m.omega
    a = 0.5 * m.sole_length
    want = m.mass * w * w * a * math.exp(w * 0.2) / (math.exp(w * 0.2) - 1.0)
    assert capture_force(m, GaitPhase("left", 0.5, "right"), 0.0, 0.2) == pytest.approx(want)


def test_a_step_raises_the_bound_and_the_stance_side_is_the_weakest():
    ss = GaitPhase("left", 0.5, "right")  # on the left foot: pushed left (90 deg) is toward the stance side
    f = {a: capture_force(TALOS, ss, a, 0.2) for a in (0, 90, 180, 270)}
    ankles = capture_force(CaptureModel(**{**TALOS.__dict__, "max_shift": 0.0}), ss, 0, 0.2)
    assert f[0] > ankles and f[0] == pytest.approx(f[180])
    assert f[90] < f[270]  # the stance side waits for the second step
    # a later landing leaves the DCM longer to diverge: a lower bound
    assert capture_force(TALOS, GaitPhase("left", 0.5, "right"), 270, 0.2) > capture_force(
        CaptureModel(**{**TALOS.__dict__, "shortest_swing": 0.5}), ss, 270, 0.2)
    # the targets are within the bound, from every direction, at every phase
    for t in [2.6 + 0.05 * k for k in range(40)]:
        p = phase_at(t, 2.6, 0.8, 0.2)
        assert min(capture_force(TALOS, p, a, 0.2) for a in range(0, 360, 45)) > 60.0


def rows(cells):
    return [{"run": i, "robot": "talos", "pushtick": t, "angle": a, "force": f, "status": s, "dt_s": 0.005}
            for i, (t, a, f, s) in enumerate(cells)]


def test_the_smallest_falling_force_per_cell(tmp_path, capsys):
    r = rows([(720, 0, 60, "ok"), (720, 0, 90, "fell"), (720, 0, 120, "fell"), (720, 45, 60, "ok"),
              (720, 45, 90, "ok"), (770, 0, 60, "fell"), (770, 45, 60, "failed")])
    ticks, angles, cells = smallest_falling_force(r)
    assert ticks == [720.0, 770.0] and angles == [0.0, 45.0]
    assert cells[(720.0, 0.0)] == (90.0, True) and cells[(720.0, 45.0)] == (90.0, False)
    assert cells[(770.0, 0.0)] == (60.0, True) and (770.0, 45.0) not in cells  # a failed run is no result
    f = tmp_path / "rows.json"
    f.write_text(json.dumps({"sweep": {}, "rows": r}))
    png = tmp_path / "map.png"
    assert main([str(f), "-o", str(png)]) == 0
    assert png.stat().st_size > 1000
    out = capsys.readouterr().out
    assert ">90/" in out and "wrote" in out
    assert main([str(tmp_path / "missing.json")]) == 1
