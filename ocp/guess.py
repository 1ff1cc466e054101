"""Initial guesses: a dynamically consistent one from a simulated path-following autopilot, and the
straight line (the baseline the benchmarks compare against).

The autopilot guess (a guess generator, not a controller to fly) has three steps:

1. A planar path in the dock frame (:func:`docking_path`, :mod:`auvsym.ocp.dubins`): a turn-straight-turn
   path from the start pose to an *entry point* on the dock axis, arriving on the dock heading, then
   the axis into the dock. Turn radii are :data:`TURN_MARGIN` times the vehicle's tightest steady turn
   (:func:`steady_turn_radius`, simulated on the model) at the speed each turn is flown: the first at
   the start speed or slower, the last at a turn speed between the entry and the cruise speed (with
   tunnel thrusters a slow turn is much tighter). Every combination of turn speeds, entry points
   (from the dock plane to a turn radius beyond the funnel) and turn directions is scored by its
   estimated duration (a speed schedule that slows down for the turns and the dock by drag alone),
   with time spent where the problem's funnel or "dock plane not passed" constraints would be broken
   counted :data:`_OUTSIDE_PENALTY` times; the best path wins. A line-of-sight autopilot aimed at
   the dock axis instead circled the dock from close, steep-bearing starts (measured on the seed-0
   study: 144 s of guess against a 34 s optimum, and IPOPT failed from it).
2. A simulation of the model following that path (:class:`GuessAutopilot` flown by the plant's
   closed-loop engine, :class:`auvsym.plant.ClosedLoop`, one compiled call, steps of :data:`_DT`):
   a progress variable tracks the vehicle's projection on the path; the course over ground follows a
   line of sight to the path (so the vehicle crabs into the known current), the last metres on the
   dock heading with the tunnel thrusters holding the cross-track; pitch along a line of sight to the
   dock depth (or, where the stern plane's direct lift wins over the pitch it makes, the stern plane on the
   depth rate); speed by the path's schedule; fins and cross-tunnel thrusters both steer (PD laws,
   forces mapped to RPM through the exact inverse of each thruster's law, on the right branch:
   :meth:`auvsym.actuators.Actuator.command_for`; yaw before sway); actuators follow their commands
   with a first-order lag within their range and rate limits. Where it crosses the dock plane (or comes closest)
   sets the duration ``T`` of the guess.
3. The same autopilot flown again on the NLP's grid (``N`` steps of ``T / N``, actuator rates held
   over each interval, RK4 with the problem's sub-steps, as in the problem's interval function): the
   guess has no dynamics defects beyond round-off.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from auvsym.plant import ClosedLoop, Controller, LawContext

from .dubins import csc_paths
from .problem import DockingProblem
from .transcription import collocation_times

__all__ = ["autopilot_guess", "autopilot_run", "straight_line_guess", "simulate_autopilot", "docking_path",
           "steady_turn_radius", "GuessAutopilot", "SLOW_DOWN", "TURN_MARGIN"]

SLOW_DOWN = 15.0  # m: path length over which the scheduled speed falls to the entry speed
#: path radius over the tightest steady turn: the autopilot then turns at about two thirds of its yaw
#: authority and keeps the rest for cross-track corrections and the current
TURN_MARGIN = 1.5
_DT = 0.1  # s: simulation step
_TAU = 0.5  # s: actuator lag
_MAX_STEPS = 4000  # simulation steps at most (400 s: above the default time.max of 300 s)
_TURN_SETTLE = 20.0  # s: the steady-turn simulation; the yaw rate settles within ~5 s at 0.5-2 m/s
_TABLE = 200  # points of the path table (fixed, so the rollout function is built once per problem)
#: time constant [s] pulling the path progress onto the vehicle's projection: faster than the vehicle
#: turns (several seconds), slow enough for the explicit update at _DT
_PROGRESS_TAU = 1.0
#: a second of path outside the funnel region (past the dock plane, or off the cone within the funnel
#: length) counts as this many seconds: both are constraints of the problem the guess should not break
_OUTSIDE_PENALTY = 10.0
_TURN_SPEEDS = 5  # turn speeds tried for the last turn, from the entry speed (excluded) to the cruise speed
_ENTRY_FRACTIONS = (0.0, 0.25, 0.5, 0.75, 1.0)  # entry points tried, as fractions of the funnel length
_COURSE_TOLERANCE = 1e-6  # rad: a path ending at this course off the dock heading ends on it
_LOOKAHEAD = (4.0, 20.0)  # m: line-of-sight lookahead half the remaining path, within these bounds
_DEPTH_RATE, _DEPTH_RATE_GAIN = 0.3, 0.3  # m/s, 1/s: the wanted depth rate of the direct-lift depth law
_LIFT_GAIN = 2.0  # rad per m/s of depth-rate error: the stern plane of the direct-lift depth law
_DEPTH_SLOW = 1.0  # m: the direct-lift depth law halves the scheduled speed above the entry speed this far off
_STERN_SPEED = 1.0  # m/s: where the steady effect of the stern plane on the depth rate is measured
_KEPT_PATHS = 8  # paths kept per model (_path_tables): a capture study's cases each have their own start


def _stern_plane_dives(problem) -> bool:
    """Whether a positive stern-plane deflection makes the vehicle dive in steady straight running at
    :data:`_STERN_SPEED` (through the pitch it makes), or rise (its direct lift wins: the CAVR vehicle with
    the seed's pitch righting ``M_PB``, README). From the plant's linearisation: the steady response of
    ``w``, ``q``, ``theta`` to ``delta_s`` with the surge speed held, and ``z_dot = w cos(theta) - u sin(theta)``."""
    def measure():
        plant, model = problem.plant, problem.model
        x = np.zeros(plant.n_x)
        x[model.state_index("u")], x[model.state_index("z")] = _STERN_SPEED, max(problem.scenario.dock["depth"], 1.0)
        A, B = (np.array(m) for m in plant.jacobians(x, np.zeros(plant.n_u), problem.params))
        rows = [model.state_index(n) for n in ("w", "q", "theta")]
        steady = -np.linalg.solve(A[np.ix_(rows, rows)], B[rows, model.input_index("delta_s")])
        return bool(steady[0] - _STERN_SPEED * steady[2] > 0)

    return problem.model.memo(("guess_stern_plane_dives",), measure)


def _entry_speed(problem) -> float:
    terminal = problem.scenario.terminal
    return 0.5 * (terminal["speed_min"] + terminal["speed_max"])


def _trim_rpm(vehicle, speed):
    """Propeller RPM of steady straight running at ``speed`` [m/s]: thrust ``c_prop n^2`` = drag ``-Xuu u^2``."""
    return speed * math.sqrt(-vehicle["Xuu"] / vehicle["c_prop"])


def steady_turn_radius(problem: DockingProblem, speed: float) -> float:
    """Radius [m] of the vehicle's tightest steady turn at ``speed`` [m/s] (no current).

    Simulated on the problem's model for :data:`_TURN_SETTLE` s from straight running at ``speed``,
    propeller at the straight-running RPM, full rudder and (if the vehicle has them) both horizontal
    CTTs at full thrust making a yaw moment in the same sense (the plan's limits,
    ``problem.plan_actuators``); radius = horizontal speed / yaw rate.

    Parameters
    ----------
    problem : DockingProblem
        A 6DOF problem: its model, parameters, actuator limits and dock depth (where the turn is run).
    speed : float
        Surge speed [m/s] of the straight running the turn starts from.

    Returns
    -------
    float
        Turn radius [m] (``inf`` if the vehicle does not turn).

    Raises
    ------
    ValueError
        ``problem`` is a 3DOF problem (no yaw).
    """
    if problem.scenario.dof != 6:
        raise ValueError("a turn radius needs the 6DOF model (the 3DOF model has no yaw)")
    model, actuators = problem.model, problem.plan_actuators
    x0 = np.zeros(len(model.state_names))
    x0[model.state_index("u")] = speed
    x0[model.state_index("z")] = problem.scenario.dock["depth"]
    # starboard turn: negative rudder gives N > 0; the forward HCTT pushes to starboard, the aft to port
    u = np.zeros(len(model.input_names))
    u[model.input_index("n_prop")] = actuators["n_prop"].clip(_trim_rpm(problem.vehicle, speed))
    for name, bound in (("delta_r", "low"), ("n_hctt_fwd", "high"), ("n_hctt_aft", "low")):
        u[model.input_index(name)] = getattr(actuators[name], bound)
    steps = int(round(_TURN_SETTLE / _DT))
    end = problem.plant.rollout(x0, np.tile(u, (steps, 1)), problem.params, _DT)[-1]
    r = abs(end[model.state_index("r")])
    ground = math.hypot(end[model.state_index("u")], end[model.state_index("v")])
    return ground / r if r > 0 else math.inf


def _points(start, end, spacing):
    """Points from ``start`` (excluded) to ``end`` (included) at most ``spacing`` apart."""
    return np.linspace(start, end, max(2, math.ceil((end - start) / spacing) + 1))[1:]


def _in_funnel(problem, along, lateral):
    """True where a dock-frame point keeps the problem's funnel constraint
    (:meth:`auvsym.ocp.problem.DockingProblem.funnel_clearance`) and is not past the dock plane."""
    along = np.asarray(along, float)
    return (along <= 0) & (problem.funnel_clearance(along, np.asarray(lateral, float), 0 * along) >= 0)


def _speed_profile(s, limit, start_speed, decay):
    """Speeds along a path: at most ``limit`` (M,), starting at ``start_speed`` and slowing down in time for
    every lower limit ahead by drag alone (``du/ds = -decay u``, the propeller stopped), i.e.
    ``speed_i = min_{j >= i} limit_j exp(decay (s_j - s_i))``."""
    weighted = limit * np.exp(decay * (s - s[-1]))  # scaled by exp(-decay s_end) against overflow
    speed = np.minimum.accumulate(weighted[::-1])[::-1] * np.exp(-decay * (s - s[-1]))
    speed[0] = start_speed
    return speed


def docking_path(problem: DockingProblem, x0: np.ndarray | None = None) -> dict:
    """The planar path the autopilot follows, in the dock frame, with its speed schedule.

    Candidates: for each pair of turn speeds (:data:`_TURN_SPEEDS` from the entry speed to the cruise
    speed; the first turn no faster than the start speed) and each entry point on the axis
    (:data:`_ENTRY_FRACTIONS` of the funnel length, and one turn radius beyond it), the CSC paths from
    the start pose to the entry point that end on the dock heading without an extra full turn, and on
    along the axis. Each is scored by its estimated duration (the speed schedule of
    :func:`_speed_profile`) plus :data:`_OUTSIDE_PENALTY` times the seconds spent where the problem's
    funnel or dock-plane constraints would be broken; the best one is returned. In 3DOF the path is
    the dock axis from the start.

    Parameters
    ----------
    problem : DockingProblem
        The scenario (dock, funnel, terminal speeds, cruise speed ``initial.speed``) and the model.
    x0 : numpy.ndarray, shape (nx,), optional
        Reduced start state in ``problem.dyn.state_names`` order (velocities [m/s, rad/s], NED position
        [m], angles [rad]); default :meth:`DockingProblem.initial_state`.

    Raises
    ------
    ValueError
        No candidate ends on the dock heading (a start heading more than a full turn off it).

    Returns
    -------
    dict
        ``s`` (M,) arc length [m]; ``along``, ``lateral`` (M,) [m]; ``course`` (M,) [rad] relative to the
        dock heading (continuous); ``speed`` (M,) scheduled speed [m/s]; ``dock`` the arc length at the dock
        plane [m]; ``duration`` the estimated time to the dock plane [s]; ``radii`` the two turn radii [m]
        (NaN for 3DOF); ``entry`` the along-axis position of the entry point [m]. The path runs past the
        dock plane by the longest lookahead so the line of sight has a target there.
    """
    sc, veh = problem.scenario, problem.vehicle
    x0 = problem.initial_state() if x0 is None else np.asarray(x0, float)
    along0, lateral0, _, heading0, _ = problem.dock_frame(np.r_[x0, np.zeros(problem.dyn.na)])
    along0, lateral0, heading0 = float(along0), float(lateral0), float(heading0)
    entry_speed = _entry_speed(problem)
    cruise = max(sc.initial["speed"], entry_speed)
    start_speed = max(float(x0[problem.index("u")]), entry_speed)
    decay = -veh["Xuu"] / (veh["m"] - veh["Xudot"])  # drag deceleration per speed [1/m]
    overrun = _LOOKAHEAD[1]

    def schedule(s, dock):
        """The approach schedule: cruise, down to the entry speed over the last SLOW_DOWN m."""
        return entry_speed + (cruise - entry_speed) * np.clip((dock - s) / SLOW_DOWN, 0.0, 1.0)

    def finish(s, along, lateral, course, limit, dock, extra):
        speed = _speed_profile(s, np.minimum(limit, schedule(s, dock)), start_speed, decay)
        before = s <= dock
        pieces = np.diff(s[before]) / (0.5 * (speed[before][1:] + speed[before][:-1]))
        outside = ~_in_funnel(problem, along, lateral)[before][1:]
        duration = float(np.sum(pieces))
        score = duration + _OUTSIDE_PENALTY * float(np.sum(pieces[outside]))
        return score, {"s": s, "along": along, "lateral": lateral, "course": course, "speed": speed, "dock": dock,
                       "duration": duration, **extra}

    if sc.dof != 6:
        s = np.linspace(0.0, overrun - along0, 50)
        return finish(s, along0 + s, np.zeros_like(s), np.zeros_like(s), np.full_like(s, cruise), -along0,
                      {"radii": (math.nan, math.nan), "entry": along0})[1]
    speeds = np.linspace(entry_speed, cruise, _TURN_SPEEDS)[1:]
    radius = {float(v): TURN_MARGIN * steady_turn_radius(problem, float(v)) for v in np.r_[speeds, start_speed]}
    best = None
    # the first turn is flown at the start speed or slower (drag slows the vehicle on the way in), the last
    # at any turn speed
    for first_speed in [v for v in radius if v <= start_speed]:
        for turn_speed in speeds:
            r1, r2 = radius[first_speed], radius[float(turn_speed)]
            spacing = min(r1, r2) / 8  # chord error of the sampled arcs under 0.2 % of the radius
            for entry in -np.r_[np.asarray(_ENTRY_FRACTIONS) * sc.funnel["length"], sc.funnel["length"] + r2]:
                for path in csc_paths((along0, lateral0, heading0), (entry, 0.0, 0.0), r1, r2):
                    s, along, lateral, course = path.sample(spacing)
                    if abs(course[-1]) > _COURSE_TOLERANCE:
                        # a net extra full turn: the problem's terminal heading is not wrapped, so the
                        # vehicle would have to unwind it
                        continue
                    tail = np.r_[_points(0.0, -entry, spacing), _points(-entry, overrun - entry, spacing)]
                    first_arc = path.radii[0] * path.arcs[0]
                    last_arc = path.length - path.radii[1] * path.arcs[1]
                    limit = np.where(s <= first_arc, first_speed, np.where(s >= last_arc, turn_speed, cruise))
                    candidate = finish(np.r_[s, path.length + tail], np.r_[along, entry + tail],
                                       np.r_[lateral, np.zeros_like(tail)],
                                       np.r_[course, np.full_like(tail, course[-1])],
                                       np.r_[limit, np.full_like(tail, cruise)], path.length - entry,
                                       {"radii": (r1, r2), "entry": float(entry)})
                    if best is None or candidate[0] < best[0]:
                        best = candidate
    if best is None:
        raise ValueError(f"no turn-straight-turn path from the start (along {along0:.3g} m, lateral {lateral0:.3g} m, "
                         f"heading {math.degrees(heading0):.3g} deg off the dock heading) ends on the dock heading; "
                         f"a heading more than a full turn off the dock heading is not supported")
    return best[1]


def _autopilot(problem, x, kinematics, progress, path, dock, hctt_high):
    """Actuator commands [RPM, rad] at the model state ``x`` (SX), the nominal rate of the path progress
    [m/s] and the along-track gap [m] between the vehicle and the progress point.

    ``kinematics`` are the position and angle rates of ``x`` (model order, from ``x`` on); ``path`` = (s,
    along, lateral, course, speed) tables (SX, ``_TABLE`` each, see :func:`docking_path`), the arc length
    at the dock plane and the longest cross-track lookahead [m]; ``dock`` = (x, y, depth, heading, cos
    heading, sin heading) of the dock; ``hctt_high`` the HCTTs' upper limit [RPM]. Only the model and the
    vehicle enter the graph as numbers, so one compiled law serves every scenario of the vehicle."""
    dyn, veh, model, act = problem.dyn, problem.vehicle, problem.model, problem.actuators
    table_s, table_along, table_lateral, table_course, table_speed, s_dock, lookahead_max = path
    get = {n: x[model.state_index(n)] for n in dyn.state_names}
    frame = dict(zip(("dock_x", "dock_y", "dock_depth", "dock_heading", "dock_cos", "dock_sin"),
                     ca.vertsplit(dock), strict=True))
    X = ca.vertcat(*[x[int(i)] for i in dyn.keep], ca.SX.zeros(dyn.na))
    along, lateral, vertical, heading, pitch = problem.dock_frame(X, frame)
    d = s_dock - progress  # path length left to the dock plane
    speed = ca.pw_lin(progress, table_s, table_speed)
    if problem.scenario.dof and not _stern_plane_dives(problem):
        # the depth is changed by the tunnel thrusters, which need low speed (and the fins' direct lift):
        # slow down while far from the dock depth
        entry = _entry_speed(problem)
        speed = entry + (speed - entry) / (1 + (vertical / _DEPTH_SLOW) ** 2)
    commands = {"n_prop": _trim_rpm(veh, 1.0) * speed + 1500.0 * (speed - get["u"])}
    lookahead = ca.fmin(ca.fmax(0.5 * d, _LOOKAHEAD[0]), _LOOKAHEAD[1])
    theta_des = ca.fmin(ca.fmax(ca.atan2(vertical, lookahead), -0.35), 0.35)
    e_theta = theta_des - pitch
    n_nu = len(model.velocity_names)
    if _stern_plane_dives(problem):
        commands["delta_s"] = -2.0 * e_theta + 1.0 * get["q"]
    else:  # the fin's direct lift wins over the pitch it makes: a positive deflection lifts the vehicle
        climb = ca.fmin(ca.fmax(-_DEPTH_RATE_GAIN * vertical, -_DEPTH_RATE), _DEPTH_RATE)  # wanted depth rate
        commands["delta_s"] = -_LIFT_GAIN * (climb - kinematics[model.state_index("z") - n_nu])
    arm = veh["x_ctt_fwd"] - veh["x_ctt_aft"]
    heave = -20.0 * vertical - 40.0 * get["w"] + (veh["B"] - veh["W"])
    moment = 40.0 * e_theta - 40.0 * get["q"]
    # the tunnel thrust the model loses at speed (ctt_speed_loss), asked for on top
    loss = 1 + (get["u"] / veh["u_ctt_half"]) ** 2 if model.options.ctt_speed_loss else 1
    commands["n_vctt_fwd"] = act["n_vctt_fwd"].command_for(loss * (heave / 2 - moment / arm))
    commands["n_vctt_aft"] = act["n_vctt_aft"].command_for(loss * (heave / 2 + moment / arm))
    nominal, along_track = get["u"], along - ca.pw_lin(progress, table_s, table_along)
    if problem.scenario.dof == 6:
        course = ca.pw_lin(progress, table_s, table_course)
        gap_along = along_track
        gap_lateral = lateral - ca.pw_lin(progress, table_s, table_lateral)
        along_track = ca.cos(course) * gap_along + ca.sin(course) * gap_lateral
        cross_track = -ca.sin(course) * gap_along + ca.cos(course) * gap_lateral
        nominal = get["u"] * ca.cos(heading - course)
        # line of sight on the course over ground (the current is known), so the vehicle crabs into the
        # current instead of settling off the path; the last metres are flown on the path's heading (the
        # dock heading: a terminal constraint) with the cross-track left to the sway thrust
        vx, vy = kinematics[model.state_index("x") - n_nu], kinematics[model.state_index("y") - n_nu]
        ground_course = ca.atan2(-frame["dock_sin"] * vx + frame["dock_cos"] * vy,
                                 frame["dock_cos"] * vx + frame["dock_sin"] * vy)
        wanted = course + ca.atan2(-cross_track, ca.fmin(lookahead, lookahead_max)) - ground_course
        fade = ca.fmin(ca.fmax(d / _LOOKAHEAD[0], 0), 1)
        e_psi = fade * ca.atan2(ca.sin(wanted), ca.cos(wanted)) + (1 - fade) * (course - heading)
        commands["delta_r"] = -2.0 * e_psi + 1.0 * get["r"]
        # yaw first: far off the path the sway demand would saturate both thrusters the same way and leave
        # no yaw moment, so sway only gets the thrust the yaw moment leaves over
        hctt = act["n_hctt_fwd"]
        thrust = hctt.force(hctt_high)  # one thruster at full RPM [N]
        yaw = ca.fmin(ca.fmax((40.0 * e_psi - 40.0 * get["r"]) / arm, -thrust), thrust)
        spare = thrust - ca.fabs(yaw)
        sway = ca.fmin(ca.fmax((-10.0 * cross_track - 20.0 * get["v"]) / 2, -spare), spare)
        commands["n_hctt_fwd"] = hctt.command_for(loss * (sway + yaw))
        commands["n_hctt_aft"] = act["n_hctt_aft"].command_for(loss * (sway - yaw))
    command = ca.vertcat(*[commands[n] for n in dyn.actuator_names])
    return command, nominal, along_track


class GuessAutopilot(Controller):
    """The path-following autopilot of the guess (module docstring, step 2) as a closed-loop law.

    Rate output: the actuators follow their command (clipped to their range) with the lag :data:`_TAU`,
    or reach it at the end of a step longer than that. Controller state: the path progress ``s`` [m],
    which moves with the vehicle and closes the along-track gap with the time constant
    :data:`_PROGRESS_TAU` (or within a longer step). Settings: the path tables of :func:`docking_path`
    and the dock (position, depth, heading and its cosine and sine), so one compiled law serves every
    scenario of the same model.

    Parameters
    ----------
    problem : DockingProblem
        The model, vehicle and the structure of its dock frame.
    """

    name = "dock_guess"
    output = "rate"
    state_names = ("progress",)
    setting_names = (("path", 5 * _TABLE + 2), ("dock", 6))

    def __init__(self, problem: DockingProblem):
        self.problem = problem

    def law(self, ctx: LawContext) -> tuple[ca.SX, ca.SX, ca.SX]:
        """The autopilot's rate command [RPM/s, rad/s] and the next path progress.

        Parameters
        ----------
        ctx : LawContext

        Returns
        -------
        command, z_next, done : casadi.SX
        """
        path = ctx.g["path"]
        tables = [path[i * _TABLE:(i + 1) * _TABLE] for i in range(5)]
        progress, h = ctx.z[0], ctx.dt
        model = self.problem.model
        kinematics = ca.vertcat(*[ctx.rate_of(n) for n in model.state_names[len(model.velocity_names):]])
        hctt_high = ctx.high[ctx.actuator("n_hctt_fwd")] if "n_hctt_fwd" in ctx.plant.actuators else 0
        command, nominal, along_track = _autopilot(self.problem, ctx.x, kinematics, progress,
                                                   (*tables, path[-2], path[-1]), ctx.g["dock"], hctt_high)
        command = ca.fmin(ca.fmax(command, ctx.low), ctx.high)
        adot = (command - ctx.a) / ca.fmax(h, _TAU)
        progress_next = progress + h * ca.fmax(nominal, 0) + ca.fmin(h / _PROGRESS_TAU, 1) * along_track
        progress_next = ca.fmin(ca.fmax(progress_next, tables[0][0]), tables[0][-1])
        return adot, progress_next, ca.SX(0)


def _path_tables(problem, x0) -> np.ndarray:
    """The path of :func:`docking_path` as the ``path`` setting of :class:`GuessAutopilot`, kept for the
    last few starts of each scenario and funnel form: the fine run and the guess on the NLP's grid fly
    the same path, and searching for it (hundreds of candidate paths) is the guess's largest cost."""
    x0 = np.asarray(x0, float)
    key = (repr(sorted(vars(problem.scenario).items())), problem.funnel, problem.point, problem.soft, x0.tobytes())
    kept = problem.model.memo(("guess_path_tables",), dict)  # per model: the path depends on the vehicle too
    if key not in kept:
        if len(kept) >= _KEPT_PATHS:
            del kept[next(iter(kept))]  # the oldest (dicts keep insertion order)
        kept[key] = _search_path_tables(problem, x0)
    return kept[key]


def _search_path_tables(problem, x0) -> np.ndarray:
    path = docking_path(problem, x0)
    grid = np.linspace(path["s"][0], path["s"][-1], _TABLE)
    # the cross-track line of sight looks no further ahead than the larger turn radius: a longer lookahead
    # would cut the path's turns
    lookahead = _LOOKAHEAD[1] if problem.scenario.dof != 6 else max(path["radii"])
    columns = [np.interp(grid, path["s"], path[k]) for k in ("along", "lateral", "course", "speed")]
    return np.concatenate([grid, *columns, [path["dock"], lookahead]])


def _dock(problem) -> np.ndarray:
    d = problem.scenario.dock
    return np.array([d["x"], d["y"], d["depth"], d["heading"], math.cos(d["heading"]), math.sin(d["heading"])])


def _fly(problem, x0, current, tables, h, steps):
    """The guess autopilot from ``x0`` for ``steps`` steps of ``h``: times, extended states, rates per step."""
    dyn = problem.dyn
    loop = ClosedLoop.of(problem.plant, GuessAutopilot(problem), substeps=problem.substeps)
    settings = loop.settings(h, {"path": tables, "dock": _dock(problem)}, problem.plan_actuators, problem.params)
    rows = np.tile(current, (steps, 1))
    a0 = _first_command(problem, x0, tables)
    run = loop.run(dyn.full_state(x0), a0, None, rows, settings, problem.params)
    X = np.hstack([run.x[:, dyn.keep], run.a / dyn.actuator_scale])
    return run.t, X, np.diff(X[:, dyn.nx:], axis=0) / h


def _first_command(problem, x0, tables) -> np.ndarray:
    """The autopilot's first actuator command [RPM, rad]: the run starts with the actuators there (under way)."""
    def build():
        plant = problem.plant
        x, progress = ca.SX.sym("x", plant.n_x), ca.SX.sym("s")
        path, dock, high = ca.SX.sym("path", 5 * _TABLE + 2), ca.SX.sym("dock", 6), ca.SX.sym("high")
        kinematics = ca.substitute(plant.graph.xdot[plant.n_nu:], plant.graph.x, x)
        parts = [path[i * _TABLE:(i + 1) * _TABLE] for i in range(5)]
        command = _autopilot(problem, x, kinematics, progress, (*parts, path[-2], path[-1]), dock, high)[0]
        return ca.Function("guess_first_command", [x, progress, path, dock, high], [command])

    first = problem.model.memo(("guess_first_command",), build)
    plan = problem.plan_actuators
    high = plan["n_hctt_fwd"].high if "n_hctt_fwd" in plan else 0.0
    command = np.array(first(problem.dyn.full_state(x0), 0.0, tables, _dock(problem), high)).ravel()
    return plan.clip(command)


def simulate_autopilot(problem: DockingProblem, x0: np.ndarray | None = None, current: np.ndarray | None = None,
                       duration: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Simulate the path-following autopilot along :func:`docking_path` in steps of :data:`_DT`.

    Parameters
    ----------
    problem : DockingProblem
        The model (the problem's interval map advances the state), limits and scenario.
    x0 : numpy.ndarray, shape (nx,), optional
        Reduced start state in ``problem.dyn.state_names`` order [m/s, rad/s, m, rad]; default
        :meth:`DockingProblem.initial_state`. The actuators start at the autopilot's first command.
    current : numpy.ndarray, shape (nc,), optional
        NED ocean current [m/s] in ``problem.model.current_names`` order; default
        :meth:`DockingProblem.current`.
    duration : float, optional
        Simulated time [s] (default: the scenario's longest final time ``time.max``); at most
        :data:`_MAX_STEPS` steps are taken.

    Returns
    -------
    t : numpy.ndarray, shape (M+1,)
        Times [s], ``M = ceil(duration / _DT)`` (capped at :data:`_MAX_STEPS`).
    X : numpy.ndarray, shape (M+1, nX)
        Extended states: reduced state [m/s, rad/s, m, rad], then scaled actuators
        (``problem.dyn.actuator_names``).
    """
    x0 = problem.initial_state() if x0 is None else np.asarray(x0, float)
    current = problem.current() if current is None else np.asarray(current, float)
    duration = problem.scenario.time["max"] if duration is None else duration
    steps = int(min(math.ceil(duration / _DT), _MAX_STEPS))
    t, X, _ = _fly(problem, x0, current, _path_tables(problem, x0), _DT, steps)
    return t, X


def autopilot_run(problem: DockingProblem, x0: np.ndarray | None = None,
                  current: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, float]:
    """The fine autopilot run (:func:`simulate_autopilot`) and the duration of the guess it gives.

    The duration is where the run crosses the dock plane (or comes closest), clipped to the scenario's
    ``time.min``/``time.max`` (or its fixed final time). The run does not depend on the problem's grid,
    so one run serves every horizon ``N`` of the same scenario and funnel form (:func:`autopilot_guess`).

    Parameters
    ----------
    problem : DockingProblem
        The scenario, model and funnel form of the run.
    x0 : numpy.ndarray, shape (nx,), optional
        Reduced start state [m/s, rad/s, m, rad]; default :meth:`DockingProblem.initial_state`.
    current : numpy.ndarray, shape (nc,), optional
        NED ocean current [m/s] (known to the planner); default :meth:`DockingProblem.current`.

    Returns
    -------
    t : numpy.ndarray, shape (M+1,)
        Times of the run [s].
    X : numpy.ndarray, shape (M+1, nX)
        Extended states of the run.
    T : float
        Duration of the guess [s].
    """
    x0 = problem.initial_state() if x0 is None else np.asarray(x0, float)
    current = problem.current() if current is None else np.asarray(current, float)
    t, X = simulate_autopilot(problem, x0, current)
    T = problem.dock_plane_crossing(t, X)[0]
    sc = problem.scenario
    T = sc.final_time if sc.final_time is not None else float(np.clip(T, sc.time["min"], sc.time["max"]))
    return t, X, T


def autopilot_guess(problem: DockingProblem, x0: np.ndarray | None = None, current: np.ndarray | None = None,
                    run: tuple[np.ndarray, np.ndarray, float] | None = None) -> np.ndarray:
    """Decision vector of the autopilot run.

    The fine run (:func:`autopilot_run`) gives the duration. The autopilot then flies again on the
    NLP's own grid (``N`` steps of ``T / N``, the actuator rates held over each interval, the state
    advanced by the problem's interval function), so the guess has no dynamics defects (collocation
    states, if any, are interpolated from the fine run). If the interval map diverges on that grid, the
    fine run is interpolated at the nodes instead.

    Parameters
    ----------
    problem : DockingProblem
        The NLP the guess is for (its layout, interval map, limits).
    x0 : numpy.ndarray, shape (nx,), optional
        Reduced start state in ``problem.dyn.state_names`` order [m/s, rad/s, m, rad]; default
        :meth:`DockingProblem.initial_state`.
    current : numpy.ndarray, shape (nc,), optional
        NED ocean current [m/s] in ``problem.model.current_names`` order (known to the planner); default
        :meth:`DockingProblem.current`.
    run : tuple, optional
        :func:`autopilot_run` of the same start and current on a problem of the same scenario and funnel
        form (any ``N``), to reuse instead of flying it again.

    Returns
    -------
    numpy.ndarray, shape (problem.layout.size,)
        Decision vector ``w`` (see :class:`auvsym.ocp.layout.StageLayout`).

    Raises
    ------
    ValueError
        No path to the dock (see :func:`docking_path`).
    """
    x0 = problem.initial_state() if x0 is None else np.asarray(x0, float)
    current = problem.current() if current is None else np.asarray(current, float)
    t, X, T = autopilot_run(problem, x0, current) if run is None else run
    T = float(np.clip(T, problem.lbx[-1], problem.ubx[-1]))  # e.g. the RK4's longest stable horizon
    lay = problem.layout
    _, Xk, adot = _fly(problem, x0, current, _path_tables(problem, x0), T / lay.N, lay.N)
    if Xk.shape[0] != lay.N + 1 or not np.all(np.isfinite(Xk)):
        # the problem's RK4 is unstable over intervals this long (measured: 2 sub-steps diverge above ~1.2 s
        # at 2 m/s); no trajectory on this grid is consistent, so the fine run is interpolated at the nodes
        return _resample(problem, t, X, T)
    Xc = lay.split(_resample(problem, t, X, T))[3] if lay.ncol else None
    return lay.join(Xk, T, adot, Xc)


def _resample(problem, t, X, T):
    """Decision vector of the run ``(t, X)`` interpolated at the nodes of ``[0, T]``."""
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


def straight_line_guess(problem: DockingProblem, x0: np.ndarray | None = None) -> np.ndarray:
    """The naive guess: a straight line from the start to the dock at constant speed, actuators at 0.

    States are interpolated linearly from the start to the dock pose (the dock's position, depth and
    heading, pitch 0; the velocities stay at the start's) over ``T`` = distance / the mean of the
    initial and the largest entry speed (at least 0.2 m/s), clipped to ``time.min``/``time.max`` (or
    the scenario's fixed final time).

    Parameters
    ----------
    problem : DockingProblem
        The NLP the guess is for.
    x0 : numpy.ndarray, shape (nx,), optional
        Reduced start state in ``problem.dyn.state_names`` order [m/s, rad/s, m, rad]; default
        :meth:`DockingProblem.initial_state`.

    Returns
    -------
    numpy.ndarray, shape (problem.layout.size,)
        Decision vector ``w`` (see :class:`auvsym.ocp.layout.StageLayout`).
    """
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
