"""Analyses of a vehicle and its model: Reynolds-number regimes and coefficient sensitivity."""

from .reynolds import REGIMES, Regime, ReynoldsAnalysis, critical_speed, reynolds_analysis, reynolds_number
from .sensitivity import OUTCOMES, Sensitivity, SensitivityReport, sensitivity

__all__ = ["REGIMES", "Regime", "ReynoldsAnalysis", "critical_speed", "reynolds_analysis", "reynolds_number",
           "OUTCOMES", "Sensitivity", "SensitivityReport", "sensitivity"]
