"""The force demo's picture: the person's force and the wrist's measured force, the hand's velocity (measured in
MuJoCo) and the admittance's velocity, against time (docs/images/force.png).

    pip install -e '.[plot]'
    python demos/force_plot.py [-o docs/images/force.png] [--json series.json]

It runs demos/force.sot line by line; each `OpenHRP.play N` is played tick by tick, and after each tick it
records, in the world's axes: the force the person applies, the compensated sensor force (compLH.torsor
rotated by lhRot.out), the wrist's velocity in MuJoCo and the integrator's velocity (integratorLH.velocity).
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

import numpy as np

DEMOS = Path(__file__).resolve().parent
HAND = "wrist_left_ft_link"


def record() -> dict[str, list]:
    from sotshell import Interpreter

    it = Interpreter(robot="talos")
    it.execute(f"pushImportPaths {DEMOS}")
    dev = None
    rows: dict[str, list] = {"t": [], "person": [], "sensor": [], "hand": [], "admittance": []}
    script = (DEMOS / "force.sot").read_text()
    for n, line in enumerate(script.splitlines(), 1):
        m = re.match(r"\s*OpenHRP\.play\s+(\d+)\s*$", line)
        if not m:
            it.execute(line, f"force.sot:{n}")
            continue
        dev = it.pool.entities["OpenHRP"]
        sim = dev.sim
        bid, site = sim.grip_site(HAND)
        for _ in range(int(m.group(1))):
            dev.tick()
            R = it.value("lhRot.out")
            g = sim.person.grips.get(bid)
            rows["t"].append(sim.time)
            rows["person"].append((g.force if g is not None else np.zeros(3)).tolist())
            rows["sensor"].append((R @ it.value("compLH.torsor")[:3]).tolist())
            rows["hand"].append(sim.person.point_velocity(bid, site).tolist())
            rows["admittance"].append((R @ it.value("integratorLH.velocity")[:3]).tolist())
    return rows


def plot(rows: dict[str, list], path: Path, b: float = 150.0) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.array(rows["t"])
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    for k, (axis, c) in enumerate((("x (forward)", "tab:blue"), ("y (sideways)", "tab:orange"))):
        a1.plot(t, np.array(rows["sensor"])[:, k], color=c, label=f"sensor, compensated, {axis}")
        a1.plot(t, np.array(rows["person"])[:, k], color=c, ls="--", lw=1, label=f"person, {axis}")
        a2.plot(t, np.array(rows["hand"])[:, k], color=c, label=f"wrist in MuJoCo, {axis}")
        a2.plot(t, np.array(rows["admittance"])[:, k], color=c, ls="--", lw=1, label=f"admittance, {axis}")
    a2.axhline(15.0 / b, color="gray", ls=":", lw=1, label="f/B = 15/150")
    a1.set_ylabel("force (N)")
    a2.set_ylabel("velocity (m/s)")
    a2.set_xlabel("time (s)")
    a1.set_title("demos/force.sot: Talos' left wrist pulled 15 N forward, then sideways, then let go")
    for a in (a1, a2):
        a.grid(alpha=0.3)
        a.legend(fontsize=7, loc="upper right", ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("-o", "--output", default=str(DEMOS.parent / "docs" / "images" / "force.png"))
    p.add_argument("--json", help="also write the series there")
    args = p.parse_args(argv)
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        print("force_plot: matplotlib is missing (pip install -e '.[plot]')", file=sys.stderr)
        return 1
    rows = record()
    plot(rows, Path(args.output))
    if args.json:
        Path(args.json).write_text(json.dumps(rows) + "\n")
    print(f"wrote {args.output} ({len(rows['t'])} ticks)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
