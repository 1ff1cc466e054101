"""Identify coefficients from a logged mission: multiple-shooting least squares on the nonlinear model.

The log is cut into shooting intervals of ``interval`` seconds. The state at the start of each
interval is a decision variable, the fitted coefficients are a slice of the model's parameter
vector, and RK4 steps (one per log sample, inputs held) carry each node to the next; continuity is
an equality constraint of a constrained Gauss-Newton method (Bock 1983), so an unstable vehicle can
be fitted (no long open-loop integration). The cost is

    1/2 sum_k sum_c ((y_c,k - h_c(x_k)) / sigma_c)^2 + 1/2 sum_i ((theta_i - theta_i,0) / s_i)^2

with measurement noise sigma_c per channel and a prior from the table whose width s_i is the
coefficient's confidence grade (:mod:`auvsym.confidence`: high 5 %, ..., placeholder 100 %). Each
local solve is a Levenberg-Marquardt-damped constrained Gauss-Newton iteration (Marquardt scaling,
Nielsen's damping update, an exact-penalty merit function for the continuity defects).

What makes the answer trustworthy, or says that it is not:

* **Multi-start.** Local solves from the table values and from a Latin hypercube of starts inside
  the physics bounds (:func:`start_box`); the lowest converged cost wins, the spread of the local
  optima is reported, and a best optimum that another one matches within its 95 % likelihood
  region is reported as not unique.
* **Gate.** Per measured channel the variance factor against its chi-square range and a Ljung-Box
  whiteness test (:class:`~auvsym.ident.diagnostics.Gate`).
* **Prior-data conflict.** Per coefficient, prior against data-only estimate in standard deviations.
* **Identifiability.** The eigen-directions of the prior-free Fisher information (the Schur
  complement of the Gauss-Newton KKT matrix on the coefficients), in coordinates relative to the
  estimates' own sizes: which combinations are identified and which are not.

Standard errors come from the Gauss-Newton approximation of the constrained problem, the data part
scaled by the a-posteriori variance factor (Bock 1983; Schittkowski 2002, ch. 3).
"""

from __future__ import annotations

import concurrent.futures
import io
import math
import threading
import time as _time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import casadi as ca
import numpy as np
import scipy.sparse as sps
from numpy.typing import ArrayLike
from scipy import linalg, optimize, stats
from scipy.stats import qmc
from tqdm import tqdm

from ..codegen import compile_functions
from ..confidence import CONFIDENCE_LEVELS, grade_for, relative_std
from ..errors import AuvsymError
from ..io import atomic_write_bytes
from ..model import Model, build_model
from ..plant import Plant
from ..schema import schema
from ..vehicle import Vehicle
from .diagnostics import Gate, information_directions, marginal_std, prior_conflict, pseudo_covariance
from .log import MissionLog
from .options import DEFAULT_NOISE, DEFAULT_STARTS
from .simulate import initial_state, input_matrix, rollout, rollout_with_resets
from .variant import FittedEntry

__all__ = ["Identification", "DepthError", "Optimum", "MultiStart", "identify", "depth_error", "physics_bounds",
           "start_box", "DEFAULT_NOISE", "DEFAULT_STARTS", "CONFLICT_LIMIT"]

#: A prior-data conflict beyond this many standard deviations is named (and fails the fit's checks).
CONFLICT_LIMIT = 3.0
#: Coefficients with a sign fixed by physics: quadratic damping opposes motion; fin lift follows the
#: sign convention (positive delta_s gives Z < 0 and M < 0, positive delta_r gives Y > 0 and N < 0);
#: body + fin lift Z_uw opposes heave.
_NONPOSITIVE = ("Xuu", "Yvv", "Zww", "Kpp", "Mqq", "Nrr", "Zuuds", "Muuds", "Nuudr", "Zuw")
_NONNEGATIVE = ("Yuudr",)
#: Position states that never act on the dynamics; their initial value is fixed when unmeasured.
_FREE_OFFSET_STATES = ("x", "y", "z", "psi")
#: Smallest half-width of the start box, relative to the table value (the box is at least +-50 %).
_START_HALF_WIDTH = 0.5
#: Two local optima closer than this (squared distance in the best one's information metric) are one.
_SAME_OPTIMUM = 1.0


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


def start_box(value: float, grade: str, bounds: tuple[float, float]) -> tuple[float, float]:
    """The interval multi-start draws a coefficient's starts from.

    The table value plus or minus ``max(50 %, 2 sigma_prior)`` of its magnitude (sigma_prior from
    its confidence grade), cut to the physics bounds.

    Parameters
    ----------
    value : float
        Table value [schema units].
    grade : str
        Its confidence grade (:data:`auvsym.confidence.CONFIDENCE_LEVELS`).
    bounds : tuple of float
        Physics bounds (:func:`physics_bounds`) [schema units].

    Returns
    -------
    lower, upper : float
        [schema units], finite, ``lower < upper``.
    """
    size = abs(value) if value != 0 else 1.0
    half = max(_START_HALF_WIDTH, 2.0 * relative_std(grade)) * size
    lower, upper = max(value - half, bounds[0]), min(value + half, bounds[1])
    if not lower < upper:  # a value on its bound: open the box away from it
        lower, upper = (value, value + half) if value - half < bounds[0] else (value - half, value)
    return lower, upper


@dataclass(frozen=True)
class Optimum:
    """One local solve of the multi-start.

    Attributes
    ----------
    start, values : ndarray, shape (k,)
        Starting and final coefficient values [schema units].
    cost : float
        Final cost (half the sum of squared weighted residuals, prior included) [-]; ``inf`` if it failed.
    success : bool
        Converged (stationary, continuity defects below 1e-8).
    iterations : int
    message : str
        Why it stopped when it did not converge.
    """

    start: np.ndarray
    values: np.ndarray
    cost: float
    success: bool
    iterations: int
    message: str = ""


@dataclass(frozen=True)
class MultiStart:
    """The local optima of a multi-start and how they compare with the best.

    Attributes
    ----------
    optima : tuple of Optimum
        In start order (start 0 is the table values).
    best : int
        Index of the reported optimum (lowest converged cost).
    distinct : tuple of int
        One representative of each converged optimum other than the best (squared distance above 1
        in the best one's posterior information metric), by increasing cost.
    delta_chi2 : tuple of float
        For each of ``distinct``: ``2 (cost - best cost)``, with the data part divided by the variance
        factor [-].
    threshold : float
        ``chi2.ppf(0.95, k)``: another optimum within this of the best lies in its 95 % likelihood region.
    seconds : float
        Wall time of all the solves [s].
    workers : int
        Threads used.
    """

    optima: tuple[Optimum, ...]
    best: int
    distinct: tuple[int, ...]
    delta_chi2: tuple[float, ...]
    threshold: float
    seconds: float
    workers: int = 1

    @property
    def converged(self) -> int:
        """Number of starts that converged."""
        return sum(o.success for o in self.optima)

    @property
    def unique(self) -> bool:
        """False when another local optimum is as good as the best within its 95 % likelihood region."""
        return all(d > self.threshold for d in self.delta_chi2)

    def spread(self) -> np.ndarray:
        """Smallest and largest value of each coefficient over the converged starts.

        Returns
        -------
        ndarray, shape (k, 2)
            [schema units]; NaN when no start converged.
        """
        values = np.array([o.values for o in self.optima if o.success])
        if not values.size:
            return np.full((len(self.optima[0].values), 2), np.nan)
        return np.column_stack([values.min(axis=0), values.max(axis=0)])

    def summary(self, names: tuple[str, ...]) -> str:
        """Text: starts, converged, distinct optima with their cost gaps, and the spread.

        Parameters
        ----------
        names : tuple of str
            Coefficient names, in the order of the values.

        Returns
        -------
        str
        """
        n = len(self.optima)
        head = (f"multi-start: {self.converged} of {n} starts converged ({self.seconds:.1f} s, "
                f"{self.workers} thread{'s' * (self.workers > 1)}); ")
        if not self.distinct:
            head += "all converged starts reach the same optimum"
        else:
            gaps = ", ".join(f"{d:.3g}" for d in self.delta_chi2)
            head += (f"{len(self.distinct)} other local optim{'a' if len(self.distinct) > 1 else 'um'} "
                     f"(delta chi^2 {gaps}; 95 % region {self.threshold:.3g})")
            if not self.unique:
                j = self.distinct[int(np.argmin(self.delta_chi2))]
                other = ", ".join(f"{name} {v:.4g}" for name, v in zip(names, self.optima[j].values, strict=True))
                head += f"; NOT UNIQUE: the optimum at {other} fits as well within the best one's 95 % region"
        spread = self.spread()
        if self.converged > 1:
            head += "\n  spread over converged starts: " + ", ".join(
                f"{name} [{lo:.4g}, {hi:.4g}]" for name, (lo, hi) in zip(names, spread, strict=True))
        return head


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
        Posterior standard errors (data and prior) [schema units]; ``inf`` for a coefficient neither
        the data nor a prior bound.
    ci95 : ndarray, shape (k, 2)
        95 % confidence intervals (Student t with the residual degrees of freedom).
    correlation : ndarray, shape (k, k)
        Posterior correlation matrix (NaN where a standard error is infinite).
    data_relative_std : ndarray, shape (k,)
        Standard deviation the data alone (prior-free Fisher information) give each coefficient,
        relative to the estimate's own size; ``inf`` when the data do not bound it.
    singular_values : ndarray, shape (k,)
        Square roots of the eigenvalues of that information (coefficients relative to their
        estimates), descending.
    rank : int
        Number of directions in coefficient space the data pin down to better than ``rel_tol``.
    identifiable : ndarray of bool, shape (k,)
        ``data_relative_std <= rel_tol``: the coefficients that are written.
    directions : list of Direction
        The eigen-directions of the data information (identified and unidentified combinations).
    at_bound : ndarray of bool, shape (k,)
        Estimates that ended on a physics bound.
    residual_rms : dict of str to float
        RMS residual per measured state [m, rad, m/s].
    variance_factor : float
        A-posteriori variance factor over all channels (1 when the assumed noise is right).
    data_share : ndarray, shape (k,)
        Fraction of each coefficient's posterior information that comes from the data (1 - posterior
        variance / prior variance; 1 without a prior).
    conflict : ndarray, shape (k,)
        Prior-data conflict [standard deviations]: data-only estimate minus prior over the combined
        standard deviation; NaN without a prior or where the data alone do not determine it.
    data_values, data_std : ndarray, shape (k,)
        The data-only (linearised, prior-free) estimates and their standard deviations [schema units].
    gate : Gate
        Variance and whiteness tests per channel.
    multistart : MultiStart
        The local optima of every start.
    residuals : dict of str to (ndarray, ndarray)
        Per channel the sample times [s] and residuals, measured minus fitted [m, rad, m/s].
    noise : dict of str to float
        Stated measurement noise per channel [m, rad, m/s].
    model : Model
    vehicle : Vehicle
        The table the fit started from (prior and every coefficient not fitted).
    parameters : ndarray, shape (n_p,)
        Model parameters with every estimate (identified or not) [model units].
    rel_tol : float
    iterations : int
        Iterations of the best start.
    success : bool
        The best start converged.
    solve_seconds : float
    source : str
        The data the fit used.
    prior : bool
        Whether the table values were a prior.
    surfaced_at : float or None
        First logged time the measured depth put the hull top (``z - D/2``) above the sea surface [s]:
        a fit is refused there (waves, suction and ventilation are not in the model).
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
    directions: list
    at_bound: np.ndarray
    residual_rms: dict
    variance_factor: float
    data_share: np.ndarray
    conflict: np.ndarray
    data_values: np.ndarray
    data_std: np.ndarray
    gate: Gate
    multistart: MultiStart
    residuals: dict = field(repr=False)
    noise: dict = field(repr=False)
    model: Model = field(repr=False)
    vehicle: Vehicle = field(repr=False)
    parameters: np.ndarray = field(repr=False)
    rel_tol: float = 0.2
    iterations: int = 0
    success: bool = True
    solve_seconds: float = 0.0
    source: str = "<memory>"
    prior: bool = True
    surfaced_at: float | None = None

    # ----------------------------------------------------------------- verdicts
    def conflicts(self) -> list[tuple[str, float]]:
        """Coefficients whose prior-data conflict exceeds :data:`CONFLICT_LIMIT` standard deviations.

        Returns
        -------
        list of (str, float)
            Name and signed conflict [standard deviations], largest first.
        """
        out = [(name, float(z)) for name, z in zip(self.names, self.conflict, strict=True)
               if np.isfinite(z) and abs(z) > CONFLICT_LIMIT]
        return sorted(out, key=lambda item: -abs(item[1]))

    def problems(self) -> list[str]:
        """Every reason not to trust the fit: not converged, gate failed, prior-data conflict, non-unique optimum.

        Returns
        -------
        list of str
            Empty when the fit passed every check.
        """
        out = [] if self.success else ["the best start did not converge"]
        out += self.gate.reasons()
        if not all(c.variance_ok for c in self.gate.channels):
            rms = ", ".join(f"{n} {v:.3g}" for n, v in self.residual_rms.items())
            stated = ", ".join(f"{n} {v:.3g}" for n, v in self.noise.items())
            out.append(f"residual rms {rms} against the stated noise {stated} [m, rad, m/s] (if the model is "
                       "right, state the rms as the noise)")
        for name, z in self.conflicts():
            i = self.names.index(name)
            out.append(f"prior-data conflict on {name}: {z:+.1f} sigma (table {self.prior_values[i]:.4g} "
                       f"[{self.vehicle.entries[name].confidence}], data alone {self.data_values[i]:.4g} "
                       f"+- {self.data_std[i]:.2g})")
        if not self.multistart.unique:
            out.append("the best optimum is not unique within its 95 % region (see multi-start)")
        if self.surfaced_at is not None:
            out.append(self.surface_note())
        return out

    def surface_note(self) -> str | None:
        """Why data above the sea surface spoil the fit, or None when the hull stayed under water."""
        if self.surfaced_at is None:
            return None
        return (f"the logged depth puts the hull above the sea surface from t = {self.surfaced_at:.4g} s, where the "
                "model has only its buoyancy (fit the submerged part: MissionLog.slice, auvsym identify --window)")

    @property
    def trusted(self) -> bool:
        """True when :meth:`problems` is empty."""
        return not self.problems()

    # ----------------------------------------------------------------- what is written
    def _grade(self, i: int) -> str:
        """Confidence grade written for coefficient ``i``: from its posterior relative standard error;
        a fit that failed a check gets the standard error inflated by the residual correlation time
        and then one grade less."""
        size = abs(self.values[i])
        relative = self.std_errors[i] / size if size > 0 else math.inf
        if self.trusted:
            return grade_for(relative)
        grade = grade_for(relative * math.sqrt(self.gate.tau))
        order = [g for g in CONFIDENCE_LEVELS if g != "estimate"]
        return order[min(order.index(grade) + 1, len(order) - 1)]

    def checks_summary(self) -> str:
        """One line for a written file: convergence, starts, gate and conflict figures.

        Returns
        -------
        str
        """
        conflicts = ", ".join(f"{n} {z:+.1f}" for n, z in zip(self.names, self.conflict, strict=True)
                              if np.isfinite(z)) or "none computed (no prior)"
        verdict = "passed every check" if self.trusted else "FAILED: " + "; ".join(self.problems())
        ms = self.multistart
        others = f"{len(ms.distinct)} other local optim{'um' if len(ms.distinct) == 1 else 'a'}"
        return (f"{verdict}. {self.gate.summary()}. Prior-data conflict [sigma]: {conflicts}. "
                f"Starts: {ms.converged} of {len(ms.optima)} converged, {others}"
                f"{'' if ms.unique else ' (NOT unique)'}")

    def entries(self) -> list[FittedEntry]:
        """Identifiable coefficients as table entries (unidentifiable ones keep their table value).

        Returns
        -------
        list of FittedEntry
            One per identifiable coefficient, in ``names`` order, value in SI units, confidence from
            its standard error (lowered when the fit failed a check, see :meth:`problems`).

        Raises
        ------
        AuvsymError
            The fit did not converge: its values are not an answer and are never written.
        """
        if not self.success:
            raise AuvsymError(f"{self.source}: the identification did not converge; nothing to write "
                              "(more --max-iter, a shorter --interval, or more --starts)")
        out = []
        for i, key in enumerate(self.names):
            if not self.identifiable[i]:
                continue
            conflict = f"{self.conflict[i]:+.2f} sigma" if np.isfinite(self.conflict[i]) else "not computed"
            note = (f"95% CI [{self.ci95[i, 0]:.4g}, {self.ci95[i, 1]:.4g}]; table value {self.prior_values[i]:.4g}; "
                    f"data-only relative std {self.data_relative_std[i]:.2g}; data share {self.data_share[i]:.0%}; "
                    f"prior-data conflict {conflict}; fit {'passed its checks' if self.trusted else 'FAILED checks'}"
                    f" ({'; '.join(self.problems()) or self.gate.summary()})")
            out.append(FittedEntry(key, float(self.values[i]), f"identified from {self.source} (auvsym identify, "
                                   f"multiple shooting, fitted: {', '.join(self.names)})", self._grade(i), note))
        return out

    def fitted_vehicle(self) -> Vehicle:
        """The vehicle the fit started from, with the identifiable coefficients replaced.

        Returns
        -------
        Vehicle
            A variant of :attr:`vehicle` (:meth:`Vehicle.with_overrides`) whose fitted entries carry
            their source, confidence and notes.

        Raises
        ------
        AuvsymError
            The fit did not converge (see :meth:`entries`).
        """
        return self.vehicle.with_overrides(**{e.key: {"value": e.value, "source": e.source,
                                                      "confidence": e.confidence, "note": e.note}
                                              for e in self.entries()})

    @property
    def fitted_parameters(self) -> np.ndarray:
        """Model parameters as written: identified estimates, every other coefficient from the table.

        Returns
        -------
        ndarray, shape (n_p,)
            [model units]; what :meth:`fitted_vehicle` gives the model.
        """
        p = self.model.param_values(self.vehicle)
        for i, key in enumerate(self.names):
            if self.identifiable[i]:
                p[self.model.param_index(key)] = self.values[i]
        return p

    # ----------------------------------------------------------------- text and plots
    def report(self) -> str:
        """Estimates, checks and the identifiability verdict as text.

        Returns
        -------
        str
            A header line, one line per fitted coefficient (table value, fit, 95 % CI, data-only
            relative std, prior-data conflict, verdict), then the multi-start, gate, conflict and
            identifiability sections.
        """
        ms = self.multistart
        lines = [f"identified {len(self.names)} coefficients from {self.source} "
                 f"({'converged' if self.success else 'NOT converged'}, best of {len(ms.optima)} starts, "
                 f"{self.iterations} iterations, {self.solve_seconds:.2f} s)",
                 f"{'key':8s} {'table':>11s} {'fitted':>11s} {'95% CI':>25s} {'data rel.std':>12s} "
                 f"{'conflict':>8s}  verdict"]
        for i, key in enumerate(self.names):
            if self.identifiable[i]:
                verdict = f"identified to {self.data_relative_std[i]:.1%}"
                if self.data_share[i] < 0.5:
                    verdict += " (prior-dominated)"
            elif np.isfinite(self.data_relative_std[i]) and self.data_relative_std[i] <= 1.0:
                verdict = f"weakly identified ({self.data_relative_std[i]:.0%}; kept table value)"
            else:
                verdict = "NOT identifiable (kept table value)"
            if self.at_bound[i]:
                verdict += ", at physics bound"
            ci = f"[{self.ci95[i, 0]:.4g}, {self.ci95[i, 1]:.4g}]"
            z = f"{self.conflict[i]:+.1f}" if np.isfinite(self.conflict[i]) else "-"
            lines.append(f"{key:8s} {self.prior_values[i]:11.4g} {self.values[i]:11.4g} {ci:>25s} "
                         f"{self.data_relative_std[i]:12.3g} {z:>8s}  {verdict}")
        lines.append(ms.summary(self.names))
        lines.append(self.gate.summary())
        if not self.prior:
            lines.append("prior-data conflict: no prior (--no-prior)")
        else:
            named = self.conflicts()
            lines.append("prior-data conflict: " + ("none above 3 sigma" if not named else ", ".join(
                f"{n} {z:+.1f} sigma (table {self.prior_values[self.names.index(n)]:.4g}, data alone "
                f"{self.data_values[self.names.index(n)]:.4g} +- {self.data_std[self.names.index(n)]:.2g})"
                for n, z in named)))
        lines.append(f"identifiability (prior-free Fisher information; dX = relative change of X): rank {self.rank} "
                     f"of {len(self.names)} at {self.rel_tol:.0%}")
        if self.rank < len(self.names):
            for d in self.directions:
                std = f"{d.relative_std:.2%}" if np.isfinite(d.relative_std) else "unbounded"
                lines.append(f"  {d.describe(self.names):40s} {'identified to' if d.identified else 'NOT identified:'}"
                             f" {std}")
        k = len(self.names)
        pairs = [(self.names[i], self.names[j], self.correlation[i, j]) for i in range(k) for j in range(i + 1, k)
                 if abs(self.correlation[i, j]) > 0.9]
        lines.append("strongly correlated: " + (", ".join(f"{a}/{b} {c:+.2f}" for a, b, c in pairs) or "none"))
        lines.append("residual rms: " + ", ".join(f"{n} {v:.3g}" for n, v in self.residual_rms.items())
                     + f"; variance factor {self.variance_factor:.3g}")
        problems = self.problems()
        lines.append("verdict: " + ("passed every check" if not problems else "DO NOT TRUST: " + "; ".join(problems)))
        return "\n".join(lines)

    def plot_residuals(self, path: str | Path) -> Path:
        """Save one row per channel: residual against time with the +-2 sigma noise band, and its autocorrelation.

        Parameters
        ----------
        path : str or Path
            Image file; the suffix picks the format (PNG, PDF, SVG).

        Returns
        -------
        Path
            The file written (atomically).
        """
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        units = {"z": ("m", 1.0), "u": ("m/s", 1.0), "theta": ("deg", 180 / math.pi), "psi": ("deg", 180 / math.pi)}
        checks = {c.name: c for c in self.gate.channels}
        n = len(self.residuals)
        fig, axes = plt.subplots(n, 2, figsize=(11, 2.6 * n), squeeze=False, width_ratios=(3, 1))
        for row, (name, (time, residual)) in enumerate(self.residuals.items()):
            unit, factor = units.get(name, ("", 1.0))
            left, right = axes[row]
            left.plot(time, residual * factor, ".", ms=1.5)
            band = 2 * self.noise[name] * factor
            left.axhspan(-band, band, color="0.85", zorder=0, label="+-2 sigma stated noise")
            left.set_ylabel(f"{name} residual [{unit}]")
            left.grid(True)
            left.legend(loc="upper right", fontsize=8)
            check = checks[name]
            left.set_title(check.describe(), fontsize=8)
            x = residual - residual.mean()
            lags = np.arange(1, check.lags + 1)
            rho = np.array([x[:-k] @ x[k:] for k in lags]) / max(float(x @ x), 1e-300)
            right.bar(lags, rho, color="C1")
            limit = 1.96 / math.sqrt(max(residual.size, 1))
            right.axhline(limit, color="k", lw=0.8, ls="--")
            right.axhline(-limit, color="k", lw=0.8, ls="--")
            right.set_ylabel("autocorrelation")
            right.grid(True)
        axes[-1, 0].set_xlabel("time [s]")
        axes[-1, 1].set_xlabel("lag [samples]")
        fig.suptitle(f"residuals of the fit to {Path(self.source).name}: {self.gate.summary()[:60]}...", fontsize=9)
        fig.tight_layout()
        buffer = io.BytesIO()
        fig.savefig(buffer, format=Path(path).suffix.lstrip(".") or "png", dpi=100)
        plt.close(fig)
        return atomic_write_bytes(path, buffer.getvalue())


def identify(log: MissionLog, vehicle: Vehicle, params: Sequence[str], *, dof: int | None = None, interval: float = 2.0,
             noise: dict | None = None, prior: bool = True, rel_tol: float = 0.2, bounds: dict | None = None,
             model: Model | None = None, max_iter: int = 100, starts: int = DEFAULT_STARTS, seed: int = 0,
             workers: int = 1, alpha: float = 0.01, initial: dict | None = None,
             progress: bool = False) -> Identification:
    """Estimate ``params`` from a logged mission by multiple-shooting least squares, from several starts.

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
        defaults in :data:`DEFAULT_NOISE`. The gate tests the residuals against these.
    prior : bool
        Regularise towards the table values, each with the relative standard deviation of its
        confidence grade (:func:`auvsym.confidence.relative_std`).
    rel_tol : float
        A coefficient is identified (and written) when the data alone give it a standard deviation of
        at most this fraction of its estimate.
    bounds : dict of str to (float, float), optional
        Override :func:`physics_bounds` for some coefficients [schema units].
    model : Model, optional
        A prebuilt model (must not have current inputs); default: built from ``vehicle`` and ``dof``.
    max_iter : int
        Iteration limit of each local solve.
    starts : int
        Local solves: the table values, then a Latin hypercube of ``starts - 1`` points in the
        :func:`start_box` of each coefficient.
    seed : int
        Seed of the Latin hypercube.
    workers : int
        Threads for the starts (the compiled rollouts release the GIL).
    alpha : float
        Family-wise level of the gate (:class:`~auvsym.ident.diagnostics.Gate`).
    initial : dict of str to float, optional
        Values of the first start for some coefficients [schema units] (default: the table values,
        which stay the prior); e.g. a previous fit.
    progress : bool
        Show a tqdm progress bar over the starts.

    Returns
    -------
    Identification

    Raises
    ------
    ValueError
        Unknown or duplicate coefficient, a coefficient the model does not use, too short a log,
        a measured channel with no model state, a prior value outside the physics bounds, or
        ``starts`` / ``workers`` below 1.
    LogError
        An actuator of the model the log does not command.
    """
    names = tuple(params)
    if not names:
        raise ValueError("give at least one coefficient to identify")
    if len(set(names)) != len(names):
        raise ValueError(f"duplicate coefficient in {', '.join(names)}")
    unknown = [n for n in names if n not in schema()]
    if unknown:
        raise ValueError(f"unknown coefficient(s) {', '.join(unknown)}; see `auvsym vehicle show`")
    if starts < 1 or workers < 1 or max_iter < 1:
        raise ValueError(f"starts, workers and max_iter must be >= 1, got {starts}, {workers}, {max_iter}")
    if not 0 < alpha < 1 or not rel_tol > 0:
        raise ValueError(f"need 0 < alpha < 1 and rel_tol > 0, got {alpha}, {rel_tol}")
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
    if any(not noise[c] > 0 for c in channels):
        raise ValueError("measurement noise must be > 0")
    started = _time.perf_counter()
    problem = _Problem(model, vehicle, log, names, channels, noise, interval, prior, bounds or {})
    thetas = problem.starts(starts, seed, initial or {})
    bar = tqdm(total=len(thetas), desc="identify", unit="start", disable=not progress, leave=False)
    lock = threading.Lock()
    local = threading.local()

    def run(theta):
        # Each thread binds its own buffers to the shared compiled function.
        if not hasattr(local, "problem"):
            local.problem = problem if threading.current_thread() is threading.main_thread() else problem.clone()
        solution = local.problem.solve(local.problem.initial_guess(theta), max_iter)
        with lock:
            bar.update()
            bar.set_postfix(cost=f"{solution['cost']:.6g}")
        return solution

    if workers > 1 and len(thetas) > 1:
        with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
            solutions = list(pool.map(run, thetas))
    else:
        solutions = [run(theta) for theta in thetas]
    bar.close()
    return problem.analyse(solutions, thetas, rel_tol, alpha, _time.perf_counter() - started,
                           min(workers, len(thetas)))


def _default_dof(vehicle: Vehicle, log: MissionLog, names) -> int:
    lateral = ("delta_r", "n_hctt_fwd", "n_hctt_aft")
    if any(np.any(log.actuators.get(a, 0.0) != 0) for a in lateral):
        return 6
    plane = build_model(vehicle, dof=3, current=False).param_names
    return 3 if all(n in plane for n in names) else 6


class _Problem:
    """The multiple-shooting least-squares problem of one log, solved by damped constrained Gauss-Newton.

    Decision variables are the node states (n_x x intervals, column-major) then the scaled
    coefficients theta = value / |table value|. One compiled CasADi call propagates every interval
    with its forward sensitivities, giving the residuals r, their Jacobian J, the continuity defects
    g and their Jacobian G; each iteration solves the sparse KKT system of
    min |r + J d|^2 + mu |D d|^2 s.t. g + G d = 0 (Bock 1983, Marquardt scaling D^2 = diag(J'J)) and
    accepts the step by the gain ratio of an exact-penalty merit function (Nielsen 1999 update of mu).
    """

    def __init__(self, model, vehicle, log, names, channels, noise, interval, prior, bounds):
        self.model, self.vehicle, self.log, self.names, self.channels, self.noise = (model, vehicle, log, names,
                                                                                     channels, noise)
        nx = len(model.state_names)
        n = len(log)
        if n < 3:
            raise ValueError(f"{log.source}: need at least 3 samples, got {n}")
        if not interval > 0:
            raise ValueError(f"the shooting interval must be > 0 s, got {interval}")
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
        self.grades = [vehicle.entries[key].confidence for key in names]
        self.prior_std = np.array([relative_std(grade) for grade in self.grades])
        self.prior = prior
        lower, upper, boxes = [], [], []
        for i, key in enumerate(names):
            lo, hi = bounds.get(key, physics_bounds(key))
            if not lo <= self.prior_values[i] <= hi:
                raise ValueError(f"table value {key} = {self.prior_values[i]:g} is outside its bounds [{lo:g}, {hi:g}]")
            lower.append(lo / self.scale[i])
            upper.append(hi / self.scale[i])
            boxes.append(np.array(start_box(self.prior_values[i], self.grades[i], (lo, hi))) / self.scale[i])
        self.theta_bounds = (np.array(lower), np.array(upper))
        self.boxes = np.array(boxes)
        self.propagate = _sensitivity_rollout(model, tuple(self.index), steps, intervals)
        self._bind_buffers()

        # Inert states and the free offsets of unmeasured positions (which act on nothing) are fixed.
        fixed = np.zeros((nx, intervals), dtype=bool)
        for name in model.inert_states:
            fixed[model.state_index(name)] = True
        for name in _FREE_OFFSET_STATES:
            if name in model.state_names and name not in channels:
                fixed[model.state_index(name), 0] = True
        self.free = np.concatenate([~fixed.ravel(order="F"), np.ones(self.k, dtype=bool)])
        # Continuity of a state fixed at the next node (inert p, phi: derivative identically 0) is no constraint.
        self.kept_defects = ~fixed[:, 1:].ravel(order="F")
        self.n_measurements = int((self.weight > 0).sum())
        self._structure()

    def clone(self) -> _Problem:
        """The same problem with its own evaluation buffers (for another thread)."""
        other = object.__new__(_Problem)
        other.__dict__.update(self.__dict__)
        other._bind_buffers()
        return other

    def _bind_buffers(self):
        """Bind numpy arrays once to both compiled rollouts (the states-only one shares the inputs)."""
        nx, k, total = self.nx, self.k, self.intervals * self.steps
        self._args = [np.zeros(nx * self.intervals), np.asfortranarray(self.inputs[:, :-1]).ravel(order="F"),
                      np.ascontiguousarray(self.h[0]), np.zeros(k), np.ascontiguousarray(self.p0),
                      np.ascontiguousarray(self.scale, dtype=float)]
        self._results = [np.zeros(nx * total), np.zeros(nx * (nx + k) * total)]
        self._buffers, self._triggers = [], []
        for function, results in zip(self.propagate, (self._results, self._results[:1]), strict=True):
            buffer, trigger = function.buffer()
            for i, array in enumerate(self._args):
                buffer.set_arg(i, memoryview(array))
            for i, array in enumerate(results):
                buffer.set_res(i, memoryview(array))
            self._buffers.append(buffer)
            self._triggers.append(trigger)

    def starts(self, count: int, seed: int, initial: dict) -> np.ndarray:
        """Scaled start points, shape (count, k): the table values (or ``initial``), then a Latin hypercube."""
        unknown = sorted(set(initial) - set(self.names))
        if unknown:
            raise ValueError(f"initial values for {', '.join(unknown)}, which are not fitted ({', '.join(self.names)})")
        table = np.array([initial.get(key, self.prior_values[i]) for i, key in enumerate(self.names)], dtype=float)
        lo, hi = self.theta_bounds
        if not (np.all(np.isfinite(table)) and np.all(lo <= table / self.scale) and np.all(table / self.scale <= hi)):
            raise ValueError(f"initial values {initial} must be finite and inside the physics bounds")
        table = table / self.scale
        if count == 1:
            return table[None, :]
        unit = qmc.LatinHypercube(d=self.k, seed=seed).random(count - 1)
        return np.vstack([table, qmc.scale(unit, self.boxes[:, 0], self.boxes[:, 1])])

    def initial_guess(self, theta: np.ndarray) -> np.ndarray:
        """Decision vector for a start: nodes from the log and a rollout with these coefficients, then theta."""
        p = self.p0.copy()
        p[self.index] = theta * self.scale
        return np.concatenate([self._initial_nodes(p).ravel(order="F"), theta])

    def _initial_nodes(self, p) -> np.ndarray:
        """Initial node states: measured channels from the log, the others carried over from a rollout
        of the previous interval with parameters ``p`` (consistent unmeasured velocities and positions)."""
        nx, steps, N = self.nx, self.steps, self.intervals
        n = len(self.log)  # every node is a logged sample: the padding after the log is not needed
        values = np.zeros((nx, n))
        mask = np.zeros_like(values)
        nodes = np.arange(N) * steps
        values[self.rows] = self.measured[:, :n]
        mask[np.ix_(self.rows, nodes)] = self.observed[:, nodes]
        states = rollout_with_resets(self.model, np.zeros(nx), self.inputs[:, :n], self.log.time, p, values, mask)
        guess = states[:, nodes]
        guess[self.rows] = np.where(self.observed[:, nodes], self.measured[:, nodes], guess[self.rows])
        return np.where(np.isfinite(guess), guess, 0.0)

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
        self._triggers[0 if jacobians else 1]()
        states = self._results[0].reshape(nx, N * steps, order="F")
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
        # Columns come in blocks of nx + k per sample: d state / d [own node, theta].
        sens = self._results[1].reshape(nx, nx + k, N * steps, order="F").transpose(0, 2, 1)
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

    def _kkt(self, J, G, free, mu: float = 0.0) -> _BorderedKKT:
        """The (damped) Gauss-Newton KKT system on the free variables, ordered node by node (block-banded)."""
        nx, N, k = self.nx, self.intervals, self.k
        key = (id(J), id(G), free.tobytes())
        if getattr(self, "_gauss_newton", (None,))[0] != key:  # J'J once per Jacobian, whatever the damping
            Jf, Gf = J[:, free], G[:, free]
            hessian = (Jf.T @ Jf).tocsc()
            self._gauss_newton = (key, hessian, hessian.diagonal(), Gf, J, G)
        _, hessian, diagonal, Gf, _, _ = self._gauss_newton
        # Marquardt damping mu diag(J'J), and a tiny Levenberg term that keeps the matrix regular for
        # directions no residual sees.
        hessian = hessian + sps.diags((mu + 1e-10) * diagonal + 1e-10)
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

    def _kkt_step(self, r, g, J, G, free, mu):
        """Damped Gauss-Newton step on the free variables: min |r + J d|^2 + mu |D d|^2 s.t. g + G d = 0."""
        kkt = self._kkt(J, G, free, mu)
        rhs = np.concatenate([-(J[:, free].T @ r), -g])
        solution = kkt.solve(rhs)
        step = np.zeros(J.shape[1])
        nfree = int(free.sum())
        step[free] = solution[:nfree]
        return step, solution[nfree:], kkt

    def _bounded_step(self, w, r, g, J, G, mu):
        """A step with the coefficients on a bound that it pushes outward held there (active set).

        Returns the step, the continuity multipliers, and a function giving the second-order
        correction of a trial point's defects (the same KKT matrix, Nocedal & Wright 2006, sec. 15.6).
        """
        k = self.k
        lo, hi = self.theta_bounds
        theta = w[-k:]
        free = self.free.copy()
        for _ in range(k + 1):
            step, multipliers, kkt = self._kkt_step(r, g, J, G, free, mu)
            dtheta = step[-k:]
            outward = free[-k:] & (((theta <= lo) & (dtheta < 0)) | ((theta >= hi) & (dtheta > 0)))
            if not outward.any():
                break
            free[-k:] &= ~outward
        nfree = int(free.sum())

        def correction(defects):
            solution = kkt.solve(np.concatenate([np.zeros(nfree), -defects]))
            out = np.zeros(w.size)
            out[free] = solution[:nfree]
            return out

        return step, multipliers, correction

    def _try(self, trial: np.ndarray, penalty: float) -> tuple[np.ndarray, float, np.ndarray]:
        """A trial point with its coefficients clipped to their bounds, its merit and its defects."""
        trial = trial.copy()
        trial[-self.k:] = np.clip(trial[-self.k:], *self.theta_bounds)
        with np.errstate(over="ignore", invalid="ignore"):  # a trial that diverges is refused, not a warning
            r_t, g_t, _ = self.evaluate(trial, jacobians=False)
            merit_t = float(0.5 * r_t @ r_t + penalty * np.abs(g_t).sum())
        return trial, merit_t if math.isfinite(merit_t) else math.nan, g_t

    def solve(self, w0: np.ndarray, max_iter: int) -> dict:
        """Levenberg-Marquardt-damped constrained Gauss-Newton from ``w0``; a dict with w, cost, success, ..."""
        w = w0.copy()
        lo, hi = self.theta_bounds
        k = self.k
        out = {"w": w, "success": False, "iterations": 0, "cost": math.inf, "data_cost": math.inf,
               "prior_cost": math.inf, "message": ""}
        try:
            r, g, _, J, G = self.evaluate(w)
        except RuntimeError as exc:
            return {**out, "message": f"the model cannot be evaluated at the start ({exc})"}
        if not (np.all(np.isfinite(r)) and np.all(np.isfinite(g))):
            return {**out, "message": "the model diverges from this start"}
        penalty, mu, nu = 1.0, 1e-3, 2.0
        message = f"no convergence in {max_iter} iterations"
        success = False
        iterations = 0
        for iterations in range(1, max_iter + 1):  # noqa: B007 (the count is reported)
            step, multipliers, correction = self._bounded_step(w, r, g, J, G, mu)
            penalty = max(penalty, 2.0 * float(np.abs(multipliers).max(initial=0.0)))
            merit = 0.5 * r @ r + penalty * np.abs(g).sum()
            Jd = J @ step
            predicted = -(r @ Jd) - 0.5 * Jd @ Jd + penalty * np.abs(g).sum()
            tolerance = 1e-10 * (1.0 + merit)
            if predicted <= tolerance and np.abs(g).max() < 1e-8:
                if mu > 1e-3:  # damped: is the undamped step small too (a stationary point)?
                    plain, _, _ = self._bounded_step(w, r, g, J, G, 0.0)
                    Jp = J @ plain
                    predicted = -(r @ Jp) - 0.5 * Jp @ Jp
                if predicted <= tolerance:
                    success = True
                    message = ""
                    break
            trial, merit_t, g_t = self._try(w + step, penalty)
            gain = (merit - merit_t) / predicted if predicted > 0 and np.isfinite(merit_t) else -1.0
            if gain < 0.5 and np.isfinite(merit_t):
                # The defects are nonlinear: a full step can raise them to second order and the merit
                # refuses it (the Maratos effect). Correct them with the same KKT matrix and retry once.
                second, merit_s, _ = self._try(trial + correction(g_t), penalty)
                gain_s = (merit - merit_s) / predicted if predicted > 0 and np.isfinite(merit_s) else -1.0
                if gain_s > gain:
                    trial, gain = second, gain_s
            if gain > 1e-4:
                w = trial
                r, g, _, J, G = self.evaluate(w)
                mu *= max(1.0 / 3.0, 1.0 - (2.0 * gain - 1.0) ** 3)
                nu = 2.0
            else:
                mu *= nu
                nu *= 2.0
                if mu > 1e14:
                    message = "no step lowers the cost (a kink, a bound, or a model that diverges nearby)"
                    break
        data = r[:-k] if self.prior else r
        return {"w": w, "success": success, "iterations": iterations, "cost": float(0.5 * r @ r),
                "data_cost": float(0.5 * data @ data), "prior_cost": float(0.5 * (r @ r - data @ data)),
                "message": message}

    def analyse(self, solutions: list, thetas: np.ndarray, rel_tol: float, alpha: float, seconds: float,
                workers: int) -> Identification:
        """Statistics of the best local optimum, and how the others compare with it."""
        k, n = self.k, len(self.log)
        costs = np.array([s["cost"] for s in solutions])
        converged = [i for i, s in enumerate(solutions) if s["success"]]
        pool = converged or [i for i in range(len(solutions)) if np.isfinite(costs[i])]
        if not pool:
            raise AuvsymError(f"{self.log.source}: the model diverges from every start "
                              f"({solutions[0]['message']}); try a shorter --interval")
        best = min(pool, key=lambda i: costs[i])
        w = solutions[best]["w"]
        _, _, per_channel, J, G = self.evaluate(w)
        # The Schur complement of the KKT matrix on the coefficients is their information (unit noise),
        # the node states and continuity eliminated; the data part is it less the prior's.
        schur = self._kkt(J, G, self.free).schur
        prior_info = np.diag(1.0 / self.prior_std**2) if self.prior else np.zeros((k, k))
        data_info_unit = 0.5 * (schur + schur.T) - prior_info

        observed = self.observed[:, :n]
        rss = {name: float(np.sum(per_channel[c, :n][observed[c]] ** 2)) for c, name in enumerate(self.channels)}
        p_eff = int(self.free.sum()) - G.shape[0]  # free variables less continuity constraints
        dof = max(1.0, self.n_measurements - p_eff)
        variance_factor = sum(rss.values()) / dof
        data_info = data_info_unit / variance_factor
        posterior_info = data_info + prior_info
        cov_theta, unbounded = pseudo_covariance(posterior_info)
        theta = w[-k:]
        values = theta * self.scale
        std_theta = np.where(unbounded, np.inf, np.sqrt(np.clip(np.diag(cov_theta), 0.0, None)))
        std = std_theta * self.scale
        t = float(stats.t.ppf(0.975, dof))
        ci = np.column_stack([values - t * std, values + t * std])
        with np.errstate(invalid="ignore", divide="ignore"):
            correlation = cov_theta / np.outer(std_theta, std_theta)
        correlation[np.outer(unbounded, np.ones(k, bool)) | np.outer(np.ones(k, bool), unbounded)] = np.nan

        # Identifiability relative to each estimate's own size (the table's where the estimate is 0).
        reference = np.where(np.abs(values) > 1e-12 * self.scale, np.abs(values), self.scale)
        to_relative = self.scale / reference  # phi = theta * to_relative
        info_relative = data_info / np.outer(to_relative, to_relative)
        data_rel_std = marginal_std(info_relative)
        directions = information_directions(info_relative, rel_tol)
        eigenvalues = np.sort(np.clip(np.linalg.eigvalsh(0.5 * (info_relative + info_relative.T)), 0.0, None))[::-1]
        if self.prior:
            data_share = np.clip(1.0 - std_theta**2 * (1.0 / self.prior_std) ** 2, 0.0, 1.0)
            prior_theta = self.prior_values / self.scale
            z, data_phi, data_phi_std = prior_conflict(theta * to_relative, prior_theta * to_relative, info_relative,
                                                       prior_info / np.outer(to_relative, to_relative))
            data_values, data_std = data_phi * reference, data_phi_std * reference
        else:
            data_share = np.ones(k)
            z = data_values = data_std = np.full(k, np.nan)
        lo, hi = self.theta_bounds
        at_bound = np.isclose(theta, lo, rtol=1e-6, atol=1e-6) | np.isclose(theta, hi, rtol=1e-6, atol=1e-6)

        residuals, weighted, channel_dof, rms = {}, {}, {}, {}
        for c, name in enumerate(self.channels):
            used = observed[c]
            scaled = per_channel[c, :n][used]  # (fitted - measured) / sigma
            weighted[name] = scaled
            residuals[name] = (self.log.time[used], -scaled * self.noise[name])
            channel_dof[name] = used.sum() * dof / self.n_measurements
            rms[name] = float(np.sqrt(np.mean(scaled**2)) * self.noise[name]) if used.any() else 0.0
        gate = Gate.from_residuals(weighted, channel_dof, alpha)

        optima = tuple(Optimum(start * self.scale, s["w"][-k:] * self.scale, s["cost"], s["success"], s["iterations"],
                               s["message"]) for start, s in zip(thetas, solutions, strict=True))
        multistart = _compare_optima(solutions, best, converged, posterior_info, variance_factor, k, seconds, workers,
                                     optima)
        parameters = self.p0.copy()
        parameters[self.index] = values
        return Identification(
            names=self.names, values=values, prior_values=self.prior_values, std_errors=std, ci95=ci,
            correlation=correlation, data_relative_std=data_rel_std, singular_values=np.sqrt(eigenvalues),
            rank=sum(d.identified for d in directions), identifiable=data_rel_std <= rel_tol, directions=directions,
            at_bound=at_bound, residual_rms=rms, variance_factor=variance_factor, data_share=data_share,
            conflict=z, data_values=data_values, data_std=data_std, gate=gate, multistart=multistart,
            residuals=residuals, noise={c: self.noise[c] for c in self.channels}, model=self.model,
            vehicle=self.vehicle, parameters=parameters, rel_tol=rel_tol, iterations=solutions[best]["iterations"],
            success=solutions[best]["success"], solve_seconds=seconds, source=self.log.source, prior=self.prior,
            surfaced_at=self._surfaced_at())

    def _surfaced_at(self) -> float | None:
        depth = self.log.track.get("z")
        if depth is None:
            return None
        above = np.isfinite(depth) & (depth - self.vehicle["D"] / 2 < 0)
        return float(self.log.time[np.argmax(above)]) if above.any() else None


def _compare_optima(solutions, best, converged, information, variance_factor, k, seconds, workers,
                    optima) -> MultiStart:
    """Group the converged optima (distance in the best one's information metric) and rank them by cost."""
    def chi2_of(s):  # twice the cost, the data part in units of the estimated noise
        return 2.0 * (s["data_cost"] / variance_factor + s["prior_cost"])

    reference = chi2_of(solutions[best])
    representatives: list[int] = []
    for i in sorted(converged, key=lambda i: solutions[i]["cost"]):
        theta = solutions[i]["w"][-k:]
        same = [j for j in [best, *representatives]
                if (d := theta - solutions[j]["w"][-k:]) @ information @ d <= _SAME_OPTIMUM]
        if not same:
            representatives.append(i)
    return MultiStart(optima, best, tuple(representatives),
                      tuple(chi2_of(solutions[i]) - reference for i in representatives),
                      float(stats.chi2.ppf(0.95, k)), seconds, workers)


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


def _sensitivity_rollout(model: Model, index: tuple, steps: int, intervals: int) -> tuple[ca.Function, ca.Function]:
    """``(nodes, U, H, theta, p, scale) -> (states, sensitivities)`` over all intervals (the fitted
    coefficients ``p[index] = theta * scale``), and the same for the states alone, both compiled to C.

    One RK4 step with its forward sensitivities S' = A S + [0 | B] (A = d x'/d x, B = d x'/d theta)
    is generated and compiled once; ``mapaccum`` runs it along each interval and ``map`` over the
    intervals, so a whole evaluation is one call. The states-only rollout serves the trial points of
    the line search, which need no derivatives.
    """
    key = ("ident_sensitivity", index, steps, intervals)
    return model.memo(key, lambda: _build_sensitivity_rollout(model, index, steps, intervals))


def _build_sensitivity_rollout(model: Model, index, steps, intervals) -> tuple[ca.Function, ca.Function]:
    nx, k = len(model.state_names), len(index)
    x = ca.SX.sym("x", nx)
    S = ca.SX.sym("S", nx, nx + k)
    u = ca.SX.sym("u", len(model.input_names))
    h = ca.SX.sym("h")
    theta = ca.SX.sym("theta", k)
    p_fixed = ca.SX.sym("p", len(model.param_names))
    scale = ca.SX.sym("scale", k)
    p = ca.SX(p_fixed)
    for i, j in enumerate(index):
        p[j] = theta[i] * scale[i]
    # The model's shared RK4 step, as the SX expressions its C is generated from: the sensitivities need
    # d x_next / d (x, theta), which the compiled rollout does not give, so only this step is shared.
    x_next = Plant.of(model).step()(x, u, p, h)
    A, B = ca.jacobian(x_next, x), ca.jacobian(x_next, theta)
    S_next = ca.mtimes(A, S) + ca.horzcat(ca.SX(nx, nx), B)
    with_sensitivities, states_only = compile_functions(
        [ca.Function("sensitivity_step", [x, S, u, h, theta, p_fixed, scale], [x_next, S_next]),
         ca.Function("state_step", [x, u, h, theta, p_fixed, scale], [x_next])], description="compiling identification")
    nodes = ca.MX.sym("nodes", nx, intervals)
    U = ca.MX.sym("U", len(model.input_names), intervals * steps)
    H = ca.MX.sym("H", 1, intervals * steps)
    th = ca.MX.sym("theta", k)
    pm = ca.MX.sym("p", len(model.param_names))
    sc = ca.MX.sym("scale", k)
    thetas, ps = ca.repmat(th, 1, intervals * steps), ca.repmat(pm, 1, intervals * steps)
    scales = ca.repmat(sc, 1, intervals * steps)
    seed = ca.repmat(ca.horzcat(ca.MX.eye(nx), ca.MX(nx, k)), 1, intervals)
    interval = with_sensitivities.mapaccum("sensitivity_interval", steps, [0, 1], [0, 1])
    states, sens = interval.map(intervals)(nodes, seed, U, H, thetas, ps, scales)
    plain = states_only.mapaccum("state_interval", steps, [0], [0]).map(intervals)(nodes, U, H, thetas, ps, scales)
    return (ca.Function("sensitivity_rollout", [nodes, U, H, th, pm, sc], [states, sens]),
            ca.Function("state_rollout", [nodes, U, H, th, pm, sc], [plain]))
