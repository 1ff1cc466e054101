"""The sensitivity of a docking optimum to its start and current agrees with re-solved neighbours."""

import numpy as np
import pytest

from auvsym import ocp
from auvsym.ocp.parametric import optimum_sensitivity

TIGHT = {"ipopt.tol": 1e-11, "ipopt.acceptable_tol": 1e-11, "ipopt.max_iter": 300}


@pytest.fixture(scope="module")
def optimum():
    """The 3DOF descend-and-dock scenario on 30 intervals, solved tightly."""
    problem = ocp.DockingProblem(ocp.load_scenario("vertical_plane"), intervals=30)
    solver = ocp.Solver(problem, options=TIGHT)
    return problem, solver, solver.solve()


@pytest.mark.parametrize("name, step", [("z", 1e-3), ("u", 1e-4), ("theta", 1e-4)])
def test_sensitivity_to_the_start_matches_central_differences_of_re_solved_optima(optimum, name, step):
    problem, solver, base = optimum
    S = optimum_sensitivity(problem, base)
    assert S.shape == (problem.layout.size, problem.dyn.nx + problem.dyn.nc)
    j = problem.index(name)
    x0 = base.X[0, :problem.dyn.nx]
    ends = []
    for sign in (1.0, -1.0):
        moved = x0.copy()
        moved[j] += sign * step
        ends.append(solver.solve(base, x0=moved).w)
    difference = (ends[0] - ends[1]) / (2 * step)
    assert np.linalg.norm(S[:, j] - difference) <= 2e-3 * np.linalg.norm(difference)
    np.testing.assert_allclose(S[:problem.dyn.nx, j], np.eye(problem.dyn.nx)[j], atol=1e-6)  # the start itself


def test_sensitivity_to_the_current_matches_central_differences(optimum):
    problem, solver, base = optimum
    S = optimum_sensitivity(problem, base)
    j = problem.dyn.nx  # the first current component (north, along the dock axis)
    ends = []
    for sign in (1.0, -1.0):
        current = base.current.copy()
        current[0] += sign * 1e-4
        ends.append(solver.solve(base, current=current).w)
    difference = (ends[0] - ends[1]) / 2e-4
    assert np.linalg.norm(S[:, j] - difference) <= 2e-3 * np.linalg.norm(difference)


def test_a_failed_solve_has_no_sensitivity(optimum):
    problem, _, base = optimum
    failed = ocp.Solution(**{**base.__dict__, "success": False, "status": "Maximum_Iterations_Exceeded"})
    with pytest.raises(ValueError, match="converged solution"):
        optimum_sensitivity(problem, failed)
