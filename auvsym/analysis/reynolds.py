"""Reynolds number over the speed range and where the constant-drag assumption holds (seed secs. 2.5, 9.1-9.2).

The seed computes ``Re = rho U D / mu`` (eq. 2.19 = eq. 9.1) with the hull diameter ``D`` -- the smallest
length a body plane offers, so the most conservative (lowest) Reynolds number -- and classifies it with
Table 2.5 (= Table 9.1). Above ``Re_crit`` (about 40,000, sec. 9.1) the flow is turbulent enough to treat
the drag coefficient ``C_d`` (hence ``X_u|u|``, eq. 2.18) as constant. Sec. 9.2 condenses this into a
rule of thumb, ``U_crit = C / D`` (eqs. 9.2-9.3), whose constant ``C`` the table carries as ``C_crit``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..errors import AuvsymError
from ..vehicle import Vehicle

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["Regime", "REGIMES", "reynolds_number", "critical_speed", "regime_of", "ReynoldsAnalysis",
           "reynolds_analysis", "plot_reynolds"]


@dataclass(frozen=True)
class Regime:
    """One row of seed Table 2.5: ``low <= Re < high`` behaves as ``behaviour``."""

    low: float
    high: float
    behaviour: str


#: Seed Table 2.5 (= Table 9.1), adapted there from White and Faltinsen.
REGIMES: tuple[Regime, ...] = (
    Regime(0.0, 1.0, "highly viscous laminar creeping motion"),
    Regime(1.0, 1e2, "laminar, strong Reynolds-number dependence"),
    Regime(1e2, 1e3, "laminar, boundary-layer theory useful"),
    Regime(1e3, 1e4, "transition to turbulence"),
    Regime(1e4, 1e5, "turbulent, moderate Reynolds-number dependence"),
    Regime(1e5, math.inf, "turbulent, slight Reynolds-number dependence"),
)

_NEEDED = ("rho", "D", "mu", "Re_crit")


def _require(vehicle: Vehicle, keys) -> None:
    missing = [key for key in keys if key not in vehicle]
    if missing:
        raise AuvsymError(f"vehicle {vehicle.name} lacks {', '.join(missing)}, needed for the Reynolds number "
                          "(environment group: rho, mu, Re_crit; mass group: D)")


def reynolds_number(speed: ArrayLike, vehicle: Vehicle) -> np.ndarray:
    """Seed eq. 2.19: ``Re = rho |U| D / mu`` with the hull diameter ``D``.

    Parameters
    ----------
    speed : float or array_like
        Forward speed through the water [m/s]; the sign is ignored.
    vehicle : Vehicle
        Supplies ``rho`` [kg/m^3], ``D`` [m] and ``mu`` [kg/(m s)].

    Returns
    -------
    ndarray
        Reynolds number [-], same shape as ``speed``.
    """
    _require(vehicle, ("rho", "D", "mu"))
    return vehicle["rho"] * np.abs(np.asarray(speed, dtype=float)) * vehicle["D"] / vehicle["mu"]


def critical_speed(vehicle: Vehicle) -> float:
    """Speed [m/s] below which ``Re < Re_crit`` and the constant-``C_d`` assumption fails (seed sec. 9.1).

    ``vehicle`` supplies ``Re_crit``, ``mu``, ``rho`` and ``D``.

    ``U_crit = Re_crit mu / (rho D)``, the inverse of eq. 2.19 at the threshold.
    """
    _require(vehicle, _NEEDED)
    return vehicle["Re_crit"] * vehicle["mu"] / (vehicle["rho"] * vehicle["D"])


def critical_speed_rule(vehicle: Vehicle) -> float | None:
    """Seed eqs. 9.2-9.3, the rule of thumb ``U_crit = C / D`` [m/s]; None without ``C_crit`` in ``vehicle``."""
    if "C_crit" not in vehicle or "D" not in vehicle:
        return None
    return vehicle["C_crit"] / vehicle["D"]


def regime_of(reynolds: float) -> Regime:
    """The Table 2.5 row that contains ``reynolds`` (>= 0)."""
    if not reynolds >= 0:
        raise ValueError(f"a Reynolds number is >= 0, got {reynolds!r}")
    return next(r for r in REGIMES if r.low <= reynolds < r.high)


def top_speed(vehicle: Vehicle) -> float:
    """Level-flight surge speed of ``vehicle`` at the top of ``n_prop_range`` [m/s].

    From the surge balance ``c_prop n^2 = -X_u|u| U^2`` (seed eq. 2.8).
    """
    n_max = max(abs(n) for n in vehicle.get("n_prop_range", (0.0, vehicle.get("n_prop_nominal", 1500.0))))
    if vehicle["Xuu"] >= 0 or n_max == 0:
        raise AuvsymError(f"vehicle {vehicle.name}: no steady surge speed (X_u|u| = {vehicle['Xuu']:g}, "
                          f"top propeller speed {n_max:g} RPM)")
    return math.sqrt(vehicle["c_prop"] * n_max**2 / -vehicle["Xuu"])


@dataclass(frozen=True)
class ReynoldsAnalysis:
    """Reynolds number over a speed range and the verdict on the constant-drag assumption.

    Attributes
    ----------
    vehicle : str
        Vehicle name.
    speeds : ndarray, shape (n,)
        Forward speeds [m/s], increasing.
    reynolds : ndarray, shape (n,)
        ``Re`` at each speed [-].
    re_crit : float
        Threshold above which ``C_d`` is treated as constant [-].
    u_crit : float
        Speed where ``Re = re_crit`` [m/s].
    u_crit_rule : float or None
        The seed's rule of thumb ``C_crit / D`` [m/s] (eqs. 9.2-9.3).
    top_speed : float
        Steady speed at full propeller [m/s] (the operating range is 0 to this).
    """

    vehicle: str
    speeds: np.ndarray
    reynolds: np.ndarray
    re_crit: float
    u_crit: float
    u_crit_rule: float | None
    top_speed: float

    @property
    def constant_cd_fraction(self) -> float:
        """Fraction of the operating range (0 to ``top_speed``) where ``Re >= re_crit``."""
        return max(0.0, 1.0 - self.u_crit / self.top_speed)

    def regimes(self) -> list[Regime]:
        """The Table 2.5 regime at each speed."""
        return [regime_of(float(re)) for re in self.reynolds]

    def summary(self, rows: int = 9) -> str:
        """A short text report: thresholds, then ``rows`` speeds with Re and regime."""
        lines = [f"Reynolds number of {self.vehicle} (Re = rho U D / mu, seed eq. 2.19)",
                 f"  Re_crit = {self.re_crit:,.0f}: C_d constant above U_crit = {self.u_crit:.3f} m/s "
                 f"(seed sec. 9.1: turbulent down to about 0.3 m/s)"]
        if self.u_crit_rule is not None:
            lines.append(f"  rule of thumb U_crit = C_crit / D = {self.u_crit_rule:.3f} m/s (seed eqs. 9.2-9.3)")
        lines.append(f"  top speed {self.top_speed:.2f} m/s: constant C_d holds over "
                     f"{100 * self.constant_cd_fraction:.0f}% of the speed range")
        lines.append(f"  {'U [m/s]':>8s} {'Re':>12s}  regime (seed Table 2.5)")
        for i in np.unique(np.linspace(0, len(self.speeds) - 1, rows).round().astype(int)):
            re = float(self.reynolds[i])
            lines.append(f"  {self.speeds[i]:8.3f} {re:12,.0f}  {regime_of(re).behaviour}")
        return "\n".join(lines)


def reynolds_analysis(vehicle: Vehicle, speeds: ArrayLike | None = None) -> ReynoldsAnalysis:
    """Reynolds number over ``speeds`` (default: 0 to the steady speed at full propeller, 201 points).

    Parameters
    ----------
    vehicle : Vehicle
    speeds : array_like, shape (n,), optional
        Forward speeds [m/s].

    Returns
    -------
    ReynoldsAnalysis
    """
    _require(vehicle, _NEEDED)
    top = top_speed(vehicle)
    speeds = np.linspace(0.0, top, 201) if speeds is None else np.sort(np.asarray(speeds, dtype=float).ravel())
    if speeds.size == 0 or not np.isfinite(speeds).all():
        raise ValueError("speeds must be a non-empty array of finite numbers [m/s]")
    return ReynoldsAnalysis(vehicle=vehicle.name, speeds=speeds, reynolds=reynolds_number(speeds, vehicle),
                            re_crit=float(vehicle["Re_crit"]), u_crit=critical_speed(vehicle),
                            u_crit_rule=critical_speed_rule(vehicle), top_speed=top)


def plot_reynolds(analysis: ReynoldsAnalysis) -> Figure:
    """Seed Figures 2.2 and 2.3: Re against speed (linear), and on a log scale with the Table 2.5 thresholds.

    Parameters
    ----------
    analysis : ReynoldsAnalysis
        From :func:`reynolds_analysis`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure  # no pyplot: works without a display and leaks no global figures

    figure = Figure(figsize=(11, 4.2), layout="constrained")
    linear, log = figure.subplots(1, 2)
    for axes in (linear, log):
        axes.plot(analysis.speeds, analysis.reynolds, color="C0", label="Re = ρUD/μ")
        axes.axvline(analysis.u_crit, color="C3", ls="--", label=f"U_crit = {analysis.u_crit:.2f} m/s")
        axes.set_xlabel("velocity U [m/s]")
        axes.set_ylabel("Reynolds number Re [-]")
        axes.grid(True, alpha=0.3)
    linear.axhline(analysis.re_crit, color="C3", lw=0.8, label=f"Re_crit = {analysis.re_crit:,.0f}")
    linear.set_title(f"{analysis.vehicle}: Reynolds number vs velocity (cf. seed Fig. 2.2)")
    linear.legend(loc="upper left")
    positive = analysis.reynolds[analysis.reynolds > 0]
    bottom = min(1e2, positive.min()) if positive.size else 1e2
    top = max(1e6, analysis.reynolds.max() * 2)
    for i, regime in enumerate(REGIMES):
        low, high = max(regime.low, bottom), min(regime.high, top)
        if high > low:
            log.axhspan(low, high, color=f"C{i % 10}", alpha=0.08)
            log.text(analysis.speeds[-1], math.sqrt(low * high), regime.behaviour, ha="right", va="center",
                     fontsize=7)
    log.axhline(analysis.re_crit, color="C3", lw=0.8)
    log.set_yscale("log")
    log.set_ylim(bottom, top)
    log.set_title("transition thresholds (cf. seed Fig. 2.3, Table 2.5)")
    return figure
