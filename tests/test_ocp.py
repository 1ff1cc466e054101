"""Docking optimal control: transcriptions and solvers agree, an analytic optimum is matched, an
infeasible scenario is reported with its binding constraint, and the solution holds in closed loop."""

import math
from types import SimpleNamespace

import casadi as ca
import numpy as np
import pytest

import auvsym.cli
from auvsym import ocp
from auvsym.ocp import mpc, verify
from auvsym.ocp.transcription import ExtendedDynamics, collocation_interval, shooting_interval


@pytest.fixture(scope="module")
def small():
    """The 3DOF descend-and-dock scenario on 20 intervals."""
    return ocp.load_scenario("vertical_plane").with_changes(discretisation={"intervals": 30})


@pytest.fixture(scope="module")
def solutions(small):
    out = {}
    for transcription in ("shooting", "collocation"):
        problem = ocp.DockingProblem(small, transcription=transcription)
        for solver in ("ipopt", "fatrop"):
            out[transcription, solver] = (problem, ocp.Solver(problem, solver).solve())
    return out


def test_both_solvers_reach_the_same_optimum(solutions):
    for transcription in ("shooting", "collocation"):
        (_, a), (_, b) = solutions[transcription, "ipopt"], solutions[transcription, "fatrop"]
        assert a.success and b.success
        assert b.cost == pytest.approx(a.cost, rel=1e-5)
        assert b.T == pytest.approx(a.T, rel=1e-4)
        assert np.max(np.abs(a.X - b.X)) < 1e-3


def test_transcriptions_agree_to_discretisation_error(solutions):
    (_, shoot), (_, coll) = solutions["shooting", "ipopt"], solutions["collocation", "ipopt"]
    assert coll.T == pytest.approx(shoot.T, rel=0.02)
    assert coll.cost == pytest.approx(shoot.cost, rel=0.01)


def test_solution_meets_the_docking_constraints(solutions, small):
    problem, sol = solutions["shooting", "ipopt"]
    along, _, vertical, _, pitch = problem.dock_frame(sol.X)
    assert along[-1] == pytest.approx(0.0, abs=1e-6)
    assert np.all(along <= 1e-6)
    assert abs(vertical[-1]) <= small.terminal["vertical_tol"] + 1e-6
    assert abs(pitch[-1]) <= small.terminal["pitch_tol"] + 1e-6
    speed = float(problem.ground_speed_along(ca.DM(sol.X[-1]), ca.DM(sol.current)))
    assert small.terminal["speed_min"] - 1e-6 <= speed <= small.terminal["speed_max"] + 1e-6
    assert np.all(np.abs(sol.adot) <= problem.rate_limit + 1e-6)
    assert sol.max_violation < 1e-6


def test_defects_small_and_tvlqr_docks(solutions, small):
    problem, sol = solutions["shooting", "ipopt"]
    assert verify.defects(problem, sol).max() < 1e-2
    outcome = verify.track_tvlqr(problem, sol)
    assert outcome.reached and outcome.captured
    assert abs(outcome.vertical) < 0.02
    assert abs(math.degrees(outcome.pitch)) < 1.0


def test_tvlqr_rejects_an_initial_offset_open_loop_does_not_matter(solutions):
    problem, sol = solutions["shooting", "ipopt"]
    x0 = sol.X[0, :problem.dyn.nx].copy()
    x0[problem.index("z")] += 0.3
    outcome = verify.track_tvlqr(problem, sol, x0=x0)
    assert outcome.reached and abs(outcome.vertical) < 0.05


def test_a_solver_without_a_feasible_point_raises_with_the_constraint_it_could_not_meet(small):
    # 0.5 m/s of current pushes the vehicle into the dock; the propeller cannot reverse (n >= 0), so a
    # 0.1 m/s entry speed over ground cannot be held (auvsym dock names this before solving, see
    # test_ocp_diagnosis; the Solver itself only reports what IPOPT concluded)
    bad = small.with_changes(current={"north": 0.5}, terminal={"speed_max": 0.1})
    with pytest.raises(ocp.InfeasibleError) as info:
        ocp.Solver(ocp.DockingProblem(bad)).solve()
    assert info.value.binding in info.value.args[0] and info.value.violation > 0
    assert not info.value.solution.success


def test_warm_start_and_parametric_function(solutions):
    problem, sol = solutions["shooting", "ipopt"]
    warm = ocp.Solver(problem, warm=True).solve(sol)
    assert warm.iterations < sol.iterations
    assert warm.cost == pytest.approx(sol.cost, rel=1e-6)
    solve_fn = ocp.Solver(problem).parametric()
    a0 = sol.X[0, problem.dyn.nx:]
    w, cost = solve_fn(sol.w, sol.X[0, :problem.dyn.nx], a0, sol.current)
    assert float(cost) == pytest.approx(sol.cost, rel=1e-5)


def _double_integrator():
    """x' = v, v' = a (the extended state carries a; the control is its rate, the jerk)."""
    X, adot, c, p = ca.SX.sym("X", 3), ca.SX.sym("adot", 1), ca.SX.sym("c", 1), ca.SX.sym("p", 0)
    ode = ca.Function("di", [X, adot, c, p], [ca.vertcat(X[1], X[2], adot)])
    return ExtendedDynamics(ode=ode, state_names=("x", "v"), actuator_names=("a",), actuator_scale=np.ones(1),
                            keep=np.arange(2), model=SimpleNamespace(current_names=("current_x",)))


@pytest.mark.parametrize("transcription", ["shooting", "collocation"])
def test_minimum_jerk_transfer_matches_analytic_optimum(transcription):
    """Rest-to-rest transfer of 1 m in T with zero end accelerations minimising int jerk^2: the optimum is
    x = 10 s^3 - 15 s^4 + 6 s^5 (s = t/T) with cost 720 / T^5 and peak speed 1.875 / T."""
    dyn, N, T = _double_integrator(), 40, 2.0
    h = T / N
    shoot = shooting_interval(dyn, np.zeros(0), 2)
    coll = collocation_interval(dyn, np.zeros(0), 3)
    Xs = [ca.MX.sym(f"X{k}", 3) for k in range(N + 1)]
    Us = [ca.MX.sym(f"U{k}", 1) for k in range(N)]
    Cs = [ca.MX.sym(f"C{k}", 9) for k in range(N)] if transcription == "collocation" else []
    g, cost = [Xs[0] - ca.DM([0, 0, 0]), Xs[-1] - ca.DM([1, 0, 0])], 0
    for k in range(N):
        if transcription == "shooting":
            g.append(Xs[k + 1] - shoot(Xs[k], Us[k], h, 0))
        else:
            end, residual = coll(Xs[k], Us[k], Cs[k], h, 0)
            g += [Xs[k + 1] - end, residual]
        cost += h * Us[k] ** 2
    w = ca.vertcat(*Xs, *Us, *Cs)
    solver = ca.nlpsol("mj", "ipopt", {"x": w, "f": cost, "g": ca.vertcat(*g)},
                       {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes"})
    result = solver(x0=0, lbg=0, ubg=0)
    assert float(result["f"]) == pytest.approx(720 / T ** 5, rel=0.01)
    states = np.array(result["x"][:3 * (N + 1)]).reshape(N + 1, 3)
    s = np.linspace(0, 1, N + 1)
    assert np.max(np.abs(states[:, 0] - (10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5))) < 2e-3
    assert states[N // 2, 1] == pytest.approx(1.875 / T, rel=0.01)


@pytest.mark.slow
def test_cli_dock_writes_netcdf_with_the_same_numbers_as_csv(tmp_path, capsys):
    from scipy.io import netcdf_file

    csv, nc = tmp_path / "plan.csv", tmp_path / "plan.nc"
    for out in (csv, nc):
        # --cold: the second run must not start from the plan the first one remembered (the same numbers)
        assert auvsym.cli.main(["dock", "vertical_plane", "--cold", "--plot", str(tmp_path / "plots"),
                                "--out", str(out)]) == 0
    header = csv.read_text().splitlines()[0].split(",")
    table = np.loadtxt(csv, delimiter=",", skiprows=1)
    with netcdf_file(nc, "r", mmap=False) as data:
        assert data.status.decode() == "Solve_Succeeded"
        for j, name in enumerate(header):
            base, unit = name.split(" [")
            assert data.variables[base].units.decode() == unit.rstrip("]")
            assert np.allclose(data.variables[base][:], table[:, j], rtol=1e-8, atol=1e-12)


@pytest.mark.slow
def test_cli_dock_exits_1_when_the_plan_does_not_fly(tmp_path, monkeypatch, capsys):
    # the closed loop flies through a current the plan did not know (along the axis: in too fast)
    real = verify.track_tvlqr
    monkeypatch.setattr(verify, "track_tvlqr", lambda problem, solution: real(
        problem, solution, verify.make_truth(problem, current=[0.15, 0.0])))
    out = tmp_path / "plan.csv"
    assert auvsym.cli.main(["dock", "vertical_plane", "--no-plot", "--out", str(out)]) == 1
    last = capsys.readouterr().err.strip().splitlines()[-1]  # after any background-build notes
    assert last.startswith("auvsym dock: scenario vertical_plane: the plan's closed loop was not captured")
    assert "MISSED" in last
    assert out.exists()  # written for inspection, the exit code says it is not a result


def test_cli_dock_timings_prints_every_phase_and_no_plot_writes_no_figure(tmp_path, capsys):
    from auvsym.cli.dock import PHASES

    out = tmp_path / "plan.csv"
    plots = tmp_path / "plots"
    assert auvsym.cli.main(["dock", "vertical_plane", "--no-plot", "--timings", "--plot", str(plots),
                            "--out", str(out)]) == 0
    text = capsys.readouterr().out
    block = text[text.index("timings (wall):"):].splitlines()[1:]
    names = [line.split()[0] for line in block]
    assert names == [*PHASES, "total"], text
    seconds = [float(line.split()[1]) for line in block]
    assert all(value >= 0 for value in seconds)
    assert seconds[-1] == pytest.approx(sum(seconds[:-1]), abs=0.02)  # each printed to 0.01 s
    assert seconds[PHASES.index("solve")] > 0 and seconds[PHASES.index("plot")] == 0
    assert out.exists() and not plots.exists()  # --no-plot: the trajectory, no figures


def test_cli_reports_bad_scenario(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[funnel]\nhalf_angle_deg = 120\n")
    assert auvsym.cli.main(["dock", str(bad)]) == 2
    assert "funnel.half_angle_deg = 120 deg is outside [0.0, 80.0] deg" in capsys.readouterr().err


def test_study_is_seeded_and_counts_captures(small):
    from auvsym.ocp.study import StudyOptions, run_study, sample_cases, wilson_interval

    options = StudyOptions(range=(15.0, 20.0), depth_offset=1.0, speed=(0.8, 1.0), current_speed=0.05)
    assert sample_cases(small, 3, seed=4, options=options) == sample_cases(small, 3, seed=4, options=options)
    result = run_study(small, runs=2, seed=4, options=options)
    assert len(result.cases) == 2 and all(c["converged"] for c in result.cases)
    assert result.capture_probability == sum(c["captured"] for c in result.cases) / 2
    assert "capture probability" in result.summary()
    low, high = wilson_interval(95, 100)
    assert low < 0.95 < high and high - low < 0.1


def test_mpc_replans_for_an_unplanned_current_it_estimates(solutions):
    problem, sol = solutions["shooting", "ipopt"]
    plant = verify.make_truth(problem, current=[0.1, 0.0])  # along the axis: pushes the vehicle in faster
    tracked = verify.track_tvlqr(problem, sol, plant)
    replanned, solve_times, _, _ = mpc.run_mpc(problem, sol, plant, period=2.0)
    assert replanned.captured and solve_times and replanned.path.clearance >= 0
    assert abs(replanned.speed - 0.3) < abs(tracked.speed - 0.3)
    # the controller was not handed the current: it re-planned in its estimate, from the plan's still water
    # to the truth within the first period; the vertical component is not estimated (it stays at its prior)
    estimates = replanned.current_estimates
    assert sol.current[0] == 0.0 and estimates.shape == (len(solve_times), 2)
    assert np.all(np.abs(estimates[:, 0] - 0.1) < 0.02) and np.all(estimates[:, 1] == 0.0)


def test_a_soft_re_plan_pays_for_entry_speed_in_the_margin_the_dock_captures_within(small):
    """The soft terminal cost of an entry past ``speed_max`` by the capture's margin is a whole terminal weight:
    as dear as a lateral or vertical offset of twice its tolerance, so a re-plan does not buy centring or hull
    clearance with speed (in the speed window, 0.3 m/s here, the same overshoot cost 1/36 of it)."""
    soft = ocp.DockingProblem(small, soft=True)
    term, d = small.terminal, small.dock
    X = np.zeros(soft.dyn.nX)
    X[soft.index("x")], X[soft.index("z")] = d["x"], d["depth"]  # at the dock plane, on the axis, level

    def cost(speed):  # the terminal cost at this entry speed over ground (no current, level: surge)
        X[soft.index("u")] = speed
        return float(soft.final(ca.vertcat(X, 30.0), soft.stage_parameters(np.zeros(soft.dyn.nc)))[1])

    over = cost(term["speed_max"] + ocp.problem.ENTRY_SPEED_MARGIN) - cost(term["speed_max"])
    assert over == pytest.approx(ocp.problem.SOFT_WEIGHTS["terminal"], rel=1e-6)
    assert cost(term["speed_max"]) == pytest.approx(cost(0.5 * term["speed_max"]), rel=1e-9)  # inside: no penalty


def test_a_soft_re_plan_pays_for_each_hull_point_in_the_wall(small):
    """The soft stage cost of a hull in the wall is the hull weight times its points' squared penetrations
    [m] (the keep-out form measures them radially, in metres)."""
    soft, hard = ocp.DockingProblem(small, soft=True), ocp.DockingProblem(small)
    d = small.dock
    X = np.zeros(soft.dyn.nX)
    X[soft.index("x")], X[soft.index("u")] = d["x"] - 1.0, 0.3  # 1 m before the dock plane, level
    X[soft.index("z")] = d["depth"] + soft.geometry.inner_radius(1.0, soft.geometry.radius + soft.geometry.margin)
    z = np.concatenate([X, [0.3], np.zeros(soft.dyn.na)])  # T = 0.3 s: 10 ms intervals
    zn = np.concatenate([X, [0.3]])
    P = soft.stage_parameters(np.zeros(soft.dyn.nc))
    penalty = float(soft.stage(z, zn, P)[1]) - float(hard.stage(z, zn, P)[1])
    along, lateral, vertical, heading, pitch = soft.dock_frame(X)
    points = soft.geometry.hull_points(along, lateral, vertical, heading, pitch)
    depth = np.array([min(float(soft.geometry.funnel_clearance(*point)), 0.0) for point in points])
    assert np.count_nonzero(depth) >= 2  # the CB on the wall: the points ahead of it (nearer the dock) in it
    assert penalty > 0 and penalty == pytest.approx(ocp.problem.SOFT_WEIGHTS["hull"] * np.sum(depth ** 2), rel=1e-6)


def test_mpc_re_solves_within_their_iteration_budget(solutions):
    problem, sol = solutions["shooting", "ipopt"]
    plant = verify.make_truth(problem, current=[0.1, 0.0])
    free = mpc.run_mpc(problem, sol, plant, period=2.0)[2]
    outcome, _, spent, _ = mpc.run_mpc(problem, sol, plant, period=2.0, max_iter=2)
    # without a budget some re-solve needs more than 2 iterations; with it none spends more, and a re-plan
    # cut short keeps flying the previous plan's tail to the dock plane
    assert max(free) > 2 and spent and max(spent) <= 2 and outcome.reached


def test_cli_dock_study_refuses_a_budget_below_one_iteration(capsys):
    assert auvsym.cli.main(["dock-study", "vertical_plane", "--runs", "1", "--mpc-budget", "0"]) == 2
    assert "--mpc-budget must be at least 1 iteration, not 0" in capsys.readouterr().err


def test_cli_dock_study_writes_results(tmp_path, capsys):
    out = tmp_path / "study.csv"
    code = auvsym.cli.main(["dock-study", "vertical_plane", "--runs", "1", "--seed", "1", "--out", str(out)])
    assert code == 0
    printed = capsys.readouterr().out
    assert "capture probability" in printed and "alignment corridor: 0 plans outside it" in printed
    rows = out.read_text().splitlines()
    assert len(rows) == 2 and rows[0].startswith("index,range,bearing")
    # per run: the hull's smallest clearance to the wall, planned and flown, and the worst heading error inside
    # the funnel; captured only if the flown hull never crossed the wall
    run = dict(zip(rows[0].split(","), rows[1].split(","), strict=True))
    for key in ("clearance", "plan_clearance", "heading_inside", "plan_heading_inside", "plan_corridor_excess",
                "verdict"):
        assert key in run
    # the plan keeps the hull clear of the wall and stays inside the alignment corridor
    assert run["verdict"] == "solved" and float(run["plan_clearance"]) >= 0 and float(run["plan_corridor_excess"]) <= 0
    assert run["captured"] == "False" or float(run["clearance"]) >= 0
    assert (tmp_path / "study_map.png").read_bytes().startswith(b"\x89PNG")


def test_cli_dock_study_without_out_writes_default_csv(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert auvsym.cli.main(["dock-study", "vertical_plane", "--runs", "1", "--seed", "1"]) == 0
    out = capsys.readouterr().out
    csv = tmp_path / "dock_study.csv"
    assert str(csv) in out
    assert csv.read_text().splitlines()[0].startswith("index,range,bearing")
    assert (tmp_path / "dock_study_map.png").stat().st_size > 0


def test_study_horizon_grows_with_the_approach_duration(small):
    from auvsym.ocp.study import INTERVAL, horizon_intervals

    fifty = small.with_changes(discretisation={"intervals": 50})
    assert horizon_intervals(fifty, 1.0) == 50  # never fewer intervals than the scenario asks for
    assert horizon_intervals(small, 1000.0) == 100  # a guess that circles for minutes is capped
    long = horizon_intervals(small, 60.0)
    assert long % 25 == 0 and 60.0 / long <= INTERVAL < 60.0 / (long - 25)


def test_a_run_short_of_the_dock_reports_its_distance(small):
    problem = ocp.DockingProblem(small)
    X = np.zeros((5, problem.dyn.nX))
    X[:, problem.index("x")] = problem.scenario.dock["x"] - np.array([10.0, 8.0, 5.0, 3.0, 3.5])
    X[:, problem.index("u")] = 1.5
    outcome = verify._outcome(problem, np.arange(5.0), X, problem.current(), math.radians(5))
    assert not outcome.reached and not outcome.captured
    assert outcome.shortfall == pytest.approx(3.0)
    assert "3.00 m short" in outcome.summary()


@pytest.mark.parametrize("rpm", [3000.0, -3000.0])
def test_vctt_power_is_momentum_theory_with_the_thrust_law_of_its_direction(small, rpm):
    problem = ocp.DockingProblem(small)
    vehicle = problem.vehicle
    j = problem.dyn.actuator_names.index("n_vctt_fwd")
    X = np.zeros(problem.dyn.nX)
    X[problem.dyn.nx + j] = rpm / problem.dyn.actuator_scale[j]
    _, ctt = problem.power(ca.DM(X))
    force = (vehicle["k_down"] if rpm > 0 else vehicle["k_up"]) * rpm ** 2
    area = math.pi * vehicle["D_ctt"] ** 2 / 4
    ideal = force ** 1.5 / math.sqrt(2 * vehicle["rho"] * area)
    assert float(ctt) == pytest.approx(ideal, rel=1e-3)  # |n|^3 smoothed at 10 RPM


@pytest.mark.slow
def test_a_run_that_strays_is_captured_by_the_mpc_in_the_current_it_estimates():
    """vertical_plane, seed 3: TVLQR on the perturbed plant goes through the wall; the MPC estimates the
    current (horizontal only) and docks. With a free vertical component the estimate absorbed the plant's
    heave errors (0.3 m/s) and the MPC followed it through the wall."""
    from auvsym.ocp.study import run_case, sample_cases

    scenario = ocp.load_scenario("vertical_plane")
    run = run_case(scenario, sample_cases(scenario, 1, 3)[0])
    assert run["verdict"] == "solved" and not run["tvlqr_captured"] and run["controller"] == "mpc"
    assert run["captured"] and run["clearance"] >= 0
