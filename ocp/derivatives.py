"""The NLP's derivatives from one stage: compiled once, mapped over the horizon.

The constraints and cost of :class:`~auvsym.ocp.problem.DockingProblem` are the stage function mapped over
``N`` stages plus a terminal function; the next stage's variables enter a stage only linearly (the
continuity gaps). So the constraint Jacobian is block banded, the Lagrangian Hessian is block diagonal
(one block per stage, the exact structure FATROP and acados exploit), and the derivatives of one stage
give those of the whole problem. This module builds each stage's gradient, Jacobian and Lagrangian
Hessian as SX functions, compiles them to C once (:func:`auvsym.codegen.compile_functions`, cached by
hash; every scenario number is an input, so one library serves every scenario with the same vehicle,
model and transcription) and assembles IPOPT's ``grad_f``, ``jac_g`` and ``hess_lag`` from mapped calls.

Why: the exact Hessian through the RK4 sub-steps is ~10^5 instructions per interval; evaluated in
CasADi's virtual machine it dominates the solve (OCP_NOTES; here ~7x slower than the compiled code),
while compiling the N-fold unrolled NLP instead takes minutes.
"""

from __future__ import annotations

import inspect
import marshal
from typing import TYPE_CHECKING

import casadi as ca

from auvsym.codegen.build import FAST_BUILD_FLAGS
from auvsym.codegen.derived import compile_derived

if TYPE_CHECKING:
    from .problem import DockingProblem

__all__ = ["stage_derivatives", "compiled_stage_derivatives", "nlp_derivatives", "solver_options",
           "stage_jacobian_rows"]

#: the keys of :func:`stage_derivatives`, in its order
_DERIVATIVES = ("stage_grad", "stage_jac", "stage_hess", "final_grad", "final_jac", "final_hess")


def stage_derivatives(stage: ca.Function, final: ca.Function) -> dict[str, ca.Function]:
    """The SX derivative functions of one stage and of the terminal node.

    Parameters
    ----------
    stage : casadi.Function
        ``(z (stage,), zn (nX+1,), P (nP,)) -> (g (m,), f (1,), ...)`` with ``zn`` entering ``g`` only
        additively, ``g = G zn + h(z, P)`` (the continuity gaps of :mod:`auvsym.ocp.problem`), and ``f``
        independent of ``zn``: the Hessian is then one block in ``z``. Only the first two outputs are
        differentiated.
    final : casadi.Function
        ``(zN (nX+1,), P (nP,)) -> (g (mN,), f (1,))``.

    Returns
    -------
    dict of casadi.Function
        ``stage_grad (z, P) -> (f, df/dz)``, ``stage_jac (z, zn, P) -> (g, dg/d[z; zn])``,
        ``stage_hess (z, P, sigma, lam) -> (triu(d2 L/dz2), dL/dz)`` with ``L = sigma f + lam' g`` (the
        gradient comes with the Hessian at no extra cost) and the same three for the terminal node
        (``final_grad``, ``final_jac``, ``final_hess``, without ``zn``).
    """
    z, zn, P = (ca.SX.sym(stage.name_in(i), stage.sparsity_in(i)) for i in range(3))
    g, f = stage(z, zn, P)[:2]
    g_at_zero = stage(z, ca.DM.zeros(zn.shape), P)[0]  # same Hessian: zn enters g affinely
    zN = ca.SX.sym("zN", final.sparsity_in(0))
    gN, fN = final(zN, P)
    sigma = ca.SX.sym("sigma")
    lam, lamN = ca.SX.sym("lam", g.numel()), ca.SX.sym("lamN", gN.numel())

    def hessian(lagrangian, x):
        H, gradient = ca.hessian(lagrangian, x)
        return [ca.triu(H), gradient]

    return {
        "stage_grad": ca.Function("dock_stage_grad", [z, P], [f, ca.gradient(f, z)], ["z", "P"], ["f", "grad"]),
        "stage_jac": ca.Function("dock_stage_jac", [z, zn, P], [g, ca.jacobian(g, ca.vertcat(z, zn))],
                                 ["z", "zn", "P"], ["g", "jac"]),
        "stage_hess": ca.Function("dock_stage_hess", [z, P, sigma, lam],
                                  hessian(sigma * f + ca.dot(lam, g_at_zero), z),
                                  ["z", "P", "sigma", "lam"], ["hess", "grad"]),
        "final_grad": ca.Function("dock_final_grad", [zN, P], [fN, ca.gradient(fN, zN)], ["zN", "P"], ["f", "grad"]),
        "final_jac": ca.Function("dock_final_jac", [zN, P], [gN, ca.jacobian(gN, zN)], ["zN", "P"], ["g", "jac"]),
        "final_hess": ca.Function("dock_final_hess", [zN, P, sigma, lamN], hessian(sigma * fN + ca.dot(lamN, gN), zN),
                                  ["zN", "P", "sigma", "lam"], ["hess", "grad"]),
    }


def compiled_stage_derivatives(problem: DockingProblem) -> dict[str, ca.Function]:
    """:func:`stage_derivatives` of ``problem``, compiled to C (cached by hash; the CasADi virtual machine
    with a warning when there is no C compiler), built on the first call and kept on the problem, so the
    solvers and the real-time iteration share one build and load.

    Parameters
    ----------
    problem : ocp.problem.DockingProblem
        Supplies the stage and terminal functions.

    Returns
    -------
    dict of casadi.Function
        The keys of :func:`stage_derivatives`, and ``stage`` and ``final`` (the problem's stage and
        terminal functions, compiled).
    """
    def build():
        # a warm run loads the libraries by a hash of the stage functions and of the code deriving them,
        # without differentiating and generating C again (about a second)
        inputs = [problem.stage.serialize(), problem.final.serialize(), _code(stage_derivatives),
                  _code(compiled_stage_derivatives)]
        # the stage and terminal functions themselves too: IPOPT evaluates the objective and the
        # constraints once or twice per iteration, 0.9 s of a 5 s solve in the virtual machine
        loaded = compile_derived(
            inputs, lambda: [*stage_derivatives(problem.stage, problem.final).values(), problem.stage, problem.final],
            FAST_BUILD_FLAGS, description="compiling the docking stage derivatives (cached)")
        return dict(zip((*_DERIVATIVES, "stage", "final"), loaded, strict=True))

    return problem.memo(("compiled_stage_derivatives",), build)


def _code(function) -> str:
    """The source of ``function``, or its bytecode where the source is not installed (part of a cache key)."""
    try:
        return inspect.getsource(function)
    except (OSError, TypeError):
        return marshal.dumps(function.__code__).hex()


def nlp_derivatives(problem: DockingProblem, compiled: bool = True) -> dict[str, ca.Function]:
    """IPOPT's derivative functions of ``problem``'s NLP, assembled from mapped stage derivatives.

    Parameters
    ----------
    problem : ocp.problem.DockingProblem
        Supplies the stage and terminal functions, the layout and the parameters ``P = [c; q]``.
    compiled : bool
        Compile the stage derivatives to C (default; the first build of a model structure takes ~20 s,
        later ones load from the cache; the result is kept on the problem). False evaluates them in
        CasADi's virtual machine.

    Returns
    -------
    dict of casadi.Function
        ``{"grad_f": (x, p) -> (f, grad_f_x), "jac_g": (x, p) -> (g, jac_g_x),
        "hess_lag": (x, p, lam_f, lam_g) -> triu_hess_gamma_x_x}`` (MX, IPOPT's signatures) with ``x``
        the decision vector (``layout.size``) and ``p = [x0; c]``; and FATROP's signatures
        ``"fatrop_grad_f": (x, p) -> grad_f_x`` and ``"fatrop_hess_l": (x, p, lam_f, lam_g) ->
        (grad_gamma_x, hess_gamma_x_x)`` (gradient of the Lagrangian, full Hessian). See
        :func:`solver_options`. Compiled, also ``"nlp_f": (x, p) -> f`` and ``"nlp_g": (x, p) -> g``,
        the NLP's objective and constraints from the compiled stage functions.
    """
    if not compiled:
        return _assemble(problem, stage_derivatives(problem.stage, problem.final))
    return problem.memo(("nlp_derivatives",), lambda: _assemble(problem, compiled_stage_derivatives(problem)))


def stage_jacobian_rows(problem: DockingProblem, J: ca.MX) -> list[ca.MX]:
    """The stages' constraint Jacobians placed in the whole decision vector's columns.

    Parameters
    ----------
    problem : DockingProblem
        Supplies the layout.
    J : casadi.MX, shape (m, N (stage + nX + 1))
        ``stage_jac`` mapped over the horizon: stage ``k``'s block ``dg_k/d[z_k; zn_k]``.

    Returns
    -------
    list of casadi.MX, each shape (m, layout.size)
        Stage ``k``'s rows of the NLP's constraint Jacobian (its block at columns ``k stage`` onward).
    """
    lay = problem.layout
    width = lay.stage + lay.nX + 1
    m = J.size1()
    return [ca.horzcat(ca.MX(m, k * lay.stage), block, ca.MX(m, lay.size - k * lay.stage - width))
            for k, block in enumerate(ca.horzsplit(J, width))]


def _assemble(problem, d: dict[str, ca.Function]) -> dict[str, ca.Function]:
    lay, nx = problem.layout, problem.dyn.nx
    N, S, gap = lay.N, lay.stage, lay.nX + 1
    w, x0, c = ca.MX.sym("w", lay.size), ca.MX.sym("x0", nx), ca.MX.sym("c", problem.dyn.nc)
    p = ca.vertcat(x0, c)
    P = problem.stage_parameters(c)
    Z, ZN, zN = problem.stage_variables(w)

    F, GF = d["stage_grad"].map(N)(Z, P)
    fN, gfN = d["final_grad"](zN, P)
    gradient = ca.vertcat(ca.vec(GF), gfN)
    grad_f = ca.Function("nlp_grad_f", [w, p], [ca.sum2(F) + fN, gradient], ["x", "p"], ["f", "grad_f_x"])

    G, J = d["stage_jac"].map(N)(Z, ZN, P)
    gN, JN = d["final_jac"](zN, P)
    m = G.size1()
    rows = [ca.horzcat(ca.DM.eye(nx), ca.DM(nx, lay.size - nx)), *stage_jacobian_rows(problem, J),
            ca.horzcat(ca.MX(gN.numel(), N * S), JN)]
    jac_g = ca.Function("nlp_jac_g", [w, p], [ca.vertcat(w[:nx] - x0, ca.vec(G), gN), ca.vertcat(*rows)],
                        ["x", "p"], ["g", "jac_g_x"])

    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", nx + m * N + gN.numel())
    lam_init, lam_stages, lam_final = lam_g[:nx], ca.reshape(lam_g[nx:nx + m * N], m, N), lam_g[nx + m * N:]
    H, grad_z = d["stage_hess"].map(N)(Z, P, lam_f, lam_stages)
    HN, grad_N = d["final_hess"](zN, P, lam_f, lam_final)
    upper = ca.diagcat(*ca.horzsplit(H, S), HN)
    hess_lag = ca.Function("nlp_hess_l", [w, p, lam_f, lam_g], [upper], ["x", "p", "lam_f", "lam_g"],
                           ["triu_hess_gamma_x_x"])
    # the Lagrangian's gradient: each stage's own (from its Hessian function), plus what enters linearly:
    # the initial state (coefficient 1 on X_0) and the gaps (coefficient 1 on the next stage's [X; T])
    linear = ca.horzcat(ca.vertcat(lam_init, ca.MX(gap - nx, 1)), lam_stages[:gap, :N - 1])
    linear = ca.vertcat(linear, ca.MX(S - gap, N))
    grad_lagrangian = ca.vertcat(ca.vec(grad_z + linear), grad_N + lam_stages[:gap, N - 1])
    fatrop_hess_l = ca.Function(
        "nlp_hess_l", [w, p, lam_f, lam_g], [grad_lagrangian, upper + upper.T - ca.diag(ca.diag(upper))],
        ["x", "p", "lam_f", "lam_g"], ["grad_gamma_x", "hess_gamma_x_x"])
    fatrop_grad_f = ca.Function("nlp_grad_f", [w, p], [gradient], ["x", "p"], ["grad_f_x"])
    out = {"grad_f": grad_f, "jac_g": jac_g, "hess_lag": hess_lag, "fatrop_grad_f": fatrop_grad_f,
           "fatrop_hess_l": fatrop_hess_l}
    if "stage" in d:  # the compiled stage function: the objective and the constraints, as problem.nlp
        G_stages, F_stages = d["stage"].map(N)(Z, ZN, P)[:2]
        g_final, f_final = d["final"](zN, P)
        out["nlp_f"] = ca.Function("nlp_f", [w, p], [ca.sum2(F_stages) + f_final], ["x", "p"], ["f"])
        out["nlp_g"] = ca.Function("nlp_g", [w, p], [ca.vertcat(w[:nx] - x0, ca.vec(G_stages), g_final)],
                                   ["x", "p"], ["g"])
    return out


def solver_options(derivatives: dict[str, ca.Function], solver: str) -> dict:
    """The nlpsol options that hand :func:`nlp_derivatives` to ``solver``.

    IPOPT takes them as the ``grad_f``, ``jac_g`` and ``hess_lag`` options. FATROP has no such options;
    it finds them in the function cache it would otherwise fill by differentiating the NLP.

    Parameters
    ----------
    derivatives : dict of casadi.Function
        From :func:`nlp_derivatives`.
    solver : {"ipopt", "fatrop"}

    Returns
    -------
    dict
        Options to merge into the solver's.
    """
    # the objective and the constraints go into the solver's function cache, under the names it would
    # give the functions it builds from the NLP (the NLP itself stays the solver's oracle)
    values = {name: derivatives[name] for name in ("nlp_f", "nlp_g") if name in derivatives}
    if solver == "ipopt":
        return {**{name: derivatives[name] for name in ("grad_f", "jac_g", "hess_lag")},
                **({"cache": values} if values else {})}
    if solver == "fatrop":
        return {"cache": {"nlp_grad_f": derivatives["fatrop_grad_f"], "nlp_jac_g": derivatives["jac_g"],
                          "nlp_hess_l": derivatives["fatrop_hess_l"], **values}}
    raise ValueError(f"solver must be 'ipopt' or 'fatrop', not {solver!r}")
