"""How a docking optimum moves with its start and current: its parametric sensitivity ``dw*/dp``.

At a local optimum ``w*(p)`` of the docking NLP (``min f(w, p)`` s.t. ``lbg <= g(w, p) <= ubg``,
``lbx <= w <= ubx``, with ``p = [x0; c]`` the start state and the current), with its active set fixed, the
implicit function theorem on the KKT conditions gives the first-order change of the optimum (Fiacco 1976;
the tangential predictor of the real-time iteration, Diehl 2001; the sensitivity step of advanced-step
NMPC, Zavala & Biegler 2009):

    [ H_FF   J_AF^T ] [ dw_F / dp   ]     [ d(grad_w L)_F / dp ]
    [ J_AF   0      ] [ dlam_A / dp ] = - [ dg_A / dp          ]

with ``L = f + lam^T g`` (CasADi's sign convention), ``H`` its Hessian in ``w``, ``A`` the equality rows and
the inequality rows whose multiplier exceeds :data:`ACTIVE_TOL`, and ``F`` the variables whose bound
multiplier does not (the others stay at their bound). The plan library (:mod:`auvsym.ocp.library`) stores
``dw*/dp`` with every plan, so that a new request starts from ``w*_i + dw*/dp (p - p_i)`` instead of a plan
merely shifted onto its start.

The Hessian and the constraint Jacobian come from the compiled NLP derivatives
(:func:`auvsym.ocp.derivatives.nlp_derivatives`); the derivatives in ``p`` (the initial-state rows and the
current in the dynamics) from CasADi's differentiation of the NLP, in its virtual machine (0.1 s at N = 100).
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .derivatives import nlp_derivatives
from .problem import DockingProblem
from .solve import Solution

__all__ = ["ACTIVE_TOL", "optimum_sensitivity"]

#: A constraint (or bound) whose multiplier is larger than this in magnitude is held active. Measured on the
#: default scenario at N = 100 (5 new starts, 1 m to 3 m, 5-10 deg or 0.2 m/s off): holding only these (6
#: constraints) predicts the re-solved optimum 3-13x better than the shifted plan; 1e-4 (25 constraints)
#: predicted 1-7x worse than 1e-3, and 1e-6 (228, most of them barely active at IPOPT's tolerance) worse
#: than the shift on two of the five.
ACTIVE_TOL = 1e-3
#: Regularisation of the KKT matrix: the active rows are not always independent (a rate at its bound and
#: the constraint it enters), and a singular factorisation must not end a library build.
_REGULARISATION = 1e-8


def _parameter_derivatives(problem: DockingProblem) -> ca.Function:
    """``(w, p, lam_g) -> (dg/dp, d(grad_w L)/dp)`` of the NLP, built once per problem."""
    def build():
        nlp = problem.nlp
        w, p, g = nlp["x"], nlp["p"], nlp["g"]
        lam = ca.MX.sym("lam_g", g.numel())
        gradient = ca.gradient(nlp["f"] + ca.dot(lam, g), w)
        return ca.Function("dock_parameter_derivatives", [w, p, lam], [ca.jacobian(g, p), ca.jacobian(gradient, p)])

    return problem.memo(("parameter_derivatives",), build)


def _sparse(matrix: ca.DM) -> sp.csc_matrix:
    rows, cols = matrix.sparsity().get_triplet()
    return sp.csc_matrix((np.array(matrix.nonzeros()), (rows, cols)), shape=matrix.shape)


def optimum_sensitivity(problem: DockingProblem, solution: Solution, active_tol: float = ACTIVE_TOL) -> np.ndarray:
    """``dw*/dp`` at a converged optimum (module docstring).

    Parameters
    ----------
    problem : DockingProblem
        The problem ``solution`` solves.
    solution : Solution
        A converged solution, with its multipliers (``lam_g``, ``lam_x``) and its current.
    active_tol : float
        Multiplier magnitude above which a constraint or bound is held active.

    Returns
    -------
    numpy.ndarray, shape (layout.size, nx + nc)
        Column ``j``: the change of the optimal decision vector per unit change of parameter ``j`` of
        ``p = [x0; c]`` (reduced start state [m/s, rad/s, m, rad], NED current [m/s]); rows of variables at
        an active bound are zero.

    Raises
    ------
    ValueError
        ``solution`` is not a converged solution of ``problem``.
    """
    if not solution.success or solution.w.size != problem.layout.size:
        raise ValueError(f"the sensitivity needs a converged solution of this problem (got {solution.status!r}, "
                         f"{solution.w.size} variables for {problem.layout.size})")
    nx = problem.dyn.nx
    p = problem.parameters(solution.w[:nx], solution.current)
    derivatives = nlp_derivatives(problem)
    upper = _sparse(ca.DM(derivatives["hess_lag"](solution.w, p, 1.0, solution.lam_g)))
    H = upper + sp.triu(upper, 1).T
    J = _sparse(ca.DM(derivatives["jac_g"](solution.w, p)[1]))
    G_p, L_p = (_sparse(ca.DM(m)) for m in _parameter_derivatives(problem)(solution.w, p, solution.lam_g))
    active = (problem.lbg == problem.ubg) | (np.abs(solution.lam_g) > active_tol)
    free = np.abs(solution.lam_x) <= active_tol
    H_F, J_AF = H[free][:, free], J[active][:, free]
    n, m = H_F.shape[0], J_AF.shape[0]
    K = sp.bmat([[H_F + _REGULARISATION * sp.eye(n), J_AF.T], [J_AF, -_REGULARISATION * sp.eye(m)]], format="csc")
    rhs = -sp.vstack([L_p[free], G_p[active]]).toarray()
    step = spla.splu(K).solve(rhs)
    sensitivity = np.zeros((problem.layout.size, p.size))
    sensitivity[free] = step[:n]
    return sensitivity
