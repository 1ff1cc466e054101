"""Fit the propeller and cross-tunnel-thruster force laws to thrust-stand data.

The laws are the table's (seed sec. 2.7, :mod:`auvsym.equations.actuators`), one coefficient per
branch, so each branch is a one-regressor linear least-squares problem ``F = k phi(n)``:

* ``propeller``: ``F = c_prop n|n|`` (all rows);
* ``ctt_vertical``: ``F = k_down n^2`` for n > 0 and ``F = -k_up n^2`` for n < 0, fitted separately;
* ``ctt_horizontal``: ``F = k_hctt n|n|`` (all rows; both directions required).

Rows with n = 0 carry no information on k and are not used. Confidence intervals use Student's t
with (points - 1) degrees of freedom.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike
from scipy import stats

from ..errors import AuvsymError
from ..io import atomic_write_bytes
from .variant import FittedEntry, confidence_from_ci

__all__ = ["LAWS", "ThrustStandError", "BranchFit", "ThrustFit", "read_thrust_csv", "fit_thrust", "fit_thrust_file"]

#: Minimum number of points per branch (two degrees of freedom for the residual variance).
MIN_POINTS = 3


@dataclass(frozen=True)
class _Branch:
    key: str
    direction: str  # "positive", "negative" or "both"
    sign: float  # F = sign * k * n^2 on the branch (n|n| for "both")


LAWS: dict[str, tuple[_Branch, ...]] = {
    "propeller": (_Branch("c_prop", "both", 1.0),),
    "ctt_vertical": (_Branch("k_down", "positive", 1.0), _Branch("k_up", "negative", -1.0)),
    "ctt_horizontal": (_Branch("k_hctt", "both", 1.0),),
}
#: Laws whose stand data must contain both directions.
_BOTH_DIRECTIONS = ("ctt_vertical", "ctt_horizontal")


class ThrustStandError(AuvsymError, ValueError):
    """Thrust-stand data are malformed or do not fit the chosen law (names file, row or column)."""


@dataclass(frozen=True)
class BranchFit:
    """Least-squares estimate of one coefficient.

    Attributes
    ----------
    key : str
        Table key (``c_prop``, ``k_down``, ``k_up``, ``k_hctt``).
    value : float
        Estimate [N/RPM^2].
    std_error : float
        Standard error [N/RPM^2].
    ci95 : tuple of float
        95 % confidence interval (t-distribution, points - 1 degrees of freedom) [N/RPM^2].
    points : int
        Rows used.
    rms_residual : float
        Root-mean-square force residual [N].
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
        """Table confidence level from the relative half-width (:func:`confidence_from_ci`)."""
        return confidence_from_ci(self.value, self.half_width)


@dataclass(frozen=True)
class ThrustFit:
    """A fitted force law with its data.

    Attributes
    ----------
    law : str
        One of :data:`LAWS`.
    rpm, force : ndarray, shape (n,)
        The stand data [RPM, N].
    branches : tuple of BranchFit
    source : str
        Data file name.
    """

    law: str
    rpm: np.ndarray
    force: np.ndarray
    branches: tuple[BranchFit, ...]
    source: str = "<memory>"
    values: dict = field(init=False, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "values", {b.key: b.value for b in self.branches})

    def predict(self, rpm: ArrayLike) -> np.ndarray:
        """Force of the fitted law at given thruster speeds.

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
        """Measured minus fitted force [N], shape (n,)."""
        return self.force - self.predict(self.rpm)

    def entries(self) -> list[FittedEntry]:
        """The fitted coefficients as table entries (source = data file, confidence from the CI).

        Returns
        -------
        list of FittedEntry
            One per branch, value [N/RPM^2].
        """
        out = []
        for b in self.branches:
            note = (f"95% CI [{b.ci95[0]:.4g}, {b.ci95[1]:.4g}] N/RPM^2 (t, {b.points - 1} dof); "
                    f"RMS residual {b.rms_residual:.3g} N over {b.points} points")
            out.append(FittedEntry(b.key, b.value, f"thrust-stand fit of {Path(self.source).name} "
                                   f"(auvsym fit-thrust, law {self.law})", b.confidence, note))
        return out

    def summary(self) -> str:
        """A short text table of the estimates.

        Returns
        -------
        str
            The law and data file, then one line per branch (estimate, CI, residual, confidence).
        """
        lines = [f"law {self.law} from {self.source} ({len(self.rpm)} rows)"]
        for b in self.branches:
            lines.append(f"  {b.key:7s} = {b.value:.5g} N/RPM^2  +- {b.half_width:.3g} (95% CI)  "
                         f"se {b.std_error:.3g}  rms {b.rms_residual:.3g} N  n = {b.points}  -> {b.confidence}")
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
        fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(7, 6), height_ratios=(3, 1))
        top.plot(self.rpm, self.force, "o", ms=4, label="stand data")
        label = "fit: " + ", ".join(f"{b.key} = {b.value:.4g}" for b in self.branches)
        top.plot(grid, self.predict(grid), "-", label=label)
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
        does not increase, no data rows, a file that is not UTF-8 text.
    """
    path = Path(path)
    if not path.is_file():
        raise ThrustStandError(f"{path}: no such file")
    try:
        with path.open(newline="", encoding="utf-8") as handle:
            rows = list(csv.reader(handle))
    except (UnicodeDecodeError, csv.Error) as exc:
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
            text = row[j] if j < len(row) else ""
            try:
                value = float(text)
            except ValueError:
                raise ThrustStandError(f"{path}: row {number}, column {name!r}: not a number ({text!r})") from None
            if not math.isfinite(value):
                raise ThrustStandError(f"{path}: row {number}, column {name!r}: not finite ({text!r})")
            data[name].append(value)
    if not data["rpm"]:
        raise ThrustStandError(f"{path}: no data rows")
    if "time" in data:
        steps = np.diff(data["time"])
        if np.any(steps <= 0):
            bad = int(np.argmax(steps <= 0)) + 1  # the first data row whose time does not increase
            raise ThrustStandError(f"{path}: row {numbers[bad]}, column 'time': {data['time'][bad]:g} s is not after "
                                   f"{data['time'][bad - 1]:g} s (time must be strictly increasing)")
    return np.array(data["rpm"]), np.array(data["force"])


def fit_thrust(rpm: ArrayLike, force: ArrayLike, law: str, source: str = "<memory>") -> ThrustFit:
    """Fit one of :data:`LAWS` by linear least squares, branch by branch.

    Parameters
    ----------
    rpm : array_like, shape (n,)
        Thruster speed [RPM]; any order (a stand may sweep up and down).
    force : array_like, shape (n,)
        Measured force [N], positive along the law's positive axis (+x propeller, +z VCTT, +y HCTT).
    law : {"propeller", "ctt_vertical", "ctt_horizontal"}
        The force law (see the module docstring).
    source : str
        Data file name, written into the fitted entries.

    Returns
    -------
    ThrustFit

    Raises
    ------
    ThrustStandError
        Unknown law, NaN values (naming the row), one direction missing for a CTT law, fewer than
        :data:`MIN_POINTS` points on a branch, or a fitted coefficient <= 0 (wrong sign convention).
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
    branches = []
    for spec in LAWS[law]:
        mask = _mask(n, spec.direction)
        points = int(mask.sum())
        where = {"positive": "rpm > 0", "negative": "rpm < 0", "both": "rpm != 0"}[spec.direction]
        if points < MIN_POINTS:
            raise ThrustStandError(f"{source}: {spec.key} needs at least {MIN_POINTS} rows with {where}, got {points}")
        phi, y = _regressor(n[mask], spec), f[mask]
        gram = float(phi @ phi)
        value = float(phi @ y) / gram
        if value <= 0:
            raise ThrustStandError(f"{source}: fitted {spec.key} = {value:.4g} <= 0 on the rows with {where}: "
                                   f"the force sign does not match the law (see the law's axis convention)")
        residual = y - value * phi
        dof = points - 1
        std_error = math.sqrt(float(residual @ residual) / dof / gram)
        t = float(stats.t.ppf(0.975, dof))
        branches.append(BranchFit(spec.key, value, std_error, (value - t * std_error, value + t * std_error),
                                  points, math.sqrt(float(residual @ residual) / points)))
    return ThrustFit(law, n, f, tuple(branches), source)


def fit_thrust_file(path: str | Path, law: str) -> ThrustFit:
    """:func:`read_thrust_csv` then :func:`fit_thrust` (errors name the file).

    Parameters
    ----------
    path : str or Path
        Thrust-stand CSV with columns ``rpm`` [RPM] and ``force`` [N].
    law : {"propeller", "ctt_vertical", "ctt_horizontal"}
        The force law to fit.

    Returns
    -------
    ThrustFit

    Raises
    ------
    ThrustStandError
        Unreadable or invalid data, or a failed fit (see :func:`read_thrust_csv`, :func:`fit_thrust`).
    """
    rpm, force = read_thrust_csv(path)
    return fit_thrust(rpm, force, law, source=str(path))
