"""The graph as Graphviz dot (the paper's Fig. 1): a box per entity, an edge per plug labelled with the two
signal names, feature -> task links, each stack of tasks as a cluster in priority order."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

from ..errors import ArgError
from ..graph.pool import Pool
from ..graph.signal import Input

_RENDERED = {".svg": "svg", ".png": "png", ".pdf": "pdf", ".jpg": "jpg", ".jpeg": "jpg"}


def _q(text: str) -> str:
    """A dot string: quotes and backslashes escaped, new lines as dot's \\n."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def to_dot(pool: Pool) -> str:
    lines = ["digraph sot {", "  rankdir=LR;", '  node [shape=box, style="rounded,filled", fillcolor="#f4f4f4", '
             'fontname="Helvetica"];', '  edge [fontname="Helvetica", fontsize=9];']
    clustered: set[str] = set()
    for e in pool.entities.values():
        for i, (title, members) in enumerate(e.graph_clusters()):
            lines.append(f"  subgraph {_q('cluster_' + e.name + str(i))} {{")
            lines.append(f'    label={_q(title)}; style="rounded"; color="#3060a0";')
            for rank, m in enumerate(members, 1):
                lines.append(f"    {_q(m.name)} [label={_q(f'{rank}. {m.name}' + chr(10) + f'({m.class_name})')},"
                             f' fillcolor="#dde8f8"];')
                clustered.add(m.name)
            for a, b in zip(members, members[1:]):
                lines.append(f'    {_q(a.name)} -> {_q(b.name)} [style=dotted, arrowhead=none, label="priority"];')
            lines.append("  }")
    for e in pool.entities.values():
        if e.name not in clustered:
            lines.append(f"  {_q(e.name)} [label={_q(e.name + chr(10) + '(' + e.class_name + ')')}];")
    for e in pool.entities.values():
        for s in e.signals.values():
            if isinstance(s, Input) and s.source is not None:
                src = s.source
                lines.append(f"  {_q(src.entity.name)} -> {_q(e.name)} [label={_q(src.name + ' -> ' + s.name)}];")
        for other, label in e.graph_links():
            lines.append(f'  {_q(other.name)} -> {_q(e.name)} [style=dashed, color="#707070", label={_q(label)}];')
    lines.append("}")
    return "\n".join(lines) + "\n"


def write_graph(pool: Pool, path: str) -> str:
    """Write dot, or render it through Graphviz's `dot` for .svg/.png/.pdf; returns a short message."""
    target = Path(path)
    dot = to_dot(pool)
    fmt = _RENDERED.get(target.suffix.lower())
    if fmt is None:
        target.write_text(dot)
        return ""
    exe = shutil.which("dot")
    if exe is None:
        raise ArgError(f"cannot render '{path}': the Graphviz 'dot' program is not installed "
                       f"(Debian: apt-get install graphviz); 'writegraph {target.with_suffix('.dot')}' writes the "
                       f"dot text without it")
    done = subprocess.run([exe, f"-T{fmt}", "-o", str(target)], input=dot, text=True, capture_output=True)
    if done.returncode != 0:
        raise ArgError(f"Graphviz failed to render '{path}': {done.stderr.strip()}")
    return ""
