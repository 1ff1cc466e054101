"""The real-time iteration: its HPIPM QP is the same QP a general solver finds, a step from the plan
corrects a measured offset to first order, and the real-time MPC docks through a current."""

import casadi as ca
import numpy as np
import pytest

from auvsym import ocp
from auvsym.ocp import mpc, verify
from auvsym.ocp.realtime import RealTimeIteration


@pytest.fixture(scope="module")
def planned():
    scenario = ocp.load_scenario("vertical_plane").with_changes(discretisation={"intervals": 30})
    problem = ocp.DockingProblem(scenario)
    return problem, ocp.Solver(problem).solve(), RealTimeIteration(problem)


def _offset_start(problem, solution, dz=0.05):
    x0 = solution.X[0, :problem.dyn.nx].copy()
    x0[problem.index("z")] += dz
    return x0, solution.X[0, problem.dyn.nx:]


def test_hpipm_solves_the_same_qp_as_a_general_sparse_solver(planned):
    problem, solution, rti = planned
    x0, a0 = _offset_start(problem, solution)
    data = dict(zip(("g", "a", "lba", "uba", "lbx", "ubx"),
                    rti._data(solution.w, solution.w, x0, a0, solution.current, solution.T), strict=True))
    structured = rti._qp(h=rti._hessian, **data)
    general = ca.conic("reference", "qrqp", {"h": rti._hessian.sparsity(), "a": data["a"].sparsity()},
                       {"print_iter": False, "print_header": False, "print_info": False})(h=rti._hessian, **data)
    # HPIPM runs in its "speed_abs" mode (absolute tolerances): agreement to a small fraction of the step
    step = np.array(general["x"]).ravel()
    assert np.max(np.abs(np.array(structured["x"]).ravel() - step)) < 5e-3 * np.max(np.abs(step))
    assert float(structured["cost"]) == pytest.approx(float(general["cost"]), rel=1e-3)


def test_a_step_from_the_plan_is_zero_without_offset_and_corrects_one(planned):
    problem, solution, rti = planned
    nx = problem.dyn.nx
    unchanged = rti.step(solution.w, solution.w, solution.X[0, :nx], solution.X[0, nx:], solution.current, solution.T)
    x0, a0 = _offset_start(problem, solution)
    step = rti.step(solution.w, solution.w, x0, a0, solution.current, solution.T)
    assert unchanged.success and step.success
    assert unchanged.step < 0.01 * step.step  # zero up to the QP's interior-point tolerance
    X, T, _, _ = problem.layout.split(step.w)
    assert np.allclose(X[0, :nx], x0, atol=1e-8) and np.allclose(X[0, nx:], a0, atol=1e-8)
    assert T == pytest.approx(solution.T, abs=1e-8)
    # Newton-type step: the nonlinear dynamics gaps left after it are second order in the offset
    half = rti.step(solution.w, solution.w, *_offset_start(problem, solution, 0.025), solution.current, solution.T)
    gaps, gaps_half = (float(rti._max_gap(s.w, solution.current)) for s in (step, half))
    assert gaps < 0.01 and gaps_half < gaps / 3
    _, _, vertical, _, pitch = problem.dock_frame(X[-1])
    assert abs(vertical) <= problem.scenario.terminal["vertical_tol"] + 1e-4


def test_real_time_mpc_docks_through_an_unplanned_current(planned):
    problem, solution, _ = planned
    # 3DOF: (north, down); a current along the axis pushes the vehicle in too fast for the plan's TVLQR
    plant = verify.make_truth(problem, current=np.array([0.1, 0.0]))
    tvlqr = verify.track_tvlqr(problem, solution, plant)
    outcome, times, iterations, resolved = mpc.run_mpc(problem, solution, plant, period=2.0, real_time=True)
    assert not tvlqr.captured and outcome.reached and outcome.captured and outcome.path.clearance >= 0
    # the QP keeps the remaining time fixed, so this current sends some samples to the full re-solve
    assert not all(resolved) and all(i > 0 for i, r in zip(iterations, resolved, strict=True) if not r)


def test_collocation_is_refused_with_a_reason():
    scenario = ocp.load_scenario("vertical_plane").with_changes(discretisation={"intervals": 10})
    with pytest.raises(ValueError, match="shooting"):
        RealTimeIteration(ocp.DockingProblem(scenario, transcription="collocation"))


def test_the_real_time_mpc_may_replan_on_a_coarser_grid_than_the_plan(planned):
    problem, solution, _ = planned  # N = 30
    coarse = ocp.DockingProblem(problem.scenario, intervals=20)
    plant = verify.make_truth(problem, current=np.array([-0.1, 0.0]))  # against the axis: slows the approach
    outcome, times, _, resolved = mpc.run_mpc(problem, solution, plant, period=2.0, real_time=True,
                                                 mpc_problem=coarse)
    # captured (hull rule) while re-planning in the current it estimated, not the true one
    assert outcome.reached and outcome.captured and outcome.path.clearance >= 0
    assert abs(outcome.vertical) < problem.scenario.funnel["mouth_radius"] - problem.geometry.radius
    assert np.allclose(outcome.current_estimates[-1], [-0.1, 0.0], atol=0.02)
    assert sum(resolved) <= len(resolved) // 4  # mostly real-time iterations, few fallbacks
    moved = ocp.DockingProblem(problem.scenario.with_changes(dock={"depth": 12.0}), intervals=20)
    with pytest.raises(ValueError, match="same vehicle model and dock"):
        mpc.run_mpc(problem, solution, plant, real_time=True, mpc_problem=moved)


def test_the_preparation_and_feedback_phases_give_the_iterate_of_one_combined_qp(planned):
    problem, solution, rti = planned
    nx = problem.dyn.nx
    prepared = rti.prepare(solution.w, solution.w, solution.current)  # before the measurement
    for dz in (0.05, -0.03):  # one preparation serves any measurement
        x0, a0 = _offset_start(problem, solution, dz)
        split = rti.feedback(prepared, x0, a0, solution.T)
        # the iteration as one QP, its data built with the measurement in it
        data = dict(zip(("g", "a", "lba", "uba", "lbx", "ubx"),
                        rti._data(solution.w, solution.w, x0, a0, solution.current, solution.T), strict=True))
        combined = solution.w + np.array(rti._qp(h=rti._hessian, **data)["x"]).ravel()
        np.testing.assert_allclose(split.w, combined, rtol=0, atol=1e-12)
        assert split.success and split.step > 0
        np.testing.assert_allclose(split.w[:nx], x0, atol=1e-8)
        assert split.preparation_time == prepared.time and split.feedback_time > 0
        assert split.time >= split.preparation_time + split.feedback_time
    np.testing.assert_array_equal(rti.step(solution.w, solution.w, x0, a0, solution.current, solution.T).w, split.w)
    medians = rti.phase_medians()
    assert medians["iterations"] == len(rti.phase_times) >= 3 and medians["feedback"] > 0
