"""The choices of the linear tools (trim's actuators, the autopilot axes, the export formats), as plain data.

Kept apart from the modules that use them so that the command line can offer them (``auvsym trim
--help``) without loading CasADi or python-control.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

__all__ = ["ACTUATOR_SETS", "AXES", "Axis", "LINEAR_FORMATS"]

#: Which actuators trim may move besides the propeller (the others are held at zero).
ACTUATOR_SETS = {
    "fins": ("delta_s", "delta_r"),
    "ctt": ("n_vctt_fwd", "n_vctt_aft", "n_hctt_fwd", "n_hctt_aft"),
    "both": ("delta_s", "delta_r", "n_vctt_fwd", "n_vctt_aft", "n_hctt_fwd", "n_hctt_aft"),
}

#: File endings :func:`~auvsym.linear.export.export_linear_models` writes.
LINEAR_FORMATS = (".npz", ".mat", ".json")


@dataclass(frozen=True)
class Axis:
    """One autopilot axis.

    Attributes
    ----------
    name : str
        "depth" or "heading".
    states : tuple of str
        The linear model's states of the axis' plant.
    output : str
        The controlled state (``z`` [m] or ``psi`` [rad]).
    feedback : tuple of str
        States an LQI design feeds back besides the output (measured exactly, except ``noisy``).
    noisy : tuple of str
        Feedback states the sensor model adds noise to (pitch).
    controllers : tuple of str
        The command maps of the axis.
    rate_setting : str
        The :class:`~auvsym.sim.AutopilotConfig` field of the axis' sample rate.
    noise_setting : str
        The field of the output sensor's noise.
    """

    name: str
    states: tuple[str, ...]
    output: str
    feedback: tuple[str, ...]
    noisy: tuple[str, ...]
    controllers: tuple[str, ...]
    rate_setting: str
    noise_setting: str

    @property
    def output_units(self) -> str:
        """Units of the controlled output."""
        return "m" if self.name == "depth" else "rad"


#: The two axes by name.
AXES = MappingProxyType({
    "depth": Axis("depth", ("w", "q", "z", "theta"), "z", ("w", "q", "theta"), ("theta",), ("fins", "vctt", "combined"),
                  "depth_rate", "depth_noise"),
    "heading": Axis("heading", ("v", "r", "psi"), "psi", ("v", "r"), (), ("rudder", "hctt", "combined"),
                    "heading_rate", "heading_noise"),
})
