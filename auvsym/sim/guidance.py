"""Waypoint guidance: line-of-sight heading and a depth schedule along each leg (seed future-work item 5).

Waypoints are local NED (north, east, depth) [m] or latitude/longitude [deg] plus depth, converted
to local NED about an origin with the flat-earth approximation (equirectangular, WGS-84 mean radius;
good to well under a metre over the few kilometres of an AUV mission).

Law (Fossen 2011 sec. 10.3.2, lookahead-based LOS): on the leg from waypoint k-1 to k with path angle
alpha, cross-track error e and along-track distance s, ``psi_d = alpha + atan(-e / Delta)``; the
depth command moves linearly from the depth of k-1 to that of k with s. Waypoint k counts as reached
inside the acceptance radius or once s passes the leg's length; the mission ends at the last one.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

__all__ = ["Waypoints", "EARTH_RADIUS", "latlon_to_ned", "los_guidance"]

EARTH_RADIUS = 6371008.8  #: m, mean Earth radius (IUGG)


def latlon_to_ned(lat_deg: ArrayLike, lon_deg: ArrayLike, origin_lat_deg: float,
                  origin_lon_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Flat-earth north and east offsets [m] of points from an origin, all in degrees.

    Parameters
    ----------
    lat_deg, lon_deg : array_like, shape (n,)
        Latitude and longitude of the points [deg].
    origin_lat_deg, origin_lon_deg : float
        Latitude and longitude of the origin [deg].

    Returns
    -------
    north, east : ndarray, shape (n,)
        [m]: equirectangular projection about the origin on a sphere of radius :data:`EARTH_RADIUS`.
    """
    lat0 = np.deg2rad(origin_lat_deg)
    north = np.deg2rad(np.asarray(lat_deg, dtype=float) - origin_lat_deg) * EARTH_RADIUS
    east = np.deg2rad(np.asarray(lon_deg, dtype=float) - origin_lon_deg) * EARTH_RADIUS * np.cos(lat0)
    return north, east


@dataclass(frozen=True)
class Waypoints:
    """Waypoints in local NED.

    Parameters
    ----------
    points : array_like, shape (n, 3)
        North, east, depth [m] (depth positive down), visited in order.
    """

    points: np.ndarray

    def __post_init__(self):
        points = np.atleast_2d(np.asarray(self.points, dtype=float))
        if points.ndim != 2 or points.shape[1] != 3 or points.shape[0] < 1 or not np.all(np.isfinite(points)):
            raise ValueError(f"waypoints must be finite (north, east, depth) rows, got shape {points.shape}")
        object.__setattr__(self, "points", points)

    @classmethod
    def from_latlon(cls, latlon_depth: ArrayLike, origin: tuple[float, float] | None = None) -> Waypoints:
        """Waypoints from latitude and longitude, by a flat-earth projection (:func:`latlon_to_ned`).

        Parameters
        ----------
        latlon_depth : array_like, shape (n, 3)
            Rows of (latitude [deg], longitude [deg], depth [m, positive down]).
        origin : (float, float), optional
            (latitude, longitude) [deg] of the local NED origin; default the first row.
        """
        rows = np.atleast_2d(np.asarray(latlon_depth, dtype=float))
        if rows.shape[1] != 3:
            raise ValueError("lat/lon waypoints need rows of (latitude_deg, longitude_deg, depth_m)")
        lat0, lon0 = (rows[0, 0], rows[0, 1]) if origin is None else origin
        north, east = latlon_to_ned(rows[:, 0], rows[:, 1], lat0, lon0)
        return cls(np.column_stack([north, east, rows[:, 2]]))

    def __len__(self) -> int:
        return self.points.shape[0]


def _select(index, table):
    """Row ``index`` (an SX holding an integer) of a list of SX triples, as one SX triple."""
    out = table[0]
    for i in range(1, len(table)):
        out = ca.if_else(index > i - 0.5, table[i], out)
    return out


def los_guidance(north: ca.SX, east: ca.SX, active: ca.SX, table: list[ca.SX], lookahead: ca.SX,
                 radius: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
    """LOS heading, depth command and waypoint switching (CasADi SX).

    Parameters
    ----------
    north, east : SX
        Vehicle position [m].
    active : SX
        Index of the waypoint being approached (1 ... n-1; row 0 is the start point).
    table : list of SX, each shape (3,)
        Start point then waypoints (north, east, depth).
    lookahead, radius : SX
        LOS look-ahead distance and acceptance radius [m].

    Returns
    -------
    heading_cmd, depth_cmd, active_next, done : SX
    """
    start, goal = _select(active - 1, table), _select(active, table)
    dn, de = goal[0] - start[0], goal[1] - start[1]
    length = ca.fmax(ca.sqrt(dn * dn + de * de), 1e-9)
    alpha = ca.atan2(de, dn)
    along = ((north - start[0]) * dn + (east - start[1]) * de) / length
    cross = (-(north - start[0]) * de + (east - start[1]) * dn) / length
    heading_cmd = alpha + ca.atan(-cross / lookahead)
    fraction = ca.fmin(ca.fmax(along / length, 0), 1)
    depth_cmd = start[2] + fraction * (goal[2] - start[2])
    distance = ca.sqrt((goal[0] - north) ** 2 + (goal[1] - east) ** 2)
    reached = ca.logic_or(distance < radius, along > length)
    last = len(table) - 1
    done = ca.logic_and(reached, active > last - 0.5)
    active_next = ca.if_else(ca.logic_and(reached, active < last - 0.5), active + 1, active)
    return heading_cmd, depth_cmd, active_next, done
