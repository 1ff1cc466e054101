"""Logged missions for identification: a parsed CSV mission log on one time grid, in model units.

The CSV contract, its parser, its column tables, its unit conversion and its :class:`LogError` are the
simulation's (:mod:`auvsym.sim.commands`); this module only turns a parsed
:class:`~auvsym.sim.commands.Log` into arrays by model input and state name. Depth and heading commands
(``depth_cmd``, ``heading_cmd_deg``) feed autopilots, which identification does not model: the actuator
commands are replayed open loop, and a command column missing from the log means a zero command.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..sim.commands import COMMAND_COLUMNS, TRACK_COLUMNS, Log, LogError, channel_si, channel_user, write_log
from ..sim.simulate import CHANNEL_ROWS

__all__ = ["MissionLog", "LogError", "ACTUATOR_OF_COMMAND", "STATE_OF_TRACK"]

#: Command column -> the model actuator inputs it drives (``vctt_rpm`` drives both VCTTs).
ACTUATOR_OF_COMMAND: dict[str, tuple[str, ...]] = {
    column: rows for column, rows in CHANNEL_ROWS.items()
    if column in COMMAND_COLUMNS and not {"depth_cmd", "heading_cmd"} & set(rows)}
#: Logged-track column -> the model state it measures (``speed`` through the water is taken as surge ``u``).
STATE_OF_TRACK: dict[str, str] = {"depth": "z", "pitch_deg": "theta", "heading_deg": "psi", "speed": "u"}


@dataclass(frozen=True)
class MissionLog:
    """A logged mission in model units.

    Attributes
    ----------
    time : ndarray, shape (n,)
        Sample times [s], strictly increasing.
    actuators : dict of str to ndarray, shape (n,)
        Actuator commands by model input name (``n_prop`` [RPM], ``delta_s`` [rad], ...), held
        constant from one sample to the next (zero-order hold).
    track : dict of str to ndarray, shape (n,)
        Measured states by model state name: ``z`` [m], ``theta`` [rad], ``psi`` [rad, unwrapped],
        ``u`` [m/s] (the logged ``speed`` is taken as the surge speed through the water).
    source : str
        File the log was read from.
    """

    time: np.ndarray
    actuators: dict
    track: dict
    source: str = "<memory>"

    def __len__(self) -> int:
        return len(self.time)

    @classmethod
    def from_log(cls, log: Log) -> MissionLog:
        """Sample a parsed CSV log on its time grid (every row time stamp) in model units.

        Each command channel is held from one of its samples to the next (zero-order hold; before
        its first sample, its first value). A track column is a measurement only where it was logged:
        at the other grid times it is NaN, and identification gives those samples no weight.

        Parameters
        ----------
        log : Log
            From :func:`auvsym.read_log`.

        Returns
        -------
        MissionLog
            In model units (SI, rad, RPM) on the log's time grid.

        Raises
        ------
        LogError
            No logged-track column, or fewer than 2 time stamps.
        """
        if not log.track:
            raise LogError(f"{log.path}: no measured track column; give at least one of {', '.join(TRACK_COLUMNS)}")
        channels = {**log.commands, **log.track}
        time = np.unique(np.concatenate([schedule.times for schedule in channels.values()]))
        if time.size < 2:
            raise LogError(f"{log.path}: needs at least 2 data rows, got {time.size}")
        actuators = {}
        for column, schedule in log.commands.items():
            values = channel_si(column, schedule.sample(time))
            for actuator in ACTUATOR_OF_COMMAND.get(column, ()):
                actuators[actuator] = values.copy()
        track = {}
        for column, schedule in log.track.items():
            values = np.full(time.shape, np.nan)
            measured = channel_si(column, schedule.values)
            if column == "heading_deg":
                measured = np.unwrap(measured)
            values[np.searchsorted(time, schedule.times)] = measured
            track[STATE_OF_TRACK[column]] = values
        return cls(time, actuators, track, source=log.path)

    def slice(self, start: float, stop: float) -> MissionLog:
        """The samples with ``start <= time <= stop`` [s] (a new log).

        Parameters
        ----------
        start, stop : float
            Time window [s], on the log's clock, both ends included.

        Returns
        -------
        MissionLog
            The kept samples; its source names the window.

        Raises
        ------
        LogError
            Fewer than 2 samples in the window.
        """
        keep = (self.time >= start) & (self.time <= stop)
        if keep.sum() < 2:
            raise LogError(f"{self.source}: fewer than 2 samples between t = {start:g} s and {stop:g} s")
        return MissionLog(self.time[keep], {k: v[keep] for k, v in self.actuators.items()},
                          {k: v[keep] for k, v in self.track.items()}, f"{self.source}[{start:g}:{stop:g} s]")

    def to_csv(self, path: str | Path) -> Path:
        """Write the log as a CSV mission log (contract columns, user units) with :func:`auvsym.sim.commands.write_log`.

        Both VCTTs are written as ``vctt_fwd_rpm`` and ``vctt_aft_rpm``; heading is written unwrapped.

        Parameters
        ----------
        path : str or Path
            The CSV file to write (atomically).

        Returns
        -------
        Path
            The file written.
        """
        columns = {column: channel_user(column, self.actuators[rows[0]])
                   for column, rows in ACTUATOR_OF_COMMAND.items() if len(rows) == 1 and rows[0] in self.actuators}
        columns.update({column: channel_user(column, self.track[state])
                        for column, state in STATE_OF_TRACK.items() if state in self.track})
        return write_log(path, self.time, columns)
