"""Ctrl-C during a long run keeps what was computed: ``simulate`` returns the finished blocks and
``auvsym simulate`` writes them (--out); ``auvsym dock-study`` writes the finished runs; both exit 130.
The interrupt is raised from a patched compiled block or docking run, where a real Ctrl-C lands."""

from __future__ import annotations

import json

import numpy as np
import pytest

from auvsym.cli import main
from auvsym.plant import ClosedLoop
from auvsym.sim import SimulationWarning, simulate

BLOCK = 5000  # simulate's default block (steps per compiled call)


def _interrupt_on_call(monkeypatch, call: int) -> None:
    """Make the ``call``-th compiled call of the closed-loop engine raise KeyboardInterrupt (as Ctrl-C would)."""
    real, calls = ClosedLoop._run_chunk, []

    def run_chunk(self, *args):
        calls.append(1)
        if len(calls) == call:
            raise KeyboardInterrupt
        return real(self, *args)

    monkeypatch.setattr(ClosedLoop, "_run_chunk", run_chunk)


def test_simulate_returns_the_blocks_done(model6, monkeypatch):
    commands = {"rpm": 1500, "depth_cmd": 5.0}
    complete = simulate(model6, commands, duration=200.0, initial={"speed": 1.5, "depth": 5.0})
    _interrupt_on_call(monkeypatch, 3)
    with pytest.warns(SimulationWarning, match="interrupted"):
        partial = simulate(model6, commands, duration=200.0, initial={"speed": 1.5, "depth": 5.0})
    assert partial.status == "interrupted" and "t = 100 s" in partial.message
    assert partial.time[-1] == pytest.approx(2 * BLOCK * 0.01) and len(partial.time) == 2 * BLOCK + 1
    np.testing.assert_array_equal(partial.states, complete.states[:2 * BLOCK + 1])
    np.testing.assert_array_equal(partial.inputs[:-1], complete.inputs[:2 * BLOCK])


def test_simulate_interrupted_in_the_first_block_keeps_the_initial_state(model6, monkeypatch):
    _interrupt_on_call(monkeypatch, 1)
    with pytest.warns(SimulationWarning, match="interrupted"):
        result = simulate(model6, {"rpm": 1500}, duration=100.0, initial={"speed": 1.2, "depth": 3.0})
    assert result.status == "interrupted" and len(result.time) == 1
    assert result.final_state["u"] == 1.2 and result.final_state["z"] == 3.0


def test_cli_writes_the_partial_run_and_exits_130(tmp_path, monkeypatch, capsys):
    mission = tmp_path / "long.toml"
    mission.write_text('duration = 200\n[initial]\nspeed = 1.5\ndepth = 5\n[commands]\nrpm = 1500\ndepth_cmd = 5\n',
                       encoding="utf-8")
    out = tmp_path / "partial.csv"
    _interrupt_on_call(monkeypatch, 4)
    with pytest.warns(SimulationWarning, match="interrupted"):
        code = main(["simulate", str(mission), "--out", str(out)])
    assert code == 130
    captured = capsys.readouterr()
    summary = json.loads(captured.out)
    assert summary["status"] == "interrupted" and summary["time_s"] == pytest.approx(150.0)
    assert captured.err.count("\n") == 1 and "interrupted" in captured.err
    rows = out.read_text(encoding="utf-8").splitlines()
    assert len(rows) == 1 + 3 * BLOCK + 1  # header, then t = 0 ... 150 s
    assert float(rows[-1].split(",")[0]) == pytest.approx(150.0)


@pytest.mark.slow
def test_dock_study_writes_the_runs_done_and_exits_130(tmp_path, monkeypatch, capsys):
    import auvsym.ocp.study

    real, calls = auvsym.ocp.study.run_case, []

    def run_case(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(auvsym.ocp.study, "run_case", run_case)
    out = tmp_path / "study.csv"
    code = main(["dock-study", "vertical_plane", "--runs", "3", "--seed", "1", "--out", str(out)])
    assert code == 130 and len(calls) == 2
    captured = capsys.readouterr()
    assert "1 runs" in captured.out  # the summary of the finished run
    assert captured.err.splitlines()[-1] == "auvsym dock-study: interrupted after 1 of 3 runs"  # after tqdm's bar
    rows = out.read_text().splitlines()
    assert len(rows) == 2 and rows[0].startswith("index,range,bearing") and rows[1].startswith("0,")


def test_dock_study_interrupted_before_any_run_writes_nothing(tmp_path, monkeypatch, capsys):
    import auvsym.ocp.study

    def run_case(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(auvsym.ocp.study, "run_case", run_case)
    out = tmp_path / "study.csv"
    assert main(["dock-study", "vertical_plane", "--runs", "3", "--out", str(out)]) == 130
    assert not out.exists() and "interrupted" in capsys.readouterr().err
