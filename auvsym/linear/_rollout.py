"""A minimal private closed-loop simulation: fixed-step RK4 of the model with a discrete depth PID.

One CasADi call rolls out the whole horizon (``mapaccum``); it exists to verify linear designs on the
nonlinear model, not as the project's simulator. The plant step is the model's shared compiled RK4
step (:func:`auvsym.codegen.generated_model.generated`, the step its C rollout loops over); the loop
is not that C rollout because the input of each step depends on the state the step starts from.

The PID acts on the depth error ``e = z_ref - z`` [m] at every step of length ``dt``:
``c = Kp e + Ki I + D`` with ``I`` the clamped integral of e and ``D`` the backward-Euler
discretisation of ``-Kd s / (Tf s + 1)`` applied to the measured depth (derivative on measurement:
no kick on a reference step). The command ``c`` moves the actuators along ``direction`` from their
trim values, ``u = clip(u_trim + u_offset + direction c, lower, upper)``; the integral stops growing
while the command is saturated in the direction of the error (anti-windup by clamping).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..codegen.generated_model import generated
from .operating_point import actuator_limits

__all__ = ["closed_loop_rollout"]


def _rollout_function(model, dt, steps):
    return model.memo(("linear_rollout", float(dt), int(steps)), lambda: _build_rollout(model, dt, steps))


def _build_rollout(model, dt, steps):
    n_x, n_u, n_p = len(model.state_names), len(model.input_names), len(model.param_names)
    plant_step = generated(model).functions["step"]  # compiled C, called from the SX graph (not inlined)
    iz = model.state_index("z")
    # Augmented state: vehicle state, integral, filtered derivative term, previous depth.
    xa = ca.SX.sym("xa", n_x + 3)
    theta = ca.SX.sym("theta", 5 + 4 * n_u + n_p)
    z_ref, kp, ki, kd, tf = (theta[i] for i in range(5))
    direction, u_trim, lower, upper = (theta[5 + k * n_u: 5 + (k + 1) * n_u] for k in range(4))
    p = theta[5 + 4 * n_u:]
    x, integral, deriv, z_prev = xa[:n_x], xa[n_x], xa[n_x + 1], xa[n_x + 2]
    z = x[iz]
    e = z_ref - z
    deriv_new = (tf * deriv - kd * (z - z_prev)) / (tf + dt)
    c = kp * e + ki * integral + deriv_new
    u_raw = u_trim + direction * c
    u = ca.fmin(ca.fmax(u_raw, lower), upper)
    saturated = ca.sum1(ca.fabs(u - u_raw)) > 1e-12
    integral_new = integral + ca.if_else(ca.logic_and(saturated, e * c > 0), 0, e * dt)
    x_next = plant_step(x, u, p, dt)
    step = ca.Function("closed_loop_step", [xa, theta], [ca.vertcat(x_next, integral_new, deriv_new, z), u])
    xa0 = ca.MX.sym("xa0", n_x + 3)
    th = ca.MX.sym("theta", theta.shape[0])
    trajectory, commands = step.mapaccum(steps)(xa0, ca.repmat(th, 1, steps))
    return ca.Function("closed_loop_rollout", [xa0, th], [trajectory, commands])


def closed_loop_rollout(model, op, *, z_ref: float, gains=(0.0, 0.0, 0.0), tf: float = 0.1, direction=None,
                        u_offset=None, duration: float = 60.0, dt: float = 0.05) -> dict[str, np.ndarray]:
    """Simulate the nonlinear model from ``op`` under a discrete depth PID (or open loop with zero gains).

    Parameters
    ----------
    model : Model
    op : OperatingPoint
        Initial state and trim inputs.
    z_ref : float
        Depth reference [m, NED].
    gains : (float, float, float)
        Kp [cmd/m], Ki [cmd/(m s)], Kd [cmd s/m] in the units of ``direction``'s command.
    tf : float
        Derivative filter time constant [s].
    direction : array_like, shape (n_u,), optional
        Input change per unit command (e.g. 1 on both VCTTs for an RPM command); default zero.
    u_offset : array_like, shape (n_u,), optional
        Constant input change from trim (an open-loop step); default zero.
    duration, dt : float
        Horizon and step [s].

    Returns
    -------
    dict
        ``t`` shape (N+1,) [s]; ``x`` shape (N+1, n_x); ``u`` shape (N, n_u) applied inputs.
    """
    steps = int(round(duration / dt))
    n_u = len(model.input_names)
    limits = _input_limits(model)
    direction = np.zeros(n_u) if direction is None else np.asarray(direction, float)
    u_trim = op.u + (np.zeros(n_u) if u_offset is None else np.asarray(u_offset, float))
    theta = np.concatenate([[z_ref, *gains, tf], direction, u_trim, limits[0], limits[1], model.param_values()])
    xa0 = np.concatenate([op.x, [0.0, 0.0, op.state("z")]])
    trajectory, commands = _rollout_function(model, dt, steps)(xa0, theta)
    x = np.vstack([op.x, np.asarray(trajectory)[: len(op.x)].T])
    return {"t": np.arange(steps + 1) * dt, "x": x, "u": np.asarray(commands).T}


def _input_limits(model):
    lower = np.full(len(model.input_names), -np.inf)
    upper = np.full(len(model.input_names), np.inf)
    for name, (lo, hi) in actuator_limits(model).items():
        lower[model.input_index(name)], upper[model.input_index(name)] = lo, hi
    # CasADi needs finite bounds in fmin/fmax arithmetic; currents and forces are not limited.
    return np.nan_to_num(lower, neginf=-1e30), np.nan_to_num(upper, posinf=1e30)
