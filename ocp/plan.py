"""Planning a docking approach robustly: the path `auvsym dock` and the capture study both take.

1. The physical checks of :mod:`auvsym.ocp.feasibility`: a request that no plan can meet (entry speed
   against the current, holding the axis across it) is named before anything is solved.
2. The horizon sized by the approach: the autopilot guess's duration over :data:`INTERVAL` intervals,
   and never intervals longer than the RK4 integrates stably (``DockingProblem.max_interval``).
3. Attempts, each from a fresh guess, until one converges: the keep-out funnel (and, if it fails, the
   point problem first, the hull shrunk to its CB and the corridor open, then the hull from its
   optimum); one retry on more intervals with a larger initial barrier parameter; the wall-only funnel
   (a close, fast start may have to pass beside the funnel; again with the point problem first); last,
   the wall form solved by continuation in the current. The
   constraints hold at the nodes: a plan whose path between them (:func:`auvsym.ocp.verify.plan_path`)
   takes the hull through the wall is solved again on a finer grid, one that leaves the alignment corridor
   with that bound tightened at the nodes.
4. A wall-clock guard on every solver call (IPOPT's ``max_wall_time``; FATROP, which can run past its
   iteration limit, in a child process that is stopped at the guard) and, when a solver runs into its
   guard, the same attempt by the other solver.
5. A verdict that says what happened: ``"solved"``; ``"infeasible"`` only with IPOPT's certificate of
   local infeasibility (with the physical reason when a check finds one); otherwise ``"did not
   converge"`` with the iterations, or ``"timed out"``.
"""

from __future__ import annotations

import math
import multiprocessing
import time
from dataclasses import dataclass, field

import numpy as np

from auvsym.timing import phase

from .feasibility import physical_limits
from .guess import autopilot_guess, autopilot_run
from .problem import DockingProblem
from .scenario import Scenario
from .solve import Solution, Solver

__all__ = ["Attempt", "Plan", "plan", "plan_case", "horizon_intervals", "solve_by_current_continuation",
           "guarded_solve", "CONTINUATION", "INTERVAL", "GUARD"]

#: Target interval length [s] of a plan: the horizon gets more intervals for longer approaches
#: (measured on D5 cases of 55-60 m: N = 50, h = 1.5 s, failed after 500 iterations; N = 100 solved in 40-100).
INTERVAL = 0.75
#: Default wall-clock guard [s] of one solver call.
GUARD = 120.0
_INTERVAL_STEP = 25  # N is rounded up to a multiple of this, so a worker builds only a few problems
_MAX_INTERVALS = 100  # an autopilot guess that circles for minutes must not ask for hundreds of intervals
_MAX_STABLE_INTERVALS = 200  # ... unless the RK4's stable interval needs more for the guess's duration
_SLACK = 1.25  # the horizon's longest final time over the guess's duration
#: the retry: a larger initial barrier parameter lets IPOPT move further from a poor guess (measured on
#: two D5 cases that failed after 500 iterations with the default 1e-2: solved in 337-409)
_RETRY_OPTIONS = {"ipopt.mu_init": 0.1}
_REFINEMENTS = 2  # re-solves of a plan whose path crosses the wall or leaves the corridor between its nodes
_INFEASIBLE = "Infeasible_Problem_Detected"  # IPOPT's certificate of local infeasibility
_CACHE: dict = {}
#: the fractions of the current of :func:`solve_by_current_continuation`
CONTINUATION = (0.0, 0.25, 0.5, 0.75, 1.0)


@dataclass(frozen=True)
class Attempt:
    """One solver call of :func:`plan`.

    Attributes
    ----------
    label : str
        What was tried (``"keep-out funnel, N = 75"``, ...).
    solver : str
        "ipopt" or "fatrop".
    status : str
        The solver's status, or ``"timed out"``.
    iterations : int
        Iterations (-1 when unknown, e.g. timed out).
    time : float
        Wall time [s].
    success : bool
    """

    label: str
    solver: str
    status: str
    iterations: int
    time: float
    success: bool


@dataclass
class Plan:
    """The outcome of :func:`plan`.

    Attributes
    ----------
    problem : DockingProblem
        The problem of the last attempt (its horizon and funnel form).
    solution : Solution or None
        Its solution (None when every attempt timed out, or the checks refused the request).
    verdict : {"solved", "infeasible", "did not converge", "timed out", "impossible"}
        ``"impossible"``: a physical check failed and nothing was solved.
    reasons : list of str
        The physical reasons found by :func:`auvsym.ocp.feasibility.physical_limits`.
    attempts : list of Attempt
    """

    problem: DockingProblem
    solution: Solution | None
    verdict: str
    reasons: list = field(default_factory=list)
    attempts: list = field(default_factory=list)

    @property
    def solve_time(self) -> float:
        """Solver wall time summed over the attempts [s]."""
        return sum(a.time for a in self.attempts)

    @property
    def iterations(self) -> int:
        """Iterations of the last attempt (-1 when it timed out)."""
        return self.attempts[-1].iterations if self.attempts else -1

    def message(self) -> str:
        """One line for the user: what the solvers concluded and why."""
        if self.verdict == "solved":
            last = self.attempts[-1]
            return f"solved by {last.solver} ({last.label}) in {last.iterations} iterations"
        reason = ("; ".join(self.reasons)) if self.reasons else ""
        if self.verdict == "impossible":
            return f"impossible request: {reason}"
        tried = ", ".join(f"{a.label} by {a.solver}: {a.status}" for a in self.attempts)
        if self.verdict == "infeasible":
            why = reason or ("no physical reason found by the checks (entry speed against the current, holding "
                             "the axis across it); the constraint most violated at the solver's last point: "
                             + _binding(self.problem, self.solution))
            return f"infeasible (IPOPT's certificate of local infeasibility; {tried}): {why}"
        if self.verdict == "timed out":
            return f"did not finish within the guard ({tried})"
        return f"did not converge ({self.iterations} iterations; {tried})" + (f"; note: {reason}" if reason else "")


def _binding(problem: DockingProblem, solution: Solution | None) -> str:
    if solution is None or not solution.binding:
        return "unknown"
    return f"{solution.binding} (by {solution.binding_violation:.3g})"


def _problem(scenario: Scenario, intervals: int | None = None, funnel: str = "keep-out",
             point: bool = False, corridor_scale: dict[str, float] | None = None) -> DockingProblem:
    """The problem of ``scenario`` on ``intervals`` (default: the scenario's) with the ``funnel`` form (the
    point problem with ``point``; the corridor at the nodes scaled by ``corridor_scale``), built once per
    process (dicts are unhashable, hence the repr key)."""
    intervals = intervals or scenario.discretisation["intervals"]
    scale = tuple(sorted((corridor_scale or {}).items()))
    key = (repr(sorted(vars(scenario).items())), intervals, funnel, point, scale)
    if key not in _CACHE:
        # one planning model per scenario: the horizon and the funnel form do not change it, and a second
        # model would load the vehicle, build its equations and translate them again (seconds)
        same = [v for k, v in _CACHE.items() if isinstance(k[0], str) and k[0] == key[0]]
        if not same:
            _CACHE.clear()
        model = same[0].model if same else None
        with phase("build"):
            _CACHE[key] = DockingProblem(scenario, intervals=intervals, funnel=funnel, point=point, model=model,
                                         corridor_scale=dict(scale))
    return _CACHE[key]


def _solver(problem: DockingProblem, name: str, retry: bool, guard: float | None) -> Solver:
    key = (id(problem), name, retry, guard)
    if key not in _CACHE:
        options = dict(_RETRY_OPTIONS) if retry and name == "ipopt" else {}
        if guard is not None and name == "ipopt":
            options["ipopt.max_wall_time"] = float(guard)
        with phase("build"):
            _CACHE[key] = Solver(problem, name, options=options or None)
    return _CACHE[key]


def horizon_intervals(scenario: Scenario, duration: float, max_interval: float = math.inf) -> int:
    """Number of intervals for a plan of about ``duration``.

    Parameters
    ----------
    scenario : Scenario
        Supplies the smallest number, ``discretisation.intervals``.
    duration : float
        Expected duration of the approach [s] (the autopilot guess's).
    max_interval : float
        The longest interval the integrator tolerates [s] (``DockingProblem.max_interval``).

    Returns
    -------
    int
        About :data:`INTERVAL` s per interval, rounded up to a multiple of 25, at most 100, but enough
        that ``1.25 duration`` fits in intervals of ``max_interval`` (up to 200); never fewer than the
        scenario's intervals.
    """
    wanted = min(math.ceil(duration / INTERVAL / _INTERVAL_STEP) * _INTERVAL_STEP, _MAX_INTERVALS)
    if math.isfinite(max_interval):
        stable = math.ceil(_SLACK * duration / max_interval / _INTERVAL_STEP) * _INTERVAL_STEP
        wanted = max(wanted, min(stable, _MAX_STABLE_INTERVALS))
    return int(max(scenario.discretisation["intervals"], wanted))


def _fatrop_child(connection, solver, guess, x0, current):
    try:
        connection.send(solver.solve(guess, x0=x0, current=current, check=False))
    except BaseException as exc:  # noqa: BLE001 - reported to the parent, which decides
        connection.send(exc)
    finally:
        connection.close()


def guarded_solve(solver: Solver, guess: np.ndarray | Solution, x0: np.ndarray, current: np.ndarray,
                  guard: float | None) -> Solution | None:
    """``solver.solve(guess, x0=x0, current=current, check=False)`` stopped after ``guard`` seconds.

    IPOPT stops itself (its ``max_wall_time`` option is set by :func:`plan`; the solve returns with
    status ``Maximum_WallTime_Exceeded``). FATROP runs in a forked child process, stopped at the guard.

    Parameters
    ----------
    solver : Solver
    guess : numpy.ndarray or Solution
    x0 : numpy.ndarray, shape (nx,)
        Reduced start state.
    current : numpy.ndarray, shape (nc,)
        NED current [m/s].
    guard : float or None
        Seconds; None: no guard.

    Returns
    -------
    Solution or None
        None when the solver ran into the guard.
    """
    if solver.name == "ipopt" or guard is None or "fork" not in multiprocessing.get_all_start_methods():
        solution = solver.solve(guess, x0=x0, current=current, check=False)
        return None if solution.status == "Maximum_WallTime_Exceeded" else solution
    context = multiprocessing.get_context("fork")
    parent, child = context.Pipe(duplex=False)
    process = context.Process(target=_fatrop_child, args=(child, solver, guess, x0, current), daemon=True)
    process.start()
    child.close()
    try:
        if parent.poll(guard):
            result = parent.recv()
            if isinstance(result, BaseException):
                raise result
            return result
        return None
    finally:
        if process.is_alive():
            process.kill()
        process.join()
        parent.close()


def _other(name: str) -> str:
    return "fatrop" if name == "ipopt" else "ipopt"


def plan(scenario: Scenario, x0: np.ndarray | None = None, current: np.ndarray | None = None,
         solver: str = "ipopt", guard: float | None = GUARD, check: bool = True) -> Plan:
    """Plan one docking approach robustly (module docstring).

    Parameters
    ----------
    scenario : Scenario
        The docking scenario (problems are built once per process and horizon, then reused).
    x0 : numpy.ndarray, shape (nx,), optional
        Reduced start state [m/s, rad/s, m, rad] (default: the scenario's).
    current : numpy.ndarray, shape (nc,), optional
        NED ocean current [m/s], known to the planner (default: the scenario's).
    solver : {"ipopt", "fatrop"}
        The first solver of every attempt; the other takes over an attempt that runs into the guard.
    guard : float or None
        Wall-clock limit [s] of every solver call.
    check : bool
        Run the physical checks first and refuse an impossible request (verdict ``"impossible"``).

    Returns
    -------
    Plan
    """
    base = _problem(scenario)
    x0 = base.initial_state() if x0 is None else np.asarray(x0, float)
    current = base.current() if current is None else np.asarray(current, float)
    reasons = physical_limits(base, current) if check else []
    if reasons:
        return Plan(base, None, "impossible", reasons)
    with phase("guess"):
        run = autopilot_run(base, x0, current)  # the keep-out attempts' guesses reuse it on their grids
    intervals = horizon_intervals(scenario, run[2], base.max_interval)
    attempts: list[Attempt] = []
    steps = ((intervals, False, "keep-out", f"keep-out funnel, N = {intervals}"),
             (intervals + 2 * _INTERVAL_STEP, True, "keep-out", f"keep-out funnel, N = {intervals + 50}, retry"),
             (intervals, False, "wall", f"wall-only funnel, N = {intervals}"))
    problem, solution = base, None
    for n, retry, funnel, label in steps:
        problem = _problem(scenario, n, funnel)
        with phase("guess"):
            guess = autopilot_guess(problem, x0, current, run if funnel == "keep-out" else None)
        solution = _attempt(problem, solver, retry, guard, guess, x0, current, label, attempts)
        if (solution is None or not solution.success) and not retry:
            # the point problem first (the hull shrunk to its CB, the corridor open), then the hull from it
            point = _attempt(_problem(scenario, n, funnel, point=True), solver, retry, guard, guess, x0, current,
                             f"{label}, the point problem first", attempts)
            if point is not None and point.success:
                solution = _attempt(problem, solver, retry, guard, point.w, x0, current,
                                    f"{label}, from the point problem's optimum", attempts)
        if solution is not None and solution.success:
            problem, solution = _refined(scenario, problem, solution, solver, guard, x0, current, attempts)
            return Plan(problem, solution, "solved", [], attempts)
    problem = _problem(scenario, intervals, "wall")
    solution = _continuation(problem, solver, guard, x0, current, attempts) or solution
    if solution is not None and solution.success:
        problem, solution = _refined(scenario, problem, solution, solver, guard, x0, current, attempts)
        return Plan(problem, solution, "solved", [], attempts)
    if all(a.status == "timed out" for a in attempts):
        verdict = "timed out"
    elif any(a.status == _INFEASIBLE for a in attempts):
        verdict = "infeasible"
    else:
        verdict = "did not converge"
    return Plan(problem, solution, verdict, physical_limits(base, current) if not check else [], attempts)


def _attempt(problem, solver, retry, guard, guess, x0, current, label, attempts) -> Solution | None:
    """One attempt by ``solver``, by the other one if the first runs into the guard."""
    for name in (solver, _other(solver)):
        engine = _solver(problem, name, retry, guard)
        start = time.perf_counter()
        with phase("solve"):
            solution = guarded_solve(engine, guess, x0, current, guard)
        if solution is None:
            attempts.append(Attempt(label, name, "timed out", -1, time.perf_counter() - start, False))
            continue
        attempts.append(Attempt(label, name, solution.status, solution.iterations, solution.solve_time,
                                solution.success))
        return solution
    return None


def _refined(scenario, problem, solution, solver, guard, x0, current, attempts) -> tuple[DockingProblem, Solution]:
    """The plan, or, if its path between the nodes (the constraints hold at the nodes) takes the hull
    through the wall, the plan solved again on 50 % more intervals from it; if it leaves the alignment
    corridor, solved again from it with that bound tightened at the nodes by 1.5 times the excess and 1 %
    (the bulge between the nodes stays about the same). Up to twice."""
    from .verify import plan_report, resampled

    for _ in range(_REFINEMENTS):
        report = plan_report(problem, solution)
        scale, N = dict(problem.corridor_scale), problem.N
        if report.through_wall:
            N = math.ceil(1.5 * N / _INTERVAL_STEP) * _INTERVAL_STEP
            why = f"N = {N} (the path crossed the wall between the nodes)"
        elif report.corridor_excess > 0:
            name = report.corridor_worst.replace(" ", "_")
            scale[name] = scale.get(name, 1.0) * max(1.0 - 1.5 * report.corridor_excess - 0.01, 0.5)
            why = (f"N = {N}, the {report.corridor_worst} bound at the nodes x {scale[name]:.3f} (the path left "
                   f"the alignment corridor between them by {report.corridor_excess * 100:.1f} %)")
        else:
            break
        finer = _problem(scenario, N, problem.funnel, corridor_scale=scale)
        guess = resampled(finer, solution).w if N != problem.N else solution.w
        refined = _attempt(finer, solver, False, guard, guess, x0, current, f"{problem.funnel} funnel, {why}", attempts)
        if refined is None or not refined.success:
            break
        problem, solution = finer, refined
    return problem, solution


def _continuation(problem, solver, guard, x0, current, attempts) -> Solution | None:
    label = "wall-only funnel, continuation in the current"
    for name in (solver, _other(solver)):
        start = time.perf_counter()
        solution, _ = solve_by_current_continuation(_solver(problem, name, False, guard), x0, current, guard=guard)
        if solution is None:
            attempts.append(Attempt(label, name, "timed out", -1, time.perf_counter() - start, False))
            continue
        attempts.append(Attempt(label, name, solution.status, solution.iterations, time.perf_counter() - start,
                                solution.success))
        return solution
    return None


def solve_by_current_continuation(solver: Solver, x0: np.ndarray, current: np.ndarray,
                                  fractions: tuple[float, ...] = CONTINUATION,
                                  guard: float | None = None) -> tuple[Solution | None, float]:
    """Solve in still water first, then in ``fractions`` of the current, each solve starting from the last.

    A start that IPOPT declares infeasible in a strong current from the autopilot guess (D5 seed 0, case
    193: close, fast, at a steep bearing, with the current across the axis) can be solvable from the
    still-water optimum, which the current then only deforms.

    Parameters
    ----------
    solver : Solver
        The solver of the problem to solve.
    x0 : numpy.ndarray, shape (nx,)
        Reduced start state [m/s, rad/s, m, rad].
    current : numpy.ndarray, shape (nc,)
        The NED current [m/s] of the last step.
    fractions : tuple of float
        Increasing fractions of ``current``, the last one 1.
    guard : float, optional
        Wall-clock limit [s] of each step (:func:`guarded_solve`).

    Returns
    -------
    solution : Solution or None
        The last solve (``success`` False if a step failed: the continuation stops there; None if a
        step ran into its guard).
    solve_time : float
        Solver wall time summed over the steps [s].
    """
    current = np.asarray(current, float)
    guess, spent, solution = autopilot_guess(solver.problem, x0, fractions[0] * current), 0.0, None
    for fraction in fractions:
        solution = guarded_solve(solver, guess, x0, fraction * current, guard)
        if solution is None:
            return None, spent
        spent += solution.solve_time
        if not solution.success:
            break
        guess = solution.w
    return solution, spent


def plan_case(scenario: Scenario, x0: np.ndarray, current: np.ndarray,
              guard: float | None = GUARD) -> tuple[DockingProblem, Solution, int, float]:
    """:func:`plan` for the capture study, as a tuple (no physical checks: an impossible case is a miss).

    Parameters
    ----------
    scenario : Scenario
    x0 : numpy.ndarray, shape (nx,)
        Reduced start state [m/s, rad/s, m, rad].
    current : numpy.ndarray, shape (nc,)
        NED ocean current [m/s], known to the planner.
    guard : float, optional
        Wall-clock limit [s] of every solver call.

    Returns
    -------
    problem : DockingProblem
        The problem (horizon, funnel form) of the last attempt.
    solution : Solution or None
        Its solution (``success`` False, or None when timed out, if every attempt failed).
    attempts : int
        Solver calls made (a continuation counts as one).
    solve_time : float
        Solver wall time summed over the attempts [s].
    """
    result = plan(scenario, x0, current, guard=guard, check=False)
    return result.problem, result.solution, len(result.attempts), result.solve_time
