"""Hydrodynamic force terms as data: each is a table coefficient times a product of relative velocities.

Velocities are relative to the water (``u`` means ``u_r = u - u_c``). Added-mass acceleration terms
(``Xudot`` ...) are in :data:`auvsym.vehicle.ADDED_MASS_KEYS`; everything else is listed here with
the seed (Taylor 2017) equation it comes from.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import sympy as sp

__all__ = ["Term", "TERMS_6DOF", "TERMS_3DOF", "PRINTED_3DOF_OMITS"]

_abs = sp.Abs


@dataclass(frozen=True)
class Term:
    """``coefficient * monomial(velocities, fins)`` in the equation of ``row`` (X, Y, Z, K, M, N)."""

    row: str
    coefficient: str
    monomial: Callable
    reference: str


def _t(row, coefficient, monomial, reference):
    return Term(row, coefficient, monomial, reference)


TERMS_6DOF: tuple[Term, ...] = (
    # Surge, seed eq. 5.4
    _t("X", "Xuu", lambda s: s.u * _abs(s.u), "Taylor eq. 5.4"),
    _t("X", "Xwq", lambda s: s.w * s.q, "Taylor eq. 5.4"),
    _t("X", "Xqq", lambda s: s.q * s.q, "Taylor eq. 5.4"),
    _t("X", "Xvr", lambda s: s.v * s.r, "Taylor eq. 5.4"),
    _t("X", "Xrr", lambda s: s.r * s.r, "Taylor eq. 5.4"),
    # Sway, seed eq. 5.6
    _t("Y", "Yuv", lambda s: s.u * s.v, "Taylor eq. 5.6"),
    _t("Y", "Yvv", lambda s: s.v * _abs(s.v), "Taylor eq. 5.6"),
    _t("Y", "Yrr", lambda s: s.r * _abs(s.r), "Taylor eq. 5.6"),
    _t("Y", "Yur", lambda s: s.u * s.r, "Taylor eq. 5.6"),
    _t("Y", "Ywp", lambda s: s.w * s.p, "Taylor eq. 5.6"),
    _t("Y", "Ypq", lambda s: s.p * s.q, "Taylor eq. 5.6"),
    _t("Y", "Yuudr", lambda s: s.u**2 * s.delta_r, "Taylor eq. 5.6"),
    # Heave, seed eq. 5.11
    _t("Z", "Zuq", lambda s: s.u * s.q, "Taylor eq. 5.11"),
    _t("Z", "Zvp", lambda s: s.v * s.p, "Taylor eq. 5.11"),
    _t("Z", "Zrp", lambda s: s.r * s.p, "Taylor eq. 5.11"),
    _t("Z", "Zww", lambda s: s.w * _abs(s.w), "Taylor eq. 5.11"),
    _t("Z", "Zqq", lambda s: s.q * _abs(s.q), "Taylor eq. 5.11"),
    _t("Z", "Zuw", lambda s: s.u * s.w, "Taylor eq. 5.11"),
    _t("Z", "Zuuds", lambda s: s.u**2 * s.delta_s, "Taylor eq. 5.11"),
    # Roll, seed eq. 5.14 (propeller torque is an actuator term)
    _t("K", "Kpp", lambda s: s.p * _abs(s.p), "Taylor eq. 5.14"),
    # Pitch, seed eq. 5.20
    _t("M", "Muw", lambda s: s.u * s.w, "Taylor eq. 5.20"),
    _t("M", "Mvp", lambda s: s.v * s.p, "Taylor eq. 5.20"),
    _t("M", "Mrp", lambda s: s.r * s.p, "Taylor eq. 5.20"),
    _t("M", "Muq", lambda s: s.u * s.q, "Taylor eq. 5.20"),
    _t("M", "Mww", lambda s: s.w * _abs(s.w), "Taylor eq. 5.20"),
    _t("M", "Mqq", lambda s: s.q * _abs(s.q), "Taylor eq. 5.20"),
    _t("M", "Muuds", lambda s: s.u**2 * s.delta_s, "Taylor eq. 5.20"),
    # Yaw, seed eq. 5.25
    _t("N", "Nuv", lambda s: s.u * s.v, "Taylor eq. 5.25"),
    _t("N", "Nwp", lambda s: s.w * s.p, "Taylor eq. 5.25"),
    _t("N", "Npq", lambda s: s.p * s.q, "Taylor eq. 5.25"),
    _t("N", "Nur", lambda s: s.u * s.r, "Taylor eq. 5.25"),
    _t("N", "Nvv", lambda s: s.v * _abs(s.v), "Taylor eq. 5.25"),
    _t("N", "Nrr", lambda s: s.r * _abs(s.r), "Taylor eq. 5.25"),
    _t("N", "Nuudr", lambda s: s.u**2 * s.delta_r, "Taylor eq. 5.25"),
)

#: The vertical-plane model, written out on its own: chapter 2 (eqs. 2.8, 2.12, 2.17) plus the
#: seven chapter-5 terms chapter 2 lacks (reference sec. 7).
TERMS_3DOF: tuple[Term, ...] = (
    _t("X", "Xuu", lambda s: s.u * _abs(s.u), "Taylor eq. 2.8"),
    _t("X", "Xwq", lambda s: s.w * s.q, "Taylor eq. 5.4 (v = r = 0)"),
    _t("X", "Xqq", lambda s: s.q * s.q, "Taylor eq. 5.4 (v = r = 0)"),
    _t("Z", "Zww", lambda s: s.w * _abs(s.w), "Taylor eq. 2.12"),
    _t("Z", "Zuw", lambda s: s.u * s.w, "Taylor eq. 2.12"),
    _t("Z", "Zuuds", lambda s: s.u**2 * s.delta_s, "Taylor eq. 2.12"),
    _t("Z", "Zuq", lambda s: s.u * s.q, "Taylor eq. 5.12"),
    _t("Z", "Zqq", lambda s: s.q * _abs(s.q), "Taylor eq. 5.12"),
    _t("M", "Muw", lambda s: s.u * s.w, "Taylor eq. 2.17"),
    _t("M", "Muq", lambda s: s.u * s.q, "Taylor eq. 2.17"),
    _t("M", "Mww", lambda s: s.w * _abs(s.w), "Taylor eq. 2.17"),
    _t("M", "Muuds", lambda s: s.u**2 * s.delta_s, "Taylor eq. 2.17"),
    _t("M", "Mqq", lambda s: s.q * _abs(s.q), "Taylor eq. 5.23"),
)

#: Coefficients the chapter-2 equations *as printed* do not carry (the ``equations="printed"`` variant).
PRINTED_3DOF_OMITS = frozenset({"Xwq", "Xqq", "Zqdot", "Zuq", "Zqq", "Mqdot", "Mqq"})
