"""Exact symbolic solution of ``A y = b`` that exploits the structural zeros of ``A``.

The mass matrix of a torpedo AUV is sparse: surge, sway and heave couple to each other only through
pitch and yaw, and the locked roll row is the identity. Gaussian elimination on that pattern (diagonal
pivots in a minimum-fill order, no arithmetic on structural zeros) needs a small fraction of the
operations of a dense symbolic QR, and gives the same solution up to round-off.
"""

from __future__ import annotations

import casadi as ca

__all__ = ["solve_structured"]


def solve_structured(A: ca.SX, b: ca.SX) -> ca.SX:
    """Solve ``A y = b`` symbolically by sparse Gaussian elimination with diagonal pivots.

    Pivots are taken on the diagonal in Markowitz (minimum fill) order. This needs nonzero pivots,
    which holds for any matrix whose symmetric part is positive definite, as for a rigid-body plus
    added-mass matrix (Golub and Van Loan, sec. 4.2; the growth factor is bounded there too). If a
    diagonal entry is structurally zero when its turn comes, CasADi's general ``solve`` is used.

    Parameters
    ----------
    A : casadi.SX, shape (n, n)
    b : casadi.SX, shape (n, 1)

    Returns
    -------
    casadi.SX, shape (n, 1)
    """
    n = A.shape[0]
    if A.shape != (n, n) or b.shape != (n, 1):
        raise ValueError(f"solve_structured needs A (n, n) and b (n, 1), got {A.shape} and {b.shape}")
    rows, cols = A.sparsity().get_triplet()
    a = {(i, j): A[i, j] for i, j in zip(rows, cols, strict=True)}
    rhs = [b[i] for i in range(n)]
    remaining = set(range(n))
    order = []
    inverse = {}
    while remaining:
        def markowitz(k):
            in_row = sum(1 for j in remaining if (k, j) in a) - 1
            in_col = sum(1 for i in remaining if (i, k) in a) - 1
            return in_row * in_col, k

        candidates = [k for k in remaining if (k, k) in a]
        if not candidates:
            return ca.solve(A, b)
        k = min(candidates, key=markowitz)
        # Multiplying by the reciprocal pivot (a sub-expression of the parameters alone when A is
        # constant) lets generated code hoist the divisions out of a time-stepping loop.
        inverse[k] = 1 / a[k, k]
        remaining.remove(k)
        order.append(k)
        for i in [i for i in remaining if (i, k) in a]:
            factor = a.pop((i, k)) * inverse[k]
            for j in [j for j in remaining if (k, j) in a]:
                a[i, j] = a[i, j] - factor * a[k, j] if (i, j) in a else -factor * a[k, j]
            rhs[i] = rhs[i] - factor * rhs[k]
    y = [None] * n
    for k in reversed(order):
        value = rhs[k]
        for j in order[order.index(k) + 1:]:
            if (k, j) in a:
                value = value - a[k, j] * y[j]
        y[k] = value * inverse[k]
    return ca.vertcat(*y)
