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
    problem, solution, _ = planned
    rti = RealTimeIteration(problem)  # the plain feedback (the default): one HPIPM solve, as the combined QP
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


def _qp_data(rti, solution, x0, a0):
    return dict(zip(("g", "a", "lba", "uba", "lbx", "ubx"),
                    rti._data(solution.w, solution.w, x0, a0, solution.current, solution.T), strict=True))


def _assert_kkt(rti, data, dw, tolerance=1e-8):
    """``dw`` satisfies the QP's optimality conditions: stationarity with multipliers of the right signs on
    active constraints only (least squares on the active set), feasibility to ``tolerance``."""
    A, h = np.array(ca.densify(data["a"])), np.array(ca.diag(rti._hessian)).ravel()
    g, lba, uba, lbx, ubx = (np.array(data[k]).ravel() for k in ("g", "lba", "uba", "lbx", "ubx"))
    ax = A @ dw
    assert max(np.max(lba - ax), np.max(ax - uba), np.max(lbx - dw), np.max(dw - ubx)) < tolerance
    low_a, up_a = np.abs(ax - lba) < 1e-7, np.abs(uba - ax) < 1e-7
    low_x, up_x = np.abs(dw - lbx) < 1e-7, np.abs(ubx - dw) < 1e-7
    active_a, active_x = np.flatnonzero(low_a | up_a), np.flatnonzero(low_x | up_x)
    C = np.hstack([A.T[:, active_a], np.eye(len(dw))[:, active_x]])
    lam, *_ = np.linalg.lstsq(C, -(h * dw + g), rcond=None)
    assert np.max(np.abs(C @ lam + h * dw + g)) < 1e-7  # stationary on the active constraints
    lam_a, lam_x = lam[:len(active_a)], lam[len(active_a):]
    # CasADi's signs: non-positive at a lower bound, non-negative at an upper (equalities either)
    for value, low, up in ((lam_a, low_a[active_a], up_a[active_a]), (lam_x, low_x[active_x], up_x[active_x])):
        assert np.all(value[low & ~up] < 1e-6) and np.all(value[up & ~low] > -1e-6)


def test_the_active_set_feedback_is_the_exact_solution_of_the_qp_hpipm_solves(planned):
    problem, solution, _ = planned
    rti, plain = RealTimeIteration(problem, predictor=True), RealTimeIteration(problem)
    predicted = []
    for dz in (0.05, 0.05, 0.04, -0.03):  # the first sample has no active set to start from; then warm
        x0, a0 = _offset_start(problem, solution, dz)
        step = rti.feedback(rti.prepare(solution.w, solution.w, solution.current), x0, a0, solution.T)
        reference = plain.step(solution.w, solution.w, x0, a0, solution.current, solution.T)
        data = _qp_data(rti, solution, x0, a0)
        exact = ca.conic("exact", "qrqp", {"h": rti._hessian.sparsity(), "a": data["a"].sparsity()},
                         {"print_iter": False, "print_header": False, "print_info": False})(h=rti._hessian, **data)
        exact = solution.w + np.array(exact["x"]).ravel()
        # the active-set solution is the QP's solution to the check's 1e-8 (qrqp's, an active-set method
        # too, with its own tolerances), and HPIPM's to its interior-point tolerance (as in the first test)
        assert np.max(np.abs(step.w - exact)) < 1e-5 * step.step
        assert np.max(np.abs(step.w - reference.w)) < 5e-3 * step.step
        _assert_kkt(rti, data, step.w - solution.w)
        assert step.success and step.qp_iterations > 0
        predicted.append(step.predicted)
    assert predicted[1:] == [True] * 3  # once warm, no HPIPM in the feedback
    medians = rti.phase_medians()
    assert medians["fallbacks"] == rti.fallbacks == predicted.count(False)


def test_the_feedback_falls_back_to_hpipm_when_the_active_set_changes_too_much(planned, monkeypatch):
    problem, solution, _ = planned
    from auvsym.ocp import realtime

    rti, plain = RealTimeIteration(problem, predictor=True), RealTimeIteration(problem)
    nx = problem.dyn.nx
    x0, a0 = _offset_start(problem, solution, 0.05)
    rti.feedback(rti.prepare(solution.w, solution.w, solution.current), x0, a0, solution.T)  # warm up
    same = rti.feedback(rti.prepare(solution.w, solution.w, solution.current), x0, a0, solution.T)
    assert same.predicted and same.status == "tangential predictor"  # the same active set: one back-substitution
    # a measurement the prepared active set does not fit, with the feedback allowed one set only: HPIPM answers
    monkeypatch.setattr(realtime, "_FEEDBACK_STEPS", 1)
    before = rti.fallbacks
    far = solution.X[0, :nx].copy()
    far[problem.index("z")] -= 0.3
    prepared = rti.prepare(solution.w, solution.w, solution.current)
    step = rti.feedback(prepared, far, a0, solution.T)
    assert not step.predicted and rti.fallbacks == before + 1
    np.testing.assert_allclose(step.w, plain.step(solution.w, solution.w, far, a0, solution.current, solution.T).w,
                               rtol=0, atol=1e-12)
    # and the next preparation starts from the fallback's active set, made exact: the same measurement is
    # answered without HPIPM again
    monkeypatch.setattr(realtime, "_FEEDBACK_STEPS", 8)
    again = rti.feedback(rti.prepare(solution.w, solution.w, solution.current), far, a0, solution.T)
    assert again.predicted and rti.fallbacks == before + 1


def test_bound_updates_of_a_factorisation_give_the_new_active_sets_own_solution(planned):
    problem, solution, rti = planned
    x0, a0 = _offset_start(problem, solution, 0.05)
    data = _qp_data(rti, solution, x0, a0)
    qp = [np.array(data[k]).ravel() for k in ("g", "lba", "uba", "lbx", "ubx")]
    a_nz, kkt = np.array(data["a"].nonzeros()), rti._kkt
    result = kkt.active_set_solve(a_nz, *qp, kkt.sanitised(
        ocp.active_set.ActiveSet(np.zeros(kkt.m, np.int8), np.zeros(kkt.n, np.int8)), *qp[1:]))
    assert result.solution is not None and result.solution.optimal
    active = result.active
    bound = np.flatnonzero((active.bounds != 0) & (qp[3] < qp[4]))
    assert bound.size >= 2  # the plan's actuators rest on their limits
    freed = ocp.active_set.ActiveSet(active.rows, active.bounds.copy())
    freed.bounds[bound[:2]] = 0
    # the same set solved from the other's factorisation (two updates) and from its own
    updated = kkt.solve(result.factor, *qp, active=freed)
    own = kkt.solve(kkt.factorise(a_nz, freed), *qp)
    np.testing.assert_allclose(updated.x, own.x, rtol=0, atol=1e-9)
    np.testing.assert_allclose(updated.lam_x, own.lam_x, rtol=0, atol=1e-7)
    assert not updated.optimal  # freeing an active bound of the optimum violates it


def test_the_active_set_paths_qp_data_are_casadis_numbers(planned):
    problem, solution, _ = planned
    rti = RealTimeIteration(problem, predictor=True)
    nx, nX = problem.dyn.nx, problem.layout.nX
    w = solution.w
    inputs = (w, 1.01 * w, w[:nx], w[nx:nX], solution.current, w[nX])  # a reference off the iterate: g != 0
    fast, assembled = rti._buffered_data(inputs), rti._converted_data(inputs)  # numpy gathers / CasADi's assembly
    for key in ("g", "a_nz", "lba", "uba", "lbx", "ubx"):
        np.testing.assert_array_equal(fast[key], assembled[key])
    assert np.count_nonzero(fast["g"]) and np.all(np.isfinite(fast["a_nz"]))
