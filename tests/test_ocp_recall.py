"""Remembered plans (ocp.recall): a request solved once starts from its plan the next time, reaches the same
optimum, and a plan of another problem, or a damaged file, only costs the warm start."""

import numpy as np
import pytest

import auvsym.cli
from auvsym import ocp
from auvsym.ocp import recall
from auvsym.ocp.library import library_key
from auvsym.ocp.plan import _problem, plan


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """The remembered plans in a fresh folder (the compiled code stays in the shared cache)."""
    monkeypatch.setattr(recall, "records_dir", lambda: tmp_path / "records")
    return tmp_path / "records"


@pytest.fixture(scope="module")
def small():
    return ocp.load_scenario("vertical_plane").with_changes(discretisation={"intervals": 30})


@pytest.fixture(scope="module")
def cold(small):
    return plan(small, guard=None)


def test_a_remembered_plan_re_solves_to_the_same_optimum_in_a_few_iterations(small, cold, cache):
    assert recall.recall(small) == (None, "")  # nothing remembered yet
    assert recall.remember(small, cold).parent == cache
    warm, note = recall.recall(small)
    assert note == "warm-started from the remembered plan of this request"
    assert warm.verdict == "solved" and warm.problem.N == cold.problem.N
    assert warm.iterations < cold.iterations / 2
    assert abs(warm.solution.cost - cold.solution.cost) <= 1e-6 * abs(cold.solution.cost)
    # another start is another request: nothing is recalled for it
    moved = small.with_changes(initial={"along": small.initial["along"] - 1.0})
    assert recall.recall(moved) == (None, "")


def test_a_plan_of_another_problem_or_a_damaged_file_falls_back_to_the_cold_path(small, cold, cache):
    path = recall.remember(small, cold)
    record = recall.Record.read(path)
    stale = recall.Record(record.request, "0" * 64, record.intervals, record.funnel, record.w, record.lam_g,
                          record.lam_x)
    path.write_bytes(stale.to_bytes())
    result, note = recall.recall(small)
    assert result is None and "solved on another problem" in note
    path.write_bytes(b"not a plan")
    result, note = recall.recall(small)
    assert result is None and note == f"the plan file {path} is unreadable (no warm start); solving afresh"


def test_the_bundled_default_plan_belongs_to_todays_default_problem():
    """Fails when the vehicle table, the model or the default scenario changed since the shipped plan was
    solved: regenerate it with ``python -m auvsym.ocp.recall default``."""
    scenario = ocp.load_scenario("default")
    record = recall.Record.read(recall.bundled_path(scenario))
    assert record is not None and record.request == recall.request_key(scenario), \
        "regenerate: python -m auvsym.ocp.recall default"
    problem = _problem(scenario, record.intervals, record.funnel)
    assert record.problem_key == library_key(problem)
    assert record.w.shape == (problem.layout.size,) and np.all(np.isfinite(record.w))


def test_cli_dock_remembers_its_plan_and_cold_ignores_it(tmp_path, cache, capsys):
    args = ["dock", "vertical_plane", "--no-plot", "--plot", str(tmp_path / "plots")]
    assert auvsym.cli.main(args) == 0
    assert "warm start" not in capsys.readouterr().out
    assert auvsym.cli.main(args) == 0
    assert "warm-started from the remembered plan of this request" in capsys.readouterr().out
    assert auvsym.cli.main([*args, "--cold"]) == 0
    assert "warm start" not in capsys.readouterr().out


def test_cli_dock_runs_when_its_plan_cannot_be_remembered(tmp_path, monkeypatch, capsys):
    blocked = tmp_path / "a file"
    blocked.write_text("")
    monkeypatch.setattr(recall, "records_dir", lambda: blocked / "records")  # a folder inside a file: no write
    assert auvsym.cli.main(["dock", "vertical_plane", "--no-plot", "--plot", str(tmp_path / "plots")]) == 0
    assert "auvsym dock: warning: the plan is not remembered for the next run" in capsys.readouterr().err
    assert (tmp_path / "plots" / "trajectory.csv").exists()
