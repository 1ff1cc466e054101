"""Gain schedules: designs over a speed grid as one autopilot that interpolates its gains with speed.

:func:`tune_gain_schedule` designs a depth PID (and, on a 6DOF model, a heading PID) at each grid
speed and gathers them into a :class:`GainSchedule`. Its :meth:`GainSchedule.autopilot` is an
:class:`~auvsym.sim.AutopilotConfig` with a ``schedule`` table (gains, filters and trims against
speed) that the simulator interpolates at the measured speed, integrating the integral *terms* so
that a gain changing with speed moves no output (:mod:`auvsym.sim.autopilots`); it is written as the
autopilot file missions read (:meth:`GainSchedule.write`).

A "combined" schedule hands depth over from the VCTTs (low speed) to the stern plane (high speed)
through the combined law's band ``(ctt_full_speed, ctt_off_speed)``, in which the VCTTs' share falls
from 1 to 0. The band is chosen from the vehicle (:func:`handover_band`): it ends where the stern
plane alone trims with a reserve, and it starts low enough that every blended trim in it keeps both
actuator sets inside their reserve; the simulator's default band (0.6-1.2 m/s) does not fit the CAVR
REMUS, whose reversed stern plane cannot trim alone below about 1.4 m/s.

:meth:`GainSchedule.check_handover` checks the band for a bumpless transfer: at speeds through it the
interpolated design is analysed on the sampled loop at that speed (stable, margins), the scheduled
trim is compared with the true one, and the simulator flies a mission that slows from above to
below the band (:meth:`GainSchedule.fly_slowdown`); the depth excursion must stay within the bound
the schedule states (``ScheduleSpec.max_excursion``).
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import AuvsymError
from ..model import Model
from ..plant import Plant
from .heading import heading_spec, tune_heading
from .loop import SampledLoop, axis_plant, command_map
from .operating_point import TrimInfeasibleError, trim
from .tuning import PidDesign, PidSpec, design_trim, fin_sign, tune_pid

if TYPE_CHECKING:
    from ..sim.autopilots import AutopilotConfig

__all__ = ["ScheduleSpec", "GainSchedule", "HandoverCheck", "SlowdownRun", "tune_gain_schedule", "tune_schedule",
           "handover_band"]

#: Fraction of an actuator's range a trim may use and leave the rest to control.
_TRIM_RESERVE = 0.8


@dataclass(frozen=True)
class ScheduleSpec:
    """Targets of a gain schedule.

    Attributes
    ----------
    depth : PidSpec
        Targets of each depth design (default overshoot <= 30 %: the reversed stern plane at speed
        cannot do 20 % within its headroom).
    heading : PidSpec or None
        Targets of each heading design (default :func:`~auvsym.linear.heading.heading_spec`); None: no
        heading schedule (the simulator's default heading gains fly).
    max_excursion : float
        The largest depth excursion [m] allowed while the vehicle slows through the hand-over band.
    slowdown : tuple of float
        ``(start, end)`` speeds [m/s] of the hand-over mission (default from 1.5 to 0.3 m/s).
    deceleration : float
        Of the hand-over mission's speed command [m/s^2].
    """

    depth: PidSpec = field(default_factory=lambda: PidSpec(overshoot=0.3))
    heading: PidSpec | None = field(default_factory=heading_spec)
    max_excursion: float = 0.5
    slowdown: tuple[float, float] = (1.5, 0.3)
    deceleration: float = 0.01

    def __post_init__(self):
        if not self.max_excursion > 0:
            raise ValueError(f"ScheduleSpec max_excursion={self.max_excursion} must be > 0 m")
        if not self.slowdown[0] > self.slowdown[1] >= 0:
            raise ValueError(f"ScheduleSpec slowdown={self.slowdown} must go from a higher to a lower speed >= 0")
        if not 0 < self.deceleration <= 1:
            raise ValueError(f"ScheduleSpec deceleration={self.deceleration} must be in (0, 1] m/s^2")


@dataclass(frozen=True)
class SlowdownRun:
    """The hand-over mission flown by the simulator.

    Attributes
    ----------
    excursion : float
        Largest |depth - commanded depth| over the run [m].
    at : float
        Speed [m/s] at which it occurred.
    t, speed, depth, vctt, stern : ndarray
        Time [s], surge speed [m/s], depth [m], mean VCTT [RPM] and stern plane [rad] per step.
    status : str
        The simulation's status.
    """

    excursion: float
    at: float
    t: np.ndarray = field(repr=False)
    speed: np.ndarray = field(repr=False)
    depth: np.ndarray = field(repr=False)
    vctt: np.ndarray = field(repr=False)
    stern: np.ndarray = field(repr=False)
    status: str = "completed"


@dataclass(frozen=True)
class HandoverCheck:
    """The hand-over band's check (module docstring).

    Attributes
    ----------
    speeds : ndarray
        Speeds through the band checked [m/s].
    stable : ndarray of bool
        The interpolated design's sampled loop is stable at each.
    phase_margin, gain_margin : ndarray
        Its margins there [deg, dB] (nan where unstable).
    trim_error : dict of str to ndarray
        Scheduled minus true trim of the stern plane [rad] and of the applied mean VCTT [RPM].
    slowdown : SlowdownRun
    bound : float
        The stated bound on the excursion [m].
    """

    speeds: np.ndarray
    stable: np.ndarray
    phase_margin: np.ndarray
    gain_margin: np.ndarray
    trim_error: dict
    slowdown: SlowdownRun
    bound: float

    @property
    def bumpless(self) -> bool:
        """Stable through the band and the excursion within the bound."""
        return bool(np.all(self.stable)) and self.slowdown.excursion <= self.bound

    def summary(self) -> str:
        """The check in a few lines of text."""
        pm = self.phase_margin[self.stable]
        gm = self.gain_margin[self.stable]
        stern = float(np.rad2deg(np.max(np.abs(self.trim_error["delta_s"]))))
        vctt = float(np.max(np.abs(self.trim_error["vctt"])))
        lines = [f"hand-over band checked at {self.speeds.size} speeds {self.speeds[0]:g}-{self.speeds[-1]:g} m/s: "
                 + ("stable at all" if np.all(self.stable) else f"UNSTABLE at {np.sum(~self.stable)}")
                 + (f", phase margin >= {np.min(pm):.1f} deg, gain margin >= {np.min(gm):.1f} dB" if pm.size else ""),
                 f"scheduled trim minus true trim: stern plane up to {stern:.2f} deg, VCTT up to {vctt:.0f} RPM "
                 "(the integrators take it up)",
                 f"slowing {self.slowdown.speed[0]:.2f} -> {self.slowdown.speed[-1]:.2f} m/s: largest depth excursion "
                 f"{self.slowdown.excursion:.3f} m at {self.slowdown.at:.2f} m/s (bound {self.bound:g} m): "
                 + ("within" if self.slowdown.excursion <= self.bound else "ABOVE")]
        return "\n".join(lines)


@dataclass(frozen=True, eq=False)
class GainSchedule:
    """Designs over a speed grid, flown as one autopilot that interpolates with speed (module docstring).

    Attributes
    ----------
    designs : tuple of PidDesign
        The depth designs, by increasing speed.
    heading : tuple of PidDesign
        The heading designs at the same speeds (empty without a heading schedule).
    band : tuple of float
        The combined law's hand-over band ``(ctt_full_speed, ctt_off_speed)`` [m/s].
    spec : ScheduleSpec
    model : Model
        The model designed on.
    skipped : tuple of (float, str)
        Grid speeds without a design and why.
    """

    designs: tuple
    heading: tuple
    band: tuple[float, float]
    spec: ScheduleSpec
    model: Model = field(repr=False)
    skipped: tuple = ()

    def __iter__(self) -> Iterator[PidDesign]:
        return iter(self.designs)

    def __len__(self) -> int:
        return len(self.designs)

    def __getitem__(self, k: int) -> PidDesign:
        return self.designs[k]

    @property
    def speeds(self) -> np.ndarray:
        """The grid speeds with a design [m/s]."""
        return np.array([d.speed for d in self.designs])

    @property
    def controller(self) -> str:
        """The depth controller scheduled."""
        return self.designs[0].controller

    def autopilot(self, model: Model | None = None) -> AutopilotConfig:
        """The simulator's autopilot that flies the schedule: the depth (and heading) law of the designs, their
        fixed settings (rate, delay, noise, band), and a ``schedule`` table of every setting that varies.

        Parameters
        ----------
        model : Model, optional
            The model designed on (default the schedule's).

        Returns
        -------
        AutopilotConfig
        """
        from ..sim.autopilots import SCHEDULED_SETTINGS

        model = self.model if model is None else model
        rows = []
        for k, depth in enumerate(self.designs):
            config = depth.autopilot(model)
            if self.heading:
                config = self.heading[k].autopilot(model, base=config)
            rows.append(config)
        table = [("speed", tuple(float(s) for s in self.speeds))]
        for name in SCHEDULED_SETTINGS:
            values = tuple(float(getattr(c, name) or 0.0) for c in rows)
            if any(v != values[0] for v in values):
                table.append((name, values))
        return replace(rows[0], schedule=tuple(table), ctt_full_speed=self.band[0], ctt_off_speed=self.band[1])

    def write(self, path: str | Path, comment: str = "") -> Path:
        """Write :meth:`autopilot` as an autopilot file (``autopilot = "FILE"`` in a mission).

        Parameters
        ----------
        path : str or Path
            The TOML file.
        comment : str
            Lines written as comments at the top.

        Returns
        -------
        Path
        """
        from ..sim.autopilots import write_autopilot

        design = {"kind": "gain schedule", "controller": self.controller, "vehicle": self.model.vehicle.name,
                  "speed_min_m_s": float(self.speeds[0]), "speed_max_m_s": float(self.speeds[-1]),
                  "ctt_full_speed": self.band[0], "ctt_off_speed": self.band[1],
                  "max_depth_excursion_m": self.spec.max_excursion}
        return write_autopilot(path, self.autopilot(), design, comment)

    def fly_slowdown(self, model: Model | None = None, *, depth: float | None = None, hold: float = 100.0,
                     dt: float = 0.01) -> SlowdownRun:
        """Fly the hand-over mission in the simulator: hold depth while the speed command falls from
        ``spec.slowdown[0]`` to ``spec.slowdown[1]`` at ``spec.deceleration``, then hold it for ``hold`` s.

        Parameters
        ----------
        model : Model, optional
            The model to fly (default the schedule's).
        depth : float, optional
            [m] (default the designs' trim depth).
        hold : float
            Seconds flown at the start speed before slowing and at the end speed after [s].
        dt : float
            Integration step [s].

        Returns
        -------
        SlowdownRun
        """
        from ..sim import simulate

        model = self.model if model is None else model
        depth = self.designs[0].op.depth if depth is None else depth
        start, end = self.spec.slowdown
        ramp = (start - end) / self.spec.deceleration
        op = trim(model, start, depth, actuators="both")
        initial = {name: op.state(name) for name in model.state_names if name not in model.inert_states}
        commands = {"speed_cmd": [(0.0, start), (hold, start), (hold + ramp, end)], "depth_cmd": depth}
        if "psi" in model.state_names:
            commands["heading_cmd_deg"] = 0.0
        duration = dt * round((2 * hold + ramp) / dt)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            run = simulate(model, commands, duration=duration, dt=dt, initial=initial, autopilot=self.autopilot(model),
                           progress=False)
        error = np.abs(run["z"] - depth)
        k = int(np.argmax(error))
        vctt = 0.5 * (run["n_vctt_fwd"] + run["n_vctt_aft"])
        return SlowdownRun(float(error[k]), float(run["u"][k]), run.time, run["u"], run["z"], vctt, run["delta_s"],
                           run.status)

    def check_handover(self, model: Model | None = None, *, step: float = 0.05) -> HandoverCheck:
        """Check the hand-over band for a bumpless transfer (module docstring).

        Parameters
        ----------
        model : Model, optional
            Default the schedule's.
        step : float
            Spacing of the speeds checked through the band [m/s].

        Returns
        -------
        HandoverCheck
        """
        model = self.model if model is None else model
        config = self.autopilot(model)
        lo = max(self.band[0], float(self.speeds[0]))
        hi = min(self.band[1], float(self.speeds[-1]))
        speeds = np.arange(lo, hi + step / 2, step)
        stable, pm, gm = [], [], []
        errors = {"delta_s": [], "vctt": []}
        spec = self.designs[0].spec
        for u in speeds:
            gains = _interpolated(config, u)
            op = design_trim(model, "depth", self.controller, float(u), self.designs[0].op.depth, self.band)
            cmap = command_map(model, "depth", self.controller, float(u), self.band,
                               fin_sign(model, op) if self.controller == "combined" else 1.0)
            k = cmap.scale.get("vctt", cmap.scale.get("dive"))
            loop_name = "vctt" if "vctt" in cmap.scale else "dive"
            # the interpolated gains in command units (the combined law's share is in the plant at u)
            kp, ki, kd, tf = (gains[f"{loop_name}_{g}"] / (k if g != "Tf" else 1.0) for g in ("Kp", "Ki", "Kd", "Tf"))
            loop = SampledLoop(axis_plant(model, op, cmap), kp, ki, kd, tf, spec.sample_rate, spec.delay)
            ok = loop.stable
            margins = loop.margins() if ok else None
            stable.append(ok)
            pm.append(margins.phase_margin if ok else np.nan)
            gm.append(margins.gain_margins if ok else np.nan)
            share = cmap.share.get("vctt", 1.0)
            applied = share * gains["vctt_trim"] if "vctt" in cmap.scale else 0.0
            errors["delta_s"].append(gains["dive_trim"] - op.input("delta_s"))
            errors["vctt"].append(applied - 0.5 * (op.input("n_vctt_fwd") + op.input("n_vctt_aft")))
        return HandoverCheck(speeds, np.array(stable), np.array(pm), np.array(gm),
                             {k: np.array(v) for k, v in errors.items()}, self.fly_slowdown(model),
                             self.spec.max_excursion)

    def table(self) -> str:
        """One line per grid speed: the depth gains and margins (and the heading gains), as text."""
        head = (f"{'u [m/s]':>8s} {'Kp':>10s} {'Ki':>10s} {'Kd':>10s} {'Tf [s]':>7s} {'wc':>7s} {'PM':>6s} "
                f"{'GM [dB]':>8s} {'NL os %':>8s}")
        if self.heading:
            head += f" | {'heading Kp':>10s} {'Kd':>8s} {'PM':>6s} {'NL os %':>8s}"
        lines = [head]
        for k, d in enumerate(self.designs):
            os_nl = f"{100 * d.nonlinear.overshoot:8.1f}" if d.nonlinear is not None else f"{'-':>8s}"
            row = (f"{d.speed:8.3f} {d.kp:10.4g} {d.ki:10.4g} {d.kd:10.4g} {d.tf:7.3g} {d.crossover:7.4f} "
                   f"{d.phase_margin:6.1f} {d.gain_margin:8.1f} {os_nl}")
            if self.heading:
                h = self.heading[k]
                h_os = f"{100 * h.nonlinear.overshoot:8.1f}" if h.nonlinear is not None else f"{'-':>8s}"
                row += f" | {h.kp:10.4g} {h.kd:8.4g} {h.phase_margin:6.1f} {h_os}"
            lines.append(row)
        for speed, why in self.skipped:
            lines.append(f"{speed:8.3f}  no design: {why}")
        return "\n".join(lines)


def _interpolated(config, speed: float) -> dict:
    """The scheduled settings of ``config`` at ``speed`` (linear, held beyond the table), the rest as set."""
    speeds, table = config.schedule_table()
    values = {name: float(getattr(config, name) or 0.0) for name in ("dive_Kp", "dive_Ki", "dive_Kd", "dive_Tf",
                                                                        "dive_trim", "vctt_Kp", "vctt_Ki", "vctt_Kd",
                                                                        "vctt_Tf", "vctt_trim")}
    for name, column in table.items():
        values[name] = float(np.interp(speed, speeds, column))
    return values


def handover_band(model: Model, speeds: Iterable[float], depth: float = 10.0) -> tuple[float, float]:
    """The hand-over band of a combined depth schedule on ``speeds`` (module docstring).

    ``ctt_off_speed`` is the lowest grid speed at which the stern plane alone trims within
    ``0.8 stern_max``; ``ctt_full_speed`` the lowest grid speed below it such that, at every grid
    speed in the band, the blended trim (:func:`~auvsym.linear.tuning.design_trim`) keeps the stern
    plane within 0.8 of its range and the VCTT command (before the speed weight) within 0.8 of theirs.

    Parameters
    ----------
    model : Model
        A model with stern plane and VCTTs.
    speeds : iterable of float
        The grid [m/s], increasing.
    depth : float
        [m].

    Returns
    -------
    tuple of float
        ``(ctt_full_speed, ctt_off_speed)`` [m/s].

    Raises
    ------
    AuvsymError
        No grid speed where the fins alone trim with the reserve, or no band below it.
    """
    grid = np.round(np.asarray(sorted(float(s) for s in speeds)), 9)
    acts = Plant.of(model).actuators
    stern, vctt = acts["delta_s"].high, acts["n_vctt_fwd"].high
    off = None
    for u in grid:
        try:
            op = trim(model, float(u), depth, actuators="fins")
        except TrimInfeasibleError:
            continue
        if abs(op.input("delta_s")) <= _TRIM_RESERVE * stern:
            off = float(u)
            break
    if off is None:
        raise AuvsymError(f"the stern plane of {model.vehicle.name} does not trim alone within {_TRIM_RESERVE:.0%} of "
                          f"its range at any speed of {grid[0]:g}-{grid[-1]:g} m/s: no fins -> VCTT hand-over band")
    best = None
    for full in grid[grid < off][::-1]:
        ok = True
        for u in grid[(grid >= full) & (grid < off)]:
            try:
                op = design_trim(model, "depth", "combined", float(u), depth, (full, off))
            except TrimInfeasibleError:
                ok = False
                break
            share = float(np.clip((off - u) / (off - full), 0.0, 1.0))
            mean = 0.5 * (op.input("n_vctt_fwd") + op.input("n_vctt_aft"))
            if abs(op.input("delta_s")) > _TRIM_RESERVE * stern or (share > 0 and mean / share > _TRIM_RESERVE * vctt):
                ok = False
                break
        if not ok:
            break
        best = float(full)
    if best is None:
        raise AuvsymError(f"no hand-over band ending at {off:g} m/s keeps the blended trims of {model.vehicle.name} "
                          f"within {_TRIM_RESERVE:.0%} of the stern-plane and VCTT ranges")
    return best, off


def tune_gain_schedule(model: Model, speeds: Iterable[float], controller: str = "combined", *, depth: float = 10.0,
                       spec: ScheduleSpec | PidSpec | None = None, band: tuple[float, float] | None = None,
                       progress: bool = False) -> GainSchedule:
    """Design a gain schedule over ``speeds`` (module docstring).

    Parameters
    ----------
    model : Model
        A model with the actuators ``controller`` uses (6DOF for a heading schedule).
    speeds : iterable of float
        Grid speeds [m/s], increasing; a speed without a design is skipped (listed in ``skipped``).
    controller : {"fins", "vctt", "combined"}
        The depth controller.
    depth : float
        Trim depth [m].
    spec : ScheduleSpec or PidSpec, optional
        Targets (a PidSpec: the depth targets, no heading schedule).
    band : tuple of float, optional
        Hand-over band of a combined schedule (default :func:`handover_band`).
    progress : bool
        Show a progress bar over the speeds.

    Returns
    -------
    GainSchedule

    Raises
    ------
    AuvsymError
        Fewer than two speeds have a design.
    """
    from tqdm import tqdm

    if isinstance(spec, PidSpec):
        spec = ScheduleSpec(depth=spec, heading=None)
    spec = spec or ScheduleSpec()
    grid = np.round(np.asarray(sorted(float(s) for s in speeds)), 9)  # 0.6 rather than 0.6000000000000001
    if controller == "combined" and band is None:
        band = handover_band(model, grid, depth)
    heading_on = spec.heading is not None and "psi" in model.state_names
    designs, headings, skipped = [], [], []
    for u in tqdm(grid, desc="schedule", unit="speed", leave=False, disable=not progress):
        try:
            d = tune_pid(model, float(u), controller, depth=depth, spec=spec.depth, band=band)
            h = (tune_heading(model, float(u), "combined", depth=depth, spec=spec.heading, band=band)
                 if heading_on else None)
        except (TrimInfeasibleError, AuvsymError, ValueError) as exc:
            skipped.append((float(u), str(exc)))
            continue
        designs.append(d)
        if h is not None:
            headings.append(h)
    if len(designs) < 2:
        raise AuvsymError(f"a gain schedule needs designs at two speeds or more; got {len(designs)} on "
                          f"{grid[0]:g}-{grid[-1]:g} m/s" + (f" ({skipped[0][1]})" if skipped else ""))
    used = band or (designs[0].cmap.band if designs else (0.6, 1.2))
    return GainSchedule(tuple(designs), tuple(headings), tuple(used), spec, model, tuple(skipped))


def tune_schedule(model: Model, speeds: Iterable[float], controller: str = "vctt", *, depth: float = 10.0,
                  spec: PidSpec | None = None, band: tuple[float, float] | None = None) -> GainSchedule:
    """A gain schedule of depth PIDs over ``speeds`` (:func:`auvsym.linear.schedule.tune_gain_schedule`).

    Parameters
    ----------
    model : Model
        A model with the actuators ``controller`` uses.
    speeds : iterable of float, length n
        Trim speeds [m/s], increasing.
    controller : {"fins", "vctt", "combined"}
        See the module docstring.
    depth : float
        Trim depth [m].
    spec : PidSpec, optional
        Targets, as in :func:`tune_pid`.
    band : tuple of float, optional
        Hand-over band of a combined schedule [m/s] (default chosen from the vehicle).

    Returns
    -------
    GainSchedule
        Iterates over its :class:`PidDesign` s.
    """
    return tune_gain_schedule(model, speeds, controller, depth=depth, spec=spec, band=band)
