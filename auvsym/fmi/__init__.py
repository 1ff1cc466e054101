"""FMI 2.0 export: the generated C of a Model as an FMU for Simulink, Modelica tools and FMPy.

:func:`export_fmu` writes a Model Exchange and/or Co-Simulation FMU whose parameters are the vehicle
table's coefficients (unit, meaning, source and confidence in each description), whose inputs carry
the actuator ranges, and whose Co-Simulation interface steps the project's fixed-step RK4. The names
below are imported from their modules on first use (:mod:`auvsym.lazy`).
"""

from typing import TYPE_CHECKING

from ..lazy import attach

__all__ = ["Fmu", "build_fmu", "export_fmu", "fmu_variables", "FmuVariable", "FmuVariables", "DEFAULT_STEP",
           "STEP_NAME"]

__getattr__, __dir__ = attach(globals(), {
    "DEFAULT_STEP": ".options", "STEP_NAME": ".options", "Fmu": ".package", "build_fmu": ".package",
    "export_fmu": ".package", "FmuVariable": ".variables", "FmuVariables": ".variables",
    "fmu_variables": ".variables"})

if TYPE_CHECKING:
    from .options import DEFAULT_STEP, STEP_NAME
    from .package import Fmu, build_fmu, export_fmu
    from .variables import FmuVariable, FmuVariables, fmu_variables
