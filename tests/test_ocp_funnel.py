"""The two funnel constraints (the conservative keep-out region beside the funnel, and the wall alone,
which lets a vehicle pass beside the funnel and come back through its mouth), the continuation in the
current, and a tube (half-angle 0) that keeps the whole hull inside it."""

import math

import numpy as np
import pytest

from auvsym import ocp


@pytest.fixture(scope="module")
def scenario():
    return ocp.load_scenario("default")


def test_the_two_forms_inside_and_beside_the_funnel(scenario):
    keep_out = ocp.DockingProblem(scenario, intervals=10)
    wall = ocp.DockingProblem(scenario, intervals=10, funnel="wall")
    fun, g = scenario.funnel, keep_out.geometry
    radius = fun["mouth_radius"] + 5.0 * math.tan(fun["half_angle"])  # 5 m before the dock plane
    offset = (g.radius + g.margin) / math.cos(fun["half_angle"])  # the hull's radius, radially
    # inside the cone: both allow; beside the funnel, clear of the wall: only the wall form allows; in the
    # wall's band (or closer to it than the hull's radius): neither
    cases = ((0.5 * radius, (True, True)), (radius + 3.0, (False, True)), (radius + 0.3, (False, False)),
             (radius - 0.5 * offset, (False, False)))
    for lateral, allowed in cases:
        got = tuple(bool(p.funnel_clearance(-5.0, lateral, 0.0) >= 0) for p in (keep_out, wall))
        assert got == allowed, lateral
    # the wall form's value by hand: (r - f_in)(r - f_out) with f_in = R - rho', f_out = R + 1 m + rho'
    r = math.sqrt((radius + 0.3) ** 2 + 1e-6)
    expected = (r - (radius - offset)) * (r - (radius + 1.0 + offset))
    assert wall.funnel_clearance(-5.0, radius + 0.3, 0.0) == pytest.approx(expected, rel=1e-9)
    # the wall ends with the funnel: a point in the band's continuation 1 m beyond the funnel is allowed
    beyond = fun["mouth_radius"] + (fun["length"] + 1.0) * math.tan(fun["half_angle"]) + 0.5
    assert wall.funnel_clearance(-(fun["length"] + 1.0), beyond, 0.0) > 0


def test_unknown_funnel_form_is_a_clear_error(scenario):
    with pytest.raises(ValueError, match="funnel must be one of keep-out, wall"):
        ocp.DockingProblem(scenario, funnel="cone")


@pytest.mark.slow
def test_continuation_in_the_current(scenario):
    """D5 seed-0 case 193 (20.5 m out at a 52 deg bearing, 1.94 m/s): its 0.2 m/s current across the axis is
    beyond what the tunnel thrusters can hold at the dock (refused before solving). The continuation
    itself, on the vertical plane: still water, then growing fractions of a current into the dock."""
    from auvsym.ocp.feasibility import physical_limits
    from auvsym.ocp.study import CONTINUATION, case_conditions, sample_cases, solve_by_current_continuation

    wide = ocp.DockingProblem(scenario, intervals=75, funnel="wall")
    x0, current = case_conditions(wide, sample_cases(scenario, 200, 0)[193])
    assert np.linalg.norm(current) == pytest.approx(0.2)
    assert "too strong to hold the vehicle on the axis" in physical_limits(wide, current)[0]
    problem = ocp.DockingProblem(ocp.load_scenario("vertical_plane"), funnel="wall")
    seen = []
    solver = ocp.Solver(problem)
    solve = solver.solve
    solver.solve = lambda guess, **kw: seen.append(kw["current"][0]) or solve(guess, **kw)
    solution, spent = solve_by_current_continuation(solver, problem.initial_state(), np.array([0.15, 0.0]))
    assert seen == pytest.approx([0.15 * f for f in CONTINUATION])
    assert solution.success and np.allclose(solution.current, [0.15, 0.0]) and spent > 0
    along = problem.dock_frame(solution.X)[0]
    assert along[-1] == pytest.approx(0.0, abs=1e-6) and solution.max_violation < 1e-6


@pytest.mark.slow
def test_a_tube_keeps_the_whole_hull_inside_it():
    """Issue 13: with half_angle_deg = 0 (a 0.25 m tube) the plan ran 0.8-1.1 m off the axis inside the tube."""
    from auvsym.ocp.plan import plan
    from auvsym.ocp.verify import plan_report

    tube = ocp.load_scenario("vertical_plane").with_changes(funnel={"half_angle": 0.0, "length": 6.0})
    result = plan(tube)
    assert result.verdict == "solved", result.message()
    problem, solution = result.problem, result.solution
    report = plan_report(problem, solution)
    assert report.clearance >= 0  # the whole path, between the nodes too
    along, _, vertical, _, pitch = problem.dock_frame(solution.X)
    g = problem.geometry
    inside = -along <= tube.funnel["length"]
    # every hull point of every node inside the tube's length, by hand: |vertical - s sin(theta)| <= r_m - rho
    for s in g.stations:
        depth = vertical - s * np.sin(pitch)
        d = -(along + s * np.cos(pitch))
        within = inside & (d <= tube.funnel["length"])
        assert np.all(np.abs(depth[within]) <= tube.funnel["mouth_radius"] - g.radius + 1e-6)
