"""The picture of a sweep (matplotlib, headless):

* a **polar map** when a parameter is a direction in degrees (`angle`, `direction`, `heading`): each run a
  dot at (direction, force) — green survived, red fell, grey failed, orange timed out — and the line of the
  smallest force that made the robot fall in each direction; one panel per value of the other parameters
  (e.g. per robot);
* otherwise a **heat map** of a figure (`--metric`, default: the fraction of runs that did not fall) over the
  first two numeric parameters, one panel per value of the others.
"""

from __future__ import annotations

import math
from collections import defaultdict
from typing import Any

ANGLE_NAMES = ("angle", "direction", "heading", "dir", "theta")
_COLORS = {"ok": "#2a9d3f", "fell": "#d62828", "failed": "#888888", "timed out": "#f4a261"}


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _numeric(rows: list[dict[str, Any]], name: str) -> bool:
    """Numbers in every run that ran (a failed run may hold the bad value that made it fail)."""
    ran = [r for r in rows if r["status"] != "failed"]
    return bool(ran) and all(_is_number(r.get(name)) for r in ran)


def _panels(rows: list[dict[str, Any]], others: list[str]) -> dict[str, list[dict[str, Any]]]:
    groups: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        groups[", ".join(f"{n}={r.get(n)}" for n in others) or "all runs"].append(r)
    return dict(groups)


def plot_sweep(rows: list[dict[str, Any]], param_names: list[str], path: str, metric: str | None = None,
               title: str | None = None) -> str:
    """Draw the rows into `path` (.png/.svg/.pdf); returns what was drawn, in words."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    varying = [n for n in param_names if len({str(r.get(n)) for r in rows}) > 1 or n in ANGLE_NAMES]
    angle = next((n for n in varying if n.lower() in ANGLE_NAMES and _numeric(rows, n)), None)
    numeric = [n for n in varying if n != angle and _numeric(rows, n)]
    used = ([angle] if angle else []) + numeric[:2]
    rows = [r for r in rows if all(_is_number(r.get(n)) for n in used)]
    if angle is not None and numeric:
        radius = numeric[0]
        others = [n for n in varying if n not in (angle, radius)]
        fig = _polar(plt, rows, angle, radius, others)
        what = f"polar map of survived/fell by {radius} and {angle}"
    elif len(numeric) >= 1:
        x = numeric[0]
        y = numeric[1] if len(numeric) > 1 else None
        others = [n for n in varying if n not in (x, y)]
        fig, metric = _heat(plt, rows, x, y, others, metric)
        what = f"heat map of {metric} over {x}" + (f" and {y}" if y else "")
    else:
        raise ValueError("a picture needs a numeric parameter (a range or a list of numbers)")
    if title:
        fig.suptitle(title, y=1.02)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return what


def _polar(plt: Any, rows: list[dict[str, Any]], angle: str, radius: str, others: list[str]) -> Any:
    panels = _panels(rows, others)
    n = len(panels)
    cols = 2 if n == 4 else min(n, 3)
    nrows = -(-n // cols)
    fig, axes = plt.subplots(nrows, cols, subplot_kw={"projection": "polar"}, figsize=(4.6 * cols, 4.9 * nrows),
                             squeeze=False)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    rmax = max(float(r[radius]) for r in rows) * 1.08
    for ax, (label, group) in zip(axes.flat, panels.items()):
        for status, color in _COLORS.items():
            pts = [r for r in group if r["status"] == status]
            if pts:
                ax.scatter([math.radians(float(r[angle])) for r in pts], [float(r[radius]) for r in pts], s=28,
                           c=color, label="survived" if status == "ok" else status, zorder=3)
        # the smallest force that made it fall, per direction (closed line)
        fall: dict[float, float] = {}
        for r in group:
            if r["status"] == "fell":
                a = float(r[angle]) % 360.0
                fall[a] = min(fall.get(a, math.inf), float(r[radius]))
        if fall:
            dirs = sorted({float(r[angle]) % 360.0 for r in group})
            th = [math.radians(a) for a in dirs] + [math.radians(dirs[0])]
            rr = [fall.get(a, rmax) for a in dirs]
            ax.plot(th, rr + rr[:1], color="#d62828", lw=1, alpha=0.6, label="falls from")
        ax.set_ylim(0, rmax)
        ax.set_title(f"{label}\n{radius} (radius) by {angle} (deg)", fontsize=9)
        ax.legend(loc="lower left", bbox_to_anchor=(-0.15, -0.2), fontsize=7, ncol=2, frameon=False)
    fig.tight_layout()
    return fig


def _metric_value(r: dict[str, Any], metric: str | None) -> float | None:
    if metric is None:
        return None if r["status"] in ("failed", "timed out") else float(r["status"] != "fell")
    v = r.get(metric)
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else (float(v) if isinstance(v, bool)
                                                                                       else None)


def _heat(plt: Any, rows: list[dict[str, Any]], x: str, y: str | None, others: list[str],
          metric: str | None) -> tuple[Any, str]:
    import numpy as np

    label = metric or "survived (fraction)"
    panels = _panels(rows, others)
    n = len(panels)
    fig, axes = plt.subplots(1, n, figsize=(4.8 * n, 4.0), squeeze=False)
    for ax, (title, group) in zip(axes[0], panels.items()):
        xs = sorted({float(r[x]) for r in group})
        ys = sorted({float(r[y]) for r in group}) if y else [0.0]
        cells: dict[tuple[int, int], list[float]] = defaultdict(list)
        for r in group:
            v = _metric_value(r, metric)
            if v is not None:
                cells[(ys.index(float(r[y])) if y else 0, xs.index(float(r[x])))].append(v)
        grid = np.full((len(ys), len(xs)), np.nan)
        for (i, j), vs in cells.items():
            grid[i, j] = sum(vs) / len(vs)
        im = ax.imshow(grid, origin="lower", aspect="auto", cmap="RdYlGn" if metric is None else "viridis",
                       extent=(-0.5, len(xs) - 0.5, -0.5, len(ys) - 0.5))
        ax.set_xticks(range(len(xs)), [f"{v:g}" for v in xs], rotation=45 if len(xs) > 8 else 0)
        ax.set_yticks(range(len(ys)), [f"{v:g}" for v in ys] if y else [""])
        ax.set_xlabel(x)
        if y:
            ax.set_ylabel(y)
        ax.set_title(title, fontsize=9)
        fig.colorbar(im, ax=ax, label=label)
    fig.tight_layout()
    return fig, label
