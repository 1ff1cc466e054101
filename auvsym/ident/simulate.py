"""Open-loop rollouts of a Model on logged inputs (RK4 per sample interval, zero-order hold), in CasADi.

Used to predict a log for validation, to make synthetic missions for tests and benchmarks, and by
the single-shooting baseline. One CasADi call per rollout (``mapaccum``), no Python loop per step.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from ..codegen.functions import rk4
from ..codegen.translate import CasadiModel
from ..model import Model
from .log import MissionLog

__all__ = ["rk4_step", "input_matrix", "initial_state", "rollout", "rollout_with_resets", "simulate_log"]


def _cached(kind: str, model: Model, *args):
    """The CasADi Function ``kind`` of ``model``, built once per model (see :meth:`Model.memo`)."""
    builder = {"step": _build_rk4_step, "rollout": _build_rollout, "resets": _build_resets}[kind]
    return model.memo(("ident", kind, *args), lambda: builder(model, *args))


def rk4_step(model: Model) -> ca.Function:
    """One classical RK4 step of ``model`` as a CasADi Function (memoised per model).

    Parameters
    ----------
    model : Model
        From :func:`auvsym.build_model`.

    Returns
    -------
    casadi.Function
        ``step(x, u, h, p) -> x_next``, shapes (n_x,), (n_u,), scalar [s], (n_p,) -> (n_x,), with
        ``u`` held constant over the step of length ``h``.
    """
    return _cached("step", model)


def _build_rk4_step(model: Model) -> ca.Function:
    cm = CasadiModel(model)
    ode = ca.Function("ode", [cm.x, cm.u, cm.p], [cm.xdot])
    x, u, p = cm.x, cm.u, cm.p
    h = ca.SX.sym("h")
    return ca.Function("rk4_step", [x, u, h, p], [rk4(lambda state: ode(state, u, p), x, h)],
                       ["x", "u", "h", "p"], ["x_next"])


def input_matrix(model: Model, log: MissionLog) -> np.ndarray:
    """Model inputs at each sample, shape (n_u, n): logged actuator commands, zero where not logged.

    Parameters
    ----------
    model : Model
        From :func:`auvsym.build_model`.
    log : MissionLog
        The logged mission (n samples), in model units.

    Returns
    -------
    ndarray, shape (n_u, n)
        Inputs in ``model.input_names`` order [RPM, rad, m/s]; ocean current zero.

    Raises
    ------
    ValueError
        If the log commands an actuator the model does not have (e.g. the rudder in 3DOF).
    """
    out = np.zeros((len(model.input_names), len(log)))
    for name, values in log.actuators.items():
        if name in model.input_names:
            out[model.input_index(name)] = values
        elif np.any(values != 0):
            raise ValueError(f"{log.source}: the log commands {name}, which the {model.dof}DOF model has no "
                             f"input for (inputs: {', '.join(model.input_names)}); use dof=6")
    return out


def initial_state(model: Model, log: MissionLog, index: int = 0) -> np.ndarray:
    """State at sample ``index`` from the measured track (the nearest logged sample of each channel).

    Parameters
    ----------
    model : Model
        From :func:`auvsym.build_model`.
    log : MissionLog
        The logged mission, in model units.
    index : int
        Sample number (0 = first sample).

    Returns
    -------
    ndarray, shape (n_x,)
        State in ``model.state_names`` order [m/s, rad/s, m, rad]; unmeasured states are zero.
    """
    x0 = np.zeros(len(model.state_names))
    for name, values in log.track.items():
        logged = np.flatnonzero(np.isfinite(values))
        if name in model.state_names and logged.size:
            x0[model.state_index(name)] = values[logged[np.argmin(np.abs(logged - index))]]
    return x0


def _build_rollout(model: Model, steps: int) -> ca.Function:
    return rk4_step(model).mapaccum("rollout", steps)


def rollout(model: Model, x0: ArrayLike, inputs: ArrayLike, time: ArrayLike, p: ArrayLike) -> np.ndarray:
    """States at every sample time, starting from ``x0`` at ``time[0]``.

    Parameters
    ----------
    model : Model
        From :func:`auvsym.build_model`.
    x0 : array_like, shape (n_x,)
        State at ``time[0]`` [m/s, rad/s, m, rad].
    inputs : array_like, shape (n_u, n)
        Inputs at each sample, held until the next sample.
    time : array_like, shape (n,)
        Sample times [s], strictly increasing.
    p : array_like, shape (n_p,)
        Parameters in ``model.param_names`` order.

    Returns
    -------
    ndarray, shape (n_x, n)
        State at each sample time; column 0 is ``x0``.
    """
    time = np.asarray(time, dtype=float)
    steps = len(time) - 1
    inputs = np.asarray(inputs, dtype=float)
    p = np.asarray(p, dtype=float).reshape(-1, 1)
    fn = _cached("rollout", model, steps)
    states = fn(np.asarray(x0, dtype=float), inputs[:, :-1], np.diff(time).reshape(1, -1), np.repeat(p, steps, axis=1))
    return np.hstack([np.asarray(x0, dtype=float).reshape(-1, 1), np.asarray(states)])


def _build_resets(model: Model, steps: int) -> ca.Function:
    nx = len(model.state_names)
    x, y, mask = ca.SX.sym("x", nx), ca.SX.sym("y", nx), ca.SX.sym("mask", nx)
    u, h, p = ca.SX.sym("u", len(model.input_names)), ca.SX.sym("h"), ca.SX.sym("p", len(model.param_names))
    start = mask * y + (1 - mask) * x
    step = ca.Function("reset_step", [x, u, h, p, y, mask], [rk4_step(model)(start, u, h, p)])
    return step.mapaccum("rollout_with_resets", steps)


def rollout_with_resets(model: Model, x0: ArrayLike, inputs: ArrayLike, time: ArrayLike, p: ArrayLike,
                        values: ArrayLike, mask: ArrayLike) -> np.ndarray:
    """Like :func:`rollout`, but before each step the states where ``mask`` is 1 are set to ``values``.

    Parameters
    ----------
    model : Model
        From :func:`auvsym.build_model`.
    x0 : array_like, shape (n_x,)
        State at ``time[0]`` [m/s, rad/s, m, rad].
    inputs : array_like, shape (n_u, n)
        Inputs at each sample, held until the next sample.
    time : array_like, shape (n,)
        Sample times [s], strictly increasing.
    p : array_like, shape (n_p,)
        Parameters in ``model.param_names`` order.
    values, mask : array_like, shape (n_x, n)
        Replacement values and 0/1 mask per sample (the last column is not used).

    Returns
    -------
    ndarray, shape (n_x, n)
        State at each sample before its replacement.
    """
    time = np.asarray(time, dtype=float)
    steps = len(time) - 1
    p = np.asarray(p, dtype=float).reshape(-1, 1)
    fn = _cached("resets", model, steps)
    states = fn(np.asarray(x0, dtype=float), np.asarray(inputs, dtype=float)[:, :-1], np.diff(time).reshape(1, -1),
                np.repeat(p, steps, axis=1), np.asarray(values, dtype=float)[:, :-1],
                np.asarray(mask, dtype=float)[:, :-1])
    return np.hstack([np.asarray(x0, dtype=float).reshape(-1, 1), np.asarray(states)])


def simulate_log(model: Model, log: MissionLog, p: ArrayLike | None = None, x0: ArrayLike | None = None) -> np.ndarray:
    """Roll ``model`` out on the log's commands from its first measured state (or ``x0``).

    Parameters
    ----------
    model : Model
        From :func:`auvsym.build_model`.
    log : MissionLog
        The logged mission (n samples), in model units.
    p : array_like, shape (n_p,), optional
        Parameters in ``model.param_names`` order; default the model's vehicle values.
    x0 : array_like, shape (n_x,), optional
        Initial state; default :func:`initial_state` of the log.

    Returns
    -------
    ndarray, shape (n_x, n)
        Predicted state at each sample time.

    Raises
    ------
    ValueError
        The log commands an actuator the model does not have.
    """
    p = model.param_values() if p is None else p
    x0 = initial_state(model, log) if x0 is None else x0
    return rollout(model, x0, input_matrix(model, log), log.time, p)
