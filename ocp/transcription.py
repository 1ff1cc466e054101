"""Transcriptions of the vehicle ODE into one-interval CasADi functions (mapped over the horizon).

The optimiser works on the *extended* state ``X = [x_r; a]``: the model's states without the inert
ones (roll locked: p and phi are identically 0 and are dropped) and the actuator values ``a`` in
scaled units (each actuator divided by its limit, so |a| <= 1). The control is the actuator rate
``adot`` [scaled units / s], so actuator values are continuous and piecewise linear and rate limits
are simple bounds. The ocean current is a fixed input of each interval (relative-velocity
hydrodynamics come with the model).

Two transcriptions of one interval of length ``h``:

- :func:`shooting_interval`: explicit RK4 with ``substeps`` sub-steps, ``X_next = F(X, adot, h, c)``;
- :func:`collocation_interval`: Legendre collocation of degree ``d``; the collocation states are extra
  variables of the stage, and the interval returns the end state and the collocation residuals.

Both are SX functions (a few thousand instructions), built once and called N times by the problem.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from auvsym.codegen.functions import rk4
from auvsym.model import Model
from auvsym.plant import Plant

__all__ = ["ExtendedDynamics", "extended_dynamics", "shooting_interval", "collocation_interval", "stable_interval",
           "RK4_SAFE_STEP"]

#: |lambda h| of one RK4 step kept on the vehicle's fastest mode: 70 % of RK4's stability limit on the
#: imaginary axis (2.83), where the REMUS's fastest mode (its pitch oscillation, |lambda| ~ 3.3 rad/s) lies
RK4_SAFE_STEP = 2.0


@dataclass(frozen=True)
class ExtendedDynamics:
    """The reduced model with scaled actuator states, as CasADi functions.

    Attributes
    ----------
    ode : casadi.Function
        ``(X[nX], adot[na], c[nc], p[np]) -> Xdot[nX]`` with ``X = [x_r; a]``: ``x_r`` body velocities
        [m/s, rad/s], NED position [m], Euler angles [rad]; ``a`` scaled actuators; ``adot`` their rates
        [scaled units / s] (so ``Xdot[nx:] = adot``); ``c`` NED current [m/s]; ``p`` the model's
        parameters (``model.param_names`` order).
    state_names : tuple of str
        Names of ``x_r`` (the model's states minus the inert ones): 6DOF ``u v w q r x y z theta psi``,
        3DOF ``u w q x z theta``.
    actuator_names : tuple of str
        Names of ``a`` (``model.actuator_names``).
    actuator_scale : numpy.ndarray, shape (na,)
        Physical value of one scaled unit (RPM or rad): ``a_physical = scale * a``.
    keep : numpy.ndarray of int, shape (nx,)
        Indices of ``x_r`` in the model's full state vector.
    model : auvsym.Model
        The model the ODE was built from (with current inputs).
    """

    ode: ca.Function
    state_names: tuple[str, ...]
    actuator_names: tuple[str, ...]
    actuator_scale: np.ndarray
    keep: np.ndarray
    model: Model

    @property
    def nx(self) -> int:
        """Number of reduced states ``x_r``."""
        return len(self.state_names)

    @property
    def na(self) -> int:
        """Number of actuators ``a`` (and of rates ``adot``)."""
        return len(self.actuator_names)

    @property
    def nX(self) -> int:
        """Size of the extended state ``X = [x_r; a]``, ``nx + na``."""
        return self.nx + self.na

    @property
    def nc(self) -> int:
        """Number of current inputs ``c`` (3 in 6DOF, 2 in 3DOF)."""
        return len(self.model.current_names)

    def full_state(self, x_reduced: np.ndarray) -> np.ndarray:
        """Insert the inert states (zeros) to get the model's full state.

        Parameters
        ----------
        x_reduced : numpy.ndarray, shape (..., nx)
            Reduced states (``state_names`` order) on the last axis.

        Returns
        -------
        numpy.ndarray, shape (..., n_model_states)
            In ``model.state_names`` order, the inert states (p, phi) zero.
        """
        x_reduced = np.asarray(x_reduced, float)
        full = np.zeros(x_reduced.shape[:-1] + (len(self.model.state_names),))
        full[..., self.keep] = x_reduced
        return full


def extended_dynamics(model: Model, actuator_scale: dict[str, float]) -> ExtendedDynamics:
    """Build the extended ODE of ``model`` (an :class:`auvsym.Model` with ``current=True``).

    Parameters
    ----------
    model : auvsym.Model
        Built with ``current=True`` (the default). Its actuator inputs become the scaled states ``a``;
        force inputs, if any, are held at 0.
    actuator_scale : dict
        Actuator name -> physical value of one scaled unit [RPM or rad] (e.g. 2000 RPM, 0.237 rad),
        for every name in ``model.actuator_names``.

    Returns
    -------
    ExtendedDynamics
        The SX ODE of ``X = [x_r; a]`` with the inert states dropped and the actuators scaled.

    Raises
    ------
    ValueError
        The model has no current inputs.
    """
    if not model.current_names:
        raise ValueError("the docking problems need a model built with current=True")
    plant = Plant.of(model)
    keep = np.array([i for i, n in enumerate(model.state_names) if n not in model.inert_states], dtype=int)
    scale = np.array([actuator_scale[n] for n in plant.actuators.names], float)
    nx, na, nc = len(keep), len(scale), len(model.current_names)
    X = ca.SX.sym("X", nx + na)
    adot = ca.SX.sym("adot", na)
    c = ca.SX.sym("c", nc)
    p = ca.SX.sym("p", plant.n_p)
    x_full = ca.SX.zeros(plant.n_x)
    for j, i in enumerate(keep):
        x_full[int(i)] = X[j]
    xdot_full = plant.actuated_ode(x_full, scale * X[nx:], c, p)
    xdot = ca.vertcat(*[xdot_full[int(i)] for i in keep], adot)
    ode = ca.Function("dock_ode", [X, adot, c, p], [xdot], ["X", "adot", "c", "p"], ["Xdot"])
    return ExtendedDynamics(ode=ode, state_names=tuple(model.state_names[i] for i in keep),
                            actuator_names=plant.actuators.names, actuator_scale=scale, keep=keep, model=model)


def shooting_interval(dyn: ExtendedDynamics, params: np.ndarray, substeps: int) -> ca.Function:
    """RK4 over one interval: ``F(X, adot, h, c) -> X_next`` with the vehicle parameters ``params`` fixed.

    Fixing the parameters as numbers lets CasADi fold the constant products (fewer instructions).

    Parameters
    ----------
    dyn : ExtendedDynamics
        The extended ODE.
    params : numpy.ndarray, shape (n_p,)
        The model's parameter values (``model.param_names`` order).
    substeps : int
        RK4 steps of length ``h / substeps`` per interval.

    Returns
    -------
    casadi.Function
        SX ``(X (nX,), adot (na,), h [s], c (nc,) [m/s]) -> X_next (nX,)`` with ``adot`` [scaled units / s]
        held constant over the interval.
    """
    X = ca.SX.sym("X", dyn.nX)
    adot = ca.SX.sym("adot", dyn.na)
    h = ca.SX.sym("h")
    c = ca.SX.sym("c", dyn.nc)
    p = ca.DM(params)

    def f(state):
        return dyn.ode(state, adot, c, p)

    step = h / substeps
    state = X
    for _ in range(substeps):
        state = rk4(f, state, step)
    return ca.Function("dock_rk4", [X, adot, h, c], [state], ["X", "adot", "h", "c"], ["X_next"])


def collocation_interval(dyn: ExtendedDynamics, params: np.ndarray, degree: int) -> ca.Function:
    """Legendre collocation over one interval.

    ``G(X, adot, Xc, h, c) -> (X_next, residual)`` with ``Xc`` the ``degree`` collocation states stacked
    (shape ``degree * nX``); ``residual`` (same shape) must be zero.

    Parameters
    ----------
    dyn : ExtendedDynamics
        The extended ODE.
    params : numpy.ndarray, shape (n_p,)
        The model's parameter values (``model.param_names`` order), fixed as numbers.
    degree : int
        Number of Legendre collocation points per interval.

    Returns
    -------
    casadi.Function
        SX ``(X (nX,), adot (na,), Xc (degree*nX,), h [s], c (nc,) [m/s]) -> (X_next (nX,),
        residual (degree*nX,))``; ``X_next`` is the collocation polynomial at the end of the interval and
        ``residual`` is ``h f(Xc_j) - (polynomial slope at point j)``, in state units.
    """
    tau = np.append(0.0, ca.collocation_points(degree, "legendre"))
    C = np.zeros((degree + 1, degree + 1))
    D = np.zeros(degree + 1)
    for j in range(degree + 1):
        basis = np.poly1d([1.0])
        for r in range(degree + 1):
            if r != j:
                basis *= np.poly1d([1.0, -tau[r]]) / (tau[j] - tau[r])
        D[j] = basis(1.0)
        derivative = np.polyder(basis)
        for r in range(degree + 1):
            C[j, r] = derivative(tau[r])
    X = ca.SX.sym("X", dyn.nX)
    adot = ca.SX.sym("adot", dyn.na)
    Xc = ca.SX.sym("Xc", dyn.nX * degree)
    h = ca.SX.sym("h")
    c = ca.SX.sym("c", dyn.nc)
    p = ca.DM(params)
    points = [X] + [Xc[j * dyn.nX:(j + 1) * dyn.nX] for j in range(degree)]
    residuals = []
    X_end = D[0] * X
    for j in range(1, degree + 1):
        slope = sum(C[r, j] * points[r] for r in range(degree + 1))
        residuals.append(h * dyn.ode(points[j], adot, c, p) - slope)
        X_end = X_end + D[j] * points[j]
    return ca.Function("dock_collocation", [X, adot, Xc, h, c], [X_end, ca.vertcat(*residuals)],
                       ["X", "adot", "Xc", "h", "c"], ["X_next", "residual"])


def collocation_times(degree: int) -> np.ndarray:
    """Fractions of the interval at which the collocation states sit.

    Parameters
    ----------
    degree : int
        Number of Legendre collocation points.

    Returns
    -------
    numpy.ndarray, shape (degree,)
        Points in (0, 1), increasing.
    """
    return np.asarray(ca.collocation_points(degree, "legendre"), float)


def stable_interval(plant: Plant, params: np.ndarray, substeps: int, depth: float,
                    speeds: tuple[float, ...] = (0.0, 0.5, 1.0, 1.5, 2.0, 2.5)) -> float:
    """The longest interval [s] the shooting transcription's RK4 integrates stably on this vehicle.

    ``substeps * RK4_SAFE_STEP / max |lambda|`` with ``lambda`` the eigenvalues of the plant's Jacobian
    ``df/dx`` in straight running at each of ``speeds`` (actuators and current zero). Measured on the
    CAVR REMUS: ``max |lambda|`` = 3.28 rad/s (the pitch oscillation), so 1.22 s with 2 sub-steps, where
    the interval map was seen to diverge above ~1.2 s at 2 m/s.

    Parameters
    ----------
    plant : Plant
        The planning model's plant.
    params : numpy.ndarray, shape (n_p,)
        Its parameter values.
    substeps : int
        RK4 steps per interval.
    depth : float
        Depth [m] of the linearisations (below the surface).
    speeds : tuple of float
        Surge speeds [m/s] of the linearisations.

    Returns
    -------
    float
        [s].
    """
    model = plant.model
    fastest = 0.0
    for speed in speeds:
        x = np.zeros(plant.n_x)
        x[model.state_index("u")], x[model.state_index("z")] = speed, depth
        A = np.array(plant.jacobians(x, np.zeros(plant.n_u), params)[0])
        fastest = max(fastest, float(np.max(np.abs(np.linalg.eigvals(A)))))
    return substeps * RK4_SAFE_STEP / fastest if fastest > 0 else np.inf
