"""Coefficient sensitivity: the derivative of a scalar outcome with respect to every model coefficient.

The outcomes are functions of an equilibrium of the model, ``F(z, p) = 0`` for unknown states ``z`` and
coefficients ``p``. Their derivatives come from CasADi's exact derivatives of the Model (no finite
differences) and the implicit-function theorem, ``dz/dp = -(dF/dz)^-1 dF/dp``. Each coefficient is
ranked by its relative sensitivity ``|p dy/dp / y|`` (the % change of the outcome per % change of the
coefficient) and shown with the confidence the vehicle table gives it, so that a user sees which
uncertain number matters. Coefficients the table derives from others (``Xuu = -1/2 rho Cd Af``) are
traced back to their inputs as well.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..codegen.translate import CasadiModel
from ..confidence import CONFIDENCE, is_flagged, relative_std
from ..derived import DERIVATIONS
from ..errors import AuvsymError
from ..model import Model, build_model
from ..plant import Plant
from ..vehicle import Vehicle
from .options import OUTCOME_NAMES

__all__ = ["Sensitivity", "SensitivityReport", "OUTCOMES", "sensitivity"]

_DEPTH = 10.0  # m: the depth of the steady flights (clear of the free surface)


@dataclass(frozen=True)
class Sensitivity:
    """The sensitivity of the outcome to one coefficient.

    Attributes
    ----------
    key : str
        Vehicle-table key.
    value : float
        The coefficient's value (table units, SI).
    derivative : float
        ``dy/dp`` [outcome units per coefficient unit].
    relative : float
        ``p dy/dp / y`` [-]: % change of the outcome per % change of the coefficient (0 when p = 0).
    confidence : str
        The table's confidence in the value (high, medium, low, placeholder).
    units : str
        The coefficient's units.
    via : str
        "" for a model coefficient (``derivative`` is then the partial derivative, the other model
        coefficients held fixed); for a table input of derived coefficients, the derived coefficients it
        reaches the model through (e.g. "Xuu"), and ``derivative`` is the total derivative through them
        (plus the direct one when the model also reads the input, as ``m`` beside ``W = m g``).
    """

    key: str
    value: float
    derivative: float
    relative: float
    confidence: str
    units: str
    via: str = ""

    @property
    def impact(self) -> float:
        """``|relative|`` times the relative standard deviation of this confidence grade
        (:data:`auvsym.confidence.CONFIDENCE`): how much one sigma of this number moves the outcome."""
        return abs(self.relative) * relative_std(self.confidence)


@dataclass(frozen=True)
class SensitivityReport:
    """All sensitivities of one outcome, ranked.

    Attributes
    ----------
    outcome : str
        Outcome name (a key of :data:`OUTCOMES`).
    description : str
        What the outcome is and at which operating point.
    value : float
        The outcome [``units``].
    units : str
    rows : tuple of Sensitivity
        Model coefficients and table inputs, by decreasing ``|relative|`` (or ``impact``).
    """

    outcome: str
    description: str
    value: float
    units: str
    rows: tuple[Sensitivity, ...] = field(repr=False)

    def ranked(self, by: str = "relative") -> list[Sensitivity]:
        """Rows sorted ``by`` ``"relative"`` (|p dy/dp / y|), ``"impact"`` or ``"derivative"`` (|dy/dp|)."""
        keys: dict[str, Callable[[Sensitivity], float]] = {
            "relative": lambda r: abs(r.relative), "impact": lambda r: r.impact,
            "derivative": lambda r: abs(r.derivative)}
        if by not in keys:
            raise ValueError(f"rank by one of {', '.join(keys)}, got {by!r}")
        return sorted(self.rows, key=lambda r: (-keys[by](r), r.key))

    def table(self, top: int | None = 15, by: str = "relative", include_zero: bool = False) -> str:
        """The ranking as text, one coefficient a line; '!' marks low and placeholder confidence.

        Parameters
        ----------
        top : int or None
            Rows to show (None: all).
        by : {"relative", "impact", "derivative"}
            Ranking, as in :meth:`ranked`.
        include_zero : bool
            Also list coefficients whose derivative is exactly 0.
        """
        rows = [r for r in self.ranked(by) if include_zero or r.derivative != 0.0]
        shown = rows if top is None else rows[:top]
        lines = [f"{self.description}", f"{self.outcome} = {self.value:.6g} {self.units}", "",
                 f"   {'coefficient':14s} {'value':>12s} {'dy/dp':>12s} {'p dy/dp / y':>12s} {'impact':>8s}  "
                 f"{'confidence':11s} units"]
        for r in shown:
            flag = "!" if is_flagged(r.confidence) else " "
            via = f"  (table input, via {r.via})" if r.via else ""
            lines.append(f" {flag} {r.key:14s} {r.value:12.5g} {r.derivative:12.4g} {r.relative:12.4g} "
                         f"{r.impact:8.3g}  {r.confidence:11s} {r.units}{via}")
        hidden = len(rows) - len(shown)
        zero_valued = [r.key for r in rows if r.value == 0.0]
        if hidden:
            lines.append(f"   ... {hidden} more with a non-zero derivative")
        if zero_valued:
            lines.append(f"   coefficients equal to 0 have relative sensitivity 0 by definition; see dy/dp: "
                         f"{', '.join(zero_valued)}")
        spreads = ", ".join(f"{g.name} {g.relative_std:.0%}" for g in CONFIDENCE.values())
        lines.append(f"   impact = |p dy/dp / y| x the grade's relative standard deviation ({spreads})")
        return "\n".join(lines)


# ====================================================================== equilibria


@dataclass(frozen=True)
class _Equilibrium:
    """A solved ``F(z, p) = 0``: the full state and input there and ``dz/dp``."""

    model: Model
    casadi: CasadiModel
    x: np.ndarray
    u: np.ndarray
    p: np.ndarray
    unknowns: tuple[str, ...]
    dz_dp: np.ndarray  # (n_z, n_p)


def _equilibrium(model: Model, unknowns: tuple[str, ...], rows: tuple[int, ...], guess: dict[str, float],
                 inputs: dict[str, float], what: str) -> _Equilibrium:
    """Solve the forcing rows ``rows`` for the states ``unknowns``, the other states held at ``guess`` or 0."""
    cm = Plant.of(model).graph
    p = model.param_values()
    x0 = np.zeros(len(model.state_names))
    x0[model.state_index("z")] = _DEPTH  # under water: nothing else in these equilibria depends on depth
    for name, value in guess.items():
        x0[model.state_index(name)] = value
    u = np.zeros(len(model.input_names))
    for name, value in inputs.items():
        u[model.input_index(name)] = value
    index = [model.state_index(n) for n in unknowns]
    z = ca.SX.sym("z", len(index))
    x_of_z = ca.SX(ca.DM(x0))
    for k, i in enumerate(index):
        x_of_z[i] = z[k]
    residual = ca.vertcat(*[cm.forcing[r] for r in rows])
    residual = ca.substitute(residual, cm.x, x_of_z)
    residual = ca.substitute(residual, cm.u, ca.DM(u))
    solver = ca.rootfinder("equilibrium", "newton", ca.Function("F", [z, cm.p], [residual]),
                           {"error_on_fail": False, "abstol": 1e-12, "max_iter": 100})
    z_star = np.asarray(solver(ca.DM(x0[index]), ca.DM(p))).ravel()
    jac = ca.Function("J", [z, cm.p], [ca.jacobian(residual, z), ca.jacobian(residual, cm.p), residual])
    dF_dz, dF_dp, F = (np.asarray(a, dtype=float) for a in jac(z_star, p))
    if not solver.stats().get("success", False) or not np.all(np.isfinite(z_star)) or np.abs(F).max() > 1e-8:
        start = ", ".join(f"{n} = {v:.4g}" for n, v in zip(unknowns, x0[index], strict=True))
        at = ", ".join(f"{n} = {v:g}" for n, v in inputs.items())
        raise AuvsymError(f"{what}: no equilibrium found for {model.vehicle.name} at {at} (Newton from {start}; "
                          f"residual {np.abs(F).max():.3g}): try a smaller stern-plane angle or another RPM")
    if np.linalg.cond(dF_dz) > 1e12:
        raise AuvsymError(f"{what}: the equilibrium is singular (dF/dz is not invertible); no sensitivity")
    x = x0.copy()
    x[index] = z_star
    return _Equilibrium(model, cm, x, u, p, unknowns, -np.linalg.solve(dF_dz, dF_dp))


def _steady_speed(vehicle: Vehicle, rpm: float, delta_s: float) -> tuple[str, str, float, np.ndarray, Model]:
    model = build_model(vehicle, dof=3)
    eq = _equilibrium(model, ("u",), (0,), {"u": 1.0}, {"n_prop": rpm}, "steady_speed")
    description = (f"steady_speed: level-flight surge balance X(u) = 0 of {vehicle.name} at {rpm:g} RPM "
                   "(3DOF, w = q = theta = 0; seed eq. 2.8: c_prop n|n| + X_u|u| u|u| = 0)")
    return description, "m/s", float(eq.x[0]), eq.dz_dp[0], model


def _trim(vehicle: Vehicle, rpm: float, delta_s: float, steps: int = 8) -> _Equilibrium:
    """Steady straight flight; if Newton fails from the level-flight guess, walk the stern plane out from 0."""
    model = build_model(vehicle, dof=3)
    speed = _equilibrium(model, ("u",), (0,), {"u": 1.0}, {"n_prop": rpm}, "trim")
    unknowns = ("u", "w", "theta")
    guess = {"u": float(speed.x[0])}
    try:
        return _equilibrium(model, unknowns, (0, 1, 2), guess, {"n_prop": rpm, "delta_s": delta_s}, "trim")
    except AuvsymError:
        if delta_s == 0:
            raise
    for fraction in np.linspace(0.0, 1.0, steps + 1):
        eq = _equilibrium(model, unknowns, (0, 1, 2), guess, {"n_prop": rpm, "delta_s": fraction * delta_s},
                          "trim (continuation in the stern-plane angle)")
        guess = {name: float(eq.x[model.state_index(name)]) for name in unknowns}
    return eq


def _trim_pitch(vehicle: Vehicle, rpm: float, delta_s: float):
    eq = _trim(vehicle, rpm, delta_s)
    description = (f"trim_pitch: pitch angle theta of steady straight flight of {vehicle.name} at {rpm:g} RPM, "
                   f"stern plane {math.degrees(delta_s):g} deg (3DOF X = Z = M = 0 in u, w, theta; q = 0)")
    return description, "rad", float(eq.x[eq.model.state_index("theta")]), eq.dz_dp[2], eq.model


def _eigenvalue(vehicle: Vehicle, rpm: float, delta_s: float):
    """Real part of the least-damped eigenvalue of the (u, w, q, theta) dynamics at the trim."""
    eq = _trim(vehicle, rpm, delta_s)
    model, cm = eq.model, eq.casadi
    sub = [model.state_index(n) for n in ("u", "w", "q", "theta")]
    a_sub = ca.jacobian(cm.xdot, cm.x)[sub, sub]
    a_vec = ca.reshape(a_sub, -1, 1)
    unknown = [model.state_index(n) for n in eq.unknowns]
    fn = ca.Function("A", [cm.x, cm.u, cm.p], [a_sub, ca.jacobian(a_vec, cm.p), ca.jacobian(a_vec, cm.x)[:, unknown]])
    a, da_dp, da_dz = (np.asarray(v, dtype=float) for v in fn(eq.x, eq.u, eq.p))
    total = da_dp + da_dz @ eq.dz_dp  # d vec(A) / dp along the equilibrium, column-major like CasADi
    values, left, right = _eig(a)
    k = int(np.argmax(values.real))
    l, r = left[:, k], right[:, k]
    n = a.shape[0]
    derivative = np.array([(l.conj() @ total[:, j].reshape(n, n, order="F") @ r) / (l.conj() @ r)
                           for j in range(total.shape[1])]).real
    description = (f"eigenvalue: real part of the least-damped eigenvalue ({values[k]:.4g}) of the (u, w, q, theta) "
                   f"linearisation of {vehicle.name} at the {rpm:g} RPM, {math.degrees(delta_s):g} deg trim (3DOF)")
    return description, "1/s", float(values[k].real), derivative, model


def _eig(a: np.ndarray):
    import scipy.linalg

    values, left, right = scipy.linalg.eig(a, left=True, right=True)
    return values, left, right


#: Outcome name -> function(vehicle, rpm, delta_s) -> (description, units, value, dy/dp (n_p,), model); the names
#: are those the command line offers (:data:`~auvsym.analysis.options.OUTCOME_NAMES`), in their order.
OUTCOMES: dict[str, Callable] = dict(zip(OUTCOME_NAMES, (_steady_speed, _trim_pitch, _eigenvalue), strict=True))


def sensitivity(vehicle: Vehicle, outcome: str = "steady_speed", rpm: float = 1500.0, delta_s: float = 0.0,
                through_derived: bool = True) -> SensitivityReport:
    """Derivatives of one scalar outcome with respect to every coefficient of the model, ranked.

    Parameters
    ----------
    vehicle : Vehicle
    outcome : {"steady_speed", "trim_pitch", "eigenvalue"}
        ``steady_speed`` [m/s]: level-flight surge balance; ``trim_pitch`` [rad]: pitch of steady straight
        flight; ``eigenvalue`` [1/s]: real part of the least-damped eigenvalue of the (u, w, q, theta)
        dynamics at that trim.
    rpm : float
        Propeller speed [RPM].
    delta_s : float
        Stern-plane angle [rad] (trim outcomes).
    through_derived : bool
        Also rank the table inputs of derived coefficients (``Cd``, ``Af`` ... behind ``Xuu``), by the
        chain rule through the formulas of :mod:`auvsym.derived`.

    Returns
    -------
    SensitivityReport

    Raises
    ------
    AuvsymError
        Unknown outcome, or no equilibrium at this operating point.
    """
    if outcome not in OUTCOMES:
        raise AuvsymError(f"unknown outcome {outcome!r}; outcomes: {', '.join(OUTCOMES)}")
    if not (math.isfinite(rpm) and math.isfinite(delta_s)):
        raise AuvsymError(f"rpm and delta_s must be finite numbers, got {rpm!r} and {delta_s!r}")
    description, units, value, gradient, model = OUTCOMES[outcome](vehicle, float(rpm), float(delta_s))
    derivatives = dict(zip(model.param_names, (float(g) for g in gradient), strict=True))
    rows = [_row(vehicle, key, d, value) for key, d in derivatives.items()]
    if through_derived:
        rows += _table_inputs(vehicle, derivatives, value)
    return SensitivityReport(outcome, description, value, units, tuple(rows))


def _row(vehicle: Vehicle, key: str, derivative: float, outcome: float, via: str = "") -> Sensitivity:
    entry = vehicle.entries[key]
    value = float(entry.value)
    relative = value * derivative / outcome if outcome != 0 else 0.0
    return Sensitivity(key, value, derivative, relative, entry.confidence, entry.units, via)


def _table_inputs(vehicle: Vehicle, derivatives: dict[str, float], outcome: float) -> list[Sensitivity]:
    """Chain rule through derived entries: dy/d(input) = sum over derived k of dy/dk dk/d(input)."""
    totals: dict[str, float] = {}
    via: dict[str, list[str]] = {}

    def push(key: str, weight: float, origin: str) -> None:
        entry = vehicle.entries[key]
        if entry.formula is None or key not in DERIVATIONS:
            # An input the model also reads directly (m beside W = m g) gets its total derivative.
            totals[key] = totals.get(key, derivatives.get(key, 0.0)) + weight
            via.setdefault(key, []).append(origin)
            return
        derivation = DERIVATIONS[key]
        args = [float(vehicle[k]) for k in derivation.inputs]
        for i, name in enumerate(derivation.inputs):
            push(name, weight * _partial(derivation.function, args, i), origin)

    for key, d in derivatives.items():
        if d != 0.0 and vehicle.entries[key].formula is not None:
            push(key, d, key)
    return [_row(vehicle, key, total, outcome, ", ".join(dict.fromkeys(via[key]))) for key, total in totals.items()]


def _partial(function: Callable[..., float], args: list[float], i: int) -> float:
    """d function / d args[i] by the complex step (exact to rounding for the products and quotients of derived.py)."""
    step = 1e-30
    shifted = [complex(a) for a in args]
    shifted[i] += 1j * step
    return float(complex(function(*shifted)).imag / step)
