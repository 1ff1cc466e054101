"""The closed loop as one CasADi Function: autopilots + guidance + current + saturation + RK4 step.

``step(x, z, c, p, g) -> (x_next, z_next, u)`` advances the vehicle state ``x`` and the controller
state ``z`` by one fixed step under the held commands ``c``; ``p`` are the model parameters and ``g``
the loop settings (gains, limits, rates, mode switches, waypoints, current profile), so one compiled
library serves every mission with the same number of waypoints and current-profile breakpoints.
Rollouts are ``mapaccum`` blocks of that step, compiled with :func:`auvsym.codegen.compile_function`.
"""

from __future__ import annotations

import itertools

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from ..codegen import compile_function
from ..codegen.functions import rk4
from ..codegen.translate import CasadiModel
from ..model import Model
from .autopilots import pid, speed_weight, wrap_angle
from .guidance import los_guidance

__all__ = ["COMMAND_NAMES", "CONTROLLER_NAMES", "SETTING_NAMES", "setting_names", "closed_loop_step", "rollout",
           "mass_inverse"]

#: Rows of the command vector ``c`` (SI: RPM, m, rad, m/s).
COMMAND_NAMES = ("n_prop", "depth_cmd", "heading_cmd", "speed_cmd", "delta_s", "delta_r", "n_vctt_fwd",
                 "n_vctt_aft", "n_hctt_fwd", "n_hctt_aft", "current_x", "current_y", "current_z")
#: Rows of the controller state ``z``: integrals, held outputs, sample phases, guidance, and the depth and
#: heading goals used over the last step (commands or guidance).
CONTROLLER_NAMES = ("int_fin", "int_vctt", "int_rudder", "int_hctt", "int_speed", "held_delta_s", "held_vctt",
                    "held_delta_r", "held_hctt", "held_prop", "phase_depth", "phase_heading", "phase_speed",
                    "waypoint", "done", "goal_depth", "goal_heading")
#: Rows of the settings vector ``g`` before the waypoint and current-profile tables.
SETTING_NAMES = ("dt", "k_depth", "k_heading", "k_speed", "fin_law", "vctt_law", "vctt_blend", "rudder_on",
                 "hctt_on", "hctt_blend", "speed_on", "guidance_on", "dive_Kp", "dive_Ki", "dive_Kd", "vctt_Kp",
                 "vctt_Ki", "vctt_Kd", "prestero_Kp_theta", "prestero_tau_d", "prestero_gamma", "pitch_max",
                 "rudder_Kp", "rudder_Ki", "rudder_Kd", "hctt_Kp", "hctt_Ki", "hctt_Kd", "speed_Kp", "speed_Ki",
                 "ctt_full_speed", "ctt_off_speed", "los_lookahead", "acceptance_radius", "stern_max",
                 "rudder_max", "prop_min", "prop_max", "vctt_min", "vctt_max", "hctt_min", "hctt_max")



def setting_names(n_velocities: int, n_waypoints: int, n_profile: int) -> tuple[str, ...]:
    """All rows of ``g``: the settings, the inverse mass matrix (column-major), waypoint rows (start point
    first), then the current profile.

    Parameters
    ----------
    n_velocities : int
        Body velocities of the model (6 for 6DOF, 3 for 3DOF): the inverse mass matrix is
        n_velocities x n_velocities.
    n_waypoints : int
        Rows of the waypoint table including the start point (3 settings each).
    n_profile : int
        Breakpoints of the current depth profile (4 settings each).
    """
    minv = tuple(f"minv_{i}_{j}" for j in range(n_velocities) for i in range(n_velocities))
    wp = tuple(f"wp{i}_{axis}" for i in range(n_waypoints) for axis in ("north", "east", "depth"))
    prof = tuple(f"prof{i}_{axis}" for i in range(n_profile) for axis in ("depth", "north", "east", "down"))
    return SETTING_NAMES + minv + wp + prof


def _clip(value, low, high):
    return ca.fmin(ca.fmax(value, low), high)


def _profile(depth, rows):
    """Piecewise-linear current profile in depth, held outside its range; rows = (depth, n, e, d) SX."""
    if not rows:
        return [0, 0, 0]
    out = [rows[0][1 + i] for i in range(3)]
    for a, b in itertools.pairwise(rows):
        span = _clip(depth, a[0], b[0]) - a[0]
        for i in range(3):
            out[i] = out[i] + (b[1 + i] - a[1 + i]) / (b[0] - a[0]) * span
    return out


def closed_loop_step(model: Model, n_waypoints: int = 0, n_profile: int = 0) -> ca.Function:
    """The one-step closed-loop map of ``model`` (SX Function, see the module docstring).

    Parameters
    ----------
    model : Model
        6DOF or 3DOF model with actuator and current inputs.
    n_waypoints : int
        Rows of the waypoint table including the start point (0 or >= 2).
    n_profile : int
        Breakpoints of the current depth profile (0 or >= 1).
    """
    missing = {"n_prop", "delta_s", "n_vctt_fwd", "n_vctt_aft"} - set(model.input_names)
    if missing or not model.current_names:
        raise ValueError("the simulator needs a model built with actuator and current inputs "
                         "(build_model(..., inputs='actuators' or 'both', current=True))")
    cm = CasadiModel(model)
    n_nu = len(model.velocity_names)
    names = setting_names(n_nu, n_waypoints, n_profile)
    x = ca.SX.sym("x", len(model.state_names))
    z = ca.SX.sym("z", len(CONTROLLER_NAMES))
    c = ca.SX.sym("c", len(COMMAND_NAMES))
    p = ca.SX.sym("p", len(model.param_names))
    g = ca.SX.sym("g", len(names))
    X = {n: x[i] for i, n in enumerate(model.state_names)}
    Z = {n: z[i] for i, n in enumerate(CONTROLLER_NAMES)}
    C = {n: c[i] for i, n in enumerate(COMMAND_NAMES)}
    G = {n: g[i] for i, n in enumerate(names)}
    # The mass matrix depends on the parameters only: its inverse comes in with the settings, computed
    # once per run by mass_inverse (the per-step symbolic solve would cost a third of the step).
    start = len(SETTING_NAMES)
    minv = ca.reshape(g[start:start + n_nu * n_nu], n_nu, n_nu)
    ode = ca.Function("ode", [cm.x, cm.u, cm.p, cm_minv := ca.SX.sym("minv", n_nu, n_nu)],
                      [ca.vertcat(ca.mtimes(cm_minv, cm.forcing), cm.xdot[n_nu:])])
    P = {n: p[i] for i, n in enumerate(model.param_names)}
    zero = ca.SX(0)
    state = lambda name: X.get(name, zero)  # noqa: E731 (3DOF has no v, r, psi, ...)
    kin = ca.Function("kin", [cm.x], [cm.xdot[n_nu:]])
    rates = dict(zip(model.state_names[n_nu:], ca.vertsplit(kin(x)), strict=True))
    z_rate = rates["z"]
    psi_rate = rates.get("psi", zero)
    dt = G["dt"]
    u_fwd = state("u")

    # ---------------------------------------------------------------- guidance (LOS + depth schedule)
    depth_cmd, heading_cmd = C["depth_cmd"], C["heading_cmd"]
    active_next, done_now = Z["waypoint"], zero
    if n_waypoints >= 2:
        table = [ca.vertcat(*(G[f"wp{i}_{a}"] for a in ("north", "east", "depth"))) for i in range(n_waypoints)]
        h_los, d_los, active_next, done_now = los_guidance(state("x"), state("y"), Z["waypoint"], table,
                                                            G["los_lookahead"], G["acceptance_radius"])
        on = G["guidance_on"] > 0.5
        depth_cmd = ca.if_else(on, d_los, depth_cmd)
        heading_cmd = ca.if_else(on, h_los, heading_cmd)

    # ---------------------------------------------------------------- depth: fins and VCTTs
    sample_d = Z["phase_depth"] < 0.5
    period_d = G["k_depth"] * dt
    err = depth_cmd - state("z")
    err_rate = -z_rate
    fin_pid, _, int_fin = pid(err, err_rate, Z["int_fin"], G["dive_Kp"], G["dive_Ki"], G["dive_Kd"],
                              -G["stern_max"], G["stern_max"], period_d, sample_d)
    gamma = G["prestero_gamma"]
    theta_d = _clip(gamma * err, -G["pitch_max"], G["pitch_max"])
    theta_d_rate = ca.if_else(ca.fabs(gamma * err) < G["pitch_max"], gamma * err_rate, 0)
    fin_prestero = _clip(-G["prestero_Kp_theta"] * ((theta_d - state("theta"))
                                                    + G["prestero_tau_d"] * (theta_d_rate - state("q"))),
                         -G["stern_max"], G["stern_max"])
    fin_law = G["fin_law"]
    fin_out = ca.if_else(fin_law > 1.5, fin_prestero, fin_pid)
    int_fin = ca.if_else(ca.logic_and(fin_law > 0.5, fin_law < 1.5), int_fin, Z["int_fin"])
    w_vctt = ca.if_else(G["vctt_blend"] > 0.5, speed_weight(u_fwd, G["ctt_full_speed"], G["ctt_off_speed"]), 1)
    vctt_lin, vctt_raw, int_vctt = pid(err, err_rate, Z["int_vctt"], G["vctt_Kp"], G["vctt_Ki"], G["vctt_Kd"],
                                       G["vctt_min"], G["vctt_max"], period_d, sample_d, w_vctt)
    vctt_bang = ca.if_else(vctt_raw > 0, G["vctt_max"], ca.if_else(vctt_raw < 0, G["vctt_min"], 0))
    vctt_out = w_vctt * ca.if_else(G["vctt_law"] > 1.5, vctt_bang, vctt_lin)
    int_vctt = ca.if_else(G["vctt_law"] > 0.5, int_vctt, Z["int_vctt"])
    held_ds = ca.if_else(sample_d, fin_out, Z["held_delta_s"])
    held_vctt = ca.if_else(sample_d, vctt_out, Z["held_vctt"])

    # ---------------------------------------------------------------- heading: rudder and HCTTs
    sample_h = Z["phase_heading"] < 0.5
    period_h = G["k_heading"] * dt
    err_h = wrap_angle(heading_cmd - state("psi"))
    rud_pid, _, int_rud = pid(err_h, -psi_rate, Z["int_rudder"], G["rudder_Kp"], G["rudder_Ki"], G["rudder_Kd"],
                              -G["rudder_max"], G["rudder_max"], period_h, sample_h)
    int_rud = ca.if_else(G["rudder_on"] > 0.5, int_rud, Z["int_rudder"])
    w_hctt = ca.if_else(G["hctt_blend"] > 0.5, speed_weight(u_fwd, G["ctt_full_speed"], G["ctt_off_speed"]), 1)
    hctt_pid, _, int_hctt = pid(err_h, -psi_rate, Z["int_hctt"], G["hctt_Kp"], G["hctt_Ki"], G["hctt_Kd"],
                                G["hctt_min"], G["hctt_max"], period_h, sample_h, w_hctt)
    int_hctt = ca.if_else(G["hctt_on"] > 0.5, int_hctt, Z["int_hctt"])
    held_dr = ca.if_else(sample_h, -rud_pid, Z["held_delta_r"])
    held_hctt = ca.if_else(sample_h, w_hctt * hctt_pid, Z["held_hctt"])

    # ---------------------------------------------------------------- speed
    sample_s = Z["phase_speed"] < 0.5
    feed_forward = C["speed_cmd"] * ca.sqrt(-P["Xuu"] / P["c_prop"])
    spd, _, int_spd = pid(C["speed_cmd"] - u_fwd, 0, Z["int_speed"], G["speed_Kp"], G["speed_Ki"], 0,
                          G["prop_min"] - feed_forward, G["prop_max"] - feed_forward, G["k_speed"] * dt, sample_s)
    int_spd = ca.if_else(G["speed_on"] > 0.5, int_spd, Z["int_speed"])
    held_prop = ca.if_else(sample_s, feed_forward + spd, Z["held_prop"])

    # ---------------------------------------------------------------- actuator inputs (saturated)
    def pick(flag, held, direct, low, high):
        return ca.if_else(G[flag] > 0.5, held, _clip(direct, low, high))

    fins_on, vctt_on = fin_law > 0.5, G["vctt_law"] > 0.5
    act = {
        "n_prop": pick("speed_on", held_prop, C["n_prop"], G["prop_min"], G["prop_max"]),
        "delta_s": ca.if_else(fins_on, held_ds, _clip(C["delta_s"], -G["stern_max"], G["stern_max"])),
        "delta_r": pick("rudder_on", held_dr, C["delta_r"], -G["rudder_max"], G["rudder_max"]),
        "n_vctt_fwd": ca.if_else(vctt_on, held_vctt, _clip(C["n_vctt_fwd"], G["vctt_min"], G["vctt_max"])),
        "n_vctt_aft": ca.if_else(vctt_on, held_vctt, _clip(C["n_vctt_aft"], G["vctt_min"], G["vctt_max"])),
        "n_hctt_fwd": pick("hctt_on", held_hctt, C["n_hctt_fwd"], G["hctt_min"], G["hctt_max"]),
        "n_hctt_aft": pick("hctt_on", -held_hctt, C["n_hctt_aft"], G["hctt_min"], G["hctt_max"]),
    }
    profile = _profile(state("z"), [[G[f"prof{i}_{a}"] for a in ("depth", "north", "east", "down")]
                                    for i in range(n_profile)])
    for i, axis in enumerate(("x", "y", "z")):
        act[f"current_{axis}"] = C[f"current_{axis}"] + profile[i]
    u = ca.vertcat(*(act[name] for name in model.input_names))

    # ---------------------------------------------------------------- RK4 with the inputs held over the step
    x_next = rk4(lambda state: ode(state, u, p, minv), x, dt)

    def advance(phase, k):
        return ca.if_else(phase + 1 > k - 0.5, 0, phase + 1)

    z_next = dict(Z)
    z_next.update(int_fin=int_fin, int_vctt=int_vctt, int_rudder=int_rud, int_hctt=int_hctt, int_speed=int_spd,
                  held_delta_s=held_ds, held_vctt=held_vctt, held_delta_r=held_dr, held_hctt=held_hctt,
                  held_prop=held_prop, phase_depth=advance(Z["phase_depth"], G["k_depth"]),
                  phase_heading=advance(Z["phase_heading"], G["k_heading"]),
                  phase_speed=advance(Z["phase_speed"], G["k_speed"]),
                  waypoint=active_next, done=ca.fmax(Z["done"], ca.SX(0) + done_now),
                  goal_depth=depth_cmd, goal_heading=heading_cmd)
    z_next = ca.vertcat(*(z_next[n] for n in CONTROLLER_NAMES))
    return ca.Function("auvsym_closed_loop", [x, z, c, p, g], [x_next, z_next, u], ["x", "z", "c", "p", "g"],
                       ["x_next", "z_next", "u"])


def mass_inverse(model: Model, p: ArrayLike) -> np.ndarray:
    """Inverse of the model's mass matrix (rigid body + added mass) at parameters ``p``, shape (n_nu, n_nu).

    Parameters
    ----------
    model : Model
        Gives the mass matrix (the SX function is cached per model).
    p : array_like, shape (n_p,)
        Parameters in ``model.param_names`` order, e.g. ``model.param_values(vehicle)``.
    """
    def build():
        cm = CasadiModel(model)
        return ca.Function("mass", [cm.p], [cm.mass])

    mass = np.array(model.memo(("sim_mass",), build)(p), dtype=float)
    return np.linalg.inv(mass)


def rollout(model: Model, n_waypoints: int = 0, n_profile: int = 0, block: int = 1000, compiled: bool = True,
            batch: int = 1) -> ca.Function:
    """``block`` closed-loop steps in one call (cached per model and structure).

    Parameters
    ----------
    model : Model
        As for :func:`closed_loop_step`.
    n_waypoints, n_profile : int
        Waypoint rows (with the start point) and current-profile breakpoints, as for :func:`closed_loop_step`.
    block : int
        Steps per call.
    compiled : bool
        Compile to C with :func:`auvsym.codegen.compile_function` (else the CasADi virtual machine).
    batch : int
        Missions evaluated side by side per call.

    Returns
    -------
    casadi.Function
        ``(x0, z0, C, p, g) -> (X, Z, U)`` with ``C`` shape (n_c, block) and ``X``, ``Z``, ``U`` the
        states, controller states and inputs after/at each step, shapes (n, block). With ``batch > 1``
        every argument and result is ``batch`` such blocks side by side (evaluated on 2 threads); ``p``
        and ``g`` may be single columns, shared by all missions.
    """
    def build():
        step = closed_loop_step(model, n_waypoints, n_profile)
        acc = step.mapaccum("auvsym_rollout_steps", block, [0, 1], [0, 1])
        x0, z0 = ca.MX.sym("x0", step.size1_in(0)), ca.MX.sym("z0", step.size1_in(1))
        cc = ca.MX.sym("C", step.size1_in(2), block)
        pp, gg = ca.MX.sym("p", step.size1_in(3)), ca.MX.sym("g", step.size1_in(4))
        outputs = acc(x0, z0, cc, ca.repmat(pp, 1, block), ca.repmat(gg, 1, block))
        fn = ca.Function(f"auvsym_rollout_{block}", [x0, z0, cc, pp, gg], list(outputs),
                         ["x0", "z0", "C", "p", "g"], ["X", "Z", "U"])
        fn = compile_function(fn) if compiled else fn
        if batch > 1:
            # CasADi evaluates the (thread-safe) compiled block for each mission on two threads.
            fn = fn.map(batch, "thread", 2)
        return fn

    return model.memo(("sim_rollout", n_waypoints, n_profile, block, compiled, batch), build)
