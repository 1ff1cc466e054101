"""``auvsym simulate MISSION.toml``: run a mission, print a summary, write results and plots."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ._common import Output, check_files, declare_files

EXIT_INTERRUPTED = 130  # as auvsym.cli.main (and the shell) for Ctrl-C


def register(sub) -> None:
    parser = sub.add_parser("simulate", help="simulate a mission file (commands, CSV log replay, waypoints)")
    parser.add_argument("mission", help="mission TOML file")
    parser.add_argument("--vehicle", help="bundled vehicle name or vehicle TOML (overrides the mission's)")
    parser.add_argument("--out", help="write results: .csv (all columns), .log.csv (log contract) or .nc (NetCDF)")
    parser.add_argument("--plot", metavar="DIR", help="write motion, actuator and 3D-track PNG plots into DIR")
    parser.add_argument("--duration", type=float, help="override the mission duration [s]")
    parser.add_argument("--no-compile", action="store_true", help="use the CasADi virtual machine, no C compiler")
    parser.add_argument("--autopilot", metavar="FILE",
                        help="fly these autopilot settings (a TOML file, e.g. from `auvsym tune --out`) instead of "
                             "the mission's")
    parser.set_defaults(run=_run)
    declare_files(parser, inputs=("mission", "vehicle", "autopilot"),
                  outputs=(Output("out", (".csv", ".log.csv", ".nc")), Output("plot", folder=True)))


def _run(args) -> int:
    from ..sim import load_mission, simulate
    from ..sim.autopilots import load_autopilot

    mission = load_mission(args.mission)
    check_files(args, {"mission's log": mission.log.path} if mission.log is not None else None)
    model = mission.build_model(args.vehicle)
    autopilot = load_autopilot(args.autopilot) if args.autopilot else None
    result = simulate(model, mission, duration=args.duration, compiled=not args.no_compile, progress=None,
                      autopilot=autopilot)
    final = result.final_state
    summary = {"status": result.status, "time_s": float(result.time[-1]),
               "final": {k: round(v, 6) for k, v in final.items()}}
    if result.message:
        summary["message"] = result.message
    if result.warnings:
        summary["warnings"] = result.warnings
    if result.log is not None and result.log.track:
        summary["error_vs_log"] = result.compare()
    print(json.dumps(summary, indent=2))
    if args.out:
        out = Path(args.out)
        if out.name.endswith(".log.csv"):
            result.to_csv(out, columns="log")
        elif out.suffix == ".csv":
            result.to_csv(out)
        elif out.suffix == ".nc":
            result.to_netcdf(out)
        else:
            raise ValueError(f"--out {out}: unknown format; use .csv, .log.csv or .nc")
    if args.plot:
        from ..sim.plots import save_plots

        save_plots(result, args.plot, title=mission.title or Path(args.mission).stem)
    if result.status == "interrupted":  # Ctrl-C: the steps done were written above; exit as interrupted
        print(f"auvsym simulate: {result.message}", file=sys.stderr)
        return EXIT_INTERRUPTED
    return 0 if result.status != "diverged" else 3
