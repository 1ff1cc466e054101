"""A plan library for warm starts: docking plans precomputed over the start-state space of one dock.

A library holds the optimal plans of ``M`` starts drawn by the capture study's sampler
(:func:`auvsym.ocp.study.sample_cases` and :func:`~auvsym.ocp.study.case_conditions`: range, bearing,
heading, depth offset, speed, current direction), all on one problem (the scenario's keep-out funnel on
``N`` intervals), each with its multipliers. A new request is described by the same start features
(:func:`start_features`: range [m], bearing, heading error [rad], depth offset [m], surge speed [m/s] and
the current along and across the dock axis [m/s]), compared by a distance normalised by the library's
sampled spans, and warm-started from its nearest plan(s): each stored plan carries its sensitivity
``dw*/dp`` to its start and current (:mod:`auvsym.ocp.parametric`), so the request starts from the
first-order prediction ``w*_i + dw*/dp (p - p_i)`` of its own optimum (clipped to the variable bounds;
a plan whose sensitivity could not be computed is shifted instead: the reduced states of every node moved
by the start offset, fading linearly to nothing at the dock), the predictions of the neighbours are
blended with inverse-distance weights, and IPOPT re-solves from there with the nearest plan's
multipliers (:func:`warm_start`, :func:`solve_from_library`; the second nearest plan if that re-solve
fails, then the robust path of :func:`auvsym.ocp.plan.plan`). The re-solve is a full solve of the same
NLP: the library changes where the solver starts, never the problem it
solves. The problem is not convex, so a start elsewhere may end in another local optimum: on the small
vertical-plane problem the re-solves met the cold solves' optima within 1e-7; on D1/D2 at N = 100 the
cold solves of new starts often stopped at 500 iterations where the library's converged.

A library is one compressed ``.npz`` (NumPy only, no pickles) under the cache folder
(:func:`auvsym.codegen.cache.cache_dir` ``/plans/<scenario>.npz``), written atomically (a temporary
file renamed into place, :func:`auvsym.io.atomic_write_bytes`). It carries a SHA-256
(:func:`library_key`) of everything a plan depends on: the vehicle's parameter values, the planning
model's options, the scenario's sections other than its start and current (which the library varies),
the transcription and ``N``; loading it for a problem with another key is refused with
:class:`LibraryError`.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from auvsym.codegen.cache import cache_dir
from auvsym.errors import AuvsymError
from auvsym.io import atomic_write_bytes
from auvsym.sim.autopilots import wrap_angle

from .parametric import optimum_sensitivity
from .plan import Attempt, Plan, _problem, plan_case
from .problem import DockingProblem
from .scenario import Scenario
from .solve import Solution, Solver
from .study import StudyOptions, case_conditions, sample_cases

__all__ = ["FEATURES", "LIBRARY_VERSION", "WARM_MAX_ITER", "WARM_RADIUS", "LibraryError", "PlanLibrary", "WarmStart",
           "build_command", "build_library", "default_path", "library_key", "load_library", "solve_from_library",
           "start_features", "use_command", "warm_start"]

#: The start features a request is compared by (:func:`start_features`).
FEATURES = ("range", "bearing", "heading", "depth_offset", "speed", "current_along", "current_across")
#: Format version of the stored file (part of the key).
LIBRARY_VERSION = 2
#: The smallest span a feature is normalised by (a factor the library does not vary, e.g. the bearing in
#: 3DOF): [m, rad, rad, m, m/s, m/s, m/s]
_MIN_SPAN = np.array([1.0, math.radians(5), math.radians(5), 0.5, 0.1, 0.05, 0.05])
#: Largest normalised distance of the nearest plan for a warm re-solve (IPOPT's warm-start options and the
#: nearest plan's multipliers); farther, the shifted plan is only a primal guess. Measured on the
#: vertical-plane scenario (N = 30, 4 plans): at 0.47-0.56 the warm re-solve took 11-12 iterations (cold
#: from the autopilot 29-49), at 0.97 it took 119 to another local optimum (+2.4e-3), the primal guess 39.
WARM_RADIUS = 0.75
#: Iterations after which a re-solve from the library is given up (measured on D1/D2 at N = 100: the warm
#: re-solves that converged took 10-92 iterations; those that did not ran to IPOPT's 500).
WARM_MAX_ITER = 100
_SECTIONS = ("dock", "funnel", "hull", "corridor", "model", "terminal", "limits", "objective", "time",
             "discretisation")
_SOLVERS: dict = {}


class LibraryError(AuvsymError):
    """A plan library is missing, unreadable or was built for another vehicle, scenario or horizon."""


@dataclass(frozen=True)
class PlanLibrary:
    """Plans over the start-state space of one scenario's dock, on one problem (see the module docstring).

    Attributes
    ----------
    key : str
        :func:`library_key` of the problem the plans solve (64 hexadecimal digits).
    scenario : str
        The scenario's name.
    N : int
        Intervals of every plan.
    features : numpy.ndarray, shape (M, 7)
        :data:`FEATURES` of every plan's start [m, rad, rad, m, m/s, m/s, m/s].
    spans : numpy.ndarray, shape (7,)
        What each feature is divided by in the distance (the sampled span, at least ``_MIN_SPAN``).
    x0 : numpy.ndarray, shape (M, nx)
        Reduced start states [m/s, rad/s, m, rad].
    current : numpy.ndarray, shape (M, nc)
        NED currents [m/s].
    w, lam_x : numpy.ndarray, shape (M, size)
        Optimal decision vectors and bound multipliers.
    lam_g : numpy.ndarray, shape (M, ng)
        Constraint multipliers.
    sensitivity : numpy.ndarray, shape (M, size, nx + nc), float32
        ``dw*/dp`` of every plan (:func:`auvsym.ocp.parametric.optimum_sensitivity`); NaN for a plan where
        it could not be computed.
    cost : numpy.ndarray, shape (M,)
        Optimal costs.
    iterations : numpy.ndarray, shape (M,)
        IPOPT iterations of the cold solve that found each plan (from the autopilot guess; -1 when the
        robust path of :func:`auvsym.ocp.plan.plan` had to find it).
    options : dict
        The :class:`auvsym.ocp.study.StudyOptions` the starts were drawn with, and ``seed``.
    """

    key: str
    scenario: str
    N: int
    features: np.ndarray
    spans: np.ndarray
    x0: np.ndarray
    current: np.ndarray
    w: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    sensitivity: np.ndarray
    cost: np.ndarray
    iterations: np.ndarray
    options: dict

    def __len__(self) -> int:
        return int(self.cost.size)

    def distances(self, features: np.ndarray) -> np.ndarray:
        """Normalised distances of every plan's start from ``features``.

        Parameters
        ----------
        features : numpy.ndarray, shape (7,)
            :func:`start_features` of a request.

        Returns
        -------
        numpy.ndarray, shape (M,)
            Euclidean distance with each feature divided by :attr:`spans` (angles wrapped to (-pi, pi]).
        """
        d = self.features - np.asarray(features, float)
        d[:, 1:3] = wrap_angle(d[:, 1:3])
        return np.sqrt(np.sum((d / self.spans) ** 2, axis=1))

    def save(self, path: str | Path) -> Path:
        """Write the library as one compressed ``.npz``, atomically.

        Parameters
        ----------
        path : str or Path
            The file (folders are created).

        Returns
        -------
        Path
        """
        buffer = io.BytesIO()
        arrays = {name: getattr(self, name) for name in ("features", "spans", "x0", "current", "w", "lam_x", "lam_g",
                                                         "sensitivity", "cost", "iterations")}
        meta = {"version": LIBRARY_VERSION, "key": self.key, "scenario": self.scenario, "N": self.N,
                "options": self.options}
        np.savez_compressed(buffer, meta=np.array(json.dumps(meta)), **arrays)
        return atomic_write_bytes(path, buffer.getvalue())


@dataclass(frozen=True)
class WarmStart:
    """The warm start of one request (:func:`warm_start`).

    Attributes
    ----------
    guess : Solution
        Decision vector and multipliers to start the solver from (``status`` "library").
    nearest : int
        Index of the nearest plan in the library.
    distance : float
        Its normalised distance from the request.
    neighbours : numpy.ndarray of int
        The plans blended (nearest first).
    lookup_time : float
        CPU time of the lookup and the shift [s].
    features : numpy.ndarray, shape (7,)
        The nearest plan's start features (:data:`FEATURES`).
    plans : int
        Plans in the library.
    """

    guess: Solution
    nearest: int
    distance: float
    neighbours: np.ndarray
    lookup_time: float
    features: np.ndarray
    plans: int


def library_key(problem: DockingProblem) -> str:
    """SHA-256 of what the plans of ``problem`` depend on, apart from the start and the current.

    Parameters
    ----------
    problem : DockingProblem
        Supplies the vehicle's parameter values (``model.param_names``, ``params``), the model's options,
        the scenario's sections other than ``initial`` and ``current`` (and its ``discretisation.intervals``:
        ``N`` is the problem's), the funnel form, the transcription and ``N``.

    Returns
    -------
    str
        64 hexadecimal digits.
    """
    scenario = problem.scenario
    description = {
        "version": LIBRARY_VERSION, "vehicle": problem.vehicle.name,
        "params": dict(zip(problem.model.param_names, (float(v).hex() for v in problem.params), strict=True)),
        "model": repr(problem.model.options), "dof": scenario.dof,
        "scenario": {name: getattr(scenario, name) for name in _SECTIONS if name != "discretisation"},
        "discretisation": {k: v for k, v in scenario.discretisation.items() if k != "intervals"},
        "funnel": problem.funnel, "soft": problem.soft, "point": problem.point,
        "transcription": problem.transcription, "N": problem.N, "size": problem.layout.size,
        "ng": int(problem.lbg.size),
    }
    text = json.dumps(description, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def default_path(scenario: Scenario) -> Path:
    """Where the library of ``scenario`` is kept: ``cache_dir() / "plans" / "<name>.npz"``.

    Parameters
    ----------
    scenario : Scenario

    Returns
    -------
    Path
    """
    return cache_dir() / "plans" / f"{scenario.name}.npz"


def start_features(problem: DockingProblem, x0: np.ndarray, current: np.ndarray) -> np.ndarray:
    """The :data:`FEATURES` of a start, in the dock frame.

    Parameters
    ----------
    problem : DockingProblem
        Supplies the dock and the state and current names.
    x0 : numpy.ndarray, shape (nx,)
        Reduced start state [m/s, rad/s, m, rad] (``problem.dyn.state_names`` order).
    current : numpy.ndarray, shape (nc,)
        NED current [m/s] (``problem.model.current_names`` order).

    Returns
    -------
    numpy.ndarray, shape (7,)
        Range [m] from the dock, bearing off the axis [rad] (positive to starboard of the axis, as
        :func:`auvsym.ocp.study.case_conditions`), heading error [rad], depth below the dock [m], surge
        speed [m/s], current along and across the axis [m/s]. States a 3DOF model does not have count 0.
    """
    names = problem.dyn.state_names
    x0 = np.asarray(x0, float)
    dock = problem.scenario.dock

    def get(name, default=0.0):
        return float(x0[names.index(name)]) if name in names else default

    c, s = math.cos(dock["heading"]), math.sin(dock["heading"])
    dx, dy = get("x") - dock["x"], get("y", dock["y"]) - dock["y"]
    along, lateral = c * dx + s * dy, -s * dx + c * dy
    heading = get("psi", dock["heading"]) - dock["heading"]
    flow = dict(zip(problem.model.current_names, np.asarray(current, float), strict=True))
    cx, cy = flow.get("current_x", 0.0), flow.get("current_y", 0.0)
    return np.array([math.hypot(along, lateral), math.atan2(lateral, -along),
                     float(wrap_angle(heading)), get("z") - dock["depth"], get("u"),
                     c * cx + s * cy, -s * cx + c * cy])


def _spans(problem: DockingProblem, options: StudyOptions) -> np.ndarray:
    six = problem.scenario.dof == 6
    spans = np.array([options.range[1] - options.range[0], math.radians(2 * options.bearing_deg) if six else 0.0,
                      math.radians(2 * options.heading_deg) if six else 0.0, 2 * options.depth_offset,
                      options.speed[1] - options.speed[0], 2 * options.current_speed,
                      2 * options.current_speed if six else 0.0])
    return np.maximum(spans, _MIN_SPAN)


def _warm_solver(problem: DockingProblem, warm: bool = True, guard: float | None = None) -> Solver:
    """IPOPT for re-solves from a stored plan (:data:`WARM_MAX_ITER` iterations, ``guard`` s of wall time at
    most), built once per problem."""
    key = (id(problem), warm, guard)
    if key not in _SOLVERS or _SOLVERS[key].problem is not problem:
        options = {"ipopt.max_iter": WARM_MAX_ITER, **({} if guard is None else {"ipopt.max_wall_time": float(guard)})}
        _SOLVERS[key] = Solver(problem, "ipopt", warm=warm, options=options)
    return _SOLVERS[key]


def _solution(problem: DockingProblem, w: np.ndarray, lam_g: np.ndarray, lam_x: np.ndarray, current: np.ndarray,
              cost: float = math.nan) -> Solution:
    X, T, adot, _ = problem.layout.split(w)
    return Solution(w=w, X=X, adot=adot, T=T, t=np.linspace(0, T, problem.N + 1), success=True, status="library",
                    iterations=0, solve_time=0.0, cost=cost, energy=math.nan, smoothness=math.nan,
                    max_violation=math.nan, lam_g=lam_g, lam_x=lam_x, current=np.asarray(current, float))


def _plan_one(scenario: Scenario, problem: DockingProblem, x0: np.ndarray, current: np.ndarray,
              guard: float | None) -> tuple[Solution | None, int]:
    """The optimum of one start on ``problem``: a cold solve from the autopilot guess, else the robust path
    of :func:`auvsym.ocp.plan.plan_case` (its plan resampled onto ``problem`` and solved again there)."""
    from .plan import _solver
    from .verify import resampled

    solver = _solver(problem, "ipopt", False, guard)
    try:
        solution = solver.solve(x0=x0, current=current, check=False)
    except ValueError:  # no autopilot path to the dock
        solution = None
    if solution is not None and solution.success:
        return solution, solution.iterations
    planned_problem, planned, _, _ = plan_case(scenario, x0, current, guard=guard)
    if planned is None or not planned.success:
        return None, -1
    guess = planned if planned_problem is problem else resampled(problem, planned).w
    solution = solver.solve(guess, x0=x0, current=current, check=False)
    return (solution, -1) if solution.success else (None, -1)


def _sensitivity(problem: DockingProblem, solution: Solution) -> np.ndarray:
    """The plan's ``dw*/dp``, or NaN where its KKT matrix cannot be factorised (the plan is then shifted)."""
    try:
        return optimum_sensitivity(problem, solution)
    except RuntimeError:  # SuperLU: singular even with the regularisation
        return np.full((problem.layout.size, problem.dyn.nx + problem.dyn.nc), np.nan)


def build_library(scenario: Scenario, plans: int = 40, seed: int = 0, options: StudyOptions | None = None,
                  intervals: int | None = None, guard: float | None = 120.0, progress: bool = False,
                  path: str | Path | None = None, write: bool = True) -> PlanLibrary:
    """Plan ``plans`` starts of the capture study's sampler on one problem and store them.

    Parameters
    ----------
    scenario : Scenario
        The dock, model and everything but the start and current.
    plans : int
        Starts to draw (:func:`auvsym.ocp.study.sample_cases`); those no plan is found for are left out.
    seed : int
        Seed of the sampler.
    options : StudyOptions, optional
        The factors' ranges; default :class:`~auvsym.ocp.study.StudyOptions` with the scenario's
        horizontal current speed (its direction is drawn).
    intervals : int, optional
        ``N`` of the plans (default: the scenario's ``discretisation.intervals``).
    guard : float or None
        Wall-clock limit [s] of every solver call.
    progress : bool
        Show a tqdm progress bar (on stderr).
    path : str or Path, optional
        Where to write it (default :func:`default_path`).
    write : bool
        Write it (:meth:`PlanLibrary.save`); False only returns it.

    Returns
    -------
    PlanLibrary

    Raises
    ------
    LibraryError
        No start could be planned.
    """
    from tqdm import tqdm

    if options is None:
        options = StudyOptions(current_speed=math.hypot(*scenario.current_ned[:2]))
    problem = _problem(scenario, intervals)
    cases = sample_cases(scenario, plans, seed=seed, options=options)
    rows = []
    for case in tqdm(cases, desc="plan library", unit="plan", disable=not progress):
        x0, current = case_conditions(problem, case, options)
        solution, iterations = _plan_one(scenario, problem, x0, current, guard)
        if solution is not None:
            rows.append((start_features(problem, x0, current), x0, current, solution, iterations,
                         _sensitivity(problem, solution)))
    if not rows:
        raise LibraryError(f"scenario {scenario.name!r}: none of the {plans} starts could be planned on "
                           f"N = {problem.N}; no library written")
    library = PlanLibrary(
        key=library_key(problem), scenario=scenario.name, N=problem.N,
        features=np.array([r[0] for r in rows]), spans=_spans(problem, options), x0=np.array([r[1] for r in rows]),
        current=np.array([r[2] for r in rows]), w=np.array([r[3].w for r in rows]),
        lam_x=np.array([r[3].lam_x for r in rows]), lam_g=np.array([r[3].lam_g for r in rows]),
        sensitivity=np.array([r[5] for r in rows], np.float32), cost=np.array([r[3].cost for r in rows]),
        iterations=np.array([r[4] for r in rows], int),
        options={**asdict(options), "seed": seed, "requested": plans})
    if write:
        library.save(default_path(scenario) if path is None else path)
    return library


def load_library(path: str | Path, problem: DockingProblem | None = None) -> PlanLibrary:
    """Read a library, and check it was built for ``problem``.

    Parameters
    ----------
    path : str or Path
        The ``.npz`` of :meth:`PlanLibrary.save`.
    problem : DockingProblem, optional
        The problem it must be for (its :func:`library_key`); None skips the check.

    Returns
    -------
    PlanLibrary

    Raises
    ------
    LibraryError
        The file is missing or unreadable, of another format version, or its key is not ``problem``'s.
    """
    path = Path(path)
    if not path.is_file():
        raise LibraryError(f"no plan library at {path}: build it first (auvsym dock SCENARIO --library build)")
    try:
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            arrays = {name: data[name] for name in data.files if name != "meta"}
    except (OSError, ValueError, KeyError) as exc:
        raise LibraryError(f"plan library {path} is unreadable ({exc}); build it again") from exc
    if meta.get("version") != LIBRARY_VERSION:
        raise LibraryError(f"plan library {path} has format version {meta.get('version')}, this auvsym reads "
                           f"{LIBRARY_VERSION}: build it again")
    library = PlanLibrary(key=meta["key"], scenario=meta["scenario"], N=int(meta["N"]), options=meta["options"],
                          **arrays)
    if problem is not None:
        key = library_key(problem)
        if key != library.key:
            raise LibraryError(
                f"plan library {path} was built for another vehicle/scenario/horizon (hash {library.key[:12]}, "
                f"scenario {library.scenario!r}, N = {library.N}; this request: hash {key[:12]}, scenario "
                f"{problem.scenario.name!r}, N = {problem.N}): rebuild it (--library build)")
    return library


def warm_start(problem: DockingProblem, library: PlanLibrary, x0: np.ndarray, current: np.ndarray,
               neighbours: int = 1, rank: int = 0) -> WarmStart:
    """The warm start of a request from its nearest plans (module docstring).

    Each neighbour ``i`` predicts the request's optimum to first order, ``w_i + dw*/dp (p - p_i)`` with
    ``p = [x0; c]`` (heading wrapped), clipped to the variable bounds; a neighbour without a sensitivity is
    shifted instead: its nodes moved by the start offset ``dx = x0 - x0_i`` times ``1 - k / N`` at node
    ``k``. The predictions are blended with weights ``1 / d_i`` (``d_i`` the normalised distance; a plan at
    distance 0 is taken alone). The multipliers are the nearest plan's.

    Parameters
    ----------
    problem : DockingProblem
        The problem the library was built on (same layout).
    library : PlanLibrary
    x0 : numpy.ndarray, shape (nx,)
        Reduced start state of the request [m/s, rad/s, m, rad].
    current : numpy.ndarray, shape (nc,)
        NED current of the request [m/s].
    neighbours : int
        Plans to blend.
    rank : int
        Skip the ``rank`` nearest plans (0: start from the nearest; 1: from the second nearest, ...).

    Returns
    -------
    WarmStart
    """
    start = time.process_time()
    x0, current = np.asarray(x0, float), np.asarray(current, float)
    distance = library.distances(start_features(problem, x0, current))
    order = np.argsort(distance)[int(rank):int(rank) + max(1, int(neighbours))]
    if distance[order[0]] == 0.0:
        order = order[:1]
    weights = 1.0 / np.maximum(distance[order], 1e-12)
    blend = sum(weight * _predicted(problem, library, i, x0, current)
                for i, weight in zip(order, weights / weights.sum(), strict=True))
    nearest = int(order[0])
    guess = _solution(problem, blend, library.lam_g[nearest].copy(), library.lam_x[nearest].copy(), current)
    return WarmStart(guess=guess, nearest=nearest, distance=float(distance[nearest]), neighbours=order,
                     lookup_time=time.process_time() - start, features=library.features[nearest].copy(),
                     plans=len(library))


def _predicted(problem: DockingProblem, library: PlanLibrary, i: int, x0: np.ndarray, current: np.ndarray
               ) -> np.ndarray:
    """Plan ``i`` carried over to the request ``(x0, current)`` (:func:`warm_start`)."""
    lay, nx = problem.layout, problem.dyn.nx
    angles = [problem.index(n) for n in ("phi", "theta", "psi") if n in problem.dyn.state_names]
    dx = x0 - library.x0[i]
    dx[angles] = wrap_angle(dx[angles])
    sensitivity = library.sensitivity[i]
    if np.all(np.isfinite(sensitivity)):
        low, high = problem.variable_bounds(None)
        return np.clip(library.w[i] + sensitivity @ np.concatenate([dx, current - library.current[i]]), low, high)
    X, T, adot, Xc = lay.split(library.w[i])
    X = X.copy()
    X[:, :nx] += (1.0 - np.arange(lay.N + 1) / lay.N)[:, None] * dx
    return lay.join(X, T, adot, Xc if lay.ncol else None)


def solve_from_library(scenario: Scenario, library: PlanLibrary | str | Path | None = None,
                       x0: np.ndarray | None = None, current: np.ndarray | None = None, neighbours: int = 1,
                       warm: bool = True, warm_radius: float = WARM_RADIUS, tries: int = 2
                       ) -> tuple[Plan, WarmStart]:
    """Plan a request warm-started from a library, falling back to the robust path if the re-solve fails.

    Parameters
    ----------
    scenario : Scenario
        The request's scenario (the library must have been built for it).
    library : PlanLibrary, str or Path, optional
        A loaded library or its file (default :func:`default_path`).
    x0 : numpy.ndarray, shape (nx,), optional
        Reduced start state (default: the scenario's).
    current : numpy.ndarray, shape (nc,), optional
        NED current [m/s] (default: the scenario's).
    neighbours : int
        Plans blended into the warm start (:func:`warm_start`).
    warm : bool
        Re-solve with IPOPT's warm-start options (a small initial barrier parameter) and the nearest
        plan's multipliers (default) when the nearest plan is within ``warm_radius``; otherwise, or with
        False, IPOPT's cold options from the shifted plan (its primal only).
    warm_radius : float
        Largest normalised distance of a warm re-solve (:data:`WARM_RADIUS`).
    tries : int
        Nearest plans tried in turn, each re-solve stopped after :data:`WARM_MAX_ITER` iterations, before
        the robust path of :func:`auvsym.ocp.plan.plan` takes over.

    Returns
    -------
    plan : Plan
        Attempts: the re-solves from the library (labels naming the plan used and its distance), and the
        robust path's if they failed.
    start : WarmStart
        The warm start of the last re-solve from the library.

    Raises
    ------
    LibraryError
        The library is missing, unreadable or was built for another problem.
    """
    from .plan import plan

    if not isinstance(library, PlanLibrary):
        path = default_path(scenario) if library is None else Path(library)
        if not path.is_file():
            raise LibraryError(f"no plan library at {path}: build it first (auvsym dock SCENARIO --library build)")
        with np.load(path, allow_pickle=False) as data:  # N first: the problem to check the key against
            N = int(json.loads(str(data["meta"]))["N"])
        library = load_library(path, _problem(scenario, N))
    problem = _problem(scenario, library.N)
    if library_key(problem) != library.key:
        raise LibraryError(f"plan library of {library.scenario!r} (hash {library.key[:12]}) was built for another "
                           f"vehicle/scenario/horizon than {scenario.name!r} (hash {library_key(problem)[:12]})")
    x0 = problem.initial_state() if x0 is None else np.asarray(x0, float)
    current = problem.current() if current is None else np.asarray(current, float)
    attempts = []
    for rank in range(min(tries, len(library))):
        ws = warm_start(problem, library, x0, current, neighbours, rank)
        use_warm = warm and ws.distance <= warm_radius
        solution = _warm_solver(problem, use_warm).solve(ws.guess if use_warm else ws.guess.w, x0=x0,
                                                         current=current, check=False)
        label = f"keep-out funnel, N = {problem.N}, from library plan {ws.nearest} (distance {ws.distance:.3f})"
        attempts.append(Attempt(label, "ipopt", solution.status, solution.iterations, solution.solve_time,
                                solution.success))
        if solution.success:
            return Plan(problem, solution, "solved", [], attempts), ws
    fallback = plan(scenario, x0, current)
    return Plan(fallback.problem, fallback.solution, fallback.verdict, fallback.reasons,
                attempts + fallback.attempts), ws


def build_command(scenario: Scenario, plans: int = 40, guard: float | None = 120.0) -> int:
    """``auvsym dock SCENARIO --library build``: build and store the scenario's library, with a progress bar.

    Parameters
    ----------
    scenario : Scenario
    plans : int
        Starts to draw.
    guard : float or None
        Wall-clock limit [s] of every solver call.

    Returns
    -------
    int
        Exit status (0).
    """
    start = time.perf_counter()
    library = build_library(scenario, plans, guard=guard, progress=True)
    print(f"plan library of {scenario.name!r}: {len(library)} of {plans} starts planned on N = {library.N} in "
          f"{time.perf_counter() - start:.0f} s; wrote {default_path(scenario)} (hash {library.key[:12]})")
    return 0


def use_command(scenario: Scenario) -> Plan:
    """``auvsym dock SCENARIO --library use``: the scenario's start planned from its library; prints one
    line naming the plan used and its distance.

    Parameters
    ----------
    scenario : Scenario

    Returns
    -------
    Plan

    Raises
    ------
    LibraryError
        The library is missing or was built for another vehicle, scenario or horizon.
    """
    result, ws = solve_from_library(scenario)
    used = next(a for a in result.attempts if f"library plan {ws.nearest} " in a.label)
    names = ", ".join(f"{name} {value:.3g}" for name, value in zip(FEATURES, ws.features, strict=True))
    fallback = "" if used.success else "; the robust path took over"
    print(f"library: warm start from plan {ws.nearest} of {ws.plans} at normalised distance {ws.distance:.3f} "
          f"(its start: {names}); re-solve {used.status}, {used.iterations} iterations, {used.time:.3f} s "
          f"(lookup {ws.lookup_time * 1e3:.1f} ms){fallback}")
    return result
