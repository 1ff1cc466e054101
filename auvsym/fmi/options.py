"""The choices of an FMU export, as plain data.

Kept apart from :mod:`~auvsym.fmi.package` and :mod:`~auvsym.fmi.variables` so that the command line
can offer them (``auvsym export-fmu --help``) without loading CasADi.
"""

from __future__ import annotations

__all__ = ["KIND_CHOICES", "STEP_NAME", "DEFAULT_STEP"]

#: The ``kind`` argument: Model Exchange, Co-Simulation or both in one FMU.
KIND_CHOICES = {"me": ("me",), "cs": ("cs",), "both": ("me", "cs")}
#: Name of the co-simulation parameter that sets the fixed RK4 step inside ``fmi2DoStep``.
STEP_NAME = "rk4_step"
#: Its start value [s]: the step of the project's fixed-step simulations.
DEFAULT_STEP = 0.01
