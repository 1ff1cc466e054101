"""Receding-horizon MPC of a docking plan: re-plan every period from the measured state, fly the periods.

:func:`run_mpc` re-solves the NLP (or takes one real-time iteration, :mod:`auvsym.ocp.realtime`) every
``period`` seconds from the measured state, warm-started from the shifted previous plan (with a larger
initial barrier parameter than a request's warm start, :data:`REPLAN_MU_INIT`), and flies each
period with the TVLQR of the current plan on the plant's closed-loop engine (:func:`auvsym.ocp.verify.fly`).
The current is not handed to the controller: it re-plans in the current estimated from the measured
motion (:class:`auvsym.ocp.estimation.CurrentEstimator`, an EKF on the plant model, fed the flown states
with navigation noise). The re-plans solve the problem with soft constraints
(``DockingProblem(..., soft=True)``), so an estimate error cannot leave them without a solution.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from .estimation import CurrentEstimator, measurement_std
from .problem import DockingProblem
from .realtime import RealTimeIteration
from .solve import InfeasibleError, Solution, Solver
from .verify import (
    _FEEDBACK_PER_INTERVAL,
    _OVERRUN,
    DockingOutcome,
    Truth,
    _extended,
    _outcome,
    _tracking_rows,
    fly,
    make_truth,
    resampled,
    tvlqr_gains,
)

__all__ = ["run_mpc", "REPLAN_MU_INIT"]

#: The re-solves' initial barrier parameter. The warm start's 1e-5 (:mod:`auvsym.ocp.solve`, right for a
#: request near its plan) leaves no room when the estimated current jumps in the first seconds: on D3
#: (0.1 m/s at 90 deg) the first two re-plans ran to IPOPT's 500-iteration cap, 2502 iterations in all;
#: from 1e-4 none did, 1390 in all (at 0.2 m/s, 45 deg: a median 39 iterations instead of 92).
REPLAN_MU_INIT = 1e-4


def run_mpc(problem: DockingProblem, solution: Solution, plant: Truth | None = None, period: float = 1.0,
            solver: str = "ipopt", heading_limit: float = math.radians(5), min_horizon: float | None = None,
            real_time: bool = False, mpc_problem: DockingProblem | None = None, estimate_current: bool = True,
            noise_seed: int = 0, rti: RealTimeIteration | None = None, max_iter: int | None = None
            ) -> tuple[DockingOutcome, list[float], list[int], list[bool]]:
    """Receding-horizon MPC: every ``period`` s re-solve from the measured state (actuators fixed to their
    current values) in the estimated current (module docstring; or, with ``estimate_current`` False, the
    plant's true current handed over), warm-started from the previous solution, and apply its rates
    (with the TVLQR of the new plan between re-solves). Stops re-planning when less than ``min_horizon``
    s remain (default: the scenario's ``time.min`` plus one period).

    With ``real_time`` each re-plan is one real-time iteration of :class:`auvsym.ocp.realtime.RealTimeIteration`
    (track the shifted plan, remaining time fixed, one QP) instead of a re-solve to convergence; a
    re-plan whose QP fails (e.g. a current the shifted plan cannot absorb at its fixed time) falls back
    to the full re-solve, and its time counts.

    Parameters
    ----------
    problem : DockingProblem
        The NLP re-solved every period (same number of intervals N).
    solution : Solution
        The first plan, flown from its initial state.
    plant : Truth, optional
        The true vehicle (default :func:`make_truth`).
    period : float
        Time between re-solves [s].
    solver : {"ipopt", "fatrop"}
        Solver of the re-solves (a warm-start :class:`auvsym.ocp.solve.Solver`).
    heading_limit : float
        Largest heading error [rad] that counts as captured.
    min_horizon : float, optional
        Remaining planned time [s] below which the last plan is flown to its end without re-solving.
    real_time : bool
        Re-plan by real-time iterations (see above) instead of re-solves.
    mpc_problem : DockingProblem, optional
        The problem the re-plans solve (default: ``problem`` with soft constraints, ``soft=True``): the
        same scenario, e.g. on fewer intervals than the first plan (a 1 Hz re-plan needs no finer grid
        than ~0.75 s).
    estimate_current : bool
        Re-plan in the current estimated from the measured motion (default), not the true one.
    noise_seed : int
        Seed of the navigation noise the estimator sees (:data:`auvsym.ocp.estimation.MEASUREMENT_STD`).
    rti : RealTimeIteration, optional
        The real-time iteration to use with ``real_time`` (default: built here on the re-planning
        problem); pass one to read its phase times afterwards (:meth:`RealTimeIteration.phase_medians`), or
        one with the active-set feedback (``RealTimeIteration(problem, predictor=True)``; it must be built
        on the re-planning problem).
    max_iter : int, optional
        Iteration budget of each re-solve (default: the solver's, 500). A re-plan that has not converged
        within it keeps flying the previous plan's tail, as one that failed: the budget of a controller
        that must answer within its period.

    Returns
    -------
    outcome : DockingOutcome
        With ``current_estimates``: the current the re-plans used, one row per re-plan.
    solve_times : list of float
        Wall time of every re-solve [s].
    iterations : list of int
        Solver iterations of every re-solve, spent whether it converged or not (QP iterations with
        ``real_time``).
    resolved : list of bool
        Whether each re-plan was a full re-solve (always, unless ``real_time``: then the fallbacks).
    """
    plant = make_truth(problem) if plant is None else plant
    min_horizon = problem.scenario.time["min"] + period if min_horizon is None else min_horizon
    replanning = _soft(problem) if mpc_problem is None else mpc_problem
    if replanning.dyn.nX != problem.dyn.nX or replanning.scenario.dock != problem.scenario.dock:
        raise ValueError("mpc_problem must be the same vehicle model and dock as problem (another grid)")
    warm = None  # the re-solving solver, built when first needed
    options = {f"{solver}.mu_init": REPLAN_MU_INIT}
    if max_iter is not None:
        options[f"{solver}.max_iter"] = int(max_iter)
    # the real-time iteration's QP keeps the constraints hard; when it fails, the soft re-solve takes over
    if real_time and rti is None:
        rti = RealTimeIteration(problem if mpc_problem is None else mpc_problem)
    elif not real_time:
        rti = None
    plan, grid = solution, problem  # the problem whose grid the flown plan is on
    X = solution.X[0].copy()
    times, states = [np.zeros(1)], [X[None, :]]
    t, solve_times, iterations, resolved = 0.0, [], [], []
    estimator = CurrentEstimator(problem, solution.current) if estimate_current else None
    rng = np.random.default_rng(noise_seed)
    noise = measurement_std(problem)
    estimates = []
    while True:
        gains = tvlqr_gains(grid, plan)
        h = plan.T / grid.N / _FEEDBACK_PER_INTERVAL
        last = plan.T <= min_horizon
        steps = (grid.N * _FEEDBACK_PER_INTERVAL + int(math.ceil(_OVERRUN / h)) if last
                 else max(1, int(round(period / h))))
        run = fly(problem, plant, X, _tracking_rows(plan, gains, grid, steps), h)
        flown = _extended(problem, run)
        times.append(t + run.t[1:])
        states.append(flown[1:])
        t, X = t + run.t[-1], flown[-1].copy()
        if last or run.status != "completed":
            break
        if estimator is not None:
            measured = flown + noise * rng.standard_normal(flown.shape)
            current = estimator.update(measured, h)
        else:
            current = plant.current
        estimates.append(current)
        shifted, grid = resampled(replanning, plan, steps * h), replanning
        nx = problem.dyn.nx
        # the preparation (linearisation, QP data), then the feedback (the measurement, one QP solve)
        step = (rti.feedback(rti.prepare(shifted.w, shifted.w, current, shift=steps * h), X[:nx], X[nx:], shifted.T)
                if real_time else None)
        if step is not None and step.success:
            plan = _plan(replanning, shifted, step.w, step.time, step.qp_iterations)
            spent = step.qp_iterations
        else:
            warm = Solver(replanning, solver, warm=True, options=options) if warm is None else warm
            try:
                plan = warm.solve(shifted, x0=X[:nx], a0=X[nx:], current=current)
                elapsed, spent = plan.solve_time, plan.iterations
            except InfeasibleError as exc:  # keep flying the old plan's tail if a re-solve fails
                plan, elapsed, spent = shifted, exc.solution.solve_time, exc.solution.iterations
            if step is not None:
                elapsed += step.time
            plan = replace(plan, solve_time=elapsed)
        solve_times.append(plan.solve_time)
        iterations.append(spent)
        resolved.append(step is None or not step.success)
    outcome = _outcome(problem, np.concatenate(times), np.vstack(states), plant.current, heading_limit)
    outcome = replace(outcome, current_estimates=np.array(estimates).reshape(-1, problem.dyn.nc))
    return outcome, solve_times, iterations, resolved


def _soft(problem: DockingProblem) -> DockingProblem:
    """``problem`` with soft constraints (same model, grid and funnel), built once per problem."""
    if problem.soft:
        return problem
    return problem.memo(("soft",), lambda: DockingProblem(problem.scenario, transcription=problem.transcription,
                                                           intervals=problem.N, funnel=problem.funnel,
                                                           model=problem.model, soft=True))


def _plan(problem, previous: Solution, w: np.ndarray, solve_time: float, iterations: int) -> Solution:
    """A :class:`Solution` for the decision vector ``w`` of a real-time iteration (statistics of ``previous``)."""
    X, T, adot, _ = problem.layout.split(w)
    return replace(previous, w=w, X=X, adot=adot, T=T, t=np.linspace(0, T, problem.N + 1), success=True,
                   status="real-time iteration", iterations=iterations, solve_time=solve_time, max_violation=np.nan)
