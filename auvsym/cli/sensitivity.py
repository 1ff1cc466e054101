"""``auvsym sensitivity NAME --outcome steady_speed --rpm 1500``: which coefficients an outcome depends on."""

from __future__ import annotations

import math

from ..analysis.options import OUTCOME_NAMES


def register(sub) -> None:
    parser = sub.add_parser("sensitivity", help="rank the coefficients by their effect on an outcome, "
                                                "with each one's confidence")
    parser.add_argument("name", help="bundled vehicle name or vehicle TOML path")
    parser.add_argument("--outcome", choices=OUTCOME_NAMES, default="steady_speed")
    parser.add_argument("--rpm", type=float, default=1500.0, help="propeller speed [RPM] (default 1500)")
    parser.add_argument("--delta-s", type=float, default=0.0, metavar="DEG",
                        help="stern-plane angle [deg] for trim outcomes (default 0)")
    parser.add_argument("--rank", choices=("relative", "impact", "derivative"), default="relative",
                        help="relative: |p dy/dp / y|; impact: relative x assumed spread of the confidence level")
    parser.add_argument("--top", type=int, default=15, help="rows to show (default 15)")
    parser.add_argument("--all", action="store_true", help="show every coefficient, including zero derivatives")
    parser.add_argument("--model-only", action="store_true",
                        help="only model coefficients (not the table inputs behind derived ones)")
    parser.set_defaults(run=_run)


def _run(args) -> int:
    from ..analysis.sensitivity import sensitivity
    from ..vehicle import load_vehicle

    if args.top < 1:
        raise ValueError(f"--top must be at least 1, got {args.top}")
    for name in ("rpm", "delta_s"):
        if not math.isfinite(getattr(args, name)):
            raise ValueError(f"--{name.replace('_', '-')} must be a finite number, got {getattr(args, name)}")
    vehicle = load_vehicle(args.name)
    low, high = vehicle.get("n_prop_range", (-math.inf, math.inf))
    if not low <= args.rpm <= high or args.rpm <= 0:
        raise ValueError(f"--rpm {args.rpm:g} is outside the propeller range of {vehicle.name} "
                         f"(0, {high:g}] RPM (n_prop_range)")
    report = sensitivity(vehicle, args.outcome, rpm=args.rpm, delta_s=math.radians(args.delta_s),
                         through_derived=not args.model_only)
    print(report.table(top=None if args.all else args.top, by=args.rank, include_zero=args.all))
    return 0
