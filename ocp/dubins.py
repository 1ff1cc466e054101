"""Shortest turn-straight-turn paths between two planar poses (Dubins paths of the CSC family).

A pose is ``(x, y, course)`` in any planar frame whose angles run from the first axis towards the
second (the dock frame: along, lateral; NED: north, east). A path turns on a circle of radius ``r1``,
follows the common tangent and turns on a circle of radius ``r2`` into the goal pose. Dubins (1957)
showed that the shortest bounded-curvature path is CSC or CCC; the CCC words are only shorter when the
two poses are closer than about four radii, and a CSC path always exists, so the four CSC words
(LSL, LSR, RSL, RSR) are enough for a guess. Two radii (not Dubins' one) let the first turn be flown
at the start speed and the last at the slower approach speed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["PlanarPath", "csc_paths", "shortest_csc_path"]

_TWO_PI = 2.0 * math.pi
_FULL_TURN_TOLERANCE = 1e-9  # rad: a turn this close to a full circle is a turn of 0 (rounding)


@dataclass(frozen=True)
class PlanarPath:
    """A turn-straight-turn path.

    Attributes
    ----------
    start : tuple of float
        ``(x, y, course)`` [m, m, rad] where the path starts.
    turns : tuple of int
        Turn directions of the two arcs: +1 turns towards increasing course, -1 towards decreasing.
    radii : tuple of float
        Arc radii [m].
    arcs : tuple of float
        Turned angles of the two arcs [rad], in [0, 2 pi).
    straight : float
        Length of the tangent segment [m].
    """

    start: tuple[float, float, float]
    turns: tuple[int, int]
    radii: tuple[float, float]
    arcs: tuple[float, float]
    straight: float

    @property
    def length(self) -> float:
        """Total length [m]."""
        return self.radii[0] * self.arcs[0] + self.straight + self.radii[1] * self.arcs[1]

    def sample(self, spacing: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Points every ``spacing`` m or closer (each piece's ends included).

        Parameters
        ----------
        spacing : float
            Largest arc length [m] between two points, positive.

        Returns
        -------
        s, x, y, course : numpy.ndarray, shape (M,)
            Arc length [m], position [m] and course [rad] (continuous: not wrapped to a 2 pi range).
        """
        x0, y0, course0 = self.start
        pieces = [(self.turns[0], self.radii[0], self.radii[0] * self.arcs[0]), (0, 0.0, self.straight),
                  (self.turns[1], self.radii[1], self.radii[1] * self.arcs[1])]
        s_all, x_all, y_all, c_all = [np.zeros(1)], [np.array([x0])], [np.array([y0])], [np.array([course0])]
        s_end, x, y, course = 0.0, x0, y0, course0
        for turn, radius, length in pieces:
            if length <= 0.0:
                continue
            sigma = np.linspace(0.0, length, max(2, math.ceil(length / spacing) + 1))[1:]
            if turn == 0:
                xs, ys, cs = x + sigma * math.cos(course), y + sigma * math.sin(course), np.full_like(sigma, course)
            else:  # centre at radius along the normal (-sin, cos) times the turn direction
                cx, cy = x - turn * radius * math.sin(course), y + turn * radius * math.cos(course)
                cs = course + turn * sigma / radius
                xs, ys = cx + turn * radius * np.sin(cs), cy - turn * radius * np.cos(cs)
            s_all.append(s_end + sigma)
            x_all.append(xs)
            y_all.append(ys)
            c_all.append(cs)
            s_end, x, y, course = s_end + length, float(xs[-1]), float(ys[-1]), float(cs[-1])
        return tuple(np.concatenate(parts) for parts in (s_all, x_all, y_all, c_all))


def _turned(angle: float) -> float:
    """``angle`` wrapped to [0, 2 pi), a rounding error short of a full turn counting as 0."""
    angle %= _TWO_PI
    return 0.0 if _TWO_PI - angle < _FULL_TURN_TOLERANCE else angle


def csc_paths(start: Sequence[float], goal: Sequence[float], r1: float, r2: float) -> list[PlanarPath]:
    """The (up to four) CSC paths from pose ``start`` to pose ``goal`` with arc radii ``r1``, ``r2``.

    The tangent leaving circle 1 (centre ``c1``, direction ``d1``) at course ``theta`` touches it at
    ``c1 - d1 r1 n(theta)`` with ``n = (-sin, cos)``; arriving on circle 2 it touches at ``c2 - d2 r2 n``.
    The segment between the two must be along ``t(theta) = (cos, sin)``, so
    ``(c2 - c1) . n(theta) = d2 r2 - d1 r1`` and its length is ``(c2 - c1) . t(theta) >= 0``: one course
    per word when the circles are far enough apart, none otherwise (inner tangents of overlapping circles).

    Parameters
    ----------
    start, goal : sequence of float, length 3
        Poses ``(x, y, course)`` [m, m, rad] where the path starts and where it ends.
    r1, r2 : float
        Radii [m] of the first and of the last turn, positive.

    Returns
    -------
    list of PlanarPath
        One path per word (LSL, LSR, RSL, RSR) that exists, each ending exactly in ``goal``; arcs in
        [0, 2 pi) (no path turns a full circle more than it must).

    Raises
    ------
    ValueError
        ``r1`` or ``r2`` is not positive.
    """
    if r1 <= 0 or r2 <= 0:
        raise ValueError(f"turn radii must be positive, not {r1} and {r2} m")
    xs, ys, cs = (float(v) for v in start)
    xg, yg, cg = (float(v) for v in goal)
    paths = []
    for d1 in (1, -1):
        for d2 in (1, -1):
            c1 = np.array([xs - d1 * r1 * math.sin(cs), ys + d1 * r1 * math.cos(cs)])
            c2 = np.array([xg - d2 * r2 * math.sin(cg), yg + d2 * r2 * math.cos(cg)])
            gap = c2 - c1
            distance = float(np.hypot(*gap))
            offset = d2 * r2 - d1 * r1
            if distance < 1e-12 or abs(offset) > distance:
                continue
            theta = math.atan2(gap[1], gap[0]) - math.asin(offset / distance)
            straight = float(gap @ [math.cos(theta), math.sin(theta)])
            arcs = (_turned(d1 * (theta - cs)), _turned(d2 * (cg - theta)))
            paths.append(PlanarPath(start=(xs, ys, cs), turns=(d1, d2), radii=(r1, r2), arcs=arcs,
                                    straight=max(straight, 0.0)))
    return paths


def shortest_csc_path(start: Sequence[float], goal: Sequence[float], r1: float, r2: float) -> PlanarPath:
    """The shortest of :func:`csc_paths`.

    With equal radii one always exists (the outer tangents of two circles); with unequal radii the outer
    tangents are missing when one turning circle lies inside the other.

    Parameters
    ----------
    start, goal : sequence of float, length 3
        Poses ``(x, y, course)`` [m, m, rad] where the path starts and where it ends.
    r1, r2 : float
        Radii [m] of the first and of the last turn, positive.

    Returns
    -------
    PlanarPath
        The path of least :attr:`PlanarPath.length`.

    Raises
    ------
    ValueError
        ``r1`` or ``r2`` is not positive, or no CSC path exists.
    """
    return min(csc_paths(start, goal, r1, r2), key=lambda path: path.length)
