"""The symbolic equations of motion of one vehicle: M nu_dot = f(x, u, p), eta_dot = J(eta) nu.

``build_model`` assembles the seed's force and moment terms (Taylor 2017, chapters 2 and 5) from the
building blocks in :mod:`auvsym.equations` and freezes them, with ordered state, input and parameter
names, into a :class:`Model`. Everything downstream (generated code, simulation, trim, optimal
control) reads this one object.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import Any

import numpy as np
import sympy as sp
from numpy.typing import ArrayLike

from .equations import actuators as act
from .equations.hydrodynamics import PRINTED_3DOF_OMITS, TERMS_3DOF, TERMS_6DOF
from .equations.hydrostatics import hydrostatics_3dof, hydrostatics_6dof, submerged_fraction
from .equations.kinematics import kinematics_3dof, kinematics_6dof, rotation_body_to_ned
from .equations.rigid_body import coriolis_from_mass, rigid_body_mass, skew
from .equations.symbols import ACTUATORS, CURRENTS, FORCES, STATES, ParameterSymbols, latex_names, make_symbols
from .model_options import ModelOptions
from .schema import schema
from .vehicle import ADDED_MASS_KEYS, Vehicle

__all__ = ["Model", "ModelOptions", "ModelTerm", "build_model"]

_ROWS6 = ("X", "Y", "Z", "K", "M", "N")
_ROWS3 = ("X", "Z", "M")
_EQUATION_NAMES = {"X": "surge", "Y": "sway", "Z": "heave", "K": "roll", "M": "pitch", "N": "yaw"}


@dataclass(frozen=True)
class ModelTerm:
    """One contribution to the right-hand side of an equation, for documentation and traceability."""

    equation: str  # "surge", "heave", ...
    kind: str  # hydrostatic, hydrodynamic, added mass, rigid body, propeller, CTT, external
    expression: sp.Expr
    reference: str
    coefficient: str | None = None


@dataclass(frozen=True)
class Model:
    """Frozen equations of motion of one vehicle and one set of options.

    ``x_dot = [M^-1 f(x, u, p); J(eta) nu]`` with ``M`` the constant mass matrix (rigid body plus added
    mass), ``f`` the forcing and ``J`` the kinematics. States are body velocities [m/s, rad/s] then NED
    position [m] and Euler angles [rad]; inputs are actuator commands [RPM, rad], direct forces [N, N m]
    and the NED current [m/s], as selected by the options.
    """

    vehicle: Vehicle
    options: ModelOptions
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    param_names: tuple[str, ...]
    states: sp.ImmutableMatrix
    inputs: sp.ImmutableMatrix
    params: sp.ImmutableMatrix
    mass_matrix: sp.ImmutableMatrix
    forcing: sp.ImmutableMatrix
    kinematics: sp.ImmutableMatrix
    terms: tuple[ModelTerm, ...] = field(repr=False)
    inert_states: tuple[str, ...] = ()
    _memo: dict = field(default_factory=dict, repr=False, compare=False)

    # ------------------------------------------------------------------ names and values
    def memo(self, key: tuple, build: Callable[[], Any]) -> Any:
        """``build()``, computed once per model and ``key``: numerical functions made from this model.

        The cache lives and dies with the model, so users of the model (simulation, trim,
        identification) need no global cache keyed by ``id(model)``.

        Parameters
        ----------
        key : tuple
            Hashable description of what is built (e.g. ``("rollout", steps)``).
        build : callable
            Called without arguments on a miss.

        Returns
        -------
        object
            What ``build`` returned for this key.
        """
        if key not in self._memo:
            self._memo[key] = build()
        return self._memo[key]

    @property
    def dof(self) -> int:
        """Degrees of freedom, 3 or 6."""
        return self.options.dof

    @property
    def velocity_names(self) -> tuple[str, ...]:
        """The body-velocity states, the rows and columns of ``mass_matrix`` (``u v w p q r`` or ``u w q``)."""
        return self.state_names[: self.mass_matrix.shape[0]]

    @property
    def actuator_names(self) -> tuple[str, ...]:
        """The actuator inputs among ``input_names`` (propeller, fins, CTTs)."""
        return tuple(n for n in self.input_names if n in ACTUATORS[self.dof])

    @property
    def current_names(self) -> tuple[str, ...]:
        """The NED ocean-current inputs among ``input_names`` [m/s]."""
        return tuple(n for n in self.input_names if n in CURRENTS[self.dof])

    def state_index(self, name: str) -> int:
        """Position of the state called ``name`` in ``state_names`` (KeyError listing the states if unknown)."""
        return _index(self.state_names, name, "state")

    def input_index(self, name: str) -> int:
        """Position of the input called ``name`` in ``input_names``."""
        return _index(self.input_names, name, "input")

    def param_index(self, name: str) -> int:
        """Position of the parameter called ``name`` in ``param_names``."""
        return _index(self.param_names, name, "parameter")

    def param_values(self, vehicle: Vehicle | None = None) -> np.ndarray:
        """Parameter vector, shape (n_p,), in ``param_names`` order, from ``vehicle`` (default: the model's)."""
        vehicle = vehicle or self.vehicle
        return np.array([float(vehicle[name]) for name in self.param_names])

    # ------------------------------------------------------------------ numerics (reference path)
    @functools.cached_property
    def _numeric(self):
        args = (list(self.states), list(self.inputs), list(self.params))
        mass = sp.lambdify(args[2:], self.mass_matrix, "numpy")
        rest = sp.lambdify(args, [self.forcing, self.kinematics], "numpy", cse=True)
        return mass, rest

    def rhs(self, x: ArrayLike, u: ArrayLike, p: ArrayLike | None = None) -> np.ndarray:
        """State derivative from the SymPy expressions (slow reference path; use generated code for speed).

        Parameters
        ----------
        x : array_like, shape (n_x,)
            State in ``state_names`` order [m/s, rad/s, m, rad].
        u : array_like, shape (n_u,)
            Inputs in ``input_names`` order [RPM, rad, N, N m, m/s].
        p : array_like, shape (n_p,), optional
            Parameters in ``param_names`` order; default: the vehicle's values.

        Returns
        -------
        ndarray, shape (n_x,)
        """
        x, u = _vector(x, len(self.state_names), "x"), _vector(u, len(self.input_names), "u")
        p = self.param_values() if p is None else _vector(p, len(self.param_names), "p")
        mass_fn, rest_fn = self._numeric
        forcing, kinematics = rest_fn(x, u, p)
        nu_dot = np.linalg.solve(np.asarray(mass_fn(p), dtype=float), np.asarray(forcing, dtype=float).ravel())
        return np.concatenate([nu_dot, np.asarray(kinematics, dtype=float).ravel()])

    # ------------------------------------------------------------------ display
    def equations(self, show_current: bool = False) -> dict[str, sp.Eq]:
        """Each equation as a SymPy ``Eq``: ``{"surge": M_row . nu_dot = f_row, ..., "x": x_dot = ...}``.

        With ``show_current=False`` (default) the current inputs are set to zero for readability; the
        hydrodynamic velocities are relative to the water in the model itself. With the free surface
        (``options.surface``) the submerged fraction is shown as ``sigma_B(z)``, defined by the entry
        "submerged fraction".
        """
        zero = {} if show_current else {sp.Symbol(n, real=True): 0 for n in self.current_names}
        fraction = sigma = None
        if self.options.surface:
            depth = sp.Symbol("z", real=True)
            fraction, sigma = submerged_fraction(depth, sp.Symbol("D", real=True)), sp.Function("sigma_B")(depth)
            zero[fraction] = sigma
        n_nu = self.mass_matrix.shape[0]
        nu_dot = [sp.Symbol(f"{name}_dot", real=True) for name in self.velocity_names]
        rows = _ROWS6 if self.dof == 6 else _ROWS3
        out = {}
        for i, row in enumerate(rows):
            if row == "K" and "p" in self.inert_states:
                continue
            lhs = sum((self.mass_matrix[i, j] * nu_dot[j] for j in range(n_nu)), sp.Integer(0))
            out[_EQUATION_NAMES[row]] = sp.Eq(lhs, self.forcing[i].subs(zero))
        for name, expr in zip(self.state_names[n_nu:], self.kinematics, strict=True):
            if name not in self.inert_states:
                out[name] = sp.Eq(sp.Symbol(f"{name}_dot", real=True), expr.subs(zero))
        if fraction is not None:
            out["submerged fraction"] = sp.Eq(sigma, fraction)
        return out

    def latex(self, show_current: bool = False) -> dict[str, str]:
        """Each equation as LaTeX, keyed like :meth:`equations`, with the table's symbols (``X_{u|u|}``).

        ``show_current`` as in :meth:`equations`.
        """
        equations = self.equations(show_current)
        symbols = set().union(*(eq.free_symbols for eq in equations.values()))
        names = latex_names(symbols)
        return {name: sp.latex(eq, symbol_names=names) for name, eq in equations.items()}

    def text(self, show_current: bool = False) -> dict[str, str]:
        """Each equation as plain text, keyed like :meth:`equations` (``show_current`` likewise)."""
        return {name: f"{eq.lhs} = {eq.rhs}" for name, eq in self.equations(show_current).items()}


def _index(names, name, what) -> int:
    try:
        return names.index(name)
    except ValueError:
        raise KeyError(f"no {what} named {name!r}; {what}s: {', '.join(names)}") from None


def _vector(value, size, name) -> np.ndarray:
    array = np.asarray(value, dtype=float).ravel()
    if array.shape != (size,):
        raise ValueError(f"{name} must have {size} entries, got shape {np.shape(value)}")
    return array


# ====================================================================== assembly


def build_model(vehicle: Vehicle, dof: int = 6, roll: str = "locked", **options: Any) -> Model:
    """Build the symbolic equations of motion of ``vehicle``.

    Parameters
    ----------
    vehicle : Vehicle
        From :func:`auvsym.load_vehicle`.
    dof : {3, 6}
    roll : {"locked", "free"}
    **options
        ``pitch_righting``, ``equations``, ``inputs``, ``current``, ``ctt_speed_loss``, ``surface``: see
        :class:`ModelOptions`.

    Returns
    -------
    Model
    """
    opts = ModelOptions(dof=dof, roll=roll, **options)
    missing = [k for k in _needed_keys(opts) if k not in vehicle]
    if missing:
        raise ValueError(f"vehicle {vehicle.name} lacks {', '.join(missing)}, needed by these model options")
    builder = _build_6dof if dof == 6 else _build_3dof
    return builder(vehicle, opts)


def _needed_keys(opts: ModelOptions) -> list[str]:
    keys = ["u_ctt_half"] if opts.ctt_speed_loss else []
    return keys + (["M_PB"] if opts.pitch_righting == "mpb" else [])


def _input_names(opts: ModelOptions) -> tuple[str, ...]:
    names = ()
    if opts.inputs in ("actuators", "both"):
        names += ACTUATORS[opts.dof]
    if opts.inputs in ("forces", "both"):
        names += FORCES[opts.dof]
    if opts.current:
        names += CURRENTS[opts.dof]
    return names


class _Collector:
    """Accumulates the right-hand side row by row, remembering each term's origin."""

    def __init__(self, rows):
        self.rows = rows
        self.forcing = {row: sp.Integer(0) for row in rows}
        self.terms: list[ModelTerm] = []

    def add(self, row, expression, kind, reference, coefficient=None):
        self.forcing[row] += expression
        self.terms.append(ModelTerm(_EQUATION_NAMES[row], kind, expression, reference, coefficient))

    def vector(self):
        return sp.Matrix([self.forcing[row] for row in self.rows])


def _actuator_namespace(names, s_in):
    zero = sp.Integer(0)
    return SimpleNamespace(**{name: getattr(s_in, name, zero) for name in names})


def _build_6dof(vehicle: Vehicle, opts: ModelOptions) -> Model:
    P = ParameterSymbols()
    input_names = _input_names(opts)
    s = make_symbols(STATES[6])
    u_in = make_symbols(input_names)
    a = _actuator_namespace(ACTUATORS[6] + FORCES[6] + CURRENTS[6], u_in)
    nu = sp.Matrix([s.u, s.v, s.w, s.p, s.q, s.r])
    omega = nu[3:, :]

    # Relative velocity: the current is given in NED and rotated into the body frame.
    current_body = rotation_body_to_ned(s.phi, s.theta, s.psi).T * sp.Matrix([a.current_x, a.current_y, a.current_z])
    rel = SimpleNamespace(u=s.u - current_body[0], v=s.v - current_body[1], w=s.w - current_body[2],
                          p=s.p, q=s.q, r=s.r, delta_s=a.delta_s, delta_r=a.delta_r)

    out = _Collector(_ROWS6)
    for row, expr in zip(_ROWS6, hydrostatics_6dof(s, P, opts.pitch_righting, opts.surface), strict=True):
        out.add(row, expr, "hydrostatic", f"Prestero sec. 4.1; pitch: Taylor eq. {_RIGHTING_EQ[opts.pitch_righting]}")
    for term in TERMS_6DOF:
        out.add(term.row, P[term.coefficient] * term.monomial(rel), "hydrodynamic", term.reference, term.coefficient)

    added = sp.zeros(6, 6)
    for (i, j), key in ADDED_MASS_KEYS.items():
        added[i, j] = P[key]
    # nu_r_dot = nu_dot + (omega x nu_c, 0) for a current constant in NED: the second part is forcing.
    transport = sp.Matrix.vstack(skew(omega) * current_body, sp.zeros(3, 1))
    for i, row in enumerate(_ROWS6):
        for j in range(6):
            if added[i, j] != 0 and transport[j] != 0:
                out.add(row, added[i, j] * transport[j], "added mass", "Fossen 2011 eq. 10.5 (relative acceleration)",
                        str(added[i, j]))

    rigid = rigid_body_mass(P)
    coriolis = -(coriolis_from_mass(rigid, nu) * nu)
    for i, row in enumerate(_ROWS6):
        out.add(row, sp.expand(coriolis[i]), "rigid body", "Fossen 2011 eq. 3.57 (Prestero eqs. 3.19)")

    eta = act.ctt_speed_factor(rel.u, P, opts.ctt_speed_loss)
    f_vf, f_va = act.vctt_force(a.n_vctt_fwd, P), act.vctt_force(a.n_vctt_aft, P)
    f_hf, f_ha = act.hctt_force(a.n_hctt_fwd, P), act.hctt_force(a.n_hctt_aft, P)
    if opts.inputs != "forces":
        out.add("X", act.propeller_thrust(a.n_prop, P), "propeller", "Taylor eq. 2.7", "c_prop")
        out.add("K", act.propeller_torque(a.n_prop, P), "propeller", "Taylor eq. 5.14", "Qnn")
        out.add("Y", eta * (f_hf + f_ha), "CTT", "Taylor eq. 5.6", "k_hctt")
        out.add("Z", eta * (f_vf + f_va), "CTT", "Taylor eqs. 2.34-2.35, 5.11", "k_down")
        out.add("M", -eta * (P["x_ctt_fwd"] * f_vf + P["x_ctt_aft"] * f_va), "CTT",
                "Taylor eqs. 2.14-2.16 (moments cancel for equal commands)", "x_ctt_fwd")
        out.add("N", eta * (P["x_ctt_fwd"] * f_hf + P["x_ctt_aft"] * f_ha), "CTT", "Taylor eq. 5.25", "x_ctt_fwd")
    if opts.inputs != "actuators":
        for row, name in zip(_ROWS6, FORCES[6], strict=True):
            out.add(row, getattr(a, name), "external", "Taylor sec. 2.7 (direct force and torque inputs)")

    mass = rigid - added
    forcing = out.vector()
    kinematics = kinematics_6dof(s)
    inert = ()
    terms = out.terms
    if opts.roll == "locked":
        # Seed ch. 5: p = phi = 0 and K = 0; the roll row becomes p_dot = 0 and phi_dot = 0.
        # xreplace, not subs: the same expressions for a symbol -> number rule (their srepr, hence the
        # generated code, is compared in the tests), without subs' matching (a third of the build time)
        zero = {s.p: sp.S.Zero, s.phi: sp.S.Zero}
        forcing = forcing.xreplace(zero)
        forcing[3] = 0
        mass = mass.copy()
        mass[3, :] = sp.zeros(1, 6)
        mass[:, 3] = sp.zeros(6, 1)
        mass[3, 3] = 1
        kinematics = kinematics.xreplace(zero)
        kinematics[3] = 0
        inert = ("p", "phi")
        terms = [replace_expr(t, t.expression.xreplace(zero)) for t in terms if t.equation != "roll"]
        terms = [t for t in terms if t.expression != 0]
    return _freeze(vehicle, opts, STATES[6], input_names, s, u_in, mass, forcing, kinematics, terms, inert)


def _build_3dof(vehicle: Vehicle, opts: ModelOptions) -> Model:
    P = ParameterSymbols()
    input_names = _input_names(opts)
    s = make_symbols(STATES[3])
    u_in = make_symbols(input_names)
    a = _actuator_namespace(ACTUATORS[3] + FORCES[3] + CURRENTS[3], u_in)
    printed = opts.equations == "printed"
    ct, st = sp.cos(s.theta), sp.sin(s.theta)
    u_c = ct * a.current_x - st * a.current_z
    w_c = st * a.current_x + ct * a.current_z
    rel = SimpleNamespace(u=s.u - u_c, w=s.w - w_c, q=s.q, delta_s=a.delta_s)

    out = _Collector(_ROWS3)
    for row, expr in zip(_ROWS3, hydrostatics_3dof(s, P, opts.pitch_righting, opts.surface), strict=True):
        out.add(row, expr, "hydrostatic", f"Taylor eqs. 2.8, 2.12, {_RIGHTING_EQ[opts.pitch_righting]}")
    for term in TERMS_3DOF:
        if not (printed and term.coefficient in PRINTED_3DOF_OMITS):
            out.add(term.row, P[term.coefficient] * term.monomial(rel), "hydrodynamic", term.reference,
                    term.coefficient)
    m, xg, zg = P["m"], P["xg"], P["zg"]
    Xud, Zwd, Mwd = P["Xudot"], P["Zwdot"], P["Mwdot"]
    Zqd = sp.Integer(0) if printed else P["Zqdot"]
    Mqd = sp.Integer(0) if printed else P["Mqdot"]
    # Relative acceleration for a current constant in NED: u_r_dot = u_dot + q w_c, w_r_dot = w_dot - q u_c.
    out.add("X", Xud * s.q * w_c, "added mass", "Fossen 2011 eq. 10.5 (relative acceleration)", "Xudot")
    out.add("Z", -Zwd * s.q * u_c, "added mass", "Fossen 2011 eq. 10.5 (relative acceleration)", "Zwdot")
    out.add("M", -Mwd * s.q * u_c, "added mass", "Fossen 2011 eq. 10.5 (relative acceleration)", "Mwdot")
    # Rigid body, Prestero eqs. 3.19 with v = p = r = 0 (the velocity-dependent part; the rest is in M).
    out.add("X", -m * (s.w * s.q - xg * s.q**2), "rigid body", "Prestero eq. 3.19a")
    out.add("Z", -m * (-s.u * s.q - zg * s.q**2), "rigid body", "Prestero eq. 3.19c")
    out.add("M", -m * (zg * s.w * s.q + xg * s.u * s.q), "rigid body", "Prestero eq. 3.19e")
    if opts.inputs != "forces":
        f_vf, f_va = act.vctt_force(a.n_vctt_fwd, P), act.vctt_force(a.n_vctt_aft, P)
        eta = act.ctt_speed_factor(rel.u, P, opts.ctt_speed_loss)
        out.add("X", act.propeller_thrust(a.n_prop, P), "propeller", "Taylor eq. 2.7", "c_prop")
        out.add("Z", eta * (f_vf + f_va), "CTT", "Taylor eqs. 2.10-2.12, 2.34-2.35", "k_down")
        out.add("M", -eta * (P["x_ctt_fwd"] * f_vf + P["x_ctt_aft"] * f_va), "CTT", "Taylor eqs. 2.14-2.16",
                "x_ctt_fwd")
    if opts.inputs != "actuators":
        for row, name in zip(_ROWS3, FORCES[3], strict=True):
            out.add(row, getattr(a, name), "external", "Taylor sec. 2.7 (direct force and torque inputs)")
    mass = sp.Matrix([
        [m - Xud, 0, m * zg],
        [0, m - Zwd, -m * xg - Zqd],
        [m * zg, -m * xg - Mwd, P["Iyy"] - Mqd],
    ])
    return _freeze(vehicle, opts, STATES[3], input_names, s, u_in, mass, out.vector(), kinematics_3dof(s),
                   out.terms, ())


_RIGHTING_EQ = {"mpb": "5.23", "uncorrected": "5.21", "w_plus_b": "5.22"}


def replace_expr(term: ModelTerm, expression) -> ModelTerm:
    return ModelTerm(term.equation, term.kind, expression, term.reference, term.coefficient)


def _freeze(vehicle, opts, state_names, input_names, s, u_in, mass, forcing, kinematics, terms, inert) -> Model:
    used = set().union(*(sp.Matrix(m).free_symbols for m in (mass, forcing, kinematics)))
    param_names = tuple(key for key in schema() if sp.Symbol(key, real=True) in used)
    return Model(
        vehicle=vehicle,
        options=opts,
        state_names=tuple(state_names),
        input_names=tuple(input_names),
        param_names=param_names,
        states=sp.ImmutableMatrix([getattr(s, n) for n in state_names]),
        inputs=(sp.ImmutableMatrix([getattr(u_in, n) for n in input_names]) if input_names
                else sp.ImmutableMatrix(0, 1, [])),
        params=sp.ImmutableMatrix([sp.Symbol(k, real=True) for k in param_names]),
        mass_matrix=sp.ImmutableMatrix(mass),
        forcing=sp.ImmutableMatrix(forcing),
        kinematics=sp.ImmutableMatrix(kinematics),
        terms=tuple(terms),
        inert_states=inert,
    )
