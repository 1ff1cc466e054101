"""``auvsym dock`` (solve, verify and plot one docking scenario) and ``auvsym dock-study`` (Monte-Carlo)."""

from __future__ import annotations

import os
import sys
import time

from ._common import Output, declare_files


def register(sub) -> None:
    dock = sub.add_parser("dock", help="optimal docking approach: solve, verify in closed loop, plot")
    dock.add_argument("scenario", nargs="?", default="default",
                      help="scenario TOML file or bundled scenario name (default: the bundled 'default')")
    dock.add_argument("--solver", choices=("ipopt", "fatrop"), default="ipopt")
    dock.add_argument("--transcription", choices=("shooting", "collocation"), default=None,
                      help="override the scenario's transcription")
    dock.add_argument("--plot", metavar="DIR", default="docking_plots", help="folder for the figures")
    dock.add_argument("--out", metavar="FILE", default=None,
                      help="trajectory file, CSV or NetCDF by its suffix (.csv, .nc; default: DIR/trajectory.csv)")
    dock.add_argument("--guard", metavar="SECONDS", type=float, default=120.0,
                      help="wall-clock limit of every solver call; a solver that runs into it hands the attempt "
                           "to the other solver (default 120)")
    dock.add_argument("--library", choices=("build", "use"), default=None,
                      help="plan library for warm starts (ocp.library): 'build' plans --library-plans starts of "
                           "the capture study's sampler and stores them in the cache folder; 'use' plans the "
                           "scenario's start warm-started from its nearest stored plan")
    dock.add_argument("--library-plans", metavar="COUNT", type=int, default=40,
                      help="starts planned by --library build (default 40)")
    dock.add_argument("--cold", action="store_true",
                      help="solve from the autopilot guess even when a plan of this very request is remembered "
                           "(by an earlier run, or shipped with a bundled scenario); by default the solver starts "
                           "from that plan, which reaches the same optimum in a few iterations")
    dock.add_argument("--no-plot", action="store_true",
                      help="write the trajectory only, no figures (the figures take about as long as the solve)")
    dock.add_argument("--timings", action="store_true",
                      help="print the wall time of each phase (startup, import, build, guess, solve, verify, "
                           "write, plot) at the end")
    dock.set_defaults(run=_dock)
    declare_files(dock, inputs=("scenario",),
                  outputs=(Output("plot", folder=True),
                           Output("out", (".csv", ".nc"),
                                  default=lambda args: os.path.join(args.plot, "trajectory.csv"))))
    study = sub.add_parser("dock-study", help="Monte-Carlo capture probability of a docking scenario")
    study.add_argument("scenario", help="scenario TOML file or bundled scenario name")
    study.add_argument("--runs", type=int, default=200)
    study.add_argument("--seed", type=int, default=0)
    study.add_argument("--workers", type=int, default=1, help="local worker processes")
    study.add_argument("--dask", metavar="ADDRESS", default=None, help="dask.distributed scheduler address")
    study.add_argument("--mpc-budget", metavar="ITERATIONS", type=int, default=None,
                       help="iteration budget of each MPC re-solve for runs that stray from their plan (default: "
                            "the solver's 500); a budget makes a study much cheaper and its MPC weaker")
    study.add_argument("--out", metavar="FILE", default="dock_study.csv",
                       help="per-run results CSV (default: dock_study.csv in the current folder)")
    study.add_argument("--map", metavar="FILE", default=None,
                       help="capture-probability map over initial bearing and range "
                            "(default: next to the CSV, <stem>_map.png)")
    study.set_defaults(run=_study)
    declare_files(study, inputs=("scenario",),
                  outputs=(Output("out", (".csv",)),
                           Output("map", (".png",), default=lambda args: f"{os.path.splitext(args.out)[0]}_map.png")))


#: the phases ``auvsym dock --timings`` reports, in order (:mod:`auvsym.timing`)
PHASES = ("startup", "import", "build", "guess", "solve", "verify", "write", "plot")


def _dock(args) -> int:
    from auvsym.timing import Phases, recording, since_process_start

    phases = Phases(PHASES)
    started = since_process_start()  # the interpreter and the command line, before this function
    if started is not None:
        phases.add("startup", started)
    with recording(phases):
        code = _dock_phases(args, phases)
    if args.timings:
        print(phases.report())
    return code


def _dock_phases(args, phase) -> int:
    with phase("import"):
        from pathlib import Path

        from auvsym.errors import AuvsymError
        from auvsym.ocp import load_scenario
        from auvsym.ocp.plan import plan
        from auvsym.ocp.plots import write_trajectory
        from auvsym.ocp.verify import defects, describe_saturation, plan_path, plan_report, saturation, track_tvlqr

    if not args.guard > 0:
        raise ValueError(f"--guard must be a positive number of seconds, not {args.guard}")
    with phase("build"):
        scenario = load_scenario(args.scenario)
        if args.transcription:
            scenario = scenario.with_changes(discretisation={"transcription": args.transcription})
    print(f"scenario {scenario.name}: {scenario.description}")
    if args.library == "build":
        from auvsym.ocp.library import build_command

        return build_command(scenario, args.library_plans, args.guard)
    start, recalled = time.perf_counter(), False
    with phase("solve"):  # the planner marks its own build and guess phases inside
        if args.library == "use":
            from auvsym.ocp.library import use_command

            result = use_command(scenario)
        else:
            result = None
            if not args.cold and args.solver == "ipopt":  # the warm start is IPOPT's
                from auvsym.ocp.recall import recall

                result, note = recall(scenario, args.guard)
                recalled = result is not None
                if note:
                    print(note)
            if result is None:
                result = plan(scenario, solver=args.solver, guard=args.guard)
    if result.verdict == "impossible":
        raise AuvsymError(result.message())
    for attempt in result.attempts:
        print(f"  {attempt.solver} ({attempt.label}): {attempt.status}, {attempt.iterations} iterations, "
              f"{attempt.time:.2f} s")
    if result.verdict != "solved":
        print(f"auvsym dock: scenario {scenario.name}: {result.message()}", file=sys.stderr)
        return 1
    problem, solution = result.problem, result.solution
    print(f"{result.message()}: {problem.transcription}, N = {problem.N}, {solution.solve_time:.2f} s "
          f"(all attempts {result.solve_time:.2f} s, wall {time.perf_counter() - start:.1f} s)")
    print(f"final time {solution.T:.2f} s, energy {solution.energy:.0f} J, max constraint violation "
          f"{solution.max_violation:.1e}")
    with phase("verify"):
        planned = plan_report(problem, solution)
    print(f"plan: {planned.summary()}")
    if planned.through_wall:
        print(f"auvsym dock: scenario {scenario.name}: the plan's hull crosses the funnel wall by "
              f"{-planned.clearance * 100:.1f} cm; not written", file=sys.stderr)
        return 1
    if args.library is None and not recalled:  # a recalled plan is already kept (cache or package)
        from auvsym.ocp.recall import remember

        try:
            remember(scenario, result)  # the next run of this request starts from this plan
        except OSError as exc:  # a cache that cannot be written costs the next run its warm start, not this run
            print(f"auvsym dock: warning: the plan is not remembered for the next run ({exc})", file=sys.stderr)
    with phase("verify"):
        t, X = plan_path(problem, solution)
        fraction = scenario.limits["plan_fraction"]
        print(f"plan at its actuator limits ({fraction:.0%} of each): "
              f"{describe_saturation(saturation(problem, t, X, plan=True), solution.T)}")
        print(f"re-simulation (CVODES) max defect per interval: {defects(problem, solution).max():.2e}")
        outcome = track_tvlqr(problem, solution)
    print(f"closed loop (TVLQR) at the dock plane: {outcome.summary()}")
    print(f"closed loop: {outcome.path.summary()}; at its actuator limits: "
          f"{describe_saturation(outcome.saturated, outcome.time)}")
    folder = Path(args.plot)
    with phase("write"):
        csv = write_trajectory(Path(args.out) if args.out else folder / "trajectory.csv", problem, solution)
    if args.no_plot:
        print(f"wrote {csv}")
    else:
        with phase("plot"):
            from auvsym.ocp.plots import write_plots  # matplotlib: only for a run that plots

            figures = write_plots(folder, problem, solution, outcome)
        print(f"wrote {csv} and {len(figures)} figures in {folder}/")
    if not outcome.captured:  # the plan is written for inspection, but it did not fly: not a result
        print(f"auvsym dock: scenario {scenario.name}: the plan's closed loop was not captured "
              f"({outcome.summary()})", file=sys.stderr)
        return 1
    return 0


def _study(args) -> int:
    from auvsym.ocp import load_scenario
    from auvsym.ocp.study import StudyOptions, run_study

    if args.mpc_budget is not None and args.mpc_budget < 1:
        raise ValueError(f"--mpc-budget must be at least 1 iteration, not {args.mpc_budget}")
    scenario = load_scenario(args.scenario)
    result = run_study(scenario, runs=args.runs, seed=args.seed, workers=args.workers, dask_address=args.dask,
                       options=StudyOptions(mpc_max_iter=args.mpc_budget), progress=True)
    print(result.summary())
    from pathlib import Path

    from auvsym.ocp.plots import write_capture_map

    csv = Path(args.out)
    result.write_csv(csv)
    figure = write_capture_map(Path(args.map) if args.map else csv.with_name(f"{csv.stem}_map.png"), result)
    print(f"wrote {csv.resolve()} (one row per run) and {figure.resolve()} (capture map)")
    if result.interrupted:
        print(f"auvsym dock-study: interrupted after {len(result.cases)} of {args.runs} runs", file=sys.stderr)
        return 130  # as auvsym.cli.main for Ctrl-C
    return 0


