"""Hydrostatic (weight and buoyancy) forces and moments about the CB (Prestero 2001 sec. 4.1).

The pitch righting moment follows the seed's choice (``pitch_righting``):

* ``"mpb"`` -- eq. 5.23, ``-M_PB z_G W sin(theta)`` (the seed's corrected model, default);
* ``"uncorrected"`` -- eq. 5.21, ``-z_G W sin(theta)``;
* ``"w_plus_b"`` -- eq. 5.22, ``-z_G (W + B) sin(theta)``.
"""

from __future__ import annotations

import sympy as sp

__all__ = ["PITCH_RIGHTING", "hydrostatics_6dof", "hydrostatics_3dof"]

PITCH_RIGHTING = ("mpb", "uncorrected", "w_plus_b")


def _righting_weight(P, pitch_righting: str):
    """The force that multiplies z_G sin(theta) in the pitch equation."""
    return {"mpb": P["M_PB"] * P["W"], "uncorrected": P["W"], "w_plus_b": P["W"] + P["B"]}[pitch_righting]


def hydrostatics_6dof(s, P, pitch_righting: str) -> sp.Matrix:
    """(X, Y, Z, K, M, N)_HS for the CG at (x_G, y_G, z_G) and the CB at the origin."""
    W, B, xg, yg, zg = P["W"], P["B"], P["xg"], P["yg"], P["zg"]
    cf, sf, ct, st = sp.cos(s.phi), sp.sin(s.phi), sp.cos(s.theta), sp.sin(s.theta)
    return sp.Matrix([
        -(W - B) * st,
        (W - B) * ct * sf,
        (W - B) * ct * cf,
        yg * W * ct * cf - zg * W * ct * sf,
        -zg * _righting_weight(P, pitch_righting) * st - xg * W * ct * cf,
        xg * W * ct * sf + yg * W * st,
    ])


def hydrostatics_3dof(s, P, pitch_righting: str) -> sp.Matrix:
    """(X, Z, M)_HS in the vertical plane: seed eqs. 2.8, 2.12 and 2.17 (5.23 with M_PB)."""
    W, B, xg, zg = P["W"], P["B"], P["xg"], P["zg"]
    return sp.Matrix([
        -(W - B) * sp.sin(s.theta),
        (W - B) * sp.cos(s.theta),
        -zg * _righting_weight(P, pitch_righting) * sp.sin(s.theta) - xg * W * sp.cos(s.theta),
    ])
