"""Ctrl-C during a parallel study keeps the runs finished before it (as the serial study does).

No real signal (its timing would race the runs): the parent's Ctrl-C is a patched ``as_completed``
that raises after the first finished run, the workers' Ctrl-C (a terminal sends it to the whole
process group) a module-level, hence picklable, worker function that raises once the parent was
interrupted. A marker file orders the two across processes."""

import os
import time
from pathlib import Path

import pytest

import auvsym.ocp.study
from auvsym import ocp
from auvsym.ocp.study import StudyOptions, run_study, sample_cases

_MARKER = "AUVSYM_TEST_STUDY_INTERRUPTED"
_real_run_case = ocp.study.run_case
OPTIONS = StudyOptions(range=(15.0, 20.0), depth_offset=1.0, speed=(0.8, 1.0), current_speed=0.05)


@pytest.fixture(scope="module")
def small():
    return ocp.load_scenario("vertical_plane").with_changes(discretisation={"intervals": 30})


def _case_0_then_ctrl_c(scenario, case, options):
    """Case 0 runs; every other case waits for the parent's interrupt and then gets the Ctrl-C itself."""
    marker = Path(os.environ[_MARKER])
    with open(marker.with_suffix(".started"), "a", encoding="utf-8") as started:
        started.write(f"{case['index']}\n")
    if case["index"] == 0:
        return _real_run_case(scenario, case, options)
    while not marker.exists():
        time.sleep(0.01)
    raise KeyboardInterrupt


def test_parallel_study_interrupted_keeps_the_finished_run(small, tmp_path, monkeypatch, capsys):
    marker = tmp_path / "interrupted"
    monkeypatch.setenv(_MARKER, str(marker))
    monkeypatch.setattr(auvsym.ocp.study, "run_case", _case_0_then_ctrl_c)
    real_as_completed = ocp.study.as_completed

    def ctrl_c_after_the_first_run(futures):
        for future in real_as_completed(futures):
            yield future
            marker.touch()
            raise KeyboardInterrupt

    monkeypatch.setattr(auvsym.ocp.study, "as_completed", ctrl_c_after_the_first_run)
    result = run_study(small, runs=4, seed=4, workers=2, options=OPTIONS, progress=True)
    assert result.interrupted and [c["index"] for c in result.cases] == [0]
    expected = _real_run_case(small, sample_cases(small, 4, seed=4, options=OPTIONS)[0], OPTIONS)
    for key in ("range", "converged", "captured", "iterations", "controller"):
        assert result.cases[0][key] == expected[key], key
    # each worker stopped on its first interrupted case: the fourth case, queued behind them, never started
    started = sorted(int(line) for line in marker.with_suffix(".started").read_text().split())
    assert started == [0, 1, 2]
    assert "docking runs" in capsys.readouterr().err  # the progress bar of the parallel path


def _ctrl_c(scenario, case, options):
    """Every case waits for the parent's interrupt and then gets the Ctrl-C itself."""
    marker = Path(os.environ[_MARKER])
    while not marker.exists():
        time.sleep(0.01)
    raise KeyboardInterrupt


def test_parallel_study_interrupted_before_any_run_raises(small, tmp_path, monkeypatch):
    marker = tmp_path / "interrupted"
    monkeypatch.setenv(_MARKER, str(marker))
    monkeypatch.setattr(auvsym.ocp.study, "run_case", _ctrl_c)

    def ctrl_c_at_once(futures):
        marker.touch()
        raise KeyboardInterrupt
        yield  # a generator, like as_completed

    monkeypatch.setattr(auvsym.ocp.study, "as_completed", ctrl_c_at_once)
    with pytest.raises(KeyboardInterrupt):  # nothing to keep: as the serial study, the interrupt goes on
        run_study(small, runs=3, seed=4, workers=2, options=OPTIONS)
