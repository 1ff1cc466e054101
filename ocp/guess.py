"""Initial guesses: a dynamically consistent one from a simulated line-of-sight autopilot, and the
straight line (the baseline the benchmarks compare against).

The autopilot (a guess generator, not a controller to fly): speed scheduled down from the initial
speed to the entry speed over the last ``SLOW_DOWN`` metres; heading along a line of sight to the
dock axis; pitch along a line of sight to the dock depth; fins and cross-tunnel thrusters both
steer (PD laws, forces mapped to RPM through ``F = k n|n|``); actuators follow their commands with a
first-order lag within their rate limits. It is one CasADi ``mapaccum`` call over the whole run.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from .transcription import collocation_times

__all__ = ["autopilot_guess", "straight_line_guess", "SLOW_DOWN"]

SLOW_DOWN = 15.0  # m: distance over which the scheduled speed falls to the entry speed
_DT = 0.1  # s: simulation step
_TAU = 0.5  # s: actuator lag


def _rpm(force, k):
    """RPM that give ``force`` [N] through ``F = k n|n|`` (k > 0)."""
    return ca.sign(force) * ca.sqrt(ca.fabs(force) / k)


def _autopilot(problem, X, c):
    """Actuator commands (scaled) of the autopilot at extended state ``X`` (SX)."""
    sc, dyn, veh = problem.scenario, problem.dyn, problem.vehicle
    get = {n: X[problem.index(n)] for n in dyn.state_names}
    along, lateral, vertical, heading, pitch = problem.dock_frame(X)
    d = -along
    entry = 0.5 * (sc.terminal["speed_min"] + sc.terminal["speed_max"])
    speed = entry + (max(sc.initial["speed"], entry) - entry) * ca.fmin(ca.fmax(d / SLOW_DOWN, 0), 1)
    n_trim = speed * math.sqrt(-veh["Xuu"] / veh["c_prop"])
    commands = {"n_prop": n_trim + 1500.0 * (speed - get["u"])}
    lookahead = ca.fmin(ca.fmax(0.5 * d, 4.0), 20.0)
    theta_des = ca.fmin(ca.fmax(ca.atan2(vertical, lookahead), -0.35), 0.35)
    e_theta = theta_des - pitch
    commands["delta_s"] = -2.0 * e_theta + 1.0 * get["q"]
    arm = veh["x_ctt_fwd"] - veh["x_ctt_aft"]
    heave = -20.0 * vertical - 40.0 * get["w"] + (veh["B"] - veh["W"])
    moment = 40.0 * e_theta - 40.0 * get["q"]
    commands["n_vctt_fwd"] = _rpm(heave / 2 - moment / arm, veh["k_down"])
    commands["n_vctt_aft"] = _rpm(heave / 2 + moment / arm, veh["k_down"])
    if sc.dof == 6:
        psi_des = sc.dock["heading"] + ca.atan2(-lateral, lookahead)
        e_psi = psi_des - get["psi"]
        commands["delta_r"] = -2.0 * e_psi + 1.0 * get["r"]
        yaw = 40.0 * e_psi - 40.0 * get["r"]
        sway = -10.0 * lateral - 20.0 * get["v"]
        commands["n_hctt_fwd"] = _rpm(sway / 2 + yaw / arm, veh["k_hctt"])
        commands["n_hctt_aft"] = _rpm(sway / 2 - yaw / arm, veh["k_hctt"])
    scale = dyn.actuator_scale
    return ca.vertcat(*[commands[n] / scale[j] for j, n in enumerate(dyn.actuator_names)])


def simulate_autopilot(problem, x0=None, current=None, duration=None):
    """Simulate the autopilot from ``x0`` (reduced state) in ``current``.

    Returns
    -------
    t : numpy.ndarray, shape (M+1,)
    X : numpy.ndarray, shape (M+1, nX)
        Extended states (reduced state, scaled actuators).
    """
    dyn = problem.dyn
    x0 = problem.initial_state() if x0 is None else np.asarray(x0, float)
    current = problem.current() if current is None else np.asarray(current, float)
    duration = problem.scenario.time["max"] if duration is None else duration
    steps = int(min(math.ceil(duration / _DT), 4000))
    X = ca.SX.sym("X", dyn.nX)
    c = ca.SX.sym("c", dyn.nc)
    a = X[dyn.nx:]
    command = ca.fmin(ca.fmax(_autopilot(problem, X, c), problem.a_low), problem.a_high)
    adot = ca.fmin(ca.fmax((command - a) / _TAU, -problem.rate_limit), problem.rate_limit)
    step = problem.interval(X, adot, _DT, c)
    step_fn = ca.Function("autopilot_step", [X, c], [step])
    rollout = step_fn.mapaccum("autopilot_rollout", steps)
    # the run starts with the actuators at the autopilot's first command (the vehicle is under way)
    first = ca.Function("autopilot_command", [X, c], [command])
    a0 = np.array(first(np.r_[x0, np.zeros(dyn.na)], current)).ravel()
    X0 = np.r_[x0, a0]
    traj = np.array(rollout(X0, current)).T
    return np.arange(steps + 1) * _DT, np.vstack([X0, traj])


def autopilot_guess(problem, x0=None, current=None) -> np.ndarray:
    """Decision vector from the autopilot run, cut where it crosses the dock plane (or comes closest)."""
    t, X = simulate_autopilot(problem, x0, current)
    along = problem.dock_frame(X)[0]
    crossed = np.nonzero(along >= 0)[0]
    if crossed.size and crossed[0] > 0:
        i = crossed[0]
        T = t[i - 1] + (t[i] - t[i - 1]) * (-along[i - 1]) / (along[i] - along[i - 1])
    else:
        T = t[int(np.argmax(along))]
    sc = problem.scenario
    T = sc.final_time if sc.final_time is not None else float(np.clip(T, sc.time["min"], sc.time["max"]))
    return _resample(problem, t, X, T)


def _resample(problem, t, X, T):
    lay = problem.layout
    nodes = np.linspace(0.0, T, lay.N + 1)
    Xk = np.column_stack([np.interp(nodes, t, X[:, j]) for j in range(X.shape[1])])
    h = T / lay.N
    adot = np.clip(np.diff(Xk[:, problem.dyn.nx:], axis=0) / h, -problem.rate_limit, problem.rate_limit)
    Xc = None
    if lay.ncol:
        taus = collocation_times(problem.degree)
        Xc = np.hstack([np.column_stack([np.interp(nodes[:-1] + tau * h, t, X[:, j]) for j in range(X.shape[1])])
                        for tau in taus])
    return lay.join(Xk, T, adot, Xc)


def straight_line_guess(problem, x0=None) -> np.ndarray:
    """The naive guess: a straight line from the start to the dock at constant speed, actuators at 0."""
    dyn = problem.dyn
    x0 = problem.initial_state() if x0 is None else np.asarray(x0, float)
    goal = x0.copy()
    sc = problem.scenario
    for name, value in (("x", sc.dock["x"]), ("y", sc.dock["y"]), ("z", sc.dock["depth"]),
                        ("psi", sc.dock["heading"]), ("theta", 0.0)):
        if name in dyn.state_names:
            goal[dyn.state_names.index(name)] = value
    distance = float(np.linalg.norm((goal - x0)[[dyn.state_names.index(n) for n in ("x", "y", "z")
                                                  if n in dyn.state_names]]))
    speed = max(0.5 * (sc.initial["speed"] + sc.terminal["speed_max"]), 0.2)
    T = sc.final_time or float(np.clip(distance / speed, sc.time["min"], sc.time["max"]))
    t = np.array([0.0, T])
    X = np.vstack([np.r_[x0, np.zeros(dyn.na)], np.r_[goal, np.zeros(dyn.na)]])
    return _resample(problem, t, X, T)
