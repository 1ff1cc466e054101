"""PID design for the depth and heading autopilots, discrete at the autopilot's rate, checked on the nonlinear model.

Controllers (the command and its map onto the simulator's loops are :class:`~auvsym.linear.loop.CommandMap`):

* depth (error ``e = z_ref - z`` [m], NED; the PID adds to the trim setting):

  - ``"fins"``: stern plane, command in rad (gains rad/m); trimmed with the fins only;
  - ``"vctt"``: both VCTTs get the same command in RPM (gains RPM/m, the units of the seed's Table 8.2
    gains 800 / 2.5 / 15.1); trimmed with the CTTs only;
  - ``"combined"``: one PID whose command c is a fraction of full scale sent to both actuator sets,
    ``delta_s = s c stern_max`` and ``n_vctt = c n_max`` before the combined law's speed weight
    (gains 1/m). ``s = -1`` when the stern plane moves depth against the VCTTs (the CAVR REMUS: its
    stern plane is reversed in steady state), so the two cooperate; trimmed with both, the VCTT trim
    weighted so that it fits their share;

* heading (error ``e = wrap(psi_ref - psi)`` [rad], :func:`auvsym.linear.heading.tune_heading`):
  ``"rudder"`` (rad/rad, ``delta_r = -output``), ``"hctt"`` (the forward HCTT's force, N/rad, through
  the thrust law's inverse) and ``"combined"``.

The PID is the simulator's: ``C(s) = Kp + Ki / s`` on the error and ``Kd s / (Tf s + 1)`` on the
measurement, sampled at the autopilot rate with one sample of computation delay by default
(:class:`~auvsym.linear.loop.SampledLoop`). Design by loop shaping at a crossover frequency ``wc``:
the integral and derivative times keep ``Ti = k Td`` (k = 4, 10 or 25) and ``Tf = Td / N`` (N = 10,
5, 2.5 or 1.5: the derivative filter is chosen by the tuner); ``Td`` gives the phase needed for the
phase margin (plus a 5, 15 or 25 deg cushion and the lag of the hold and the delay, ``wc T (1/2 +
delay)``) and ``Kp`` puts the crossover at ``wc``. Each candidate is judged on the *discrete* loop:
closed-loop stable, phase, gain margins (python-control ``stability_margins``, see
:func:`~auvsym.linear.loop.loop_margins`), overshoot and settling of the sampled step, peak command
within the actuator headroom at trim, and, with sensor noise, the RMS command it causes within
``PidSpec.max_jitter`` of full scale. ``objective="fastest"`` takes the fastest crossover meeting all
of it; ``"itae"`` the candidate with the least ITAE of the sampled step. With ``PidSpec.verify`` the
winner must also meet the overshoot and settling bounds when the simulator flies it
(:func:`nonlinear_step`); otherwise the next candidate is tried. A requested crossover is used as is.

The plant is the axis' part of the linear model (:func:`~auvsym.linear.loop.axis_plant`): at a
straight and level trim nothing couples the vertical to the horizontal plane, and the propeller holds
u (its weak coupling is left out of the design and is present in the nonlinear verification).

A design is what the simulator flies: :meth:`PidDesign.autopilot` is the
:class:`~auvsym.sim.AutopilotConfig` (gains, filter, trim, rate, delay, sensor noise), and every
nonlinear check runs :func:`auvsym.simulate` with it.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import control
import numpy as np
from numpy.typing import ArrayLike

from ..errors import AuvsymError
from ..model import Model
from ..plant import Plant
from .loop import AXES, CommandMap, Margins, SampledLoop, axis_plant, command_map, continuous_loop, loop_margins
from .operating_point import OperatingPoint, trim

if TYPE_CHECKING:
    from ..sim.autopilots import AutopilotConfig
    from ..vehicle import Vehicle

__all__ = ["CONTROLLERS", "OBJECTIVES", "PidSpec", "PidDesign", "NonlinearStep", "depth_plant", "pid_loop",
           "tune_pid", "evaluate_gains", "nonlinear_step", "noise_run", "seed_gains",
           "step_metrics", "design_trim", "fin_sign"]

#: Depth controller name -> (actuator set used for the trim, gain units).
CONTROLLERS = {"fins": ("fins", "rad/m"), "vctt": ("ctt", "RPM/m"), "combined": ("both", "1/m")}
#: What the tuner optimises among the candidates that meet every bound.
OBJECTIVES = ("fastest", "itae")
#: Ratios Ti / Td tried (4 is the classic choice; larger puts the integral zero further below crossover,
#: which lowers the overshoot on near-double-integrator plants such as the VCTT heave at low speed).
_TI_OVER_TD = (4.0, 10.0, 25.0)
#: Extra phase margin the loop-shaping step aims for above the requirement [deg].
_PM_CUSHIONS = (5.0, 15.0, 25.0)
#: Derivative filter ratios Td / Tf tried by axis, least filtering first. Heading starts unfiltered (inf:
#: Tf = 0): its rate is the yaw-rate gyro's, and the yaw-unstable plant needs the phase lead.
_TD_OVER_TF = {"depth": (10.0, 5.0, 2.5, 1.5), "heading": (np.inf, 10.0, 5.0, 2.5)}
_DEFAULT_RATE = 10.0
#: Candidates that pass the linear checks flown in the simulator before the tuner gives up.
_MAX_NONLINEAR = 12


@dataclass(frozen=True)
class PidSpec:
    """Design targets.

    Attributes
    ----------
    phase_margin : float
        Minimum phase margin of the discrete loop [deg].
    gain_margin : float
        Minimum gain margin of the discrete loop [dB], both ways: the gain may grow and (for an
        open-loop unstable plant) shrink by this much.
    overshoot : float
        Maximum overshoot of the step response [fraction of the step], linear and nonlinear.
    step : float
        Reference step [m for depth, rad for heading] whose peak command must fit the actuator
        headroom at trim; the nonlinear check flies it.
    crossover : float or None
        Requested crossover frequency [rad/s]; None for the best design that meets the rest.
    settling_time : float or None
        Maximum 2 % settling time of the step [s], linear and nonlinear; None for no bound.
    verify : bool
        Also require the nonlinear closed-loop step (:func:`nonlinear_step`) to meet the overshoot and
        settling bounds.
    rate : float or None
        Autopilot sample rate [Hz] (None: the simulator's default, 10 Hz); ``100 / rate`` must be a whole
        number for the simulator's 0.01 s step.
    delay : int
        Samples of computation delay (0 or 1).
    noise : float
        Standard deviation of the axis' output sensor (depth [m] or heading [rad]), white, one value per
        sample; 0 for none. The design flies with it.
    max_jitter : float
        With noise: the largest RMS command it may cause [fraction of the command's full scale].
    objective : {"fastest", "itae"}
        Among the candidates that meet every bound: the fastest crossover, or the least ITAE
        (integral of time times absolute error) of the linear step.
    headroom_step : float or None
        The reference step whose linear peak command must fit the actuator headroom at trim (default
        ``step``). A smaller one lets the flown step saturate the actuators (a 30 deg heading change
        does): the anti-windup and the nonlinear check then judge it.
    """

    phase_margin: float = 45.0
    gain_margin: float = 6.0
    overshoot: float = 0.2
    step: float = 1.0
    crossover: float | None = None
    settling_time: float | None = None
    verify: bool = True
    rate: float | None = None
    delay: int = 1
    noise: float = 0.0
    max_jitter: float = 0.02
    objective: str = "fastest"
    headroom_step: float | None = None

    def __post_init__(self):
        checks = {"phase_margin": (0, 90), "gain_margin": (0, 60), "overshoot": (0, 10), "step": (1e-3, 50),
                  "noise": (0, 10), "max_jitter": (1e-6, 1)}
        for name, (lo, hi) in checks.items():
            value = getattr(self, name)
            if not lo <= value <= hi:
                raise ValueError(f"PidSpec {name}={value} is outside [{lo}, {hi}]")
        for name in ("crossover", "settling_time", "rate", "headroom_step"):
            value = getattr(self, name)
            if value is not None and not value > 0:
                raise ValueError(f"PidSpec {name}={value} must be > 0")
        if self.rate is not None:
            steps = 100.0 / self.rate
            if abs(steps - round(steps)) > 1e-9 or round(steps) < 1:
                raise ValueError(f"PidSpec rate={self.rate} Hz: 100 Hz / rate must be a whole number of simulator "
                                 "steps (1, 2, 4, 5, 10, 20, 25, 50 or 100 Hz)")
        if self.delay not in (0, 1):
            raise ValueError(f"PidSpec delay={self.delay} must be 0 or 1 samples")
        if self.objective not in OBJECTIVES:
            raise ValueError(f"PidSpec objective={self.objective!r} is not one of {OBJECTIVES}")

    @property
    def linear_step(self) -> float:
        """The step whose peak command must fit the headroom [m or rad]."""
        return self.step if self.headroom_step is None else float(self.headroom_step)

    @property
    def sample_rate(self) -> float:
        """The autopilot rate designed for [Hz]."""
        return _DEFAULT_RATE if self.rate is None else float(self.rate)


@dataclass(frozen=True, eq=False)
class PidDesign:
    """A PID autopilot of one axis, how it performs on the sampled linear loop, and what the simulator flies.

    Attributes
    ----------
    controller : str
        The axis' controller (:data:`CONTROLLERS` for depth; ``rudder``, ``hctt``, ``combined`` for heading).
    kp, ki, kd, tf : float
        Gains [units/m, units/(m s), units s/m] (per rad for heading) and derivative filter time constant [s].
    units : str
        Command units per unit of error (e.g. ``RPM/m``, ``N/rad``).
    crossover : float
        Gain crossover frequency of the discrete loop [rad/s].
    phase_margin, gain_margin : float
        Of the discrete loop with the hold and the delay [deg, dB] (gain margin inf without a phase
        crossing where the loop gain matters, :func:`~auvsym.linear.loop.loop_margins`; how much the
        gain may shrink is ``margins.gain_reduction_margin``).
    overshoot, settling_time : float
        Sampled linear closed-loop step response [fraction, s (2 %)].
    peak_command : float
        Peak |command| for a ``spec.step`` reference step [units].
    headroom : float
        Command range available at trim in the direction of the step [units].
    op : OperatingPoint
        Trim point designed at.
    plant : control.StateSpace
        Command -> output (depth [m] or heading [rad]), continuous.
    spec : PidSpec
    nonlinear : NonlinearStep or None
        The verification step on the nonlinear model (None if not run).
    axis : str
        "depth" or "heading".
    cmap : CommandMap
        What the command drives.
    loop : SampledLoop
        The discrete loop analysed.
    margins : Margins
        Its margins (delay margin included).
    continuous : Margins
        The margins of the same gains in continuous time (no hold, no delay), for comparison.
    jitter : float
        RMS applied command per unit standard deviation of the output sensor's noise [units per m or rad].
    itae : float
        ITAE of the sampled unit step [s^2].
    """

    controller: str
    kp: float
    ki: float
    kd: float
    tf: float
    units: str
    crossover: float
    phase_margin: float
    gain_margin: float
    overshoot: float
    settling_time: float
    peak_command: float
    headroom: float
    op: object = field(repr=False)
    plant: control.StateSpace = field(repr=False)
    spec: PidSpec = field(repr=False)
    nonlinear: NonlinearStep | None = field(default=None, repr=False)
    axis: str = "depth"
    cmap: CommandMap | None = field(default=None, repr=False)
    loop: SampledLoop | None = field(default=None, repr=False)
    margins: Margins | None = field(default=None, repr=False)
    continuous: Margins | None = field(default=None, repr=False)
    jitter: float = np.nan
    itae: float = np.nan

    @property
    def speed(self) -> float:
        """Trim speed [m/s]."""
        return self.op.speed

    @property
    def rate(self) -> float:
        """Sample rate [Hz]."""
        return self.loop.rate

    @property
    def delay(self) -> int:
        """Samples of computation delay."""
        return self.loop.delay

    @property
    def delay_margin(self) -> float:
        """Delay margin of the discrete loop [s]."""
        return self.margins.delay_margin

    @property
    def noise_jitter(self) -> float:
        """RMS command from the design's sensor noise ``spec.noise`` [units] (0 without noise)."""
        return self.jitter * self.spec.noise

    def gains(self) -> tuple[float, float, float]:
        """(Kp, Ki, Kd)."""
        return self.kp, self.ki, self.kd

    def autopilot(self, model: Model | None = None, base: AutopilotConfig | None = None) -> AutopilotConfig:
        """The simulator's autopilot settings that fly exactly this design (:class:`auvsym.sim.AutopilotConfig`).

        The design's law is the simulator's PID: ``u = trim + Kp e + Ki int(e) + D``, ``D`` the
        derivative of the measured output through ``1 / (Tf s + 1)``, sampled at the design's rate with
        its computation delay, reading the sensor with the design's noise. Each loop the command drives
        (:class:`~auvsym.linear.loop.CommandMap`) gets the design's gains times its scale; a combined
        design also sets the hand-over band it was designed with.

        Parameters
        ----------
        model : Model, optional
            The model designed on (default ``op.model``).
        base : AutopilotConfig, optional
            Settings to start from (e.g. another axis' design: ``heading.autopilot(base=depth.autopilot())``);
            this design's axis' settings replace its.

        Returns
        -------
        AutopilotConfig
        """
        from ..sim.autopilots import AutopilotConfig  # sim depends on the plant, not on linear

        model = self.op.model if model is None else model
        settings = {} if base is None else base.as_dict()
        settings.update(_axis_settings(self.cmap, self.op, self.spec.sample_rate, self.spec.delay, self.spec.noise))
        for loop, k in self.cmap.scale.items():
            settings.update({f"{loop}_Kp": self.kp * k, f"{loop}_Ki": self.ki * k, f"{loop}_Kd": self.kd * k,
                             f"{loop}_Tf": self.tf})
        return AutopilotConfig(**settings)

    def provenance(self) -> dict:
        """What the design is, for the ``[design]`` table of an autopilot file."""
        out = {"axis": self.axis, "controller": self.controller, "speed_m_s": self.speed, "depth_m": self.op.depth,
               "vehicle": self.op.model.vehicle.name, "rate_hz": self.rate, "delay_samples": self.delay,
               "phase_margin_deg": self.phase_margin, "gain_margin_db": self.gain_margin,
               "delay_margin_s": self.delay_margin, "crossover_rad_s": self.crossover,
               "linear_overshoot": self.overshoot, "linear_settling_s": self.settling_time,
               "sensor_noise": self.spec.noise, "rms_command_from_noise": self.noise_jitter}
        if self.nonlinear is not None:
            out.update(nonlinear_overshoot=self.nonlinear.overshoot, nonlinear_step=self.nonlinear.step)
        return {k: v for k, v in out.items() if isinstance(v, str) or np.isfinite(v)}


@dataclass(frozen=True, eq=False)
class NonlinearStep:
    """A closed-loop step on the nonlinear model (depth [m] or heading [rad]).

    Attributes
    ----------
    overshoot : float
        Largest excursion past the reference [fraction of the step].
    settling_time : float
        Time after which the output stays within 2 % of the step from the reference [s]; inf if never.
    saturated : float
        Fraction of the steps at which some actuator the design drives was at a limit.
    step : float
        The reference step [m or rad].
    t, z, command : ndarray
        Time [s], the output (depth [m] or heading [rad]; named ``z`` for the depth axis it began with),
        applied command per step [units].
    status : str
        The simulation's status ("completed", "diverged", ...).
    """

    overshoot: float
    settling_time: float
    saturated: float
    step: float
    t: np.ndarray = field(repr=False)
    z: np.ndarray = field(repr=False)
    command: np.ndarray = field(repr=False)
    status: str = "completed"

    @property
    def output(self) -> np.ndarray:
        """The controlled output over time (depth [m] or heading [rad])."""
        return self.z


def _axis_settings(cmap: CommandMap, op: OperatingPoint, rate: float, delay: int, noise: float) -> dict:
    """The AutopilotConfig fields of one axis besides its gains: law, rate, delay, noise, trims, band."""
    axis = AXES[cmap.axis]
    out = {axis.rate_setting: float(rate), "compute_delay": int(delay), axis.noise_setting: float(noise)}
    if cmap.axis == "depth":
        out["depth_control"] = cmap.controller
        if "dive" in cmap.scale:
            out["dive_trim"] = op.input("delta_s")
        if "vctt" in cmap.scale:
            fwd, aft = op.input("n_vctt_fwd"), op.input("n_vctt_aft")
            share = cmap.share["vctt"]
            out.update(vctt_trim=0.5 * (fwd + aft) / share if share > 0 else 0.0, vctt_trim_split=0.5 * (fwd - aft))
    else:
        out["heading_control"] = cmap.controller
        out["hctt_output"] = "force" if cmap.force else "rpm"
    if cmap.controller == "combined":
        out.update(ctt_full_speed=cmap.band[0], ctt_off_speed=cmap.band[1])
    return out


def fin_sign(model: Model, op: OperatingPoint, omega: float = 0.1) -> float:
    """+1 if the stern plane moves depth with the VCTTs near ``omega``, -1 if against them.

    Parameters
    ----------
    model : Model
        A model with stern plane and VCTTs.
    op : OperatingPoint
        Trim of ``model``.
    omega : float
        Frequency compared at [rad/s] (the depth loop's crossover region).

    Returns
    -------
    float
        The sign of ``Re(G_fins / G_vctt_force)`` at ``j omega`` (+1 where the fins have no effect).
    """
    from .analysis import depth_plants

    plants = depth_plants(model, op)
    ratio = complex(np.squeeze(plants["fins"](1j * omega))) / complex(np.squeeze(plants["vctt_force"](1j * omega)))
    return -1.0 if ratio.real < 0 else 1.0


def _check_controller(controller):
    if controller not in CONTROLLERS:
        raise ValueError(f"controller={controller!r} is not one of {tuple(CONTROLLERS)}")


def design_trim(model: Model, axis: str, controller: str, speed: float, depth: float = 10.0,
                band: tuple[float, float] | None = None) -> OperatingPoint:
    """The trim a design of ``controller`` works around.

    Depth "fins" trims with the fins, "vctt" with the CTTs, "combined" with both, the VCTTs weighted by
    ``share^-4`` in the effort (their normalised RPM before the combined law's speed weight), so their
    trim fits their share; with no share the fins alone. Heading designs trim with both (the vertical
    plane is held at trim while the heading loop is designed and verified).

    Parameters
    ----------
    model : Model
    axis : {"depth", "heading"}
    controller : str
    speed, depth : float
        [m/s], [m].
    band : tuple of float, optional
        The combined law's hand-over band [m/s] (default the simulator's).

    Returns
    -------
    OperatingPoint

    Raises
    ------
    TrimInfeasibleError
        No trim within the limits (the message names the binding one).
    """
    if axis == "heading":
        return trim(model, speed, depth, actuators="both")
    _check_controller(controller)
    if controller != "combined":
        return trim(model, speed, depth, actuators=CONTROLLERS[controller][0])
    share = command_map(model, "depth", "combined", speed, band).share["vctt"]
    if share <= 0:
        return trim(model, speed, depth, actuators="fins")
    weight = share ** -4
    return trim(model, speed, depth, actuators="both", weights={"n_vctt_fwd": weight, "n_vctt_aft": weight})


def depth_plant(model: Model, op: OperatingPoint, controller: str) -> control.StateSpace:
    """SISO plant command -> depth [m] at ``op`` (vertical-plane states w, q, z, theta).

    Parameters
    ----------
    model : Model
        A model with the actuators ``controller`` uses.
    op : OperatingPoint
        Trim of ``model``.
    controller : {"fins", "vctt", "combined"}
        Which command drives the plant: stern plane [rad], common VCTT command [RPM], or the combined
        fraction of full scale [-] (see the module docstring).

    Returns
    -------
    control.StateSpace
        4 states (w, q, z, theta), input ``command``, output ``depth`` [m], with units.
    """
    _check_controller(controller)
    cmap = command_map(model, "depth", controller, op.speed, fin_sign=_combined_fin_sign(model, op, controller))
    return _siso(axis_plant(model, op, cmap))


def _siso(plant: control.StateSpace) -> control.StateSpace:
    """The command -> output part of an axis plant, with units."""
    from .state_space import with_units

    out = control.ss(plant.A, plant.B, plant.C[:1], plant.D[:1], states=list(plant.state_labels),
                     inputs=["command"], outputs=[plant.output_labels[0]], name=plant.name)
    return with_units(out, inputs={"command": plant.units["inputs"][0]})


def _combined_fin_sign(model, op, controller) -> float:
    return fin_sign(model, op) if controller == "combined" else 1.0


def pid_loop(plant: control.StateSpace, kp: float, ki: float, kd: float,
             tf: float) -> tuple[control.StateSpace, control.StateSpace, control.StateSpace]:
    """Continuous loop transfer ``L = C G`` and the closed-loop responses of the 2-DOF PID, as StateSpace.

    Parameters
    ----------
    plant : control.StateSpace
        SISO command -> output, e.g. from :func:`depth_plant`.
    kp, ki, kd : float
        Proportional [units/m], integral [units/(m s)] and derivative [units s/m] gains.
    tf : float
        Time constant of the derivative filter [s], > 0.

    Returns
    -------
    loop, closed, effort : control.StateSpace
        ``L = C_y G``; reference -> output ``C_r G / (1 + L)``; reference -> command ``C_r / (1 + L)``,
        with ``C_r = Kp + Ki/s`` (on the error) and ``C_y = C_r + Kd s / (Tf s + 1)`` (on the measurement).
    """
    s = control.tf("s")
    c_r = control.tf2ss(kp + ki / s)
    c_y = control.tf2ss(kp + ki / s + kd * s / (tf * s + 1))
    loop = control.series(c_y, plant)
    closed = control.series(c_r, control.feedback(plant, c_y))
    effort = control.series(c_r, control.feedback(control.ss([], [], [], 1), loop))
    return loop, closed, effort


def step_metrics(t: ArrayLike, y: ArrayLike, final: float) -> tuple[float, float]:
    """Overshoot [fraction] and 2 % settling time [s] of a step response ``y(t)`` towards ``final``.

    Settling is inf when the response is still outside the band at the end of ``t``.

    Parameters
    ----------
    t : array_like, shape (n,)
        Increasing sample times [s].
    y : array_like, shape (n,)
        Response at ``t`` (same unit as ``final``), measured from its initial value.
    final : float
        The value the step goes to (non-zero); overshoot and the 2 % band are fractions of it.

    Returns
    -------
    overshoot, settling_time : float
        Largest excursion beyond ``final`` [fraction of it, >= 0]; first time after which ``y`` stays
        within 2 % of ``final`` [s].
    """
    err = (np.asarray(y) - final) / final
    overshoot = max(0.0, float(np.max(err)))
    outside = np.nonzero(np.abs(err) > 0.02)[0]
    if outside.size == 0:
        return overshoot, 0.0
    if outside[-1] == len(t) - 1:
        return overshoot, np.inf
    return overshoot, float(t[outside[-1] + 1])


def _plant_sign(plant: control.StateSpace, axis: str) -> float:
    """+1 if a positive command ends up increasing the output.

    Depth: the response at 30 s (after the fins' initial non-minimum-phase rise); heading: the yaw
    acceleration the command gives at once (the straight line is yaw-unstable, so later the unstable
    mode decides the sign of the response, whatever the command)."""
    if axis == "heading":
        rate = plant.C[1] @ plant.B[:, 0]
        accel = plant.C[1] @ plant.A @ plant.B[:, 0]
        return float(np.sign(rate if abs(rate) > 0 else accel) or 1.0)
    response = control.step_response(plant[0, 0], np.linspace(0.0, 30.0, 301))
    return float(np.sign(np.squeeze(response.outputs)[-1]) or 1.0)


def _td_for_phase(omega, phase, ratio, n_filter):
    """Derivative time giving the PID (Ti = ratio Td, Tf = Td/N) phase ``phase`` [rad] at ``omega``, or None."""
    td = np.logspace(-3, 4, 700) / omega
    c = 1 + 1 / (1j * omega * ratio * td) + 1j * omega * td / (1 + 1j * omega * td / n_filter)
    ph = np.angle(c)
    k = np.argmax(ph)
    rising = ph[: k + 1]
    above = np.nonzero(rising >= phase)[0]
    if above.size == 0:
        return None
    j = above[0]
    if j == 0:
        return float(td[0])
    t = (phase - rising[j - 1]) / (rising[j] - rising[j - 1])
    return float(td[j - 1] * (td[j] / td[j - 1]) ** t)


def _shape(omega, g, sign, ratio, phase_margin, n_filter):
    """PID gains (Kp, Ki, Kd, Tf) putting the crossover at ``omega`` with ``phase_margin`` [rad], or None."""
    # Phase is defined modulo 2 pi (a double integrator sits at +-180 deg): wrap the requirement.
    required = np.angle(np.exp(1j * (-np.pi + phase_margin - np.angle(g))))
    td = _td_for_phase(omega, required, ratio, n_filter)
    if td is None:
        return None
    ti, tf = ratio * td, td / n_filter
    c0 = 1 + 1 / (1j * omega * ti) + 1j * omega * td / (1 + 1j * omega * tf)
    kp = sign / abs(g * c0)
    return kp, kp / ti, kp * td, tf


def _headroom(model, op, cmap: CommandMap, sign: float) -> float:
    """Command range at trim in the direction ``sign`` of the command [units]."""
    acts = Plant.of(model).actuators
    from .loop import _LOOP_ACTUATORS

    room = np.inf
    for loop, k in cmap.scale.items():
        per = k * cmap.share[loop] * sign
        for name, side in _LOOP_ACTUATORS[loop]:
            d = per * side
            if d == 0:
                continue
            a = acts[name]
            if cmap.force and loop == "hctt":  # in force: the trim force and the force limits
                now, low, high = float(a.force(op.input(name))), float(a.force(a.low)), float(a.force(a.high))
            else:
                now, low, high = op.input(name), a.low, a.high
            room = min(room, ((high if d > 0 else low) - now) / d)
    return float(room)


def _horizon(plant, kp, ki) -> float:
    """Length of a linear step response [s]: many crossover periods and integral times (the integral action
    settles slowest), the crossover estimated where |Kp G| = 1 on a coarse grid."""
    grid = np.logspace(-2.5, 0.5, 31)
    gain = np.abs(np.squeeze(plant[0, 0](1j * grid))) * abs(kp)
    above = np.nonzero(gain >= 1.0)[0]
    omega = float(grid[above[-1]]) if above.size else 0.01
    return float(np.clip(40.0 / omega + 4 * abs(kp) / max(abs(ki), 1e-12), 60.0, 1000.0))


@dataclass
class _Candidate:
    gains: tuple
    loop: SampledLoop
    perf: dict


def _evaluate(plant, gains, spec, cmap, headroom, rate, need=True) -> _Candidate | None:
    """The sampled loop of one gain set and its performance (None when it fails a bound and ``need``; the
    margins, the costliest part, come last)."""
    kp, ki, kd, tf = gains
    loop = SampledLoop(plant, kp, ki, kd, tf, rate, spec.delay)
    if not loop.stable:
        return None
    jitter = loop.jitter()
    if need and spec.noise > 0 and jitter * spec.noise > spec.max_jitter * cmap.full_scale:
        return None
    t, y, u = loop.step(_horizon(plant, kp, ki))
    overshoot, settling = step_metrics(t, y, 1.0)
    peak = float(np.max(np.abs(u))) * spec.linear_step
    if need and (overshoot > spec.overshoot or peak > headroom
                 or (spec.settling_time is not None and settling > spec.settling_time)):
        return None
    itae = float(np.sum(t * np.abs(1.0 - y)) * loop.period)
    margins = loop.margins()
    if need and (margins.phase_margin < spec.phase_margin or margins.gain_margins < spec.gain_margin):
        return None
    return _Candidate(gains, loop, {"margins": margins, "overshoot": overshoot, "settling": settling, "peak": peak,
                                    "jitter": jitter, "itae": itae, "crossover": margins.crossover})


def _design(model, op, cmap, plant, candidate, headroom, spec, controller) -> PidDesign:
    kp, ki, kd, tf = (float(g) for g in candidate.gains)
    perf, margins = candidate.perf, candidate.perf["margins"]
    units = f"{cmap.units}/{AXES[cmap.axis].output_units}"
    continuous = loop_margins(continuous_loop(plant, kp, ki, kd, tf))
    return PidDesign(controller, kp, ki, kd, tf, units, perf["crossover"], margins.phase_margin, margins.gain_margin,
                     perf["overshoot"], perf["settling"], perf["peak"], headroom, op, _siso(plant), spec,
                     axis=cmap.axis, cmap=cmap, loop=candidate.loop, margins=margins, continuous=continuous,
                     jitter=perf["jitter"], itae=perf["itae"])


#: Crossover frequencies scanned [rad/s], fastest first.
_OMEGAS = np.logspace(0.5, -2.5, 31)
#: An ITAE design is sought among crossovers within this factor below the fastest design's.
_ITAE_WINDOW = 2.5


def _candidates(plant, sign, spec, rate, omegas=None, axis="depth"):
    """Candidate gain sets in scan order: fastest crossover first, least filtering, then Ti and cushions."""
    if omegas is None:
        omegas = _OMEGAS if spec.crossover is None else [spec.crossover]
    lag_per_omega = (0.5 + spec.delay) / rate  # hold and delay [s]
    for omega in omegas:
        g = complex(np.squeeze(plant[0, 0](1j * omega))) * sign
        if g == 0:
            continue
        for n_filter in _TD_OVER_TF[axis]:
            for ratio in _TI_OVER_TD:
                for cushion in _PM_CUSHIONS:
                    phase = np.deg2rad(spec.phase_margin + cushion) + omega * lag_per_omega
                    gains = _shape(omega, g, sign, ratio, phase, n_filter)
                    if gains is not None:
                        yield gains


def tune_axis(model: Model, op: OperatingPoint, cmap: CommandMap, spec: PidSpec | None = None) -> PidDesign:
    """Design the PID of one axis at the trim ``op`` (the module docstring's procedure).

    Parameters
    ----------
    model : Model
        The model ``op`` is a trim of.
    op : OperatingPoint
        Trim to design at.
    cmap : CommandMap
        From :func:`~auvsym.linear.loop.command_map`.
    spec : PidSpec, optional
        Targets.

    Returns
    -------
    PidDesign

    Raises
    ------
    AuvsymError
        No authority, or no candidate meets the targets.
    """
    spec = spec or PidSpec()
    rate = spec.sample_rate
    plant = axis_plant(model, op, cmap)
    sign = _plant_sign(plant, cmap.axis)
    headroom = min(_headroom(model, op, cmap, +1), _headroom(model, op, cmap, -1))
    name = f"{cmap.controller} {cmap.axis}"
    if not headroom > 0 or not np.any(plant.B):
        band = (f"; the combined law's hand-over band {cmap.band[0]:g}-{cmap.band[1]:g} m/s leaves the VCTTs a "
                f"share of {cmap.share.get('vctt', 1):.2f} here: move the band (ctt_full_speed, ctt_off_speed) so that "
                "the fins alone trim above it" if cmap.controller == "combined" and cmap.axis == "depth" else "")
        raise AuvsymError(f"the {name} controller has no authority on {model.vehicle.name} at {op.speed:g} m/s "
                          f"(an actuator trims at or beyond its limit, or its range or effect is zero{band})")
    fastest, flown = None, []
    for gains in _candidates(plant, sign, spec, rate, axis=cmap.axis):
        # With the derivative on the measurement the command jumps by Kp * step at the step: a cheap lower
        # bound of the peak command, checked before the full evaluation.
        if abs(gains[0]) * spec.linear_step > headroom:
            continue
        candidate = _evaluate(plant, gains, spec, cmap, headroom, rate)
        if candidate is None:
            continue
        design = _flown(model, _design(model, op, cmap, plant, candidate, headroom, spec, cmap.controller))
        if _passes(design):
            fastest = design
            break
        flown.append(design)
        if len(flown) >= _MAX_NONLINEAR:
            break
    if fastest is not None and spec.objective == "itae" and spec.crossover is None:
        # the least ITAE among the candidates at and somewhat below the fastest crossover; the nonlinear check
        # (the costliest) in order of ITAE until one passes
        window = _OMEGAS[(_OMEGAS <= fastest.crossover * 1.3) & (_OMEGAS >= fastest.crossover / _ITAE_WINDOW)]
        passing = [c for gains in _candidates(plant, sign, spec, rate, window, cmap.axis)
                   if abs(gains[0]) * spec.linear_step <= headroom
                   and (c := _evaluate(plant, gains, spec, cmap, headroom, rate)) is not None]
        for candidate in sorted(passing, key=lambda c: c.perf["itae"]):
            if candidate.perf["itae"] >= fastest.itae:
                break
            design = _verified(model, _design(model, op, cmap, plant, candidate, headroom, spec, cmap.controller))
            if design is not None:
                return design
    if fastest is not None:
        return fastest
    hint = (" (at 0 m/s the linear model has no heave or pitch damping, and the closed loop cannot be "
            "asymptotically stable: tune at a small positive speed such as 0.05 m/s)" if op.speed < 0.01 else "")
    bound = "" if spec.settling_time is None else f", settling <= {spec.settling_time:g} s"
    noise = (f", RMS command from {spec.noise:g} {AXES[cmap.axis].output_units} noise <= "
             f"{spec.max_jitter:.1%} of full scale" if spec.noise > 0 else "")
    nonlinear = (f"; the {len(flown)} fastest linear designs overshoot {min(d.nonlinear.overshoot for d in flown):.0%}"
                 f" or more in the simulator" if flown else "")
    raise AuvsymError(f"no {name} PID at {op.speed:g} m/s ({rate:g} Hz, delay {spec.delay}) meets PM >= "
                      f"{spec.phase_margin:g} deg, GM >= {spec.gain_margin:g} dB, overshoot <= {spec.overshoot:.0%}"
                      f"{bound}{noise} within the actuator headroom ({headroom:.4g} {cmap.units}){hint}{nonlinear}")


def _flown(model, design) -> PidDesign:
    """The design with its nonlinear step (unchanged when the spec does not verify)."""
    return replace(design, nonlinear=nonlinear_step(model, design)) if design.spec.verify else design


def _passes(design) -> bool:
    """The nonlinear step (if flown) meets the overshoot and settling bounds."""
    step, spec = design.nonlinear, design.spec
    return step is None or (step.overshoot <= spec.overshoot
                            and (spec.settling_time is None or step.settling_time <= spec.settling_time))


def _verified(model, design) -> PidDesign | None:
    """The design with its nonlinear step when that meets the bounds (or when not verifying), else None."""
    design = _flown(model, design)
    return design if _passes(design) else None


def tune_pid(model: Model, speed: float | None = None, controller: str = "vctt", *, depth: float = 10.0,
             spec: PidSpec | None = None, op: OperatingPoint | None = None,
             band: tuple[float, float] | None = None) -> PidDesign:
    """Design a depth PID on the sampled linear loop at one speed.

    Parameters
    ----------
    model : Model
        A model with the actuators ``controller`` uses (3DOF or 6DOF).
    speed : float, optional
        Trim speed [m/s] (ignored when ``op`` is given; one of the two is required).
    controller : {"fins", "vctt", "combined"}
        See the module docstring.
    depth : float
        Trim depth [m].
    spec : PidSpec, optional
        Targets (default PM >= 45 deg, GM >= 6 dB, overshoot <= 20 %, 1 m step, 10 Hz, one sample of delay).
    op : OperatingPoint, optional
        Trim point to use instead of :func:`design_trim`.
    band : tuple of float, optional
        Hand-over band ``(ctt_full_speed, ctt_off_speed)`` [m/s] of a "combined" design (default the
        simulator's).

    Returns
    -------
    PidDesign

    Raises
    ------
    TrimInfeasibleError
        The controller's actuators cannot trim at this speed (e.g. fins below ~1.4 m/s).
    AuvsymError
        No PID on the scanned crossover range meets the targets.
    """
    if speed is None and op is None:
        raise ValueError("tune_pid needs speed= or op=")
    _check_controller(controller)
    op = design_trim(model, "depth", controller, speed, depth, band) if op is None else op
    cmap = command_map(model, "depth", controller, op.speed, band, _combined_fin_sign(model, op, controller))
    return tune_axis(model, op, cmap, spec)


def evaluate_gains(model: Model, gains: Sequence[float], controller: str, *, speed: float | None = None,
                   depth: float = 10.0, tf: float = 0.0, op: OperatingPoint | None = None,
                   spec: PidSpec | None = None, axis: str = "depth") -> PidDesign | None:
    """Margins and sampled step metrics of given gains (e.g. the seed's) on the same linear loop.

    Parameters
    ----------
    model : Model
        A model with the actuators ``controller`` uses.
    gains : sequence of float, length 3
        (Kp, Ki, Kd) in the controller's units (e.g. RPM/m for "vctt").
    controller : str
        One of the axis' controllers.
    speed : float, optional
        Trim speed [m/s] (ignored when ``op`` is given).
    depth : float
        Trim depth [m].
    tf : float
        Derivative filter time constant [s] (default 0: the simulator's default, the exact measured rate).
    op : OperatingPoint, optional
        Trim point to use instead of :func:`design_trim`.
    spec : PidSpec, optional
        Its step (for the peak command), rate, delay and noise are used; default :class:`PidSpec`.
    axis : {"depth", "heading"}

    Returns
    -------
    PidDesign or None
        None if the sampled closed loop is unstable. The design's ``nonlinear`` is None (not verified).
    """
    spec = spec or PidSpec()
    if op is None:
        op = design_trim(model, axis, controller, speed, depth)
    cmap = command_map(model, axis, controller, op.speed, None,
                       _combined_fin_sign(model, op, controller) if axis == "depth" else 1.0)
    plant = axis_plant(model, op, cmap)
    headroom = min(_headroom(model, op, cmap, +1), _headroom(model, op, cmap, -1))
    candidate = _evaluate(plant, (*gains, tf), spec, cmap, headroom, spec.sample_rate, need=False)
    if candidate is None:
        return None
    return _design(model, op, cmap, plant, candidate, headroom, spec, controller)


def seed_gains(model: Model, controller: str) -> tuple[float, float, float]:
    """The vehicle table's gains: ``vctt_Kp/Ki/Kd`` (seed Table 8.2) or ``dive_Kp/Ki/Kd`` (placeholders).

    Parameters
    ----------
    model : Model
        Its ``vehicle`` holds the gains.
    controller : {"fins", "vctt"}
        "vctt" gives RPM/m gains, "fins" rad/m; "combined" has no table gains (ValueError).

    Returns
    -------
    (Kp, Ki, Kd) : tuple of float
    """
    _check_controller(controller)
    if controller == "combined":
        raise ValueError("the seed gives no gains for a combined controller; use 'fins' or 'vctt'")
    prefix = "vctt" if controller == "vctt" else "dive"
    v = model.vehicle
    return v[f"{prefix}_Kp"], v[f"{prefix}_Ki"], v[f"{prefix}_Kd"]


def _step_commands(model, op, axis, step, cmap, hold=None):
    """The mission of a step from the trim ``op``: the reference, and the actuators the design does not drive held
    at the trim ``hold`` (default ``op``; e.g. a perturbed vehicle's own trim)."""
    hold = op if hold is None else hold
    commands = {"rpm": hold.input("n_prop")}
    held = {"delta_s": "stern_deg", "delta_r": "rudder_deg", "n_vctt_fwd": "vctt_fwd_rpm",
            "n_vctt_aft": "vctt_aft_rpm", "n_hctt_fwd": "hctt_fwd_rpm", "n_hctt_aft": "hctt_aft_rpm"}
    if axis == "depth":
        commands["depth_cmd"] = op.state("z") + step
        keep = ()  # the depth autopilot drives the vertical actuators it uses; the others stay at 0 (trim)
    else:
        commands["heading_cmd_deg"] = float(np.rad2deg(op.state("psi") + step))
        keep = ("delta_s", "n_vctt_fwd", "n_vctt_aft")  # the vertical plane held at trim
    for name in keep:
        if name in model.input_names:
            value = hold.input(name)
            commands[held[name]] = float(np.rad2deg(value)) if name.startswith("delta") else value
    return commands


def _applied_command(model, run, op, cmap) -> np.ndarray:
    """The applied command per step [units], from the first actuator the command drives."""
    from .loop import _LOOP_ACTUATORS

    loop = next(iter(cmap.scale))
    name, side = _LOOP_ACTUATORS[loop][0]
    per = cmap.scale[loop] * cmap.share[loop] * side
    applied = run.inputs[:, model.input_index(name)]
    if cmap.force and loop == "hctt":
        actuator = Plant.of(model).actuators[name]
        return np.asarray(actuator.force(applied), dtype=float) / per if per else applied * 0
    return (applied - op.input(name)) / per if per else applied * 0


def nonlinear_step(model: Model, design: PidDesign, *, step: float | None = None, duration: float | None = None,
                   dt: float = 0.01, vehicle: Vehicle | None = None, preroll: float = 0.0, actuator_rates: bool = False,
                   noise: bool = False, start: OperatingPoint | None = None) -> NonlinearStep:
    """Closed-loop step of ``design`` in the simulator: :func:`auvsym.simulate` flying its
    ``autopilot()`` from its trim (so the step the tuner reports is the one a mission with that autopilot
    file flies).

    Parameters
    ----------
    model : Model
        The model ``design.op`` is a trim of (or a variant of it, e.g. with the CTT speed loss).
    design : PidDesign or LqiDesign
        From :func:`tune_pid`, :func:`evaluate_gains`, :func:`auvsym.linear.heading.tune_heading` or
        :func:`auvsym.linear.lqr.tune_lqi`.
    step : float, optional
        Reference step [m or rad] (default ``design.spec.step``).
    duration : float, optional
        Horizon after the step [s] (default twice the linear settling time, at least 60 s, rounded up to
        100 s).
    dt : float
        Integration step [s] (the autopilot samples at its rate).
    vehicle : Vehicle, optional
        Coefficient values to fly (default the model's): a perturbed vehicle for a robustness check.
    preroll : float
        Seconds flown holding the trim before the step (the integrators settle a vehicle that is not the
        design's); the metrics are of the step, measured from the output at its start.
    actuator_rates : bool
        Limit how fast the actuators move (the vehicle's rate limits).
    noise : bool
        Fly with the design's sensor noise (default: exact sensors, so the step metrics are deterministic).
    start : OperatingPoint, optional
        The state to start from (default ``design.op``), e.g. the trim of a perturbed vehicle.

    Returns
    -------
    NonlinearStep
    """
    from ..sim import simulate  # sim depends on the plant, not on linear

    step = design.spec.step if step is None else step
    preroll = dt * round(preroll / dt)
    if duration is None:
        linear = design.settling_time if np.isfinite(design.settling_time) else 200.0
        duration = 100.0 * np.ceil(max(60.0, 2 * linear) / 100.0)
    op, cmap, axis = design.op, design.cmap, design.axis
    state = AXES[axis].output
    y0 = op.state(state)
    origin = op if start is None else start
    initial = {name: origin.state(name) for name in model.state_names if name not in model.inert_states}
    commands = _step_commands(model, op, axis, step, cmap, origin)
    reference = "depth_cmd" if axis == "depth" else "heading_cmd_deg"
    if preroll > 0:
        target = commands[reference]
        before = y0 if axis == "depth" else float(np.rad2deg(y0))
        commands[reference] = [(0.0, before), (preroll, target)]
    autopilot = design.autopilot(model)
    if not noise:
        autopilot = replace(autopilot, depth_noise=0.0, pitch_noise=0.0, heading_noise=0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a saturating design is judged by the numbers below
        run = simulate(model, commands, duration=preroll + duration, dt=dt, initial=initial, autopilot=autopilot,
                       progress=False, vehicle=vehicle, actuator_rates=actuator_rates)
    start = int(round(preroll / dt))
    t = run.time[start:] - run.time[start]
    y = run[state][start:]
    overshoot, settling = step_metrics(t, y - y[0], step)
    if run.status == "diverged" or len(run.time) < start + 2:
        overshoot, settling = np.inf, np.inf
    command = _applied_command(model, run, op, cmap)[start:]
    at_limit = np.zeros(len(run.time) - start, dtype=bool)
    for name in cmap.actuators:
        actuator = Plant.of(model).actuators[name]
        applied = run.inputs[start:, model.input_index(name)]
        at_limit |= (applied <= actuator.low + 1e-9) | (applied >= actuator.high - 1e-9)
    return NonlinearStep(overshoot, settling, float(np.mean(at_limit)), float(step), t, y, command, run.status)


def noise_run(model: Model, design: PidDesign, *, duration: float = 300.0, dt: float = 0.01,
              settle: float = 50.0) -> dict:
    """Hold the trim with the design's sensor noise in the simulator and measure the actuator jitter.

    Parameters
    ----------
    model : Model
        The model designed on.
    design : PidDesign or LqiDesign
        With ``spec.noise`` > 0.
    duration : float
        [s] of noise flown after ``settle``.
    dt : float
        Integration step [s].
    settle : float
        Seconds left out at the start (the first samples' transient).

    Returns
    -------
    dict
        ``rms_command`` (RMS applied command about its mean [units]) next to ``linear`` (the design's
        ``noise_jitter``), ``rms_actuator`` (RMS of the first driven actuator about its mean [RPM or rad])
        and ``output_rms`` (RMS of the output about its mean [m or rad]).
    """
    from ..sim import simulate

    op, axis = design.op, design.axis
    initial = {name: op.state(name) for name in model.state_names if name not in model.inert_states}
    commands = _step_commands(model, op, axis, 0.0, design.cmap)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = simulate(model, commands, duration=settle + duration, dt=dt, initial=initial,
                       autopilot=design.autopilot(model), progress=False)
    start = int(round(settle / dt))
    command = _applied_command(model, run, op, design.cmap)[start:]
    first = design.cmap.actuators[0]
    actuator = run.inputs[start:, model.input_index(first)]
    output = run[AXES[axis].output][start:]
    return {"rms_command": float(np.std(command)), "linear": float(design.noise_jitter),
            "rms_actuator": float(np.std(actuator)), "output_rms": float(np.std(output)), "actuator": first}
