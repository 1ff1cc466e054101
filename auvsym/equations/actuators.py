"""Propeller and cross-tunnel-thruster force laws (seed sec. 2.7, eqs. 2.33-2.37).

All laws take RPM and return N. The CTT law keeps the seed's up/down asymmetry exactly:
``F = k_down n^2`` for n > 0 (force +z, down) and ``F = -k_up n^2`` for n < 0, written without a
branch as ``(k_down + k_up)/2 n|n| + (k_down - k_up)/2 n^2`` (continuously differentiable).
"""

from __future__ import annotations

import sympy as sp

__all__ = ["propeller_thrust", "propeller_torque", "vctt_force", "hctt_force", "ctt_speed_factor"]


def propeller_thrust(n, P):
    """Seed eq. 2.7: F_prop = (1 - tau_p) T_n|n| n|n|, lumped as c_prop n|n|."""
    return P["c_prop"] * n * sp.Abs(n)


def propeller_torque(n, P):
    """Seed eq. 5.14: K_prop = Q_n|n| n|n| (acts only when roll is free)."""
    return P["Qnn"] * n * sp.Abs(n)


def vctt_force(n, P):
    """Force of one vertical CTT along +z (seed eqs. 2.34-2.35: F_down for n > 0, F_up for n < 0)."""
    k_down, k_up = P["k_down"], P["k_up"]
    return (k_down + k_up) / 2 * n * sp.Abs(n) + (k_down - k_up) / 2 * n**2


def hctt_force(n, P):
    """Force of one horizontal CTT along +y (starboard) for n > 0; symmetric law."""
    return P["k_hctt"] * n * sp.Abs(n)


def ctt_speed_factor(u_r, P, enabled: bool):
    """Thrust fraction left at forward speed u_r.

    The seed neglects the effect (assumption 8); with ``enabled`` this returns
    ``1 / (1 + (u_r / u_ctt_half)^2)``, a smooth law that halves the thrust at ``u_ctt_half``.
    """
    if not enabled:
        return sp.Integer(1)
    return 1 / (1 + (u_r / P["u_ctt_half"]) ** 2)
