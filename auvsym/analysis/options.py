"""The outcomes :func:`~auvsym.analysis.sensitivity.sensitivity` ranks the coefficients by, as plain data.

Kept apart from :mod:`~auvsym.analysis.sensitivity` so that the command line can offer them
(``auvsym sensitivity --help``) without loading SymPy or CasADi.
"""

from __future__ import annotations

__all__ = ["OUTCOME_NAMES"]

#: The outcomes, by name (the keys of :data:`auvsym.analysis.sensitivity.OUTCOMES`).
OUTCOME_NAMES = ("steady_speed", "trim_pitch", "eigenvalue")
