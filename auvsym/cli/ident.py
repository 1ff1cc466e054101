"""``auvsym fit-thrust`` and ``auvsym identify``: calibrate a vehicle table from measured data.

Both print their checks and exit 1 without writing when the fit is not to be trusted (not converged,
a failed gate, a prior-data conflict, a lack of fit); ``--accept-poor-fit`` writes such a fit (never
a non-converged one) with its confidence lowered, and exits 0.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from ..errors import AuvsymError
from ..ident.options import DEFAULT_NOISE, DEFAULT_STARTS, LAWS
from ._common import FIGURE_SUFFIXES, Output, declare_files

#: Exit code of a fit that is not to be trusted (nothing written).
EXIT_UNTRUSTED = 1


def register(sub) -> None:
    thrust = sub.add_parser("fit-thrust",
                            help="fit a propeller or CTT force law to thrust-stand data (CSV: rpm, force)")
    thrust.add_argument("data", type=Path, help="CSV with a header row and columns rpm [RPM], force [N]")
    thrust.add_argument("--law", choices=tuple(LAWS), required=True,
                        help="propeller: F = c_prop n|n|; ctt_vertical: F = k_down n^2 (n > 0), -k_up n^2 (n < 0); "
                             "ctt_horizontal: F = k_hctt n|n|")
    thrust.add_argument("--vehicle", default="remus100_cavr", help="base vehicle (bundled name or TOML path)")
    thrust.add_argument("--out", type=Path, help="write a vehicle variant file with the fitted entries")
    thrust.add_argument("--name", help="[vehicle] name of the variant (default: the --out file stem)")
    thrust.add_argument("--plot", type=Path, help="save a data-vs-fit plot (PNG, PDF, SVG)")
    thrust.add_argument("--no-offset", action="store_true",
                        help="fit without the stand's zero reading (default: an offset is fitted and reported)")
    thrust.add_argument("--noise-abs", type=float, metavar="N",
                        help="absolute force noise [N] (with --noise-rel; default: the noise model is estimated)")
    thrust.add_argument("--noise-rel", type=float, metavar="FRACTION", default=0.0,
                        help="noise as a fraction of the force (with --noise-abs; default 0)")
    thrust.add_argument("--accept-poor-fit", action="store_true",
                        help="write a fit that failed its checks (lack of fit), with its confidence lowered")
    thrust.set_defaults(run=_fit_thrust)
    declare_files(thrust, inputs=("data", "vehicle"),
                  outputs=(Output("out", (".toml",), table=True), Output("plot", FIGURE_SUFFIXES)))

    ident = sub.add_parser("identify", help="identify coefficients from a logged mission (multiple shooting)")
    ident.add_argument("log", type=Path, help="mission log CSV (time, commands, measured depth/pitch/heading/speed)")
    ident.add_argument("--vehicle", default="remus100_cavr", help="vehicle giving the prior values (name or TOML path)")
    ident.add_argument("--params", required=True, help="comma-separated coefficients, e.g. Zww,Mqq,M_PB")
    ident.add_argument("--out", type=Path, help="write a vehicle variant with the identifiable coefficients")
    ident.add_argument("--name", help="[vehicle] name of the variant (default: the --out file stem)")
    ident.add_argument("--command", action="append", metavar="COLUMN=VALUE",
                       help="an actuator command the log does not have, held constant (e.g. rudder_deg=0); "
                            "repeat for several")
    ident.add_argument("--dof", type=int, choices=(3, 6),
                       help="model (default: 3 unless a coefficient or command needs 6)")
    ident.add_argument("--interval", type=float, default=2.0, help="shooting interval [s] (default 2)")
    ident.add_argument("--window", metavar="START:STOP",
                       help="use only the samples with START <= time <= STOP [s, log clock] (e.g. the submerged part)")
    ident.add_argument("--split", type=float, default=0.7,
                       help="fit on this leading fraction of the log, validate on the rest (1 = fit on all)")
    ident.add_argument("--no-prior", action="store_true", help="no regularisation towards the table values")
    ident.add_argument("--starts", type=int, default=DEFAULT_STARTS,
                       help=f"local solves: the table values and a Latin hypercube (default {DEFAULT_STARTS})")
    ident.add_argument("--workers", type=int, default=1, help="threads for the starts (default 1)")
    ident.add_argument("--max-iter", type=int, default=100, help="iterations per start (default 100)")
    ident.add_argument("--rel-tol", type=float, default=0.2,
                       help="write a coefficient the data alone give to this fraction of itself (default 0.2)")
    ident.add_argument("--plot", type=Path, help="save the per-channel residual plot (PNG, PDF, SVG)")
    ident.add_argument("--accept-poor-fit", action="store_true",
                       help="write a converged fit that failed its checks, with its confidence lowered")
    ident.add_argument("--depth-noise", type=float, default=DEFAULT_NOISE["z"], help="depth noise std [m]")
    ident.add_argument("--pitch-noise-deg", type=float, default=math.degrees(DEFAULT_NOISE["theta"]),
                       help="pitch noise std [deg]")
    ident.add_argument("--heading-noise-deg", type=float, default=math.degrees(DEFAULT_NOISE["psi"]),
                       help="heading noise std [deg]")
    ident.add_argument("--speed-noise", type=float, default=DEFAULT_NOISE["u"], help="speed noise std [m/s]")
    ident.set_defaults(run=_identify)
    declare_files(ident, inputs=("log", "vehicle"),
                  outputs=(Output("out", (".toml",), table=True), Output("plot", FIGURE_SUFFIXES)))


def _refuse(command: str, what: str, problems: list[str]) -> int:
    print(f"auvsym {command}: {what}: {'; '.join(problems)}. Nothing written"
          + (" (--accept-poor-fit writes it with its confidence lowered)" if what != "did not converge" else ""),
          file=sys.stderr)
    return EXIT_UNTRUSTED


def _fit_thrust(args) -> int:
    from ..ident.thrust import fit_thrust_file
    from ..ident.variant import write_variant

    if args.noise_abs is None and args.noise_rel:
        raise AuvsymError("--noise-rel needs --noise-abs (the absolute part of the noise model)")
    noise = None if args.noise_abs is None else (args.noise_abs, args.noise_rel)
    fit = fit_thrust_file(args.data, args.law, offset=not args.no_offset, noise=noise)
    print(fit.summary())
    if args.plot:
        print(f"wrote {fit.plot(args.plot)}")
    problems = fit.problems()
    if problems and not args.accept_poor_fit:
        return _refuse("fit-thrust", "the fit failed its checks", problems)
    if args.out:
        write_variant(args.out, args.vehicle, fit.entries(), name=args.name, checks=fit.checks_summary(),
                      description=f"{args.vehicle} with the {args.law} law fitted to {args.data.name}: "
                                  f"{fit.checks_summary()}")
        print(f"wrote {args.out} (base {args.vehicle})")
    if problems:
        print(f"auvsym fit-thrust: warning: written with its confidence lowered: {'; '.join(problems)}",
              file=sys.stderr)
    return 0


def _window(text: str) -> tuple[float, float]:
    start, sep, stop = text.partition(":")
    try:
        window = float(start), float(stop)
    except ValueError:
        window = None
    if not sep or window is None or not all(map(math.isfinite, window)) or window[0] >= window[1]:
        raise AuvsymError(f"--window must be START:STOP in seconds with START < STOP, got {text!r}")
    return window


def _identify(args) -> int:
    from ..ident.log import MissionLog, parse_constants
    from ..ident.trajectory import depth_error, identify
    from ..ident.variant import write_variant
    from ..sim.commands import read_log
    from ..vehicle import load_vehicle

    if not 0.0 < args.split <= 1.0:
        raise AuvsymError(f"--split must be in (0, 1], got {args.split}")
    if args.interval <= 0:
        raise AuvsymError(f"--interval must be > 0 s, got {args.interval}")
    for option in ("starts", "workers", "max_iter"):
        if getattr(args, option) < 1:
            raise AuvsymError(f"--{option.replace('_', '-')} must be >= 1, got {getattr(args, option)}")
    if not args.rel_tol > 0:
        raise AuvsymError(f"--rel-tol must be > 0, got {args.rel_tol}")
    names = [n.strip() for n in args.params.split(",") if n.strip()]
    vehicle = load_vehicle(args.vehicle)
    log = MissionLog.from_log(read_log(args.log), constants=parse_constants(args.command))
    if args.window:
        log = log.slice(*_window(args.window))
    noise = {"z": args.depth_noise, "theta": math.radians(args.pitch_noise_deg),
             "psi": math.radians(args.heading_noise_deg), "u": args.speed_noise}
    split_time = log.time[0] + args.split * (log.time[-1] - log.time[0])
    fit_part = log if args.split == 1.0 else log.slice(log.time[0], split_time)
    result = identify(fit_part, vehicle, names, dof=args.dof, interval=args.interval, noise=noise,
                      prior=not args.no_prior, rel_tol=args.rel_tol, starts=args.starts, workers=args.workers,
                      max_iter=args.max_iter, progress=True)
    print(result.report())
    if args.plot:
        print(f"wrote {result.plot_residuals(args.plot)}")
    if not result.success:
        reasons = [result.multistart.optima[result.multistart.best].message, result.surface_note()]
        return _refuse("identify", "did not converge", [r for r in reasons if r])
    if args.split < 1.0 and "z" in log.track:
        check = log.slice(split_time, log.time[-1])
        before = depth_error(result.model, check, result.model.param_values(vehicle))
        after = depth_error(result.model, check, result.fitted_parameters)  # what would be written
        print(f"validation on t > {split_time:.1f} s (initial state fitted on its first 10 s), "
              "depth error predicted - measured:")
        print(f"  table values:  {before}")
        print(f"  fitted values: {after}")
    problems = result.problems()
    if problems and not args.accept_poor_fit:
        return _refuse("identify", "the fit failed its checks", problems)
    if args.out:
        entries = result.entries()
        if not entries:
            raise AuvsymError("no coefficient is identifiable from this log; nothing written")
        keys = ", ".join(e.key for e in entries)
        write_variant(args.out, args.vehicle, entries, name=args.name, checks=result.checks_summary(),
                      description=f"{args.vehicle} with {keys} identified from {args.log.name}: "
                                  f"{result.checks_summary()}")
        print(f"wrote {args.out} ({keys}; base {args.vehicle})")
    if problems:
        print(f"auvsym identify: warning: the fit failed its checks ({'; '.join(problems)}); "
              "written with its confidence lowered", file=sys.stderr)
    return 0
