"""The docking NLP's derivatives assembled from compiled stage derivatives equal CasADi's own
differentiation of the whole NLP, and give IPOPT the same iterates."""

import casadi as ca
import numpy as np
import pytest

from auvsym import ocp
from auvsym.codegen import compile_functions
from auvsym.codegen.build import FAST_BUILD_FLAGS, generate_c
from auvsym.codegen.cache import cache_key, is_cached
from auvsym.ocp.derivatives import nlp_derivatives, solver_options
from auvsym.ocp.guess import autopilot_guess


@pytest.fixture(scope="module", params=["shooting", "collocation"])
def problem(request):
    scenario = ocp.load_scenario("vertical_plane").with_changes(discretisation={"intervals": 30})
    return ocp.DockingProblem(scenario, transcription=request.param)


def _reference(problem):
    """CasADi's AD of the N-fold NLP: gradient, constraint Jacobian and upper-triangular Lagrangian Hessian."""
    nlp = problem.nlp
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", problem.lbg.size)
    lagrangian = lam_f * nlp["f"] + ca.dot(lam_g, nlp["g"])
    return ca.Function("reference", [nlp["x"], nlp["p"], lam_f, lam_g],
                       [nlp["f"], ca.gradient(nlp["f"], nlp["x"]), nlp["g"], ca.jacobian(nlp["g"], nlp["x"]),
                        ca.triu(ca.hessian(lagrangian, nlp["x"])[0])])


@pytest.mark.parametrize("compiled", [True, False])
def test_assembled_derivatives_equal_casadi_differentiation_of_the_whole_nlp(problem, compiled):
    rng = np.random.default_rng(1)
    w = autopilot_guess(problem) + 0.01 * rng.standard_normal(problem.layout.size)
    p = problem.parameters()
    lam_f, lam_g = 0.7, rng.standard_normal(problem.lbg.size)
    f0, grad0, g0, jac0, hess0 = _reference(problem)(w, p, lam_f, lam_g)
    d = nlp_derivatives(problem, compiled=compiled)
    f, grad = d["grad_f"](w, p)
    g, jac = d["jac_g"](w, p)
    hess = d["hess_lag"](w, p, lam_f, lam_g)
    assert float(f) == pytest.approx(float(f0), rel=1e-12)
    for mine, theirs in ((grad, grad0), (g, g0), (jac, jac0), (hess, hess0)):
        mine, theirs = ca.DM(mine), ca.DM(theirs)
        assert mine.shape == theirs.shape
        scale = max(1.0, float(ca.mmax(ca.fabs(theirs))))
        assert float(ca.mmax(ca.fabs(mine - theirs))) <= 1e-10 * scale
    # the block structure loses no structural nonzero and adds none
    assert jac.sparsity() == ca.DM(jac0).sparsity()
    assert hess.sparsity() == ca.DM(hess0).sparsity()
    if compiled:  # the objective and constraints the solvers evaluate, from the compiled stage functions
        assert set(solver_options(d, "ipopt")["cache"]) == {"nlp_f", "nlp_g"}
        assert float(d["nlp_f"](w, p)) == pytest.approx(float(f0), rel=1e-13)
        np.testing.assert_allclose(np.array(d["nlp_g"](w, p)).ravel(), np.array(g0).ravel(), rtol=1e-13, atol=1e-13)
    else:
        assert "nlp_f" not in d and "nlp_g" not in d


@pytest.mark.parametrize("solver", ["ipopt", "fatrop"])
def test_compiled_and_casadi_derivatives_give_the_same_solve(problem, solver):
    guess = autopilot_guess(problem)
    fast = ocp.Solver(problem, solver).solve(guess)
    slow = ocp.Solver(problem, solver, derivatives="casadi").solve(guess)
    assert fast.success and slow.success
    assert fast.iterations == slow.iterations
    assert fast.cost == pytest.approx(slow.cost, rel=1e-9)
    assert np.max(np.abs(fast.w - slow.w)) < 1e-6


def test_unknown_derivative_source_is_a_clear_error(problem):
    with pytest.raises(ValueError, match="derivatives must be 'compiled' or 'casadi'"):
        ocp.Solver(problem, derivatives="finite differences")


def test_compile_functions_keeps_order_and_caches_with_its_flags():
    x = ca.SX.sym("x", 2)
    functions = [ca.Function(f"order_{i}", [x], [x * (i + 1) + ca.sin(x)]) for i in range(3)]
    compiled = compile_functions(functions, FAST_BUILD_FLAGS)
    for original, loaded in zip(functions, compiled, strict=True):
        assert loaded.name() == original.name()
        assert np.allclose(np.array(loaded([0.3, -1.2])), np.array(original([0.3, -1.2])), rtol=0, atol=1e-15)
    source = generate_c(functions[0])
    assert is_cached(source, FAST_BUILD_FLAGS)
    assert cache_key(source, FAST_BUILD_FLAGS) != cache_key(source)
