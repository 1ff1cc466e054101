"""``auvsym bench``: time the generated code against a plain-numpy baseline on this machine."""

from __future__ import annotations

from ..codegen.background import background_builds


def register(sub) -> None:
    parser = sub.add_parser("bench", help="time the generated code against a numpy baseline",
                            description="Compiled RHS and Jacobian evaluations, a long RK4 rollout in one call, "
                                        "cold compile and warm cache load, each next to its target and to a "
                                        "plain-numpy implementation measured in the same run.")
    parser.add_argument("--vehicle", default="remus100_cavr", help="bundled vehicle name or TOML path")
    parser.add_argument("--dof", type=int, choices=(3, 6), default=6)
    parser.add_argument("--steps", type=int, default=100_000, help="rollout steps (default 100000)")
    parser.add_argument("--dt", type=float, default=0.01, help="rollout step [s] (default 0.01)")
    parser.add_argument("--baseline-steps", type=int, default=500,
                        help="steps the numpy loop runs; its time is scaled to --steps (default 500)")
    parser.add_argument("--repeats", type=int, default=5, help="compiled figures are the best of this many")
    parser.set_defaults(run=_run)


def _run(args) -> int:
    from ..codegen.benchmark import format_report, run_benchmarks

    for name in ("steps", "baseline_steps", "repeats"):
        if getattr(args, name) < 1:
            raise ValueError(f"--{name.replace('_', '-')} must be at least 1, got {getattr(args, name)}")
    if not args.dt > 0:
        raise ValueError(f"--dt must be positive, got {args.dt}")
    with background_builds(False):  # it times the compiled code and the compile itself
        rows = run_benchmarks(args.vehicle, args.dof, steps=args.steps, dt=args.dt,
                              baseline_steps=min(args.baseline_steps, args.steps), repeats=args.repeats, progress=True)
    print(format_report(rows))
    return 0
