"""``auvsym trim``, ``auvsym linearize`` and ``auvsym tune``: trim points, linear models across speed (with
units, named modes, .npz/.mat/.json export) and autopilot design (depth and heading PIDs and LQI on the sampled
loop, robust verification in the simulator, gain schedules)."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from .. import __version__
from ..linear.options import ACTUATOR_SETS, AXES, LINEAR_FORMATS
from ._common import Output, declare_files

if TYPE_CHECKING:
    import numpy as np

    from ..linear import PidSpec

#: Controllers of ``auvsym tune`` by axis (the first is the default).
TUNE_CONTROLLERS = {"depth": ("vctt", "fins", "combined"), "heading": ("rudder", "hctt", "combined")}
_RATES = (1, 2, 4, 5, 10, 20, 25, 50, 100)


def register(sub) -> None:
    p = sub.add_parser("trim", help="trim for a speed and depth within the actuator limits")
    _common(p)
    p.add_argument("--speed", type=float, required=True, help="surge speed [m/s]")
    p.add_argument("--turn-rate", type=float, default=0.0, help="heading rate [deg/s] (6DOF)")
    p.add_argument("--json", action="store_true", help="print the trim as JSON")
    p.set_defaults(run=_run_trim)

    p = sub.add_parser("linearize", help="trim and linearise over a speed grid; name the modes; export A, B, C, D")
    _common(p)
    p.add_argument("--speeds", default="0:2:0.1", help="START:STOP:STEP [m/s], STOP included (default 0:2:0.1)")
    p.add_argument("--omega", type=float, default=0.1, help="frequency of the depth-authority amplitude [rad/s]")
    p.add_argument("--modes", action="store_true",
                   help="print every mode at every speed (name, eigenvalue, time constant or frequency and damping)")
    p.add_argument("--plot", type=Path, metavar="DIR", help="write eigenvalue, authority and Bode plots here")
    p.add_argument("--bode-speeds", metavar="U1,U2,...",
                   help="speeds [m/s] of the Bode plots (default: first, quarter, middle and last grid speed)")
    p.add_argument("--out", type=Path, metavar="FILE",
                   help="write A, B, C, D per speed with the names and units of every state, input and output "
                        "(.npz, .mat or .json)")
    p.set_defaults(run=_run_linearize)
    declare_files(p, inputs=("name",), outputs=(Output("out", LINEAR_FORMATS), Output("plot", folder=True)))

    p = sub.add_parser("tune", help="design a depth or heading autopilot on the sampled linear loop and verify it on "
                                    "the nonlinear model")
    _common(p, actuators=False)
    p.add_argument("--axis", choices=tuple(AXES), default="depth", help="the autopilot to design (default depth)")
    p.add_argument("--controller", choices=sorted({c for cs in TUNE_CONTROLLERS.values() for c in cs}),
                   help="depth: vctt (default; combined for a schedule), fins, combined; heading: rudder (default), "
                        "hctt, combined")
    speed = p.add_mutually_exclusive_group(required=True)
    speed.add_argument("--speed", type=float, help="design speed [m/s]")
    speed.add_argument("--speeds", help="gain schedule over START:STOP:STEP [m/s] (STOP included)")
    p.add_argument("--lqi", action="store_true", help="also design an LQI (python-control dlqr with integral "
                                                      "action) and compare it with the PID on the same checks")
    p.add_argument("--rate", type=float, help="autopilot sample rate [Hz] (default 10; one of 1, 2, 4, 5, 10, 20, "
                                              "25, 50, 100)")
    p.add_argument("--delay", type=int, choices=(0, 1), default=1, help="samples of computation delay (default 1)")
    p.add_argument("--depth-noise", type=float, default=0.0, metavar="M",
                   help="depth sensor noise, 1 sigma per sample [m] (depth axis)")
    p.add_argument("--heading-noise", type=float, default=0.0, metavar="DEG",
                   help="heading sensor noise, 1 sigma per sample [deg] (heading axis)")
    p.add_argument("--max-jitter", type=float, default=2.0, metavar="PERCENT",
                   help="largest RMS command the noise may cause [%% of full scale] (default 2)")
    p.add_argument("--objective", choices=("fastest", "itae"), default="fastest",
                   help="among the designs meeting every bound: the fastest crossover, or the least ITAE")
    p.add_argument("--pm", type=float, default=45.0, help="minimum phase margin [deg]")
    p.add_argument("--gm", type=float, default=6.0, help="minimum gain margin [dB]")
    p.add_argument("--overshoot", type=float, help="maximum overshoot [%%] (default 20; 30 for a schedule)")
    p.add_argument("--step", type=float, help="reference step [m or deg] (default 1 m, 30 deg)")
    p.add_argument("--settling", type=float, help="maximum 2%% settling time [s]")
    p.add_argument("--check-steps", metavar="S1,S2,...",
                   help="steps [m or deg] of the robust verification (default 0.5,2,5 m or 10,30,90 deg)")
    p.add_argument("--coefficient-sets", type=int, default=8, metavar="N",
                   help="coefficient sets perturbed by their confidence grades in the robust verification "
                        "(default 8; 0 for none)")
    p.add_argument("--perturbation", type=float, default=1.0, metavar="SCALE",
                   help="factor on every grade's relative standard deviation (default 1)")
    p.add_argument("--no-robust", action="store_true", help="skip the robust verification")
    p.add_argument("--max-excursion", type=float, default=0.5, metavar="M",
                   help="schedule: largest depth excursion allowed while slowing through the hand-over [m]")
    p.add_argument("--out", type=Path, metavar="FILE",
                   help="write the design (or the schedule) as an autopilot file (.toml) that a mission "
                        "(autopilot = \"FILE\") or `auvsym simulate MISSION --autopilot FILE` flies")
    p.add_argument("--plot", type=Path, metavar="DIR",
                   help="write the loop, sensitivity S, T and noise-to-actuator magnitudes (across speed for a "
                        "schedule) here")
    p.set_defaults(run=_run_tune)
    declare_files(p, inputs=("name",), outputs=(Output("out", (".toml",)), Output("plot", folder=True)))


def _common(p, actuators: bool = True) -> None:
    p.add_argument("name", help="bundled vehicle name or vehicle TOML path")
    p.add_argument("--dof", type=int, choices=(3, 6), default=6)
    p.add_argument("--depth", type=float, default=10.0, help="depth [m, positive down]")
    if actuators:
        p.add_argument("--actuators", choices=tuple(ACTUATOR_SETS), default="both",
                       help="actuators trim may use besides the propeller (default both)")


def _model(args):
    from ..model import build_model
    from ..vehicle import load_vehicle

    return build_model(load_vehicle(args.name), dof=args.dof)


def _run_trim(args) -> int:
    from ..linear import TrimInfeasibleError, trim

    model = _model(args)
    try:
        op = trim(model, args.speed, args.depth, turn_rate=math.radians(args.turn_rate), actuators=args.actuators)
    except TrimInfeasibleError as exc:
        # A computed answer ("no trim exists"), not a failure: exit 1, distinct from bad input (2) and bugs (3).
        print(f"auvsym trim: infeasible: {exc}")
        return 1
    summary = {k: float(v) for k, v in op.summary().items()}
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        for key, value in summary.items():
            print(f"{key:>14s}  {value:.6g}")
    return 0


def parse_speeds(text: str) -> np.ndarray:
    """``"START:STOP:STEP"`` (STOP included) or a single speed, as an array [m/s]."""
    import numpy as np

    try:
        parts = [float(p) for p in text.split(":")]
    except ValueError:
        raise ValueError(f"--speeds {text!r}: expected START:STOP:STEP in m/s, e.g. 0:2:0.1") from None
    if len(parts) == 1:
        parts = [parts[0], parts[0], 1.0]
    if len(parts) != 3 or parts[2] <= 0 or parts[0] < 0 or parts[1] < parts[0]:
        raise ValueError(f"--speeds {text!r}: expected START:STOP:STEP with 0 <= START <= STOP and STEP > 0")
    speeds = np.round(np.arange(parts[0], parts[1] + parts[2] / 2, parts[2]), 9)
    if speeds.size > 10000:
        raise ValueError(f"--speeds {text!r}: {speeds.size} speeds, at most 10000")
    return speeds


def _unstable_modes(sys) -> str:
    from ..linear import modes

    names = [f"{m['name']} {m['eigenvalue'].real:+.3g}" for m in modes(sys)
             if m["eigenvalue"].real > 1e-9 and m["eigenvalue"].imag >= 0]
    return ", ".join(names) or "-"


def _run_linearize(args) -> int:
    from ..linear import authority_sweep, controllability, crossover_speed, linearize_sweep, modes, trim_sweep
    from ..linear.analysis import mode_summary
    from ..linear.export import export_linear_models

    speeds = parse_speeds(args.speeds)
    model = _model(args)
    ops = trim_sweep(model, speeds, args.depth, actuators=args.actuators, progress=True)
    feasible = [op for op in ops if op.feasible]
    for op in ops:
        if not op.feasible:
            print(f"{op.speed:6.3f} m/s: no trim with '{args.actuators}' ({'; '.join(op.binding) or 'no authority'})")
    systems = linearize_sweep(model, feasible)
    has_vctt = "n_vctt_fwd" in model.input_names and model.vehicle["k_down"] > 0
    authorities = authority_sweep(model, feasible, systems, args.omega) if has_vctt else []
    header = f"{'u [m/s]':>8s} {'max Re':>9s}"
    if authorities:
        header += f" {'fins dz':>9s} {'vctt dz':>9s}"
    print(header + f" {'fins ctrb':>9s}  unstable modes [1/s]")
    for k, (op, sys) in enumerate(zip(feasible, systems, strict=True)):
        m = modes(sys)
        fins = controllability(sys, ["delta_s"])
        row = f"{op.speed:8.3f} {max(x['eigenvalue'].real for x in m):9.4f}"
        if authorities:
            row += f" {authorities[k].fins:9.4f} {authorities[k].vctt:9.4f}"
        print(row + f" {'yes' if fins['full'] else 'no':>9s}  {_unstable_modes(sys)}")
    if args.modes:
        for op, sys in zip(feasible, systems, strict=True):
            print(f"modes at {op.speed:g} m/s:")
            for line in mode_summary(sys):
                print(f"  {line}")
    crossover = crossover_speed(authorities) if authorities else None
    if authorities:
        print(f"stern plane overtakes the VCTTs (depth amplitude at {args.omega:g} rad/s): "
              + (f"{crossover:.3f} m/s" if crossover is not None else "not on this grid"))
        heave = crossover_speed(authorities, "heave")
        print("stern plane overtakes the VCTTs (full-scale heave force): "
              + (f"{heave:.3f} m/s" if heave is not None else "not on this grid"))
    if args.out:
        export_linear_models(args.out, feasible, systems)
        print(f"wrote {args.out} (A, B, C, D at {len(feasible)} speeds with state, input and output names and units)")
    if args.plot:
        from ..linear.plots import plot_authority, plot_depth_bode, plot_eigenvalues, plot_heading_bode

        args.plot.mkdir(parents=True, exist_ok=True)
        written = [plot_eigenvalues(systems, [op.speed for op in feasible], args.plot / "eigenvalues.png")]
        chosen = _bode_points(args.bode_speeds, feasible)
        if authorities:
            written.append(plot_authority(authorities, args.plot / "authority.png", crossover))
            written.append(plot_depth_bode(model, chosen, args.plot / "bode_depth.png"))
        if "psi" in model.state_names:
            written.append(plot_heading_bode(model, chosen, args.plot / "bode_heading.png"))
        for path in written:
            print(f"wrote {path}")
    return 0


def _bode_points(text, ops):
    """Operating points nearest the requested Bode speeds (or a default spread over the grid)."""
    if not text:
        return [ops[k] for k in sorted({0, len(ops) // 4, len(ops) // 2, len(ops) - 1})]
    try:
        wanted = [float(v) for v in text.split(",")]
    except ValueError:
        raise ValueError(f"--bode-speeds {text!r}: expected comma-separated speeds in m/s, e.g. 0.3,1,2") from None
    return [min(ops, key=lambda op: abs(op.speed - u)) for u in wanted]


# ---------------------------------------------------------------------------------------------- tune
def _spec(args) -> PidSpec:
    from ..linear import PidSpec, heading_spec

    heading = args.axis == "heading"
    if args.rate is not None and args.rate not in _RATES:
        raise ValueError(f"--rate {args.rate:g}: the simulator steps at 100 Hz, so the autopilot rate must be one of "
                         f"{', '.join(map(str, _RATES))} Hz")
    noise = math.radians(args.heading_noise) if heading else args.depth_noise
    other = args.depth_noise if heading else args.heading_noise
    if other:
        flag = "--depth-noise" if heading else "--heading-noise"
        raise ValueError(f"{flag} applies to the {'depth' if heading else 'heading'} axis; this is --axis {args.axis}")
    if not 0 <= noise <= (math.pi / 2 if heading else 10.0):
        raise ValueError(f"--{'heading' if heading else 'depth'}-noise must be in [0, {90 if heading else 10}] "
                         f"{'deg' if heading else 'm'}")
    if not 0 < args.max_jitter <= 100:
        raise ValueError(f"--max-jitter {args.max_jitter:g}: expected a percentage in (0, 100]")
    base = heading_spec() if heading else PidSpec()
    step = base.step if args.step is None else (math.radians(args.step) if heading else args.step)
    overshoot = (30.0 if args.speeds else 20.0) if args.overshoot is None else args.overshoot
    return PidSpec(phase_margin=args.pm, gain_margin=args.gm, overshoot=overshoot / 100.0, step=float(step),
                   settling_time=args.settling, rate=args.rate, delay=args.delay, noise=float(noise),
                   max_jitter=args.max_jitter / 100.0, objective=args.objective,
                   headroom_step=min(base.linear_step, float(step)) if heading else None)


def _controller(args) -> str:
    allowed = TUNE_CONTROLLERS[args.axis]
    if args.controller is None:
        return "combined" if args.speeds is not None else allowed[0]
    if args.controller not in allowed:
        raise ValueError(f"--controller {args.controller}: the {args.axis} axis has {', '.join(allowed)}")
    return args.controller


def _check_steps(text: str | None, axis: str) -> list[float]:
    """Robust-verification steps in SI (m or rad) from the option (m or deg)."""
    from ..linear.robust import DEFAULT_STEPS

    if text is None:
        return list(DEFAULT_STEPS[axis])
    try:
        steps = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ValueError(f"--check-steps {text!r}: expected comma-separated steps, e.g. 0.5,2,5") from None
    if any(not (math.isfinite(v) and v != 0) for v in steps):
        raise ValueError(f"--check-steps {text!r}: each step must be a finite, non-zero change")
    return [math.radians(v) if axis == "heading" else v for v in steps]


def _run_tune(args) -> int:
    from ..linear import tune_heading, tune_pid, verify_design
    from ..sim.autopilots import write_autopilot

    spec = _spec(args)
    controller = _controller(args)
    if args.coefficient_sets < 0 or args.perturbation < 0:
        raise ValueError("--coefficient-sets and --perturbation must be >= 0")
    steps = _check_steps(args.check_steps, args.axis)
    model = _model(args)
    if args.speeds is not None:
        return _run_schedule(model, args, spec, controller)
    if args.axis == "heading":
        design = tune_heading(model, args.speed, controller, depth=args.depth, spec=spec)
    else:
        design = tune_pid(model, args.speed, controller, depth=args.depth, spec=spec)
    columns = [("tuned PID", design)]
    if args.lqi:
        from ..linear.lqr import tune_lqi

        columns.append(("LQI", tune_lqi(model, args.speed, controller, axis=args.axis, depth=args.depth, spec=spec,
                                        op=design.op)))
    reference = _reference(model, args.axis, controller, design, spec)
    if reference is not None:
        columns.append(reference)
    _print_design(model, args, design, columns)
    robust = not args.no_robust
    if robust:
        reports = [(label, verify_design(model, d, steps=steps, coefficient_sets=args.coefficient_sets,
                                         scale=args.perturbation)) for label, d in columns if d is not None]
        _print_robust(reports, args)
    if args.plot:
        from ..linear.plots import plot_loops

        args.plot.mkdir(parents=True, exist_ok=True)
        path = plot_loops([d for _, d in columns if d is not None], args.plot / f"loop_{args.axis}.png")
        print(f"wrote {path}")
    if args.out:
        what = f"{'Heading' if args.axis == 'heading' else 'Depth'} autopilot"
        comment = (f"{what} tuned by `auvsym tune {model.vehicle.name} --axis {args.axis} --controller {controller} "
                   f"--speed {design.speed:g}` (auvsym {__version__}); sampled at {design.rate:g} Hz with "
                   f"{design.delay} sample(s) of computation delay, sensor noise {spec.noise:g} (flown by the "
                   f"simulator).\nFly it: autopilot = \"{args.out.name}\" in a mission, or "
                   f"`auvsym simulate MISSION --autopilot {args.out}`.")
        write_autopilot(args.out, design.autopilot(model), design.provenance(), comment)
        print(f"wrote {args.out}")
    return 0


def _reference(model, axis, controller, design, spec):
    """The gains to compare with: the seed's Table 8.2 (VCTT), the table's placeholders (fins), the simulator's
    default rudder gains; None where there are none in the design's units."""
    from ..linear import evaluate_gains, nonlinear_step, seed_gains
    from ..sim.autopilots import AutopilotConfig

    op = design.op
    if axis == "depth" and controller in ("vctt", "fins"):
        label = "seed Table 8.2" if controller == "vctt" else "table (placeholder)"
        found = evaluate_gains(model, seed_gains(model, controller), controller, op=op, spec=spec)
    elif axis == "heading" and controller == "rudder":
        default = AutopilotConfig()
        gains = (default.rudder_Kp, default.rudder_Ki, default.rudder_Kd)
        label, found = "default (estimate)", evaluate_gains(model, gains, "rudder", op=op, spec=spec, axis="heading")
    else:
        return None
    return label, (None if found is None else replace(found, nonlinear=nonlinear_step(model, found)))


def _jitter_label(design) -> tuple[str, float]:
    """The row label of the RMS jitter of a design's command and the factor from command units to the shown ones."""
    units = design.cmap.units
    if units == "rad":
        return f"{design.controller} RMS jitter [deg]", math.degrees(1.0)
    if units == "RPM":
        return "VCTT RMS jitter [RPM]", 1.0
    if units == "N":
        return "HCTT RMS jitter [N]", 1.0
    return "command RMS jitter [% full scale]", 100.0 / design.cmap.full_scale


def _print_design(model, args, design, columns) -> None:
    from ..linear.tuning import noise_run

    spec = design.spec
    heading = args.axis == "heading"
    noise = (f"{math.degrees(spec.noise):g} deg heading" if heading else f"{spec.noise:g} m depth") + " sensor noise"
    out_unit = "rad" if heading else "m"
    print(f"{design.controller} {args.axis} autopilot at {design.speed:g} m/s, depth {design.op.depth:g} m: sampled "
          f"at {design.rate:g} Hz with {design.delay} sample(s) of computation delay, {noise} "
          f"(command units {design.units}; e = {'psi_ref - psi' if heading else 'z_ref - z'})")
    label, scale = _jitter_label(design)
    step_text = f"{math.degrees(spec.step):g} deg" if heading else f"{spec.step:g} m"
    jitter_sim = {}
    if spec.noise > 0:
        for name, d in columns:
            if d is not None:
                jitter_sim[name] = noise_run(model, d)["rms_command"]

    def fmt(value, form):
        if value == math.inf:
            return "inf"
        return "-" if value is None or not math.isfinite(value) else form.format(value)

    rows = [("Kp", lambda d: f"{d.kp:.5g}"), ("Ki", lambda d: f"{d.ki:.5g}"), ("Kd", lambda d: f"{d.kd:.5g}"),
            ("Tf [s]", lambda d: f"{d.tf:.3g}")]
    if any(hasattr(d, "feedback_gains") for _, d in columns if d is not None):
        rows.append(("state feedback", lambda d: ", ".join(f"{k} {v:.3g}" for k, v in d.feedback_gains.items())
                     if hasattr(d, "feedback_gains") else "-"))
    rows += [
        ("crossover [rad/s]", lambda d: fmt(d.crossover, "{:.4g}")),
        ("phase margin [deg]", lambda d: fmt(d.phase_margin, "{:.1f}")),
        ("gain margin [dB]", lambda d: fmt(d.gain_margin, "{:.1f}")),
        ("gain reduction margin [dB]", lambda d: fmt(d.margins.gain_reduction_margin, "{:.1f}")),
        ("delay margin [s]", lambda d: fmt(d.delay_margin, "{:.3g}")),
        ("continuous PM [deg]", lambda d: fmt(d.continuous.phase_margin, "{:.1f}")),
        ("continuous GM [dB]", lambda d: fmt(d.continuous.gain_margin, "{:.1f}")),
        ("linear overshoot [%]", lambda d: f"{100 * d.overshoot:.1f}"),
        ("linear settling [s]", lambda d: fmt(d.settling_time, "{:.1f}")),
        ("ITAE [s^2]", lambda d: fmt(d.itae, "{:.4g}")),
        ("peak command", lambda d: f"{d.peak_command:.4g} / {d.headroom:.4g}"),
        (f"{label} per {out_unit} of noise", lambda d: f"{d.jitter * scale:.4g}"),
    ]
    if spec.noise > 0:
        rows.append((f"{label}, linear", lambda d: f"{d.noise_jitter * scale:.4g}"))
        rows.append((f"{label}, simulator", None))
    rows += [(f"nonlinear {step_text} overshoot [%]", lambda d: f"{100 * d.nonlinear.overshoot:.1f}"),
             ("nonlinear settling [s]", lambda d: fmt(d.nonlinear.settling_time, "{:.1f}")),
             ("time saturated [%]", lambda d: f"{100 * d.nonlinear.saturated:.1f}")]
    width = max(len(name) for name, _ in rows) + 2
    print(f"{'':>{width}s}" + "".join(f"{name:>22s}" for name, _ in columns))
    print(f"{'(discrete loop unless marked)':>{width}s}")
    for name, form in rows:
        cells = []
        for column, d in columns:
            if d is None:
                cells.append("unstable")
            elif form is None:
                cells.append(f"{jitter_sim[column] * scale:.4g}")
            else:
                cells.append(form(d))
        print(f"{name:>{width}s}" + "".join(f"{c:>22s}" for c in cells))


def _print_robust(reports, args) -> None:
    sets = f"{args.coefficient_sets} coefficient set(s) perturbed by their confidence grades"
    if args.perturbation != 1.0:
        sets += f" (x{args.perturbation:g})"
    print(f"robust verification in the simulator (actuator rate limits on): steps across the envelope, CTT speed "
          f"loss off and on, {sets}")
    first_label, first = reports[0]
    print(f"{first_label}:")
    print("\n".join(f"  {line}" for line in first.table().splitlines()))
    width = max(len(label) for label, _ in reports) + 2
    print(f"{'worst case':>{width}s} {'overshoot [%]':>14s} {'settling [s]':>13s} {'saturated [%]':>14s}")
    for label, report in reports:
        print(f"{label:>{width}s} {100 * report.worst_overshoot:14.1f} {report.worst_settling:13.1f} "
              f"{100 * report.worst_saturated:14.1f}")


def _run_schedule(model, args, spec, controller) -> int:
    from ..linear import heading_spec
    from ..linear.schedule import ScheduleSpec, tune_gain_schedule

    if args.axis != "depth":
        raise ValueError("--speeds schedules the depth autopilot (with heading designs alongside); use --axis depth")
    if not args.max_excursion > 0:
        raise ValueError(f"--max-excursion {args.max_excursion:g}: expected a depth excursion > 0 m")
    heading = heading_spec(rate=spec.rate, delay=spec.delay) if "psi" in model.state_names else None
    schedule_spec = ScheduleSpec(depth=spec, heading=heading, max_excursion=args.max_excursion)
    schedule = tune_gain_schedule(model, parse_speeds(args.speeds), controller, depth=args.depth,
                                  spec=schedule_spec, progress=True)
    band = schedule.band
    print(f"{controller} depth gain schedule, depth {args.depth:g} m (e = z_ref - z), {spec.sample_rate:g} Hz, "
          f"delay {spec.delay}" + (f"; fins -> VCTT hand-over band {band[0]:g}-{band[1]:g} m/s"
                                   if controller == "combined" else "")
          + ("; heading: combined rudder/HCTT designs at the same speeds" if schedule.heading else ""))
    print(schedule.table())
    failures = len(schedule.skipped)
    if controller == "combined":
        check = schedule.check_handover(model)
        print(check.summary())
        if not check.bumpless:
            failures += 1
    if args.plot:
        from ..linear.plots import plot_loops

        args.plot.mkdir(parents=True, exist_ok=True)
        path = plot_loops(list(schedule), args.plot / "loop_depth_schedule.png")
        print(f"wrote {path}")
        if schedule.heading:
            print(f"wrote {plot_loops(list(schedule.heading), args.plot / 'loop_heading_schedule.png')}")
    if args.out:
        comment = (f"Gain schedule tuned by `auvsym tune {model.vehicle.name} --controller {controller} --speeds "
                   f"{args.speeds}` (auvsym {__version__}).\nFly it: autopilot = \"{args.out.name}\" in a mission, "
                   f"or `auvsym simulate MISSION --autopilot {args.out}`.")
        schedule.write(args.out, comment)
        print(f"wrote {args.out}")
    if failures:
        # a computed answer (the schedule falls short), not bad input: exit 1
        print(f"auvsym tune: the schedule falls short: {len(schedule.skipped)} speed(s) without a design"
              + ("" if controller != "combined" or check.bumpless else
                 f"; its hand-over is unstable or exceeds the {args.max_excursion:g} m excursion bound"))
        return 1
    return 0
