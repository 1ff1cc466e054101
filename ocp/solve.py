"""Solving a :class:`~ocp.problem.DockingProblem`: IPOPT (default) or FATROP, warm starts, a
parametric solve as one CasADi Function, and naming the binding constraint of an infeasible problem."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from auvsym.errors import AuvsymError

from .guess import autopilot_guess
from .problem import DockingProblem

__all__ = ["Solution", "Solver", "InfeasibleError", "solve"]

_IPOPT_OPTIONS = {"ipopt.print_level": 0, "print_time": False, "show_eval_warnings": False, "ipopt.sb": "yes",
                  "ipopt.max_iter": 500, "ipopt.tol": 1e-6, "ipopt.acceptable_tol": 1e-4, "ipopt.mu_init": 1e-2}
_FATROP_OPTIONS = {"print_time": False, "show_eval_warnings": False, "fatrop.print_level": 0,
                   "fatrop.max_iter": 500, "fatrop.tol": 1e-6, "fatrop.mu_init": 1e-2, "structure_detection": "auto",
                   "debug": False}
_WARM = {"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-5, "ipopt.warm_start_bound_push": 1e-6,
         "ipopt.warm_start_mult_bound_push": 1e-6, "ipopt.warm_start_slack_bound_push": 1e-6}


class InfeasibleError(AuvsymError, ValueError):
    """The solver found no feasible trajectory; ``binding`` names the most violated constraint."""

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
    w : numpy.ndarray
        Decision vector (see :class:`ocp.problem.StageLayout`).
    X : numpy.ndarray, shape (N+1, nX)
        Extended states at the nodes (reduced state, scaled actuators).
    adot : numpy.ndarray, shape (N, na)
        Actuator rates [scaled units / s].
    T : float
        Final time [s].
    t : numpy.ndarray, shape (N+1,)
        Node times [s].
    success : bool
    status : str
        Solver return status.
    iterations : int
    solve_time : float
        Wall time of the solver call [s] (excluding the guess and building).
    cost, energy, smoothness : float
        Objective, propulsion energy [J], smoothness integral [s].
    max_violation : float
        Largest constraint violation at the returned point.
    lam_g, lam_x : numpy.ndarray
        Multipliers (for warm starts).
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


class Solver:
    """A problem and a CasADi solver built once, solved many times (x0, current, warm start vary).

    Parameters
    ----------
    problem : DockingProblem
    solver : {"ipopt", "fatrop"}
    warm : bool
        Build the IPOPT variant tuned for warm starts (``warm_start_init_point``); FATROP ignores it
        apart from a smaller ``mu_init``.
    options : dict, optional
        Extra CasADi/solver options.
    derivatives : {"compiled", "casadi"}
        IPOPT only. "compiled" (default): the stage derivatives of :mod:`ocp.derivatives`, compiled to C
        once per model structure and mapped over the horizon; "casadi": CasADi differentiates the NLP
        and evaluates it in its virtual machine (no compiler needed, ~5x slower per iteration).
        FATROP always differentiates the NLP itself.
    """

    def __init__(self, problem: DockingProblem, solver: str = "ipopt", warm: bool = False,
                 options: dict | None = None, derivatives: str = "compiled"):
        if solver not in ("ipopt", "fatrop"):
            raise ValueError(f"solver must be 'ipopt' or 'fatrop', not {solver!r}")
        if derivatives not in ("compiled", "casadi"):
            raise ValueError(f"derivatives must be 'compiled' or 'casadi', not {derivatives!r}")
        self.problem = problem
        self.name = solver
        if solver == "ipopt":
            opts = {**_IPOPT_OPTIONS, **(_WARM if warm else {})}
            if derivatives == "compiled":
                opts.update(problem.derivatives())
        else:
            opts = {**_FATROP_OPTIONS, "equality": problem.equality, **({"fatrop.mu_init": 1e-5} if warm else {})}
        opts.update(options or {})
        self.solver = ca.nlpsol(f"dock_{solver}", solver, problem.nlp, opts)

    def solve(self, guess: np.ndarray | Solution | None = None, x0=None, a0=None, current=None,
              check: bool = True) -> Solution:
        """Solve from ``guess`` (decision vector or a previous :class:`Solution`; default: autopilot guess).

        ``x0`` (reduced state), ``a0`` (scaled actuators; None leaves them free) and ``current`` default
        to the scenario's. With ``check`` an infeasible result raises :class:`InfeasibleError`.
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
        solution = Solution(
            w=w, X=X, adot=adot, T=T, t=np.linspace(0, T, problem.N + 1), success=bool(stats.get("success")),
            status=status, iterations=int(stats.get("iter_count", -1)), solve_time=elapsed,
            cost=float(result["f"]), energy=float(energy), smoothness=float(smooth),
            max_violation=float(max(violation.max(initial=0.0), 0.0)), lam_g=np.array(result["lam_g"]).ravel(),
            lam_x=np.array(result["lam_x"]).ravel(), current=current_value)
        if check and not solution.success:
            row = int(np.argmax(violation))
            binding = problem.g_names[row]
            raise InfeasibleError(
                f"scenario {problem.scenario.name!r}: no feasible docking trajectory ({self.name}: {status}); "
                f"most violated constraint: {binding} (by {violation[row]:.3g})", binding, float(violation[row]),
                solution)
        return solution

    def parametric(self) -> ca.Function:
        """The solve as one CasADi Function ``dock_solve(w0, x0, a0, c) -> (w, cost)`` (initial actuators fixed),
        for fast repeated solves from compiled or embedded code."""
        problem = self.problem
        w0 = ca.MX.sym("w0", problem.layout.size)
        x0 = ca.MX.sym("x0", problem.dyn.nx)
        a0 = ca.MX.sym("a0", problem.dyn.na)
        c = ca.MX.sym("c", problem.dyn.nc)
        lbx, ubx = problem.variable_bounds(a0)
        result = self.solver(x0=w0, p=ca.vertcat(x0, c), lbx=lbx, ubx=ubx, lbg=problem.lbg, ubg=problem.ubg)
        return ca.Function("dock_solve", [w0, x0, a0, c], [result["x"], result["f"]], ["w0", "x0", "a0", "c"],
                           ["w", "cost"])


def solve(scenario, solver: str = "ipopt", transcription: str | None = None, guess: str = "autopilot",
          **problem_options) -> tuple[DockingProblem, Solution]:
    """Build and solve a scenario in one call; returns (problem, solution). See :class:`Solver`."""
    from .guess import straight_line_guess

    problem = DockingProblem(scenario, transcription=transcription, **problem_options)
    initial = straight_line_guess(problem) if guess == "straight" else None
    return problem, Solver(problem, solver).solve(initial)
