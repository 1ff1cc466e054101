"""The plan library: it round-trips through its file, refuses another problem's file with a clear error, and
a request warm-started from it reaches the cold solve's optimum in fewer iterations."""

import dataclasses

import numpy as np
import pytest

import auvsym.cli
from auvsym import ocp
from auvsym.ocp import library
from auvsym.ocp.study import StudyOptions, case_conditions, sample_cases

OPTIONS = StudyOptions(range=(15.0, 20.0), depth_offset=1.0, speed=(0.8, 1.0), current_speed=0.05)


@pytest.fixture(scope="module")
def small():
    """The 3DOF descend-and-dock scenario on 30 intervals."""
    return ocp.load_scenario("vertical_plane").with_changes(discretisation={"intervals": 30})


@pytest.fixture(scope="module")
def stored(small, tmp_path_factory):
    """A library of 4 plans written to a temporary file."""
    path = tmp_path_factory.mktemp("plans") / "vertical_plane.npz"
    return library.build_library(small, plans=4, seed=0, options=OPTIONS, path=path), path


def test_library_round_trips_through_its_file(small, stored):
    lib, path = stored
    assert len(lib) == 4 and path.is_file()
    assert [p.name for p in path.parent.iterdir()] == [path.name]  # written atomically: no temporary left
    problem = library._problem(small, lib.N)
    loaded = library.load_library(path, problem)
    assert loaded.key == lib.key == library.library_key(problem) and loaded.N == 30
    for name in ("features", "spans", "x0", "current", "w", "lam_x", "lam_g", "cost", "iterations"):
        np.testing.assert_array_equal(getattr(loaded, name), getattr(lib, name))
    # every stored plan starts where its features say
    x0, current = case_conditions(problem, sample_cases(small, 1, seed=0, options=OPTIONS)[0], OPTIONS)
    np.testing.assert_allclose(loaded.features[0], library.start_features(problem, x0, current))
    np.testing.assert_allclose(loaded.w[0][:problem.dyn.nx], x0, atol=1e-8)


def test_a_library_of_another_problem_is_refused(small, stored, tmp_path):
    lib, path = stored
    other = small.with_changes(terminal={"speed_max": 0.25})
    with pytest.raises(library.LibraryError, match="built for another vehicle/scenario"):
        library.load_library(path, library._problem(other, lib.N))
    with pytest.raises(library.LibraryError, match="built for another vehicle/scenario"):
        library.load_library(path, library._problem(small, 40))  # another horizon
    with pytest.raises(library.LibraryError, match="no plan library at"):
        library.load_library(tmp_path / "missing.npz")


def test_a_new_start_from_the_library_reaches_the_cold_optimum_in_fewer_iterations(small, stored):
    lib, _ = stored
    problem = library._problem(small, lib.N)
    case = sample_cases(small, 1, seed=99, options=OPTIONS)[0]  # not one of the library's starts
    x0, current = case_conditions(problem, case, OPTIONS)
    assert library.start_features(problem, x0, current).tolist() not in lib.features.tolist()
    cold = ocp.Solver(problem).solve(x0=x0, current=current)
    planned, start = library.solve_from_library(small, lib, x0, current)
    warm = planned.solution
    assert planned.verdict == "solved" and len(planned.attempts) == 1  # the library's re-solve, no fallback
    assert 0 < start.distance <= library.WARM_RADIUS
    assert warm.cost == pytest.approx(cold.cost, rel=1e-6)
    assert warm.iterations < cold.iterations
    np.testing.assert_allclose(warm.X[0, :problem.dyn.nx], x0, atol=1e-8)


def test_the_warm_start_predicts_the_new_optimum_better_than_the_shifted_plan(small, stored):
    lib, _ = stored
    problem = library._problem(small, lib.N)
    x0 = lib.x0[2].copy()
    x0[problem.index("z")] += 0.4
    ws = library.warm_start(problem, lib, x0, lib.current[2])
    assert ws.nearest == 2
    np.testing.assert_array_equal(ws.guess.lam_g, lib.lam_g[2])
    X = problem.layout.split(ws.guess.w)[0]
    np.testing.assert_allclose(X[0, :problem.dyn.nx], x0, atol=1e-6)  # dw/dx0 is the identity on the start

    # a plan without its sensitivity is shifted onto the new start, its end left in the dock
    unknown = dataclasses.replace(lib, sensitivity=np.full_like(lib.sensitivity, np.nan))
    shifted = library.warm_start(problem, unknown, x0, lib.current[2])
    X_shift, stored_X = problem.layout.split(shifted.guess.w)[0], problem.layout.split(lib.w[2])[0]
    np.testing.assert_allclose(X_shift[0, :problem.dyn.nx], x0, atol=1e-12)
    np.testing.assert_allclose(X_shift[-1], stored_X[-1])

    optimum = ocp.Solver(problem).solve(ws.guess, x0=x0, current=lib.current[2])
    assert np.linalg.norm(ws.guess.w - optimum.w) < 0.5 * np.linalg.norm(shifted.guess.w - optimum.w)


def test_cli_library_use_without_a_library_says_so_in_one_line(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("AUVSYM_CACHE_DIR", str(tmp_path))
    code = auvsym.cli.main(["dock", "vertical_plane", "--library", "use", "--plot", str(tmp_path / "plots")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code != 0 and len(err) == 1
    assert "no plan library at" in err[0] and "--library build" in err[0]


@pytest.mark.slow
def test_cli_library_use_names_the_plan_it_started_from(small, stored, tmp_path, monkeypatch, capsys):
    lib, _ = stored
    monkeypatch.setenv("AUVSYM_CACHE_DIR", str(tmp_path))
    lib.save(library.default_path(small))
    code = auvsym.cli.main(["dock", "vertical_plane", "--library", "use", "--plot", str(tmp_path / "plots")])
    out = capsys.readouterr().out
    line = [row for row in out.splitlines() if row.startswith("library: warm start from plan")]
    assert code == 0 and len(line) == 1 and "normalised distance" in line[0]
    other = ocp.load_scenario("vertical_plane").with_changes(terminal={"speed_max": 0.25})
    library.build_library(other, plans=1, options=OPTIONS, intervals=30, path=library.default_path(small))
    capsys.readouterr()
    code = auvsym.cli.main(["dock", "vertical_plane", "--library", "use", "--plot", str(tmp_path / "plots")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code != 0 and len(err) == 1 and "built for another vehicle/scenario" in err[0]
