"""Docking OCP benchmarks (D1-D5): cold and warm solve times, iterations, closed-loop errors, the Hessian choice,
the real-time MPC and the seeded Monte-Carlo capture study.

Each problem is solved by the tuned path (autopilot guess, IPOPT/FATROP options of ocp.solve, IPOPT with the
compiled stage derivatives of ocp.derivatives), by the same solve with CasADi differentiating the whole NLP in
its virtual machine, and by a baseline measured in the same run (IPOPT with default options and CasADi's
derivatives, from a straight-line guess); times are printed with their ratios. The first run of a model
structure compiles its stage derivatives (~20-40 s, cached); build times exclude it. "D3" flies the bundled
default plan (the robust path, as auvsym dock plans it) through cross-currents the plan did not know: TVLQR
only, a receding-horizon MPC that re-solves with IPOPT, and the real-time iteration (ocp.realtime: one HPIPM
QP per sample, a soft-constrained IPOPT re-solve when it fails), both re-planning in the current they estimate
from the measured motion (ocp.estimation), with the hull rule for capture. "H" compares IPOPT's exact Hessian
with its limited-memory (L-BFGS) approximation on D2 in the same run. "D5" runs the seeded study (``D5_RUNS``
runs, default 40, on ``D5_WORKERS`` processes, default 2, each MPC re-solve within ``D5_MPC_BUDGET``
iterations, default none) and writes ``dock_study_bench.csv`` and its capture
map. "S10" runs the ten perturbed scenarios of ``benchmarks/dock_scenarios`` (issue 20) through ``auvsym
dock`` and prints each one's verdict, clearance and wall time against its solver guard. "I19" prints issue 19's
figures in one run: D1/D2 at N = 100 cold (IPOPT, FATROP), warm, from a plan library (ocp.library; two new
starts not in it, each against its own cold IPOPT solve), the RTI's preparation and feedback medians (the plain
HPIPM feedback and the active-set feedback of ocp.active_set, interleaved in the same run), every
time's ratio to the CasADi-VM baseline measured in the same run, and the machine load (os.getloadavg). Run:
``PYTHONPATH=. python benchmarks/bench_ocp.py [D1 D2 D3 H D5 S10 I19 ...]``.

OpenBLAS runs on one thread (``OPENBLAS_NUM_THREADS=1`` unless set), as in ``bench_rti.py``: the active-set
feedback's banded Cholesky is ~4x slower with a second thread on two shared cores.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy loads OpenBLAS (module docstring)

import math  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import casadi as ca  # noqa: E402
import numpy as np  # noqa: E402

from auvsym import ocp  # noqa: E402
from auvsym.ocp.derivatives import nlp_derivatives  # noqa: E402
from auvsym.ocp.guess import autopilot_guess, straight_line_guess  # noqa: E402
from auvsym.ocp.mpc import run_mpc  # noqa: E402
from auvsym.ocp.verify import make_truth, track_tvlqr  # noqa: E402

BASELINE_OPTIONS = {"ipopt.mu_init": 0.1, "ipopt.tol": 1e-8, "ipopt.acceptable_tol": 1e-6, "ipopt.max_iter": 500}


def problems():
    base = ocp.load_scenario("default")
    yield "D1 planar straight-in", base.with_changes(initial={"vertical": 0.0}, discretisation={"intervals": 100})
    yield "D2 descend-and-dock", base.with_changes(limits={"pitch_max": math.radians(30)},
                                                    discretisation={"intervals": 100})
    yield "D2 (N = 50, bundled default)", base
    yield "D4 hover approach, CTTs", base.with_changes(
        initial={"along": -20.0, "lateral": -2.0, "vertical": 0.0, "heading": 0.0, "speed": 1.0},
        terminal={"speed_max": 0.1})
    yield "D4 hover approach, fins only", base.with_changes(
        initial={"along": -20.0, "lateral": -2.0, "vertical": 0.0, "heading": 0.0, "speed": 1.0},
        terminal={"speed_max": 0.1}, limits={"ctt_max": 0.0})


def run(name, scenario, solver="ipopt"):
    problem = ocp.DockingProblem(scenario)
    nlp_derivatives(problem)  # compiles (or loads) the stage derivatives: not part of the build time below
    start = time.perf_counter()
    problem = ocp.DockingProblem(scenario)
    tuned = ocp.Solver(problem, solver)
    build = time.perf_counter() - start
    try:
        sol = tuned.solve()
    except ocp.InfeasibleError as exc:
        print(f"{name:32s} {solver}: INFEASIBLE ({exc.binding}), {exc.solution.iterations} it, "
              f"{exc.solution.solve_time:.2f} s")
        return
    warm = ocp.Solver(problem, solver, warm=True).solve(sol)
    outcome = track_tvlqr(problem, sol)
    X = sol.X
    ctt = [j for j, n in enumerate(problem.dyn.actuator_names) if "ctt" in n]
    duty = float(np.mean(np.abs(X[:, problem.dyn.nx + np.array(ctt)]) > 0.05)) if ctt else 0.0
    print(f"{name:32s} {solver}: build {build:5.2f} s, cold {sol.solve_time:6.2f} s / {sol.iterations:3d} it, "
          f"warm {warm.solve_time:5.2f} s / {warm.iterations:2d} it; T {sol.T:5.1f} s, energy {sol.energy:6.0f} J, "
          f"CTT duty {duty:.2f}, viol {sol.max_violation:.1e}")
    print(f"{'':32s} TVLQR: {outcome.summary()}")
    if solver == "ipopt":
        vm = ocp.Solver(problem, "ipopt", derivatives="casadi").solve(check=False)
        print(f"{'':32s} same solve, CasADi derivatives in its VM: {vm.solve_time:6.2f} s / {vm.iterations} it -> "
              f"compiled stage derivatives are {vm.solve_time / sol.solve_time:.1f}x faster "
              f"({sol.solve_time / max(sol.iterations, 1) * 1e3:.1f} vs "
              f"{vm.solve_time / max(vm.iterations, 1) * 1e3:.1f} ms per iteration)")
        base = ocp.Solver(problem, "ipopt", options=BASELINE_OPTIONS, derivatives="casadi")
        b = base.solve(straight_line_guess(problem), check=False)
        print(f"{'':32s} baseline (IPOPT defaults, straight line): {b.status}, {b.solve_time:6.2f} s / "
              f"{b.iterations} it -> tuned is {b.solve_time / sol.solve_time:.1f}x faster, "
              f"{b.iterations / max(sol.iterations, 1):.1f}x fewer iterations")
    return problem, sol


def _objective_hessian(problem):
    """A Gauss-Newton-like Lagrangian Hessian: the objective's curvature only (constraint curvature dropped)."""
    nlp = problem.nlp
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", nlp["g"].numel())
    hessian = ca.triu(lam_f * ca.hessian(nlp["f"], nlp["x"])[0])
    return ca.Function("nlp_hess_l", [nlp["x"], nlp["p"], lam_f, lam_g], [hessian], ["x", "p", "lam_f", "lam_g"],
                       ["triu_hess_gamma_x_x"])


def hessian_comparison():
    """Exact Hessian (the default) vs IPOPT's limited-memory quasi-Newton Hessian and vs the objective-only
    (Gauss-Newton-like) Hessian, on the bundled default scenario."""
    problem = ocp.DockingProblem(ocp.load_scenario("default"))
    exact = ocp.Solver(problem).solve(check=False)
    print(f"H  exact Hessian: {exact.status}, {exact.solve_time:.2f} s / {exact.iterations} it, cost {exact.cost:.4f}")
    for label, options in (("limited-memory", {"ipopt.hessian_approximation": "limited-memory"}),
                           ("objective-only (Gauss-Newton-like)", {"hess_lag": _objective_hessian(problem)})):
        other = ocp.Solver(problem, options=options).solve(check=False)
        print(f"   {label}: {other.status}, {other.solve_time:.2f} s / {other.iterations} it, cost {other.cost:.4f}, "
              f"max violation {other.max_violation:.1e} -> {exact.solve_time / other.solve_time:.2f}x "
              "the exact-Hessian speed")


def capture_study():
    """D5: the seeded Monte-Carlo study on the bundled default scenario."""
    from auvsym.ocp.plots import write_capture_map
    from auvsym.ocp.study import StudyOptions, run_study

    runs, workers = int(os.environ.get("D5_RUNS", 40)), int(os.environ.get("D5_WORKERS", 2))
    budget = int(os.environ["D5_MPC_BUDGET"]) if os.environ.get("D5_MPC_BUDGET") else None
    start = time.perf_counter()
    result = run_study(ocp.load_scenario("default"), runs=runs, seed=0, workers=workers,
                       options=StudyOptions(mpc_max_iter=budget), progress=True)
    print(f"D5 Monte-Carlo, seed 0, {workers} workers, MPC re-solve budget {budget or 'none (500)'}, "
          f"wall {time.perf_counter() - start:.0f} s")
    print(result.summary())
    result.write_csv("dock_study_bench.csv")
    print(f"wrote dock_study_bench.csv and {write_capture_map('dock_study_bench_map.png', result)}")


def cross_current(result, speed, angle):
    """D3: the plan flown through a current it did not know, by TVLQR, the re-solving MPC and the RTI MPC."""
    problem, sol = result
    c = speed * np.array([math.cos(math.radians(angle)), math.sin(math.radians(angle)), 0.0])
    plant = make_truth(problem, current=c)
    lqr = track_tvlqr(problem, sol, plant)
    from auvsym.ocp.feasibility import physical_limits

    reasons = physical_limits(problem, c)
    print(f"D3 (N = {problem.N}) current {speed} m/s at {angle} deg (unknown to the plan and to the MPC): "
          f"{'physically possible' if not reasons else 'impossible: ' + reasons[0]}")
    print(f"{'':32s} TVLQR without replanning: {lqr.radial * 100:6.1f} cm, {math.degrees(lqr.heading):+5.2f} deg, "
          f"{lqr.speed:.3f} m/s ({'captured' if lqr.captured else 'missed'}); {lqr.path.summary()}")
    variants = [("MPC, IPOPT re-solve", False, None), ("MPC, real-time iteration", True, None)]
    if problem.N > 50:  # re-planning at 1 Hz needs no finer grid than the bundled N = 50
        variants.append(("MPC, real-time iteration on an N = 50 grid", True,
                         ocp.DockingProblem(problem.scenario, intervals=50)))
    from auvsym.ocp.realtime import RealTimeIteration

    for label, real_time, grid in variants:
        iteration = RealTimeIteration(grid or problem) if real_time else None
        mpc, times, its, resolved = run_mpc(problem, sol, plant, period=1.0, real_time=real_time, mpc_problem=grid,
                                            rti=iteration)
        rti = [t for t, r in zip(times, resolved, strict=True) if not r]
        phases = iteration.phase_medians() if real_time else {}
        # every re-plan a fallback (the QP refused each sample): no real-time iteration time to take a median of
        accepted = f"median {np.median(rti) * 1e3:.1f} ms" if rti else "no QP step accepted"
        detail = (f"{accepted} (preparation {phases['preparation'] * 1e3:.1f} ms, "
                  f"feedback {phases['feedback'] * 1e3:.1f} ms, {phases['fallbacks']} HPIPM fallbacks) / "
                  f"{np.median(its):.0f} QP it, "
                  f"{sum(resolved)} fallback re-solves" if real_time else
                  f"median {np.median(times) * 1e3:.0f} ms / {np.median(its):.0f} it "
                  f"({np.median(np.array(times) / np.maximum(its, 1)) * 1e3:.1f} ms per iteration)")
        print(f"{'':32s} {label}: {mpc.radial * 100:5.2f} cm, {math.degrees(mpc.heading):+5.2f} deg, "
              f"{mpc.speed:.3f} m/s ({'captured' if mpc.captured else 'missed'}); {len(times)} re-plans, {detail}, "
              f"max {np.max(times) * 1e3:.0f} ms")
        print(f"{'':34s}{mpc.path.summary()}; current estimated {np.round(mpc.current_estimates[-1], 3)} m/s")


def ten_scenarios(guard=120.0):
    """S10: the ten perturbed scenarios through ``auvsym dock`` (each: verdict, plan line, clearance, wall time)."""
    import contextlib
    import glob
    import io
    import tempfile

    from auvsym.cli import main as cli

    folder = os.path.join(os.path.dirname(os.path.abspath(__file__)), "dock_scenarios")
    solved = 0
    for path in sorted(glob.glob(os.path.join(folder, "*.toml"))):
        out, err = io.StringIO(), io.StringIO()
        start = time.perf_counter()
        with tempfile.TemporaryDirectory() as plots, contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = cli(["dock", path, "--plot", plots, "--guard", str(guard)])
        wall = time.perf_counter() - start
        lines = out.getvalue().splitlines()
        verdict = next((line for line in lines if line.startswith("solved by")), err.getvalue().strip()[:200])
        plan = next((line for line in lines if line.startswith("plan: ")), "")
        loop = next((line for line in lines if line.startswith("closed loop (TVLQR)")), "")
        calls = [float(line.rsplit(", ", 1)[1][:-2]) for line in lines if line.startswith(("  ipopt", "  fatrop"))]
        solved += code == 0
        name = os.path.basename(path)[:-5]
        print(f"S10 {name:18s} rc {code}, wall {wall:5.1f} s; {len(calls)} solver calls, the longest "
              f"{max(calls, default=0):.1f} s (guard {guard:.0f} s per call)")
        print(f"    {verdict}\n    {plan}\n    {loop}")
    print(f"S10: {solved}/10 solved through auvsym dock")


#: The start box of the benchmark's plan libraries (around the D1/D2 start: 40 m out, 11 deg off the axis,
#: 20 deg heading error, 1.5 m/s), and the plans each holds.
LIBRARY_OPTIONS = dict(range=(35.0, 45.0), bearing_deg=15.0, heading_deg=25.0, depth_offset=3.0, speed=(1.2, 1.8),
                       current_speed=0.0)
LIBRARY_PLANS = 12


def _load():
    return "load average {:.2f} / {:.2f} / {:.2f} (1/5/15 min, 2 shared cores)".format(*os.getloadavg())


def _timed(call, *args, **kwargs):
    """``call(*args, **kwargs)`` with its CPU and wall times [s]."""
    cpu, wall = time.process_time(), time.perf_counter()
    result = call(*args, **kwargs)
    return result, time.process_time() - cpu, time.perf_counter() - wall


def _library(tag, scenario, problem):
    """The benchmark's library of ``scenario`` on ``problem``'s N: loaded from the cache if built for the same
    problem hash, else built (its build time printed)."""
    from auvsym.codegen.cache import cache_dir
    from auvsym.ocp import library
    from auvsym.ocp.study import StudyOptions

    path = cache_dir() / "plans" / f"bench_ocp_{tag}.npz"
    try:
        lib = library.load_library(path, problem)
        print(f"{'':32s} library: {len(lib)} plans loaded from {path}")
    except library.LibraryError:
        start = time.perf_counter()
        lib = library.build_library(scenario, LIBRARY_PLANS, seed=0, options=StudyOptions(**LIBRARY_OPTIONS),
                                    intervals=problem.N, path=path)
        print(f"{'':32s} library: built {len(lib)} of {LIBRARY_PLANS} plans in {time.perf_counter() - start:.0f} s "
              f"(wall), box {LIBRARY_OPTIONS}")
    return lib


def issue19(cases=None):
    """Issue 19 in one run: D1/D2 at N = 100 (or ``cases``, (name, scenario) pairs), cold IPOPT and FATROP, warm,
    from the plan library (new starts not in it), the RTI phases, the ratio to the CasADi-VM baseline of the
    same run, and the machine load."""
    from auvsym.ocp import library
    from auvsym.ocp.realtime import RealTimeIteration
    from auvsym.ocp.study import StudyOptions, case_conditions, sample_cases
    from auvsym.ocp.verify import resampled

    print(f"I19 start: {_load()}")
    if cases is None:
        cases = [(name, scenario) for name, scenario in problems() if name.startswith(("D1", "D2 descend"))]
    for name, scenario in cases:
        tag = name.split()[0]
        problem = library._problem(scenario)  # the problem (and compiled derivatives) the library path uses
        nlp_derivatives(problem)
        ipopt, fatrop = ocp.Solver(problem, "ipopt"), ocp.Solver(problem, "fatrop")
        guess, guess_cpu, _ = _timed(autopilot_guess, problem)
        cold, cold_cpu, _ = _timed(ipopt.solve, guess, check=False)
        fat, fat_cpu, _ = _timed(fatrop.solve, guess, check=False)
        warm, warm_cpu, _ = _timed(ocp.Solver(problem, "ipopt", warm=True).solve, cold, check=False)
        base_solver = ocp.Solver(problem, "ipopt", options=BASELINE_OPTIONS, derivatives="casadi")
        base, base_cpu, _ = _timed(base_solver.solve, straight_line_guess(problem), check=False)
        print(f"I19 {name} (N = {problem.N}), {_load()}")
        print(f"    autopilot guess {guess_cpu:.2f} s CPU (not in the solve times below)")
        for label, sol, cpu in (("cold IPOPT", cold, cold_cpu), ("cold FATROP", fat, fat_cpu),
                                ("warm IPOPT (from its optimum)", warm, warm_cpu),
                                ("CasADi-VM baseline (IPOPT defaults, straight line)", base, base_cpu)):
            print(f"    {label:52s} {cpu:6.2f} s CPU / {sol.solve_time:6.2f} s wall, {sol.iterations:3d} it, "
                  f"{sol.status}, cost {sol.cost:.6f} -> baseline / this = {base_cpu / cpu:6.1f}x (CPU)")
        lib = _library(tag, scenario, problem)
        library._warm_solver(problem)  # built once per process, as the cold solver above
        options = StudyOptions(**LIBRARY_OPTIONS)
        for case in sample_cases(scenario, 2, seed=1000, options=options):  # starts not in the library
            x0, current = case_conditions(problem, case, options)
            request, request_cpu, _ = _timed(ipopt.solve, x0=x0, current=current, check=False)
            (planned, start), lib_cpu, lib_wall = _timed(library.solve_from_library, scenario, lib, x0, current)
            sol = planned.solution
            rel = abs(sol.cost - request.cost) / abs(request.cost)
            print(f"    new start (range {case['range']:.1f} m, bearing {math.degrees(case['bearing']):+.0f} deg, "
                  f"heading {math.degrees(case['heading']):+.0f} deg, depth {case['depth_offset']:+.1f} m, speed "
                  f"{case['speed']:.2f} m/s): nearest plan {start.nearest} at normalised distance {start.distance:.3f}")
            print(f"      from the library: {lib_cpu:6.2f} s CPU / {lib_wall:6.2f} s wall with the lookup "
                  f"({start.lookup_time * 1e3:.1f} ms), {planned.iterations} it, attempts "
                  f"{[a.label.split(', ')[-1] + ': ' + a.status for a in planned.attempts]}, cost {sol.cost:.6f}")
            print(f"      cold IPOPT (autopilot guess, guess included): {request_cpu:6.2f} s CPU, "
                  f"{request.iterations} it, {request.status}, cost {request.cost:.6f}; |relative cost "
                  f"difference| {rel:.1e}; baseline / library = {base_cpu / lib_cpu:.1f}x (CPU)")
        # RTI: one iteration per sample from the shifted optimum, the measurement 5 cm / 0.5 deg off; the plain
        # HPIPM feedback and the active-set feedback interleaved (benchmarks/bench_rti.py: more)
        schemes = {"HPIPM": RealTimeIteration(problem), "active-set": RealTimeIteration(problem, predictor=True)}
        nx = problem.dyn.nx
        for k in range(20):
            shifted = resampled(problem, cold, 0.5 + 0.05 * k)
            x0 = shifted.X[0, :nx].copy()
            x0[problem.index("z")] += 0.05
            if "psi" in problem.dyn.state_names:
                x0[problem.index("psi")] += math.radians(0.5)
            for rti in schemes.values():
                prepared = rti.prepare(shifted.w, shifted.w, cold.current, shift=0.05 if k else 0.0)
                rti.feedback(prepared, x0, shifted.X[0, nx:], shifted.T)
        totals = {}
        for label, rti in schemes.items():
            medians = rti.phase_medians()
            totals[label] = medians["preparation"] + medians["feedback"]
            print(f"    RTI ({label} feedback), {medians['iterations']} iterations: preparation median "
                  f"{medians['preparation'] * 1e3:.1f} ms, feedback median {medians['feedback'] * 1e3:.2f} ms, sum "
                  f"{totals[label] * 1e3:.1f} ms, {medians['fallbacks']} HPIPM fallbacks; baseline solve / RTI "
                  f"iteration = {base.solve_time / totals[label]:.0f}x (wall)")
        print(f"    RTI whole iteration, HPIPM / active-set feedback = {totals['HPIPM'] / totals['active-set']:.2f}x")
    print(f"I19 end: {_load()}")


def main(selected):
    if "I19" in selected:
        issue19()
        selected = [s for s in selected if s != "I19"]
        if not selected:
            return
    for name, scenario in problems():
        if selected and not any(name.startswith(s) for s in selected):
            continue
        result = run(name, scenario)
        run(name, scenario, "fatrop")
        if result and name.startswith("D2 descend"):
            cross_current(result, 0.2, 90)  # the real-time iteration's time per sample at N = 100
    if not selected or "D3" in selected:
        # the bundled default as auvsym dock plans it (the robust path sizes the horizon)
        from auvsym.ocp.plan import plan

        planned = plan(ocp.load_scenario("default"))
        for speed, angle in [(s, a) for s in (0.1, 0.2, 0.3) for a in (90, 45)]:
            cross_current((planned.problem, planned.solution), speed, angle)
    if not selected or "H" in selected:
        hessian_comparison()
    if not selected or "D5" in selected:
        capture_study()
    if not selected or "S10" in selected:
        ten_scenarios()


if __name__ == "__main__":
    main(sys.argv[1:])
