"""The docking optimal-control problem of one scenario as a CasADi NLP, stage by stage.

Decision variables, stage ``k = 0..N-1``: ``[X_k, T_k, adot_k, Xc_k]`` and then ``[X_N, T_N]``, with
``X = [x_r; a]`` the extended state of :mod:`ocp.transcription`, ``T`` the final time carried as a
constant state (``T_{k+1} = T_k``, so a free final time keeps the stage structure FATROP needs),
``adot`` the actuator rates and ``Xc`` the collocation states (collocation only). The constraints of
stage ``k`` come together: dynamics gap, collocation residuals, path constraints of ``X_k``.

Constraints (dock frame, see :mod:`ocp.scenario`):

- initial state: ``x_r(0)`` is a parameter; initial actuators are free or fixed by their bounds at solve time;
- dock plane never passed before the end (``along <= 0``), reached at the end (``along = 0``);
- funnel: ``lateral^2 + vertical^2 <= R(d)^2`` with ``d = -along`` and
  ``R = r_mouth + d tan(alpha) + 10 softplus(d - L)``: the cone, opening so fast beyond the funnel
  length ``L`` that it stops binding there (a smooth stand-in for "only inside the funnel");
- terminal tolerances: lateral, vertical, heading, pitch, entry speed (ground speed along the axis);
- state bounds: pitch, depth between ``depth_min`` and the seabed; actuator limits and rate limits
  are bounds on ``a`` and ``adot``.

Objective: ``w_time T + w_energy E + w_smooth S + w_centring C`` with ``E = int P_prop + P_ctt dt`` [J] and
``S = int sum (adot / rate_limit)^2 dt`` [s]; "time", "energy" and "smoothness" keep 1e-3 of the
smoothness term as regularisation (minimum-time problems have singular arcs otherwise); ``C`` is the
sum of the squared terminal errors relative to their tolerances (keeps a margin inside them).
Power: propeller ``|Q| omega = |Q_nn| n^2 (2 pi |n| / 60)``; CTT ideal (momentum-theory) power of a
tunnel of diameter ``D``: ``|F|^1.5 / sqrt(2 rho pi D^2 / 4)`` with ``|F| = k n^2``. ``|n|^3`` is
smoothed as ``(n^2 + eps^2)^1.5 - eps^3`` (eps = 10 RPM), the only smoothing added here: the model's
``n|n|`` laws are already continuously differentiable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

import auvsym

from .scenario import Scenario
from .transcription import collocation_interval, extended_dynamics, shooting_interval

__all__ = ["DockingProblem", "StageLayout"]

_REGULARISATION = 1e-3
_EPS_RPM = 10.0
_FUNNEL_GROWTH = 10.0
_VELOCITY_BOUNDS = {"u": (-1.0, 3.0), "v": (-2.0, 2.0), "w": (-2.0, 2.0), "q": (-1.0, 1.0), "r": (-1.0, 1.0)}


def _softplus(x):
    """log(1 + exp(x)) without overflow far from the dock (an overflow would give IPOPT NaNs)."""
    return ca.fmax(x, 0) + ca.log1p(ca.exp(-ca.fabs(x)))


@dataclass(frozen=True)
class StageLayout:
    """Where each quantity sits in the decision vector (see the module docstring)."""

    N: int
    nX: int
    na: int
    ncol: int  # collocation states per stage (0 for shooting)

    @property
    def stage(self) -> int:
        return self.nX + 1 + self.na + self.ncol

    @property
    def size(self) -> int:
        return self.N * self.stage + self.nX + 1

    def split(self, w: np.ndarray):
        """Decision vector -> (X (N+1, nX), T, adot (N, na), Xc (N, ncol))."""
        w = np.asarray(w, float).ravel()
        stages = w[:self.N * self.stage].reshape(self.N, self.stage)
        X = np.vstack([stages[:, :self.nX], w[self.N * self.stage:][None, :self.nX]])
        T = float(w[-1])
        adot = stages[:, self.nX + 1:self.nX + 1 + self.na]
        Xc = stages[:, self.nX + 1 + self.na:]
        return X, T, adot, Xc

    def join(self, X: np.ndarray, T: float, adot: np.ndarray, Xc: np.ndarray | None = None) -> np.ndarray:
        """Inverse of :meth:`split`."""
        Xc = np.zeros((self.N, self.ncol)) if Xc is None else Xc
        stages = np.hstack([X[:-1], np.full((self.N, 1), T), adot, Xc])
        return np.concatenate([stages.ravel(), X[-1], [T]])


class DockingProblem:
    """A scenario's NLP, built once and solved many times (initial state and current are parameters).

    Parameters
    ----------
    scenario : Scenario
    vehicle : auvsym.Vehicle, optional
        The planning model's vehicle (default: ``scenario.vehicle`` loaded with :func:`auvsym.load_vehicle`).
    transcription : {"shooting", "collocation"}, optional
        Overrides ``scenario.discretisation.transcription``.
    intervals : int, optional
        Overrides ``scenario.discretisation.intervals``.
    symbolic : {"MX", "SX"}
        "MX" (default) calls the one-interval SX functions N times, so CasADi differentiates one interval
        and the build takes about a second; "SX" expands the whole horizon (slower to build, ~10 s at N = 50).
    """

    def __init__(self, scenario: Scenario, vehicle=None, transcription: str | None = None,
                 intervals: int | None = None, symbolic: str = "MX"):
        self.scenario = scenario
        self.symbolic = symbolic
        self.vehicle = vehicle if vehicle is not None else auvsym.load_vehicle(scenario.vehicle)
        self.model = auvsym.build_model(self.vehicle, dof=scenario.dof)
        self.params = self.model.param_values()
        disc = scenario.discretisation
        self.transcription = transcription or disc["transcription"]
        if self.transcription not in ("shooting", "collocation"):
            raise ValueError(f"transcription must be 'shooting' or 'collocation', not {self.transcription!r}")
        self.N = int(intervals or disc["intervals"])
        lim = scenario.limits
        prop_scale = max(abs(lim["n_prop_min"]), abs(lim["n_prop_max"]))
        scale, low, high, rate = {}, {}, {}, {}
        for name in self.model.actuator_names:
            if name == "n_prop":
                limit, lo, hi, rate_limit = prop_scale, lim["n_prop_min"], lim["n_prop_max"], lim["n_prop_rate"]
            elif name.startswith("delta"):
                limit, rate_limit = lim["fin_max"], lim["fin_rate"]
                lo, hi = -limit, limit
            else:
                limit, rate_limit = lim["ctt_max"], lim["ctt_rate"]
                lo, hi = -limit, limit
            # an actuator limited to 0 is switched off: unit scale, zero bounds
            scale[name] = limit if limit > 0 else 1.0
            low[name], high[name], rate[name] = lo / scale[name], hi / scale[name], rate_limit / scale[name]
        self.dyn = extended_dynamics(self.model, scale)
        names = self.dyn.actuator_names
        self.a_low = np.array([low[n] for n in names])
        self.a_high = np.array([high[n] for n in names])
        self.rate_limit = np.array([rate[n] for n in names])
        self.interval = shooting_interval(self.dyn, self.params, disc["substeps"])
        self.degree = disc["degree"]
        self.collocation = (collocation_interval(self.dyn, self.params, self.degree)
                            if self.transcription == "collocation" else None)
        self.layout = StageLayout(self.N, self.dyn.nX, self.dyn.na,
                                  self.dyn.nX * self.degree if self.collocation is not None else 0)
        self._build()

    # ------------------------------------------------------------------ dock frame
    def index(self, name: str) -> int:
        """Index of a reduced state or actuator name in the extended state ``X``."""
        names = self.dyn.state_names + self.dyn.actuator_names
        return names.index(name)

    def dock_frame(self, X):
        """(along, lateral, vertical, heading error, pitch) of extended states ``X`` (SX column or array
        with the state on the last axis)."""
        d = self.scenario.dock
        get = (lambda n: X[self.index(n)]) if isinstance(X, (ca.SX, ca.MX)) else (lambda n: X[..., self.index(n)])
        x, z, theta = get("x"), get("z"), get("theta")
        if self.scenario.dof == 6:
            y, psi = get("y"), get("psi")
            c, s = math.cos(d["heading"]), math.sin(d["heading"])
            along = c * (x - d["x"]) + s * (y - d["y"])
            lateral = -s * (x - d["x"]) + c * (y - d["y"])
            heading = psi - d["heading"]
        else:
            along, lateral, heading = x - d["x"], 0 * x, 0 * x
        return along, lateral, z - d["depth"], heading, theta

    def initial_state(self) -> np.ndarray:
        """The scenario's initial reduced state ``x_r(0)`` (NED, body velocities), shape (nx,)."""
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
        """The scenario's current in the model's current inputs, shape (nc,)."""
        ned = dict(zip(("current_x", "current_y", "current_z"), self.scenario.current_ned, strict=True))
        return np.array([ned[n] for n in self.model.current_names])

    def ground_speed_along(self, X, c):
        """Speed over ground along the dock axis [m/s] (SX or float)."""
        xdot = self.dyn.ode(X, ca.DM.zeros(self.dyn.na), c, self.params)
        vx = xdot[self.index("x")]
        if self.scenario.dof == 6:
            h = self.scenario.dock["heading"]
            return math.cos(h) * vx + math.sin(h) * xdot[self.index("y")]
        return vx

    def power(self, X):
        """(propeller power, CTT power) [W] of extended state ``X`` (SX)."""
        P = self.vehicle
        scale = self.dyn.actuator_scale

        def cube(n):
            return (n * n + _EPS_RPM ** 2) ** 1.5 - _EPS_RPM ** 3

        prop, ctt = 0, 0
        area = math.pi * self.scenario.energy_model["ctt_tunnel_diameter"] ** 2 / 4
        momentum = 1.0 / math.sqrt(2 * P["rho"] * area)
        for j, name in enumerate(self.dyn.actuator_names):
            n = scale[j] * X[self.dyn.nx + j]
            if name == "n_prop":
                prop = abs(P["Qnn"]) * 2 * math.pi / 60 * cube(n)
            elif name.startswith("n_vctt"):
                ctt = ctt + P["k_down"] ** 1.5 * momentum * cube(n)
            elif name.startswith("n_hctt"):
                ctt = ctt + P["k_hctt"] ** 1.5 * momentum * cube(n)
        return prop, ctt

    # ------------------------------------------------------------------ NLP
    def _build(self) -> None:
        sc, lay, dyn = self.scenario, self.layout, self.dyn
        nX, na = dyn.nX, dyn.na
        sym = ca.MX.sym if self.symbolic == "MX" else ca.SX.sym
        x0 = sym("x0", dyn.nx)
        c = sym("c", dyn.nc)
        w = sym("w", lay.size)
        stage = [w[k * lay.stage:(k + 1) * lay.stage] for k in range(lay.N)]
        Xs = [s[:nX] for s in stage] + [w[lay.N * lay.stage:lay.N * lay.stage + nX]]
        Ts = [s[nX] for s in stage] + [w[-1]]
        adots = [s[nX + 1:nX + 1 + na] for s in stage]
        Xcs = [s[nX + 1 + na:] for s in stage]
        g, lbg, ubg, names, equality = [], [], [], [], []

        def add(expr, low, high, name):
            expr = ca.vec(expr)
            n = expr.numel()
            g.append(expr)
            lbg.extend(np.broadcast_to(low, n).tolist())
            ubg.extend(np.broadcast_to(high, n).tolist())
            names.extend([name] * n if n == 1 else [f"{name}[{i}]" for i in range(n)])
            equality.extend([bool(lo == hi)
                             for lo, hi in zip(np.broadcast_to(low, n), np.broadcast_to(high, n), strict=True)])

        fun, term = sc.funnel, sc.terminal
        tan_alpha = math.tan(fun["half_angle"])
        energy, smooth = 0, 0
        # one mapped call of the one-interval function over the horizon: CasADi differentiates (and may
        # compile) a single interval instead of N copies
        steps = ca.horzcat(*[T / lay.N for T in Ts[:-1]])
        if self.collocation is None:
            ends = self.interval.map(lay.N)(ca.horzcat(*Xs[:-1]), ca.horzcat(*adots), steps, c)
        else:
            ends, residuals = self.collocation.map(lay.N)(ca.horzcat(*Xs[:-1]), ca.horzcat(*adots),
                                                          ca.horzcat(*Xcs), steps, c)
        for k in range(lay.N + 1):
            X, T = Xs[k], Ts[k]
            if k == 0:
                add(X[:dyn.nx] - x0, 0.0, 0.0, "initial state")
            if k < lay.N:
                h = T / lay.N
                add(Xs[k + 1] - ends[:, k], 0.0, 0.0, f"dynamics of interval {k}")
                add(Ts[k + 1] - T, 0.0, 0.0, f"final-time copy {k}")
                if self.collocation is not None:
                    add(residuals[:, k], 0.0, 0.0, f"collocation of interval {k}")
                prop, ctt = self.power(X)
                energy = energy + h * (prop + ctt)
                smooth = smooth + h * ca.sumsqr(adots[k] / self.rate_limit)
            along, lateral, vertical, heading, pitch = self.dock_frame(X)
            if 0 < k < lay.N:
                add(along, -ca.inf, 0.0, f"dock plane not passed early (node {k})")
                d = -along
                radius = fun["mouth_radius"] + tan_alpha * d + _FUNNEL_GROWTH * _softplus(d - fun["length"])
                add(lateral ** 2 + vertical ** 2 - radius ** 2, -ca.inf, 0.0, f"funnel (node {k})")
            if k == lay.N:
                add(along, 0.0, 0.0, "terminal: dock plane reached")
                if sc.dof == 6:
                    add(lateral, -term["lateral_tol"], term["lateral_tol"], "terminal lateral offset")
                add(vertical, -term["vertical_tol"], term["vertical_tol"], "terminal vertical offset")
                if sc.dof == 6:
                    add(heading, -term["heading_tol"], term["heading_tol"], "terminal heading error")
                add(pitch, -term["pitch_tol"], term["pitch_tol"], "terminal pitch")
                add(self.ground_speed_along(X, c), term["speed_min"], term["speed_max"], "terminal entry speed")
        obj = sc.objective
        weights = {"time": (obj["time"], 0.0, 0.0), "energy": (0.0, obj["energy"] or 1.0, 0.0),
                   "smoothness": (0.0, 0.0, obj["smoothness"] or 1.0),
                   "weighted": (obj["time"], obj["energy"], obj["smoothness"])}[obj["kind"]]
        # a small pull towards the centre of the terminal tolerances, so the plan keeps a margin
        _, lateral, vertical, heading, pitch = self.dock_frame(Xs[-1])
        centring = (vertical / term["vertical_tol"]) ** 2 + (pitch / term["pitch_tol"]) ** 2
        if sc.dof == 6:
            centring = centring + (lateral / term["lateral_tol"]) ** 2 + (heading / term["heading_tol"]) ** 2
        J = (weights[0] * Ts[-1] + weights[1] * energy + (weights[2] + _REGULARISATION) * smooth
             + obj["centring"] * centring)
        self.g_names = names
        self.equality = equality
        self.lbg = np.array(lbg)
        self.ubg = np.array(ubg)
        self.nlp = {"x": w, "p": ca.vertcat(x0, c), "f": J, "g": ca.vertcat(*g)}
        self.metrics = ca.Function("dock_metrics", [w, c], [Ts[-1], energy, smooth], ["w", "c"],
                                   ["T", "energy", "smoothness"])
        self._bounds()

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
        lowU, highU = -self.rate_limit, self.rate_limit
        ncol = lay.ncol
        stage_low = np.concatenate([lowX, [T_low], lowU, np.tile(lowX, ncol // dyn.nX) if ncol else []])
        stage_high = np.concatenate([highX, [T_high], highU, np.tile(highX, ncol // dyn.nX) if ncol else []])
        self.lbx = np.concatenate([np.tile(stage_low, lay.N), lowX, [T_low]])
        self.ubx = np.concatenate([np.tile(stage_high, lay.N), highX, [T_high]])
        # the initial state is set by the constraints; its bounds must not make a start outside them infeasible
        self.lbx[:dyn.nx] = -np.inf
        self.ubx[:dyn.nx] = np.inf

    def parameters(self, x0=None, current=None) -> np.ndarray:
        """NLP parameter vector ``[x0; c]`` (defaults: the scenario's start and current)."""
        x0 = self.initial_state() if x0 is None else np.asarray(x0, float)
        current = self.current() if current is None else np.asarray(current, float)
        return np.concatenate([x0, current])

    def variable_bounds(self, a0=None):
        """(lbx, ubx); the initial actuators (scaled) are fixed to ``a0`` when given, else free in their limits.

        Works on numbers and on CasADi symbols (for the parametric solve)."""
        if a0 is None:
            return self.lbx, self.ubx
        nx, na = self.dyn.nx, self.dyn.na
        if isinstance(a0, (ca.SX, ca.MX)):
            lbx, ubx = ca.DM(self.lbx), ca.DM(self.ubx)
            return (ca.vertcat(lbx[:nx], a0, lbx[nx + na:]), ca.vertcat(ubx[:nx], a0, ubx[nx + na:]))
        lbx, ubx = self.lbx.copy(), self.ubx.copy()
        lbx[nx:nx + na] = ubx[nx:nx + na] = a0
        return lbx, ubx
