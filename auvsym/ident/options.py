"""The force laws and defaults of the identification, as plain data.

Kept apart from :mod:`~auvsym.ident.thrust` and :mod:`~auvsym.ident.trajectory` so that the command
line can offer them (``auvsym fit-thrust --help``) without loading SciPy or CasADi.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["LAWS", "DEFAULT_NOISE", "DEFAULT_STARTS"]


@dataclass(frozen=True)
class _Branch:
    key: str
    direction: str  # "positive", "negative" or "both"
    sign: float  # F = sign * k * n^2 on the branch (n|n| for "both")


#: Thrust-stand force law -> its branches, one coefficient each (:mod:`auvsym.ident.thrust`).
LAWS: dict[str, tuple[_Branch, ...]] = {
    "propeller": (_Branch("c_prop", "both", 1.0),),
    "ctt_vertical": (_Branch("k_down", "positive", 1.0), _Branch("k_up", "negative", -1.0)),
    "ctt_horizontal": (_Branch("k_hctt", "both", 1.0),),
}
#: Default measurement noise (standard deviation) per measured state [m, rad, rad, m/s].
DEFAULT_NOISE = {"z": 0.05, "theta": math.radians(0.5), "psi": math.radians(0.5), "u": 0.05}
#: Local solves of :func:`~auvsym.ident.trajectory.identify` (the table values and a Latin hypercube of the rest).
DEFAULT_STARTS = 8
