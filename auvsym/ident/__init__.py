"""Coefficient identification: thrust-stand force laws and trajectory fitting from logged missions."""

from .log import MissionLog
from .synthetic import manoeuvre, synthetic_log
from .thrust import ThrustFit, fit_thrust, fit_thrust_file
from .trajectory import DepthError, Identification, depth_error, identify
from .variant import write_variant

__all__ = ["MissionLog", "ThrustFit", "fit_thrust", "fit_thrust_file", "Identification",
           "DepthError", "identify", "depth_error", "write_variant", "manoeuvre", "synthetic_log"]
