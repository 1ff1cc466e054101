"""The sampled loop of one autopilot axis, analysed with python-control exactly as the simulator flies it.

An axis is depth (stern plane, VCTTs or both) or heading (rudder, differential HCTTs or both). Its
*command* is one number the design's gains produce; a :class:`CommandMap` says which of the
simulator's loops (:mod:`auvsym.sim.law`: ``dive``, ``vctt``, ``rudder``, ``hctt``) it drives, with
which gain scale, and which share the combined law's speed weight gives each at the design speed.

:func:`axis_plant` is the continuous linear plant ``command -> (y, y_rate, feedback states)`` at a
trim (depth: ``w q z theta``; heading: ``v r psi``), from the exact Jacobians. :class:`SampledLoop`
closes it the way :class:`auvsym.sim.law.AutopilotLaw` does at the autopilot's rate:

* the plant sampled with a zero-order hold (``control.c2d``, ``"zoh"``) at ``T = 1 / rate``;
* the controller at the samples: ``u = Kp e + Ki I + D + f``, ``I`` the forward-Euler integral of
  ``e = r - y_m`` (updated after the output), ``D`` the exact ZOH discretisation of
  ``-Kd y_rate / (Tf s + 1)`` acting on the measured rate, ``f = -K x_f`` the state feedback of an
  LQI design; the sensor noise ``n`` adds to ``y`` and, differenced over ``T``, to the rate;
* ``delay`` samples of computation delay (``z^-1``) between the controller and the actuator.

Margins are python-control's ``stability_margins`` of the discrete loop transfer ``L`` broken at
the actuator (negative feedback, ``1 + L``). For a discrete loop they are found on its frequency
response evaluated from the state space (``control.frequency_response``, 400 log-spaced
frequencies from :data:`LOWEST_FREQUENCY` to the Nyquist frequency): the transfer-function route
python-control takes by default is ill-conditioned for slow dynamics sampled at 10 Hz (poles near
``z = 1``) and reports crossings that are round-off. One more rule: a phase crossing where ``|L|`` is below
:data:`NEGLIGIBLE_LOOP_GAIN` is not a gain margin (a gain a million times larger is no engineering
limit; such crossings are round-off, e.g. the 293 dB "margin" of a continuous loop crossing -180 deg
at 3.7e6 rad/s with ``|L| = 2e-15``), so without another crossing the gain margin is ``inf``. The
delay margin is the smallest ``PM / w_c`` over the gain crossings [s].
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType

import control
import numpy as np

from ..model import Model
from ..plant import Plant
from .operating_point import OperatingPoint
from .options import AXES, Axis
from .state_space import jacobian_function, linearize, with_units

__all__ = ["AXES", "Axis", "CommandMap", "command_map", "axis_plant", "SampledLoop", "loop_margins",
           "continuous_loop", "NEGLIGIBLE_LOOP_GAIN", "LOWEST_FREQUENCY", "Margins"]

#: A phase crossing where the loop gain is below this is not a gain margin (module docstring).
NEGLIGIBLE_LOOP_GAIN = 1e-6
#: Lowest frequency a discrete loop's margins are searched from [rad/s] (a period of 17 h).
LOWEST_FREQUENCY = 1e-4


#: Simulator loop -> (actuator, sign of the actuator per unit loop output).
_LOOP_ACTUATORS = {"dive": (("delta_s", 1.0),), "vctt": (("n_vctt_fwd", 1.0), ("n_vctt_aft", 1.0)),
                   "rudder": (("delta_r", -1.0),), "hctt": (("n_hctt_fwd", 1.0), ("n_hctt_aft", -1.0))}


@dataclass(frozen=True)
class CommandMap:
    """What one design command drives.

    Attributes
    ----------
    axis : str
        Key of :data:`AXES`.
    controller : str
        One of the axis' controllers.
    scale : mapping of str to float
        Simulator loop (``dive``, ``vctt``, ``rudder``, ``hctt``) -> its output per unit command: the
        law's gains are the design's times this (signs included, e.g. a negative stern-plane scale when
        the fins move depth against the VCTTs).
    share : mapping of str to float
        Loop -> the combined law's speed weight at the design speed (1 where the loop is not blended).
    units : str
        Units of the command (``rad``, ``RPM``, ``N`` or ``1`` for a fraction of full scale).
    full_scale : float
        The command's full scale [units] (jitter is reported as a fraction of it).
    force : bool
        The HCTT loop's output is a force [N] (``hctt_output = "force"``).
    band : tuple of float
        ``(ctt_full_speed, ctt_off_speed)`` of the combined law [m/s].
    """

    axis: str
    controller: str
    scale: MappingProxyType
    share: MappingProxyType
    units: str
    full_scale: float
    force: bool
    band: tuple[float, float]

    @property
    def loops(self) -> tuple[str, ...]:
        """The simulator loops the command drives."""
        return tuple(self.scale)

    @property
    def actuators(self) -> tuple[str, ...]:
        """The actuators the command moves."""
        return tuple(name for loop in self.scale for name, _ in _LOOP_ACTUATORS[loop])


def _band_weight(speed: float, band: tuple[float, float]) -> float:
    full, off = band
    return float(np.clip((off - speed) / (off - full), 0.0, 1.0))


def command_map(model: Model, axis: str, controller: str, speed: float, band: tuple[float, float] | None = None,
                fin_sign: float = 1.0) -> CommandMap:
    """The command map of ``controller`` on ``axis`` at ``speed``.

    * depth ``"fins"``: the stern plane [rad]; ``"vctt"``: both VCTTs, the same RPM; ``"combined"``: a
      fraction of full scale sent to the stern plane (times ``fin_sign``) and to the VCTTs, which the
      combined law weights by speed;
    * heading ``"rudder"``: the rudder PID's output [rad] (``delta_r = -output``); ``"hctt"``: the
      forward HCTT's force [N] (the aft one the opposite, sent through the thrust law's inverse);
      ``"combined"``: a fraction of full scale to both, the HCTTs weighted by speed.

    Parameters
    ----------
    model : Model
        Gives the actuators and their ranges.
    axis : {"depth", "heading"}
    controller : str
        One of ``AXES[axis].controllers``.
    speed : float
        Design speed [m/s] (for the combined law's shares).
    band : tuple of float, optional
        ``(ctt_full_speed, ctt_off_speed)`` [m/s] of the combined law (default the simulator's).
    fin_sign : {1, -1}
        Sign of the stern plane's share in depth "combined" (-1 when the fins move depth against the
        VCTTs, as on the CAVR REMUS, whose stern plane is reversed in steady state).

    Returns
    -------
    CommandMap

    Raises
    ------
    ValueError
        Unknown axis or controller, or a model without the actuators.
    """
    from ..sim.autopilots import AutopilotConfig  # sim depends on the plant, not on linear

    if axis not in AXES:
        raise ValueError(f"axis={axis!r} is not one of {tuple(AXES)}")
    if controller not in AXES[axis].controllers:
        raise ValueError(f"controller={controller!r} is not one of {AXES[axis].controllers} for the {axis} axis")
    if axis == "heading" and "psi" not in model.state_names:
        raise ValueError("heading control needs a 6DOF model")
    default = AutopilotConfig()
    band = (default.ctt_full_speed, default.ctt_off_speed) if band is None else (float(band[0]), float(band[1]))
    if not band[1] > band[0] >= 0:
        raise ValueError(f"hand-over band {band} needs ctt_off_speed > ctt_full_speed >= 0 [m/s]")
    acts = Plant.of(model).actuators
    share = _band_weight(speed, band) if controller == "combined" else 1.0
    if axis == "depth":
        table = {"fins": ({"dive": 1.0}, {"dive": 1.0}, "rad", acts["delta_s"].high),
                 "vctt": ({"vctt": 1.0}, {"vctt": 1.0}, "RPM", acts["n_vctt_fwd"].high),
                 "combined": ({"dive": float(fin_sign) * acts["delta_s"].high, "vctt": acts["n_vctt_fwd"].high},
                              {"dive": 1.0, "vctt": share}, "1", 1.0)}
        force = False
    else:
        hctt = acts["n_hctt_fwd"]
        f_max = float(hctt.force(hctt.high))
        table = {"rudder": ({"rudder": 1.0}, {"rudder": 1.0}, "rad", acts["delta_r"].high),
                 "hctt": ({"hctt": 1.0}, {"hctt": 1.0}, "N", f_max),
                 "combined": ({"rudder": acts["delta_r"].high, "hctt": f_max}, {"rudder": 1.0, "hctt": share}, "1",
                              1.0)}
        force = controller in ("hctt", "combined")
    scale, shares, units, full = table[controller]
    for loop in scale:
        for name, _ in _LOOP_ACTUATORS[loop]:
            if name not in acts or not acts[name].available:
                raise ValueError(f"the {controller} {axis} controller needs {name}, which {model.vehicle.name} "
                                 "lacks (not in the model or no range/thrust)")
    return CommandMap(axis, controller, MappingProxyType(dict(scale)), MappingProxyType(dict(shares)), units,
                      float(full), force, band)


def _force_columns(model: Model, op: OperatingPoint, names) -> dict[str, np.ndarray]:
    """d(x_dot)/dF of thrusters ``names`` per N of their static-law force, shape (n_x,) each.

    The thrust enters the equations linearly, so ``df/dn / (dF/dn)`` at any n != 0 is exact (also where
    the trim RPM is 0 and df/dn vanishes); with the CTT speed loss the loss is in the column."""
    acts = Plant.of(model).actuators
    u = np.array(op.u, dtype=float)
    n_ref = 1000.0
    for name in names:
        u[model.input_index(name)] = n_ref
    _, B = jacobian_function(model)(op.x, u, model.param_values())
    B = np.asarray(B)
    return {name: B[:, model.input_index(name)] / (2 * acts[name].k_positive * n_ref) for name in names}


def axis_plant(model: Model, op: OperatingPoint, cmap: CommandMap) -> control.StateSpace:
    """The continuous plant of one axis: command -> (output, its rate, feedback states).

    Parameters
    ----------
    model : Model
        The model ``op`` is a trim of.
    op : OperatingPoint
        A straight-line trim (nothing couples the vertical and horizontal planes there).
    cmap : CommandMap
        From :func:`command_map`.

    Returns
    -------
    control.StateSpace
        States ``AXES[axis].states``, input ``command`` [cmap.units], outputs ``depth, depth_rate, w, q,
        theta`` or ``heading, heading_rate, v, r`` (SI), with units (:func:`auvsym.linear.signal_units`).
    """
    axis = AXES[cmap.axis]
    sys = linearize(model, op)
    keep = [sys.state_labels.index(s) for s in axis.states]
    A = sys.A[np.ix_(keep, keep)]
    linear = [model.state_index(n) for n in sys.state_labels]
    forced = [name for loop in cmap.loops for name, _ in _LOOP_ACTUATORS[loop]
              if cmap.force and loop == "hctt"]
    columns = _force_columns(model, op, forced) if forced else {}
    b = np.zeros(len(sys.state_labels))
    for loop, k in cmap.scale.items():
        for name, sign in _LOOP_ACTUATORS[loop]:
            column = columns[name][linear] if name in columns else sys.B[:, sys.input_labels.index(name)]
            b += k * cmap.share[loop] * sign * column
    B = b[keep][:, None]
    out = axis.output
    rows = [np.eye(len(keep))[axis.states.index(out)], A[axis.states.index(out)]]
    rows += [np.eye(len(keep))[axis.states.index(s)] for s in axis.feedback]
    name = "depth" if cmap.axis == "depth" else "heading"
    outputs = [name, f"{name}_rate", *axis.feedback]
    plant = control.ss(A, B, np.array(rows), 0, states=list(axis.states), inputs=["command"], outputs=outputs,
                       name=f"{cmap.axis}_{cmap.controller}")
    return with_units(plant, inputs={"command": cmap.units})


@dataclass(frozen=True)
class Margins:
    """Stability margins of a loop transfer.

    Attributes
    ----------
    gain_margin : float
        How much the loop gain may grow before the loop goes unstable [dB]: the smallest ``1/|L|`` > 1
        at a phase crossing; ``inf`` without such a crossing where the loop gain matters (module
        docstring).
    gain_reduction_margin : float
        How much the loop gain may shrink before the loop goes unstable [dB, >= 0]: from the largest
        ``1/|L|`` < 1 at a phase crossing (an open-loop unstable plant, such as the yaw-unstable
        straight line, needs a minimum gain); ``inf`` without one.
    phase_margin : float
        [deg] (python-control's smallest |PM| over the gain crossings; ``inf`` without one).
    delay_margin : float
        Smallest ``PM / w_c`` over the gain crossings with PM > 0 [s] (0 if one has PM <= 0, ``inf``
        without a gain crossing).
    crossover : float
        Gain crossover frequency of the reported phase margin [rad/s] (nan without one).
    phase_crossover : float
        Phase crossover of the reported gain margin [rad/s] (nan without one).
    stability_margin : float
        Smallest distance of the Nyquist curve from -1 (``1 / max |S|``).
    ignored : int
        Phase crossings not counted (loop gain below :data:`NEGLIGIBLE_LOOP_GAIN`).
    """

    gain_margin: float
    phase_margin: float
    delay_margin: float
    crossover: float
    phase_crossover: float
    stability_margin: float
    ignored: int = 0
    gain_reduction_margin: float = np.inf

    @property
    def gain_margins(self) -> float:
        """The smaller of the gain and gain-reduction margins [dB]."""
        return min(self.gain_margin, self.gain_reduction_margin)


def loop_margins(loop: control.LTI) -> Margins:
    """Gain, phase and delay margins of the SISO loop transfer ``loop`` (negative feedback, ``1 + L``).

    Parameters
    ----------
    loop : control.LTI
        Continuous or discrete loop transfer.

    Returns
    -------
    Margins
    """
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # evaluation at the Nyquist frequency itself
        if loop.isdtime(strict=True):
            omega = np.concatenate([np.logspace(np.log10(LOWEST_FREQUENCY), np.log10(np.pi / loop.dt), 400)])
            response = np.asarray(control.frequency_response(loop, omega).frdata).ravel()
            data = (np.abs(response), np.rad2deg(np.angle(response)), omega)
        else:
            data = loop
        gm, pm, sm, wpc, wgc, _ = control.stability_margins(data, returnall=True)
    gm, pm, wpc, wgc = (np.atleast_1d(np.asarray(v, dtype=float)) for v in (gm, pm, wpc, wgc))
    with np.errstate(divide="ignore"):
        matters = np.abs(np.log10(gm)) <= -np.log10(NEGLIGIBLE_LOOP_GAIN)
    kept_gm, kept_wpc = gm[matters], wpc[matters]
    up, down = kept_gm > 1, kept_gm < 1
    if np.any(up):
        k = int(np.argmin(np.where(up, kept_gm, np.inf)))
        gain_margin, phase_crossover = float(20 * np.log10(kept_gm[k])), float(kept_wpc[k])
    else:
        gain_margin, phase_crossover = np.inf, np.nan
    reduction = float(-20 * np.log10(np.max(kept_gm[down]))) if np.any(down) else np.inf
    if pm.size:
        k = int(np.argmin(np.abs(pm)))
        phase_margin, crossover = float(pm[k]), float(wgc[k])
        positive = wgc > 0
        delays = np.where(pm[positive] > 0, np.deg2rad(pm[positive]) / wgc[positive], 0.0)
        delay_margin = float(np.min(delays)) if delays.size else np.inf
    else:
        phase_margin, crossover, delay_margin = np.inf, np.nan, np.inf
    stability = float(np.min(sm)) if np.size(sm) else np.inf
    return Margins(gain_margin, phase_margin, delay_margin, crossover, phase_crossover, stability,
                   int(np.sum(~matters)), reduction)


def continuous_loop(plant: control.StateSpace, kp: float, ki: float, kd: float, tf: float,
                    feedback: np.ndarray | None = None) -> control.StateSpace:
    """The continuous loop transfer of the law: ``L = (Kp + Ki/s) G_y + Kd / (Tf s + 1) G_rate + K G_x``.

    The derivative acts on the rate output, so ``Tf = 0`` (the exact measured rate) is a proper loop.

    Parameters
    ----------
    plant : control.StateSpace
        From :func:`axis_plant`.
    kp, ki, kd : float
        Gains [command units per output unit, per (unit s), per (unit/s)].
    tf : float
        Derivative filter time constant [s], >= 0.
    feedback : ndarray, shape (n_feedback,), optional
        State-feedback gains on the plant's feedback outputs.

    Returns
    -------
    control.StateSpace
        SISO, command -> command (negative feedback).
    """
    s = control.tf("s")
    n_fb = plant.noutputs - 2
    k_fb = np.zeros(n_fb) if feedback is None else np.asarray(feedback, float)
    parts = [control.tf2ss(kp + ki / s) if ki else control.ss([], [], [], kp),
             control.tf2ss(kd / (tf * s + 1)) if tf > 0 else control.ss([], [], [], kd)]
    parts += [control.ss([], [], [], k) for k in k_fb]
    controller = control.append(*parts)
    summed = control.ss([], [], [], np.ones((1, plant.noutputs))) * controller
    return control.series(plant, summed)


@dataclass(eq=False)
class SampledLoop:
    """The sampled loop of one axis as the simulator flies it (module docstring), built with python-control.

    Parameters
    ----------
    plant : control.StateSpace
        Continuous plant from :func:`axis_plant`.
    kp, ki, kd : float
        PID gains in command units per output unit (and per unit s, per unit/s).
    tf : float
        Derivative filter time constant [s], >= 0.
    rate : float
        Sample rate [Hz].
    delay : int
        Samples of computation delay (0 or 1).
    feedback : array_like, shape (n_feedback,), optional
        State-feedback gains ``K`` on the plant's feedback outputs (``f = -K x_f``).

    Attributes
    ----------
    period : float
        Sample period [s].
    discrete_plant : control.StateSpace
        ``control.c2d(plant, period, "zoh")``.
    controller : control.StateSpace
        Inputs ``ref_in``, the plant's outputs (y, y_rate, x_f...), ``noise_in``, ``noise_<x_f>...`` ->
        ``command_c`` (the law at its samples).
    loop : control.StateSpace
        Loop transfer at the actuator (negative feedback).
    closed : control.StateSpace
        Inputs ``reference, noise`` -> outputs ``y, command`` (the applied command, after the delay).
    """

    plant: control.StateSpace
    kp: float
    ki: float
    kd: float
    tf: float
    rate: float
    delay: int = 1
    feedback: np.ndarray | None = None
    period: float = field(init=False)
    discrete_plant: control.StateSpace = field(init=False, repr=False)
    controller: control.StateSpace = field(init=False, repr=False)
    loop: control.StateSpace = field(init=False, repr=False)
    closed: control.StateSpace = field(init=False, repr=False)

    def __post_init__(self):
        if not self.rate > 0:
            raise ValueError(f"rate must be a positive sample rate [Hz], got {self.rate}")
        if self.delay not in (0, 1):
            raise ValueError(f"delay must be 0 or 1 samples, got {self.delay}")
        self.period = T = 1.0 / self.rate
        n_fb = self.plant.noutputs - 2
        k_fb = np.zeros(n_fb) if self.feedback is None else np.asarray(self.feedback, float).ravel()
        if k_fb.shape != (n_fb,):
            raise ValueError(f"feedback needs {n_fb} gains ({', '.join(self.plant.output_labels[2:])})")
        self.feedback = k_fb
        names = list(self.plant.output_labels)
        self.discrete_plant = control.c2d(self.plant, T, "zoh")
        self.controller = _controller(self.kp, self.ki, self.kd, self.tf, T, k_fb, names, self._noisy())
        delay = (control.ss([[0.0]], [[1.0]], [[1.0]], [[0.0]], dt=T, inputs=["command_c"], outputs=["command"])
                 if self.delay else control.ss([], [], [], [[1.0]], dt=T, inputs=["command_c"], outputs=["command"]))
        measured = control.ss(self.controller.A, self.controller.B[:, 1:1 + len(names)], self.controller.C,
                              self.controller.D[:, 1:1 + len(names)], dt=T)
        self.loop = -control.series(self.discrete_plant, measured, delay)
        self.closed = control.interconnect(
            [self.discrete_plant, self.controller, delay], inplist=["ref_in", "noise_in"],
            outlist=[names[0], "command"],
            inputs=["reference", "noise"], outputs=[names[0], "command"], check_unused=False)

    def _noisy(self) -> tuple[str, ...]:
        axis = AXES["depth" if self.plant.output_labels[0] == "depth" else "heading"]
        return tuple(s for s in axis.noisy if s in self.plant.output_labels)

    @property
    def stable(self) -> bool:
        """All closed-loop poles strictly inside the unit circle."""
        return bool(np.all(np.abs(control.poles(self.closed)) < 1 - 1e-9))

    def margins(self) -> Margins:
        """:func:`loop_margins` of the discrete loop."""
        return loop_margins(self.loop)

    def step(self, horizon: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The linear response to a unit reference step at the samples.

        Parameters
        ----------
        horizon : float
            [s].

        Returns
        -------
        t, y, command : ndarray, shape (n,)
            Sample times [s], output [per unit step], applied command [command units per unit step].
        """
        t = np.arange(0.0, horizon + 0.5 * self.period, self.period)
        response = control.step_response(self.closed, T=t, input=0, squeeze=False)
        outputs = np.asarray(response.outputs)
        return np.asarray(response.time), outputs[0, 0], outputs[1, 0]

    def jitter(self) -> float:
        """RMS of the applied command per unit standard deviation of white output-sensor noise (one value per
        sample) [command units per output unit]: the H2 norm of noise -> command (python-control ``norm``)."""
        import warnings

        if not self.stable:
            return np.inf
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # scipy's note on the Lyapunov solve's conditioning (slow poles near z = 1)
            return float(control.norm(self.closed[1, 1], 2))

    def sensitivity(self) -> tuple[control.StateSpace, control.StateSpace, control.StateSpace]:
        """``S = 1 / (1 + L)``, ``T = L / (1 + L)`` and noise -> applied command, discrete.

        Returns
        -------
        S, T, noise_to_command : control.StateSpace
        """
        one = control.ss([], [], [], [[1.0]], dt=self.period)
        S = control.feedback(one, self.loop)
        return S, control.feedback(self.loop, one), self.closed[1, 1]


def _controller(kp, ki, kd, tf, T, k_fb, measured, noisy) -> control.StateSpace:
    """The law at its samples as a discrete StateSpace (see the module docstring).

    States ``I`` (integral of e), ``D`` (the filtered derivative term at the last sample), ``N`` (the
    output noise at the last sample); inputs ``ref_in``, the plant's outputs ``measured`` (y, y_rate,
    x_f...), ``noise_in``, ``noise_<x_f>...``."""
    a = float(np.exp(-T / tf)) if tf > 0 else 0.0
    fb_names = measured[2:]
    n_fb, n_noisy = len(fb_names), len(noisy)
    n_in = 3 + n_fb + 1 + n_noisy
    r, y, yr, n = 0, 1, 2, 3 + n_fb
    A = np.diag([1.0, a, 0.0])
    B = np.zeros((3, n_in))
    C = np.array([[ki, a, (1 - a) * kd / T]])
    D = np.zeros((1, n_in))
    B[0, r], B[0, y], B[0, n] = T, -T, -T  # I' = I + T e, e = r - y - n
    B[1, yr], B[1, n] = -(1 - a) * kd, -(1 - a) * kd / T  # D' = a D - (1 - a) Kd (y_rate + (n - N) / T)
    A[1, 2] = (1 - a) * kd / T
    B[2, n] = 1.0  # N' = n
    D[0, r], D[0, y], D[0, yr], D[0, n] = kp, -kp, -(1 - a) * kd, -kp - (1 - a) * kd / T
    for i, name in enumerate(fb_names):
        D[0, 3 + i] = -k_fb[i]
        if name in noisy:
            D[0, n + 1 + noisy.index(name)] = -k_fb[i]
    # the measured inputs are named as the plant's outputs, so interconnect joins them
    inputs = ["ref_in", *measured, "noise_in", *[f"noise_{s}" for s in noisy]]
    return control.ss(A, B, C, D, dt=T, inputs=inputs, outputs=["command_c"], states=["I", "D", "N"])
