"""Trim: the actuator settings and attitude that hold a requested speed, depth and turn rate.

Trim is posed as a bounded nonlinear program on the model's CasADi right-hand side and solved with
IPOPT: minimise the weighted, normalised actuator effort subject to ``x_dot = 0`` (steady velocities,
depth, pitch; ``psi_dot`` equal to the turn rate) with every actuator inside its limits. When no
such point exists, a second bounded problem minimises the residual instead; the limits its
solution sits on are the ones that bind (e.g. the stern plane at 13.6 deg below ~0.5 m/s, fins only).

python-control's ``find_operating_point`` is not used: it is an unbounded root finder (at 0.25 m/s it
returned a 143 deg stern plane, OCP_NOTES.md) and cannot say "infeasible".
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from ..errors import AuvsymError
from ..model import Model
from ..plant import Plant
from .options import ACTUATOR_SETS

__all__ = ["ACTUATOR_SETS", "OperatingPoint", "TrimInfeasibleError", "trim", "trim_sweep"]

#: Pitch is kept away from the Euler singularity; no REMUS trim comes near it.
_PITCH_LIMIT = np.deg2rad(60.0)
#: Residual (max |x_dot| over the held states) above which a trim is declared infeasible.
_FEASIBLE_TOL = 1e-8


class TrimInfeasibleError(AuvsymError, ValueError):
    """No trim exists within the actuator limits.

    Attributes
    ----------
    closest : OperatingPoint
        The bounded least-residual point (``feasible`` False).
    binding : tuple of str
        Limits the closest point sits on, e.g. ``("delta_s at +13.6 deg (stern_max)",)``.
    """

    def __init__(self, message: str, closest: OperatingPoint):
        super().__init__(message)
        self.closest = closest
        self.binding = closest.binding


@dataclass(frozen=True, eq=False)
class OperatingPoint:
    """A trim point of one model.

    Attributes
    ----------
    model : Model
        The model it is a trim of.
    x : ndarray, shape (n_x,)
        State in ``model.state_names`` order [m/s, rad/s, m, rad].
    u : ndarray, shape (n_u,)
        Inputs in ``model.input_names`` order [RPM, rad, m/s]; currents included.
    speed, depth, turn_rate : float
        The request: surge speed [m/s], depth [m, NED], yaw rate [rad/s] (6DOF only).
    actuators : str
        Key of :data:`ACTUATOR_SETS` trim was allowed to use.
    feasible : bool
        False only for the closest point of an infeasible request.
    residual : float
        max |x_dot| over the held state derivatives [SI units].
    binding : tuple of str
        Actuator or pitch limits the point sits on (human-readable, degrees and RPM).
    """

    model: object = field(repr=False)
    x: np.ndarray
    u: np.ndarray
    speed: float
    depth: float
    turn_rate: float
    actuators: str
    feasible: bool
    residual: float
    binding: tuple[str, ...] = ()

    def state(self, name: str) -> float:
        """Value of one state at the trim.

        Parameters
        ----------
        name : str
            One of ``model.state_names``, e.g. ``"theta"``.

        Returns
        -------
        float
            The value in SI units [m/s, rad/s, m, rad].
        """
        return float(self.x[self.model.state_index(name)])

    def input(self, name: str) -> float:
        """Value of one input at the trim.

        Parameters
        ----------
        name : str
            One of ``model.input_names``, e.g. ``"delta_s"`` or ``"current_x"``.

        Returns
        -------
        float
            The value [RPM, rad, m/s].
        """
        return float(self.u[self.model.input_index(name)])

    def summary(self) -> dict[str, float]:
        """The trim in user units: speed [m/s], depth [m], pitch [deg], fins [deg], RPM, residual."""
        out = {"speed": self.speed, "depth": self.depth, "pitch_deg": float(np.rad2deg(self.state("theta"))),
               "w": self.state("w")}
        for name in self.model.actuator_names:
            value = self.input(name)
            if name.startswith("delta"):
                out[f"{name}_deg"] = float(np.rad2deg(value))
            else:
                out[name] = value
        out["residual"] = self.residual
        return out


class _TrimProblem:
    """The bounded trim NLPs of one model and actuator set, built once and re-solved per request.

    Decision variables: the free states (everything but the requested speed and depth, the fixed
    horizontal position and heading, and the inert roll states) and the allowed actuators. Parameters
    of the NLP: speed, depth, turn rate, the current and the model parameters.
    """

    def __init__(self, model, actuators: str, weights: dict[str, float] | None):
        if actuators not in ACTUATOR_SETS:
            raise ValueError(f"actuators={actuators!r} is not one of {tuple(ACTUATOR_SETS)}")
        unknown = sorted(set(weights or {}) - set(model.actuator_names))
        if unknown:
            raise ValueError(f"trim weights for unknown actuators {unknown}; "
                             f"actuators: {', '.join(model.actuator_names)}")
        bad = {k: w for k, w in (weights or {}).items() if not (np.isfinite(w) and w >= 0)}
        if bad:
            raise ValueError(f"trim weights must be finite and >= 0, got {bad}")
        self.model = model
        self.actuators = actuators
        names = model.state_names
        fixed = {"u", "x", "y", "z", "psi", *model.inert_states}
        self.free_states = [i for i, n in enumerate(names) if n not in fixed]
        allowed = ("n_prop",) + ACTUATOR_SETS[actuators]
        plant = Plant.of(model)
        self.actuators = plant.actuators
        limits = {name: (a.low, a.high) for name, a in plant.actuators.items()}
        # Actuators the vehicle does not have (e.g. CTTs without a thrust law) stay at zero.
        self.free_inputs = [model.input_index(n) for n in model.actuator_names
                            if n in allowed and (n == "n_prop" or plant.actuators[n].available)]
        # Held derivatives: everything but the horizontal position and the inert roll states.
        self.rows = [i for i, n in enumerate(names) if n not in {"x", "y", *model.inert_states}]
        self.psi_row = names.index("psi") if "psi" in names else None
        self.limits = limits
        ode = plant.ode

        nz = len(self.free_states) + len(self.free_inputs)
        z = ca.SX.sym("z", nz)
        request = ca.SX.sym("request", 3 + len(model.current_names) + len(model.param_names))
        speed, depth, turn = request[0], request[1], request[2]
        current = request[3:3 + len(model.current_names)]
        p = request[3 + len(model.current_names):]
        x = ca.SX.zeros(len(names))
        x[model.state_index("u")] = speed
        x[model.state_index("z")] = depth
        for k, i in enumerate(self.free_states):
            x[i] = z[k]
        u = ca.SX.zeros(len(model.input_names))
        for k, i in enumerate(self.free_inputs):
            u[i] = z[len(self.free_states) + k]
        for k, name in enumerate(model.current_names):
            u[model.input_index(name)] = current[k]
        xdot = ode(x, u, p)
        target = ca.SX.zeros(len(self.rows))
        if self.psi_row is not None:
            target[self.rows.index(self.psi_row)] = turn
        residual = xdot[self.rows] - target

        scale = np.ones(nz)
        weight = np.zeros(nz)
        weights = {**{n: 1.0 for n in model.actuator_names}, "n_prop": 1e-3, **(weights or {})}
        for k, i in enumerate(self.free_inputs):
            name = model.input_names[i]
            scale[len(self.free_states) + k] = self.actuators[name].scale
            weight[len(self.free_states) + k] = weights.get(name, 1.0)
        # Effort is the squared normalised *force*: fins act linearly (delta / delta_max)^2, thrusters
        # quadratically (F ~ n|n|, so (n / n_max)^4). With n^2 the split between the two VCTTs would be
        # degenerate (the same total force costs the same). A tiny weight on the free states makes
        # redundant trims (e.g. pitch with CTTs only) unique.
        power = np.array([2.0] * len(self.free_states)
                         + [4.0 if model.input_names[i].startswith("n_") and model.input_names[i] != "n_prop" else 2.0
                            for i in self.free_inputs])
        normalised = z / ca.DM(scale)
        effort = (ca.sum1(ca.DM(weight) * normalised ** ca.DM(power))
                  + 1e-6 * ca.sumsqr(z[:len(self.free_states)]))

        options = {"print_time": False, "ipopt": {"print_level": 0, "tol": 1e-12, "constr_viol_tol": 1e-12,
                                                   "acceptable_iter": 0, "max_iter": 200, "sb": "yes"}}
        self.solver = ca.nlpsol("trim", "ipopt", {"x": z, "p": request, "f": effort, "g": residual}, options)
        self.closest = ca.nlpsol("trim_closest", "ipopt",
                                 {"x": z, "p": request, "f": ca.sumsqr(residual) + 1e-9 * effort}, options)
        self.residual = ca.Function("residual", [z, request], [residual])
        self.effort = ca.Function("effort", [z, request], [effort])
        self.options = options
        self._batches: dict[int, ca.Function] = {}
        self.scale = scale
        lbz, ubz = np.full(nz, -np.inf), np.full(nz, np.inf)
        theta = self.free_states.index(names.index("theta"))
        lbz[theta], ubz[theta] = -_PITCH_LIMIT, _PITCH_LIMIT
        for k, i in enumerate(self.free_inputs):
            lbz[len(self.free_states) + k], ubz[len(self.free_states) + k] = limits[model.input_names[i]]
        self.lbz, self.ubz = lbz, ubz
        self.theta_index = theta

    def request(self, speed, depth, turn_rate, current, params):
        current = np.zeros(len(self.model.current_names)) if current is None else np.asarray(current, float)
        if current.shape != (len(self.model.current_names),):
            raise ValueError(f"current must have {len(self.model.current_names)} entries "
                             f"({', '.join(self.model.current_names)}), got shape {current.shape}")
        return np.concatenate([[speed, depth, turn_rate], current, params])

    def guess(self, speed, turn_rate=0.0):
        z0 = np.zeros(len(self.lbz))
        k = self.free_inputs.index(self.model.input_index("n_prop")) + len(self.free_states)
        # Propeller thrust balances axial drag: c_prop n^2 = -Xuu u^2.
        v = self.model.vehicle
        z0[k] = min(abs(speed) * np.sqrt(-v["Xuu"] / v["c_prop"]), self.ubz[k])
        # VCTTs start pushing the net buoyancy down: at n = 0 their thrust n|n| has zero slope, and an
        # interior-point start there cannot see them.
        vctt = self.actuators.get("n_vctt_fwd")
        n_hold = float(vctt.command_for(max(v["B"] - v["W"], 0.0) / 2)) if vctt is not None else 0.0
        for j, i in enumerate(self.free_inputs):
            if self.model.input_names[i].startswith("n_vctt"):
                z0[len(self.free_states) + j] = min(n_hold, self.ubz[len(self.free_states) + j])
            # Same for the HCTTs in a turn: fwd to starboard, aft to port gives N > 0 (turn to starboard).
            elif self.model.input_names[i] in ("n_hctt_fwd", "n_hctt_aft") and turn_rate:
                sign = np.sign(turn_rate) * (1 if self.model.input_names[i] == "n_hctt_fwd" else -1)
                z0[len(self.free_states) + j] = 1000.0 * sign
        return z0

    def bounds(self, request):
        """Variable bounds for one request."""
        lbz, ubz = self.lbz.copy(), self.ubz.copy()
        n_currents = len(self.model.current_names)
        if request[0] == 0 and not np.any(request[3:3 + n_currents]):
            # Hovering in still water needs no thrust. The propeller's n|n| has zero slope at n = 0, its
            # lower bound: left free, the interior point method stalls there (KKT degenerate). Pinned to
            # [0, 1e-6] RPM (thrust < 1e-16 N) rather than lb = ub, which CasADi would count as an equality
            # and warn about an overconstrained NLP when the fins alone cannot hover.
            k = len(self.free_states) + self.free_inputs.index(self.model.input_index("n_prop"))
            lbz[k], ubz[k] = 0.0, 1e-6
        return lbz, ubz

    def batch(self, requests, guesses):
        """Solve independent requests as one block-separable NLP (one IPOPT call).

        Returns the solutions, shape (n, nz), or None if IPOPT did not report success (then each
        request must be solved on its own).
        """
        n = len(requests)
        if n not in self._batches:
            nz, nr = len(self.lbz), self.residual.size1_in(1)
            Z, R = ca.SX.sym("Z", nz, n), ca.SX.sym("R", nr, n)
            f = ca.sum2(self.effort.map(n)(Z, R))
            g = ca.vec(self.residual.map(n)(Z, R))
            self._batches[n] = ca.nlpsol("trim_batch", "ipopt", {"x": ca.vec(Z), "p": ca.vec(R), "f": f, "g": g},
                                         self.options)
        solver = self._batches[n]
        bounds = [self.bounds(r) for r in requests]
        lbz = np.concatenate([b[0] for b in bounds])
        ubz = np.concatenate([b[1] for b in bounds])
        x0 = np.clip(np.concatenate(guesses), lbz, ubz)
        sol = solver(x0=x0, p=np.concatenate(requests), lbx=lbz, ubx=ubz, lbg=0, ubg=0)
        if not solver.stats()["success"]:
            return None
        return np.asarray(sol["x"]).reshape(n, -1)

    def solve(self, request, z0):
        lbz, ubz = self.bounds(request)
        z0 = np.clip(z0, lbz, ubz)
        sol = self.solver(x0=z0, p=request, lbx=lbz, ubx=ubz, lbg=0, ubg=0)
        z = np.asarray(sol["x"]).ravel()
        res = float(np.max(np.abs(np.asarray(self.residual(z, request)))))
        if res <= _FEASIBLE_TOL:
            return z, res, True
        sol = self.closest(x0=z, p=request, lbx=lbz, ubx=ubz)
        z = np.asarray(sol["x"]).ravel()
        res = float(np.max(np.abs(np.asarray(self.residual(z, request)))))
        return z, res, res <= _FEASIBLE_TOL

    def point(self, z, request, residual, feasible, speed, depth, turn_rate):
        model = self.model
        x = np.zeros(len(model.state_names))
        x[model.state_index("u")], x[model.state_index("z")] = speed, depth
        x[self.free_states] = z[:len(self.free_states)]
        u = np.zeros(len(model.input_names))
        u[self.free_inputs] = z[len(self.free_states):]
        for k, name in enumerate(model.current_names):
            u[model.input_index(name)] = request[3 + k]
        binding = self._binding(z) if not feasible else ()
        return OperatingPoint(model, x, u, float(speed), float(depth), float(turn_rate), self.actuators,
                              bool(feasible), residual, binding)

    def _binding(self, z):
        out = []
        n_s = len(self.free_states)
        for k in range(len(z)):
            span = self.ubz[k] - self.lbz[k] if np.isfinite(self.ubz[k] - self.lbz[k]) else 1.0
            for bound, sign in ((self.ubz[k], "+"), (self.lbz[k], "-")):
                if np.isfinite(bound) and abs(z[k] - bound) <= 1e-4 * span and bound != 0:
                    if k < n_s:
                        out.append(f"pitch at {sign}{np.rad2deg(abs(bound)):.1f} deg")
                    else:
                        actuator = self.actuators[self.model.input_names[self.free_inputs[k - n_s]]]
                        value = f"{np.rad2deg(bound):+.1f} deg" if actuator.units == "rad" else f"{bound:+.0f} RPM"
                        out.append(f"{actuator.name} at {value} ({actuator.limit_key})")
        return tuple(out)


def _problem(model, actuators, weights) -> _TrimProblem:
    key = ("trim", actuators, tuple(sorted((weights or {}).items())))
    return model.memo(key, lambda: _TrimProblem(model, actuators, weights))


def trim(model: Model, speed: float, depth: float = 10.0, *, turn_rate: float = 0.0, actuators: str = "both",
         weights: dict[str, float] | None = None, current: ArrayLike | None = None, params: ArrayLike | None = None,
         allow_infeasible: bool = False) -> OperatingPoint:
    """Trim ``model`` for a steady forward speed, depth and (6DOF) turn rate within the actuator limits.

    Parameters
    ----------
    model : Model
        From :func:`auvsym.build_model` (3DOF or 6DOF, inputs "actuators" or "both").
    speed : float
        Surge speed u [m/s], >= 0 (body frame; equal to the speed through the water without current).
    depth : float
        Depth z [m, NED, positive down].
    turn_rate : float
        Heading rate psi_dot [rad/s] (6DOF only; 0 for straight and level).
    actuators : {"fins", "ctt", "both"}
        Actuators trim may use besides the propeller; the others are held at zero.
    weights : dict, optional
        Weight of each actuator in the effort ``sum w_i (a_i / a_max_i)^2`` (default 1, propeller 1e-3).
        E.g. ``{"n_vctt_fwd": 10, "n_vctt_aft": 10}`` prefers the fins.
    current : array_like, shape (n_current,), optional
        NED current [m/s] in ``model.current_names`` order (3 entries 6DOF, 2 entries 3DOF; default zero).
    params : array_like, shape (n_p,), optional
        Model parameters in ``model.param_names`` order (default ``model.param_values()``).
    allow_infeasible : bool
        Return the closest point (``feasible`` False) instead of raising.

    Returns
    -------
    OperatingPoint

    Raises
    ------
    TrimInfeasibleError
        No trim within the limits; the message names the binding limits.
    """
    if not (np.isfinite(speed) and speed >= 0):
        raise ValueError(f"trim speed must be a finite value >= 0 m/s, got {speed}")
    if not np.isfinite(depth):
        raise ValueError(f"trim depth must be finite (m, positive down), got {depth}")
    if turn_rate and model.dof != 6:
        raise ValueError("trim turn_rate needs the 6DOF model")
    problem = _problem(model, actuators, weights)
    p = model.param_values() if params is None else np.asarray(params, float)
    request = problem.request(speed, depth, turn_rate, current, p)
    z, residual, feasible = problem.solve(request, problem.guess(speed, turn_rate))
    op = problem.point(z, request, residual, feasible, speed, depth, turn_rate)
    if not feasible and not allow_infeasible:
        limits = "; ".join(op.binding) or "no limit is active: the allowed actuators have no authority here"
        raise TrimInfeasibleError(
            f"no trim at {speed:g} m/s, depth {depth:g} m with actuators '{actuators}': residual {residual:.3g}; "
            f"binding: {limits}", op)
    return op


def trim_sweep(model: Model, speeds: ArrayLike, depth: float = 10.0, *, actuators: str = "both",
               weights: dict[str, float] | None = None, progress: bool = False,
               batch: bool = True) -> list[OperatingPoint]:
    """Trim at each speed.

    With ``batch`` all speeds are first solved together as one block-separable NLP (one IPOPT call,
    a few tens of milliseconds for 100 speeds); if that does not succeed (some speed has no trim) or
    ``batch`` is False, each speed is solved on its own, warm-started from the previous one.
    Infeasible speeds give their closest point with ``feasible`` False (no exception).

    Parameters
    ----------
    model : Model
        From :func:`auvsym.build_model`, as for :func:`trim`.
    speeds : array_like, shape (n,)
        Surge speeds [m/s], each finite and >= 0.
    depth : float
        Depth [m, NED].
    actuators : {"fins", "ctt", "both"}
        As in :func:`trim`.
    weights : dict, optional
        As in :func:`trim`.
    progress : bool
        Show a tqdm progress bar (sequential solves).
    batch : bool
        Try the single batched solve first.

    Returns
    -------
    list of OperatingPoint, length n
    """
    problem = _problem(model, actuators, weights)
    p = model.param_values()
    speeds = np.asarray(speeds, dtype=float).ravel()
    if np.any(speeds < 0) or not np.all(np.isfinite(speeds)):
        raise ValueError("trim_sweep speeds must be finite and >= 0 m/s")
    requests = [problem.request(speed, depth, 0.0, None, p) for speed in speeds]
    if batch and speeds.size > 1:
        solutions = problem.batch(requests, [problem.guess(speed) for speed in speeds])
        if solutions is not None:
            points = []
            for speed, request, z in zip(speeds, requests, solutions, strict=True):
                residual = float(np.max(np.abs(np.asarray(problem.residual(z, request)))))
                points.append(problem.point(z, request, residual, residual <= _FEASIBLE_TOL, speed, depth, 0.0))
            if all(op.feasible for op in points):
                return points
    iterator = speeds
    if progress:
        from tqdm import tqdm
        iterator = tqdm(speeds, desc="trim", unit="speed")
    out, z0 = [], None
    n_s = len(problem.free_states)
    for speed, request in zip(iterator, requests, strict=True):
        guess = problem.guess(speed)
        if z0 is not None:
            # Warm start from the previous speed, except the propeller (set by the drag at this speed)
            # and thrusters left at zero (their n|n| has no slope there).
            keep = np.ones(len(z0), dtype=bool)
            keep[n_s + problem.free_inputs.index(model.input_index("n_prop"))] = False
            keep[n_s:] &= np.abs(z0[n_s:]) > 1e-6
            guess[keep] = z0[keep]
        z, residual, feasible = problem.solve(request, np.clip(guess, problem.lbz, problem.ubz))
        z0 = z if feasible else None
        out.append(problem.point(z, request, residual, feasible, speed, depth, 0.0))
    return out
