"""Physical checks of a docking request before it is solved: can this vehicle enter this dock in this current?

Each check is a necessary condition at the dock plane, where the vehicle is slow, on the axis and
aligned with it (the terminal tolerances and the corridor's lateral speed), stated from the vehicle's
actuators (:class:`auvsym.actuators.ActuatorSet`), its trim (:func:`auvsym.linear.trim`) and its
equations of motion (:class:`auvsym.plant.Plant`). A request that fails one cannot be met by any plan;
the reason is named in the terms of the request (speeds, current, thrust), not as a solver's row.

1. **Entry speed against the current along the axis.** The entry bound is on the speed over ground.
   A current along the dock axis faster than the largest entry speed pushes the vehicle into the dock
   faster than allowed unless it moves astern through the water; a propeller that cannot reverse
   cannot make it. Otherwise the model must have a steady trim at some speed of the entry window in
   that current (straight and level on the dock heading, the actuators within the vehicle's limits):
   none means the vehicle cannot hold the entry speed and depth there; the trim's binding limits are named.
2. **Holding the axis across the current.** At the dock plane the lateral ground speed is at most
   ``corridor.lateral_speed_dock`` and the heading within ``terminal.heading_tol`` of the axis, so the
   hull's sway drag in the cross current must be met by the tunnel thrusters (and the rudder): the
   model's sway acceleration with every lateral actuator pushing against the current, at the slowest
   relative sway and the most favourable crab the tolerances allow, must be able to reach zero.
"""

from __future__ import annotations

import math

import numpy as np

from .problem import DockingProblem

__all__ = ["physical_limits", "dock_frame_current"]

_WINDOW = 3  # entry speeds tried for the trim, across [speed_min, speed_max]


def dock_frame_current(problem: DockingProblem, current: np.ndarray | None = None) -> tuple[float, float, float]:
    """The current in the dock frame.

    Parameters
    ----------
    problem : DockingProblem
    current : numpy.ndarray, shape (nc,), optional
        NED current [m/s] in ``model.current_names`` order (default: the scenario's).

    Returns
    -------
    tuple of float
        ``(along, lateral, down)`` [m/s]: into the dock along its axis, to starboard of it, down.
    """
    current = problem.current() if current is None else np.asarray(current, float)
    ned = dict(zip(problem.model.current_names, current, strict=True))
    north, east, down = ned.get("current_x", 0.0), ned.get("current_y", 0.0), ned.get("current_z", 0.0)
    heading = problem.scenario.dock["heading"]
    return (math.cos(heading) * north + math.sin(heading) * east,
            -math.sin(heading) * north + math.cos(heading) * east, down)


def physical_limits(problem: DockingProblem, current: np.ndarray | None = None) -> list[str]:
    """Why the request cannot be met, if a check of the module docstring says so.

    Parameters
    ----------
    problem : DockingProblem
        The scenario, its planning model and its actuators (the full limits: a request impossible with
        them is impossible with the plan's too).
    current : numpy.ndarray, shape (nc,), optional
        NED current [m/s] (default: the scenario's).

    Returns
    -------
    list of str
        One sentence per failed check (empty: no physical reason found, which does not prove that a plan
        exists).
    """
    reasons = []
    along, lateral, down = dock_frame_current(problem, current)
    term = problem.scenario.terminal
    reason = _entry_speed(problem, along, lateral, down, term)
    if reason:
        reasons.append(reason)
    if problem.scenario.dof == 6:
        reason = _cross_current(problem, along, lateral, down, term)
        if reason:
            reasons.append(reason)
    return reasons


def _entry_speed(problem, along, lateral, down, term) -> str:
    prop = problem.actuators["n_prop"]
    high = term["speed_max"]
    if along > high and prop.low >= 0:
        return (f"the current carries the vehicle into the dock at {along:.3g} m/s along its axis, faster than the "
                f"largest entry speed over ground (terminal.speed_max = {high:g} m/s), and the propeller cannot "
                f"reverse (n_prop >= {prop.low:g} RPM, {prop.limit_key}): the vehicle cannot move astern "
                f"through the water to enter slower than the current")
    from auvsym.linear import trim

    model = problem.model
    c = {"current_x": along, "current_y": lateral, "current_z": down}
    current = np.array([c[n] for n in model.current_names])
    ctt = [n for n in problem.actuators.of_kind("vctt", "hctt") if problem.actuators[n].high > 0]
    fins = [n for n in problem.actuators.of_kind("fin") if problem.actuators[n].high > 0]
    actuators = "both" if ctt and fins else "ctt" if ctt else "fins"
    closest = None
    for speed in np.linspace(term["speed_min"], high, _WINDOW):
        op = trim(model, float(speed), problem.scenario.dock["depth"], actuators=actuators, current=current,
                  params=problem.params, allow_infeasible=True)
        if op.feasible:
            return ""
        closest = op
    limits = "; ".join(closest.binding) or "no actuator limit is active: the actuators have no authority there"
    return (f"no steady entry at {term['speed_min']:g}-{high:g} m/s over ground along the dock axis at "
            f"{problem.scenario.dock['depth']:g} m depth in this current ({along:+.3g} m/s along the axis, "
            f"{lateral:+.3g} m/s across, {down:+.3g} m/s down) with the {actuators.replace('both', 'fins and CTTs')}: "
            f"the trim stays {closest.residual:.3g} away from steady, binding: {limits}")


def _cross_current(problem, along, lateral, down, term) -> str:
    drift = problem.scenario.corridor["lateral_speed_dock"]
    if abs(lateral) <= drift:
        return ""
    model, plant, act = problem.model, problem.plant, problem.actuators
    push = math.copysign(1.0, lateral)  # the current pushes the vehicle to this side
    speed = term["speed_max"]
    crab = -push * term["heading_tol"]  # heading into the current, as far as the tolerance allows
    v_ground = push * drift  # drifting with the current as fast as allowed: the least sway drag
    # body velocities over ground of that motion (dock frame, heading crab, level)
    u = speed * math.cos(crab) + v_ground * math.sin(crab)
    v = -speed * math.sin(crab) + v_ground * math.cos(crab)
    x = np.zeros(plant.n_x)
    for name, value in (("u", u), ("v", v), ("z", problem.scenario.dock["depth"]), ("psi", crab)):
        x[model.state_index(name)] = value
    inputs = np.zeros(plant.n_u)
    for name, value in (("current_x", along), ("current_y", lateral), ("current_z", down)):
        if name in model.input_names:
            inputs[model.input_index(name)] = value
    prop = act["n_prop"]
    rpm = float(prop.clip(math.copysign(math.sqrt(abs(-problem.vehicle["Xuu"] * (u - along) * abs(u - along))
                                                  / problem.vehicle["c_prop"]), u - along)))
    inputs[model.input_index("n_prop")] = rpm
    against = -push  # every lateral actuator pushes against the current: HCTTs to -push, rudder likewise
    for name in act.of_kind("hctt"):
        inputs[model.input_index(name)] = act[name].high if against > 0 else act[name].low
    best = float(np.array(plant.ode(x, inputs, problem.params)).ravel()[model.state_index("v")])
    if "delta_r" in act:
        for bound in (act["delta_r"].low, act["delta_r"].high):
            inputs[model.input_index("delta_r")] = bound
            vdot = float(np.array(plant.ode(x, inputs, problem.params)).ravel()[model.state_index("v")])
            best = min(best, vdot) if push > 0 else max(best, vdot)
    if best * push <= 0:
        return ""
    hctt = [act[n] for n in act.of_kind("hctt") if act[n].available]
    thrust = sum(float(a.force(a.high if against > 0 else a.low)) for a in hctt)
    return (f"the current across the dock axis ({abs(lateral):.3g} m/s to {'starboard' if push > 0 else 'port'}) "
            f"is too strong to hold the vehicle on the axis at the entry speed ({speed:g} m/s): even drifting at "
            f"the allowed {drift:g} m/s (corridor.lateral_speed_dock) and crabbed by the heading tolerance "
            f"({math.degrees(term['heading_tol']):g} deg), the hull's sway drag exceeds what the "
            f"{len(hctt)} tunnel thrusters ({abs(thrust):.3g} N static at full RPM) and the rudder can push: the "
            f"vehicle still accelerates sideways at {abs(best):.3g} m/s^2")
