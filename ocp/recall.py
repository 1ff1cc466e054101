"""Remembered plans: the solved plan of a request, kept to warm-start the same request the next time.

``auvsym dock`` remembers the plan it solved (its decision vector and multipliers, on the horizon and
funnel form the robust path of :mod:`auvsym.ocp.plan` chose) under a key of the request (every
section of the scenario, its start and current included), with the
:func:`auvsym.ocp.library.library_key` of the problem it was solved on (the vehicle's parameter values,
the model's options, the horizon), which must match the problem rebuilt when it is used. The next run
of the same request re-solves the same NLP from there with IPOPT's warm start: the same optimum in a
few iterations instead of the cold path's hundred and more, and so also fast on CasADi's virtual
machine while the compiled derivatives are still being built. A bundled scenario may ship its own
plan (``scenarios/<name>.plan.npz`` beside its TOML, written by ``python -m auvsym.ocp.recall NAME``),
so that the first run on a fresh machine starts there too.

A remembered plan never changes the problem, only where the solver starts: a record whose problem key
differs from the problem rebuilt today (another vehicle table or model option) is not used, and a
re-solve that does not converge falls back to the cold path. Records are compressed ``.npz`` files
(NumPy only, no pickles) under :func:`auvsym.codegen.cache.cache_dir` ``/plans/requests/``, written
atomically.
"""

from __future__ import annotations

import hashlib
import io
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from auvsym.codegen.cache import cache_dir
from auvsym.io import atomic_write_bytes

from .library import _solution, _warm_solver, library_key
from .plan import Attempt, Plan, _problem, _refined
from .scenario import Scenario

__all__ = ["Record", "request_key", "recall", "remember", "bundled_path", "write_bundled"]

_FORMAT = 1  # of the record files (part of the request key)
_SCENARIOS = Path(__file__).parent / "scenarios"


@dataclass(frozen=True)
class Record:
    """One remembered plan.

    Attributes
    ----------
    request : str
        The request key (:func:`request_key`).
    problem_key : str
        :func:`auvsym.ocp.library.library_key` of the problem the plan was solved on.
    intervals : int
        Its ``N``.
    funnel : str
        Its funnel form (``"keep-out"`` or ``"wall"``).
    w, lam_g, lam_x : numpy.ndarray
        Decision vector and multipliers of the optimum.
    """

    request: str
    problem_key: str
    intervals: int
    funnel: str
    w: np.ndarray
    lam_g: np.ndarray
    lam_x: np.ndarray

    def to_bytes(self) -> bytes:
        """The record as the bytes of a compressed ``.npz`` (what :meth:`read` reads back)."""
        buffer = io.BytesIO()
        np.savez_compressed(buffer, request=self.request, problem_key=self.problem_key, intervals=self.intervals,
                            funnel=self.funnel, w=self.w, lam_g=self.lam_g, lam_x=self.lam_x)
        return buffer.getvalue()

    @classmethod
    def read(cls, path: Path) -> Record | None:
        """The record in ``path``; None when it is missing or unreadable (a damaged file is only a lost
        warm start: the cold path runs, and :func:`recall` says so)."""
        try:
            with np.load(path, allow_pickle=False) as data:
                return cls(request=str(data["request"]), problem_key=str(data["problem_key"]),
                           intervals=int(data["intervals"]), funnel=str(data["funnel"]), w=data["w"],
                           lam_g=data["lam_g"], lam_x=data["lam_x"])
        except (OSError, ValueError, KeyError):
            return None


def request_key(scenario: Scenario) -> str:
    """SHA-256 of a request: every section of the scenario (its start and current included), exactly.

    What else a plan depends on (the vehicle's parameter values, the model it builds) is checked when the
    record is used, by its problem key: a record found under this key for a vehicle table edited since is
    named stale and replaced.

    Parameters
    ----------
    scenario : Scenario

    Returns
    -------
    str
        64 hexadecimal digits.
    """
    text = f"{_FORMAT}|{sorted(vars(scenario).items())!r}"
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def records_dir() -> Path:
    """The folder of the remembered plans: ``cache_dir() / "plans" / "requests"``."""
    return cache_dir() / "plans" / "requests"


def _cache_path(key: str) -> Path:
    return records_dir() / f"{key}.npz"


def bundled_path(scenario: Scenario) -> Path:
    """Where a bundled scenario's own plan is shipped: ``scenarios/<name>.plan.npz`` in the package."""
    return _SCENARIOS / f"{scenario.name}.plan.npz"


def recall(scenario: Scenario, guard: float | None = None) -> tuple[Plan | None, str]:
    """Re-solve the scenario's own request from its remembered plan (the cache's, else the bundled one).

    Parameters
    ----------
    scenario : Scenario
        The request: the scenario's start and current.
    guard : float, optional
        Wall-clock limit [s] of the re-solve (IPOPT's ``max_wall_time``) and of a refinement.

    Returns
    -------
    plan : Plan or None
        The solved plan (its one attempt labelled as this warm start); None when no record of this request
        matches today's problem, or its re-solve did not converge.
    note : str
        One line for the user: where the plan came from, or why it was not used ("" when there was none).
    """
    key = request_key(scenario)
    record, source, damaged = None, "", []
    for path, where in ((_cache_path(key), "remembered"), (bundled_path(scenario), "bundled")):
        if not path.exists():
            continue
        found = Record.read(path)
        if found is None:
            damaged.append(str(path))
        elif found.request == key:
            record, source = found, where
            break
    if record is None:
        return None, (f"the plan file {damaged[0]} is unreadable (no warm start); solving afresh" if damaged else "")
    problem = _problem(scenario, record.intervals, record.funnel)
    x0, current = problem.initial_state(), problem.current()
    if library_key(problem) != record.problem_key:
        return None, f"the {source} plan of this request was solved on another problem; solving afresh"
    solver = _warm_solver(problem, guard=guard)
    start = time.perf_counter()
    solution = solver.solve(_solution(problem, record.w, record.lam_g, record.lam_x, current), x0=x0,
                            current=current, check=False)
    label = f"warm start from the {source} plan of this request, N = {problem.N}"
    attempts = [Attempt(label, "ipopt", solution.status, solution.iterations, time.perf_counter() - start,
                        solution.success)]
    if not solution.success:
        return None, f"the {source} plan of this request did not re-solve ({solution.status}); solving afresh"
    problem, solution = _refined(scenario, problem, solution, "ipopt", guard, x0, current, attempts)
    return Plan(problem, solution, "solved", [], attempts), f"warm-started from the {source} plan of this request"


def remember(scenario: Scenario, result: Plan, path: Path | None = None) -> Path | None:
    """Keep the solved plan of the scenario's own request for the next run.

    Parameters
    ----------
    scenario : Scenario
        The request (its start and current).
    result : Plan
        A solved plan of that request (anything else is not kept).
    path : Path, optional
        Where to write it (default: the cache's record of the request).

    Returns
    -------
    Path or None
        The file written, or None when there was nothing to keep.
    """
    if result.verdict != "solved" or result.solution is None:
        return None
    key = request_key(scenario)
    solution = result.solution
    record = Record(request=key, problem_key=library_key(result.problem), intervals=result.problem.N,
                    funnel=result.problem.funnel, w=solution.w, lam_g=solution.lam_g, lam_x=solution.lam_x)
    return atomic_write_bytes(_cache_path(key) if path is None else path, record.to_bytes())


def write_bundled(name: str) -> Path:
    """Solve a bundled scenario's own request by the cold robust path and write its shipped plan.

    Parameters
    ----------
    name : str
        A bundled scenario (:func:`auvsym.ocp.load_scenario`).

    Returns
    -------
    Path
        :func:`bundled_path` of the scenario.

    Raises
    ------
    RuntimeError
        The scenario's request did not solve.
    """
    from .plan import plan
    from .scenario import load_scenario

    scenario = load_scenario(name)
    result = plan(scenario)
    if result.verdict != "solved":
        raise RuntimeError(f"scenario {name}: {result.message()}")
    return remember(scenario, result, bundled_path(scenario))


if __name__ == "__main__":  # python -m auvsym.ocp.recall NAME ...: regenerate the shipped plans
    for argument in sys.argv[1:] or ["default"]:
        print(f"wrote {write_bundled(argument)}")
