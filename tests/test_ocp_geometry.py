"""The docking geometry: the funnel is a wall everywhere along it, the vehicle is a hull (not a point), the
corridor bounds the alignment, and a closed loop through the wall is not captured. Clearances are checked
against numbers computed by hand from the scenario's funnel and the vehicle's L and D."""

import math

import numpy as np
import pytest

from auvsym import ocp
from auvsym.ocp import verify


@pytest.fixture(scope="module")
def problem():
    return ocp.DockingProblem(ocp.load_scenario("default"), intervals=10)


def _cone(scenario, d):
    fun = scenario.funnel
    return fun["mouth_radius"] + d * math.tan(fun["half_angle"])


def test_the_hull_comes_from_the_vehicle_length_diameter_and_cb(problem, cavr):
    g = problem.geometry
    assert g.bow == pytest.approx(cavr["L"] / 2) and g.stern == pytest.approx(cavr["L"] / 2)  # CB at mid-length
    assert g.radius == pytest.approx(cavr["D"] / 2)
    assert g.stations[0] == pytest.approx(cavr["L"] / 2) and g.stations[-1] == pytest.approx(-cavr["L"] / 2)
    assert np.max(np.diff(-g.stations)) <= 2 * cavr["D"] + 1e-12  # at most two diameters apart
    moved = ocp.DockingProblem(ocp.load_scenario("default").with_changes(hull={"cb_from_bow": 0.8}), intervals=10)
    assert moved.geometry.bow == 0.8 and moved.geometry.stern == pytest.approx(cavr["L"] - 0.8)


def test_clearances_by_hand(problem):
    sc, g = problem.scenario, problem.geometry
    alpha, rho, rm = sc.funnel["half_angle"], g.radius, sc.funnel["mouth_radius"]
    # on the axis 5 m before the dock plane: the distance to the cone's surface is R(5) cos(alpha)
    assert g.point_clearance(np.array(-5.0), np.array(0.0), np.array(0.0)) == pytest.approx(
        _cone(sc, 5.0) * math.cos(alpha) - rho, abs=1e-12)
    # in the dock's tube, 0.5 m past the dock plane, 0.1 m off the axis
    assert g.point_clearance(np.array(0.5), np.array(0.1), np.array(0.0)) == pytest.approx(rm - 0.1 - rho, abs=1e-12)
    # 0.2 m into the wall, 6 m out: minus the depth along the wall's normal, minus the radius
    inside_wall = g.point_clearance(np.array(-6.0), np.array(_cone(sc, 6.0) + 0.2), np.array(0.0))
    assert inside_wall == pytest.approx(-0.2 * math.cos(alpha) - rho, abs=1e-12)


@pytest.mark.parametrize("d", [9.34, 7.59, 5.99, 0.5])
def test_the_funnel_constraint_is_the_wall_inside_the_funnel_length(problem, d):
    """The old keep-out form loosened the wall by 4.17 m at d = 9.34 m, 0.86 m at 7.59 m, 0.18 m at 5.99 m."""
    sc, g = problem.scenario, problem.geometry
    offset = g.radius + g.margin  # the hull point's axis must stay this far inside the cone's surface
    edge = _cone(sc, d) - offset / math.cos(sc.funnel["half_angle"])
    for form in ("keep-out", "wall"):
        assert g.funnel_clearance(-d, edge - 0.01, 0.0, form=form) > 0, form
        assert g.funnel_clearance(-d, edge + 0.01, 0.0, form=form) < 0, form
    # the DockingProblem's own constraint, which the planner uses
    assert problem.funnel_clearance(-d, edge + 0.01, 0.0) < 0
    # beyond the funnel's length the constraint opens (a smooth transition outside it only)
    beyond = sc.funnel["length"] + 1.5
    assert g.funnel_clearance(-beyond, _cone(sc, beyond) + 0.5, 0.0, form="keep-out") > 0


def test_the_bow_counts_not_only_the_centre_of_buoyancy(problem):
    """Issue 20's default plan: 1.2 m off the axis 2.9 m before the dock plane, heading 23.6 deg off it."""
    g = problem.geometry
    along, lateral, heading = np.array([-2.9]), np.array([-0.5]), np.array([math.radians(-23.6)])  # bow outwards
    zero = np.zeros(1)
    centre = g.point_clearance(along, lateral, zero)
    hull = g.hull_clearance(along, lateral, zero, heading, zero)
    assert centre[0] > 0 and hull.min() < 0  # the CB clear, the hull through the wall
    bow = np.array([-2.9 + g.bow * math.cos(heading[0])]), np.array([-0.5 + g.bow * math.sin(heading[0])])
    assert hull[0, 0] == pytest.approx(g.point_clearance(*bow, zero)[0], abs=1e-12)  # first station: the bow
    points = g.hull_points(along[0], lateral[0], 0.0, heading[0], 0.0)
    assert len(points) == g.stations.size and points[0][0] == pytest.approx(bow[0][0])


def test_the_corridor_narrows_from_the_mouth_to_the_terminal_tolerances(problem):
    sc, g = problem.scenario, problem.geometry
    heading, pitch, lateral = g.corridor_bounds(np.array([0.0, sc.funnel["length"]]))
    assert heading[0] == pytest.approx(sc.terminal["heading_tol"]) and heading[1] == pytest.approx(
        sc.corridor["heading_mouth"])
    assert pitch[0] == pytest.approx(sc.terminal["pitch_tol"]) and lateral[1] == pytest.approx(
        sc.corridor["lateral_speed_mouth"])
    wide = g.corridor_bounds(np.array(sc.funnel["length"] + 2.0))[0]
    assert wide > sc.corridor["heading_mouth"] + 1.0  # it opens beyond the funnel


def _straight_in(problem, lateral_end, heading=0.0, steps=50):
    """States of a synthetic approach along the axis, ending ``lateral_end`` off it at the dock plane."""
    X = np.zeros((steps, problem.dyn.nX))
    along = np.linspace(-12.0, 0.01, steps)
    X[:, problem.index("x")] = problem.scenario.dock["x"] + along
    X[:, problem.index("y")] = np.linspace(0.0, lateral_end, steps)
    X[:, problem.index("z")] = problem.scenario.dock["depth"]
    X[:, problem.index("u")] = 0.2
    X[:, problem.index("psi")] = heading
    return np.linspace(0, 60.0, steps), X


def test_a_closed_loop_through_the_wall_is_not_captured(problem):
    t, X = _straight_in(problem, 0.0)
    clear = verify._outcome(problem, t, X, problem.current(), math.radians(5))
    assert clear.captured and clear.path.clearance > 0
    # the same arrival, but 5 m before the dock plane the path cuts 0.3 m into the wall and comes back
    i = np.argmin(np.abs(-problem.dock_frame(X)[0] - 5.0))
    X[i, problem.index("y")] = _cone(problem.scenario, 5.0) + 0.3
    through = verify._outcome(problem, t, X, problem.current(), math.radians(5))
    assert through.reached and through.radial < problem.scenario.funnel["mouth_radius"]
    assert through.path.through_wall and not through.captured
    assert "through the funnel wall" in through.summary() and "THROUGH THE WALL" in through.path.summary()


def test_plans_keep_a_margin_on_every_actuator_the_tracker_may_use(problem):
    fraction = problem.scenario.limits["plan_fraction"]
    assert fraction == 0.85
    scale = problem.dyn.actuator_scale
    np.testing.assert_allclose(problem.a_high * scale, fraction * problem.actuators.high)
    np.testing.assert_allclose(problem.a_low * scale, fraction * problem.actuators.low)
    np.testing.assert_allclose(problem.rate_limit * scale, fraction * problem.actuators.rate)
    np.testing.assert_allclose(problem.plan_actuators.high, fraction * problem.actuators.high)


def test_saturation_counts_seconds_on_a_limit(problem):
    t = np.linspace(0.0, 20.0, 201)
    X = np.zeros((t.size, problem.dyn.nX))
    j = problem.dyn.actuator_names.index("delta_s")
    X[:, problem.dyn.nx + problem.dyn.actuator_names.index("n_prop")] = 0.5  # 1000 RPM: off its limits
    X[t <= 10.0, problem.dyn.nx + j] = problem.a_low[j]  # the plan's limit for the first 10 s
    planned = verify.saturation(problem, t, X, plan=True)
    assert planned == {"delta_s": pytest.approx(10.05, abs=0.06)}
    assert verify.saturation(problem, t, X) == {}  # 85 % is not the vehicle's limit
    assert verify.describe_saturation(planned, 20.0) == "delta_s 10.1 s (50 %)"
    assert verify.describe_saturation({}, 20.0) == "none"


def test_the_horizon_is_bounded_by_what_the_rk4_integrates_stably(problem):
    # 2 sub-steps of RK4 on the REMUS's fastest mode (~3.3 rad/s): about 1.2 s per interval
    assert 1.0 < problem.max_interval < 1.4
    assert problem.ubx[-1] == pytest.approx(min(300.0, problem.N * problem.max_interval))
    fixed = ocp.load_scenario("default").with_changes(time={"final": 60.0})
    with pytest.raises(ocp.ScenarioError, match="use at least 50 intervals"):
        ocp.DockingProblem(fixed, intervals=20)


def test_the_default_scenario_plans_with_the_ctt_speed_loss(problem, tmp_path):
    assert problem.model.options.ctt_speed_loss
    bad = tmp_path / "bad.toml"
    bad.write_text("[model]\nctt_speed_loss = 1\n")
    with pytest.raises(ocp.ScenarioError, match="model.ctt_speed_loss must be true or false"):
        ocp.load_scenario(bad)
    bad.write_text("[model]\npitch_righting = \"strong\"\n")
    with pytest.raises(ocp.ScenarioError, match="pitch_righting = 'strong' is not one of"):
        ocp.load_scenario(bad)
    options = ocp.load_scenario("vertical_plane").with_changes(model={"pitch_righting": "uncorrected"})
    assert ocp.DockingProblem(options, intervals=10).model.options.pitch_righting == "uncorrected"


def test_a_scaled_corridor_changes_only_the_numbers_at_the_nodes(problem):
    """The re-solve of a plan that bulged out of the corridor between its nodes tightens the bound at the
    nodes by numbers alone (the same stage functions, so the same compiled derivatives); the measurement
    stays against the scenario's corridor."""
    sc = problem.scenario
    tight = ocp.DockingProblem(sc, intervals=10, corridor_scale={"heading": 0.8})
    assert tight.stage.serialize() == problem.stage.serialize()
    assert tight.constants["heading_dock"] == pytest.approx(0.8 * problem.constants["heading_dock"])
    assert tight.constants["heading_mouth"] == pytest.approx(0.8 * problem.constants["heading_mouth"])
    assert tight.constants["pitch_mouth"] == problem.constants["pitch_mouth"]
    d = np.array([0.0, 1.0])
    assert np.allclose(tight.geometry.corridor_bounds(d), problem.geometry.corridor_bounds(d))
    with pytest.raises(ValueError, match="corridor_scale"):
        ocp.DockingProblem(sc, intervals=10, corridor_scale={"yaw": 0.8})
    with pytest.raises(ValueError, match="corridor_scale"):
        ocp.DockingProblem(sc, intervals=10, corridor_scale={"heading": 1.5})


@pytest.mark.slow
def test_a_plan_whose_heading_bulged_between_the_nodes_is_solved_again_inside_the_corridor():
    """D5 run 17 (seed 0): its optimum keeps the heading within the bound at the nodes, 5.5 % over it between
    them; the robust path re-solves it with the heading bound tightened at the nodes, inside the corridor
    over its whole path."""
    from auvsym.ocp.plan import _problem, plan
    from auvsym.ocp.study import StudyOptions, case_conditions, sample_cases

    sc, options = ocp.load_scenario("default"), StudyOptions()
    x0, current = case_conditions(_problem(sc), sample_cases(sc, 100, seed=0, options=options)[17], options)
    planned = plan(sc, x0, current)
    first = planned.attempts[0]
    assert planned.verdict == "solved" and first.success and len(planned.attempts) == 2
    assert "heading bound at the nodes" in planned.attempts[1].label
    assert verify.plan_report(planned.problem, planned.solution).corridor_excess <= 0
    assert planned.problem.corridor_scale["heading"] < 1
