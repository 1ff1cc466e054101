"""Identify coefficients from a logged mission: multiple-shooting least squares on the nonlinear model.

The log is cut into shooting intervals of ``interval`` seconds. The state at the start of each
interval is a decision variable, the fitted coefficients are a slice of the model's parameter
vector, and RK4 steps (one per log sample, inputs held, seed sec. 3 style) carry each node to the
next; continuity is an equality constraint solved by IPOPT, so an unstable vehicle can be fitted
(no long open-loop integration). The cost is

    1/2 sum_k sum_c ((y_c,k - h_c(x_k)) / sigma_c)^2 + 1/2 sum_i ((theta_i - theta_i,0) / s_i)^2

with measurement noise sigma_c per channel and a prior from the table whose width s_i follows each
coefficient's confidence (high -> narrow, placeholder -> wide). Standard errors come from the
Gauss-Newton approximation of the constrained problem (KKT matrix with J'J), scaled by the
a-posteriori variance factor; the identifiability report splits the information on each coefficient
into data and prior parts (Bock 1983; Schittkowski 2002, ch. 3).
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
import scipy.sparse as sps
import scipy.sparse.linalg as spla
from scipy import stats

from ..model import Model, build_model
from ..schema import schema
from ..vehicle import Vehicle
from .log import MissionLog
from .simulate import initial_state, input_matrix, rk4_step, rollout
from .variant import FittedEntry, confidence_from_ci

__all__ = ["Identification", "DepthError", "identify", "depth_error", "physics_bounds",
           "PRIOR_RELATIVE_STD", "DEFAULT_NOISE"]

#: Relative standard deviation of the prior on a coefficient, by its table confidence.
PRIOR_RELATIVE_STD = {"high": 0.05, "medium": 0.2, "low": 0.5, "placeholder": 3.0}
#: Default measurement noise (standard deviation) per measured state [m, rad, rad, m/s].
DEFAULT_NOISE = {"z": 0.05, "theta": math.radians(0.5), "psi": math.radians(0.5), "u": 0.05}
#: Coefficients with a sign fixed by physics: quadratic damping opposes motion; fin lift follows the
#: sign convention (positive delta_s gives Z < 0 and M < 0, positive delta_r gives Y > 0 and N < 0);
#: body + fin lift Z_uw opposes heave.
_NONPOSITIVE = ("Xuu", "Yvv", "Zww", "Kpp", "Mqq", "Nrr", "Zuuds", "Muuds", "Nuudr", "Zuw")
_NONNEGATIVE = ("Yuudr",)
#: Position states that never act on the dynamics; their initial value is fixed when unmeasured.
_FREE_OFFSET_STATES = ("x", "y", "z", "psi")


def physics_bounds(key: str) -> tuple[float, float]:
    """(lower, upper) bound of a coefficient from physics and the schema's sign constraints."""
    bound = schema()[key].bound
    if key in _NONPOSITIVE:
        return (-math.inf, 0.0)
    if key in _NONNEGATIVE or bound in ("positive", "nonnegative"):
        return (0.0, math.inf)
    return (-math.inf, math.inf)


@dataclass(frozen=True)
class DepthError:
    """Depth error of a prediction against a log: predicted minus measured [m] (seed's statistics)."""

    mean: float
    std: float
    rms: float

    def __str__(self) -> str:
        return f"mean {self.mean:+.3f} m, std {self.std:.3f} m, rms {self.rms:.3f} m"


def depth_error(model: Model, log: MissionLog, p) -> DepthError:
    """Open-loop prediction of ``log`` from its first measured state with parameters ``p`` [model units].

    Raises
    ------
    ValueError
        If the log has no depth column.
    """
    if "z" not in log.track:
        raise ValueError(f"{log.source}: no depth column to compare with")
    states = rollout(model, initial_state(model, log), input_matrix(model, log), log.time, p)
    error = states[model.state_index("z")] - log.track["z"]
    return DepthError(float(error.mean()), float(error.std()), float(np.sqrt(np.mean(error**2))))


@dataclass(frozen=True)
class Identification:
    """Result of :func:`identify`.

    Attributes
    ----------
    names : tuple of str
        Fitted coefficients.
    values, prior_values : ndarray, shape (k,)
        Estimates and table values [schema units].
    std_errors : ndarray, shape (k,)
        Posterior standard errors (data and prior) [schema units].
    ci95 : ndarray, shape (k, 2)
        95 % confidence intervals (Student t with the residual degrees of freedom).
    correlation : ndarray, shape (k, k)
        Posterior correlation matrix.
    data_relative_std : ndarray, shape (k,)
        Relative standard deviation the data alone would give each coefficient (inf if the
        manoeuvre does not excite it).
    singular_values : ndarray, shape (k,)
        Singular values of the data's normalised sensitivity (square roots of the eigenvalues of
        the data information matrix, coefficients scaled by their table values), descending.
    rank : int
        Number of directions in coefficient space the data pin down to better than ``rel_tol``.
    identifiable : ndarray of bool, shape (k,)
        Coefficients whose data-only relative standard deviation is below ``rel_tol``.
    at_bound : ndarray of bool, shape (k,)
        Estimates that ended on a physics bound.
    residual_rms : dict of str to float
        RMS residual per measured state [m, rad, m/s].
    variance_factor : float
        A-posteriori variance factor (1 when the assumed noise is right).
    """

    names: tuple[str, ...]
    values: np.ndarray
    prior_values: np.ndarray
    std_errors: np.ndarray
    ci95: np.ndarray
    correlation: np.ndarray
    data_relative_std: np.ndarray
    singular_values: np.ndarray
    rank: int
    identifiable: np.ndarray
    at_bound: np.ndarray
    residual_rms: dict
    variance_factor: float
    model: Model = field(repr=False)
    parameters: np.ndarray = field(repr=False)
    rel_tol: float = 0.2
    iterations: int = 0
    success: bool = True
    solve_seconds: float = 0.0
    source: str = "<memory>"

    def fitted_vehicle(self) -> Vehicle:
        """The model's vehicle with the identifiable coefficients replaced."""
        return self.model.vehicle.with_overrides(**{e.key: {"value": e.value, "source": e.source,
                                                            "confidence": e.confidence, "note": e.note}
                                                    for e in self.entries()})

    def entries(self) -> list[FittedEntry]:
        """Identifiable coefficients as table entries (unidentifiable ones keep their table value)."""
        out = []
        for i, key in enumerate(self.names):
            if not self.identifiable[i]:
                continue
            half = 0.5 * (self.ci95[i, 1] - self.ci95[i, 0])
            note = (f"95% CI [{self.ci95[i, 0]:.4g}, {self.ci95[i, 1]:.4g}]; table value {self.prior_values[i]:.4g}; "
                    f"data-only relative std {self.data_relative_std[i]:.2g}")
            out.append(FittedEntry(key, float(self.values[i]), f"identified from {self.source} (auvsym identify, "
                                   f"multiple shooting, fitted: {', '.join(self.names)})",
                                   confidence_from_ci(float(self.values[i]), half), note))
        return out

    def report(self) -> str:
        """Estimates, confidence intervals and the identifiability verdict as text."""
        lines = [f"identified {len(self.names)} coefficients from {self.source} "
                 f"({'converged' if self.success else 'NOT converged'}, {self.iterations} iterations, "
                 f"{self.solve_seconds:.2f} s)",
                 f"{'key':8s} {'table':>11s} {'fitted':>11s} {'95% CI':>25s} {'data rel.std':>12s}  verdict"]
        for i, key in enumerate(self.names):
            verdict = "identified" if self.identifiable[i] else "NOT identifiable (kept table value)"
            if self.at_bound[i]:
                verdict += ", at physics bound"
            ci = f"[{self.ci95[i, 0]:.4g}, {self.ci95[i, 1]:.4g}]"
            lines.append(f"{key:8s} {self.prior_values[i]:11.4g} {self.values[i]:11.4g} {ci:>25s} "
                         f"{self.data_relative_std[i]:12.3g}  {verdict}")
        lines.append(f"rank {self.rank} of {len(self.names)} (directions known to better than {self.rel_tol:.0%} "
                     f"from the data); normalised singular values: "
                     + ", ".join(f"{s:.3g}" for s in self.singular_values))
        k = len(self.names)
        pairs = [(self.names[i], self.names[j], self.correlation[i, j]) for i in range(k) for j in range(i + 1, k)
                 if abs(self.correlation[i, j]) > 0.9]
        lines.append("strongly correlated: " + (", ".join(f"{a}/{b} {c:+.2f}" for a, b, c in pairs) or "none"))
        lines.append("residual rms: " + ", ".join(f"{n} {v:.3g}" for n, v in self.residual_rms.items())
                     + f"; variance factor {self.variance_factor:.3g}")
        return "\n".join(lines)


def identify(log: MissionLog, vehicle: Vehicle, params, *, dof: int | None = None, interval: float = 2.0,
             noise: dict | None = None, prior: bool = True, rel_tol: float = 0.2, bounds: dict | None = None,
             model: Model | None = None, max_iter: int = 200, verbose: bool = False) -> Identification:
    """Estimate ``params`` from a logged mission by multiple-shooting least squares.

    Parameters
    ----------
    log : MissionLog
        Commands (model inputs, zero-order hold) and measured track (see :mod:`auvsym.ident.log`).
    vehicle : Vehicle
        Table giving every other coefficient, the prior values and their confidence.
    params : sequence of str
        Coefficients to fit (table keys that appear in the model, e.g. ``Zww``, ``Mqq``, ``M_PB``).
    dof : {3, 6}, optional
        Model to fit; default 3 unless a coefficient or a logged command needs 6.
    interval : float
        Shooting interval [s]; shorter is more robust for unstable dynamics, longer is cheaper.
    noise : dict of str to float, optional
        Measurement standard deviation per state (``z`` [m], ``theta``, ``psi`` [rad], ``u`` [m/s]);
        defaults in :data:`DEFAULT_NOISE`.
    prior : bool
        Regularise towards the table values with widths from :data:`PRIOR_RELATIVE_STD`.
    rel_tol : float
        A coefficient is identifiable when the data alone give it a relative standard deviation below this.
    bounds : dict of str to (float, float), optional
        Override :func:`physics_bounds` for some coefficients [schema units].
    model : Model, optional
        A prebuilt model (must not have current inputs); default: built from ``vehicle`` and ``dof``.
    max_iter : int
        IPOPT iteration limit.
    verbose : bool
        Print IPOPT's iteration log.

    Returns
    -------
    Identification

    Raises
    ------
    ValueError
        Unknown or duplicate coefficient, a coefficient the model does not use, too short a log,
        a measured channel with no model state, or a prior value outside the physics bounds.
    """
    names = tuple(params)
    if not names:
        raise ValueError("give at least one coefficient to identify")
    if len(set(names)) != len(names):
        raise ValueError(f"duplicate coefficient in {', '.join(names)}")
    unknown = [n for n in names if n not in schema()]
    if unknown:
        raise ValueError(f"unknown coefficient(s) {', '.join(unknown)}; see `auvsym vehicle show`")
    if model is None:
        model = build_model(vehicle, dof=dof or _default_dof(vehicle, log, names), current=False)
    missing = [n for n in names if n not in model.param_names]
    if missing:
        raise ValueError(f"the {model.dof}DOF model does not use {', '.join(missing)}; "
                         f"its coefficients: {', '.join(model.param_names)}")
    noise = {**DEFAULT_NOISE, **(noise or {})}
    channels = [s for s in log.track if s in model.state_names]
    if not channels:
        raise ValueError(f"{log.source}: no measured column matches a state of the {model.dof}DOF model")
    if any(noise[c] <= 0 for c in channels):
        raise ValueError("measurement noise must be > 0")
    started = _time.perf_counter()
    problem = _Problem(model, vehicle, log, names, channels, noise, interval, prior, bounds or {})
    solution = problem.solve(max_iter, verbose)
    return problem.analyse(solution, rel_tol, _time.perf_counter() - started)


def _default_dof(vehicle: Vehicle, log: MissionLog, names) -> int:
    lateral = ("delta_r", "n_hctt_fwd", "n_hctt_aft")
    if any(np.any(log.actuators.get(a, 0.0) != 0) for a in lateral):
        return 6
    plane = build_model(vehicle, dof=3, current=False).param_names
    return 3 if all(n in plane for n in names) else 6


class _Problem:
    """The multiple-shooting NLP of one log, with the pieces the covariance analysis needs."""

    def __init__(self, model, vehicle, log, names, channels, noise, interval, prior, bounds):
        self.model, self.log, self.names, self.channels, self.noise = model, log, names, channels, noise
        nx = len(model.state_names)
        n = len(log)
        dt = float(np.median(np.diff(log.time)))
        steps = max(1, int(round(interval / dt)))
        intervals = max(1, math.ceil((n - 1) / steps))
        if n < 3:
            raise ValueError(f"{log.source}: need at least 3 samples, got {n}")
        self.steps, self.intervals = steps, intervals
        # Pad the last interval with zero-length steps (RK4 with h = 0 is the identity) and zero weight.
        padded = intervals * steps + 1
        inputs = np.zeros((len(model.input_names), padded))
        inputs[:, :n] = input_matrix(model, log)
        h = np.zeros(padded - 1)
        h[: n - 1] = np.diff(log.time)
        measured = np.zeros((len(channels), padded))
        weight = np.zeros((len(channels), padded))
        for c, name in enumerate(channels):
            measured[c, :n] = log.track[name]
            weight[c, :n] = 1.0 / noise[name]
        rows = [model.state_index(c) for c in channels]

        p0 = model.param_values(vehicle)
        self.p0 = p0
        self.index = [model.param_index(k) for k in names]
        self.prior_values = p0[self.index]
        self.scale = np.where(self.prior_values != 0, np.abs(self.prior_values), 1.0)
        confidences = [vehicle.entries[k].confidence for k in names]
        self.prior_std = np.array([PRIOR_RELATIVE_STD[c] for c in confidences])
        self.prior = prior
        lower, upper = [], []
        for i, key in enumerate(names):
            lo, hi = bounds.get(key, physics_bounds(key))
            if not lo <= self.prior_values[i] <= hi:
                raise ValueError(f"table value {key} = {self.prior_values[i]:g} is outside its bounds [{lo:g}, {hi:g}]")
            lower.append(lo / self.scale[i])
            upper.append(hi / self.scale[i])
        self.theta_bounds = (np.array(lower), np.array(upper))

        # Symbolic interval: node state, the interval's inputs and steps, scaled coefficients -> states at samples.
        step = rk4_step(model)
        x0 = ca.SX.sym("x0", nx)
        u_k = ca.SX.sym("u", len(model.input_names), steps)
        h_k = ca.SX.sym("h", 1, steps)
        theta = ca.SX.sym("theta", len(names))
        p_fixed = ca.SX.sym("p_fixed", len(p0))
        p = ca.SX(p_fixed)
        for i, j in enumerate(self.index):
            p[j] = theta[i] * self.scale[i]
        x, trajectory = x0, []
        for j in range(steps):
            x = step(x, u_k[:, j], h_k[j], p)
            trajectory.append(x)
        trajectory = ca.horzcat(*trajectory)
        shoot = ca.Function("shoot", [x0, u_k, h_k, theta, p_fixed], [trajectory])

        nodes = ca.MX.sym("nodes", nx, intervals)
        th = ca.MX.sym("theta", len(names))
        # Interval k uses the columns k*steps ... k*steps + steps - 1: the map's horizontal blocks.
        mapped = shoot.map(intervals)
        predicted = mapped(nodes, inputs[:, :-1], h.reshape(1, -1), th, ca.repmat(ca.DM(p0), 1, intervals))  # nx x (intervals*steps)
        ends = predicted[:, steps - 1::steps]
        continuity = ends[:, : intervals - 1] - nodes[:, 1:]
        states = ca.horzcat(nodes[:, 0], predicted)  # nx x padded, one column per (padded) sample
        residual = (states[rows, :] - measured) * weight
        residuals = [ca.vec(residual)]
        if prior:
            residuals.append((th - self.prior_values / self.scale) / self.prior_std)
        self.n_measurements = int((weight > 0).sum())
        self.w = ca.veccat(nodes, th)
        self.r = ca.vertcat(*residuals)
        self.g = ca.vec(continuity)
        self.residual_channels = residual

        # Initial guess: measured states at the nodes, zero elsewhere; bounds fix inert and free offsets.
        guess = np.zeros((nx, intervals))
        lb = np.full((nx, intervals), -np.inf)
        ub = np.full((nx, intervals), np.inf)
        node_samples = np.minimum(np.arange(intervals) * steps, n - 1)
        for c, name in enumerate(channels):
            guess[model.state_index(name)] = log.track[name][node_samples]
        for name in model.inert_states:
            lb[model.state_index(name)] = ub[model.state_index(name)] = 0.0
        for name in _FREE_OFFSET_STATES:
            if name in model.state_names and name not in channels:
                lb[model.state_index(name), 0] = ub[model.state_index(name), 0] = 0.0
        self.w0 = np.concatenate([guess.ravel(order="F"), self.prior_values / self.scale])
        self.lbw = np.concatenate([lb.ravel(order="F"), self.theta_bounds[0]])
        self.ubw = np.concatenate([ub.ravel(order="F"), self.theta_bounds[1]])

    def solve(self, max_iter: int, verbose: bool) -> dict:
        nlp = {"x": self.w, "f": 0.5 * ca.sumsqr(self.r), "g": self.g}
        options = {"ipopt.max_iter": max_iter, "ipopt.tol": 1e-8, "print_time": False,
                   "ipopt.print_level": 5 if verbose else 0, "ipopt.sb": "yes"}
        solver = ca.nlpsol("identify", "ipopt", nlp, options)
        result = solver(x0=self.w0, lbx=self.lbw, ubx=self.ubw, lbg=0, ubg=0)
        stats_ = solver.stats()
        return {"w": np.asarray(result["x"]).ravel(), "success": bool(stats_["success"]),
                "iterations": int(stats_["iter_count"])}

    def analyse(self, solution: dict, rel_tol: float, seconds: float) -> Identification:
        w = solution["w"]
        k = len(self.names)
        J_fn = ca.Function("gauss_newton", [self.w], [ca.jacobian(self.r, self.w), ca.jacobian(self.g, self.w),
                                             self.residual_channels])
        J, G, per_channel = J_fn(w)
        J, G = _sparse(J), _sparse(G)
        free = self.lbw < self.ubw
        J, G = J[:, free], G[:, free]
        nfree = int(free.sum())
        theta_cols = np.arange(nfree - k, nfree)
        kkt = sps.bmat([[J.T @ J, G.T], [G, None]], format="csc")
        rhs = np.zeros((kkt.shape[0], k))
        rhs[theta_cols, np.arange(k)] = 1.0
        cov_scaled = spla.splu(kkt).solve(rhs)[theta_cols, :]
        cov_scaled = 0.5 * (cov_scaled + cov_scaled.T)

        per_channel = np.asarray(per_channel)
        rss = float(np.sum(per_channel**2))
        dof_resid = max(1, self.n_measurements - (nfree - G.shape[0]))
        variance_factor = rss / dof_resid
        theta = w[-k:]
        values = theta * self.scale
        cov = variance_factor * cov_scaled * np.outer(self.scale, self.scale)
        std = np.sqrt(np.clip(np.diag(cov), 0.0, None))
        t = float(stats.t.ppf(0.975, dof_resid))
        ci = np.column_stack([values - t * std, values + t * std])
        correlation = cov / np.outer(std, std)

        # Data information = posterior information minus prior information (coefficients scaled by table values).
        info = np.linalg.inv(cov_scaled)
        if self.prior:
            info = info - np.diag(1.0 / self.prior_std**2)
        info = 0.5 * (info + info.T) / variance_factor
        eigenvalues, vectors = np.linalg.eigh(info)
        eigenvalues = np.clip(eigenvalues, 0.0, None)
        floor = 1e-12 * max(eigenvalues.max(), 1e-300)
        inverse = np.where(eigenvalues > floor, 1.0 / np.maximum(eigenvalues, floor), np.inf)
        with np.errstate(invalid="ignore"):
            data_var = np.array([np.sum(np.where(vectors[i] ** 2 > 1e-20, vectors[i] ** 2 * inverse, 0.0))
                                 for i in range(k)])
        data_rel_std = np.sqrt(data_var)
        singular_values = np.sqrt(eigenvalues[::-1])
        rank = int(np.sum(eigenvalues > 1.0 / rel_tol**2))
        identifiable = data_rel_std < rel_tol
        lo, hi = self.theta_bounds
        at_bound = (np.abs(theta - lo) < 1e-6 * np.maximum(1, np.abs(lo))) | (np.abs(theta - hi) < 1e-6 * np.maximum(1, np.abs(hi)))
        rms = {}
        for c, name in enumerate(self.channels):
            used = per_channel[c] != 0
            rms[name] = float(np.sqrt(np.mean(per_channel[c][used] ** 2)) * self.noise[name]) if used.any() else 0.0
        parameters = self.p0.copy()
        parameters[self.index] = values
        return Identification(
            names=self.names, values=values, prior_values=self.prior_values, std_errors=std, ci95=ci,
            correlation=correlation, data_relative_std=data_rel_std, singular_values=singular_values, rank=rank,
            identifiable=identifiable, at_bound=at_bound, residual_rms=rms, variance_factor=variance_factor,
            model=self.model, parameters=parameters, rel_tol=rel_tol, iterations=solution["iterations"],
            success=solution["success"], solve_seconds=seconds, source=self.log.source)


def _sparse(matrix: ca.DM) -> sps.csc_matrix:
    """A CasADi sparse DM as a SciPy CSC matrix (structural zeros stay out)."""
    rows, cols = matrix.sparsity().get_triplet()
    return sps.csc_matrix((np.asarray(matrix.nonzeros()), (rows, cols)), shape=matrix.shape)
