"""The docking initial guess: turn-straight-turn paths, the vehicle's steady turn, a guess without
dynamics defects, and a close steep-bearing start (where a line-of-sight guess circled the dock)
solved from it."""

import math

import numpy as np
import pytest

from auvsym import ocp
from auvsym.ocp import guess, study
from auvsym.ocp.dubins import csc_paths, shortest_csc_path


@pytest.fixture(scope="module")
def problem():
    return ocp.DockingProblem(ocp.load_scenario("default"), intervals=100)


def _close_steep_case(problem):
    """23 m from the dock, 55 deg off its axis to starboard, heading 40 deg towards the axis, in a 0.2 m/s
    current out of the dock (across it no plan could hold the axis at the dock: test_ocp_diagnosis)."""
    case = {"range": 23.0, "bearing": math.radians(55.0), "heading": math.radians(-40.0), "depth_offset": 2.0,
            "speed": 1.5, "current_direction": math.radians(180.0)}
    return study.case_conditions(problem, case)


def test_csc_paths_end_on_the_goal_pose_with_their_length():
    rng = np.random.default_rng(3)
    for _ in range(200):
        start, goal = rng.uniform([-30, -30, -4], [30, 30, 4], size=(2, 3))
        r1, r2 = rng.uniform(0.5, 8.0, size=2)
        paths = csc_paths(start, goal, r1, r2)
        assert paths  # the outer tangents of two circles always exist unless one holds the other
        for path in paths:
            s, x, y, course = path.sample(0.05)
            assert (x[-1], y[-1]) == pytest.approx(tuple(goal[:2]), abs=1e-9)
            assert math.remainder(course[-1] - goal[2], 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
            assert s[-1] == pytest.approx(path.length)
            # the samples lie on the path: chords add up to the length (to the chord error of the arcs)
            assert np.sum(np.hypot(np.diff(x), np.diff(y))) == pytest.approx(path.length, rel=1e-3)
            # and each chord points along the mean course of its ends (the course is the path's tangent)
            chord = np.arctan2(np.diff(y), np.diff(x))
            assert np.max(np.abs(np.remainder(chord - 0.5 * (course[1:] + course[:-1]) + np.pi, 2 * np.pi) - np.pi)) \
                < 1e-6


def test_csc_hand_computed_paths():
    straight = shortest_csc_path((0.0, 0.0, 0.0), (10.0, 0.0, 0.0), 2.0, 2.0)
    assert straight.length == pytest.approx(10.0) and straight.arcs == (0.0, 0.0)
    # a half turn of radius 3 into the parallel lane 6 m over: half a circle, no straight
    u_turn = shortest_csc_path((0.0, 0.0, 0.0), (0.0, 6.0, math.pi), 3.0, 3.0)
    assert u_turn.length == pytest.approx(3.0 * math.pi)
    assert u_turn.turns[0] == 1 and u_turn.arcs[0] == pytest.approx(math.pi)
    # quarter turn, straight, quarter turn back: 2 x (pi/2) r + the gap between the circles
    jog = shortest_csc_path((0.0, 0.0, 0.0), (4.0, 10.0, 0.0), 2.0, 2.0)
    assert jog.length == pytest.approx(2 * math.pi / 2 * 2.0 + 6.0)
    with pytest.raises(ValueError, match="turn radii must be positive"):
        csc_paths((0, 0, 0), (1, 1, 0), 0.0, 1.0)


def test_steady_turn_radius_fins_alone_does_not_depend_on_speed(problem, cavr):
    # fin and hull forces all scale with u^2, so a fins-only turn has one radius at every speed; the
    # tunnel thrusters add a speed-independent moment, so with them the turn is tighter and widens with speed
    finned = ocp.DockingProblem(problem.scenario, vehicle=cavr.with_overrides(k_hctt=0.0), intervals=5)
    slow, fast = guess.steady_turn_radius(finned, 0.5), guess.steady_turn_radius(finned, 2.0)
    assert fast == pytest.approx(slow, rel=0.01)
    with_ctt = [guess.steady_turn_radius(problem, v) for v in (0.5, 1.0, 2.0)]
    assert with_ctt[0] < with_ctt[1] < with_ctt[2] < slow


def test_docking_path_enters_along_the_axis_and_keeps_the_funnel(problem):
    x0, _ = _close_steep_case(problem)
    path = guess.docking_path(problem, x0)
    along0, lateral0, _, heading0, _ = problem.dock_frame(np.r_[x0, np.zeros(problem.dyn.na)])
    assert (path["along"][0], path["lateral"][0], path["course"][0]) == pytest.approx((along0, lateral0, heading0))
    tail = path["s"] >= path["dock"] + path["entry"] - 1e-9  # from the entry point on (entry < 0)
    assert np.allclose(path["lateral"][tail], 0.0) and np.allclose(path["course"][tail], 0.0)
    assert np.interp(path["dock"], path["s"], path["along"]) == pytest.approx(0.0, abs=1e-9)
    before = path["s"] <= path["dock"]
    along, lateral = path["along"][before], path["lateral"][before]
    within = -along <= problem.scenario.funnel["length"]
    assert np.all(guess._in_funnel(problem, along[within], lateral[within]))  # inside the funnel's length
    assert np.all(problem.geometry.point_clearance(along, lateral, 0 * along) > 0)  # and never at the wall
    # the schedule arrives at the dock at the entry speed and never asks for more than the cruise speed
    entry = 0.5 * sum(problem.scenario.terminal[k] for k in ("speed_min", "speed_max"))
    assert np.interp(path["dock"], path["s"], path["speed"]) == pytest.approx(entry)
    assert np.all(path["speed"][1:] <= max(problem.scenario.initial["speed"], x0[problem.index("u")]) + 1e-9)


def test_guess_has_no_dynamics_defects_and_starts_at_x0(problem):
    x0, current = _close_steep_case(problem)
    X, T, adot, _ = problem.layout.split(guess.autopilot_guess(problem, x0, current))
    ends = np.array(problem.interval.map(problem.N)(X[:-1].T, adot.T, T / problem.N, current)).T
    assert np.max(np.abs(ends - X[1:])) < 1e-9
    assert X[0, :problem.dyn.nx] == pytest.approx(x0)
    assert np.all(np.abs(adot) <= problem.rate_limit + 1e-12)
    assert np.all((X[:, problem.dyn.nx:] >= problem.a_low - 1e-12) & (X[:, problem.dyn.nx:] <= problem.a_high + 1e-12))
    # it ends at the dock: near the plane, near the axis (the cross-current holds the slow last metres
    # about a metre off it; the optimiser removes that), near the dock heading
    along, lateral, _, heading, _ = problem.dock_frame(X[-1])
    assert abs(along) < 1.0 and abs(lateral) < 2.0 and abs(heading) < math.radians(10.0)


@pytest.mark.slow
def test_close_steep_start_is_planned_from_the_guess(problem):
    from auvsym.ocp.plan import plan
    from auvsym.ocp.verify import plan_report

    x0, current = _close_steep_case(problem)
    result = plan(problem.scenario, x0, current)
    assert result.verdict == "solved", result.message()
    assert plan_report(result.problem, result.solution).clearance >= 0
    T_guess = result.problem.layout.split(guess.autopilot_guess(result.problem, x0, current))[1]
    assert 0.5 * result.solution.T <= T_guess <= 2.0 * result.solution.T


@pytest.mark.slow
def test_default_scenario_solves_from_the_guess(problem):
    solution = ocp.Solver(problem).solve(guess.autopilot_guess(problem))
    assert solution.success
    # measured on this problem (N = 100, the hull in the funnel, CTT speed loss): 151 iterations; the
    # guess before the direct-lift depth law and the speed-loss compensation (rising 4 m instead of
    # descending 3 m) took 357-466 iterations on N = 50-125
    assert solution.iterations <= 151 + 30


def test_vertical_plane_guess_goes_straight_to_the_dock():
    problem = ocp.DockingProblem(ocp.load_scenario("vertical_plane"), intervals=30)
    path = guess.docking_path(problem)
    assert np.allclose(path["lateral"], 0.0) and np.allclose(path["course"], 0.0)
    assert path["dock"] == pytest.approx(-problem.scenario.initial["along"])
    w = guess.autopilot_guess(problem)
    X, T, adot, _ = problem.layout.split(w)
    ends = np.array(problem.interval.map(problem.N)(X[:-1].T, adot.T, T / problem.N, problem.current())).T
    assert np.max(np.abs(ends - X[1:])) < 1e-9
    assert ocp.Solver(problem).solve(w).success
