"""The docking optimal-control problem of one scenario as a CasADi NLP, stage by stage.

Every stage ``k = 0..N-1`` has the same constraints and cost, written once as the SX function
:attr:`DockingProblem.stage` of its own variables, the first variables of the next stage (which enter
linearly, through the continuity gaps) and a parameter vector ``P = [c; q]`` (current, scenario
constants; the planning model's vehicle parameters are folded in as numbers, which removes ~40 % of
the instructions of the stage Hessian); the terminal node has :attr:`DockingProblem.final`. The NLP
maps them over the horizon, so CasADi handles one stage, and :mod:`auvsym.ocp.derivatives` differentiates and
compiles one stage for every scenario with the same vehicle, model and transcription.

Decision variables, stage ``k = 0..N-1``: ``[X_k, T_k, adot_k, Xc_k]`` and then ``[X_N, T_N]``, with
``X = [x_r; a]`` the extended state of :mod:`auvsym.ocp.transcription`, ``T`` the final time carried as a
constant state (``T_{k+1} = T_k``, so a free final time keeps the stage structure FATROP needs),
``adot`` the actuator rates and ``Xc`` the collocation states (collocation only). The constraints of
stage ``k`` come together: dynamics gap, final-time copy, collocation residuals, path constraints of
``X_k`` (inactive, with infinite bounds, at ``k = 0``: a start outside the funnel is allowed). The initial
state constraint comes first.

Constraints (dock frame, see :mod:`auvsym.ocp.scenario`):

- initial state: ``x_r(0)`` is a parameter; initial actuators are free or fixed by their bounds at solve time;
- dock plane never passed before the end (``along <= 0``), reached at the end (``along = 0``);
- the hull inside the funnel (:mod:`auvsym.ocp.geometry`): each hull point's funnel constraint
  ``>= 0`` in the form :attr:`DockingProblem.funnel` (``"keep-out"``, default: the whole region beside
  the funnel is kept out of, robust but conservative: a close, fast start at a steep bearing cannot
  avoid it; ``"wall"``: only the wall is an obstacle and the vehicle may pass beside the funnel and come
  back through its mouth, non-convex, so the robust path uses it when the keep-out form fails). Both
  are the wall exactly inside the funnel's length, with the planning clearance ``hull.clearance``;
  at every node from 1 to N (the bow is in the dock's tube at the end);
- the alignment corridor: heading error, pitch and lateral ground speed bounded as functions of the
  distance to the dock (:meth:`auvsym.ocp.geometry.DockGeometry.corridor`), nodes 1 to N-1; the lateral
  speed at the dock plane at the terminal node;
- terminal tolerances: lateral, vertical, heading, pitch, entry speed (ground speed along the axis);
- state bounds: pitch, depth between ``depth_min`` and the seabed; actuator limits and rate limits
  are bounds on ``a`` and ``adot``: ``limits.plan_fraction`` (default 85 %) of the scenario's, so the
  tracking controller, which may use all of them, has the rest.

Objective: ``w_time T + w_energy E + w_smooth S + w_centring C`` with ``E = int P_prop + P_ctt dt`` [J] and
``S = int sum (adot / rate_limit)^2 dt`` [s]; "time", "energy" and "smoothness" keep 1e-3 of the
smoothness term as regularisation (minimum-time problems have singular arcs otherwise); ``C`` is the
sum of the squared terminal errors relative to their tolerances (keeps a margin inside them).
Power: propeller ``|Q| omega = |Q_nn| n^2 (2 pi |n| / 60)``; CTT ideal (momentum-theory) power of a
tunnel of diameter ``D``: ``|F|^1.5 / sqrt(2 rho pi D^2 / 4)`` with ``|F| = k n^2``, ``k = k_down``
for ``n > 0`` and ``k_up`` for ``n < 0`` on the vertical tunnels, written without a branch as
``(k_down^1.5 (|n|^3 + n^3) + k_up^1.5 (|n|^3 - n^3)) / 2``. ``|n|^3`` is smoothed as
``(n^2 + eps^2)^1.5 - eps^3`` (eps = 10 RPM), the only smoothing added here: the model's ``n|n|`` laws
are already continuously differentiable.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import casadi as ca
import numpy as np

import auvsym
from auvsym.plant import Plant

from .geometry import DockGeometry
from .layout import StageLayout
from .scenario import Scenario, ScenarioError
from .transcription import collocation_interval, extended_dynamics, shooting_interval, stable_interval

__all__ = ["DockingProblem", "FUNNEL_CONSTRAINTS", "SOFT_WEIGHTS", "ENTRY_SPEED_MARGIN"]

#: The forms of the funnel constraint (module docstring).
FUNNEL_CONSTRAINTS = ("keep-out", "wall")

_REGULARISATION = 1e-3
_EPS_RPM = 10.0
#: Weights of the squared violations of a soft problem (``DockingProblem(..., soft=True)``): hull
#: constraints [1/m^2 keep-out, 1/m^4 wall], corridor [1/rad^4, s^4/m^4], terminal (relative to each tolerance;
#: the entry speed beyond ``speed_max`` relative to :data:`ENTRY_SPEED_MARGIN`). The hull's 1e4/m^2 prices a
#: point 10 cm in the wall as one terminal miss. 1e6 (1 cm) was measured: of the four D5 runs whose re-plans
#: touched the wall (15, 44, 61, 69) one more docked and one more did not, and the re-plans of D3 at 0.1 m/s
#: took 24 iterations instead of 14 (median), the first six at the 500-iteration cap.
SOFT_WEIGHTS = {"hull": 1e4, "corridor": 1e6, "terminal": 1e2}
#: How far past ``terminal.speed_max`` [m/s] the dock still captures a vehicle (``DockingOutcome.captured``).
#: A soft problem measures its entry-speed violation in this margin, not in the speed window: the other
#: terminal tolerances have room past them before a miss (the mouth radius, the capture's heading limit),
#: the entry speed has only this. In the window a re-plan bought centring and hull clearance with speed
#: (a cross current: 0.41 m/s over ground into a dock that captures at 0.35, 5.9 cm off a 25 cm mouth).
ENTRY_SPEED_MARGIN = 0.05
_POINT_RADIUS = 0.01  # m: the point problem's hull radius (not 0: the funnel's inner offset is then smooth)
_VELOCITY_BOUNDS = {"u": (-1.0, 3.0), "v": (-2.0, 2.0), "w": (-2.0, 2.0), "q": (-1.0, 1.0), "r": (-1.0, 1.0)}


class DockingProblem:
    """A scenario's NLP, built once and solved many times (initial state and current are parameters).

    Parameters
    ----------
    scenario : Scenario
        The docking problem (dock, funnel, start, current, limits, objective, discretisation).
    vehicle : auvsym.Vehicle, optional
        The planning model's vehicle (default: ``scenario.vehicle`` loaded with :func:`auvsym.load_vehicle`).
    transcription : {"shooting", "collocation"}, optional
        Overrides ``scenario.discretisation.transcription``.
    intervals : int, optional
        Overrides ``scenario.discretisation.intervals``.
    funnel : {"keep-out", "wall"}
        The funnel constraint (module docstring).
    model : auvsym.Model, optional
        The planning model to use (its vehicle replaces ``vehicle``): share one Model, hence one plant and
        one translation, with the other uses.
    soft : bool
        Soft constraints, for re-planning in flight: the hull, the corridor and the terminal tolerances
        become penalties in the cost (:data:`SOFT_WEIGHTS`, squared violations) instead of bounds, so a
        start the plan cannot keep them from (an estimate error, a disturbance) still has a solution;
        the dynamics, the dock plane and the actuator limits stay hard.
    point : bool
        The point problem, a first step for the robust path (:mod:`auvsym.ocp.plan`): the hull shrunk to
        its CB (the stations at 0, a 1 cm radius) and the corridor open (1 rad, 2 m/s). The same stage
        functions (only their numbers differ), so the same compiled derivatives.
    corridor_scale : dict of str to float, optional
        The corridor's bounds at the nodes multiplied by these factors (``"heading"``, ``"pitch"``,
        ``"lateral_speed"``; default 1), for a plan whose path bulged out of the corridor between the nodes
        (:mod:`auvsym.ocp.plan`). Only numbers change: the same compiled derivatives.

    Attributes
    ----------
    scenario : Scenario
    vehicle : auvsym.Vehicle
    model : auvsym.Model
        The planning model (``dof`` of the scenario, roll locked, with current inputs).
    plant : auvsym.plant.Plant
        Its numeric plant (shared with every other use of the same Model).
    actuators : auvsym.actuators.ActuatorSet
        The vehicle's actuators with the scenario's limits (:meth:`Scenario.actuators`): what the
        tracking controllers may use.
    plan_actuators : auvsym.actuators.ActuatorSet
        ``actuators`` with every range and rate limit scaled by ``limits.plan_fraction``: what the plan
        (and its initial guess) may use.
    geometry : DockGeometry
        The dock frame, funnel, hull and alignment corridor (:mod:`auvsym.ocp.geometry`).
    params : numpy.ndarray, shape (n_p,)
        The model's parameter values (``model.param_names`` order), folded into the stage functions.
    transcription : str
        "shooting" or "collocation".
    N : int
        Number of intervals.
    dyn : ExtendedDynamics
        The extended ODE and the actuator scaling (:mod:`auvsym.ocp.transcription`).
    a_low, a_high : numpy.ndarray, shape (na,)
        The plan's actuator bounds in scaled units (``dyn.actuator_names`` order, ``plan_actuators``).
    rate_limit : numpy.ndarray, shape (na,)
        The plan's actuator rate limits [scaled units / s].
    interval : casadi.Function
        The RK4 interval map ``(X, adot, h, c) -> X_next`` (also used by TVLQR for collocation).
    max_interval : float
        The longest interval [s] the RK4 integrates stably on this vehicle
        (:func:`auvsym.ocp.transcription.stable_interval`): the final time is bounded by ``N max_interval``.
    degree, substeps : int
        Collocation degree and RK4 sub-steps per interval (from the scenario).
    layout : StageLayout
        Where each quantity sits in the decision vector.
    constants : dict
        The scenario's numbers entering the stage functions (``q``), by name (see :meth:`constant_values`).
    stage, final : casadi.Function
        ``stage(z, zn, P) -> (g, f, energy, smoothness)`` and ``final(zN, P) -> (g, f)`` (SX).
    nlp : dict
        The CasADi NLP ``{"x": w, "p": [x0; c], "f", "g"}`` (MX).
    metrics : casadi.Function
        ``(w, c) -> (T [s], energy [J], smoothness [s])``.
    g_names : list of str
        A readable name for each constraint row (for :class:`auvsym.ocp.solve.InfeasibleError`).
    lbg, ubg : numpy.ndarray, shape (ng,)
        Constraint bounds.
    equality : list of bool
        Which constraint rows are equalities (for FATROP).
    lbx, ubx : numpy.ndarray, shape (size,)
        Variable bounds with the initial actuators free (see :meth:`variable_bounds`).
    """

    def __init__(self, scenario: Scenario, vehicle: auvsym.Vehicle | None = None, transcription: str | None = None,
                 intervals: int | None = None, funnel: str = "keep-out", model: auvsym.Model | None = None,
                 soft: bool = False, point: bool = False, corridor_scale: dict[str, float] | None = None):
        if funnel not in FUNNEL_CONSTRAINTS:
            raise ValueError(f"funnel must be one of {', '.join(FUNNEL_CONSTRAINTS)}, not {funnel!r}")
        self.funnel = funnel
        self.soft = bool(soft)
        self.point = bool(point)
        self.corridor_scale = dict(corridor_scale or {})
        unknown = set(self.corridor_scale) - {"heading", "pitch", "lateral_speed"}
        if unknown or not all(0 < v <= 1 for v in self.corridor_scale.values()):
            raise ValueError(f"corridor_scale takes heading, pitch, lateral_speed in (0, 1], got {corridor_scale}")
        self.scenario = scenario
        if model is not None:
            if model.dof != scenario.dof or model.options.roll != "locked" or not model.current_names:
                raise ValueError(f"a docking model must be {scenario.dof}DOF, roll locked, with current inputs "
                                 f"(build_model(vehicle, dof={scenario.dof})), got {model.options}")
            self.vehicle = model.vehicle
        else:
            self.vehicle = vehicle if vehicle is not None else auvsym.load_vehicle(scenario.vehicle)
        self.model = model if model is not None else auvsym.build_model(self.vehicle, dof=scenario.dof,
                                                                          **scenario.model)
        self.geometry = DockGeometry(scenario, self.vehicle)
        self.plant = Plant.of(self.model)
        self.params = self.model.param_values()
        disc = scenario.discretisation
        self.transcription = transcription or disc["transcription"]
        if self.transcription not in ("shooting", "collocation"):
            raise ValueError(f"transcription must be 'shooting' or 'collocation', not {self.transcription!r}")
        self.N = int(intervals or disc["intervals"])
        self.actuators = scenario.actuators(self.plant.actuators)
        fraction = scenario.limits["plan_fraction"]
        self.plan_actuators = self.actuators.tightened(
            {n: (fraction * a.low, fraction * a.high) for n, a in self.actuators.items()},
            {n: fraction * a.rate for n, a in self.actuators.items()},
            origin=f"scenario {scenario.origin}: limits.plan_fraction = {fraction:g}")
        # scaled units: each actuator divided by its full scale (|a| <= 1); one not fitted has scale 1, range 0
        scale = dict(zip(self.actuators.names, self.actuators.scale, strict=True))
        self.dyn = extended_dynamics(self.model, scale)
        self.a_low = self.plan_actuators.low / self.dyn.actuator_scale
        self.a_high = self.plan_actuators.high / self.dyn.actuator_scale
        self.rate_limit = self.plan_actuators.rate / self.dyn.actuator_scale
        self.interval = shooting_interval(self.dyn, self.params, disc["substeps"])
        self.max_interval = self.model.memo(
            ("ocp_stable_interval", disc["substeps"], scenario.dock["depth"]),
            lambda: stable_interval(self.plant, self.params, disc["substeps"], max(scenario.dock["depth"], 1.0)))
        self.degree = disc["degree"]
        self.substeps = disc["substeps"]
        self.layout = StageLayout(self.N, self.dyn.nX, self.dyn.na,
                                  self.dyn.nX * self.degree if self.transcription == "collocation" else 0)
        self.constants = self._constants()
        self.stage, self.final = self._stage_functions()
        self._memo: dict = {}
        self._interval_jacobians = None
        self._build()
        self._bounds()

    # ------------------------------------------------------------------ dock frame
    def index(self, name: str) -> int:
        """Index of a reduced state or actuator name in the extended state ``X``.

        Parameters
        ----------
        name : str
            One of ``dyn.state_names`` (e.g. ``"z"``) or ``dyn.actuator_names`` (e.g. ``"n_prop"``).

        Returns
        -------
        int
            Row in ``X = [x_r; a]``.

        Raises
        ------
        ValueError
            ``name`` is neither (an inert state such as ``"phi"`` is not in ``X``).
        """
        names = self.dyn.state_names + self.dyn.actuator_names
        return names.index(name)

    def dock_frame(self, X: ca.SX | ca.MX | np.ndarray, constants: dict | None = None) -> tuple:
        """Dock-frame coordinates of extended states (see :mod:`auvsym.ocp.scenario` for the frame).

        Parameters
        ----------
        X : casadi.SX, casadi.MX or numpy.ndarray
            One extended state as a column of length nX (SX, MX), or an array with the extended state
            on the last axis, shape (..., nX).
        constants : dict, optional
            The dock's numbers (``dock_x``, ``dock_y`` [m], ``dock_depth`` [m], ``dock_heading`` [rad],
            ``dock_cos``, ``dock_sin``), numbers or SX (default :attr:`constants`).

        Returns
        -------
        tuple
            ``(along, lateral, vertical, heading error, pitch)``: along the axis past the dock plane,
            starboard of it and below it [m]; ``psi - dock heading`` and ``theta`` [rad]. Each is SX/MX or
            an array of shape ``X.shape[:-1]``; lateral and heading error are 0 in 3DOF.
        """
        k = self.constants if constants is None else constants
        get = (lambda n: X[self.index(n)]) if isinstance(X, (ca.SX, ca.MX)) else (lambda n: X[..., self.index(n)])
        six = self.scenario.dof == 6
        y, psi = (get("y"), get("psi")) if six else (None, None)
        return self.geometry.dock_frame(get("x"), y, get("z"), get("theta"), psi, k)

    def lateral_speed(self, X: ca.SX | ca.MX | np.ndarray, constants: dict | None = None) -> ca.SX | ca.MX | np.ndarray:
        """The CB's lateral ground speed (across the dock axis, to starboard) of extended states.

        Parameters
        ----------
        X : casadi.SX, casadi.MX or numpy.ndarray
            One extended state (SX/MX column) or states on the last axis, shape (..., nX).
        constants : dict, optional
            ``dock_cos``, ``dock_sin`` (default :attr:`constants`).

        Returns
        -------
        Same type
            [m/s]: the NED position rate ``J(eta) nu`` (roll locked) projected across the axis; 0 in 3DOF.
        """
        k = self.constants if constants is None else constants
        get = (lambda n: X[self.index(n)]) if isinstance(X, (ca.SX, ca.MX)) else (lambda n: X[..., self.index(n)])
        if self.scenario.dof != 6:
            return 0 * get("x")
        cos, sin = (ca.cos, ca.sin) if isinstance(X, (ca.SX, ca.MX)) else (np.cos, np.sin)
        u, v, w, theta, psi = get("u"), get("v"), get("w"), get("theta"), get("psi")
        horizontal = u * cos(theta) + w * sin(theta)  # body x-z velocity projected on the horizontal, roll 0
        vx = horizontal * cos(psi) - v * sin(psi)
        vy = horizontal * sin(psi) + v * cos(psi)
        return -k["dock_sin"] * vx + k["dock_cos"] * vy

    def path_constraints(self, X: ca.SX, constants: dict) -> tuple[list, list]:
        """The hull's funnel constraints and the alignment corridor at one node (SX).

        Parameters
        ----------
        X : casadi.SX, shape (nX,)
            Extended state.
        constants : dict
            :attr:`constants` as SX.

        Returns
        -------
        hull : list of casadi.SX
            One funnel constraint per hull point (:meth:`DockGeometry.funnel_clearance`, form :attr:`funnel`).
        corridor : list of casadi.SX
            :meth:`DockGeometry.corridor` (heading, pitch, lateral speed in 6DOF; pitch in 3DOF).
        """
        along, lateral, vertical, heading, pitch = self.dock_frame(X, constants)
        geometry = self.geometry
        points = geometry.hull_points(along, lateral, vertical, heading, pitch, constants)
        hull = [geometry.funnel_clearance(*point, form=self.funnel, constants=constants) for point in points]
        corridor = geometry.corridor(along, heading, pitch, self.lateral_speed(X, constants), constants)
        return hull, corridor

    def dock_plane_crossing(self, t: np.ndarray, X: np.ndarray) -> tuple[float, np.ndarray, bool]:
        """Where a trajectory first crosses the dock plane, linearly interpolated between its samples, or
        where it comes closest if it never does.

        Parameters
        ----------
        t : numpy.ndarray, shape (M,)
            Sample times [s].
        X : numpy.ndarray, shape (M, nX)
            Extended states at ``t``.

        Returns
        -------
        time : float
            Crossing (or closest) time [s].
        state : numpy.ndarray, shape (nX,)
            Extended state there.
        reached : bool
            The plane was crossed.
        """
        along = self.dock_frame(X)[0]
        crossed = np.nonzero(along >= 0)[0]
        if crossed.size and crossed[0] > 0:
            i = crossed[0]
            s = -along[i - 1] / (along[i] - along[i - 1])
            return float(t[i - 1] + s * (t[i] - t[i - 1])), X[i - 1] + s * (X[i] - X[i - 1]), True
        i = int(np.argmax(along))
        return float(t[i]), X[i], False

    def initial_state(self) -> np.ndarray:
        """The scenario's initial reduced state ``x_r(0)``.

        Returns
        -------
        numpy.ndarray, shape (nx,)
            In ``dyn.state_names`` order: surge ``u`` = the initial speed [m/s], other velocities 0; NED
            position [m] and ``theta``, ``psi`` [rad] from the dock-frame start.
        """
        s, d, ini = self.scenario, self.scenario.dock, self.scenario.initial
        x = np.zeros(self.dyn.nx)
        c, sn = math.cos(d["heading"]), math.sin(d["heading"])
        values = {"u": ini["speed"], "x": d["x"] + c * ini["along"] - sn * ini["lateral"],
                  "y": d["y"] + sn * ini["along"] + c * ini["lateral"], "z": d["depth"] + ini["vertical"],
                  "theta": ini["pitch"], "psi": d["heading"] + ini["heading"]}
        if s.dof == 3:
            values["x"] = d["x"] + ini["along"]
        for name, value in values.items():
            if name in self.dyn.state_names:
                x[self.dyn.state_names.index(name)] = value
        return x

    def current(self) -> np.ndarray:
        """The scenario's ocean current as the model's current inputs.

        Returns
        -------
        numpy.ndarray, shape (nc,)
            NED current [m/s] in ``model.current_names`` order (``current_x, current_y, current_z``; 3DOF
            ``current_x, current_z``).
        """
        ned = dict(zip(("current_x", "current_y", "current_z"), self.scenario.current_ned, strict=True))
        return np.array([ned[n] for n in self.model.current_names])

    def ground_speed_along(self, X: ca.SX | ca.MX | ca.DM | np.ndarray, c: ca.SX | ca.MX | ca.DM | np.ndarray,
                           constants: dict | None = None) -> ca.SX | ca.MX | ca.DM:
        """Speed over ground along the dock axis (the terminal entry speed).

        Parameters
        ----------
        X : casadi.SX, casadi.MX, casadi.DM or numpy.ndarray, shape (nX,)
            Extended state (reduced state, then scaled actuators).
        c : casadi.SX, casadi.MX, casadi.DM or numpy.ndarray, shape (nc,)
            Ocean current [m/s] (``model.current_names`` order); an argument of the ODE, on which the
            position rates do not depend.
        constants : dict, optional
            ``dock_cos``, ``dock_sin`` of the dock heading, numbers or SX (default :attr:`constants`).

        Returns
        -------
        casadi.SX, casadi.MX or casadi.DM
            Scalar [m/s]: the NED position rate ``J(eta) nu`` (the body velocities are over ground)
            projected on the dock axis.
        """
        k = self.constants if constants is None else constants
        xdot = self.dyn.ode(X, ca.DM.zeros(self.dyn.na), c, ca.DM(self.params))
        vx = xdot[self.index("x")]
        if self.scenario.dof == 6:
            return k["dock_cos"] * vx + k["dock_sin"] * xdot[self.index("y")]
        return vx

    def power(self, X: ca.SX | ca.MX | np.ndarray) -> tuple:
        """Shaft power of the propeller and ideal power of the cross-tunnel thrusters (module docstring).

        Parameters
        ----------
        X : casadi.SX, casadi.MX or numpy.ndarray, shape (nX,)
            Extended state; only the scaled actuators ``X[nx:]`` enter.

        Returns
        -------
        tuple
            ``(propeller power, CTT power)`` [W] from the actuators' power laws
            (:meth:`auvsym.actuators.Actuator.power`), ``|n|^3`` smoothed at 10 RPM; the CTT power is the
            sum over the tunnels.
        """
        prop, ctt = 0, 0
        for j, name in enumerate(self.dyn.actuator_names):
            actuator = self.actuators[name]
            power = actuator.power(self.dyn.actuator_scale[j] * X[self.dyn.nx + j], smoothing=_EPS_RPM)
            if actuator.kind == "propeller":
                prop = prop + power
            elif actuator.kind in ("vctt", "hctt"):
                ctt = ctt + power
        return prop, ctt

    def funnel_clearance(self, along: ca.SX | ca.MX | float | np.ndarray, lateral: ca.SX | ca.MX | float | np.ndarray,
                         vertical: ca.SX | ca.MX | float | np.ndarray,
                         constants: dict | None = None) -> ca.SX | ca.MX | float | np.ndarray:
        """The planner's funnel constraint of :attr:`funnel` for a hull point at a dock-frame position:
        ``>= 0`` where allowed (:meth:`auvsym.ocp.geometry.DockGeometry.funnel_clearance`, the hull's
        radius with the planning clearance).

        Parameters
        ----------
        along, lateral, vertical : casadi.SX, casadi.MX, float or numpy.ndarray
            Dock-frame coordinates [m] (see :meth:`dock_frame`).
        constants : dict, optional
            Numbers or SX (default :attr:`constants`).

        Returns
        -------
        Same type as ``along``
            Keep-out [m], wall [m^2].
        """
        k = self.constants if constants is None else constants
        return self.geometry.funnel_clearance(along, lateral, vertical, form=self.funnel, constants=k)

    # ------------------------------------------------------------------ stage functions
    def _constants(self) -> dict:
        """The scenario's numbers that enter the stage functions (the ``q`` part of ``P``), by name."""
        sc, term = self.scenario, self.scenario.terminal
        obj = sc.objective
        weights = {"time": (obj["time"], 0.0, 0.0), "energy": (0.0, obj["energy"] or 1.0, 0.0),
                   "smoothness": (0.0, 0.0, obj["smoothness"] or 1.0),
                   "weighted": (obj["time"], obj["energy"], obj["smoothness"])}[obj["kind"]]
        geometry = self.geometry.constants()
        if self.point:
            geometry.update(stations=0 * geometry["stations"], hull_radius=_POINT_RADIUS, heading_dock=1.0,
                            heading_mouth=1.0, pitch_dock=1.0, pitch_mouth=1.0, lateral_speed_dock=2.0,
                            lateral_speed_mouth=2.0)
        for name, factor in self.corridor_scale.items():
            geometry[f"{name}_dock"] *= factor
            geometry[f"{name}_mouth"] *= factor
        return {**geometry, "inv_N": 1.0 / self.N,
                "w_time": weights[0], "w_energy": weights[1], "w_smooth": weights[2] + _REGULARISATION,
                "w_centring": obj["centring"], "inv_lateral_tol": 1 / term["lateral_tol"],
                "inv_vertical_tol": 1 / term["vertical_tol"], "inv_heading_tol": 1 / term["heading_tol"],
                "inv_pitch_tol": 1 / term["pitch_tol"], "speed_min": term["speed_min"], "speed_max": term["speed_max"],
                "inv_speed_window": 1 / max(term["speed_max"] - term["speed_min"], 0.05),
                "inv_rate": 1.0 / self.rate_limit}

    def constant_values(self) -> np.ndarray:
        """:attr:`constants` flattened in order (the ``q`` part of the stage parameters ``P``).

        Returns
        -------
        numpy.ndarray, shape (nq,)
            Scalars in insertion order, ``inv_rate`` (na values) expanded in place.
        """
        return np.concatenate([np.ravel(v) for v in self.constants.values()]).astype(float)

    def _symbolic_constants(self, q: ca.SX) -> dict:
        out, i = {}, 0
        for name, value in self.constants.items():
            n = np.size(value)
            out[name] = q[i:i + n] if np.ndim(value) else q[i]
            i += n
        return out

    def _stage_functions(self) -> tuple[ca.Function, ca.Function]:
        """``stage(z, zn, P) -> (g, f, energy, smoothness)`` and ``final(zN, P) -> (g, f)`` (SX)."""
        lay, dyn = self.layout, self.dyn
        nX, na = dyn.nX, dyn.na
        z, zn, zN = ca.SX.sym("z", lay.stage), ca.SX.sym("zn", nX + 1), ca.SX.sym("zN", nX + 1)
        c = ca.SX.sym("c", dyn.nc)
        q = ca.SX.sym("q", self.constant_values().size)
        P = ca.vertcat(c, q)
        k = self._symbolic_constants(q)
        X, T, adot, Xc = z[:nX], z[nX], z[nX + 1:nX + 1 + na], z[nX + 1 + na:]
        h = T * k["inv_N"]
        if self.transcription == "shooting":
            X_end, residual = self.interval(X, adot, h, c), ca.SX(0, 1)
        else:
            X_end, residual = collocation_interval(dyn, self.params, self.degree)(X, adot, Xc, h, c)
        along = self.dock_frame(X, k)[0]
        hull, corridor = self.path_constraints(X, k)
        g = ca.vertcat(zn[:nX] - X_end, zn[nX] - T, residual, along, *hull, *corridor)
        prop, ctt = self.power(X)
        energy = h * (prop + ctt)
        smooth = h * ca.sumsqr(adot * k["inv_rate"])
        f = k["w_energy"] * energy + k["w_smooth"] * smooth
        if self.soft:
            f = f + SOFT_WEIGHTS["hull"] * sum(ca.fmax(-c_i, 0) ** 2 for c_i in hull) \
                + SOFT_WEIGHTS["corridor"] * sum(ca.fmax(-c_i, 0) ** 2 for c_i in corridor)
        stage = ca.Function("dock_stage", [z, zn, P], [g, f, energy, smooth], ["z", "zn", "P"],
                            ["g", "f", "energy", "smoothness"])
        X, T = zN[:nX], zN[nX]
        along, lateral, vertical, heading, pitch = self.dock_frame(X, k)
        centring = (vertical * k["inv_vertical_tol"]) ** 2 + (pitch * k["inv_pitch_tol"]) ** 2
        terminal = [along]
        if self.scenario.dof == 6:
            terminal.append(lateral)
            centring = centring + (lateral * k["inv_lateral_tol"]) ** 2 + (heading * k["inv_heading_tol"]) ** 2
        terminal.append(vertical)
        if self.scenario.dof == 6:
            terminal.append(heading)
        terminal += [pitch, self.ground_speed_along(X, c, k)]
        if self.scenario.dof == 6:
            terminal.append(self.lateral_speed(X, k))
        hull_end = self.path_constraints(X, k)[0]
        terminal += hull_end
        cost = k["w_time"] * T + k["w_centring"] * centring
        if self.soft:
            speed = self.ground_speed_along(X, c, k)
            over = [ca.fmax(ca.fabs(vertical) * k["inv_vertical_tol"] - 1, 0),
                    ca.fmax(ca.fabs(pitch) * k["inv_pitch_tol"] - 1, 0),
                    ca.fmax(k["speed_min"] - speed, 0) * k["inv_speed_window"],
                    ca.fmax(speed - k["speed_max"], 0) / ENTRY_SPEED_MARGIN]
            if self.scenario.dof == 6:
                over += [ca.fmax(ca.fabs(lateral) * k["inv_lateral_tol"] - 1, 0),
                         ca.fmax(ca.fabs(heading) * k["inv_heading_tol"] - 1, 0),
                         ca.fmax(ca.fabs(self.lateral_speed(X, k)) - k["lateral_speed_dock"], 0)
                         * k["inv_speed_window"]]
            cost = cost + SOFT_WEIGHTS["terminal"] * sum(v ** 2 for v in over) \
                + SOFT_WEIGHTS["hull"] * sum(ca.fmax(-c_i, 0) ** 2 for c_i in hull_end)
        final = ca.Function("dock_final", [zN, P], [ca.vertcat(*terminal), cost], ["zN", "P"], ["g", "f"])
        return stage, final

    def stage_parameters(self, current: ca.MX | ca.SX | ca.DM | np.ndarray) -> ca.MX | ca.SX | ca.DM:
        """The stage functions' parameter vector ``P = [c; q]``.

        Parameters
        ----------
        current : casadi.MX, casadi.SX, casadi.DM or numpy.ndarray, shape (nc,)
            Ocean current ``c`` [m/s] (``model.current_names`` order), symbolic or numbers.

        Returns
        -------
        casadi.MX, casadi.SX or casadi.DM, shape (nc + nq, 1)
            ``c`` stacked on :meth:`constant_values` (same type as ``current``; DM for numbers).
        """
        return ca.vertcat(current, ca.DM(self.constant_values()))

    def stage_variables(self, w: ca.MX | ca.DM) -> tuple[ca.MX | ca.DM, ca.MX | ca.DM, ca.MX | ca.DM]:
        """The stage functions' arguments, cut from a decision vector.

        Parameters
        ----------
        w : casadi.MX or casadi.DM, shape (size, 1)
            Decision vector (see :class:`StageLayout`).

        Returns
        -------
        Z : casadi.MX or casadi.DM, shape (stage, N)
            Column k: stage k's own variables ``[X_k; T_k; adot_k; Xc_k]``.
        ZN : casadi.MX or casadi.DM, shape (nX+1, N)
            Column k: the next node's leading ``[X_{k+1}; T_{k+1}]``.
        zN : casadi.MX or casadi.DM, shape (nX+1, 1)
            The terminal node ``[X_N; T_N]``.
        """
        lay = self.layout
        Z = ca.reshape(w[:lay.N * lay.stage], lay.stage, lay.N)
        zN = w[lay.N * lay.stage:]
        return Z, ca.horzcat(Z[:lay.nX + 1, 1:], zN), zN

    def interval_jacobians(self) -> ca.Function:
        """The linearisation of :attr:`interval` over the horizon, built on first use and kept.

        Returns
        -------
        casadi.Function
            ``(X (nX, N), adot (na, N), h, c) -> (A (nX, N nX), B (nX, N na))``: ``A_k = dX_{k+1}/dX_k``
            and ``B_k = dX_{k+1}/dadot_k`` side by side, for intervals of ``h`` [s] in the current ``c``.
        """
        if self._interval_jacobians is None:
            dyn = self.dyn
            X, adot, h, c = ca.SX.sym("X", dyn.nX), ca.SX.sym("adot", dyn.na), ca.SX.sym("h"), ca.SX.sym("c", dyn.nc)
            F = self.interval(X, adot, h, c)
            one = ca.Function("dock_AB", [X, adot, h, c], [ca.jacobian(F, X), ca.jacobian(F, adot)])
            self._interval_jacobians = one.map(self.N)
        return self._interval_jacobians

    def memo(self, key: tuple, build: Callable[[], object]) -> object:
        """``build()``, computed once per problem and ``key``: what other modules derive from this problem
        (its compiled stage derivatives, :mod:`auvsym.ocp.derivatives`), kept as long as the problem.

        Parameters
        ----------
        key : tuple
            Hashable description of what is built.
        build : callable
            Called without arguments on a miss.

        Returns
        -------
        object
        """
        if key not in self._memo:
            self._memo[key] = build()
        return self._memo[key]

    # ------------------------------------------------------------------ NLP
    def _build(self) -> None:
        sc, lay, dyn = self.scenario, self.layout, self.dyn
        x0, c = ca.MX.sym("x0", dyn.nx), ca.MX.sym("c", dyn.nc)
        w = ca.MX.sym("w", lay.size)
        P = self.stage_parameters(c)
        Z, ZN, zN = self.stage_variables(w)
        G, F, E, S = self.stage.map(lay.N)(Z, ZN, P)
        gN, fN = self.final(zN, P)
        self.nlp = {"x": w, "p": ca.vertcat(x0, c), "f": ca.sum2(F) + fN,
                    "g": ca.vertcat(w[:dyn.nx] - x0, ca.vec(G), gN)}
        self.metrics = ca.Function("dock_metrics", [w, c], [zN[lay.nX], ca.sum2(E), ca.sum2(S)], ["w", "c"],
                                   ["T", "energy", "smoothness"])
        names, low, high = [], [], []

        def add(name, n, lo, hi):
            names.extend([name] if n == 1 else [f"{name}[{i}]" for i in range(n)])
            low.extend([lo] * n)
            high.extend([hi] * n)

        add("initial state", dyn.nx, 0.0, 0.0)
        corridor = ("heading", "pitch", "lateral speed") if sc.dof == 6 else ("pitch",)
        for k in range(lay.N):
            add(f"dynamics of interval {k}", lay.nX, 0.0, 0.0)
            add(f"final-time copy {k}", 1, 0.0, 0.0)
            if lay.ncol:
                add(f"collocation of interval {k}", lay.ncol, 0.0, 0.0)
            # a start outside the funnel is allowed: the path constraints of node 0 are inactive
            active = k > 0
            add(f"dock plane not passed early (node {k})", 1, -ca.inf, 0.0 if active else ca.inf)
            hard = active and not self.soft
            for station in self.geometry.stations:
                add(f"hull in the funnel (node {k}, {station:+.2f} m)", 1, 0.0 if hard else -ca.inf, ca.inf)
            for name in corridor:
                add(f"alignment corridor: {name} (node {k})", 1, 0.0 if hard else -ca.inf, ca.inf)
        term = dict(sc.terminal)
        if self.soft:  # penalties in the terminal cost instead
            term.update(lateral_tol=ca.inf, vertical_tol=ca.inf, heading_tol=ca.inf, pitch_tol=ca.inf,
                        speed_min=-ca.inf, speed_max=ca.inf)
        add("terminal: dock plane reached", 1, 0.0, 0.0)
        if sc.dof == 6:
            add("terminal lateral offset", 1, -term["lateral_tol"], term["lateral_tol"])
        add("terminal vertical offset", 1, -term["vertical_tol"], term["vertical_tol"])
        if sc.dof == 6:
            add("terminal heading error", 1, -term["heading_tol"], term["heading_tol"])
        add("terminal pitch", 1, -term["pitch_tol"], term["pitch_tol"])
        add("terminal entry speed", 1, term["speed_min"], term["speed_max"])
        if sc.dof == 6:
            lateral = ca.inf if self.soft else sc.corridor["lateral_speed_dock"]
            add("terminal lateral speed", 1, -lateral, lateral)
        for station in self.geometry.stations:
            add(f"hull in the funnel (node {lay.N}, {station:+.2f} m)", 1, -ca.inf if self.soft else 0.0, ca.inf)
        self.g_names = names
        self.lbg = np.array(low)
        self.ubg = np.array(high)
        self.equality = [bool(lo == hi) for lo, hi in zip(low, high, strict=True)]

    def _bounds(self) -> None:
        sc, lay, dyn = self.scenario, self.layout, self.dyn
        lowX = np.full(dyn.nX, -np.inf)
        highX = np.full(dyn.nX, np.inf)
        for name, (lo, hi) in _VELOCITY_BOUNDS.items():
            if name in dyn.state_names:
                lowX[self.index(name)], highX[self.index(name)] = lo, hi
        i = self.index("theta")
        lowX[i], highX[i] = -sc.limits["pitch_max"], sc.limits["pitch_max"]
        i = self.index("z")
        lowX[i], highX[i] = sc.limits["depth_min"], sc.limits["seabed_depth"]
        lowX[dyn.nx:], highX[dyn.nx:] = self.a_low, self.a_high
        fixed = sc.final_time
        T_low, T_high = (fixed, fixed) if fixed is not None else (sc.time["min"], sc.time["max"])
        longest = lay.N * self.max_interval  # intervals the RK4 integrates stably (max_interval)
        if T_low > longest:
            raise ScenarioError(f"{sc.origin}: {lay.N} intervals over at least {T_low:g} s are longer than the RK4 "
                                f"integrates stably on this vehicle ({self.max_interval:.3g} s each): use at least "
                                f"{math.ceil(T_low / self.max_interval)} intervals (discretisation.intervals)")
        T_high = min(T_high, longest)
        lowU, highU = -self.rate_limit, self.rate_limit
        ncol = lay.ncol
        stage_low = np.concatenate([lowX, [T_low], lowU, np.tile(lowX, ncol // dyn.nX) if ncol else []])
        stage_high = np.concatenate([highX, [T_high], highU, np.tile(highX, ncol // dyn.nX) if ncol else []])
        self.lbx = np.concatenate([np.tile(stage_low, lay.N), lowX, [T_low]])
        self.ubx = np.concatenate([np.tile(stage_high, lay.N), highX, [T_high]])
        # the initial state is set by the constraints; its bounds must not make a start outside them infeasible
        self.lbx[:dyn.nx] = -np.inf
        self.ubx[:dyn.nx] = np.inf

    def parameters(self, x0: np.ndarray | None = None, current: np.ndarray | None = None) -> np.ndarray:
        """The NLP parameter vector ``[x0; c]``.

        Parameters
        ----------
        x0 : numpy.ndarray, shape (nx,), optional
            Initial reduced state [m/s, rad/s, m, rad] in ``dyn.state_names`` order (default
            :meth:`initial_state`).
        current : numpy.ndarray, shape (nc,), optional
            Ocean current [m/s] in ``model.current_names`` order (default :meth:`current`).

        Returns
        -------
        numpy.ndarray, shape (nx + nc,)
        """
        x0 = self.initial_state() if x0 is None else np.asarray(x0, float)
        current = self.current() if current is None else np.asarray(current, float)
        return np.concatenate([x0, current])

    def variable_bounds(self, a0: np.ndarray | ca.SX | ca.MX | None = None) -> tuple:
        """Bounds of the decision vector, optionally with the initial actuators fixed.

        Parameters
        ----------
        a0 : numpy.ndarray, casadi.SX or casadi.MX, shape (na,), optional
            Initial actuator values [scaled units] (a symbol for the parametric solve). None leaves them
            free within their limits.

        Returns
        -------
        tuple
            ``(lbx, ubx)``, each shape (size,): the attributes :attr:`lbx`, :attr:`ubx` themselves when
            ``a0`` is None (do not modify them), numpy copies when ``a0`` is numbers, CasADi columns when
            ``a0`` is symbolic.
        """
        if a0 is None:
            return self.lbx, self.ubx
        nx, na = self.dyn.nx, self.dyn.na
        if isinstance(a0, (ca.SX, ca.MX)):
            lbx, ubx = ca.DM(self.lbx), ca.DM(self.ubx)
            return (ca.vertcat(lbx[:nx], a0, lbx[nx + na:]), ca.vertcat(ubx[:nx], a0, ubx[nx + na:]))
        lbx, ubx = self.lbx.copy(), self.ubx.copy()
        lbx[nx:nx + na] = ubx[nx:nx + na] = a0
        return lbx, ubx
