"""The README's quick start: its main job, ``auvsym dock`` on the bundled default scenario, runs end to end."""

import csv
import re

import pytest

from auvsym.cli import main
from auvsym.ocp import load_scenario

FIGURES = ("path3d.png", "funnel.png", "alignment.png", "speed.png", "actuators.png", "ctt_vs_fins.png")


@pytest.mark.slow
def test_dock_default_scenario_writes_trajectory_figures_and_captures(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    plots = tmp_path / "plots"
    assert main(["dock", "--plot", str(plots)]) == 0
    out = capsys.readouterr().out

    closed_loop = [line for line in out.splitlines() if line.startswith("closed loop (TVLQR)")]
    assert len(closed_loop) == 1 and closed_loop[0].endswith("(captured)"), out
    # the whole hull stayed inside the funnel, planned and flown, and the output says how far from the wall
    clearances = re.findall(r"^(plan|closed loop): min hull clearance ([+-][0-9.]+) cm", out, re.MULTILINE)
    assert [kind for kind, _ in clearances] == ["plan", "closed loop"], out
    assert all(float(value) >= 0 for _, value in clearances), out
    # which actuators sat on their limits, in the plan (85 % of them) and in closed loop
    assert re.search(r"^plan at its actuator limits \(85% of each\): ", out, re.MULTILINE), out
    assert "closed loop: " in out and "at its actuator limits: " in out
    intervals = int(re.search(r"N = (\d+),", out).group(1))  # the horizon is sized by the approach

    scenario = load_scenario("default")
    with open(plots / "trajectory.csv", newline="", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == intervals + 1  # one row per node
    first, last = ({key: float(value) for key, value in row.items()} for row in (rows[0], rows[-1]))
    assert first["t [s]"] == 0.0 and last["t [s]"] > 0
    # The plan starts where the scenario says and ends in the dock plane, on the axis, slow enough.
    assert abs(first["along [m]"] - scenario.initial["along"]) < 1e-6
    assert abs(first["lateral [m]"] - scenario.initial["lateral"]) < 1e-6
    assert abs(last["along [m]"]) < 1e-6
    assert abs(last["lateral [m]"]) <= scenario.terminal["lateral_tol"] + 1e-6
    assert abs(last["vertical [m]"]) <= scenario.terminal["vertical_tol"] + 1e-6
    # The entry bound is on the ground speed along the axis; body u differs from it by the attitude.
    assert last["u [m/s]"] <= scenario.terminal["speed_max"] + 0.01

    for name in FIGURES:
        data = (plots / name).read_bytes()
        assert data.startswith(b"\x89PNG\r\n\x1a\n") and len(data) > 10_000, name
