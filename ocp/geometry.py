"""The docking geometry of a scenario: the dock frame, the funnel wall, the vehicle's hull and the
alignment corridor, as constraints for the planner and as exact measurements of any path.

Frames: see :mod:`auvsym.ocp.scenario` (``along`` past the dock plane, ``lateral`` to starboard of
the axis, ``vertical`` down). ``d = -along`` is the distance to the dock plane.

The dock (in the half-plane of ``d`` and the distance ``r`` from the axis): a cone of half-angle
``alpha`` from the mouth radius ``r_m`` at the dock plane (``d = 0``) to ``R(L) = r_m + L tan(alpha)``
at its wide end (``d = L``), with a wall of thickness ``t = 1 m`` (:data:`WALL_THICKNESS`); past the
dock plane a tube of the mouth's radius (the dock's body), as long as the vehicle.

The hull: points on the vehicle's axis from the bow to the stern (body ``x`` of each,
:attr:`DockGeometry.stations`, the CB at 0) with the hull's radius ``rho`` (half the vehicle's ``D``,
the largest section: conservative for the tapered nose and tail). A point of the axis at
``(d, r)`` keeps the hull clear of the inside of the wall when ``r <= f_in(d)``, the exact inner
offset of the wall by ``rho`` (a C1 function, the offset of the tube, the mouth's rim and the cone)::

    f_in(d) = r_m - sqrt(rho^2 - min(max(d, 0), s)^2) + tan(alpha) max(d - s, 0),   s = rho sin(alpha)

and clear of its outside when ``r >= f_out(d) = r_m + d tan(alpha) + t + rho / cos(alpha)``. The
planner's forms of the funnel constraint (each ``>= 0`` where allowed, and each exactly the wall
inside the funnel's length ``d <= L``; the smooth transition is outside it only):

- ``"keep-out"``: ``f_in(d) + G max(d - L, 0)^3 - r`` [m]: the whole region beside the funnel is kept
  out of; beyond the wide end the cone opens by ``G = 10 m^-2`` times the cube of the distance;
- ``"wall"``: ``(r - f_in(d)) (r - f_out(d)) + W max(d - L, 0)^2`` [m^2]: only the wall is an obstacle
  (inside the cone or beyond the band; ``W = 10``): a vehicle may pass beside the funnel and come
  back through its mouth.

Both are planned with ``rho`` increased by the scenario's ``hull.clearance`` (a margin for the path
between the nodes). ``r`` is ``sqrt(lateral^2 + vertical^2 + eps^2)`` (eps = 1 mm, differentiable on
the axis; conservative by at most 1 mm).

The alignment corridor (scenario section ``corridor``): bounds on the heading error, the pitch and
the lateral ground speed of the CB as functions of ``d``, linear from their dock-plane values (the
terminal heading and pitch tolerances, ``lateral_speed_dock``) to their values at the wide end,
opening beyond it by ``max(d - L, 0)^2`` (per m^2: 1 rad, 1 rad, 1 m/s); each constraint is
``(0.97 bound(d))^2 - e^2 >= 0`` (a margin for the path between the nodes).

The measurement (:meth:`DockGeometry.hull_clearance`, :meth:`DockGeometry.path_report`) is exact: the
distance [m] from each hull point's sphere to the wall and the dock's body as polygons in the
``(d, r)`` plane, negative (the penetration depth) inside them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from .scenario import Scenario, ScenarioError

if TYPE_CHECKING:
    from auvsym.vehicle import Vehicle

__all__ = ["DockGeometry", "PathReport", "WALL_THICKNESS", "CORRIDOR_PLAN_SHARE", "Value"]

#: A number, an array or a CasADi expression: the geometry's functions work on all of them.
Value = ca.SX | ca.MX | ca.DM | float | np.ndarray

#: m: the funnel wall and the clearance kept beyond it, when the vehicle passes beside the funnel
WALL_THICKNESS = 1.0
_KEEP_OUT_GROWTH = 10.0  # 1/m^2: the keep-out cone opens by G (d - L)^3 beyond the funnel's length
_WALL_END_WEIGHT = 10.0  # the wall form's band fades out as W (d - L)^2 beyond the funnel's length
_CORRIDOR_GROWTH = 1.0  # bound units per m^2 beyond the funnel's length
#: the planner keeps the nodes within this share of the corridor's bounds (a margin for the path between them)
CORRIDOR_PLAN_SHARE = 0.97
_AXIS_EPS = 1e-3  # m: r = sqrt(lateral^2 + vertical^2 + eps^2)
_BODY_RADIUS = 1e3  # m: the dock's body, for the measurement (outward extent of its polygon)


def _is_symbolic(*values) -> bool:
    return any(isinstance(v, (ca.SX, ca.MX, ca.DM)) for v in values)


def _ops(*values):
    """(sqrt, fmax, fmin, cos, sin) of CasADi or numpy, by the arguments' type."""
    if _is_symbolic(*values):
        return ca.sqrt, ca.fmax, ca.fmin, ca.cos, ca.sin
    return np.sqrt, np.maximum, np.minimum, np.cos, np.sin


@dataclass(frozen=True)
class PathReport:
    """What a path did in the funnel (plan or closed loop), measured exactly.

    Attributes
    ----------
    clearance : float
        Smallest distance [m] between the hull and the wall (or the dock's body) over the whole path;
        negative: the hull went through the wall by that much.
    clearance_time : float
        When it occurred [s].
    clearance_station : float
        Where on the hull [m] (body ``x`` from the CB, positive towards the bow).
    heading_inside : float
        Largest |heading error| [rad] while the CB was within the funnel's length (NaN if never; 0 in 3DOF).
    corridor_excess : float
        Largest excess over the alignment corridor (heading, pitch, lateral speed, each relative to its
        bound: 0.1 is 10 % over) while the CB was within the funnel's length; <= 0 when inside it.
    corridor_worst : str
        Which bound that was (``"heading"``, ``"pitch"`` or ``"lateral speed"``; "" when never inside).
    """

    clearance: float
    clearance_time: float
    clearance_station: float
    heading_inside: float
    corridor_excess: float
    corridor_worst: str

    @property
    def through_wall(self) -> bool:
        """The hull crossed the wall somewhere (``clearance < 0``)."""
        return self.clearance < 0

    def summary(self) -> str:
        """One line: clearance [cm] with where and when, worst heading error inside the funnel [deg]."""
        where = "bow" if self.clearance_station > 0 else "stern" if self.clearance_station < 0 else "CB"
        text = (f"min hull clearance {self.clearance * 100:+.1f} cm ({where}, {self.clearance_station:+.2f} m, at "
                f"t = {self.clearance_time:.1f} s)")
        if self.through_wall:
            text += " THROUGH THE WALL"
        if math.isfinite(self.heading_inside):
            text += f"; worst heading error in the funnel {math.degrees(self.heading_inside):.1f} deg"
        if self.corridor_excess > 0:
            text += (f"; outside the alignment corridor ({self.corridor_worst}, "
                     f"{self.corridor_excess * 100:.1f} % over its bound)")
        return text


class DockGeometry:
    """The dock frame, the funnel, the hull and the corridor of one scenario (module docstring).

    Parameters
    ----------
    scenario : Scenario
        Supplies the dock, the funnel, the ``hull`` and ``corridor`` sections and the terminal tolerances.
    vehicle : auvsym.Vehicle
        Supplies the hull's length ``L`` and diameter ``D`` where the scenario leaves them to the vehicle.

    Attributes
    ----------
    dof : int
        3 or 6.
    stations : numpy.ndarray, shape (n,)
        Body ``x`` [m] of the hull points, bow first (positive forward of the CB), evenly spaced.
    radius : float
        Hull radius [m].
    margin : float
        Planning clearance [m] added to the radius in the planner's constraints.
    bow, stern : float
        Distances [m] of the bow tip ahead of and the stern tip behind the CB.

    Raises
    ------
    ScenarioError
        ``hull.cb_from_bow`` is not inside the hull.
    """

    def __init__(self, scenario: Scenario, vehicle: Vehicle):
        self.scenario = scenario
        self.dof = scenario.dof
        hull = scenario.hull
        length, diameter = float(vehicle["L"]), float(vehicle["D"])
        bow = 0.5 * length if hull["cb_from_bow"] is None else hull["cb_from_bow"]
        if not 0 <= bow <= length:
            raise ScenarioError(f"{scenario.origin}: hull.cb_from_bow = {bow} m is outside the hull "
                                f"[0, {length}] m (vehicle {vehicle.name}: L = {length} m)")
        self.bow, self.stern = bow, length - bow
        self.radius = 0.5 * diameter if hull["radius"] is None else hull["radius"]
        points = hull["points"] if hull["points"] is not None else math.ceil(length / (2 * diameter)) + 1
        self.stations = np.linspace(self.bow, -self.stern, max(int(points), 2))
        self.margin = hull["clearance"]
        self.tube_length = length

    # ------------------------------------------------------------------ numbers of the stage functions
    def constants(self) -> dict:
        """The geometry's numbers that enter the planner's stage functions, by name.

        Returns
        -------
        dict
            Dock pose (``dock_x``, ``dock_y``, ``dock_depth`` [m], ``dock_heading`` [rad], ``dock_cos``,
            ``dock_sin``), funnel (``mouth_radius`` [m], ``tan_alpha``, ``cos_alpha``, ``funnel_length``
            [m]), hull (``hull_radius`` [m] including the planning clearance, ``stations`` [m], shape
            (n,)), corridor (``heading_dock``, ``heading_mouth``, ``pitch_dock``, ``pitch_mouth`` [rad],
            ``lateral_speed_dock``, ``lateral_speed_mouth`` [m/s], ``inv_corridor_length`` [1/m]).
        """
        sc = self.scenario
        d, fun, cor, term = sc.dock, sc.funnel, sc.corridor, sc.terminal
        return {"dock_x": d["x"], "dock_y": d["y"], "dock_depth": d["depth"], "dock_heading": d["heading"],
                "dock_cos": math.cos(d["heading"]), "dock_sin": math.sin(d["heading"]),
                "mouth_radius": fun["mouth_radius"], "tan_alpha": math.tan(fun["half_angle"]),
                "cos_alpha": math.cos(fun["half_angle"]), "funnel_length": fun["length"],
                "hull_radius": self.radius + self.margin, "stations": self.stations.copy(),
                "heading_dock": term["heading_tol"], "heading_mouth": max(cor["heading_mouth"], term["heading_tol"]),
                "pitch_dock": term["pitch_tol"], "pitch_mouth": max(cor["pitch_mouth"], term["pitch_tol"]),
                "lateral_speed_dock": cor["lateral_speed_dock"],
                "lateral_speed_mouth": max(cor["lateral_speed_mouth"], cor["lateral_speed_dock"]),
                "inv_corridor_length": 1.0 / max(fun["length"], 0.1)}

    def _k(self, constants):
        if constants is not None:
            return constants
        if not hasattr(self, "_numbers"):
            self._numbers = self.constants()
        return self._numbers

    # ------------------------------------------------------------------ frames
    def dock_frame(self, x: Value, y: Value | None, z: Value, theta: Value, psi: Value | None,
                   constants: dict | None = None) -> tuple:
        """Dock-frame coordinates of a CB position and attitude.

        Parameters
        ----------
        x, y, z : casadi.SX, casadi.MX, float or numpy.ndarray
            NED position [m] (``y`` ignored in 3DOF).
        theta, psi : same type
            Pitch and heading [rad] (``psi`` ignored in 3DOF).
        constants : dict, optional
            :meth:`constants` (numbers or SX).

        Returns
        -------
        tuple
            ``(along, lateral, vertical, heading error, pitch)`` [m, m, m, rad, rad]; lateral and heading
            error are 0 in 3DOF.
        """
        k = self._k(constants)
        if self.dof == 6:
            along = k["dock_cos"] * (x - k["dock_x"]) + k["dock_sin"] * (y - k["dock_y"])
            lateral = -k["dock_sin"] * (x - k["dock_x"]) + k["dock_cos"] * (y - k["dock_y"])
            heading = psi - k["dock_heading"]
        else:
            along, lateral, heading = x - k["dock_x"], 0 * x, 0 * x
        return along, lateral, z - k["dock_depth"], heading, theta

    def hull_points(self, along: Value, lateral: Value, vertical: Value, heading: Value, pitch: Value,
                    constants: dict | None = None) -> list[tuple]:
        """Dock-frame positions of the hull points of a CB pose.

        The body ``x`` axis in the dock frame, roll locked: ``(cos h cos theta, sin h cos theta, -sin theta)``
        with ``h`` the heading error.

        Parameters
        ----------
        along, lateral, vertical, heading, pitch : casadi.SX, float or numpy.ndarray
            The CB's dock-frame pose (:meth:`dock_frame`).
        constants : dict, optional
            :meth:`constants` (its ``stations``).

        Returns
        -------
        list of tuple
            One ``(along, lateral, vertical)`` per station, bow first [m].
        """
        k = self._k(constants)
        _, _, _, cos, sin = _ops(along, heading, pitch)
        ex, ey, ez = cos(heading) * cos(pitch), sin(heading) * cos(pitch), -sin(pitch)
        stations = k["stations"]
        return [(along + stations[i] * ex, lateral + stations[i] * ey, vertical + stations[i] * ez)
                for i in range(self.stations.size)]

    # ------------------------------------------------------------------ the planner's constraints
    def inner_radius(self, d: Value, rho: Value, constants: dict | None = None) -> Value:
        """``f_in(d)``: the largest distance [m] from the axis of a hull point of radius ``rho`` at ``d``
        that keeps it clear of the inside of the wall (module docstring; exact, C1).

        Parameters
        ----------
        d : casadi.SX, float or numpy.ndarray
            Distance to the dock plane [m] (negative past it, in the tube).
        rho : float or casadi.SX
            Radius [m] kept clear.
        constants : dict, optional

        Returns
        -------
        Same type as ``d``
            [m].
        """
        k = self._k(constants)
        sqrt, fmax, fmin, _, _ = _ops(d, rho)
        s = rho * k["tan_alpha"] * k["cos_alpha"]  # rho sin(alpha): where the rim's arc meets the cone's offset
        dd = fmin(fmax(d, 0), s)
        return k["mouth_radius"] - sqrt(rho * rho - dd * dd) + k["tan_alpha"] * fmax(d - s, 0)

    def funnel_clearance(self, along: Value, lateral: Value, vertical: Value, form: str = "keep-out",
                         rho: Value | None = None, constants: dict | None = None) -> Value:
        """The planner's funnel constraint of ``form`` at a point: ``>= 0`` where allowed.

        Parameters
        ----------
        along, lateral, vertical : casadi.SX, casadi.MX, float or numpy.ndarray
            Dock-frame coordinates of a point of the hull's axis [m].
        form : {"keep-out", "wall"}
            Module docstring.
        rho : float or casadi.SX, optional
            Radius kept clear [m] (default: the hull's radius with the planning clearance).
        constants : dict, optional

        Returns
        -------
        Same type as ``along``
            Keep-out [m], wall [m^2].
        """
        k = self._k(constants)
        rho = k["hull_radius"] if rho is None else rho
        sqrt, fmax, _, _, _ = _ops(along, lateral, vertical)
        d = -along
        r = sqrt(lateral ** 2 + vertical ** 2 + _AXIS_EPS ** 2)
        beyond = fmax(d - k["funnel_length"], 0)
        inner = self.inner_radius(d, rho, k)
        if form == "keep-out":
            return inner + _KEEP_OUT_GROWTH * beyond ** 3 - r
        outer = k["mouth_radius"] + k["tan_alpha"] * d + WALL_THICKNESS + rho / k["cos_alpha"]
        return (r - inner) * (r - outer) + _WALL_END_WEIGHT * beyond ** 2

    def corridor(self, along: Value, heading: Value, pitch: Value, lateral_speed: Value,
                 constants: dict | None = None) -> list:
        """The alignment corridor's constraints at a CB pose: ``(0.97 bound(d))^2 - e^2 >= 0`` each (the
        planner keeps :data:`CORRIDOR_PLAN_SHARE` of each bound, a margin for the path between the nodes).

        Parameters
        ----------
        along : casadi.SX, float or numpy.ndarray
            The CB's along-axis position [m].
        heading, pitch : same type
            Heading error and pitch [rad].
        lateral_speed : same type
            The CB's lateral ground speed [m/s].
        constants : dict, optional

        Returns
        -------
        list
            ``[heading, pitch, lateral speed]`` in 6DOF, ``[pitch]`` in 3DOF [rad^2, (m/s)^2].
        """
        return [(CORRIDOR_PLAN_SHARE * b) ** 2 - e * e for b, e in zip(self.corridor_bounds(-along, constants),
                                              self._corridor_values(heading, pitch, lateral_speed), strict=True)]

    def corridor_bounds(self, d: Value, constants: dict | None = None) -> list:
        """The corridor's bounds at the distance ``d`` [m] to the dock plane.

        Parameters
        ----------
        d : casadi.SX, float or numpy.ndarray
        constants : dict, optional

        Returns
        -------
        list
            ``[heading [rad], pitch [rad], lateral speed [m/s]]`` in 6DOF, ``[pitch]`` in 3DOF.
        """
        k = self._k(constants)
        _, fmax, _, _, _ = _ops(d)
        share = d * k["inv_corridor_length"]
        beyond = _CORRIDOR_GROWTH * fmax(d - k["funnel_length"], 0) ** 2
        names = ("heading", "pitch", "lateral_speed") if self.dof == 6 else ("pitch",)
        return [k[f"{n}_dock"] + (k[f"{n}_mouth"] - k[f"{n}_dock"]) * share + beyond for n in names]

    def _corridor_values(self, heading, pitch, lateral_speed):
        return [heading, pitch, lateral_speed] if self.dof == 6 else [pitch]

    # ------------------------------------------------------------------ measurement
    def _polygons(self) -> list[np.ndarray]:
        """The wall and the dock's body in the (d, r) half-plane, each a convex polygon (counter-clockwise)."""
        fun = self.scenario.funnel
        rm, L, tan = fun["mouth_radius"], fun["length"], math.tan(fun["half_angle"])
        wall = np.array([[0.0, rm], [L, rm + L * tan], [L, rm + L * tan + WALL_THICKNESS], [0.0, rm + WALL_THICKNESS]])
        body = np.array([[-self.tube_length, rm], [0.0, rm], [0.0, _BODY_RADIUS], [-self.tube_length, _BODY_RADIUS]])
        return [wall, body] if L > 0 else [body]

    def point_clearance(self, along: np.ndarray, lateral: np.ndarray, vertical: np.ndarray,
                        rho: float | None = None) -> np.ndarray:
        """Exact distance [m] from spheres of radius ``rho`` centred at dock-frame points to the wall and
        the dock's body; negative inside them (minus the penetration depth).

        Parameters
        ----------
        along, lateral, vertical : numpy.ndarray
            Dock-frame coordinates [m], any one shape.
        rho : float, optional
            Sphere radius [m] (default: the hull's radius, without the planning clearance).

        Returns
        -------
        numpy.ndarray
            Same shape as ``along`` [m].
        """
        rho = self.radius if rho is None else rho
        P = np.stack([-np.asarray(along, float), np.hypot(lateral, vertical)], axis=-1)
        best = np.full(P.shape[:-1], np.inf)
        for poly in self._polygons():
            edges = np.roll(poly, -1, axis=0) - poly
            rel = P[..., None, :] - poly  # (..., m, 2)
            s = np.clip(np.sum(rel * edges, axis=-1) / np.sum(edges * edges, axis=-1), 0, 1)
            dist = np.min(np.linalg.norm(rel - s[..., None] * edges, axis=-1), axis=-1)
            inside = np.all(edges[:, 0] * rel[..., 1] - edges[:, 1] * rel[..., 0] >= 0, axis=-1)
            best = np.minimum(best, np.where(inside, -dist, dist))
        return best - rho

    def hull_clearance(self, along: np.ndarray, lateral: np.ndarray, vertical: np.ndarray, heading: np.ndarray,
                       pitch: np.ndarray, stations: np.ndarray | None = None) -> np.ndarray:
        """Exact hull clearance [m] of CB poses (:meth:`point_clearance` of every hull point).

        Parameters
        ----------
        along, lateral, vertical, heading, pitch : numpy.ndarray, shape (M,)
            The CB's dock-frame poses.
        stations : numpy.ndarray, shape (n,), optional
            Body ``x`` of the points measured [m] (default: four times as many as the planner's, bow to
            stern).

        Returns
        -------
        numpy.ndarray, shape (M, n)
            [m], one column per station.
        """
        stations = np.linspace(self.bow, -self.stern, 4 * self.stations.size - 3) if stations is None else stations
        ex = np.cos(heading) * np.cos(pitch)
        ey, ez = np.sin(heading) * np.cos(pitch), -np.sin(pitch)
        s = np.asarray(stations, float)[None, :]
        return self.point_clearance(np.asarray(along)[:, None] + s * ex[:, None],
                                    np.asarray(lateral)[:, None] + s * ey[:, None],
                                    np.asarray(vertical)[:, None] + s * ez[:, None])

    def path_report(self, t: np.ndarray, along: np.ndarray, lateral: np.ndarray, vertical: np.ndarray,
                    heading: np.ndarray, pitch: np.ndarray, lateral_speed: np.ndarray) -> PathReport:
        """Measure a path: hull clearance over the whole of it, heading and corridor inside the funnel.

        Parameters
        ----------
        t : numpy.ndarray, shape (M,)
            Times [s].
        along, lateral, vertical, heading, pitch : numpy.ndarray, shape (M,)
            The CB's dock-frame poses [m, rad].
        lateral_speed : numpy.ndarray, shape (M,)
            The CB's lateral ground speed [m/s] (zeros in 3DOF).

        Returns
        -------
        PathReport
        """
        stations = np.linspace(self.bow, -self.stern, 4 * self.stations.size - 3)
        clearance = self.hull_clearance(along, lateral, vertical, heading, pitch, stations)
        i, j = np.unravel_index(int(np.argmin(clearance)), clearance.shape)
        d = -np.asarray(along, float)
        inside = (d >= 0) & (d <= self.scenario.funnel["length"])
        heading_inside = float(np.max(np.abs(heading[inside]))) if np.any(inside) and self.dof == 6 else (
            0.0 if np.any(inside) else math.nan)
        excess, worst = -math.inf, ""
        if np.any(inside):
            bounds = self.corridor_bounds(d[inside])
            values = self._corridor_values(heading[inside], pitch[inside], lateral_speed[inside])
            names = ("heading", "pitch", "lateral speed") if self.dof == 6 else ("pitch",)
            for name, bound, value in zip(names, bounds, values, strict=True):
                over = float(np.max(np.abs(value) / bound - 1))
                if over > excess:
                    excess, worst = over, name
        return PathReport(clearance=float(clearance[i, j]), clearance_time=float(t[i]),
                          clearance_station=float(stations[j]), heading_inside=heading_inside,
                          corridor_excess=excess if worst else math.nan, corridor_worst=worst)
