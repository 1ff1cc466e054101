"""``auvsym reynolds NAME``: Reynolds number over the speed range and the constant-drag verdict (seed 2.5, 9.1)."""

from __future__ import annotations

from pathlib import Path

from ._common import FIGURE_SUFFIXES, Output, declare_files, save_figure


def register(sub) -> None:
    parser = sub.add_parser("reynolds", help="Reynolds number vs speed and where constant C_d holds (seed 2.19, 9.1)")
    parser.add_argument("name", help="bundled vehicle name or vehicle TOML path")
    parser.add_argument("--speeds", nargs=3, type=float, metavar=("MIN", "MAX", "N"),
                        help="speed grid [m/s] (default: 0 to the steady speed at full propeller)")
    parser.add_argument("--rows", type=int, default=9, help="speeds listed in the table (default 9)")
    parser.add_argument("--plot", type=Path, metavar="FILE", help="write seed Figs. 2.2/2.3 (.png, .pdf or .svg)")
    parser.set_defaults(run=_run)
    declare_files(parser, inputs=("name",), outputs=(Output("plot", FIGURE_SUFFIXES),))


def _run(args) -> int:
    import numpy as np

    from ..analysis.reynolds import plot_reynolds, reynolds_analysis
    from ..vehicle import load_vehicle

    speeds = None
    if args.speeds:
        low, high, count = args.speeds
        if not (0 <= low < high) or count != int(count) or not 2 <= count <= 100_000:
            raise ValueError(f"--speeds MIN MAX N needs 0 <= MIN < MAX and an integer 2 <= N <= 100000, "
                             f"got {low:g} {high:g} {count:g}")
        speeds = np.linspace(low, high, int(count))
    if args.rows < 1:
        raise ValueError(f"--rows must be at least 1, got {args.rows}")
    analysis = reynolds_analysis(load_vehicle(args.name), speeds)
    print(analysis.summary(args.rows))
    if args.plot:
        save_figure(plot_reynolds(analysis), args.plot)
        print(f"wrote {args.plot}")
    return 0
