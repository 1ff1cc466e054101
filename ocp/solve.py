"""Solving a :class:`~auvsym.ocp.problem.DockingProblem`: IPOPT (default) or FATROP, warm starts, a
parametric solve as one CasADi Function, and naming the binding constraint of an infeasible problem."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from auvsym.errors import AuvsymError

from .derivatives import nlp_derivatives, solver_options
from .guess import autopilot_guess
from .problem import DockingProblem
from .scenario import Scenario

__all__ = ["Solution", "Solver", "InfeasibleError", "solve"]

_IPOPT_OPTIONS = {"ipopt.print_level": 0, "print_time": False, "show_eval_warnings": False, "ipopt.sb": "yes",
                  "ipopt.max_iter": 500, "ipopt.tol": 1e-6, "ipopt.acceptable_tol": 1e-4, "ipopt.mu_init": 1e-2}
_FATROP_OPTIONS = {"print_time": False, "show_eval_warnings": False, "fatrop.print_level": 0,
                   "fatrop.max_iter": 500, "fatrop.tol": 1e-6, "fatrop.mu_init": 1e-2, "structure_detection": "auto",
                   "debug": False}
_WARM = {"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-5, "ipopt.warm_start_bound_push": 1e-6,
         "ipopt.warm_start_mult_bound_push": 1e-6, "ipopt.warm_start_slack_bound_push": 1e-6}


class InfeasibleError(AuvsymError, ValueError):
    """The solver did not find a docking trajectory (locally infeasible, or not converged: the message says
    which); ``binding`` names the most violated constraint at its last point.

    Parameters
    ----------
    message : str
        One line naming the scenario, the solver status and the binding constraint.
    binding : str
        Name of the most violated constraint row (from ``DockingProblem.g_names``).
    violation : float
        Its violation at the returned point (in the constraint's units).
    solution : Solution
        The solver's last iterate (``success`` False), e.g. for plotting what went wrong.
    """

    def __init__(self, message: str, binding: str, violation: float, solution: Solution):
        super().__init__(message)
        self.binding = binding
        self.violation = violation
        self.solution = solution


@dataclass
class Solution:
    """One solve: the trajectory (node values) and the solver's statistics.

    Attributes
    ----------
    w : numpy.ndarray, shape (size,)
        Decision vector (see :class:`auvsym.ocp.layout.StageLayout`).
    X : numpy.ndarray, shape (N+1, nX)
        Extended states at the nodes: the reduced state (``problem.dyn.state_names``: body velocities
        [m/s, rad/s], NED position [m], Euler angles [rad]), then the scaled actuators
        (``problem.dyn.actuator_names``; physical value = ``problem.dyn.actuator_scale * a`` [RPM, rad]).
    adot : numpy.ndarray, shape (N, na)
        Actuator rates [scaled units / s], constant over each interval.
    T : float
        Final time [s].
    t : numpy.ndarray, shape (N+1,)
        Node times [s], ``linspace(0, T, N+1)``.
    success : bool
        The solver reported success.
    status : str
        Solver return status (IPOPT's name, e.g. ``"Solve_Succeeded"``; FATROP's code when it failed).
    iterations : int
        Solver iterations (-1 when not reported).
    solve_time : float
        Wall time of the solver call [s] (excluding the guess and building).
    cost, energy, smoothness : float
        Objective (dimensionless), propulsion energy [J], smoothness integral [s].
    max_violation : float
        Largest constraint violation at the returned point (in each constraint's units).
    lam_g : numpy.ndarray, shape (ng,)
        Constraint multipliers (for warm starts).
    lam_x : numpy.ndarray, shape (size,)
        Bound multipliers (for warm starts).
    current : numpy.ndarray, shape (nc,)
        The ocean current [m/s] the plan was solved for (``model.current_names`` order).
    binding : str
        The most violated constraint row at the returned point (``problem.g_names``; "" when none is).
    binding_violation : float
        Its violation (in the constraint's units).
    """

    w: np.ndarray
    X: np.ndarray
    adot: np.ndarray
    T: float
    t: np.ndarray
    success: bool
    status: str
    iterations: int
    solve_time: float
    cost: float
    energy: float
    smoothness: float
    max_violation: float
    lam_g: np.ndarray = field(repr=False)
    lam_x: np.ndarray = field(repr=False)
    current: np.ndarray = field(repr=False)
    binding: str = field(default="", repr=False)
    binding_violation: float = field(default=0.0, repr=False)


class Solver:
    """A problem and a CasADi solver built once, solved many times (x0, current, warm start vary).

    Parameters
    ----------
    problem : DockingProblem
        The NLP to solve.
    solver : {"ipopt", "fatrop"}
        The CasADi nlpsol plugin.
    warm : bool
        Build the IPOPT variant tuned for warm starts (``warm_start_init_point``); FATROP ignores it
        apart from a smaller ``mu_init``.
    options : dict, optional
        Extra CasADi/solver options.
    derivatives : {"compiled", "casadi"}
        "compiled" (default): the stage derivatives of :mod:`auvsym.ocp.derivatives`, compiled to C once per
        vehicle and model structure and mapped over the horizon; "casadi": CasADi differentiates the
        whole NLP and evaluates it in its virtual machine (~9x slower per iteration).

    Attributes
    ----------
    problem : DockingProblem
    name : str
        "ipopt" or "fatrop".
    solver : casadi.Function
        The nlpsol instance.

    Raises
    ------
    ValueError
        Unknown ``solver`` or ``derivatives``.
    """

    def __init__(self, problem: DockingProblem, solver: str = "ipopt", warm: bool = False,
                 options: dict | None = None, derivatives: str = "compiled") -> None:
        if solver not in ("ipopt", "fatrop"):
            raise ValueError(f"solver must be 'ipopt' or 'fatrop', not {solver!r}")
        if derivatives not in ("compiled", "casadi"):
            raise ValueError(f"derivatives must be 'compiled' or 'casadi', not {derivatives!r}")
        self.problem = problem
        self.name = solver
        if solver == "ipopt":
            opts = {**_IPOPT_OPTIONS, **(_WARM if warm else {})}
        else:
            opts = {**_FATROP_OPTIONS, "equality": problem.equality, **({"fatrop.mu_init": 1e-5} if warm else {})}
        if derivatives == "compiled":
            opts.update(solver_options(nlp_derivatives(problem), solver))
        opts.update(options or {})
        self.solver = ca.nlpsol(f"dock_{solver}", solver, problem.nlp, opts)

    def solve(self, guess: np.ndarray | Solution | None = None, x0: np.ndarray | None = None,
              a0: np.ndarray | None = None, current: np.ndarray | None = None, check: bool = True) -> Solution:
        """Solve from an initial guess.

        Parameters
        ----------
        guess : numpy.ndarray, shape (size,), or Solution, optional
            A decision vector, or a previous :class:`Solution` (its multipliers are passed too, for a
            warm start). Default: :func:`auvsym.ocp.guess.autopilot_guess` from ``x0`` in ``current``.
        x0 : numpy.ndarray, shape (nx,), optional
            Initial reduced state [m/s, rad/s, m, rad] (default: the scenario's start).
        a0 : numpy.ndarray, shape (na,), optional
            Initial actuator values [scaled units]; None leaves them free within their limits.
        current : numpy.ndarray, shape (nc,), optional
            Ocean current [m/s] (default: the scenario's).
        check : bool
            Raise :class:`InfeasibleError` when the solver does not report success.

        Returns
        -------
        Solution

        Raises
        ------
        InfeasibleError
            With ``check``, when the solve failed; it names the most violated constraint and carries the
            last iterate.
        """
        problem = self.problem
        args = {"lbg": problem.lbg, "ubg": problem.ubg}
        args["lbx"], args["ubx"] = problem.variable_bounds(a0)
        args["p"] = problem.parameters(x0, current)
        current_value = args["p"][-problem.dyn.nc:]
        if isinstance(guess, Solution):
            args.update(x0=guess.w, lam_x0=guess.lam_x, lam_g0=guess.lam_g)
        else:
            args["x0"] = autopilot_guess(problem, x0, current) if guess is None else guess
        start = time.perf_counter()
        result = self.solver(**args)
        elapsed = time.perf_counter() - start
        stats = self.solver.stats()
        w = np.array(result["x"]).ravel()
        g = np.array(result["g"]).ravel()
        violation = np.maximum(args["lbg"] - g, g - args["ubg"])
        X, T, adot, _ = problem.layout.split(w)
        T_, energy, smooth = problem.metrics(w, current_value)
        status = str(stats.get("return_status", ""))
        if self.name == "fatrop":  # FATROP reports a numeric code; 0 is success
            status = "Solve_Succeeded" if stats.get("success") else f"FATROP return code {status}"
        row = int(np.argmax(violation)) if violation.size else 0
        binding = problem.g_names[row] if violation.size and violation[row] > 0 else ""
        solution = Solution(
            w=w, X=X, adot=adot, T=T, t=np.linspace(0, T, problem.N + 1), success=bool(stats.get("success")),
            status=status, iterations=int(stats.get("iter_count", -1)), solve_time=elapsed,
            cost=float(result["f"]), energy=float(energy), smoothness=float(smooth),
            max_violation=float(max(violation.max(initial=0.0), 0.0)), lam_g=np.array(result["lam_g"]).ravel(),
            lam_x=np.array(result["lam_x"]).ravel(), current=current_value, binding=binding,
            binding_violation=float(max(violation[row], 0.0)) if violation.size else 0.0)
        if check and not solution.success:
            what = ("locally infeasible (the solver's certificate)" if status == "Infeasible_Problem_Detected"
                    else f"did not converge ({solution.iterations} iterations)")
            raise InfeasibleError(
                f"scenario {problem.scenario.name!r}: {what} ({self.name}: {status}); most violated constraint at "
                f"its last point: {binding or 'none'} (by {solution.binding_violation:.3g})", binding,
                solution.binding_violation, solution)
        return solution

    def parametric(self) -> ca.Function:
        """The solve as one CasADi Function, for fast repeated solves from compiled or embedded code.

        Returns
        -------
        casadi.Function
            ``dock_solve(w0 (size,), x0 (nx,), a0 (na,), c (nc,)) -> (w (size,), cost)``: initial guess,
            initial reduced state, initial actuators [scaled units] (fixed), current [m/s]. No multipliers
            are passed in (a cold start from ``w0``) and failures are not reported.
        """
        problem = self.problem
        w0 = ca.MX.sym("w0", problem.layout.size)
        x0 = ca.MX.sym("x0", problem.dyn.nx)
        a0 = ca.MX.sym("a0", problem.dyn.na)
        c = ca.MX.sym("c", problem.dyn.nc)
        lbx, ubx = problem.variable_bounds(a0)
        result = self.solver(x0=w0, p=ca.vertcat(x0, c), lbx=lbx, ubx=ubx, lbg=problem.lbg, ubg=problem.ubg)
        return ca.Function("dock_solve", [w0, x0, a0, c], [result["x"], result["f"]], ["w0", "x0", "a0", "c"],
                           ["w", "cost"])


def solve(scenario: Scenario, solver: str = "ipopt", transcription: str | None = None, guess: str = "autopilot",
          **problem_options: Any) -> tuple[DockingProblem, Solution]:
    """Build and solve a scenario in one call.

    Parameters
    ----------
    scenario : Scenario
        From :func:`auvsym.ocp.load_scenario`.
    solver : {"ipopt", "fatrop"}
        See :class:`Solver` (IPOPT uses the compiled stage derivatives).
    transcription : {"shooting", "collocation"}, optional
        Overrides the scenario's.
    guess : {"autopilot", "straight"}
        Initial guess: the simulated line-of-sight autopilot (:func:`auvsym.ocp.guess.autopilot_guess`), or a
        straight line to the dock (:func:`auvsym.ocp.guess.straight_line_guess`). Any other value is taken as
        "autopilot".
    **problem_options : Any
        Passed to :class:`DockingProblem` (``vehicle``, ``intervals``).

    Returns
    -------
    problem : DockingProblem
    solution : Solution

    Raises
    ------
    InfeasibleError
        The solver found no feasible trajectory.
    """
    from .guess import straight_line_guess

    problem = DockingProblem(scenario, transcription=transcription, **problem_options)
    initial = straight_line_guess(problem) if guess == "straight" else None
    return problem, Solver(problem, solver).solve(initial)
