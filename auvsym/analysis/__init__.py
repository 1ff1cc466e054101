"""Analyses of a vehicle and its model: Reynolds-number regimes and coefficient sensitivity.

The names below are imported from their modules on first use (:mod:`auvsym.lazy`).
"""

from typing import TYPE_CHECKING

from ..lazy import attach

__all__ = ["REGIMES", "Regime", "ReynoldsAnalysis", "critical_speed", "reynolds_analysis", "reynolds_number",
           "OUTCOMES", "Sensitivity", "SensitivityReport", "sensitivity"]

__getattr__, __dir__ = attach(globals(), {
    "REGIMES": ".reynolds", "Regime": ".reynolds", "ReynoldsAnalysis": ".reynolds", "critical_speed": ".reynolds",
    "reynolds_analysis": ".reynolds", "reynolds_number": ".reynolds", "OUTCOMES": ".sensitivity",
    "Sensitivity": ".sensitivity", "SensitivityReport": ".sensitivity", "sensitivity": ".sensitivity"})

if TYPE_CHECKING:
    from .reynolds import REGIMES, Regime, ReynoldsAnalysis, critical_speed, reynolds_analysis, reynolds_number
    from .sensitivity import OUTCOMES, Sensitivity, SensitivityReport, sensitivity
