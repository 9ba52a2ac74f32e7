"""`sotshell plot TRACEDIR [-o out.png]`: the picture of a traced walk (see sotshell/walking/plot.py).

Trace the walk in the script first, e.g.

    new Tracer tr
    tr.add pg.comref comref
    tr.add pg.zmpref zmpref
    tr.add pg.leftfootref leftfootref
    tr.add pg.rightfootref rightfootref
    tr.add OpenHRP.zmp zmp
    tr.add dynMeasured.com com
    tr.open /tmp/walk/
    tr.start
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="sotshell plot", description="Plot a walk recorded by a Tracer: footprints, "
                                "CoM and ZMP (reference and measured) from above, and over time, as PNG.")
    p.add_argument("tracedir", metavar="TRACEDIR", help="the Tracer's directory (one file per signal), or its "
                   "rosbag2 recording (.mcap file or its directory)")
    p.add_argument("-o", "--output", metavar="OUT.png", default=None, help="the picture (default TRACEDIR/walk.png)")
    p.add_argument("--dt", type=float, default=0.005, help="seconds per traced tick (default 0.005)")
    p.add_argument("--foot", type=float, nargs=2, metavar=("LENGTH", "WIDTH"), default=(0.21, 0.13),
                   help="sole size for the footprints, m (default Talos: 0.21 0.13)")
    return p


def main(argv: list[str] | None = None) -> int:
    """Run the command; 0 on success, 1 on a user error (printed, no traceback), 2 on bad arguments."""
    args = _parser().parse_args(sys.argv[1:] if argv is None else argv)
    from ..walking.plot import MissingPlotDependency, plot_trace_dir

    trace = Path(args.tracedir)  # a directory, or a recording's .mcap file
    out = Path(args.output) if args.output else (trace.parent if trace.is_file() else trace) / "walk.png"
    if not (args.dt > 0):
        print(f"sotshell plot: error: --dt must be a positive number of seconds, got {args.dt}", file=sys.stderr)
        return 2
    try:
        path = plot_trace_dir(args.tracedir, out, dt=args.dt, foot_size=(args.foot[0], args.foot[1]))
    except (MissingPlotDependency, OSError, ValueError) as e:
        print(f"sotshell plot: error: {e}", file=sys.stderr)
        return 1
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
