"""Ocean current: constant, varying in time, varying with depth, or the sum of a time series and a depth profile.

The current is a NED velocity [m/s] fed to the model's ``current_*`` inputs, so it enters the
hydrodynamic terms through the relative velocity (seed future-work item 2; Fossen 2011 sec. 10.3).
The time part is held (zero order) on the simulation grid; the depth part is interpolated linearly
in the generated closed loop from the vehicle's depth at each step (held outside the table's range).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Current"]


@dataclass(frozen=True)
class Current:
    """NED ocean current ``c(t, z) = c_time(t) + c_depth(z)`` [m/s].

    Parameters
    ----------
    times : array_like, shape (n,), optional
        Sample times [s] of the time part (strictly increasing); default one sample at t = 0.
    velocities : array_like, shape (n, 3) or (3,)
        NED current (north, east, down) [m/s] at ``times``; a single triple is a constant current.
    depths : array_like, shape (k,), optional
        Depth breakpoints [m, NED positive down], strictly increasing, of the depth profile.
    profile : array_like, shape (k, 3), optional
        NED current added at ``depths`` [m/s].
    """

    times: np.ndarray | None = None
    velocities: np.ndarray | None = None
    depths: np.ndarray | None = None
    profile: np.ndarray | None = None

    def __post_init__(self):
        velocities = np.zeros((1, 3)) if self.velocities is None else np.asarray(self.velocities, dtype=float)
        velocities = np.atleast_2d(velocities)
        times = np.zeros(1) if self.times is None else np.atleast_1d(np.asarray(self.times, dtype=float))
        if velocities.shape != (times.size, 3):
            raise ValueError(f"current velocities must have shape ({times.size}, 3), got {velocities.shape}")
        if np.any(np.diff(times) <= 0) or not np.all(np.isfinite(velocities)):
            raise ValueError("current times must be strictly increasing and velocities finite")
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "velocities", velocities)
        if (self.depths is None) != (self.profile is None):
            raise ValueError("a current depth profile needs both depths and profile")
        if self.depths is not None:
            depths = np.atleast_1d(np.asarray(self.depths, dtype=float))
            profile = np.atleast_2d(np.asarray(self.profile, dtype=float))
            if profile.shape != (depths.size, 3) or np.any(np.diff(depths) <= 0):
                raise ValueError(f"current profile must have shape ({depths.size}, 3) at strictly increasing depths")
            object.__setattr__(self, "depths", depths)
            object.__setattr__(self, "profile", profile)

    @classmethod
    def constant(cls, north: float = 0.0, east: float = 0.0, down: float = 0.0) -> Current:
        """A current constant in time and depth.

        Parameters
        ----------
        north, east, down : float
            NED components [m/s] (3DOF models: ``east`` must be 0).
        """
        return cls(velocities=[north, east, down])

    @property
    def n_profile(self) -> int:
        """Number of depth breakpoints (0 without a depth profile)."""
        return 0 if self.depths is None else int(self.depths.size)

    def time_part(self, t: np.ndarray) -> np.ndarray:
        """Time part held at times ``t``, shape (len(t), 3) [m/s]."""
        index = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, None)
        return self.velocities[index]

    def depth_part(self, z: np.ndarray) -> np.ndarray:
        """Depth part at depths ``z`` [m], shape (len(z), 3) [m/s] (numpy twin of the generated law)."""
        z = np.atleast_1d(np.asarray(z, dtype=float))
        if self.depths is None:
            return np.zeros((z.size, 3))
        return np.stack([np.interp(z, self.depths, self.profile[:, i]) for i in range(3)], axis=1)
