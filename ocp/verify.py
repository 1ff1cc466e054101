"""Verification of a docking solution on the nonlinear model.

- :func:`defects`: each interval re-integrated with CVODES (adaptive, tight tolerances) from the
  solution's node state with its actuator rates; the gap to the next node is the transcription error.
- :func:`track_tvlqr`: the closed loop that matters for an open-loop unstable vehicle. A
  time-varying LQR is designed on the linearisations ``(A_k, B_k)`` of the RK4 interval map along the
  optimum and flown (:class:`TrackingLaw`) by the plant's closed-loop engine
  (:class:`auvsym.plant.ClosedLoop`, one compiled call) on the true vehicle (:class:`Truth`: the
  nominal model, or perturbed coefficients, another current), with actuators that stop at their range
  and rate limits inside every step; the terminal errors are read where the path crosses the dock plane.
The receding-horizon MPC that re-plans in flight is :mod:`auvsym.ocp.mpc`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from auvsym.plant import ClosedLoop, Controller, LawContext, Run

from .geometry import PathReport
from .problem import ENTRY_SPEED_MARGIN, DockingProblem
from .solve import Solution

__all__ = ["defects", "DockingOutcome", "track_tvlqr", "tvlqr_gains", "tracking_weights", "Truth", "make_truth",
           "TrackingLaw", "fly", "plan_path", "plan_report", "path_report", "saturation", "describe_saturation",
           "resampled"]

_FEEDBACK_PER_INTERVAL = 4
_RK4_PER_FEEDBACK = 4
_OVERRUN = 10.0  # s: how long to keep flying after the planned final time looking for the dock plane
_PLAN_SAMPLES = 8  # samples per interval of the plan's path between its nodes (plan_path)
_AT_LIMIT = 1e-3  # an actuator within this share of its full scale of a limit is saturated there


def defects(problem: DockingProblem, solution: Solution) -> np.ndarray:
    """Per-interval integration defect ``|X_sim(t_{k+1}) - X_{k+1}|_inf`` on the exact model.

    Each interval is integrated by CVODES (reltol 1e-10) over a normalised time so one integrator
    serves every interval length.

    Parameters
    ----------
    problem : DockingProblem
        The problem ``solution`` solves (its planning model and parameters are integrated).
    solution : Solution
        Node states ``X``, rates ``adot``, final time ``T`` and ``current`` of the plan.

    Returns
    -------
    numpy.ndarray, shape (N,)
        Largest absolute gap over the extended state of each interval, in the states' own units mixed
        (m/s, rad/s, m, rad, scaled actuators).
    """
    dyn = problem.dyn
    X = ca.SX.sym("X", dyn.nX)
    q = ca.SX.sym("q", dyn.na + dyn.nc + 1)
    adot, c, h = q[:dyn.na], q[dyn.na:dyn.na + dyn.nc], q[-1]
    ode = h * dyn.ode(X, adot, c, ca.DM(problem.params))
    integ = ca.integrator("dock_defects", "cvodes", {"x": X, "p": q, "ode": ode}, 0.0, 1.0,
                          {"reltol": 1e-10, "abstol": 1e-10})
    h = solution.T / problem.N
    out = []
    for k in range(problem.N):
        end = integ(x0=solution.X[k], p=np.r_[solution.adot[k], solution.current, h])["xf"]
        out.append(float(np.max(np.abs(np.array(end).ravel() - solution.X[k + 1]))))
    return np.array(out)


def tracking_weights(problem: DockingProblem) -> tuple[np.ndarray, np.ndarray]:
    """The tracking weights of the closed loops (TVLQR, real-time MPC).

    Parameters
    ----------
    problem : DockingProblem
        Supplies the state names and the rate limits.

    Returns
    -------
    Q : numpy.ndarray, shape (nX, nX)
        Diagonal: 1/(5 cm)^2 on positions [1/m^2], 1/(1 deg)^2 on ``theta``, ``psi`` [1/rad^2],
        1/(0.1)^2 on velocities (m/s, rad/s), 1 on scaled actuators.
    R : numpy.ndarray, shape (na, na)
        ``diag(1 / rate_limit^2)`` [(s / scaled unit)^2].
    """
    weights = {"x": 0.05, "y": 0.05, "z": 0.05, "theta": math.radians(1), "psi": math.radians(1)}
    Q = np.diag([1 / weights.get(n, 0.1) ** 2 for n in problem.dyn.state_names] + [1.0] * problem.dyn.na)
    return Q, np.diag(1 / problem.rate_limit ** 2)


def tvlqr_gains(problem: DockingProblem, solution: Solution, Q: np.ndarray | None = None,
                R: np.ndarray | None = None, Qf: np.ndarray | None = None) -> np.ndarray:
    """Time-varying LQR gains ``K_k`` for ``adot = adot_k - K_k (X - X_k)``.

    The discrete Riccati recursion runs backwards on the linearisations ``(A_k, B_k)`` of the RK4
    interval map ``problem.interval`` (step ``T / N``) along the plan.

    Parameters
    ----------
    problem : DockingProblem
        Supplies the interval map, the state names and the rate limits.
    solution : Solution
        The plan to track.
    Q : numpy.ndarray, shape (nX, nX), optional
        Stage state weight; default from :func:`tracking_weights`.
    R : numpy.ndarray, shape (na, na), optional
        Rate weight [(s / scaled unit)^2]; default from :func:`tracking_weights`.
    Qf : numpy.ndarray, shape (nX, nX), optional
        Terminal weight, default ``10 Q``.

    Returns
    -------
    numpy.ndarray, shape (N, na, nX)
        ``K_k`` [scaled units / s per state unit].
    """
    dyn = problem.dyn
    default_Q, default_R = tracking_weights(problem)
    Q = default_Q if Q is None else Q
    R = default_R if R is None else R
    Qf = 10 * Q if Qf is None else Qf
    A_all, B_all = problem.interval_jacobians()(solution.X[:-1].T, solution.adot.T, solution.T / problem.N,
                                                solution.current)
    A_all = np.array(A_all).reshape(dyn.nX, problem.N, dyn.nX)  # [:, k, :] is A_k
    B_all = np.array(B_all).reshape(dyn.nX, problem.N, dyn.na)
    P = Qf
    gains = np.zeros((problem.N, dyn.na, dyn.nX))
    for k in reversed(range(problem.N)):
        A, B = A_all[:, k, :], B_all[:, k, :]
        BtP = B.T @ P
        K = np.linalg.solve(R + BtP @ B, BtP @ A)
        P = Q + A.T @ P @ (A - B @ K)
        P = 0.5 * (P + P.T)
        gains[k] = K
    return gains


@dataclass(frozen=True)
class Truth:
    """The vehicle a plan is flown on: its coefficients and its ocean current (the "truth model").

    Attributes
    ----------
    current : numpy.ndarray, shape (nc,)
        The true ocean current [m/s] (``model.current_names`` order).
    params : numpy.ndarray, shape (n_p,)
        The true model parameters (``model.param_names`` order).
    """

    current: np.ndarray
    params: np.ndarray


def make_truth(problem: DockingProblem, params: np.ndarray | None = None,
               current: np.ndarray | None = None) -> Truth:
    """The true vehicle for closed-loop runs: the planning model with other parameters, in another current.

    Parameters
    ----------
    problem : DockingProblem
        Supplies the model structure and the defaults.
    params : numpy.ndarray, shape (n_p,), optional
        Model parameter values in ``problem.model.param_names`` order (default: the planning ones,
        ``problem.params``), e.g. perturbed coefficients.
    current : numpy.ndarray, shape (nc,), optional
        Ocean current [m/s] in ``problem.model.current_names`` order (default: the scenario's).

    Returns
    -------
    Truth

    Raises
    ------
    ValueError
        ``params`` or ``current`` has the wrong number of values.
    """
    params = problem.params if params is None else np.asarray(params, float)
    if params.shape != problem.params.shape:
        raise ValueError(f"plant parameters need {problem.params.size} values, got {params.size}")
    current = problem.current() if current is None else np.asarray(current, float).ravel()
    if current.shape != (problem.dyn.nc,):
        raise ValueError(f"plant current needs {problem.dyn.nc} values ({', '.join(problem.model.current_names)}), "
                         f"got {current.size}")
    return Truth(current=current, params=params)


class TrackingLaw(Controller):
    """Time-varying LQR tracking of a plan, ``adot = adot_k - K_k (X - X_k)`` in the plan's coordinates.

    ``X = [x_r; a / scale]`` is the problem's extended state (reduced state, scaled actuators). Per-step
    reference rows: the reference ``X_k`` (nX), the feed-forward rate ``adot_k`` (na, scaled units / s) and
    the gain ``K_k`` (na x nX, row-major); settings: the dock's position and heading, so the run ends
    where the path crosses the dock plane.

    Parameters
    ----------
    problem : DockingProblem
        Gives the extended-state layout and the dock frame.
    """

    name = "dock_tracking"
    output = "rate"

    def __init__(self, problem: DockingProblem):
        dyn = problem.dyn
        self.keep = tuple(int(i) for i in dyn.keep)
        self.scale = tuple(float(v) for v in dyn.actuator_scale)
        self.nX, self.na, self.dof = dyn.nX, dyn.na, problem.scenario.dof
        self.reference_names = (tuple(f"X_ref[{i}]" for i in range(self.nX))
                                + tuple(f"adot_ref[{j}]" for j in range(self.na))
                                + tuple(f"K[{j},{i}]" for j in range(self.na) for i in range(self.nX)))
        self.setting_names = (("dock", 4),)

    def structure(self) -> tuple:
        """The law's structure: the extended-state layout and the model's size."""
        return super().structure() + (self.keep, self.scale, self.dof)

    def law(self, ctx: LawContext) -> tuple[ca.SX, ca.SX, ca.SX]:
        """The TVLQR rate command [RPM/s, rad/s] and the dock-plane flag.

        Parameters
        ----------
        ctx : LawContext

        Returns
        -------
        command, z_next, done : casadi.SX
        """
        scale = ca.DM(self.scale)
        X = ca.vertcat(*[ctx.x[i] for i in self.keep], ctx.a / scale)
        r = ca.vertcat(*[ctx.r[n] for n in self.reference_names])
        X_ref, adot_ref = r[:self.nX], r[self.nX:self.nX + self.na]
        K = ca.reshape(r[self.nX + self.na:], self.nX, self.na).T
        command = scale * (adot_ref - ca.mtimes(K, X - X_ref))
        dock = ctx.g["dock"]
        if self.dof == 6:
            along = dock[2] * (ctx.state("x") - dock[0]) + dock[3] * (ctx.state("y") - dock[1])
        else:
            along = ctx.state("x") - dock[0]
        return command, ca.SX(0, 1), along >= 0


def _engine(problem: DockingProblem) -> ClosedLoop:
    return ClosedLoop.of(problem.plant, TrackingLaw(problem), substeps=_RK4_PER_FEEDBACK)


def fly(problem: DockingProblem, truth: Truth, X0: np.ndarray, references: np.ndarray, h: float) -> Run:
    """Fly tracking-law reference rows on the true vehicle (one compiled call of the closed-loop engine).

    Parameters
    ----------
    problem : DockingProblem
        The planning problem (model, actuator limits, dock).
    truth : Truth
        The true coefficients and current.
    X0 : numpy.ndarray, shape (nX,)
        Start in extended coordinates (reduced state, scaled actuators).
    references : numpy.ndarray, shape (M, nX + na + na nX)
        :class:`TrackingLaw` rows, one per step of ``h`` [s].
    h : float
        Step [s].

    Returns
    -------
    Run
        Stops where the path crosses the dock plane (status "done") or diverges.
    """
    loop = _engine(problem)
    dyn = problem.dyn
    d = problem.scenario.dock
    settings = loop.settings(h, {"dock": [d["x"], d["y"], math.cos(d["heading"]), math.sin(d["heading"])]},
                             problem.actuators, truth.params)
    rows = np.hstack([np.tile(truth.current, (references.shape[0], 1)), references])
    x0 = dyn.full_state(X0[:dyn.nx])
    return loop.run(x0, X0[dyn.nx:] * dyn.actuator_scale, None, rows, settings, truth.params)


def _extended(problem: DockingProblem, run: Run) -> np.ndarray:
    """The run's states in extended coordinates, shape (M + 1, nX)."""
    dyn = problem.dyn
    return np.hstack([run.x[:, dyn.keep], run.a / dyn.actuator_scale])


def _tracking_rows(plan: Solution, gains: np.ndarray, problem: DockingProblem, steps: int) -> np.ndarray:
    """Reference rows of ``steps`` feedback steps along ``plan`` (``_FEEDBACK_PER_INTERVAL`` per interval),
    then held actuators (no feedback) for the steps beyond the plan's end."""
    dyn, M = problem.dyn, _FEEDBACK_PER_INTERVAL
    N = plan.X.shape[0] - 1
    j = np.arange(steps)
    k, m = np.minimum(j // M, N - 1), (j % M) / M
    within = j < N * M
    X_ref = plan.X[k] + m[:, None] * (plan.X[k + 1] - plan.X[k])
    adot = np.where(within[:, None], plan.adot[k], 0.0)
    K = np.where(within[:, None, None], gains[k], 0.0).reshape(steps, dyn.na * dyn.nX)
    return np.hstack([X_ref, adot, K])


def plan_path(problem: DockingProblem, solution: Solution,
              samples: int = _PLAN_SAMPLES) -> tuple[np.ndarray, np.ndarray]:
    """The plan's path between its nodes: each interval integrated from its node with its rates.

    Parameters
    ----------
    problem : DockingProblem
        The problem ``solution`` solves (its RK4 interval map, used with steps of ``h / samples``).
    solution : Solution
        The plan.
    samples : int
        Samples per interval.

    Returns
    -------
    t : numpy.ndarray, shape (N samples + 1,)
        Times [s].
    X : numpy.ndarray, shape (N samples + 1, nX)
        Extended states; the nodes are every ``samples``-th row (the last row is the final node).
    """
    N, h = problem.N, solution.T / problem.N / samples
    step = problem.memo(("interval_map",), lambda: problem.interval.map(problem.N))
    X = [solution.X[:-1]]
    for _ in range(samples - 1):
        X.append(np.array(step(X[-1].T, solution.adot.T, h, solution.current)).T)
    dense = np.stack(X, axis=1).reshape(N * samples, -1)
    return np.arange(N * samples + 1) * h, np.vstack([dense, solution.X[-1:]])


def path_report(problem: DockingProblem, t: np.ndarray, X: np.ndarray) -> PathReport:
    """:meth:`auvsym.ocp.geometry.DockGeometry.path_report` of extended states.

    Parameters
    ----------
    problem : DockingProblem
    t : numpy.ndarray, shape (M,)
        Times [s].
    X : numpy.ndarray, shape (M, nX)
        Extended states.

    Returns
    -------
    PathReport
    """
    along, lateral, vertical, heading, pitch = problem.dock_frame(X)
    return problem.geometry.path_report(t, along, lateral, vertical, heading, pitch, problem.lateral_speed(X))


def plan_report(problem: DockingProblem, solution: Solution) -> PathReport:
    """The plan's hull clearance and alignment over its whole path (:func:`plan_path`), measured exactly.

    Parameters
    ----------
    problem : DockingProblem
    solution : Solution

    Returns
    -------
    PathReport
    """
    return path_report(problem, *plan_path(problem, solution))


def saturation(problem: DockingProblem, t: np.ndarray, X: np.ndarray, plan: bool = False) -> dict[str, float]:
    """How long each actuator sat on a limit along a path.

    Parameters
    ----------
    problem : DockingProblem
    t : numpy.ndarray, shape (M,)
        Times [s].
    X : numpy.ndarray, shape (M, nX)
        Extended states (scaled actuators).
    plan : bool
        Against the plan's limits (``problem.plan_actuators``) instead of the full ones (``problem.actuators``).

    Returns
    -------
    dict of str to float
        Actuator name -> seconds within 0.1 % of full scale of its range's limits (trapezoidal over the
        samples), for the actuators that saturated at all.
    """
    actuators = problem.plan_actuators if plan else problem.actuators
    scale = problem.dyn.actuator_scale
    a = X[:, problem.dyn.nx:] * scale
    at = (a >= actuators.high - _AT_LIMIT * scale) | (a <= actuators.low + _AT_LIMIT * scale)
    at = (at & np.array([actuators[n].available for n in problem.dyn.actuator_names])).astype(float)
    seconds = np.sum(0.5 * (at[1:] + at[:-1]) * np.diff(t)[:, None], axis=0)
    return {n: float(v) for n, v in zip(problem.dyn.actuator_names, seconds, strict=True) if v > 0}


def describe_saturation(seconds: dict[str, float], duration: float) -> str:
    """``seconds`` of :func:`saturation` as text: ``"delta_s 56.6 s (100 %), n_vctt_fwd 3.1 s (5 %)"`` or ``"none"``.

    Parameters
    ----------
    seconds : dict of str to float
    duration : float
        The path's duration [s], for the shares.

    Returns
    -------
    str
    """
    if not seconds:
        return "none"
    ranked = sorted(seconds.items(), key=lambda item: -item[1])
    return ", ".join(f"{n} {v:.1f} s ({100 * v / max(duration, 1e-9):.0f} %)" for n, v in ranked)


@dataclass(frozen=True)
class DockingOutcome:
    """Closed-loop result at the dock plane.

    Attributes
    ----------
    t : numpy.ndarray, shape (M,)
        Simulated times [s].
    X : numpy.ndarray, shape (M, nX)
        Simulated extended states (reduced state [m/s, rad/s, m, rad], then scaled actuators).
    reached : bool
        The path crossed the dock plane (within the planned time plus an overrun).
    time : float
        Crossing time [s].
    lateral, vertical : float
        Offsets from the dock axis at the crossing [m].
    heading, pitch : float
        Heading error and pitch at the crossing [rad].
    speed : float
        Ground speed along the axis at the crossing [m/s].
    captured : bool
        Reached, inside the mouth radius, |heading error| <= the heading limit of the run (default 5 deg),
        speed <= ``terminal.speed_max`` + ``ENTRY_SPEED_MARGIN`` (0.05 m/s), and the hull never crossed the wall
        on the way (``path.clearance >= 0``). Pitch is not checked.
    shortfall : float
        Distance [m] still to go to the dock plane at the closest point (0 when reached).
    path : PathReport or None
        The hull's clearance over the whole flown path and the alignment inside the funnel.
    saturated : dict of str to float
        Seconds each actuator sat on its (full) limit (:func:`saturation`).
    current_estimates : numpy.ndarray or None
        The current [m/s] a re-planning controller used at each re-plan, shape (re-plans, nc)
        (:func:`auvsym.ocp.mpc.run_mpc`; None for TVLQR).

    When the plane was not reached, the offsets, angles and speed are those where the path came closest
    to the plane (largest ``along``).
    """

    t: np.ndarray
    X: np.ndarray
    reached: bool
    time: float
    lateral: float
    vertical: float
    heading: float
    pitch: float
    speed: float
    captured: bool
    shortfall: float = 0.0
    path: PathReport | None = None
    saturated: dict = field(default_factory=dict)
    current_estimates: np.ndarray | None = None

    @property
    def radial(self) -> float:
        """Radial offset from the dock axis at the crossing, ``hypot(lateral, vertical)`` [m]."""
        return math.hypot(self.lateral, self.vertical)

    def summary(self) -> str:
        """One line for reports: offsets [cm], heading error and pitch [deg], entry speed [m/s], crossing
        time [s] and whether the vehicle was captured (or that the dock plane was not reached)."""
        if not self.reached:
            return f"did not reach the dock plane (closest {self.shortfall:.2f} m short)"
        through = self.path is not None and self.path.through_wall
        verdict = "captured" if self.captured else "MISSED: through the funnel wall" if through else "MISSED"
        return (f"lateral {self.lateral * 100:+.2f} cm, vertical {self.vertical * 100:+.2f} cm, heading "
                f"{math.degrees(self.heading):+.3f} deg, pitch {math.degrees(self.pitch):+.3f} deg, entry speed "
                f"{self.speed:.3f} m/s at t = {self.time:.2f} s ({verdict})")


def _outcome(problem, t, X, current, heading_limit) -> DockingOutcome:
    tc, Xc, reached = problem.dock_plane_crossing(t, X)
    along, lateral, vertical, heading, pitch = (float(v) for v in problem.dock_frame(Xc))
    speed = float(problem.ground_speed_along(ca.DM(Xc), ca.DM(current)))
    term = problem.scenario.terminal
    flown = t <= tc  # the path up to the dock plane (the run stops there)
    path = path_report(problem, t[flown], X[flown]) if np.count_nonzero(flown) > 1 else path_report(problem, t, X)
    captured = bool(reached and math.hypot(lateral, vertical) <= problem.scenario.funnel["mouth_radius"]
                    and abs(heading) <= heading_limit and speed <= term["speed_max"] + ENTRY_SPEED_MARGIN
                    and not path.through_wall)
    return DockingOutcome(t=t, X=X, reached=reached, time=float(tc), lateral=lateral, vertical=vertical,
                          heading=heading, pitch=pitch, speed=speed, captured=captured,
                          shortfall=0.0 if reached else -along, path=path, saturated=saturation(problem, t, X))


def track_tvlqr(problem: DockingProblem, solution: Solution, plant: Truth | None = None,
                x0: np.ndarray | None = None, gains: np.ndarray | None = None,
                heading_limit: float = math.radians(5)) -> DockingOutcome:
    """Fly ``solution`` with TVLQR feedback on the true vehicle ``plant`` from ``x0`` (default: the planned start).

    The feedback is updated ``4`` times per interval against the linearly interpolated reference;
    actuator rates and values stop at their limits inside every step (:class:`auvsym.plant.ClosedLoop`).
    After the planned time the actuators are held until the dock plane is crossed (at most 10 s more).

    Parameters
    ----------
    problem : DockingProblem
        The problem ``solution`` solves.
    solution : Solution
        The plan (reference states and feed-forward rates).
    plant : Truth, optional
        The true vehicle (default :func:`make_truth`: the planning model in the planned current).
    x0 : numpy.ndarray, shape (nx,), optional
        Initial reduced state [m/s, rad/s, m, rad]; the initial actuators are the plan's.
    gains : numpy.ndarray, shape (N, na, nX), optional
        Feedback gains (default :func:`tvlqr_gains` with its default weights).
    heading_limit : float
        Largest heading error [rad] that counts as captured.

    Returns
    -------
    DockingOutcome
    """
    plant = make_truth(problem) if plant is None else plant
    gains = tvlqr_gains(problem, solution) if gains is None else gains
    h = solution.T / problem.N / _FEEDBACK_PER_INTERVAL
    X0 = solution.X[0].copy()
    if x0 is not None:
        X0[:problem.dyn.nx] = x0
    steps = problem.N * _FEEDBACK_PER_INTERVAL + int(math.ceil(_OVERRUN / h))
    run = fly(problem, plant, X0, _tracking_rows(solution, gains, problem, steps), h)
    return _outcome(problem, run.t, _extended(problem, run), plant.current, heading_limit)


def resampled(problem: DockingProblem, plan: Solution, elapsed: float = 0.0) -> Solution:
    """The remaining part of ``plan`` after ``elapsed`` s, resampled on ``problem``'s N intervals (a warm start).

    Parameters
    ----------
    problem : DockingProblem
        The grid to resample on (the same scenario, any N).
    plan : Solution
        The plan.
    elapsed : float
        Seconds of the plan already flown.

    Returns
    -------
    Solution
        Node states and rates interpolated (collocation states: the node states); the multipliers are
        kept on the same grid and zero on another; ``status`` "shifted".
    """
    T = max(plan.T - elapsed, problem.scenario.time["min"])
    nodes = elapsed + np.linspace(0, T, problem.N + 1)
    X = np.column_stack([np.interp(nodes, plan.t, plan.X[:, j]) for j in range(plan.X.shape[1])])
    mid = 0.5 * (nodes[:-1] + nodes[1:])
    adot = np.column_stack([np.interp(mid, plan.t[:-1], plan.adot[:, j]) for j in range(plan.adot.shape[1])])
    lay = problem.layout
    Xc = None
    if lay.ncol:
        Xc = np.tile(X[:-1], problem.degree)
    w = lay.join(X, T, adot, Xc)
    same_grid = plan.lam_x.size == lay.size and plan.lam_g.size == problem.lbg.size
    lam_g = plan.lam_g if same_grid else np.zeros(problem.lbg.size)  # multipliers of another grid do not carry
    lam_x = plan.lam_x if same_grid else np.zeros(lay.size)
    return Solution(w=w, X=X, adot=adot, T=T, t=np.linspace(0, T, problem.N + 1), success=plan.success,
                    status="shifted", iterations=0, solve_time=0.0, cost=plan.cost, energy=plan.energy,
                    smoothness=plan.smoothness, max_violation=np.nan, lam_g=lam_g, lam_x=lam_x,
                    current=plan.current)
