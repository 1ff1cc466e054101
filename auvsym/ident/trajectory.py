"""Identify coefficients from a logged mission: multiple-shooting least squares on the nonlinear model.

The log is cut into shooting intervals of ``interval`` seconds. The state at the start of each
interval is a decision variable, the fitted coefficients are a slice of the model's parameter
vector, and RK4 steps (one per log sample, inputs held) carry each node to the next; continuity is
an equality constraint of a constrained Gauss-Newton method (Bock 1983), so an unstable vehicle can
be fitted (no long open-loop integration). The cost is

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
from collections.abc import Sequence
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
import scipy.sparse as sps
from numpy.typing import ArrayLike
from scipy import linalg, optimize, stats
from tqdm import tqdm

from ..codegen import compile_function
from ..codegen.generated_model import generated
from ..errors import AuvsymError
from ..model import Model, build_model
from ..schema import schema
from ..vehicle import Vehicle
from .log import MissionLog
from .simulate import initial_state, input_matrix, rollout, rollout_with_resets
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
#: Largest change of a scaled coefficient (value / |table value|) in one Gauss-Newton iteration.
_MAX_RELATIVE_STEP = 0.5


def physics_bounds(key: str) -> tuple[float, float]:
    """(lower, upper) bound of a coefficient from physics and the schema's sign constraints.

    Parameters
    ----------
    key : str
        Coefficient table key (e.g. ``Zww``).

    Returns
    -------
    lower, upper : float
        In the coefficient's SI units; ``-inf`` / ``inf`` where unbounded.

    Raises
    ------
    KeyError
        ``key`` is not in the coefficient schema.
    """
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


def depth_error(model: Model, log: MissionLog, p: ArrayLike, settle: float = 10.0) -> DepthError:
    """Depth error of an open-loop prediction of ``log`` with parameters ``p`` [model units].

    The unmeasured initial state (heave and pitch rates, ...) is not in the log: it is estimated
    by least squares on the first ``settle`` seconds, separately for each ``p`` so that every
    parameter set gets its best start. The statistics are over the samples after that window.

    Parameters
    ----------
    model : Model
        From :func:`auvsym.build_model`.
    log : MissionLog
        The logged mission, with a depth column ``z`` [m].
    p : array_like, shape (n_p,)
        Parameters in ``model.param_names`` order.
    settle : float
        Length of the initial-state window [s].

    Returns
    -------
    DepthError
        Mean, standard deviation and RMS of predicted minus measured depth [m].

    Raises
    ------
    ValueError
        If the log has no depth column or is not longer than ``settle``.
    """
    if "z" not in log.track:
        raise ValueError(f"{log.source}: no depth column to compare with")
    after = log.time > log.time[0] + settle
    if after.sum() < 2:
        raise ValueError(f"{log.source}: shorter than the {settle:g} s used to estimate the initial state")
    inputs = input_matrix(model, log)
    x0 = _initial_state_fit(model, log, inputs, p, ~after)
    states = rollout(model, x0, inputs, log.time, p)
    error = (states[model.state_index("z")] - log.track["z"])[after & np.isfinite(log.track["z"])]
    return DepthError(float(error.mean()), float(error.std()), float(np.sqrt(np.mean(error**2))))


def _initial_state_fit(model: Model, log: MissionLog, inputs, p, window) -> np.ndarray:
    """Initial state that best explains the measured track over ``window`` (bool mask of samples)."""
    x0 = initial_state(model, log)
    channels = [name for name in log.track if name in model.state_names]
    rows = [model.state_index(name) for name in channels]
    free = [i for i, name in enumerate(model.state_names)
            if name not in model.inert_states and (name in channels or name not in _FREE_OFFSET_STATES)]
    measured = np.array([log.track[name][window] for name in channels])
    sigma = np.array([DEFAULT_NOISE[name] for name in channels])[:, None]
    time, u = log.time[window], inputs[:, window]

    logged = np.isfinite(measured)
    measured = np.where(logged, measured, 0.0)

    def residuals(z):
        x = x0.copy()
        x[free] = z
        return np.where(logged, (rollout(model, x, u, time, p)[rows] - measured) / sigma, 0.0).ravel()

    x0[free] = optimize.least_squares(residuals, x0[free], method="lm").x
    return x0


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
    data_share : ndarray, shape (k,)
        Fraction of each coefficient's posterior information that comes from the data (1 - posterior
        variance / prior variance; 1 without a prior).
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
    data_share: np.ndarray
    model: Model = field(repr=False)
    parameters: np.ndarray = field(repr=False)
    rel_tol: float = 0.1
    iterations: int = 0
    success: bool = True
    solve_seconds: float = 0.0
    source: str = "<memory>"

    def fitted_vehicle(self) -> Vehicle:
        """The model's vehicle with the identifiable coefficients replaced.

        Returns
        -------
        Vehicle
            A variant (:meth:`Vehicle.with_overrides`) whose fitted entries carry their source,
            confidence and confidence interval.
        """
        return self.model.vehicle.with_overrides(**{e.key: {"value": e.value, "source": e.source,
                                                            "confidence": e.confidence, "note": e.note}
                                                    for e in self.entries()})

    def entries(self) -> list[FittedEntry]:
        """Identifiable coefficients as table entries (unidentifiable ones keep their table value).

        Returns
        -------
        list of FittedEntry
            One per identifiable coefficient, in ``names`` order, value in SI units.
        """
        out = []
        for i, key in enumerate(self.names):
            if not self.identifiable[i]:
                continue
            half = 0.5 * (self.ci95[i, 1] - self.ci95[i, 0])
            note = (f"95% CI [{self.ci95[i, 0]:.4g}, {self.ci95[i, 1]:.4g}]; table value {self.prior_values[i]:.4g}; "
                    f"data-only relative std {self.data_relative_std[i]:.2g}; data share {self.data_share[i]:.0%}")
            out.append(FittedEntry(key, float(self.values[i]), f"identified from {self.source} (auvsym identify, "
                                   f"multiple shooting, fitted: {', '.join(self.names)})",
                                   confidence_from_ci(float(self.values[i]), half), note))
        return out

    def report(self) -> str:
        """Estimates, confidence intervals and the identifiability verdict as text.

        Returns
        -------
        str
            A header line, then one line per fitted coefficient (table value, fit, 95 % CI, verdict).
        """
        lines = [f"identified {len(self.names)} coefficients from {self.source} "
                 f"({'converged' if self.success else 'NOT converged'}, {self.iterations} iterations, "
                 f"{self.solve_seconds:.2f} s)",
                 f"{'key':8s} {'table':>11s} {'fitted':>11s} {'95% CI':>25s} {'data rel.std':>12s}  verdict"]
        for i, key in enumerate(self.names):
            verdict = "identified" if self.identifiable[i] else "NOT identifiable (kept table value)"
            if self.identifiable[i] and self.data_share[i] < 0.5:
                verdict += " (prior-dominated)"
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


def identify(log: MissionLog, vehicle: Vehicle, params: Sequence[str], *, dof: int | None = None, interval: float = 2.0,
             noise: dict | None = None, prior: bool = True, rel_tol: float = 0.1, bounds: dict | None = None,
             model: Model | None = None, max_iter: int = 50, progress: bool = False) -> Identification:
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
        Gauss-Newton iteration limit.
    progress : bool
        Show a tqdm progress bar with the cost per iteration.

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
    solution = problem.solve(max_iter, progress)
    return problem.analyse(solution, rel_tol, _time.perf_counter() - started)


def _default_dof(vehicle: Vehicle, log: MissionLog, names) -> int:
    lateral = ("delta_r", "n_hctt_fwd", "n_hctt_aft")
    if any(np.any(log.actuators.get(a, 0.0) != 0) for a in lateral):
        return 6
    plane = build_model(vehicle, dof=3, current=False).param_names
    return 3 if all(n in plane for n in names) else 6


class _Problem:
    """The multiple-shooting least-squares problem of one log, solved by constrained Gauss-Newton.

    Decision variables are the node states (n_x x intervals, column-major) then the scaled
    coefficients theta = value / |table value|. One compiled CasADi call propagates every interval
    with its forward sensitivities, giving the residuals r, their Jacobian J, the continuity defects
    g and their Jacobian G; each iteration solves the sparse KKT system of
    min |r + J d|^2 s.t. g + G d = 0 (Bock 1983) and backtracks on an exact-penalty merit function.
    """

    def __init__(self, model, vehicle, log, names, channels, noise, interval, prior, bounds):
        self.model, self.log, self.names, self.channels, self.noise = model, log, names, channels, noise
        nx = len(model.state_names)
        n = len(log)
        if n < 3:
            raise ValueError(f"{log.source}: need at least 3 samples, got {n}")
        dt = float(np.median(np.diff(log.time)))
        steps = max(1, int(round(interval / dt)))
        intervals = max(1, math.ceil((n - 1) / steps))
        self.nx, self.k, self.steps, self.intervals = nx, len(names), steps, intervals
        # Pad the last interval with zero-length steps (RK4 with h = 0 is the identity) and zero weight.
        padded = intervals * steps + 1
        self.inputs = np.zeros((len(model.input_names), padded))
        self.inputs[:, :n] = input_matrix(model, log)
        self.h = np.zeros((1, padded - 1))
        self.h[0, : n - 1] = np.diff(log.time)
        self.measured = np.zeros((len(channels), padded))
        self.weight = np.zeros((len(channels), padded))
        self.observed = np.zeros((len(channels), padded), dtype=bool)
        for c, name in enumerate(channels):
            logged = np.isfinite(log.track[name])  # a track logged at a lower rate is NaN in between
            self.observed[c, :n] = logged
            self.measured[c, :n] = np.where(logged, log.track[name], 0.0)
            self.weight[c, :n] = np.where(logged, 1.0 / noise[name], 0.0)
        self.rows = np.array([model.state_index(c) for c in channels])

        self.p0 = model.param_values(vehicle)
        self.index = [model.param_index(key) for key in names]
        self.prior_values = self.p0[self.index]
        self.scale = np.where(self.prior_values != 0, np.abs(self.prior_values), 1.0)
        self.prior_std = np.array([PRIOR_RELATIVE_STD[vehicle.entries[key].confidence] for key in names])
        self.prior = prior
        lower, upper = [], []
        for i, key in enumerate(names):
            lo, hi = bounds.get(key, physics_bounds(key))
            if not lo <= self.prior_values[i] <= hi:
                raise ValueError(f"table value {key} = {self.prior_values[i]:g} is outside its bounds [{lo:g}, {hi:g}]")
            lower.append(lo / self.scale[i])
            upper.append(hi / self.scale[i])
        self.theta_bounds = (np.array(lower), np.array(upper))
        self.propagate = _sensitivity_rollout(model, tuple(self.index), tuple(self.scale), steps, intervals)
        self._bind_buffers()

        # Inert states and the free offsets of unmeasured positions (which act on nothing) are fixed.
        fixed = np.zeros((nx, intervals), dtype=bool)
        guess = self._initial_nodes()
        for name in model.inert_states:
            fixed[model.state_index(name)] = True
        for name in _FREE_OFFSET_STATES:
            if name in model.state_names and name not in channels:
                fixed[model.state_index(name), 0] = True
        self.w0 = np.concatenate([guess.ravel(order="F"), self.prior_values / self.scale])
        self.free = np.concatenate([~fixed.ravel(order="F"), np.ones(self.k, dtype=bool)])
        # Continuity of a state fixed at the next node (inert p, phi: derivative identically 0) is no constraint.
        self.kept_defects = ~fixed[:, 1:].ravel(order="F")
        self.n_measurements = int((self.weight > 0).sum())
        self._structure()

    def _bind_buffers(self):
        nx, k, total = self.nx, self.k, self.intervals * self.steps
        self._args = [np.zeros(nx * self.intervals), np.asfortranarray(self.inputs[:, :-1]).ravel(order="F"),
                      np.ascontiguousarray(self.h[0]), np.zeros(k), np.ascontiguousarray(self.p0)]
        self._results = [np.zeros(nx * total), np.zeros(nx * (nx + k) * total)]
        buffer, self._trigger = self.propagate.buffer()
        for i, array in enumerate(self._args):
            buffer.set_arg(i, memoryview(array))
        for i, array in enumerate(self._results):
            buffer.set_res(i, memoryview(array))
        self._buffer = buffer

    def _initial_nodes(self) -> np.ndarray:
        """Initial node states: measured channels from the log, the others carried over from a rollout
        of the previous interval with the table values (consistent unmeasured velocities and positions)."""
        nx, steps, N = self.nx, self.steps, self.intervals
        n = len(self.log)  # every node is a logged sample: the padding after the log is not needed
        values = np.zeros((nx, n))
        mask = np.zeros_like(values)
        nodes = np.arange(N) * steps
        values[self.rows] = self.measured[:, :n]
        mask[np.ix_(self.rows, nodes)] = self.observed[:, nodes]
        states = rollout_with_resets(self.model, np.zeros(nx), self.inputs[:, :n], self.log.time, self.p0, values,
                                     mask)
        guess = states[:, nodes]
        guess[self.rows] = np.where(self.observed[:, nodes], self.measured[:, nodes], guess[self.rows])
        return guess

    def _structure(self):
        """Row and column indices of the nonzeros of J and G (fixed for the problem)."""
        nx, k, steps, N = self.nx, self.k, self.steps, self.intervals
        nc = len(self.channels)
        theta0 = nx * N
        # J rows: sample s, channel c -> s * nc + c; sample 0 is node 0 itself.
        samples = np.arange(1, N * steps + 1)
        node_of = (samples - 1) // steps
        row = samples[:, None] * nc + np.arange(nc)[None, :]  # (S, nc)
        self.j_rows_x = np.broadcast_to(row[:, :, None], (len(samples), nc, nx))
        self.j_cols_x = np.broadcast_to(node_of[:, None, None] * nx + np.arange(nx)[None, None, :], self.j_rows_x.shape)
        self.j_rows_t = np.broadcast_to(row[:, :, None], (len(samples), nc, k))
        self.j_cols_t = np.broadcast_to(theta0 + np.arange(k)[None, None, :], self.j_rows_t.shape)
        self.n_rows = (N * steps + 1) * nc + (k if self.prior else 0)
        ends = np.arange(N - 1)
        g_row = ends[:, None] * nx + np.arange(nx)[None, :]  # (N-1, nx)
        self.g_rows_x = np.broadcast_to(g_row[:, :, None], (N - 1, nx, nx))
        self.g_cols_x = np.broadcast_to(ends[:, None, None] * nx + np.arange(nx)[None, None, :], self.g_rows_x.shape)
        self.g_rows_t = np.broadcast_to(g_row[:, :, None], (N - 1, nx, k))
        self.g_cols_t = np.broadcast_to(theta0 + np.arange(k)[None, None, :], self.g_rows_t.shape)

    def evaluate(self, w: np.ndarray, jacobians: bool = True):
        """Residuals r, continuity defects g and (optionally) their sparse Jacobians J, G at ``w``."""
        nx, k, steps, N = self.nx, self.k, self.steps, self.intervals
        nodes = w[: nx * N].reshape(nx, N, order="F")
        theta = w[nx * N:]
        # CasADi reads and writes column-major buffers bound once (no DM conversions: they dominated).
        self._args[0][:] = w[: nx * N]
        self._args[3][:] = theta
        self._trigger()
        states = self._results[0].reshape(nx, N * steps, order="F")
        # Columns come in blocks of nx + k per sample: d state / d [own node, theta].
        sens = self._results[1].reshape(nx, nx + k, N * steps, order="F").transpose(0, 2, 1)
        all_states = np.hstack([nodes[:, :1], states])
        wc = self.weight
        per_channel = (all_states[self.rows] - self.measured) * wc
        r = per_channel.ravel(order="F")
        if self.prior:
            r = np.concatenate([r, (theta - self.prior_values / self.scale) / self.prior_std])
        end_cols = np.arange(1, N) * steps - 1
        g = (states[:, end_cols] - nodes[:, 1:]).ravel(order="F")[self.kept_defects]
        if not jacobians:
            return r, g, per_channel
        nc = len(self.channels)
        w_s = wc[:, 1:].T[:, :, None]  # (S, nc, 1)
        s_meas = np.transpose(sens[self.rows], (1, 0, 2))  # (S, nc, nx + k)
        blocks = s_meas * w_s
        rows = [np.arange(nc), self.j_rows_x.ravel(), self.j_rows_t.ravel()]
        cols = [self.rows, self.j_cols_x.ravel(), self.j_cols_t.ravel()]
        vals = [wc[:, 0], blocks[:, :, :nx].ravel(), blocks[:, :, nx:].ravel()]
        if self.prior:
            rows.append(self.n_rows - k + np.arange(k))
            cols.append(nx * N + np.arange(k))
            vals.append(1.0 / self.prior_std)
        J = sps.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                           shape=(self.n_rows, nx * N + k))
        s_end = np.transpose(sens[:, end_cols], (1, 0, 2))  # (N-1, nx, nx + k)
        g_rows = [self.g_rows_x.ravel(), self.g_rows_t.ravel(), np.arange(nx * (N - 1))]
        g_cols = [self.g_cols_x.ravel(), self.g_cols_t.ravel(), nx + np.arange(nx * (N - 1))]
        g_vals = [s_end[:, :, :nx].ravel(), s_end[:, :, nx:].ravel(), -np.ones(nx * (N - 1))]
        G = sps.csc_matrix((np.concatenate(g_vals), (np.concatenate(g_rows), np.concatenate(g_cols))),
                           shape=(nx * (N - 1), nx * N + k)).tocsr()[self.kept_defects]
        return r, g, per_channel, J, G

    def _kkt(self, J, G, free) -> _BorderedKKT:
        """The Gauss-Newton KKT system on the free variables, ordered node by node (block-banded)."""
        nx, N, k = self.nx, self.intervals, self.k
        Jf, Gf = J[:, free], G[:, free]
        hessian = (Jf.T @ Jf).tocsc()
        # A tiny Levenberg term keeps the matrix regular for directions no residual sees.
        hessian = hessian + sps.diags(1e-10 * (hessian.diagonal() + 1.0))
        kkt = sps.bmat([[hessian, Gf.T], [Gf, None]], format="csr")
        position = np.cumsum(free) - 1
        nfree = int(free.sum())
        defect_position = nfree + np.cumsum(self.kept_defects) - 1
        order = []
        for node in range(N):
            columns = node * nx + np.arange(nx)
            order.append(position[columns[free[columns]]])
            if node < N - 1:
                rows = node * nx + np.arange(nx)
                order.append(defect_position[rows[self.kept_defects[rows]]])
        theta_columns = nx * N + np.arange(k)
        return _BorderedKKT(kkt, np.concatenate(order), position[theta_columns[free[theta_columns]]])

    def _kkt_step(self, r, g, J, G, free):
        """Gauss-Newton step on the free variables: min |r + J d|^2 s.t. g + G d = 0."""
        kkt = self._kkt(J, G, free)
        rhs = np.concatenate([-(J[:, free].T @ r), -g])
        solution = kkt.solve(rhs)
        step = np.zeros(J.shape[1])
        nfree = int(free.sum())
        step[free] = solution[:nfree]
        return step, solution[nfree:]

    def solve(self, max_iter: int, progress: bool) -> dict:
        w = self.w0.copy()
        bar = tqdm(total=max_iter, desc="identify", unit="it", disable=not progress, leave=False)
        lo, hi = self.theta_bounds
        k = self.k
        r, g, _, J, G = self.evaluate(w)
        penalty = 1.0
        success = False
        iterations = 0
        for iterations in range(1, max_iter + 1):  # noqa: B007 (the count is reported)
            free = self.free.copy()
            theta = w[-k:]
            # Active set on the coefficient bounds: fix those at a bound that the step pushes outward.
            for _ in range(k + 1):
                step, multipliers = self._kkt_step(r, g, J, G, free)
                dtheta = step[-k:]
                outward = free[-k:] & (((theta <= lo) & (dtheta < 0)) | ((theta >= hi) & (dtheta > 0)))
                if not outward.any():
                    break
                free[-k:] &= ~outward
            penalty = max(penalty, 2.0 * float(np.abs(multipliers).max(initial=0.0)))
            # Far from the solution a Gauss-Newton step can throw the coefficients far out: cap the
            # change of any coefficient at half its table value per iteration.
            shrink = min(1.0, _MAX_RELATIVE_STEP / max(np.abs(step[-k:]).max(), 1e-300))
            step *= shrink
            merit = 0.5 * r @ r + penalty * np.abs(g).sum()
            slope = r @ (J @ step) - shrink * penalty * np.abs(g).sum()  # directional derivative of the merit
            alpha = 1.0
            while True:
                trial = w + alpha * step
                trial[-k:] = np.clip(trial[-k:], lo, hi)
                r_t, g_t, _ = self.evaluate(trial, jacobians=False)
                merit_t = 0.5 * r_t @ r_t + penalty * np.abs(g_t).sum()
                if np.isfinite(merit_t) and (alpha < 1e-4 or merit_t <= merit + 1e-4 * alpha * min(slope, 0.0)):
                    break
                if alpha < 1e-8:
                    raise AuvsymError(f"{self.log.source}: the model diverges for every step along the "
                                      "Gauss-Newton direction; try a shorter --interval")
                alpha *= 0.5
            change = np.abs(trial - w).max()
            w = trial
            bar.update()
            bar.set_postfix(cost=f"{0.5 * r_t @ r_t:.5g}", defect=f"{np.abs(g_t).max():.1e}", step=f"{alpha:.2g}")
            r, g, _, J, G = self.evaluate(w)
            if change < 1e-9 * max(1.0, np.abs(w).max()) or (
                    alpha == 1.0 and np.abs(step[-k:]).max() < 1e-7 and np.abs(g).max() < 1e-8):
                success = bool(np.abs(g).max() < 1e-6)
                break
        bar.close()
        return {"w": w, "success": success, "iterations": iterations}

    def analyse(self, solution: dict, rel_tol: float, seconds: float) -> Identification:
        w = solution["w"]
        k = len(self.names)
        _, _, per_channel, J, G = self.evaluate(w)
        nfree = int(self.free.sum())
        # (K^-1)_theta,theta is the Gauss-Newton covariance of the constrained problem (unit noise).
        cov_scaled = self._kkt(J, G, self.free).theta_inverse()
        cov_scaled = 0.5 * (cov_scaled + cov_scaled.T)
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
        posterior_rel_var = variance_factor * np.diag(cov_scaled)
        data_share = 1.0 - posterior_rel_var / self.prior_std**2 if self.prior else np.ones(k)
        identifiable = data_rel_std < rel_tol
        lo, hi = self.theta_bounds
        at_bound = np.isclose(theta, lo, rtol=1e-6, atol=1e-6) | np.isclose(theta, hi, rtol=1e-6, atol=1e-6)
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
            data_share=np.clip(data_share, 0.0, 1.0),
            model=self.model, parameters=parameters, rel_tol=rel_tol, iterations=solution["iterations"],
            success=solution["success"], solve_seconds=seconds, source=self.log.source)


class _BorderedKKT:
    """A symmetric KKT matrix that is block-banded once ordered, plus a dense border (the coefficients).

    Solved by the Schur complement on the border, with LAPACK's banded LU (partial pivoting, so
    the indefinite matrix is fine) for the banded part: linear in the number of intervals, where a
    general sparse LU fills the bordered matrix almost completely.
    """

    def __init__(self, matrix: sps.csr_matrix, band_order: np.ndarray, border: np.ndarray):
        self.band_order, self.border = band_order, border
        inner = matrix[band_order][:, band_order].tocoo()
        self.C = matrix[band_order][:, border].toarray()
        self.D = matrix[border][:, border].toarray()
        offsets = inner.row - inner.col
        self.lower, self.upper = max(int(offsets.max(initial=0)), 0), max(int(-offsets.min(initial=0)), 0)
        n = inner.shape[0]
        self.banded = np.zeros((self.lower + self.upper + 1, n))
        self.banded[self.upper + inner.row - inner.col, inner.col] = inner.data
        self.inner_inv_C = self._band_solve(self.C)
        self.schur = self.D - self.C.T @ self.inner_inv_C

    def _band_solve(self, rhs: np.ndarray) -> np.ndarray:
        return linalg.solve_banded((self.lower, self.upper), self.banded, rhs, check_finite=False)

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """Solve K x = rhs, shape (n,), in the matrix's own ordering."""
        b1, b2 = rhs[self.band_order], rhs[self.border]
        y = self._band_solve(b1)
        x2 = np.linalg.solve(self.schur, b2 - self.C.T @ y)
        x = np.empty_like(rhs)
        x[self.band_order] = y - self.inner_inv_C @ x2
        x[self.border] = x2
        return x

    def theta_inverse(self) -> np.ndarray:
        """The border block of K^-1 (the inverse Schur complement)."""
        return np.linalg.inv(self.schur)


def _sensitivity_rollout(model: Model, index: tuple, scale: tuple, steps: int, intervals: int) -> ca.Function:
    """``(nodes, U, H, theta, p) -> (states, sensitivities)`` over all intervals, compiled to C.

    One RK4 step with its forward sensitivities S' = A S + [0 | B] (A = d x'/d x, B = d x'/d theta)
    is generated and compiled once; ``mapaccum`` runs it along each interval and ``map`` over the
    intervals, so a whole evaluation is one call.
    """
    key = ("ident_sensitivity", index, scale, steps, intervals)
    return model.memo(key, lambda: _build_sensitivity_rollout(model, index, scale, steps, intervals))


def _build_sensitivity_rollout(model: Model, index, scale, steps, intervals) -> ca.Function:
    nx, k = len(model.state_names), len(index)
    x = ca.SX.sym("x", nx)
    S = ca.SX.sym("S", nx, nx + k)
    u = ca.SX.sym("u", len(model.input_names))
    h = ca.SX.sym("h")
    theta = ca.SX.sym("theta", k)
    p_fixed = ca.SX.sym("p", len(model.param_names))
    p = ca.SX(p_fixed)
    for i, j in enumerate(index):
        p[j] = theta[i] * scale[i]
    # The model's shared RK4 step, as the SX expressions its C is generated from: the sensitivities need
    # d x_next / d (x, theta), which the compiled rollout does not give, so only this step is shared.
    x_next = generated(model).source.functions["step"](x, u, p, h)
    A, B = ca.jacobian(x_next, x), ca.jacobian(x_next, theta)
    S_next = ca.mtimes(A, S) + ca.horzcat(ca.SX(nx, nx), B)
    step = ca.Function("sensitivity_step", [x, S, u, h, theta, p_fixed], [x_next, S_next])
    step = compile_function(step)
    interval = step.mapaccum("sensitivity_interval", steps, [0, 1], [0, 1])
    nodes = ca.MX.sym("nodes", nx, intervals)
    U = ca.MX.sym("U", len(model.input_names), intervals * steps)
    H = ca.MX.sym("H", 1, intervals * steps)
    th = ca.MX.sym("theta", k)
    pm = ca.MX.sym("p", len(model.param_names))
    seed = ca.repmat(ca.horzcat(ca.MX.eye(nx), ca.MX(nx, k)), 1, intervals)
    states, sens = interval.map(intervals)(nodes, seed, U, H, ca.repmat(th, 1, intervals * steps),
                                           ca.repmat(pm, 1, intervals * steps))
    return ca.Function("sensitivity_rollout", [nodes, U, H, th, pm], [states, sens])
