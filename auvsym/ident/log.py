"""Minimal reader of logged missions (CSV) for identification.

The format is the contract shared with the simulation's log importer: a header row, a ``time``
column [s] strictly increasing; command columns, any subset of ``rpm`` (propeller RPM),
``depth_cmd`` [m], ``rudder_deg``, ``stern_deg``, ``vctt_rpm`` (both VCTTs) or
``vctt_fwd_rpm``/``vctt_aft_rpm``, ``hctt_fwd_rpm``, ``hctt_aft_rpm``; measured track columns, any
subset of ``depth`` [m, NED, positive down], ``pitch_deg``, ``heading_deg``, ``speed`` [m/s].
Degrees are converted to radians here, once. Missing command columns mean a zero command.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import AuvsymError
from ..io import atomic_write_text

__all__ = ["MissionLog", "LogError", "read_log", "write_log", "COMMAND_COLUMNS", "TRACK_COLUMNS", "ACTUATOR_OF_COMMAND"]

#: Command columns -> (actuator inputs of the model it drives, factor from file units to model units).
ACTUATOR_OF_COMMAND: dict[str, tuple[tuple[str, ...], float]] = {
    "rpm": (("n_prop",), 1.0),
    "stern_deg": (("delta_s",), math.pi / 180.0),
    "rudder_deg": (("delta_r",), math.pi / 180.0),
    "vctt_rpm": (("n_vctt_fwd", "n_vctt_aft"), 1.0),
    "vctt_fwd_rpm": (("n_vctt_fwd",), 1.0),
    "vctt_aft_rpm": (("n_vctt_aft",), 1.0),
    "hctt_fwd_rpm": (("n_hctt_fwd",), 1.0),
    "hctt_aft_rpm": (("n_hctt_aft",), 1.0),
}
COMMAND_COLUMNS = ("depth_cmd", *ACTUATOR_OF_COMMAND)
#: Track columns -> (model state they measure, factor from file units to model units).
TRACK_COLUMNS: dict[str, tuple[str, float]] = {
    "depth": ("z", 1.0),
    "pitch_deg": ("theta", math.pi / 180.0),
    "heading_deg": ("psi", math.pi / 180.0),
    "speed": ("u", 1.0),
}
_MAX_BYTES = 200_000_000


class LogError(AuvsymError, ValueError):
    """A mission log is malformed (names the file, row and column)."""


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

    def slice(self, start: float, stop: float) -> MissionLog:
        """The samples with ``start <= time <= stop`` [s] (a new log)."""
        keep = (self.time >= start) & (self.time <= stop)
        if keep.sum() < 2:
            raise LogError(f"{self.source}: fewer than 2 samples between t = {start:g} s and {stop:g} s")
        return MissionLog(self.time[keep], {k: v[keep] for k, v in self.actuators.items()},
                          {k: v[keep] for k, v in self.track.items()}, f"{self.source}[{start:g}:{stop:g} s]")


def read_log(path: str | Path) -> MissionLog:
    """Read a mission log CSV (see the module docstring for the columns).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    MissionLog

    Raises
    ------
    LogError
        Unknown or duplicate column, no ``time`` or no track column, a non-numeric or non-finite
        value (naming row and column), ``time`` not strictly increasing, or both ``vctt_rpm`` and
        ``vctt_fwd_rpm``/``vctt_aft_rpm``.
    """
    path = Path(path)
    if not path.is_file():
        raise LogError(f"{path}: no such file")
    if path.stat().st_size > _MAX_BYTES:
        raise LogError(f"{path}: larger than {_MAX_BYTES} bytes")
    with path.open(newline="", encoding="utf-8") as handle:
        rows = list(csv.reader(handle))
    columns = _table(rows, str(path))
    return _to_log(columns, str(path))


def _table(rows: list[list[str]], label: str) -> dict[str, np.ndarray]:
    """Numeric columns of a CSV with a header row; rows are numbered as in the file (header = 1)."""
    if not rows:
        raise LogError(f"{label}: empty file (expected a header row)")
    header = [name.strip() for name in rows[0]]
    allowed = ("time", *COMMAND_COLUMNS, *TRACK_COLUMNS)
    for name in header:
        if name not in allowed:
            raise LogError(f"{label}: unknown column {name!r}; allowed: {', '.join(allowed)}")
    duplicates = {name for name in header if header.count(name) > 1}
    if duplicates:
        raise LogError(f"{label}: duplicate column(s) {', '.join(sorted(duplicates))}")
    data = np.empty((len(rows) - 1, len(header)))
    for i, row in enumerate(rows[1:]):
        if len(row) != len(header):
            raise LogError(f"{label}: row {i + 2} has {len(row)} fields, the header has {len(header)}")
        for j, text in enumerate(row):
            try:
                value = float(text)
            except ValueError:
                raise LogError(f"{label}: row {i + 2}, column {header[j]!r}: not a number ({text!r})") from None
            if not math.isfinite(value):
                raise LogError(f"{label}: row {i + 2}, column {header[j]!r}: not finite ({text!r})")
            data[i, j] = value
    return {name: data[:, j] for j, name in enumerate(header)}


def _to_log(columns: dict[str, np.ndarray], label: str) -> MissionLog:
    if "time" not in columns:
        raise LogError(f"{label}: missing column 'time' [s]")
    time = columns["time"]
    if len(time) < 2:
        raise LogError(f"{label}: needs at least 2 data rows, got {len(time)}")
    steps = np.diff(time)
    if (steps <= 0).any():
        row = int(np.argmax(steps <= 0)) + 3
        raise LogError(f"{label}: row {row}, column 'time': not strictly increasing "
                       f"({time[row - 3]:g} then {time[row - 2]:g} s)")
    if "vctt_rpm" in columns and ({"vctt_fwd_rpm", "vctt_aft_rpm"} & set(columns)):
        raise LogError(f"{label}: give either vctt_rpm (both VCTTs) or vctt_fwd_rpm/vctt_aft_rpm, not both")
    actuators = {}
    for name, (inputs, factor) in ACTUATOR_OF_COMMAND.items():
        if name in columns:
            for actuator in inputs:
                actuators[actuator] = columns[name] * factor
    track = {state: columns[name] * factor for name, (state, factor) in TRACK_COLUMNS.items() if name in columns}
    if not track:
        raise LogError(f"{label}: no measured track column; give at least one of {', '.join(TRACK_COLUMNS)}")
    if "psi" in track:
        track["psi"] = np.unwrap(track["psi"])
    return MissionLog(time=time, actuators=actuators, track=track, source=label)


def write_log(path: str | Path, log: MissionLog) -> Path:
    """Write ``log`` as CSV in the contract's columns and file units (degrees, RPM), atomically.

    Both VCTTs are written as ``vctt_fwd_rpm`` and ``vctt_aft_rpm``; heading is written unwrapped.
    """
    columns = {"time": log.time}
    for name, (inputs, factor) in ACTUATOR_OF_COMMAND.items():
        if name != "vctt_rpm" and inputs[0] in log.actuators:
            columns[name] = log.actuators[inputs[0]] / factor
    for name, (state, factor) in TRACK_COLUMNS.items():
        if state in log.track:
            columns[name] = log.track[state] / factor
    names = list(columns)
    lines = [",".join(names)]
    lines += [",".join(repr(float(columns[n][i])) for n in names) for i in range(len(log.time))]
    return atomic_write_text(path, "\n".join(lines) + "\n")
