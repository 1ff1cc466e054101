"""Diagnoses a user can act on: an impossible docking request is named physically before anything is
solved, a solver that stops early says "did not converge" with its iterations (not "infeasible"), and
every solver call has a wall-clock guard."""

import math

import numpy as np
import pytest

import auvsym.cli
from auvsym import ocp
from auvsym.ocp.feasibility import dock_frame_current, physical_limits
from auvsym.ocp.plan import Attempt, Plan, guarded_solve


@pytest.fixture(scope="module")
def default():
    return ocp.DockingProblem(ocp.load_scenario("default"), intervals=10)


def test_no_physical_objection_to_the_default_request(default):
    assert physical_limits(default) == []
    assert physical_limits(default, np.array([-0.5, 0.0, 0.0])) == []  # a head current only needs thrust


def test_a_current_into_the_dock_faster_than_the_entry_speed_is_named(default):
    reasons = physical_limits(default, np.array([0.5, 0.0, 0.0]))
    assert len(reasons) == 1
    assert "0.5 m/s along its axis" in reasons[0] and "propeller cannot reverse" in reasons[0]


def test_the_current_is_resolved_on_the_dock_axis():
    turned = ocp.DockingProblem(ocp.load_scenario("default").with_changes(dock={"heading": math.pi / 2}),
                                intervals=10)
    along, lateral, down = dock_frame_current(turned, np.array([0.0, 0.5, 0.0]))  # east: along a dock facing east
    assert along == pytest.approx(0.5) and abs(lateral) < 1e-12 and down == 0.0
    assert "propeller cannot reverse" in physical_limits(turned, np.array([0.0, 0.5, 0.0]))[0]


def test_a_cross_current_beyond_the_tunnel_thrusters_is_named(default, cavr):
    # sway drag of the hull at the 0.2 m/s the vehicle cannot drift with: |Y_vv| v^2 ~ 2850 * 0.1^2 = 29 N
    # against the two HCTTs' 2 x 8 N static (less at speed)
    reasons = physical_limits(default, np.array([0.0, 0.2, 0.0]))
    assert len(reasons) == 1 and "too strong to hold the vehicle on the axis" in reasons[0]
    assert "0.2 m/s to starboard" in reasons[0]
    assert physical_limits(default, np.array([0.0, 0.05, 0.0])) == []


def test_fins_alone_cannot_hold_a_slow_entry():
    """D4 with the CTTs off: a positively buoyant vehicle cannot hold the dock depth at 0.1 m/s on fins."""
    fins = ocp.load_scenario("default").with_changes(terminal={"speed_max": 0.1}, limits={"ctt_max": 0.0})
    reasons = physical_limits(ocp.DockingProblem(fins, intervals=10))
    assert len(reasons) == 1 and "no steady entry" in reasons[0] and "delta_s" in reasons[0]


def test_auvsym_dock_names_an_impossible_request_before_solving(tmp_path, capsys, monkeypatch):
    """Issue 13: entry at most 0.05 m/s against a 0.5 m/s current used to end as 'dynamics of interval 0[1]'."""
    scenario = tmp_path / "impossible.toml"
    scenario.write_text('[vehicle]\ndof = 3\n[initial]\nalong = -20.0\nvertical = -2.0\nspeed = 1.0\n'
                        '[current]\nnorth = 0.5\n[terminal]\nspeed_max = 0.05\n')

    def no_solve(*args, **kwargs):
        raise AssertionError("the solver must not run for an impossible request")

    monkeypatch.setattr(ocp.Solver, "solve", no_solve)
    assert auvsym.cli.main(["dock", str(scenario), "--plot", str(tmp_path / "plots")]) == 2
    err = capsys.readouterr().err
    assert "impossible request" in err and "propeller cannot reverse" in err and "interval" not in err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "plots").exists()


def _attempt(status, iterations=500):
    return Attempt("keep-out funnel, N = 50", "ipopt", status, iterations, 1.0, False)


def test_the_verdicts_say_what_the_solver_concluded(default):
    stopped = Plan(default, None, "did not converge", [], [_attempt("Maximum_Iterations_Exceeded")])
    assert stopped.message().startswith("did not converge (500 iterations;")
    certified = Plan(default, None, "infeasible", ["the current carries the vehicle into the dock"],
                     [_attempt("Infeasible_Problem_Detected", 40)])
    assert certified.message().startswith("infeasible (IPOPT's certificate of local infeasibility")
    assert certified.message().endswith("the current carries the vehicle into the dock")
    late = Plan(default, None, "timed out", [], [_attempt("timed out", -1)])
    assert late.message().startswith("did not finish within the guard")


def test_a_solver_stopped_early_is_not_called_infeasible():
    problem = ocp.DockingProblem(ocp.load_scenario("vertical_plane"))
    with pytest.raises(ocp.InfeasibleError, match=r"did not converge \(3 iterations\)") as info:
        ocp.Solver(problem, options={"ipopt.max_iter": 3}).solve()
    assert "locally infeasible" not in str(info.value)


def test_fatrop_is_stopped_at_its_guard():
    problem = ocp.DockingProblem(ocp.load_scenario("vertical_plane"))
    solver = ocp.Solver(problem, "fatrop")
    assert guarded_solve(solver, None, problem.initial_state(), problem.current(), guard=1e-3) is None
    solution = guarded_solve(solver, None, problem.initial_state(), problem.current(), guard=60.0)
    assert solution is not None and solution.success  # the same call, given the time, converges
