"""Fit the propeller and cross-tunnel-thruster force laws to thrust-stand data.

The laws are the table's (seed sec. 2.7, :mod:`auvsym.equations.actuators`), one coefficient per
branch, linear in the coefficients:

* ``propeller``: ``F = c_prop n|n|``;
* ``ctt_vertical``: ``F = k_down n^2`` for n > 0 and ``F = -k_up n^2`` for n < 0;
* ``ctt_horizontal``: ``F = k_hctt n|n|`` (both directions required).

What a stand gives besides the law is fitted with it, so that it cannot bias the law:

* **An offset** ``F0`` (a load cell that does not read zero at rest), on by default and reported;
  every row is used, the rows at n = 0 included (they carry the offset and the noise).
* **A noise model** ``sigma_i^2 = sigma_abs^2 + (sigma_rel F_i)^2`` (absolute plus relative to the
  force), given by the user or estimated together with the law by iterated weighted least squares:
  the weights use the fitted force, not the measured one (which would bias them), and the two noise
  levels come from a regression of the squared residuals (Carroll & Ruppert 1988, *Transformation and
  Weighting in Regression*, ch. 2-3). Standard errors are scaled by the variance factor and intervals
  use Student's t with the residual degrees of freedom (less one when the relative part is estimated).
* **A lack-of-fit F-test** between the symmetric law (one coefficient for both directions) and the
  asymmetric one (one per direction), nested, with the same weights:
  ``F = (RSS_sym - RSS_asym) / (RSS_asym / (n - p_asym))`` on (1, n - p_asym) degrees of freedom. A
  symmetric law that the asymmetric one beats at the test level is a lack of fit: the fit fails its
  checks. With a stated noise model the variance factor is also tested against its chi-square range.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike
from scipy import optimize, stats

from ..confidence import CONFIDENCE_LEVELS, grade_for
from ..errors import AuvsymError
from ..io import atomic_write_bytes
from ..sim.commands import bounded_lines, finite_number
from .diagnostics import variance_range
from .options import LAWS, _Branch
from .variant import FittedEntry

__all__ = ["LAWS", "ThrustStandError", "BranchFit", "Offset", "LackOfFit", "ThrustFit", "read_thrust_csv",
           "fit_thrust", "fit_thrust_file", "MAX_THRUST_BYTES"]

#: Minimum number of rows per branch.
MIN_POINTS = 3
#: Largest thrust-stand file read [bytes].
MAX_THRUST_BYTES = 16 * 2**20
#: Rows needed beyond the law's coefficients before the relative part of the noise is estimated.
_NOISE_MODEL_ROWS = 8

#: Laws whose stand data must contain both directions.
_BOTH_DIRECTIONS = ("ctt_vertical", "ctt_horizontal")
_ASYMMETRIC = (_Branch("k_pos", "positive", 1.0), _Branch("k_neg", "negative", -1.0))
_SYMMETRIC = (_Branch("k", "both", 1.0),)


class ThrustStandError(AuvsymError, ValueError):
    """Thrust-stand data are malformed or do not fit the chosen law (names file, row or column)."""


@dataclass(frozen=True)
class BranchFit:
    """Weighted least-squares estimate of one coefficient.

    Attributes
    ----------
    key : str
        Table key (``c_prop``, ``k_down``, ``k_up``, ``k_hctt``).
    value : float
        Estimate [N/RPM^2].
    std_error : float
        Standard error [N/RPM^2].
    ci95 : tuple of float
        95 % confidence interval (Student t, the fit's residual degrees of freedom) [N/RPM^2].
    points : int
        Rows on the branch (n != 0 on its side).
    rms_residual : float
        Root-mean-square force residual on the branch [N].
    """

    key: str
    value: float
    std_error: float
    ci95: tuple[float, float]
    points: int
    rms_residual: float

    @property
    def half_width(self) -> float:
        """Half the width of the 95 % confidence interval [N/RPM^2]."""
        return 0.5 * (self.ci95[1] - self.ci95[0])

    @property
    def confidence(self) -> str:
        """Grade of the relative standard error (:func:`auvsym.confidence.grade_for`)."""
        return grade_for(self.std_error / abs(self.value)) if self.value else "placeholder"


@dataclass(frozen=True)
class Offset:
    """The stand's reading at zero thrust, fitted with the law.

    Attributes
    ----------
    value, std_error : float
        [N].
    ci95 : tuple of float
        [N].
    """

    value: float
    std_error: float
    ci95: tuple[float, float]

    @property
    def significant(self) -> bool:
        """True when the 95 % interval excludes zero."""
        return not self.ci95[0] <= 0.0 <= self.ci95[1]


@dataclass(frozen=True)
class LackOfFit:
    """Nested F-test of the symmetric law against the asymmetric one.

    Attributes
    ----------
    f : float
        F statistic on (1, ``dof``) degrees of freedom.
    dof : int
        Residual degrees of freedom of the asymmetric law.
    p_value : float
    alpha : float
        Test level.
    ratio : float
        Asymmetric fit: positive-direction over negative-direction coefficient.
    """

    f: float
    dof: int
    p_value: float
    alpha: float
    ratio: float

    @property
    def asymmetric(self) -> bool:
        """True when the data reject the symmetric law at level :attr:`alpha`."""
        return self.p_value < self.alpha

    def describe(self) -> str:
        """One phrase with F, p and the direction ratio.

        Returns
        -------
        str
        """
        return (f"symmetric vs asymmetric law: F(1, {self.dof}) = {self.f:.3g}, p = {self.p_value:.2g}, "
                f"k(n>0)/k(n<0) = {self.ratio:.3g}")


@dataclass(frozen=True)
class ThrustFit:
    """A fitted force law with its data and checks.

    Attributes
    ----------
    law : str
        One of :data:`LAWS`.
    rpm, force : ndarray, shape (n,)
        The stand data [RPM, N], every row.
    branches : tuple of BranchFit
    offset : Offset or None
        The fitted zero reading (None when fitted without one).
    noise : tuple of float
        ``(sigma_abs [N], sigma_rel [-])`` of the noise model.
    noise_estimated : bool
        The noise model was estimated from the data (else given).
    variance_factor : float
        Weighted residual sum of squares over its degrees of freedom.
    dof : int
        Residual degrees of freedom.
    lack_of_fit : LackOfFit or None
        Symmetric vs asymmetric test (None when a direction has fewer than 2 rows).
    alpha : float
        Level of the checks.
    source : str
        Data file name.
    """

    law: str
    rpm: np.ndarray
    force: np.ndarray
    branches: tuple[BranchFit, ...]
    offset: Offset | None = None
    noise: tuple[float, float] = (1.0, 0.0)
    noise_estimated: bool = True
    variance_factor: float = 1.0
    dof: int = 1
    lack_of_fit: LackOfFit | None = None
    alpha: float = 0.01
    source: str = "<memory>"
    values: dict = field(init=False, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "values", {b.key: b.value for b in self.branches})

    def predict(self, rpm: ArrayLike) -> np.ndarray:
        """Force of the fitted law at given thruster speeds (without the stand's offset).

        Parameters
        ----------
        rpm : array_like
            Thruster speed [RPM], any shape.

        Returns
        -------
        ndarray, same shape as ``rpm``
            Force [N], positive along the law's positive axis.
        """
        n = np.asarray(rpm, dtype=float)
        out = np.zeros_like(n)
        for spec in LAWS[self.law]:
            mask = _mask(n, spec.direction)
            out[mask] = self.values[spec.key] * _regressor(n[mask], spec)
        return out

    @property
    def residuals(self) -> np.ndarray:
        """Measured minus fitted force (law plus offset) [N], shape (n,)."""
        return self.force - self.predict(self.rpm) - (self.offset.value if self.offset else 0.0)

    def problems(self) -> list[str]:
        """Reasons not to trust the fit: lack of fit, or residuals outside the stated noise.

        Returns
        -------
        list of str
            Empty when the fit passed its checks.
        """
        out = []
        symmetric = all(b.direction == "both" for b in LAWS[self.law])
        if symmetric and self.lack_of_fit is not None and self.lack_of_fit.asymmetric:
            out.append(f"lack of fit: the data are asymmetric ({self.lack_of_fit.describe()}); the {self.law} law "
                       "has one coefficient for both directions")
        if not self.noise_estimated:
            low, high = variance_range(self.dof, self.alpha)
            if not low <= self.variance_factor <= high:
                out.append(f"residuals are {math.sqrt(self.variance_factor):.3g}x the stated noise (variance factor "
                           f"{self.variance_factor:.3g} outside [{low:.3g}, {high:.3g}])")
        return out

    def _grade(self, branch: BranchFit) -> str:
        """Grade written: from the relative standard error, one grade less when the fit failed a check."""
        if not self.problems():
            return branch.confidence
        order = [g for g in CONFIDENCE_LEVELS if g != "estimate"]
        return order[min(order.index(branch.confidence) + 1, len(order) - 1)]

    def checks_summary(self) -> str:
        """One line for a written file: offset, noise model, variance factor, lack-of-fit test, verdict.

        Returns
        -------
        str
        """
        parts = [f"offset {self.offset.value:+.3g} +- {self.offset.std_error:.2g} N" if self.offset else "no offset",
                 f"noise {'estimated' if self.noise_estimated else 'given'}: {self.noise[0]:.3g} N + "
                 f"{self.noise[1]:.2%} of force", f"variance factor {self.variance_factor:.3g} ({self.dof} dof)",
                 self.lack_of_fit.describe() if self.lack_of_fit else "symmetry not testable (one direction)"]
        problems = self.problems()
        verdict = "passed its checks" if not problems else "FAILED: " + "; ".join(problems)
        return "; ".join(parts) + f"; {verdict}"

    def entries(self) -> list[FittedEntry]:
        """The fitted coefficients as table entries (source = data file, grade from the standard error).

        Returns
        -------
        list of FittedEntry
            One per branch, value [N/RPM^2]; graded one lower when the fit failed a check.
        """
        out = []
        for b in self.branches:
            note = (f"95% CI [{b.ci95[0]:.4g}, {b.ci95[1]:.4g}] N/RPM^2 (t, {self.dof} dof); "
                    f"RMS residual {b.rms_residual:.3g} N over {b.points} points; {self.checks_summary()}")
            out.append(FittedEntry(b.key, b.value, f"thrust-stand fit of {Path(self.source).name} "
                                   f"(auvsym fit-thrust, law {self.law})", self._grade(b), note))
        return out

    def summary(self) -> str:
        """A short text table of the estimates and the checks.

        Returns
        -------
        str
            The law and data file, one line per branch (estimate, CI, residual, grade), the offset,
            the noise model, the lack-of-fit test and the verdict.
        """
        lines = [f"law {self.law} from {self.source} ({len(self.rpm)} rows, {int(np.sum(self.rpm == 0))} at n = 0)"]
        for b in self.branches:
            lines.append(f"  {b.key:7s} = {b.value:.5g} N/RPM^2  +- {b.half_width:.3g} (95% CI)  "
                         f"se {b.std_error:.3g}  rms {b.rms_residual:.3g} N  n = {b.points}  -> {self._grade(b)}")
        if self.offset:
            lines.append(f"  offset  = {self.offset.value:+.4g} N  95% CI [{self.offset.ci95[0]:.3g}, "
                         f"{self.offset.ci95[1]:.3g}]"
                         + ("  (the stand does not read zero at rest: removed from the law)"
                            if self.offset.significant else "  (not significant)"))
        lines.append(f"  noise model ({'estimated' if self.noise_estimated else 'given'}): sigma = "
                     f"{self.noise[0]:.3g} N + {self.noise[1]:.2%} of the force; variance factor "
                     f"{self.variance_factor:.3g} ({self.dof} dof)")
        lines.append("  " + (self.lack_of_fit.describe() if self.lack_of_fit
                             else "symmetry not testable (fewer than 2 rows in a direction)"))
        problems = self.problems()
        lines.append("  verdict: " + ("passed its checks" if not problems else "WARNING: " + "; ".join(problems)))
        return "\n".join(lines)

    def plot(self, path: str | Path) -> Path:
        """Save a data-vs-fit plot with residuals.

        Parameters
        ----------
        path : str or Path
            Image file; the suffix picks the format (PNG or any Matplotlib format).

        Returns
        -------
        Path
            The file written.
        """
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        grid = np.linspace(min(self.rpm.min(), 0.0), max(self.rpm.max(), 0.0), 400)
        offset = self.offset.value if self.offset else 0.0
        fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(7, 6), height_ratios=(3, 1))
        top.plot(self.rpm, self.force, "o", ms=4, label="stand data")
        label = "fit: " + ", ".join(f"{b.key} = {b.value:.4g}" for b in self.branches)
        if self.offset:
            label += f", offset {offset:+.3g} N"
        top.plot(grid, self.predict(grid) + offset, "-", label=label)
        top.set_ylabel("force [N]")
        top.set_title(f"{self.law} law, {Path(self.source).name}")
        top.legend()
        top.grid(True)
        bottom.plot(self.rpm, self.residuals, "o", ms=3)
        bottom.axhline(0.0, color="k", lw=0.8)
        bottom.set_xlabel("speed [RPM]")
        bottom.set_ylabel("residual [N]")
        bottom.grid(True)
        buffer = io.BytesIO()
        fig.savefig(buffer, format=Path(path).suffix.lstrip(".") or "png", dpi=100)
        plt.close(fig)
        return atomic_write_bytes(path, buffer.getvalue())


def _mask(n: np.ndarray, direction: str) -> np.ndarray:
    return {"positive": n > 0, "negative": n < 0, "both": n != 0}[direction]


def _regressor(n: np.ndarray, spec: _Branch) -> np.ndarray:
    return spec.sign * (n * np.abs(n) if spec.direction == "both" else n**2)


def _design(n: np.ndarray, branches, offset: bool) -> np.ndarray:
    """Columns: each branch's regressor (zero off its branch), then a column of ones for the offset."""
    columns = [np.where(_mask(n, b.direction), _regressor(n, b), 0.0) for b in branches]
    if offset:
        columns.append(np.ones_like(n))
    return np.column_stack(columns)


def _wls(X: np.ndarray, y: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Weighted least squares: coefficients and the unit-noise covariance (X'WX)^-1 (scipy lstsq, scaled columns)."""
    root = np.sqrt(weights)[:, None]
    scale = np.linalg.norm(X * root, axis=0)
    scale[scale == 0] = 1.0
    A = X * root / scale
    beta, *_ = np.linalg.lstsq(A, y * root[:, 0], rcond=None)
    _, s, vt = np.linalg.svd(A, full_matrices=False)
    covariance = (vt.T / s**2) @ vt
    return beta / scale, covariance / np.outer(scale, scale)


def _noise_weights(fitted: np.ndarray, noise: tuple[float, float]) -> np.ndarray:
    return 1.0 / (noise[0] ** 2 + (noise[1] * fitted) ** 2)


def _variance_function(fitted: np.ndarray, residual: np.ndarray) -> tuple[float, float]:
    """``(sigma_abs, sigma_rel)`` from squared residuals: E[r^2] = sigma_abs^2 + sigma_rel^2 F^2.

    Weighted non-negative least squares of r^2 on [1, F^2] with weights 1 / variance^2 (Var(r^2) =
    2 variance^2 for Gaussian noise), iterated: the squared-residual regression of Carroll & Ruppert
    (1988, sec. 3.2), which has the efficiency of maximum likelihood without its unbounded likelihood
    when sigma_abs -> 0. sigma_abs is kept above 1e-3 of the RMS residual.
    """
    design = np.column_stack([np.ones_like(fitted), fitted**2])
    target = residual**2
    floor = 1e-6 * float(target.mean()) or 1e-300
    weights = np.ones_like(target)
    coefficients = np.array([target.mean(), 0.0])
    for _ in range(8):
        root = np.sqrt(weights)
        new = optimize.nnls(design * root[:, None], target * root)[0]
        new[0] = max(new[0], floor)
        weights = 1.0 / np.maximum(design @ new, floor) ** 2
        if np.allclose(new, coefficients, rtol=1e-6, atol=0):
            break
        coefficients = new
    return math.sqrt(new[0]), math.sqrt(new[1])


def _estimate_noise(X, y, relative: bool) -> tuple[np.ndarray, np.ndarray, tuple[float, float]]:
    """Coefficients and the noise model, iteratively reweighted on the fitted force (never the measured one)."""
    beta, _ = _wls(X, y, np.ones_like(y))
    noise = (float(np.std(y - X @ beta)) or 1e-9, 0.0)
    for _ in range(50):
        fitted = X @ beta
        residual = y - fitted
        noise = _variance_function(fitted, residual) if relative else (
            float(np.sqrt(np.mean(residual**2))) or noise[0], 0.0)
        beta_new, _ = _wls(X, y, _noise_weights(fitted, noise))
        change = np.max(np.abs(beta_new - beta) / np.maximum(np.abs(beta_new), 1e-300))
        beta = beta_new
        if change < 1e-9:
            break
    return beta, _noise_weights(X @ beta, noise), noise


def _lack_of_fit(n, y, weights, offset: bool, alpha: float) -> LackOfFit | None:
    """Nested weighted F-test: one coefficient for both directions against one per direction."""
    if np.sum(n > 0) < 2 or np.sum(n < 0) < 2:
        return None
    X_asym, X_sym = _design(n, _ASYMMETRIC, offset), _design(n, _SYMMETRIC, offset)
    beta_asym, _ = _wls(X_asym, y, weights)
    beta_sym, _ = _wls(X_sym, y, weights)
    rss_asym = float(weights @ (y - X_asym @ beta_asym) ** 2)
    rss_sym = float(weights @ (y - X_sym @ beta_sym) ** 2)
    dof = n.size - X_asym.shape[1]
    if dof < 1 or rss_asym <= 0:
        return None
    f = max(0.0, (rss_sym - rss_asym) / (rss_asym / dof))
    ratio = beta_asym[0] / beta_asym[1] if beta_asym[1] else math.inf
    return LackOfFit(f, dof, float(stats.f.sf(f, 1, dof)), alpha, float(ratio))


def read_thrust_csv(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read a thrust-stand CSV with a header row and columns ``rpm`` [RPM] and ``force`` [N].

    The rows may come in any RPM order (a stand may sweep up, down or at random). An optional ``time``
    column [s] (a logged sweep) must be strictly increasing. Other columns are ignored. Rows are
    numbered as in the file (header = row 1).

    Parameters
    ----------
    path : str or Path
        The CSV file (UTF-8).

    Returns
    -------
    rpm, force : ndarray, shape (n,)
        Thruster speed [RPM] and measured force [N], in file order.

    Raises
    ------
    ThrustStandError
        Missing column, a non-numeric or non-finite value (naming row and column), a ``time`` that
        does not increase, no data rows, a file that is not UTF-8 text or larger than
        :data:`MAX_THRUST_BYTES`.
    """
    path = Path(path)
    if not path.is_file():
        raise ThrustStandError(f"{path}: no such file")
    if path.stat().st_size > MAX_THRUST_BYTES:
        raise ThrustStandError(f"{path}: the file has {path.stat().st_size} bytes; a thrust-stand file may have at "
                               f"most {MAX_THRUST_BYTES}")
    try:
        with path.open("rb") as handle:
            rows = list(csv.reader(bounded_lines(handle, str(path), MAX_THRUST_BYTES, error=ThrustStandError)))
    except csv.Error as exc:
        raise ThrustStandError(f"{path}: not a CSV text file ({type(exc).__name__})") from None
    if not rows:
        raise ThrustStandError(f"{path}: empty file (expected a header row with rpm, force)")
    header = [name.strip() for name in rows[0]]
    for name in ("rpm", "force"):
        if name not in header:
            raise ThrustStandError(f"{path}: missing column {name!r} (header: {', '.join(header)}); "
                                   "need rpm [RPM] and force [N]")
    columns = {name: header.index(name) for name in ("rpm", "force", "time") if name in header}
    data = {name: [] for name in columns}
    numbers = []
    for number, row in enumerate(rows[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue
        numbers.append(number)
        for name, j in columns.items():
            text = row[j].strip() if j < len(row) else ""
            data[name].append(finite_number(text, f"{path}: row {number}, column {name!r}", ThrustStandError))
    if not data["rpm"]:
        raise ThrustStandError(f"{path}: no data rows")
    if "time" in data:
        steps = np.diff(data["time"])
        if np.any(steps <= 0):
            bad = int(np.argmax(steps <= 0)) + 1  # the first data row whose time does not increase
            raise ThrustStandError(f"{path}: row {numbers[bad]}, column 'time': {data['time'][bad]:g} s is not after "
                                   f"{data['time'][bad - 1]:g} s (time must be strictly increasing)")
    return np.array(data["rpm"]), np.array(data["force"])


def fit_thrust(rpm: ArrayLike, force: ArrayLike, law: str, source: str = "<memory>", *, offset: bool = True,
               noise: tuple[float, float] | None = None, alpha: float = 0.01) -> ThrustFit:
    """Fit one of :data:`LAWS` by weighted least squares, with an offset and a noise model.

    Parameters
    ----------
    rpm : array_like, shape (n,)
        Thruster speed [RPM]; any order (a stand may sweep up and down); rows at 0 are used.
    force : array_like, shape (n,)
        Measured force [N], positive along the law's positive axis (+x propeller, +z VCTT, +y HCTT).
    law : {"propeller", "ctt_vertical", "ctt_horizontal"}
        The force law (see the module docstring).
    source : str
        Data file name, written into the fitted entries.
    offset : bool
        Fit the stand's zero reading with the law (default on; reported).
    noise : (float, float), optional
        ``(sigma_abs [N], sigma_rel [-])`` of the noise model ``sigma^2 = sigma_abs^2 + (sigma_rel F)^2``;
        default: estimated from the residuals (the relative part only with at least 8 rows more
        than coefficients, else a constant noise).
    alpha : float
        Level of the lack-of-fit and variance-factor tests.

    Returns
    -------
    ThrustFit

    Raises
    ------
    ThrustStandError
        Unknown law, NaN values (naming the row), one direction missing for a CTT law, fewer than
        :data:`MIN_POINTS` points on a branch, a noise model that is not positive, or a fitted
        coefficient <= 0 (wrong sign convention).
    """
    if law not in LAWS:
        raise ThrustStandError(f"unknown law {law!r}; laws: {', '.join(LAWS)}")
    n, f = np.asarray(rpm, dtype=float).ravel(), np.asarray(force, dtype=float).ravel()
    if n.shape != f.shape:
        raise ThrustStandError(f"{source}: rpm has {n.size} values, force {f.size}")
    bad = ~(np.isfinite(n) & np.isfinite(f))
    if bad.any():
        raise ThrustStandError(f"{source}: data row {int(np.argmax(bad)) + 1} is not finite "
                               f"(rpm {n[bad][0]}, force {f[bad][0]})")
    if law in _BOTH_DIRECTIONS:
        for direction, mask in (("positive", n > 0), ("negative", n < 0)):
            if not mask.any():
                raise ThrustStandError(f"{source}: law {law} needs both directions; no rows with {direction} rpm")
    branches = LAWS[law]
    for spec in branches:
        points = int(_mask(n, spec.direction).sum())
        where = {"positive": "rpm > 0", "negative": "rpm < 0", "both": "rpm != 0"}[spec.direction]
        if points < MIN_POINTS:
            raise ThrustStandError(f"{source}: {spec.key} needs at least {MIN_POINTS} rows with {where}, got {points}")
    X = _design(n, branches, offset)
    dof = n.size - X.shape[1]
    if dof < 1:
        raise ThrustStandError(f"{source}: {n.size} rows cannot fit {X.shape[1]} coefficients and a noise level")
    if noise is None:
        relative = dof >= _NOISE_MODEL_ROWS
        beta, weights, noise_model = _estimate_noise(X, f, relative)
        dof -= int(relative)  # the relative noise level is one more estimated number
        estimated = True
    else:
        noise_model = (float(noise[0]), float(noise[1]))
        if not (noise_model[0] > 0 and noise_model[1] >= 0 and all(map(math.isfinite, noise_model))):
            raise ThrustStandError(f"{source}: noise model {noise_model} must have sigma_abs > 0 and sigma_rel >= 0")
        beta, _ = _wls(X, f, np.ones_like(f))
        for _ in range(20):  # the weights follow the fitted force
            weights = _noise_weights(X @ beta, noise_model)
            beta_new, _ = _wls(X, f, weights)
            if np.allclose(beta_new, beta, rtol=1e-10, atol=0):
                beta = beta_new
                break
            beta = beta_new
        estimated = False
    weights = _noise_weights(X @ beta, noise_model)
    beta, unit_cov = _wls(X, f, weights)
    residual = f - X @ beta
    variance_factor = float(weights @ residual**2) / dof
    cov = unit_cov * variance_factor
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    t = float(stats.t.ppf(0.975, dof))
    out = []
    for i, spec in enumerate(branches):
        where = {"positive": "rpm > 0", "negative": "rpm < 0", "both": "rpm != 0"}[spec.direction]
        if beta[i] <= 0:
            raise ThrustStandError(f"{source}: fitted {spec.key} = {beta[i]:.4g} <= 0 on the rows with {where}: "
                                   f"the force sign does not match the law (see the law's axis convention)")
        mask = _mask(n, spec.direction)
        out.append(BranchFit(spec.key, float(beta[i]), float(se[i]), (beta[i] - t * se[i], beta[i] + t * se[i]),
                             int(mask.sum()), float(np.sqrt(np.mean(residual[mask] ** 2)))))
    fitted_offset = None
    if offset:
        b, s = float(beta[-1]), float(se[-1])
        fitted_offset = Offset(b, s, (b - t * s, b + t * s))
    return ThrustFit(law, n, f, tuple(out), fitted_offset, noise_model, estimated, variance_factor, dof,
                     _lack_of_fit(n, f, weights, offset, alpha), alpha, source)


def fit_thrust_file(path: str | Path, law: str, *, offset: bool = True, noise: tuple[float, float] | None = None,
                    alpha: float = 0.01) -> ThrustFit:
    """:func:`read_thrust_csv` then :func:`fit_thrust` (errors name the file).

    Parameters
    ----------
    path : str or Path
        Thrust-stand CSV with columns ``rpm`` [RPM] and ``force`` [N].
    law : {"propeller", "ctt_vertical", "ctt_horizontal"}
        The force law to fit.
    offset : bool
        Fit the stand's zero reading (see :func:`fit_thrust`).
    noise : (float, float), optional
        ``(sigma_abs [N], sigma_rel [-])``; default estimated.
    alpha : float
        Level of the checks.

    Returns
    -------
    ThrustFit

    Raises
    ------
    ThrustStandError
        Unreadable or invalid data, or a failed fit (see :func:`read_thrust_csv`, :func:`fit_thrust`).
    """
    rpm, force = read_thrust_csv(path)
    return fit_thrust(rpm, force, law, source=str(path), offset=offset, noise=noise, alpha=alpha)
