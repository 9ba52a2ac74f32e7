"""The push map: from the rows of a push sweep over instant × direction × force, the smallest force that made the
robot fall, per push instant (in the gait cycle) and direction, as a heat map, next to the capturability bound.

    sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1115:25 --param angle=0:315:45 \\
        --param force=30,45,60 --param aftertick=2100 --workers 1 -o g1-push.json
    python -m sotshell.sweep.pushmap g1-push.json -o docs/images/push-map-g1.png

Each cell is the smallest force of the sweep that made the robot fall there; a cell where no force fell shows
the largest force tried, marked ``>``. The bound (:mod:`sotshell.walking.capture`) is printed per cell row: the
largest push a linear inverted pendulum with the robot's soles and step limits absorbs at that instant.
Several files (e.g. one per robot, or per switch) give one panel each.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections import defaultdict
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ..robots.description import RobotDescription
    from ..robots.model import RobotModel
    from ..walking.capture import GaitPhase

__all__ = ["smallest_falling_force", "push_height", "main"]

# demos/walk-push.sot: the steps are given at tick 100; `pushtick` ticks later comes the push. Its walk: a 1.6 s
# still start and a 1 s initial double support before the first lift-off (the left foot first), then ten steps,
# and the robot stands on both feet after the last landing.
_PLAN = "walk-push.sot"
_FIRST_LIFT_OFF_S = 2.6
_STEPS = 10


def smallest_falling_force(rows: list[dict[str, Any]]) -> tuple[list[float], list[float], dict[tuple[float, float],
                                                                                                 tuple[float, bool]]]:
    """(instants, directions, {(instant, direction): (force, fell)}): the smallest force that fell, or the largest
    tried when none did (fell False)."""
    cells: dict[tuple[float, float], list[tuple[float, str]]] = defaultdict(list)
    for r in rows:
        if r.get("status") not in ("ok", "fell"):
            continue
        cells[(float(r["pushtick"]), float(r["angle"]) % 360.0)].append((float(r["force"]), r["status"]))
    out: dict[tuple[float, float], tuple[float, bool]] = {}
    for key, runs in cells.items():
        fell = [f for f, s in runs if s == "fell"]
        out[key] = (min(fell), True) if fell else (max(f for f, _ in runs), False)
    ticks = sorted({k[0] for k in out})
    angles = sorted({k[1] for k in out})
    return ticks, angles, out


def _rows_of(path: Path) -> tuple[list[dict[str, Any]], str, float, float, str, bool]:
    """A push sweep's rows and what their first row says of them: robot, push duration, tick, push point; and
    whether the sweep ran walk-push.sot (the plan whose phases the bound models; rows that do not say: yes)."""
    data = json.loads(path.read_text())
    rows = data["rows"] if isinstance(data, dict) else data
    if not rows:
        raise ValueError(f"{path}: no rows")
    first = rows[0]
    script = (data.get("sweep") or {}).get("script") if isinstance(data, dict) else None
    modelled = script is None or Path(str(script)).name == _PLAN
    return (rows, str(first.get("robot") or "talos"), float(first.get("duration", 0.2)),
            float(first.get("dt_s") or 0.005), str(first.get("point") or "chest"), modelled)


def push_height(robot: str, point: str = "chest") -> float | None:
    """The height (m) where `OpenHRP.pushdir POINT` pushes the robot in its reference posture: the centre of
    mass of the body of that named frame (MuJoCo applies the force there); None when the frame is unknown."""
    from ..robots.description import load_description
    from ..robots.model import RobotModel

    d = load_description(robot)
    return _push_height(d, RobotModel(d), point)


def _push_height(d: RobotDescription, rm: RobotModel, point: str) -> float | None:
    """`push_height` for a loaded description `d` and its robot model `rm`."""
    import numpy as np
    import pinocchio as pin

    model, data = rm.model, rm.model.createData()
    frame = d.frame_map.get(point, point)
    if not model.existFrame(frame):
        return None
    pin.forwardKinematics(model, data, np.array(rm.reference_q))
    joint = model.frames[model.getFrameId(frame)].parentJoint
    return float(data.oMi[joint].act(model.inertias[joint].lever)[2])


def _bound(robot: str, ticks: list[float], angles: list[float], duration: float, dt: float,
           point: str = "chest") -> list[list[float]]:
    """The capture bound (N) per instant and direction for the robot of the rows, pushed at `point`."""
    from ..robots.description import load_description
    from ..robots.model import RobotModel
    from ..walking.capture import CaptureModel, capture_force
    from ..walking.step_adjustment import StepAdjustmentGains

    d = load_description(robot)
    walk = dict(d.walking)
    g = StepAdjustmentGains(**dict(d.step_adjustment))
    rm = RobotModel(d)
    mass = rm.mass
    single, double = _timing(walk, "single_support"), _timing(walk, "double_support")
    m = CaptureModel(mass, walk.get("com_height", 0.87), d.feet.sole_size[0], d.feet.sole_size[1],
                     walk.get("step_width", 0.17), g.max_shift, d.feet.sole_size[1] + 0.01, g.shortest_swing,
                     g.recovery_swing, g.recovery_double_support, g.shortest_double_support, single, double,
                     _push_height(d, rm, point))
    phases = [_phase(t * dt, walk) for t in ticks]
    return [[capture_force(m, p, a, duration) for a in angles] for p in phases]


def _timing(walk: dict[str, Any], name: str) -> float:
    """A walk timing (s): the robot's [walking] table's (``walk``), else the pattern generator's default."""
    from ..walking.parameters import PARAMETERS

    return float(walk.get(name, PARAMETERS[name].default))


def _phase(t: float, walk: dict[str, Any]) -> GaitPhase:
    """The gait phase of walk-push.sot's walk ``t`` s after its steps were given (``walk``: the robot's [walking]
    table; the double supports that move the ZMP from and to the middle of the feet: the engine's defaults)."""
    from ..walking.capture import phase_at

    return phase_at(t, _FIRST_LIFT_OFF_S, _timing(walk, "single_support"), _timing(walk, "double_support"),
                    steps=_STEPS, first_double=_timing(walk, "initial_double_support"),
                    last_double=_timing(walk, "final_double_support"))


def _phase_label(tick: float, dt: float, walk: dict[str, Any]) -> str:
    p = _phase(tick * dt, walk)
    if p.left == math.inf:
        return f"{tick:g} standing"
    return f"{tick:g} " + (f"DS {p.left:.2f}" if p.stance == "both" else f"{p.stance[0].upper()}S {p.left:.2f}")


def draw(files: list[Path], out: Path, title: str | None = None) -> str:
    """Draw one panel per rows file into ``out``; returns what was drawn, in words."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    panels = []
    for f in files:
        rows, robot, duration, dt, point, modelled = _rows_of(f)
        ticks, angles, cells = smallest_falling_force(rows)
        panels.append((f, robot, duration, dt, ticks, angles, cells, point, modelled))
    fig, axes = plt.subplots(1, len(panels), figsize=(6.4 * len(panels), 0.32 * max(len(p[4]) for p in panels) + 2.4),
                             squeeze=False)
    for ax, (_f, robot, duration, dt, ticks, angles, cells, point, modelled) in zip(axes[0], panels, strict=True):
        from ..robots.description import load_description

        walk = dict(load_description(robot).walking)
        fell = np.full((len(ticks), len(angles)), np.nan)  # the smallest force that fell
        held = np.full((len(ticks), len(angles)), np.nan)  # no force tried fell: green
        for (t, a), (force, f) in cells.items():
            (fell if f else held)[ticks.index(t), angles.index(a)] = force
        top = max(force for force, _ in cells.values())
        ax.imshow(held, origin="upper", aspect="auto", cmap="Greens", vmin=0.0, vmax=top * 1.6)
        im = ax.imshow(fell, origin="upper", aspect="auto", cmap="YlOrRd_r", vmin=0.0, vmax=top)
        bound = _bound(robot, ticks, angles, duration, dt, point) if modelled else None
        for (t, a), (force, fell) in cells.items():
            i, j = ticks.index(t), angles.index(a)
            # a fall's cell says the bound there too: whether the LIP with the robot's steps could have taken it
            label = f"{force:g}/{bound[i][j]:.0f}" if fell and bound is not None else f"{'' if fell else '>'}{force:g}"
            ax.text(j, i, label, ha="center", va="center", fontsize=6)
        ax.set_xticks(range(len(angles)), [f"{a:g}" for a in angles])
        ax.set_yticks(range(len(ticks)), [_phase_label(t, dt, walk) if modelled else f"{t:g}" for t in ticks],
                      fontsize=6)
        ax.set_xlabel("push direction (deg from forward, toward the left)")
        ax.set_ylabel("push instant (pushtick; phase, s to the next event)")
        if bound is not None:
            said = (f"capture bound {min(min(r) for r in bound):.0f}-{max(max(r) for r in bound):.0f} N; "
                    f"'F/B': fell at F N, bound B N")
        else:
            said = f"no capture bound ({_PLAN}'s plan only)"
        ax.set_title(f"{robot}: smallest force that fell (N, {duration:g} s at the {point})\n"
                     f"'>F': none of the forces tried fell; {said}", fontsize=8)
        fig.colorbar(im, ax=ax, label="smallest force that fell, N (green: none fell)")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return f"push map of {', '.join(p[1] for p in panels)} ({sum(len(p[6]) for p in panels)} cells)"


def table(path: Path) -> str:
    """The map of one rows file as text: per instant, the smallest falling force per direction and the bound."""
    rows, robot, duration, dt, point, modelled = _rows_of(path)
    ticks, angles, cells = smallest_falling_force(rows)
    bound = _bound(robot, ticks, angles, duration, dt, point) if modelled else None
    lines = ["pushtick " + " ".join(f"{a:>9g}" for a in angles)]
    for i, t in enumerate(ticks):
        parts = []
        for j, a in enumerate(angles):
            c = cells.get((t, a))
            b = "" if bound is None else f"/{bound[i][j]:.0f}"
            parts.append("        ." if c is None else f"{'' if c[1] else '>'}{c[0]:g}{b}".rjust(9))
        lines.append(f"{t:8g} " + " ".join(parts))
    if bound is None:  # (the phases of another plan are not modelled: a bound from walk-push.sot's would mislead)
        return "\n".join(lines) + (f"\n(cell: smallest falling force, N; '>': none fell; no capture bound: the "
                                   f"bound models the phases of {_PLAN}'s plan only)")
    return "\n".join(lines) + "\n(cell: smallest falling force / capture bound, N; '>': none fell)"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m sotshell.sweep.pushmap",
                                description="The push map of push sweeps (rows of `sotshell sweep -o`).")
    p.add_argument("rows", nargs="+", type=Path, help="rows files (one panel each)")
    p.add_argument("-o", "--output", type=Path, default=None, help="the picture (.png/.svg/.pdf)")
    p.add_argument("--title", default=None)
    args = p.parse_args(argv)
    try:
        for f in args.rows:
            print(f"{f}:\n{table(f)}")
        if args.output is not None:
            print(f"wrote {args.output}: {draw(args.rows, args.output, args.title)}")
    except (OSError, ValueError, KeyError) as e:
        print(f"pushmap: error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

