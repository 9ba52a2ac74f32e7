"""A sweep's rows: one per run, its parameters and the figures of its `--summary`, flattened
(`walk.distance_m`, `tasks.taskCom`), written as JSON or CSV and shown as a rich table."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

from rich.table import Table

# the columns the terminal table shows after the parameters, when the runs have them
_TABLE_FIGURES = [("sim_time_s", "sim s", "{:.2f}"), ("walk.distance_m", "walked m", "{:.3f}"),
                  ("walk.max_foot_slip_m", "slip mm", "{:.1f}", 1e3), ("base_height_min_m", "base min m", "{:.3f}"),
                  ("realtime_factor", "RT factor", "{:.1f}")]
# summary entries that say nothing per run (or repeat a column), left out of the rows
_SKIP = {"tick_us", "record", "realtime", "paced_ticks", "late_ticks", "worst_lateness_ms"}


def flatten(data: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in data.items():
        if not prefix and k in _SKIP:
            continue
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def make_row(index: int, variables: dict[str, str], robot: str | None, result: dict[str, Any]) -> dict[str, Any]:
    """The row of one run: run, the parameters (numbers as numbers), status, error, wall_s, the figures."""
    row: dict[str, Any] = {"run": index}
    for k, v in variables.items():
        row[k] = _number_or_text(v)
    summary = flatten(result.get("summary") or {})
    name = summary.pop("robot", None)  # a swept robot keeps the value given (a .toml path stays a path)
    row["robot"] = variables.get("robot") or robot or name or "talos"
    row["status"] = result["status"]
    row["error"] = result.get("error")
    row["run_wall_s"] = result.get("wall_s")
    for k, v in summary.items():
        row.setdefault(k, v)
    return row


def _number_or_text(v: str) -> Any:
    try:
        x = float(v)
    except ValueError:
        return v
    if not math.isfinite(x):
        return v
    return int(x) if x.is_integer() and "." not in v and "e" not in v.lower() else x


def write_rows(path: str, rows: list[dict[str, Any]], meta: dict[str, Any]) -> None:
    """`.csv`: a header of every column any row has; otherwise JSON {"sweep": meta, "rows": rows}."""
    p = Path(path)
    if p.suffix.lower() == ".csv":
        columns: list[str] = []
        for r in rows:
            columns.extend(k for k in r if k not in columns)
        with p.open("w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=columns)
            w.writeheader()
            for r in rows:
                w.writerow({k: json.dumps(v) if isinstance(v, (list, dict)) else v for k, v in r.items()})
    else:
        p.write_text(json.dumps({"sweep": meta, "rows": rows}, indent=1, default=_jsonable) + "\n")


def _jsonable(x: Any) -> Any:
    item = getattr(x, "item", None)
    if callable(item):
        return item()
    tolist = getattr(x, "tolist", None)
    return tolist() if callable(tolist) else str(x)


_STYLE = {"ok": "green", "fell": "red", "failed": "magenta", "timed out": "yellow"}


def table(rows: list[dict[str, Any]], param_names: list[str]) -> Table:
    """The terminal table: a line per run, parameters, status and the main figures."""
    t = Table(show_lines=False, header_style="bold")
    names = [n for n in param_names if n != "robot"]
    t.add_column("run", justify="right")
    t.add_column("robot")
    for n in names:
        t.add_column(n, justify="right")
    t.add_column("status")
    figures = [f for f in _TABLE_FIGURES if any(r.get(f[0]) is not None for r in rows)]
    for f in figures:
        t.add_column(f[1], justify="right")
    for r in sorted(rows, key=lambda r: r["run"]):
        cells = [str(r["run"]), str(r.get("robot", ""))] + [str(r.get(n, "")) for n in names]
        cells.append(f"[{_STYLE.get(r['status'], 'white')}]{r['status']}[/]")
        for key, _title, fmt, *scale in figures:
            v = r.get(key)
            cells.append(fmt.format(v * (scale[0] if scale else 1)) if isinstance(v, (int, float)) else "")
        t.add_row(*cells)
    return t


def counts(rows: list[dict[str, Any]]) -> dict[str, int]:
    out: dict[str, int] = {}
    for r in rows:
        out[r["status"]] = out.get(r["status"], 0) + 1
    return out
