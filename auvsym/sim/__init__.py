"""Closed-loop simulation: the seed's autopilots, command replay from CSV logs, currents, waypoints.

``simulate(model, commands_or_mission, duration=..., dt=0.01) -> SimResult``; the closed loop runs as
compiled CasADi code (see :mod:`auvsym.sim.loop`). The names below are imported from their modules on
first use (:mod:`auvsym.lazy`).
"""

from typing import TYPE_CHECKING

from ..lazy import attach

__all__ = ["AutopilotConfig", "DEPTH_CONTROLS", "HEADING_CONTROLS", "COMMAND_COLUMNS", "TRACK_COLUMNS", "Log",
           "LogError", "Schedule", "read_log", "Current", "Waypoints", "Mission", "MissionError", "load_mission",
           "SimResult", "BatchResult", "SimulationWarning", "simulate", "simulate_batch"]

__getattr__, __dir__ = attach(globals(), {
    "AutopilotConfig": ".autopilots", "DEPTH_CONTROLS": ".autopilots", "HEADING_CONTROLS": ".autopilots",
    "COMMAND_COLUMNS": ".commands", "TRACK_COLUMNS": ".commands", "Log": ".commands", "LogError": ".commands",
    "Schedule": ".commands", "read_log": ".commands", "Current": ".environment", "Waypoints": ".guidance",
    "Mission": ".mission", "MissionError": ".mission", "load_mission": ".mission", "SimResult": ".results",
    "BatchResult": ".simulate", "SimulationWarning": ".simulate", "simulate": ".simulate",
    "simulate_batch": ".simulate"})

if TYPE_CHECKING:
    from .autopilots import DEPTH_CONTROLS, HEADING_CONTROLS, AutopilotConfig
    from .commands import COMMAND_COLUMNS, TRACK_COLUMNS, Log, LogError, Schedule, read_log
    from .environment import Current
    from .guidance import Waypoints
    from .mission import Mission, MissionError, load_mission
    from .results import SimResult
    from .simulate import BatchResult, SimulationWarning, simulate, simulate_batch
