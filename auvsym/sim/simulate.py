"""Fixed-step closed-loop simulation: ``simulate(model, commands_or_mission, duration=..., dt=0.01)``.

The commands are held on the time grid in numpy (out-of-range commands clipped with a recorded
warning), then the compiled closed loop (:mod:`auvsym.sim.loop`) runs block after block of steps in
one call each, writing straight into numpy buffers. After each block the run stops if the state
became non-finite or implausibly fast (diverged) or the last waypoint was reached.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from tqdm import tqdm

from ..model import Model
from ..vehicle import Vehicle
from .autopilots import AutopilotConfig
from .commands import Log, as_schedules, channel_si
from .environment import Current
from .guidance import Waypoints
from .loop import COMMAND_NAMES, CONTROLLER_NAMES, mass_inverse, rollout, setting_names
from .mission import Mission
from .results import SimResult

#: A user controller: ``controller(t [s], {state name: value (SI)}) -> {actuator name: value (SI)}``.
Controller = Callable[[float, dict[str, float]], Mapping[str, float] | None]

__all__ = ["simulate", "simulate_batch", "SimulationWarning", "DIVERGENCE_SPEED", "CHANNEL_ROWS",
           "initial_state", "BatchResult"]

#: A body velocity component beyond this [m/s or rad/s] counts as divergence (REMUS 100 tops out at ~2.5 m/s).
DIVERGENCE_SPEED = 50.0

#: User channel -> command rows it sets.
CHANNEL_ROWS = {"rpm": ("n_prop",), "depth_cmd": ("depth_cmd",), "rudder_deg": ("delta_r",),
                "stern_deg": ("delta_s",), "vctt_rpm": ("n_vctt_fwd", "n_vctt_aft"),
                "vctt_fwd_rpm": ("n_vctt_fwd",), "vctt_aft_rpm": ("n_vctt_aft",), "hctt_fwd_rpm": ("n_hctt_fwd",),
                "hctt_aft_rpm": ("n_hctt_aft",), "heading_cmd_deg": ("heading_cmd",), "speed_cmd": ("speed_cmd",)}

_ALIASES = {"depth": "z", "north": "x", "east": "y", "speed": "u"}


class SimulationWarning(UserWarning):
    """A command was clipped to an actuator limit, or the run stopped early."""


def _ranges(vehicle) -> dict[str, tuple[float, float, str]]:
    """Command limits (SI) and their user unit, from the vehicle table (seed Table 6.1)."""
    rud, stern = float(vehicle["rudder_max"]), float(vehicle["stern_max"])
    return {"n_prop": (*vehicle["n_prop_range"], "RPM"), "depth_cmd": (*vehicle["depth_cmd_range"], "m"),
            "delta_r": (-rud, rud, "rad"), "delta_s": (-stern, stern, "rad"),
            "n_vctt_fwd": (*vehicle["n_vctt_range"], "RPM"), "n_vctt_aft": (*vehicle["n_vctt_range"], "RPM"),
            "n_hctt_fwd": (*vehicle["n_hctt_range"], "RPM"), "n_hctt_aft": (*vehicle["n_hctt_range"], "RPM"),
            "speed_cmd": (0.0, math.inf, "m/s")}


def initial_state(model: Model, values: dict | None) -> np.ndarray:
    """State vector from names: state names (SI, rad), ``<angle>_deg``, depth, north, east, speed (= u).

    Parameters
    ----------
    model : Model
        Gives the state order.
    values : dict, optional
        Name -> value; unnamed states are 0.

    Returns
    -------
    ndarray, shape (n_x,)
        In ``model.state_names`` order (SI).
    """
    x = np.zeros(len(model.state_names))
    for key, value in dict(values or {}).items():
        name, scale = key, 1.0
        if key in _ALIASES:
            name = _ALIASES[key]
        elif key.endswith("_deg"):
            name, scale = {"pitch": "theta", "heading": "psi", "roll": "phi"}.get(key[:-4], key[:-4]), math.pi / 180
        if name not in model.state_names:
            raise ValueError(f"initial state {key!r} is not a state of this model; states: "
                             f"{', '.join(model.state_names)} (also depth, north, east, speed, <angle>_deg)")
        x[model.state_index(name)] = float(value) * scale
    return x


def _log_initial(model, log: Log) -> dict:
    """Initial state from the first logged track samples (depth, pitch, heading, speed)."""
    first = {name: float(s.values[0]) for name, s in log.track.items()}
    out = {}
    for column, key in (("depth", "depth"), ("pitch_deg", "pitch_deg"), ("heading_deg", "heading_deg"),
                        ("speed", "speed")):
        if column in first and (key != "heading_deg" or "psi" in model.state_names):
            out[key] = first[column]
    return out


@dataclass
class _Setup:
    x0: np.ndarray
    z0: np.ndarray
    commands: np.ndarray  # (n_c, n_steps)
    settings: np.ndarray
    n_waypoints: int
    n_profile: int
    given: tuple
    notes: list = field(default_factory=list)


#: Longest run [steps] one call may hold: the results alone take ~200 bytes per step.
MAX_STEPS = 50_000_000


def _prepare(model, commands, duration, dt, initial, current, waypoints, autopilot, vehicle) -> _Setup:
    vehicle = vehicle or model.vehicle
    if not dt > 0 or not duration > 0:
        raise ValueError(f"need dt > 0 and duration > 0, got dt={dt}, duration={duration}")
    if duration / dt > MAX_STEPS:
        raise ValueError(f"duration {duration:g} s at dt = {dt:g} s needs {duration / dt:.3g} steps; at most "
                         f"{MAX_STEPS:.0e} fit in memory (shorten the run or raise dt)")
    n_steps = int(round(duration / dt))
    if abs(n_steps * dt - duration) > 1e-9 * max(duration, 1.0):
        raise ValueError(f"duration {duration} s is not a whole number of steps of dt = {dt} s")
    schedules = dict(commands)
    t = np.arange(n_steps) * dt
    grid = np.zeros((len(COMMAND_NAMES), n_steps))
    ranges = _ranges(vehicle)
    notes, given = [], set()
    for channel, schedule in schedules.items():
        rows = CHANNEL_ROWS[channel]
        for row in rows:
            target = "delta_r" if row == "heading_cmd" else row  # depth and speed act through other inputs
            if row not in ("depth_cmd", "speed_cmd") and target not in model.input_names:
                raise ValueError(f"command {channel!r} drives {target}, which this {model.dof}DOF model does not have")
        values = channel_si(channel, schedule.sample(t))
        for row in rows:
            if row in ranges:
                low, high, unit = ranges[row]
                outside = (values < low) | (values > high)
                if np.any(outside):
                    shown = np.degrees if unit == "rad" else (lambda v: v)
                    unit_shown = "deg" if unit == "rad" else unit
                    worst = int(np.argmax(np.abs(values - np.clip(values, low, high))))
                    note = (f"command {channel}: {int(outside.sum())} of {n_steps} steps outside "
                            f"[{shown(low):g}, {shown(high):g}] {unit_shown} clipped (worst {shown(values[worst]):g} "
                            f"{unit_shown} at t = {t[worst]:g} s)")
                    notes.append(note)
                    warnings.warn(note, SimulationWarning, stacklevel=4)
                    values = np.clip(values, low, high)
            grid[COMMAND_NAMES.index(row)] = values
            given.add(row)
    current = current or Current()
    grid[COMMAND_NAMES.index("current_x"):] = current.time_part(t).T
    east_profile = current.profile is not None and np.any(current.profile[:, 1] != 0)
    if "current_y" not in model.input_names and (np.any(grid[COMMAND_NAMES.index("current_y")] != 0) or east_profile):
        raise ValueError("a 3DOF model has no east current; give only north and down components")

    cfg = (autopilot or AutopilotConfig()).resolved(vehicle)
    guided = waypoints is not None
    depth_ap = guided or "depth_cmd" in given
    heading_ap = guided or "heading_cmd" in given
    if heading_ap and "psi" not in model.state_names:
        raise ValueError("heading control and waypoints need a 6DOF model")
    dc, hc = cfg.depth_control, cfg.heading_control
    fin_law = {"fins": 1, "prestero": 2, "combined": 1, "combined_bang_bang": 1}.get(dc, 0) if depth_ap else 0
    vctt_law = {"vctt": 1, "combined": 1, "vctt_bang_bang": 2, "combined_bang_bang": 2}.get(dc, 0) if depth_ap else 0
    rudder_on = int(heading_ap and hc in ("rudder", "combined"))
    hctt_on = int(heading_ap and hc in ("hctt", "combined"))
    speed_on = int("speed_cmd" in given)
    conflicts = [("delta_s", fin_law, "stern_deg", "depth"), ("n_vctt_fwd", vctt_law, "vctt_*", "depth"),
                 ("n_vctt_aft", vctt_law, "vctt_*", "depth"), ("delta_r", rudder_on, "rudder_deg", "heading"),
                 ("n_hctt_fwd", hctt_on, "hctt_fwd_rpm", "heading"), ("n_hctt_aft", hctt_on, "hctt_aft_rpm", "heading"),
                 ("n_prop", speed_on, "rpm", "speed")]
    for row, active, channel, loop in conflicts:
        if active and row in given:
            raise ValueError(f"command {channel} conflicts with the {loop} autopilot driving {row}; "
                             f"give one or the other (depth_control={dc!r}, heading_control={hc!r})")
    periods = {}
    for loop in ("depth", "heading", "speed"):
        k = 1.0 / (getattr(cfg, f"{loop}_rate") * dt)
        if abs(k - round(k)) > 1e-6 or round(k) < 1:
            raise ValueError(f"autopilot {loop}_rate = {getattr(cfg, f'{loop}_rate')} Hz is not dt = {dt} s "
                             f"times a whole number of steps")
        periods[loop] = float(round(k))
    lim = ranges
    settings = {
        "dt": dt, "k_depth": periods["depth"], "k_heading": periods["heading"], "k_speed": periods["speed"],
        "fin_law": fin_law, "vctt_law": vctt_law, "vctt_blend": float(dc.startswith("combined")),
        "rudder_on": rudder_on, "hctt_on": hctt_on, "hctt_blend": float(hc == "combined"), "speed_on": speed_on,
        "guidance_on": float(guided), "stern_max": lim["delta_s"][1], "rudder_max": lim["delta_r"][1],
        "prop_min": lim["n_prop"][0], "prop_max": lim["n_prop"][1], "vctt_min": lim["n_vctt_fwd"][0],
        "vctt_max": lim["n_vctt_fwd"][1], "hctt_min": lim["n_hctt_fwd"][0], "hctt_max": lim["n_hctt_fwd"][1],
    }
    settings.update({k: float(v) for k, v in cfg.as_dict().items()
                     if isinstance(v, (int, float)) and not isinstance(v, bool)})
    x0 = initial_state(model, initial)
    n_wp = 0
    if guided:
        wp = waypoints if isinstance(waypoints, Waypoints) else Waypoints(waypoints)
        start = [x0[model.state_index("x")], x0[model.state_index("y")], x0[model.state_index("z")]]
        table = np.vstack([start, wp.points])
        n_wp = table.shape[0]
        axes = ("north", "east", "depth")
        settings.update({f"wp{i}_{a}": table[i, j] for i in range(n_wp) for j, a in enumerate(axes)})
    n_prof = current.n_profile
    for i in range(n_prof):
        settings.update({f"prof{i}_depth": current.depths[i], **{f"prof{i}_{a}": current.profile[i, j]
                                                                 for j, a in enumerate(("north", "east", "down"))}})
    n_nu = len(model.velocity_names)
    names = setting_names(n_nu, n_wp, n_prof)
    minv = mass_inverse(model, model.param_values(vehicle))
    settings.update({f"minv_{i}_{j}": minv[i, j] for i in range(n_nu) for j in range(n_nu)})
    g = np.array([float(settings.get(n, 0.0)) for n in names])
    z0 = np.zeros(len(CONTROLLER_NAMES))
    z0[CONTROLLER_NAMES.index("waypoint")] = 1.0
    z0[CONTROLLER_NAMES.index("held_prop")] = grid[0, 0]
    return _Setup(x0, z0, grid, g, n_wp, n_prof, tuple(sorted(given)), notes)


def _resolve(model, mission_or_commands, kw):
    """Merge a Mission, a Log or a command mapping with explicit keyword arguments."""
    base = {"duration": None, "dt": 0.01, "initial": None, "current": None, "waypoints": None,
            "autopilot": None, "log": None, "commands": {}}
    source = mission_or_commands
    if isinstance(source, Mission):
        base.update(duration=source.duration, dt=source.dt, initial=source.initial, current=source.current,
                    waypoints=source.waypoints, autopilot=source.autopilot, log=source.log,
                    commands=dict(source.commands))
    elif isinstance(source, Log):
        base.update(log=source, commands=dict(source.commands))
    elif source is not None:
        base["commands"] = as_schedules(source)
    for key, value in kw.items():
        if value is not None:
            base[key] = value
    if base["log"] is not None:
        base["commands"] = {**base["log"].commands, **base["commands"]}
        if base["duration"] is None:
            base["duration"] = base["log"].duration
        if not base["initial"]:
            base["initial"] = _log_initial(model, base["log"])
    if base["duration"] is None:
        raise ValueError("give a duration [s] (or a log or mission that sets one)")
    if base["autopilot"] is not None and isinstance(base["autopilot"], dict):
        base["autopilot"] = AutopilotConfig.from_dict(base["autopilot"])
    return base


def simulate(model: Model, mission_or_commands: Mission | Log | Mapping[str, Any] | None = None, *,
             duration: float | None = None, dt: float | None = None, initial: dict | None = None,
             current: Current | None = None, waypoints: Waypoints | ArrayLike | None = None,
             autopilot: AutopilotConfig | dict | None = None, log: Log | None = None, vehicle: Vehicle | None = None,
             compiled: bool = True, block: int = 5000, progress: bool | None = None,
             controller: Controller | None = None, controller_rate: float = 10.0) -> SimResult:
    """Simulate ``model`` in closed loop at a fixed step (RK4), controllers at their own rates.

    Parameters
    ----------
    model : Model
        From :func:`auvsym.build_model` (actuator and current inputs; 6DOF for heading and waypoints).
    mission_or_commands : Mission, Log or mapping, optional
        A :class:`~auvsym.sim.Mission`, a CSV :class:`~auvsym.sim.Log` to replay, or commands
        ``{channel: number | [(t, value), ...] | Schedule}`` with channels ``rpm`` [RPM], ``depth_cmd``
        [m], ``rudder_deg``, ``stern_deg`` [deg], ``vctt_rpm`` / ``vctt_fwd_rpm`` / ``vctt_aft_rpm``,
        ``hctt_fwd_rpm``, ``hctt_aft_rpm`` [RPM], ``heading_cmd_deg`` [deg], ``speed_cmd`` [m/s].
        A depth command engages the depth autopilot, a heading command the heading autopilot, a speed
        command the speed autopilot; other channels drive their actuator directly.
    duration : float
        [s]; a whole number of steps. Default from the mission or log.
    dt : float, default 0.01
        Step [s].
    initial : dict, optional
        Initial state by name (see :func:`initial_state`); default at rest at the origin, or the first
        logged track values when replaying a log.
    current : Current, optional
        Ocean current (default none).
    waypoints : Waypoints or array_like (n, 3), optional
        North, east, depth [m]; engages LOS guidance and both autopilots; the run ends at the last one.
    autopilot : AutopilotConfig or dict, optional
        Control choices, gains and rates.
    log : Log, optional
        A log to replay and compare with (its commands are used unless overridden).
    vehicle : Vehicle, optional
        Coefficient values (default: the model's vehicle); the same compiled code serves any values.
    compiled : bool, default True
        Compile the closed loop to C (else the CasADi virtual machine: no compile time, slower steps).
    block : int, default 5000
        Steps per call of the compiled rollout (progress and divergence checks between blocks).
    progress : bool, optional
        Show a progress bar (default: on a terminal).
    controller : callable, optional
        A user-written controller in Python, ``controller(t, state) -> {actuator: value}``: ``t`` [s],
        ``state`` a dict by state name (SI), the result actuator inputs by model input name (SI: RPM,
        rad), held until the next sample and saturated like direct commands. Slower than the
        generated autopilots (one Python call per sample); it cannot drive an actuator an autopilot drives.
    controller_rate : float, default 10
        Sample rate of ``controller`` [Hz]; ``1 / (controller_rate dt)`` must be a whole number.

    Returns
    -------
    SimResult
        Stops early (status "diverged", with a :class:`SimulationWarning`) when the state becomes
        non-finite or a body velocity exceeds :data:`DIVERGENCE_SPEED`; the results so far are kept.
        On Ctrl-C (KeyboardInterrupt) during the steps it returns the blocks finished so far with status
        "interrupted" (and a :class:`SimulationWarning`) instead of losing them.
    """
    opts = _resolve(model, mission_or_commands, dict(duration=duration, dt=dt, initial=initial, current=current,
                                                     waypoints=waypoints, autopilot=autopilot, log=log))
    setup = _prepare(model, opts["commands"], opts["duration"], opts["dt"], opts["initial"], opts["current"],
                     opts["waypoints"], opts["autopilot"], vehicle)
    p = model.param_values(vehicle)
    if controller is not None:
        block = _controller_period(controller_rate, opts["dt"])
        driven = _autopilot_rows(setup.settings)
    fn = rollout(model, setup.n_waypoints, setup.n_profile, block, compiled)
    n_x, n_z, n_u = len(model.state_names), len(CONTROLLER_NAMES), len(model.input_names)
    n_steps = setup.commands.shape[1]
    n_blocks = -(-n_steps // block)
    padded = n_blocks * block
    # Column-major (one column per time step) flat arrays: each block reads and writes one contiguous
    # slice of them in place, so nothing is converted or copied between the blocks.
    flat = {"X": np.empty(n_x * (padded + 1)), "Z": np.empty(n_z * (padded + 1)), "U": np.empty(n_u * (padded + 1))}
    X, Z, U = (flat[k].reshape((-1, padded + 1), order="F") for k in ("X", "Z", "U"))
    commands = np.empty((setup.commands.shape[0], padded + 1), order="F")
    commands[:, :n_steps] = setup.commands
    commands[:, n_steps:] = setup.commands[:, -1:]  # padding, and the row held at the final time
    commands_flat = commands.reshape(-1, order="F")
    X[:, 0], Z[:, 0] = setup.x0, setup.z0
    buffer, trigger = fn.buffer()
    p_arg, g_arg = np.ascontiguousarray(p, dtype=float), np.ascontiguousarray(setup.settings, dtype=float)
    buffer.set_arg(3, memoryview(p_arg))
    buffer.set_arg(4, memoryview(g_arg))
    n_c = commands.shape[0]
    status, message, end = "completed", "", n_steps
    dt_ = opts["dt"]
    lo, interrupt = 0, _Interrupt()
    with interrupt, tqdm(total=n_steps, unit="step", disable=(None if progress is None else not progress),
                         leave=False, desc="simulate") as bar:
        for b in range(n_blocks):
            lo, hi = b * block, min((b + 1) * block, n_steps)
            if controller is not None:
                _apply_controller(controller, model, lo * dt_, X[:, lo], commands[:, lo:lo + block], driven,
                                  setup)
            buffer.set_arg(0, memoryview(flat["X"][n_x * lo:n_x * (lo + 1)]))
            buffer.set_arg(1, memoryview(flat["Z"][n_z * lo:n_z * (lo + 1)]))
            buffer.set_arg(2, memoryview(commands_flat[n_c * lo:n_c * (lo + block)]))
            buffer.set_res(0, memoryview(flat["X"][n_x * (lo + 1):n_x * (lo + 1 + block)]))
            buffer.set_res(1, memoryview(flat["Z"][n_z * (lo + 1):n_z * (lo + 1 + block)]))
            buffer.set_res(2, memoryview(flat["U"][n_u * lo:n_u * (lo + block)]))
            trigger()
            m = hi - lo
            bar.update(m)
            xb, zb = X[:, lo + 1:hi + 1], Z[:, lo + 1:hi + 1]
            bad = ~np.all(np.isfinite(xb), axis=0) | np.any(np.abs(xb[:len(model.velocity_names)]) > DIVERGENCE_SPEED,
                                                            axis=0)
            done = zb[CONTROLLER_NAMES.index("done")] > 0.5
            if np.any(bad):
                j = int(np.argmax(bad))
                end = lo + j  # keep the last good state (index end); step end -> end + 1 blew up
                state = ", ".join(f"{n}={v:.4g}" for n, v in zip(model.state_names, xb[:, j], strict=True))
                message = (f"simulation diverged at t = {(end + 1) * dt_:.4g} s: {state}; "
                           f"results kept up to t = {end * dt_:.4g} s")
                status = "diverged"
                warnings.warn(message, SimulationWarning, stacklevel=2)
                break
            if np.any(done):
                end = lo + int(np.argmax(done)) + 1
                status, message = "mission complete", f"last waypoint reached at t = {end * dt_:.4g} s"
                break
    if interrupt.caught:  # Ctrl-C: keep the blocks finished before the one it stopped (steps up to lo)
        end, status = lo, "interrupted"
        message = f"interrupted by the user; results kept up to t = {end * dt_:.4g} s"
        warnings.warn(message, SimulationWarning, stacklevel=2)
    U[:, end] = U[:, end - 1] if end > 0 else 0.0
    keep = slice(0, end + 1)
    cmds = commands[:, keep]
    if setup.n_waypoints and end > 0:  # guidance set the goals: record those instead of the (absent) commands
        for row, goal in (("depth_cmd", "goal_depth"), ("heading_cmd", "goal_heading")):
            cmds[COMMAND_NAMES.index(row), :end] = Z[CONTROLLER_NAMES.index(goal), 1:end + 1]
            cmds[COMMAND_NAMES.index(row), end] = cmds[COMMAND_NAMES.index(row), end - 1]
    time = np.arange(end + 1) * opts["dt"]
    return SimResult(time=time, states=X[:, keep].T, inputs=U[:, keep].T, commands=cmds.T, controller=Z[:, keep].T,
                     state_names=model.state_names, input_names=model.input_names,
                     command_names=COMMAND_NAMES, controller_names=CONTROLLER_NAMES, status=status, message=message,
                     warnings=setup.notes,
                     given_commands=setup.given + (("depth_cmd", "heading_cmd") if setup.n_waypoints else ()),
                     log=opts["log"],
                     metadata={"dt": opts["dt"], "vehicle": (vehicle or model.vehicle).name, "dof": model.dof})


class _Interrupt:
    """Context that ends its block quietly on Ctrl-C and remembers it (so the steps done can be returned)."""

    caught = False

    def __enter__(self):
        return self

    def __exit__(self, kind, value, traceback) -> bool:
        self.caught = kind is not None and issubclass(kind, KeyboardInterrupt)
        return self.caught


@dataclass
class BatchResult:
    """Final states of a batch of missions: ``final_states`` shape (n_missions, n_x); ``diverged`` (n_missions,)."""

    final_states: np.ndarray
    diverged: np.ndarray
    state_names: tuple


def simulate_batch(model: Model, commands: Mapping[str, Any], *, duration: float, initial_states: ArrayLike,
                   currents: ArrayLike | None = None, dt: float = 0.01, autopilot: AutopilotConfig | dict | None = None,
                   block: int = 100, vehicle: Vehicle | None = None, workers: int = 2) -> BatchResult:
    """Run many missions with the same commands from different initial states and constant currents.

    The compiled block (:func:`auvsym.sim.loop.rollout`) is mapped over the missions; the missions are
    split between ``workers`` forked processes (CasADi's thread map does not run compiled externals in
    parallel). Only the final states are returned.

    Parameters
    ----------
    model : Model
        From :func:`auvsym.build_model`, as for :func:`simulate`.
    commands : mapping
        As for :func:`simulate` (shared by all missions).
    duration : float
        [s], a whole number of blocks of ``block`` steps.
    initial_states : array_like, shape (n_missions, n_x)
        Initial state of each mission in ``model.state_names`` order (SI).
    currents : ndarray, shape (n_missions, 3), optional
        Constant NED current per mission [m/s] (3DOF models: north and down used).
    dt : float, default 0.01
        Step [s].
    autopilot : AutopilotConfig or dict, optional
        Control choices, gains and rates, as for :func:`simulate`.
    block : int, default 100
        Steps per mission per call.
    vehicle : Vehicle, optional
        Coefficient values (default: the model's).
    workers : int, default 2
        Processes (1: run here; more need the "fork" start method, else run here).

    Returns
    -------
    BatchResult
    """
    import multiprocessing

    x0s = np.atleast_2d(np.asarray(initial_states, dtype=float))
    n = x0s.shape[0]
    setup = _prepare(model, as_schedules(commands), duration, dt, None, None, None,
                     AutopilotConfig.from_dict(autopilot) if isinstance(autopilot, dict) else autopilot, vehicle)
    if setup.commands.shape[1] % block:
        raise ValueError(f"batched duration must be a whole number of blocks ({block} steps of {dt} s)")
    currents = np.zeros((n, 3)) if currents is None else np.asarray(currents, dtype=float)
    if currents.shape != (n, 3):
        raise ValueError(f"currents must have shape ({n}, 3), got {currents.shape}")
    rollout(model, 0, 0, block, True)  # compile here, before any fork
    job = (model, setup, x0s, currents, block, model.param_values(vehicle))
    parts = np.array_split(np.arange(n), max(1, min(workers, n)))
    if len(parts) > 1 and "fork" in multiprocessing.get_all_start_methods():
        global _BATCH_JOB
        _BATCH_JOB = job
        try:
            with multiprocessing.get_context("fork").Pool(len(parts)) as pool:
                finals = pool.map(_batch_part, parts)
        finally:
            _BATCH_JOB = None
    else:
        finals = [_run_batch(*job, np.arange(n))]
    final = np.concatenate(finals, axis=0)
    diverged = ~np.all(np.isfinite(final), axis=1) | np.any(
        np.abs(final[:, :len(model.velocity_names)]) > DIVERGENCE_SPEED, axis=1)
    return BatchResult(final_states=final, diverged=diverged, state_names=model.state_names)


_BATCH_JOB = None  # the batch a forked worker runs a part of


def _controller_period(rate: float, dt: float) -> int:
    k = 1.0 / (rate * dt) if rate > 0 else 0.0
    if abs(k - round(k)) > 1e-6 or round(k) < 1:
        raise ValueError(f"controller_rate = {rate} Hz is not dt = {dt} s times a whole number of steps")
    return int(round(k))


def _autopilot_rows(settings) -> set:
    """Command rows whose actuator an autopilot drives in this run (settings vector ``g``)."""
    from .loop import SETTING_NAMES

    g = dict(zip(SETTING_NAMES, settings, strict=False))  # settings go on with mass-matrix and waypoint rows
    flags = {"delta_s": "fin_law", "n_vctt_fwd": "vctt_law", "n_vctt_aft": "vctt_law", "delta_r": "rudder_on",
             "n_hctt_fwd": "hctt_on", "n_hctt_aft": "hctt_on", "n_prop": "speed_on"}
    return {row for row, flag in flags.items() if g[flag] > 0.5}


def _apply_controller(controller, model, t, x, columns, driven, setup) -> None:
    """Call a Python controller at time ``t`` and hold its outputs in the command ``columns`` (in place)."""
    outputs = controller(t, dict(zip(model.state_names, map(float, x), strict=True)))
    for name, value in dict(outputs or {}).items():
        if name not in model.actuator_names:
            raise ValueError(f"controller returned {name!r}, not an actuator of this model; actuators: "
                             f"{', '.join(model.actuator_names)}")
        if name in driven:
            raise ValueError(f"controller returned {name!r}, which an autopilot drives in this run")
        value = float(value)
        if not np.isfinite(value):
            raise ValueError(f"controller returned {name} = {value} at t = {t:g} s")
        columns[COMMAND_NAMES.index(name)] = value
        if name not in setup.given:
            setup.given = tuple(sorted({*setup.given, name}))


def _batch_part(indices):
    return _run_batch(*_BATCH_JOB, indices)


def _run_batch(model, setup, x0s, currents, block, p, indices) -> np.ndarray:
    """Final states, shape (len(indices), n_x), of missions ``indices`` run one after the other per block."""
    import casadi as ca

    n = len(indices)
    single = rollout(model, 0, 0, block, True)
    mapped = single.map(n, "serial")
    x_in, z_in = ca.MX.sym("x0", single.size1_in(0), n), ca.MX.sym("z0", single.size1_in(1), n)
    c_in = ca.MX.sym("C", single.size1_in(2), block * n)
    p_in, g_in = ca.MX.sym("p", single.size1_in(3)), ca.MX.sym("g", single.size1_in(4))
    X, Z, _ = mapped(x_in, z_in, c_in, ca.repmat(p_in, 1, n), ca.repmat(g_in, 1, n))
    last = list(range(block - 1, block * n, block))
    batch = ca.Function("auvsym_batch", [x_in, z_in, c_in, p_in, g_in], [X[:, last], Z[:, last]])
    n_c = setup.commands.shape[0]
    x = np.asfortranarray(x0s[indices].T).reshape(-1, order="F").copy()
    z = np.tile(setup.z0, n)
    x_out, z_out = np.zeros_like(x), np.zeros_like(z)
    chunk = np.zeros((n_c, block * n), order="F")
    buffer, trigger = batch.buffer()
    for i, arg in enumerate((x, z, chunk.reshape(-1, order="F"), np.ascontiguousarray(p), setup.settings)):
        buffer.set_arg(i, memoryview(arg))
    buffer.set_res(0, memoryview(x_out))
    buffer.set_res(1, memoryview(z_out))
    ci = COMMAND_NAMES.index("current_x")
    view = chunk.reshape((n_c, block, n), order="F")  # [row, step, mission]: mission i is columns i*block...
    for b in range(setup.commands.shape[1] // block):
        view[:] = setup.commands[:, b * block:(b + 1) * block, None]
        view[ci:ci + 3] = currents[indices].T[:, None, :]
        trigger()
        x[:], z[:] = x_out, z_out
    return x.reshape((-1, n), order="F").T.copy()
