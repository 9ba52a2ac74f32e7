"""A picture of a walk from a Tracer directory: footprints, CoM and ZMP seen from above, and over time.

The Tracer writes one file per signal, a line `time v1 v2 ...` per tick (time in ticks). The files are found
by the end of their name (the Tracer's default name is `entity-signal`, or the name given to `tr.add`):

    comref, zmpref, leftfootref, rightfootref      references (pg)
    comrefcorrected                                the stabilizer's CoM command (optional)
    zmp / zmpmeasured                              the measured ZMP (OpenHRP.zmp)
    com / commeasured                              the measured CoM (a Dynamic on OpenHRP.robotState)

Only `comref` or `com` is required; what is missing is left out of the picture. The footprints are the soles
where a foot reference stands still on the ground, drawn at the robot's sole size.

    sotshell plot TRACEDIR -o walk.png
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = ["plot_trace_dir", "read_trace_dir", "footprints", "MissingPlotDependency"]

#: file-name endings of each role, most specific first (an ending is matched case-insensitively)
ROLES: dict[str, tuple[str, ...]] = {
    "comrefcorrected": ("comrefcorrected",),
    "comref": ("comref",),
    "zmpref": ("zmpref",),
    "leftfootref": ("leftfootref",),
    "rightfootref": ("rightfootref",),
    "zmp": ("zmpmeasured", "zmp"),
    "com": ("commeasured", "com"),
}


class MissingPlotDependency(ImportError):
    """matplotlib is not installed."""


def _stem(path: Path) -> str:
    """The file name up to its first dot, lower case (`tr-comref.dat` -> `tr-comref`)."""
    return path.name.split(".", 1)[0].lower()


def _load(path: Path) -> np.ndarray:
    rows = [line.split() for line in path.read_text().splitlines() if line.strip()]
    if not rows:
        return np.zeros((0, 1))
    width = min(len(r) for r in rows)
    return np.array([[float(x) for x in r[:width]] for r in rows])


def read_trace_dir(directory: str | Path) -> dict[str, np.ndarray]:
    """Role -> array (one row per tick: time then values) for the files of a Tracer directory, or the topics
    of a Tracer's rosbag2 recording (its directory or its .mcap file: tools/ros/bag.py)."""
    from ..tools.ros.bag import is_bag, read_bag

    d = Path(directory)
    load = _load
    if is_bag(d):  # a topic stands for a file: /walk_comref as walk_comref
        topics = {t.strip("/").replace("/", "_"): a for t, a in read_bag(d).items()}
        files = [Path(name) for name in sorted(topics)]
        load = lambda p: topics[p.name]  # noqa: E731
    elif not d.is_dir():
        raise FileNotFoundError(f"no trace directory {str(d)!r}")
    else:
        files = sorted(p for p in d.iterdir() if p.is_file())
    found: dict[str, np.ndarray] = {}
    taken: set[Path] = set()
    for role, endings in ROLES.items():
        for ending in endings:
            match = [p for p in files if p not in taken and _stem(p).endswith(ending)
                     and not any(_stem(p).endswith(e) for r, es in ROLES.items() if r != role
                                 for e in es if len(e) > len(ending) and e.endswith(ending))]
            if match:
                found[role] = load(match[0])
                taken.add(match[0])
                break
    if "comref" not in found and "com" not in found:
        names = ", ".join(p.name for p in files) or "no file"
        raise ValueError(f"{str(d)!r} has no CoM trace (a file ending in comref or com); it has: {names}")
    return found


def footprints(foot: np.ndarray, still: float = 1e-6, ground: float = 1e-3) -> list[tuple[float, float, float]]:
    """(x, y, yaw) of each stance of a traced 4x4 foot reference (rows: time + 16 values, row-major)."""
    if foot.shape[0] == 0 or foot.shape[1] < 17:
        return []
    m = foot[:, 1:17].reshape(-1, 4, 4)
    p = m[:, :3, 3]
    z0 = float(np.min(p[:, 2]))
    moving = np.r_[True, np.linalg.norm(np.diff(p, axis=0), axis=1) > still]
    on_ground = np.abs(p[:, 2] - z0) < ground
    out: list[tuple[float, float, float]] = []
    for k in np.flatnonzero(~moving & on_ground):
        x, y = float(p[k, 0]), float(p[k, 1])
        yaw = math.atan2(m[k, 1, 0], m[k, 0, 0])
        if not out or math.hypot(x - out[-1][0], y - out[-1][1]) > 1e-3 or abs(yaw - out[-1][2]) > 1e-3:
            out.append((x, y, yaw))
    return out


def _sole(ax, x: float, y: float, yaw: float, size: tuple[float, float], color: str):
    from matplotlib.patches import Polygon

    length, width = size
    c, s = math.cos(yaw), math.sin(yaw)
    corners = [(dx * length / 2, dy * width / 2) for dx, dy in ((1, 1), (-1, 1), (-1, -1), (1, -1))]
    pts = [(x + c * a - s * b, y + s * a + c * b) for a, b in corners]
    ax.add_patch(Polygon(pts, closed=True, fill=True, alpha=0.15, facecolor=color, edgecolor=color, lw=0.8))


def plot_trace_dir(directory: str | Path, out_png: str | Path, dt: float = 0.005,
                   foot_size: tuple[float, float] = (0.21, 0.13)) -> Path:
    """Write a PNG of the walk traced in `directory`: top view (footprints, CoM, ZMP), then x(t), y(t).

    `dt` converts the traced ticks into seconds; `foot_size` (length, width, m) draws the soles (Talos').
    Raises MissingPlotDependency when matplotlib is not installed.
    """
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:
        raise MissingPlotDependency(
            "plotting needs matplotlib: pip install -e '.[plot]' in a clone (or pip install matplotlib)") from exc
    tr = read_trace_dir(directory)
    out = Path(out_png)
    if not out.parent.is_dir():
        raise FileNotFoundError(f"cannot write {str(out)!r}: folder {str(out.parent)!r} does not exist")
    styles = {  # role: (label, colour, line style)
        "comref": ("CoM reference", "tab:blue", "-"),
        "comrefcorrected": ("CoM command (stabilizer)", "tab:cyan", ":"),
        "com": ("CoM measured", "tab:blue", "--"),
        "zmpref": ("ZMP reference", "tab:red", "-"),
        "zmp": ("ZMP measured", "tab:red", "--"),
    }
    curves = {}  # role -> (time, x, y...) rows to draw
    for role in styles:
        a = tr.get(role)
        if a is not None and a.shape[0] and a.shape[1] >= 3:
            if role == "zmp":  # zeros: no load on the feet (a jump, a fall): not a ZMP
                a = a[np.any(a[:, 1:3] != 0.0, axis=1)]
            curves[role] = a
    fig = plt.figure(figsize=(11, 8.5))
    top = fig.add_subplot(2, 1, 1)
    for role, color in (("leftfootref", "tab:green"), ("rightfootref", "tab:orange")):
        if role in tr:
            prints = footprints(tr[role])
            for x, y, yaw in prints:
                _sole(top, x, y, yaw, foot_size, color)
            if prints:
                top.plot([], [], color=color, lw=6, alpha=0.3, label=f"{role[:-7]} foot steps")
    for role, a in curves.items():
        label, color, ls = styles[role]
        top.plot(a[:, 1], a[:, 2], ls, color=color, lw=1.0 if "zmp" in role else 1.6, label=label)
    top.set_aspect("equal", adjustable="datalim")
    top.set_xlabel("x (m)")
    top.set_ylabel("y (m)")
    top.set_title("The walk seen from above")
    top.grid(True, alpha=0.3)
    top.legend(loc="best", fontsize=8)
    for k, axis in enumerate(("x", "y")):
        ax = fig.add_subplot(2, 2, 3 + k)
        for role, a in curves.items():
            label, color, ls = styles[role]
            ax.plot(a[:, 0] * dt, a[:, 1 + k], ls, color=color, lw=1.0, label=label)
        ax.set_xlabel("time (s)")
        ax.set_ylabel(f"{axis} (m)")
        ax.set_title(f"CoM and ZMP, {axis}")
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out
