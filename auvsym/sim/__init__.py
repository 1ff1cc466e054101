"""Closed-loop simulation: the seed's autopilots, command replay from CSV logs, currents, waypoints.

``simulate(model, commands_or_mission, duration=..., dt=0.01) -> SimResult``; the closed loop runs as
compiled CasADi code (see :mod:`auvsym.sim.loop`).
"""

from .autopilots import DEPTH_CONTROLS, HEADING_CONTROLS, AutopilotConfig
from .commands import COMMAND_COLUMNS, TRACK_COLUMNS, Log, LogError, Schedule, read_log
from .environment import Current
from .guidance import Waypoints
from .mission import Mission, MissionError, load_mission
from .results import SimResult
from .simulate import BatchResult, SimulationWarning, simulate, simulate_batch

__all__ = ["AutopilotConfig", "DEPTH_CONTROLS", "HEADING_CONTROLS", "COMMAND_COLUMNS", "TRACK_COLUMNS", "Log",
           "LogError", "Schedule", "read_log", "Current", "Waypoints", "Mission", "MissionError", "load_mission",
           "SimResult", "BatchResult", "SimulationWarning", "simulate", "simulate_batch"]
