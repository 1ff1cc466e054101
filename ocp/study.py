"""Monte-Carlo capture study: how often does the vehicle end up in the dock?

Each case draws, from one seeded generator, a start (range, bearing from the dock axis, heading
offset, depth offset, speed), an ocean current (fixed speed, random horizontal direction) and a
true vehicle whose hydrodynamic and thrust-law coefficients are perturbed by their confidence grades
(a log-normal factor with the grade's relative standard deviation from :data:`auvsym.confidence.CONFIDENCE`,
so a coefficient never changes sign). The plan is solved on the nominal model with the current known,
by the robust path of :mod:`auvsym.ocp.plan` (horizon sized by the approach's duration, retries, the
wall-only funnel, continuation);
the trajectory is flown by TVLQR on the perturbed plant, and a run that strays from the plan by more
than ``StudyOptions.replan_deviation`` is flown by the receding-horizon MPC instead (both outcomes are
kept). Captured = the hull never crossed the funnel wall on the way (:mod:`auvsym.ocp.geometry`), and
inside the mouth with the heading error and the entry speed within tolerance at the dock plane (see
:class:`auvsym.ocp.verify.DockingOutcome`); every run reports the hull's smallest clearance to the
wall, planned and flown, and the worst heading error inside the funnel.

Cases run in local worker processes (each builds the problem once) or, with a scheduler address,
on a ``dask.distributed`` cluster (optional extra ``auvsym[dask]``).
"""

from __future__ import annotations

import csv
import io
import math
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from os import PathLike

import numpy as np

from auvsym.io import atomic_write_text
from auvsym.uncertainty import perturbation_factors

from .derivatives import nlp_derivatives
from .mpc import run_mpc
from .plan import CONTINUATION, INTERVAL, _problem, horizon_intervals, plan, plan_case, solve_by_current_continuation
from .problem import DockingProblem
from .scenario import Scenario
from .solve import Solution
from .verify import _FEEDBACK_PER_INTERVAL, DockingOutcome, make_truth, plan_report, track_tvlqr

__all__ = ["StudyOptions", "StudyResult", "sample_cases", "case_conditions", "plan_case", "horizon_intervals",
           "run_case", "run_study", "wilson_interval", "solve_by_current_continuation", "CONTINUATION", "INTERVAL",
           "perturbed_params"]

#: The factors :meth:`StudyResult.miss_factors` ranks: the sampled ones, with the current's direction as the
#: shares of its speed across the dock axis (``|sin|``) and along it (``cos``, positive into the dock)
FACTORS = ("range", "bearing", "heading", "depth_offset", "speed", "current_across", "current_along")


def factor(case: dict, name: str) -> float:
    """The value of one of :data:`FACTORS` in a case (``bearing`` and ``heading`` by magnitude [rad])."""
    if name == "current_across":
        return abs(math.sin(case["current_direction"]))
    if name == "current_along":
        return math.cos(case["current_direction"])
    return abs(case[name]) if name in ("bearing", "heading") else case[name]


@dataclass(frozen=True)
class StudyOptions:
    """Ranges of the sampled factors (D5 defaults) and the closed-loop settings of a study.

    Attributes
    ----------
    range : tuple of float
        ``(min, max)`` start distance from the dock [m], drawn uniformly.
    bearing_deg : float
        Half-width [deg] of the uniform start bearing off the dock axis (6DOF; 0 in 3DOF).
    heading_deg : float
        Half-width [deg] of the uniform start heading off the dock heading (6DOF; 0 in 3DOF).
    depth_offset : float
        Half-width [m] of the uniform start depth below the dock (clipped to the water column).
    speed : tuple of float
        ``(min, max)`` start surge speed [m/s], drawn uniformly.
    current_speed : float
        Ocean current speed [m/s]; its horizontal direction is drawn uniformly (3DOF: along or against
        the dock axis).
    perturb : bool
        Fly each case on a true vehicle with perturbed coefficients (the hydrodynamic ones,
        :func:`auvsym.uncertainty.uncertain`); False: the nominal one.
    perturbation_scale : float
        Multiplies each grade's relative standard deviation (1: the vehicle table's stated uncertainty).
    replan_deviation : float
        Largest distance [m] of the TVLQR run from the plan before the case is flown by the MPC instead.
    mpc_period : float
        Re-planning period [s] of that MPC.
    mpc_max_iter : int, optional
        Iteration budget of each of its re-solves (a re-plan not converged within it keeps the previous
        plan's tail); None: the solver's own limit (500). A budget makes a study cheaper but the MPC
        weaker: on vertical_plane seed 3 only the full re-solves dock (30, 60 and 100 iterations: through
        the wall), and so on D3 at 0.2 m/s, 45 deg (30: through the wall); on D5 seed 0, case 0, the
        other way round (500: 530 s and through the wall; 40: 85 s, captured).
    """

    range: tuple[float, float] = (20.0, 60.0)
    bearing_deg: float = 60.0
    heading_deg: float = 45.0
    depth_offset: float = 5.0
    speed: tuple[float, float] = (0.5, 2.0)
    current_speed: float = 0.2
    perturb: bool = True
    perturbation_scale: float = 1.0
    #: the plan is flown by TVLQR; a run that strays more than this [m] from the plan is flown again
    #: by the receding-horizon MPC (re-planning every ``mpc_period`` s) and that outcome counts
    replan_deviation: float = 1.0
    mpc_period: float = 2.0
    mpc_max_iter: int | None = None


def sample_cases(scenario: Scenario, runs: int, seed: int = 0,
                 options: StudyOptions = StudyOptions()) -> list[dict]:
    """The ``runs`` cases of a study as dicts of factors; same seed, same cases.

    Parameters
    ----------
    scenario : Scenario
        Its ``dof`` decides whether bearing, heading and a horizontal current direction are drawn.
    runs : int
        Number of cases.
    seed : int
        Seed of the NumPy generator all factors are drawn from, in case order.
    options : StudyOptions
        Ranges of the factors.

    Returns
    -------
    list of dict
        One per case: ``index``; ``range`` [m]; ``bearing``, ``heading`` [rad] (0 in 3DOF);
        ``depth_offset`` [m] below the dock; ``speed`` [m/s]; ``current_direction`` [rad] from the dock
        heading (3DOF: 0 or pi); ``perturbation_seed`` (int) of the plant's coefficients.
    """
    rng = np.random.default_rng(seed)
    six = scenario.dof == 6
    cases = []
    for i in range(runs):
        case = {"index": i, "range": rng.uniform(*options.range),
                "bearing": math.radians(rng.uniform(-options.bearing_deg, options.bearing_deg)) if six else 0.0,
                "heading": math.radians(rng.uniform(-options.heading_deg, options.heading_deg)) if six else 0.0,
                "depth_offset": rng.uniform(-options.depth_offset, options.depth_offset),
                "speed": rng.uniform(*options.speed),
                "current_direction": rng.uniform(0, 2 * math.pi) if six else rng.choice([0.0, math.pi]),
                "perturbation_seed": int(rng.integers(2 ** 31))}
        cases.append(case)
    return cases


def perturbed_params(problem: DockingProblem, seed: int, scale: float = 1.0) -> np.ndarray:
    """The planning model's parameters with its uncertain coefficients drawn from their grades.

    One draw of :func:`auvsym.uncertainty.perturbation_factors` (log-normal factors, hydrodynamic and
    thrust-law coefficients) applied to ``problem.params``.

    Parameters
    ----------
    problem : DockingProblem
        Gives the parameter names and values and the vehicle's grades.
    seed : int
        Seed of the generator.
    scale : float
        Multiplies every grade's relative standard deviation (0: no perturbation).

    Returns
    -------
    numpy.ndarray, shape (n_p,)
    """
    names = problem.model.param_names
    factors = perturbation_factors(problem.vehicle, names, seed, scale)
    return problem.params * np.array([factors.get(name, 1.0) for name in names])


def case_conditions(problem: DockingProblem, case: dict,
                    options: StudyOptions = StudyOptions()) -> tuple[np.ndarray, np.ndarray]:
    """The start state and the current of a sampled ``case`` on ``problem``.

    Parameters
    ----------
    problem : DockingProblem
        Supplies the dock, the water column and the state and current names.
    case : dict
        One case of :func:`sample_cases`.
    options : StudyOptions
        Supplies ``current_speed`` [m/s].

    Returns
    -------
    x0 : numpy.ndarray, shape (nx,)
        Reduced start state: ``case["range"]`` m from the dock at ``case["bearing"]`` off its axis, heading
        ``case["heading"]`` off the dock heading, ``case["depth_offset"]`` m below the dock (clipped to the
        water column), surge speed ``case["speed"]`` [m/s]; the other velocities and pitch 0.
    current : numpy.ndarray, shape (nc,)
        ``options.current_speed`` m/s towards ``case["current_direction"]`` from the dock heading.
    """
    scenario = problem.scenario
    dyn, dock = problem.dyn, scenario.dock
    x0 = problem.initial_state()
    along, lateral = -case["range"] * math.cos(case["bearing"]), case["range"] * math.sin(case["bearing"])
    c, s = math.cos(dock["heading"]), math.sin(dock["heading"])
    values = {"x": dock["x"] + c * along - s * lateral, "y": dock["y"] + s * along + c * lateral,
              "z": float(np.clip(dock["depth"] + case["depth_offset"], scenario.limits["depth_min"],
                                 scenario.limits["seabed_depth"])),
              "psi": dock["heading"] + case["heading"], "u": case["speed"]}
    for name, value in values.items():
        if name in dyn.state_names:
            x0[dyn.state_names.index(name)] = value
    direction = dock["heading"] + case["current_direction"]
    ned = {"current_x": options.current_speed * math.cos(direction),
           "current_y": options.current_speed * math.sin(direction), "current_z": 0.0}
    return x0, np.array([ned[n] for n in problem.model.current_names])


def run_case(scenario: Scenario, case: dict, options: StudyOptions = StudyOptions()) -> dict:
    """Plan and fly one case.

    The plan (:func:`auvsym.ocp.plan.plan`: the physical checks first, then the robust path) is solved on
    the nominal model with the current known, then flown by TVLQR on the perturbed plant; a run that
    strays more than ``options.replan_deviation`` from the plan, or whose hull crosses the wall, is flown
    by the receding-horizon MPC instead (re-planning in the current it estimates), and that outcome
    counts. Captured: the hull never crossed the funnel wall, and the terminal checks of
    :class:`auvsym.ocp.verify.DockingOutcome`.

    Parameters
    ----------
    scenario : Scenario
        The docking scenario.
    case : dict
        One case of :func:`sample_cases`.
    options : StudyOptions
        Current speed, perturbation switch and closed-loop settings.

    Returns
    -------
    dict
        The case's factors with the outcome: ``converged`` (bool), ``captured`` (bool), ``radial`` [m]
        (distance from the axis at the dock plane; NaN if not reached), ``heading_error`` [rad] and
        ``entry_speed`` [m/s] (ground speed along the axis) there, ``clearance`` [m] (the smallest
        distance between the hull and the funnel wall over the flown path, negative through it),
        ``heading_inside`` [rad] (the worst heading error while inside the funnel's length),
        ``plan_clearance`` [m] and ``plan_heading_inside`` [rad] (the same of the plan),
        ``plan_corridor_excess`` (the plan's largest excess over the alignment corridor, relative to its
        bound: <= 0 inside it, see :class:`auvsym.ocp.geometry.PathReport`), ``solve_time``
        [s] summed over the attempts, ``iterations``, ``intervals``, ``attempts``, ``tvlqr_captured``
        (bool), ``deviation`` [m] of the TVLQR run from the plan, ``controller``: "tvlqr", "mpc"
        (re-planned) or "none" (no plan); ``verdict`` of the planner (:class:`auvsym.ocp.plan.Plan`) and
        the physical ``reason`` of an impossible case. Without a plan the outcome numbers are NaN.
    """
    problem = _problem(scenario)
    x0, current = case_conditions(problem, case, options)
    result = dict(case)
    planned = plan(scenario, x0, current)
    problem, solution = planned.problem, planned.solution
    solve_time = planned.solve_time
    result.update(intervals=problem.N, attempts=len(planned.attempts), verdict=planned.verdict,
                  reason=planned.reasons[0] if planned.reasons else "")
    if solution is None or not solution.success:
        result.update(converged=False, captured=False, radial=math.nan, heading_error=math.nan,
                      entry_speed=math.nan, clearance=math.nan, heading_inside=math.nan, plan_clearance=math.nan,
                      plan_heading_inside=math.nan, plan_corridor_excess=math.nan, solve_time=solve_time,
                      iterations=solution.iterations if solution is not None else -1,
                      tvlqr_captured=False, deviation=math.nan, controller="none")
        return result
    report = plan_report(problem, solution)
    scale = options.perturbation_scale if options.perturb else 0.0
    plant = make_truth(problem, perturbed_params(problem, case["perturbation_seed"], scale), current)
    outcome = track_tvlqr(problem, solution, plant)
    deviation = tracking_deviation(problem, solution, outcome)
    tvlqr_captured, controller = outcome.captured, "tvlqr"
    if deviation > options.replan_deviation or outcome.path.through_wall:
        outcome = run_mpc(problem, solution, plant, period=options.mpc_period, max_iter=options.mpc_max_iter)[0]
        controller = "mpc"
    result.update(converged=True, captured=outcome.captured, radial=outcome.radial if outcome.reached else math.nan,
                  heading_error=outcome.heading, entry_speed=outcome.speed, clearance=outcome.path.clearance,
                  heading_inside=outcome.path.heading_inside, plan_clearance=report.clearance,
                  plan_heading_inside=report.heading_inside, plan_corridor_excess=report.corridor_excess,
                  solve_time=solve_time,
                  iterations=solution.iterations, tvlqr_captured=tvlqr_captured, deviation=deviation,
                  controller=controller)
    return result


def tracking_deviation(problem: DockingProblem, solution: Solution, outcome: DockingOutcome) -> float:
    """Largest horizontal-and-vertical distance [m] between the flown path and the plan at the plan's nodes
    (the closed-loop run samples ``_FEEDBACK_PER_INTERVAL`` steps per interval, so node k is row k * M).

    Parameters
    ----------
    problem : DockingProblem
        The problem of the plan.
    solution : Solution
        The plan.
    outcome : DockingOutcome
        The closed-loop run (:func:`auvsym.ocp.verify.track_tvlqr`); nodes after its end are not compared.

    Returns
    -------
    float
        Distance [m] (3D in 6DOF, in the vertical plane in 3DOF).
    """
    rows = np.arange(problem.N + 1) * _FEEDBACK_PER_INTERVAL
    rows = rows[rows < len(outcome.X)]
    position = [problem.index(n) for n in ("x", "y", "z") if n in problem.dyn.state_names]
    gap = outcome.X[rows][:, position] - solution.X[:len(rows)][:, position]
    return float(np.max(np.linalg.norm(gap, axis=1)))


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (95 % for z = 1.96).

    Parameters
    ----------
    successes : int
        Successes (e.g. captured runs), ``0 <= successes <= n``.
    n : int
        Trials (runs).
    z : float
        Standard-normal quantile of the confidence level.

    Returns
    -------
    tuple of float
        ``(low, high)`` bounds of the proportion, within [0, 1]; ``(0, 1)`` for ``n = 0``.
    """
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


@dataclass(frozen=True)
class StudyResult:
    """Per-case results of a study and their summary.

    Attributes
    ----------
    scenario : str
        Name of the scenario.
    cases : list of dict
        One dict per finished run (:func:`run_case`), sorted by case index.
    interrupted : bool
        Ctrl-C stopped the study: ``cases`` holds the runs finished before it.
    """

    scenario: str
    cases: list
    interrupted: bool = False

    @property
    def capture_probability(self) -> float:
        """Fraction of the runs that ended captured, in [0, 1]."""
        return sum(c["captured"] for c in self.cases) / len(self.cases)

    def miss_factors(self) -> list[tuple[str, float]]:
        """Factors ranked by how differently they are distributed in missed and captured cases.

        Returns
        -------
        list of (str, float)
            ``(factor, d)`` for each of :data:`FACTORS`, largest ``|d|`` first: the mean of the missed
            cases minus that of the captured ones over the pooled standard deviation (dimensionless;
            each factor's value by :func:`factor`). Empty if every run was captured or none was.
        """
        missed = [c for c in self.cases if not c["captured"]]
        hit = [c for c in self.cases if c["captured"]]
        if not missed or not hit:
            return []
        ranking = []
        for name in FACTORS:
            a, b = (np.array([factor(c, name) for c in group]) for group in (missed, hit))
            spread = np.std(np.r_[a, b]) or 1.0
            ranking.append((name, float((a.mean() - b.mean()) / spread)))
        return sorted(ranking, key=lambda item: -abs(item[1]))

    def summary(self) -> str:
        """A few lines for the terminal: runs and converged solves (why the others have no plan), capture
        probability with its 95 % Wilson interval (also of the physically possible runs alone), closed-loop
        counts (TVLQR alone, re-planned by MPC), hull clearances, solve-time median and 95th percentile [s],
        and the factors of :meth:`miss_factors`."""
        n = len(self.cases)
        captured = sum(c["captured"] for c in self.cases)
        converged = sum(c["converged"] for c in self.cases)
        verdicts = [c.get("verdict", "") for c in self.cases if not c["converged"]]
        lines = [f"{self.scenario}: {n} runs, solver converged in {converged}/{n}"
                 + ("" if not verdicts else " (no plan: " + ", ".join(f"{v} {verdicts.count(v)}"
                                                                     for v in sorted(set(verdicts))) + ")")]
        impossible = [c for c in self.cases if c.get("verdict") == "impossible"]
        if impossible:
            lines.append(f"{len(impossible)} runs impossible before solving (physical check), e.g. run "
                         f"{impossible[0]['index']}: {impossible[0]['reason']}")
        low, high = wilson_interval(captured, n)
        lines.append(f"capture probability {captured / n:.3f} (95 % CI {low:.3f} - {high:.3f})")
        possible = n - len(impossible)
        if impossible and possible:
            low, high = wilson_interval(captured, possible)
            lines.append(f"capture probability of the {possible} physically possible runs {captured / possible:.3f} "
                         f"(95 % CI {low:.3f} - {high:.3f})")
        if "controller" in self.cases[0]:
            replanned = sum(c["controller"] == "mpc" for c in self.cases)
            tvlqr = sum(c["tvlqr_captured"] for c in self.cases)
            lines.append(f"closed loop: TVLQR alone captured {tvlqr}/{n}; {replanned} runs strayed from the plan "
                         f"and were flown by MPC re-planning")
        clear = np.array([c.get("clearance", math.nan) for c in self.cases], float)
        plan_clear = np.array([c.get("plan_clearance", math.nan) for c in self.cases], float)
        if np.any(np.isfinite(clear)):
            through = int(np.sum(clear < 0))
            excess = np.array([c.get("plan_corridor_excess", math.nan) for c in self.cases], float)
            if np.any(np.isfinite(excess)):
                lines.append(f"alignment corridor: {int(np.sum(excess > 0))} plans outside it (largest excess "
                             f"{max(float(np.nanmax(excess)), 0.0):.1%} of its bound)")
            lines.append(f"hull clearance to the funnel wall: plans min {np.nanmin(plan_clear) * 100:+.1f} cm "
                         f"({int(np.sum(plan_clear < 0))} through the wall), flown min "
                         f"{np.nanmin(clear) * 100:+.1f} cm ({through} through the wall"
                         f"{', counted as not captured' if through else ''})")
        times = np.array([c["solve_time"] for c in self.cases])
        lines.append(f"solve time median {np.median(times):.3f} s, 95th percentile {np.percentile(times, 95):.3f} s")
        factors = self.miss_factors()
        if factors:
            lines.append("misses vs captures (standardised mean difference): "
                         + ", ".join(f"{name} {d:+.2f}" for name, d in factors))
        return "\n".join(lines)

    def write_csv(self, path: str | PathLike) -> None:
        """Write one row per run (the keys of :func:`run_case`, SI units, angles in rad), atomically.

        Parameters
        ----------
        path : str or os.PathLike
            The CSV file; its folder must exist.
        """
        keys = list(self.cases[0])
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(keys)
        for c in self.cases:
            writer.writerow([f"{c[k]:.6g}" if isinstance(c[k], float) else str(c[k]) for k in keys])
        atomic_write_text(path, buffer.getvalue())


def run_study(scenario: Scenario, runs: int = 200, seed: int = 0, workers: int = 1, dask_address: str | None = None,
              options: StudyOptions = StudyOptions(), progress: bool = False) -> StudyResult:
    """Run a seeded Monte-Carlo study locally (``workers`` processes) or on a Dask cluster.

    Ctrl-C (KeyboardInterrupt) stops the study on every path: the cases not started are cancelled and
    the runs finished so far are returned, marked ``interrupted``; with none finished the interrupt is
    raised again.

    Parameters
    ----------
    scenario : Scenario
        The docking scenario every case starts from (its dock, funnel, limits and discretisation).
    runs : int
        Number of cases, at least 1.
    seed : int
        Seed of :func:`sample_cases`: the same seed gives the same cases and, run on any path, the same
        outcomes.
    workers : int
        Local worker processes (1: run in this process). Ignored with ``dask_address``.
    dask_address : str, optional
        Address of a ``dask.distributed`` scheduler (e.g. ``"tcp://host:8786"``) to run the cases on
        (needs the extra ``auvsym[dask]``).
    options : StudyOptions
        Ranges of the sampled factors and the closed-loop settings.
    progress : bool
        Show a tqdm progress bar (on stderr) counting finished runs.

    Returns
    -------
    StudyResult
        One dict per finished case (see :func:`run_case`), sorted by case index.

    Raises
    ------
    ValueError
        ``runs`` < 1, or ``dask_address`` given without dask installed.
    KeyboardInterrupt
        Ctrl-C before any run finished.
    """
    if runs < 1:
        raise ValueError(f"runs must be at least 1, not {runs}")
    from tqdm import tqdm

    cases = sample_cases(scenario, runs, seed, options)
    # compile the stage derivatives here once, so parallel workers load them from the cache instead of
    # all compiling the same library at the same time
    nlp_derivatives(_problem(scenario))
    with tqdm(total=runs, desc="docking runs", unit="run", disable=not progress) as bar:
        if dask_address is not None:
            results, interrupted = _run_on_dask(dask_address, scenario, cases, options, bar)
        elif workers > 1:
            results, interrupted = _run_in_processes(workers, scenario, cases, options, bar)
        else:
            results, interrupted = _run_here(scenario, cases, options, bar)
    if interrupted and not results:
        raise KeyboardInterrupt
    return StudyResult(scenario=scenario.name, cases=sorted(results, key=lambda c: c["index"]),
                       interrupted=interrupted)


def _run_here(scenario: Scenario, cases: list[dict], options: StudyOptions, bar) -> tuple[list[dict], bool]:
    """The cases one after the other in this process: (finished runs, interrupted)."""
    results = []
    try:
        for case in cases:
            results.append(run_case(scenario, case, options))
            bar.update()
    except KeyboardInterrupt:
        return results, True
    return results, False


def _run_in_processes(workers: int, scenario: Scenario, cases: list[dict], options: StudyOptions,
                      bar) -> tuple[list[dict], bool]:
    """The cases on ``workers`` local processes, collected as they finish: (finished runs, interrupted).

    On Ctrl-C the cases not started are cancelled and the pool waits for the running ones: a Ctrl-C on
    the terminal reaches the workers too (same process group), so they stop at once
    (:func:`_run_case_in_worker`) and only the runs finished before it are kept; an interrupt sent to
    this process alone lets the cases already handed to the workers finish, and they are kept too."""
    futures, interrupted = [], False
    pool = ProcessPoolExecutor(workers)
    try:
        for case in cases:
            futures.append(pool.submit(_run_case_in_worker, scenario, case, options))
        for future in as_completed(futures):
            future.result()  # a failed case raises here (and the finally cancels the rest)
            bar.update()
    except KeyboardInterrupt:
        interrupted = True
    finally:
        pool.shutdown(cancel_futures=True)
    # after the shutdown every future not cancelled is done: with a run, or with the interrupt
    return [f.result() for f in futures if not f.cancelled() and f.exception() is None], interrupted


def _run_case_in_worker(scenario: Scenario, case: dict, options: StudyOptions) -> dict:
    """:func:`run_case` in a pool worker that exits on Ctrl-C.

    A worker that reported the interrupt as the case's exception would go on with the cases already
    queued for it (the pool cannot cancel those), so the shutdown after a Ctrl-C would wait for them;
    a worker that exits breaks the pool instead, which fails those cases at once."""
    try:
        return run_case(scenario, case, options)
    except KeyboardInterrupt:
        os._exit(130)


def _run_on_dask(address: str, scenario: Scenario, cases: list[dict], options: StudyOptions,
                 bar) -> tuple[list[dict], bool]:
    """The cases on the Dask cluster at ``address``, collected as they finish: (finished runs, interrupted).
    On Ctrl-C the runs finished on the cluster are fetched and the others cancelled."""
    try:
        from dask.distributed import Client
        from dask.distributed import as_completed as dask_as_completed
    except ImportError:
        raise ValueError("--dask needs the optional extra: pip install 'auvsym[dask]'") from None
    with Client(address) as client:
        futures = []
        try:
            futures = client.map(run_case, [scenario] * len(cases), cases, [options] * len(cases), pure=False)
            for future in dask_as_completed(futures):
                future.result()
                bar.update()
        except KeyboardInterrupt:
            finished = [f for f in futures if f.status == "finished"]
            client.cancel([f for f in futures if f.status != "finished"])
            return client.gather(finished), True
        return client.gather(futures), False
