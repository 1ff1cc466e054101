"""Coefficients computed from other table entries by the seed's (or a cited) formula.

A vehicle file marks such an entry ``derived = true``; the loader evaluates the formula below
and records it in the entry, so changing an input (``Cd``) moves the result (``Xuu``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

__all__ = ["Derivation", "DERIVATIONS"]


@dataclass(frozen=True)
class Derivation:
    """One formula: ``value = function(*inputs)``, with its readable form and origin."""

    inputs: tuple[str, ...]
    formula: str
    reference: str
    function: Callable[..., float]


DERIVATIONS: dict[str, Derivation] = {
    "W": Derivation(("m", "g"), "m g", "weight", lambda m, g: m * g),
    "mu": Derivation(("rho", "C_crit", "Re_crit"), "rho C_crit / Re_crit", "seed eqs. 9.1-9.2",
                     lambda rho, c, re: rho * c / re),
    "U_crit": Derivation(("C_crit", "D"), "C_crit / D", "seed eq. 9.3", lambda c, d: c / d),
    "Cdf": Derivation(("t_fin",), "0.1 + 0.7 t", "seed eq. 2.24 (Whicker-Fehlner)", lambda t: 0.1 + 0.7 * t),
    "Xuu": Derivation(("rho", "Cd", "Af"), "-1/2 rho Cd Af", "seed eq. 2.18",
                      lambda rho, cd, af: -0.5 * rho * cd * af),
    "Zww_body": Derivation(("rho", "Cdc", "Ap"), "-1/2 rho Cdc Ap", "seed eq. 2.23",
                           lambda rho, cdc, ap: -0.5 * rho * cdc * ap),
    "Zww": Derivation(("Zww_body", "Zww_fins"), "Zww_body + Zww_fins", "seed eq. 2.22", lambda b, f: b + f),
    "Zuuds": Derivation(("rho", "CLa", "Sfin"), "-2 (1/2 rho CLa Sfin)", "seed eq. 2.31",
                        lambda rho, cla, s: -rho * cla * s),
    "Muuds": Derivation(("rho", "CLa", "Sfin", "x_finpost"), "2 (1/2 rho CLa Sfin x_finpost)", "seed eq. 2.32",
                        lambda rho, cla, s, x: rho * cla * s * x),
    # Seed eq. 2.29, 2 x_finpost (1/2 rho Cdf Sfin), evaluated with the printed fin term |Zww_fins| = 3.75.
    "Mww": Derivation(("x_finpost", "Zww_fins"), "-x_finpost Zww_fins", "seed eqs. 2.25, 2.29",
                      lambda x, zf: -x * zf),
    "Yuudr": Derivation(("rho", "CLa", "Sfin"), "rho CLa Sfin", "Prestero eq. 4.44 (rudder as stern plane)",
                        lambda rho, cla, s: rho * cla * s),
    "Nuudr": Derivation(("rho", "CLa", "Sfin", "x_finpost"), "rho CLa Sfin x_finpost",
                        "Prestero eq. 4.44 (rudder as stern plane)", lambda rho, cla, s, x: rho * cla * s * x),
    "Nrdot": Derivation(("Mqdot",), "Mqdot", "axisymmetry", lambda mq: mq),
    "Nvv": Derivation(("Mww",), "-Mww", "axisymmetry with the fin-only Mww (reference sec. 5.1)", lambda mww: -mww),
    "M_HS_theta": Derivation(("M_PB", "zg", "W"), "-M_PB zg W", "seed eq. 5.23", lambda mpb, zg, w: -mpb * zg * w),
    "c_prop": Derivation(("Xprop", "n_prop_nominal"), "Xprop / n_nom^2", "Prestero Table C.9 as an n|n| law",
                         lambda x, n: x / n**2),
    "Qnn": Derivation(("Kprop", "n_prop_nominal"), "Kprop / n_nom^2", "seed eq. 5.14 form, Prestero Table C.9",
                      lambda k, n: k / n**2),
}
