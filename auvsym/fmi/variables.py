"""The variables an FMU of a Model exposes: states, their derivatives, inputs, parameters and the RK4 step.

One list, in value-reference order, that both the model description and the C wrapper are written
from. A variable's value reference is its index in the wrapper's array of doubles: states ``x``, then
``der(x)``, then the inputs, the vehicle-table parameters (SI units, start value from the vehicle) and
last the RK4 step of co-simulation. Input ranges come from the vehicle's
:class:`~auvsym.actuators.ActuatorSet`, parameter units, meaning and provenance from its table.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..actuators import actuator_set
from ..errors import AuvsymError
from .options import DEFAULT_STEP, STEP_NAME

if TYPE_CHECKING:
    from ..model import Model

__all__ = ["FmuVariable", "FmuVariables", "fmu_variables", "STEP_NAME", "DEFAULT_STEP"]

#: State name -> (description, units). Body velocities, NED position, Euler angles (Fossen's notation).
_STATES = {
    "u": ("surge velocity (body x, forward)", "m/s"),
    "v": ("sway velocity (body y, starboard)", "m/s"),
    "w": ("heave velocity (body z, down)", "m/s"),
    "p": ("roll rate (about body x)", "rad/s"),
    "q": ("pitch rate (about body y)", "rad/s"),
    "r": ("yaw rate (about body z)", "rad/s"),
    "x": ("north position (NED)", "m"),
    "y": ("east position (NED)", "m"),
    "z": ("depth, down position (NED)", "m"),
    "phi": ("roll angle", "rad"),
    "theta": ("pitch angle", "rad"),
    "psi": ("yaw angle (heading)", "rad"),
}
#: Units of d(state)/dt by units of the state.
_PER_SECOND = {"m/s": "m/s^2", "rad/s": "rad/s^2", "m": "m/s", "rad": "rad/s"}
#: Input name -> description; actuator units come from the ActuatorSet, the others from _INPUT_UNITS.
_INPUTS = {
    "n_prop": "propeller speed command",
    "delta_s": "stern-plane (elevator) deflection command",
    "delta_r": "rudder deflection command",
    "n_vctt_fwd": "forward vertical tunnel thruster speed command (n > 0 pushes down, +z)",
    "n_vctt_aft": "aft vertical tunnel thruster speed command (n > 0 pushes down, +z)",
    "n_hctt_fwd": "forward horizontal tunnel thruster speed command (n > 0 pushes to starboard, +y)",
    "n_hctt_aft": "aft horizontal tunnel thruster speed command (n > 0 pushes to starboard, +y)",
    "X_ext": "external force along body x",
    "Y_ext": "external force along body y",
    "Z_ext": "external force along body z",
    "K_ext": "external moment about body x",
    "M_ext": "external moment about body y",
    "N_ext": "external moment about body z",
    "current_x": "ocean current velocity, north (NED)",
    "current_y": "ocean current velocity, east (NED)",
    "current_z": "ocean current velocity, down (NED)",
}
_INPUT_UNITS = {"X_ext": "N", "Y_ext": "N", "Z_ext": "N", "K_ext": "N m", "M_ext": "N m", "N_ext": "N m",
                "current_x": "m/s", "current_y": "m/s", "current_z": "m/s"}


@dataclass(frozen=True)
class FmuVariable:
    """One FMI ScalarVariable of type Real.

    Attributes
    ----------
    name : str
        The Model's name (``u``, ``n_prop``, ``Zuuds``), ``der(u)`` for a derivative.
    value_reference : int
        Index in the wrapper's array of doubles.
    causality : {"output", "local", "input", "parameter"}
    variability : {"continuous", "fixed"}
    initial : {"exact", "calculated"} or None
        None where FMI leaves it implied (inputs).
    description : str
        One line: meaning, and for a parameter its source and confidence.
    unit : str or None
        Units as written in the vehicle tables (``"kg/(m rad)"``); None for a dimensionless value.
    start : float or None
        Start value [unit]; None for a computed variable.
    min, max : float or None
        Range [unit] (actuator inputs; 0 as the lower bound of a positive table value).
    derivative_of : str or None
        For ``der(x)``: the name of the state ``x``.
    """

    name: str
    value_reference: int
    causality: str
    variability: str
    initial: str | None
    description: str
    unit: str | None
    start: float | None = None
    min: float | None = None
    max: float | None = None
    derivative_of: str | None = None


@dataclass(frozen=True)
class FmuVariables:
    """The variables of one FMU in value-reference order, with the sizes of each block.

    Attributes
    ----------
    model : Model
    variables : tuple of FmuVariable
        States, derivatives, inputs, parameters, then the RK4 step (co-simulation only).
    n_x, n_u, n_p : int
        Numbers of states, inputs and parameters.
    step : float
        Start value of the RK4 step [s].
    co_simulation : bool
        True if the RK4 step parameter is listed.
    """

    model: Model
    variables: tuple[FmuVariable, ...]
    n_x: int
    n_u: int
    n_p: int
    step: float
    co_simulation: bool

    @property
    def n_values(self) -> int:
        """Length of the wrapper's array of doubles: ``2 n_x + n_u + n_p + 1`` (the step always has a slot)."""
        return 2 * self.n_x + self.n_u + self.n_p + 1

    def start_values(self) -> list[float]:
        """Start value of every slot of the wrapper's array, in value-reference order (0 for ``der(x)``).

        Returns
        -------
        list of float, length :attr:`n_values`
        """
        values = [0.0] * self.n_values
        for variable in self.variables:
            if variable.start is not None:
                values[variable.value_reference] = variable.start
        values[-1] = self.step
        return values

    def __getitem__(self, name: str) -> FmuVariable:
        for variable in self.variables:
            if variable.name == name:
                return variable
        raise KeyError(f"the FMU has no variable {name!r}")


def fmu_variables(model: Model, step: float = DEFAULT_STEP, co_simulation: bool = True) -> FmuVariables:
    """The FMU variables of ``model``.

    Parameters
    ----------
    model : Model
        From :func:`auvsym.build_model`.
    step : float
        Start value of the RK4 step of ``fmi2DoStep`` [s], > 0.
    co_simulation : bool
        List the RK4 step parameter (it means nothing to Model Exchange).

    Returns
    -------
    FmuVariables

    Raises
    ------
    AuvsymError
        ``step`` is not a positive number, or a Model name is not a plain identifier or collides with
        another (which a bundled model never does).
    """
    if not (isinstance(step, int | float) and 0 < step < float("inf")):
        raise AuvsymError(f"the RK4 step must be a positive number of seconds, got {step!r}")
    names = (*model.state_names, *model.input_names, *model.param_names, STEP_NAME)
    for name in names:
        if not (name.isidentifier() and name.isascii()):
            raise AuvsymError(f"model name {name!r} is not an ASCII identifier; it cannot name an FMU variable")
    if len(set(names)) != len(names):
        raise AuvsymError(f"model names collide: {sorted(n for n in set(names) if names.count(n) > 1)}")
    vehicle = model.vehicle
    n_x, n_u, n_p = len(model.state_names), len(model.input_names), len(model.param_names)
    out: list[FmuVariable] = []
    for i, name in enumerate(model.state_names):
        meaning, units = _STATES[name]
        if name in model.inert_states:
            meaning += " (held at 0: roll locked)"
        out.append(FmuVariable(name, i, "output", "continuous", "exact", f"state: {meaning}", units, start=0.0))
    for i, name in enumerate(model.state_names):
        meaning, units = _STATES[name]
        out.append(FmuVariable(f"der({name})", n_x + i, "local", "continuous", "calculated",
                               f"time derivative of the {meaning}", _PER_SECOND[units], derivative_of=name))
    actuators = actuator_set(vehicle, model.actuator_names)
    for i, name in enumerate(model.input_names):
        reference = 2 * n_x + i
        if name in actuators:
            actuator = actuators[name]
            note = "" if actuator.available else "; not fitted on this vehicle (range 0)"
            start = min(max(0.0, actuator.low), actuator.high)
            out.append(FmuVariable(name, reference, "input", "continuous", None,
                                   f"{_INPUTS[name]}, range from {actuator.limit_key}{note}", actuator.units,
                                   start=start, min=actuator.low, max=actuator.high))
        else:
            out.append(FmuVariable(name, reference, "input", "continuous", None, _INPUTS[name], _INPUT_UNITS[name],
                                   start=0.0))
    for i, name in enumerate(model.param_names):
        entry = vehicle.entries[name]
        spec = entry.spec
        parts = [spec.meaning, f"source: {entry.source}", f"confidence: {entry.confidence}"]
        if entry.formula:
            parts.append(f"derived: {entry.formula}")
        if entry.note:
            parts.append(f"note: {entry.note}")
        value = float(entry.value)
        out.append(FmuVariable(name, 2 * n_x + n_u + i, "parameter", "fixed", "exact", "; ".join(parts),
                               None if entry.units == "-" else entry.units, start=value,
                               min=0.0 if spec.bound in ("positive", "nonnegative") and value >= 0 else None))
    if co_simulation:
        out.append(FmuVariable(STEP_NAME, 2 * n_x + n_u + n_p, "parameter", "fixed", "exact",
                               "co-simulation: fixed step of the classical RK4 inside fmi2DoStep, inputs held; a "
                               "communication step H takes ceil(H / rk4_step) equal sub-steps", "s",
                               start=float(step)))
    return FmuVariables(model, tuple(out), n_x, n_u, n_p, float(step), co_simulation)
