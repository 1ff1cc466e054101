"""Coefficient identification: thrust-stand force laws and trajectory fitting from logged missions.

The names below are imported from their modules on first use (:mod:`auvsym.lazy`).
"""

from typing import TYPE_CHECKING

from ..lazy import attach

__all__ = ["MissionLog", "ThrustFit", "fit_thrust", "fit_thrust_file", "Identification",
           "DepthError", "identify", "depth_error", "write_variant", "manoeuvre", "synthetic_log"]

__getattr__, __dir__ = attach(globals(), {
    "MissionLog": ".log", "manoeuvre": ".synthetic", "synthetic_log": ".synthetic", "ThrustFit": ".thrust",
    "fit_thrust": ".thrust", "fit_thrust_file": ".thrust", "DepthError": ".trajectory",
    "Identification": ".trajectory", "depth_error": ".trajectory", "identify": ".trajectory",
    "write_variant": ".variant"})

if TYPE_CHECKING:
    from .log import MissionLog
    from .synthetic import manoeuvre, synthetic_log
    from .thrust import ThrustFit, fit_thrust, fit_thrust_file
    from .trajectory import DepthError, Identification, depth_error, identify
    from .variant import write_variant
