"""Estimating the ocean current from the measured motion: an extended Kalman filter on the plant model.

The MPC (:mod:`auvsym.ocp.mpc`) is not handed the current: it re-plans with this estimate. The filter's
state is the vehicle's reduced state ``x_r`` (the problem's, velocities over ground) and the current
``c`` (NED, a random walk); its model is the planning model's RK4 interval map
(``DockingProblem.interval``) driven by the actuators the vehicle actually ran (their positions and
the rates between samples are known to the vehicle); its measurement is the reduced state (navigation:
DVL bottom lock for the velocities over ground, INS and USBL for attitude and position) with noise
of :data:`MEASUREMENT_STD`. The current acts through the relative velocity in the hydrodynamic forces,
so a current the model did not predict shows in the measured accelerations, and the cross-covariance
carries it into ``c``. Coefficient errors of the true vehicle are absorbed into the estimate too: it
is the current that makes the nominal model fit the measured motion.

Only the horizontal components are estimated; the vertical one stays at its prior. Near a dock the
current is horizontal, and a free vertical component absorbs the heave and buoyancy errors of the true
vehicle instead: on a perturbed plant in the vertical plane it drifted to 0.3 m/s and the MPC chased it
through the funnel wall.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from .problem import DockingProblem

__all__ = ["CurrentEstimator", "MEASUREMENT_STD", "measurement_std"]

#: Measurement noise (standard deviation) by state: positions [m], angles [rad], velocities [m/s, rad/s].
MEASUREMENT_STD = {"position": 0.05, "angle": 0.002, "velocity": 0.01, "rate": 0.002}
_PROCESS_STD = {"position": 1e-3, "angle": 1e-3, "velocity": 1e-2, "rate": 5e-3}  # per sqrt(s): model error
_CURRENT_WALK = 0.01  # m/s per sqrt(s): how fast the current is allowed to change
_CURRENT_PRIOR = 0.3  # m/s: standard deviation of the current before any measurement
ESTIMATED = ("current_x", "current_y")  # the horizontal components (module docstring)


def _kind(name: str) -> str:
    if name in ("x", "y", "z"):
        return "position"
    if name in ("phi", "theta", "psi"):
        return "angle"
    return "rate" if name in ("p", "q", "r") else "velocity"


def measurement_std(problem: DockingProblem) -> np.ndarray:
    """The navigation noise of the extended state (:data:`MEASUREMENT_STD`; the actuators are known exactly).

    Parameters
    ----------
    problem : DockingProblem

    Returns
    -------
    numpy.ndarray, shape (nX,)
        Standard deviations [m, rad, m/s, rad/s; 0 for the scaled actuators].
    """
    return np.r_[[MEASUREMENT_STD[_kind(n)] for n in problem.dyn.state_names], np.zeros(problem.dyn.na)]


@dataclass
class CurrentEstimator:
    """An EKF of the current for one problem (module docstring).

    Parameters
    ----------
    problem : DockingProblem
        The planning model (its interval map) and the state and current names.
    current : numpy.ndarray, shape (nc,), optional
        Prior current [m/s] (default zero).

    Attributes
    ----------
    estimate : numpy.ndarray, shape (nc,)
        The current estimate [m/s], NED (``model.current_names``).
    covariance : numpy.ndarray, shape (nx + ne, nx + ne)
        Of the filter's state ``[x_r; c_e]``, ``c_e`` the ``ne`` estimated components (:data:`ESTIMATED`).
    history : list of numpy.ndarray
        The estimate after each :meth:`update` call.
    """

    problem: DockingProblem
    current: np.ndarray | None = None
    estimate: np.ndarray = field(init=False)
    covariance: np.ndarray = field(init=False)
    history: list = field(init=False, default_factory=list)

    def __post_init__(self):
        dyn = self.problem.dyn
        nx, nc = dyn.nx, dyn.nc
        self.estimate = np.zeros(nc) if self.current is None else np.asarray(self.current, float).copy()
        self._free = [i for i, name in enumerate(self.problem.model.current_names) if name in ESTIMATED]
        self._x = None
        self.covariance = np.diag(np.r_[np.zeros(nx), np.full(len(self._free), _CURRENT_PRIOR ** 2)])
        self._R = np.diag([MEASUREMENT_STD[_kind(n)] ** 2 for n in dyn.state_names])
        self._Q = np.array([_PROCESS_STD[_kind(n)] ** 2 for n in dyn.state_names])
        self._step = self.problem.memo(("current_ekf_step",), lambda: _step_function(self.problem))

    def update(self, X: np.ndarray, h: float) -> np.ndarray:
        """Run the filter over measured samples ``h`` apart (the actuators' rates from their positions).

        Parameters
        ----------
        X : numpy.ndarray, shape (M + 1, nX)
            Measured extended states (reduced state, scaled actuators) at the samples; the first is where
            the last call ended (or the start).
        h : float
            Sample interval [s].

        Returns
        -------
        numpy.ndarray, shape (nc,)
            The current estimate after the last sample [m/s].
        """
        dyn = self.problem.dyn
        nx = dyn.nx
        X = np.asarray(X, float)
        x = X[0, :nx].copy() if self._x is None else self._x
        c, P, free = self.estimate.copy(), self.covariance, self._free
        ne = len(free)
        Q = np.diag(np.r_[self._Q * h, np.full(ne, _CURRENT_WALK ** 2 * h)])
        H = np.hstack([np.eye(nx), np.zeros((nx, ne))])
        F = np.eye(nx + ne)
        for k in range(X.shape[0] - 1):
            adot = (X[k + 1, nx:] - X[k, nx:]) / h
            x_pred, dx, dc = (np.array(v) for v in self._step(np.r_[x, X[k, nx:]], adot, h, c))
            x_pred = x_pred.ravel()
            F[:nx, :nx], F[:nx, nx:] = dx, dc[:, free]
            P = F @ P @ F.T + Q
            innovation = X[k + 1, :nx] - x_pred
            S = H @ P @ H.T + self._R
            K = np.linalg.solve(S, H @ P).T
            state = np.r_[x_pred, c[free]] + K @ innovation
            P = (np.eye(P.shape[0]) - K @ H) @ P
            P = 0.5 * (P + P.T)
            x, c[free] = state[:nx], state[nx:]
        self._x, self.estimate, self.covariance = x, c, P
        self.history.append(c.copy())
        return c.copy()


def _step_function(problem: DockingProblem) -> ca.Function:
    """``(X, adot, h, c) -> (x_r next, d x_r next / d x_r, d x_r next / d c)`` of the problem's RK4 interval map."""
    dyn = problem.dyn
    X, adot, h, c = ca.SX.sym("X", dyn.nX), ca.SX.sym("adot", dyn.na), ca.SX.sym("h"), ca.SX.sym("c", dyn.nc)
    x_next = problem.interval(X, adot, h, c)[:dyn.nx]
    return ca.Function("current_ekf_step", [X, adot, h, c],
                       [x_next, ca.jacobian(x_next, X[:dyn.nx]), ca.jacobian(x_next, c)])
