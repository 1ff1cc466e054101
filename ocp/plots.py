"""Trajectory file and figures of a docking solution (matplotlib, Agg backend: no screen needed)."""

from __future__ import annotations

import io
import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from auvsym.io import atomic_write_bytes, atomic_write_netcdf, atomic_write_text

if TYPE_CHECKING:  # type hints only: plotting needs no solver
    from .problem import DockingProblem
    from .solve import Solution
    from .study import StudyResult
    from .verify import DockingOutcome

__all__ = ["trajectory_table", "write_trajectory", "write_plots", "write_capture_map"]


def trajectory_table(problem: DockingProblem, solution: Solution) -> tuple[list[str], np.ndarray]:
    """Columns (names with units) and rows of the optimal trajectory at the nodes, in user units
    (degrees, RPM).

    Parameters
    ----------
    problem : DockingProblem
        The problem ``solution`` solves (state and actuator names, scaling, dock frame).
    solution : Solution
        The plan.

    Returns
    -------
    names : list of str
        ``t [s]``, the reduced states (``u [m/s]``, ``q [deg/s]``, ``x [m]``, ``theta [deg]``, ...), the
        actuators in physical units (``n_prop [RPM]``, ``delta_s [deg]``, ...), then ``along``,
        ``lateral``, ``vertical`` [m] in the dock frame.
    rows : numpy.ndarray, shape (N+1, len(names))
        One row per node.
    """
    dyn = problem.dyn
    X = solution.X
    along, lateral, vertical, heading, pitch = problem.dock_frame(X)
    names, cols = ["t [s]"], [solution.t]
    for j, n in enumerate(dyn.state_names):
        angle = n in ("q", "r", "theta", "psi")
        unit = {"u": "m/s", "v": "m/s", "w": "m/s", "q": "deg/s", "r": "deg/s", "theta": "deg",
                "psi": "deg"}.get(n, "m")
        names.append(f"{n} [{unit}]")
        cols.append(np.degrees(X[:, j]) if angle else X[:, j])
    for j, n in enumerate(dyn.actuator_names):
        value = dyn.actuator_scale[j] * X[:, dyn.nx + j]
        names.append(f"{n} [{'deg' if n.startswith('delta') else 'RPM'}]")
        cols.append(np.degrees(value) if n.startswith("delta") else value)
    names += ["along [m]", "lateral [m]", "vertical [m]"]
    cols += [along, lateral, vertical]
    return names, np.column_stack(cols)


def write_trajectory(path: str | Path, problem: DockingProblem, solution: Solution) -> Path:
    """Write the trajectory table (atomically) as CSV, or as NetCDF-3 for a ``.nc`` path.

    Parameters
    ----------
    path : str or Path
        File to write. CSV: a header row of the column names of :func:`trajectory_table` ("u [m/s]").
        NetCDF: one variable per column along the dimension ``node``, its unit as the ``units``
        attribute, and the solver status, iterations and final time as global attributes.
    problem : DockingProblem
        The problem ``solution`` solves.
    solution : Solution
        The plan.

    Returns
    -------
    Path
        The file written.
    """
    names, rows = trajectory_table(problem, solution)
    if Path(path).suffix.lower() == ".nc":
        variables = {}
        for name, column in zip(names, rows.T, strict=True):
            base, unit = name.split(" [")
            variables[base] = (column, unit.rstrip("]"))
        attributes = {"title": f"auvsym docking trajectory, scenario {problem.scenario.name}",
                      "status": solution.status, "iterations": str(solution.iterations),
                      "final_time_s": f"{solution.T:.9g}"}
        return atomic_write_netcdf(path, "node", variables, attributes)
    buffer = io.StringIO()
    buffer.write(",".join(names) + "\n")
    np.savetxt(buffer, rows, delimiter=",", fmt="%.9g")
    return atomic_write_text(path, buffer.getvalue())


def _save(fig, path):
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110, bbox_inches="tight")
    atomic_write_bytes(path, buffer.getvalue())


def write_plots(folder: str | Path, problem: DockingProblem, solution: Solution,
                closed_loop: DockingOutcome | None = None) -> list[Path]:
    """Write the figures into ``folder``: ``path3d.png`` (with the funnel), ``offsets.png`` (depth and
    lateral offset vs distance), ``speed.png``, ``actuators.png``, ``ctt_vs_fins.png``.

    Parameters
    ----------
    folder : str or Path
        Output folder (created if missing); existing figures are replaced atomically.
    problem : DockingProblem
        The problem ``solution`` solves.
    solution : Solution
        The plan.
    closed_loop : ocp.verify.DockingOutcome, optional
        A closed-loop flight, drawn beside the plan in the path and offset figures.

    Returns
    -------
    list of Path
        The five PNG files written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    sc, dyn = problem.scenario, problem.dyn
    along, lateral, vertical, heading, pitch = problem.dock_frame(solution.X)
    written = []

    # 3D path in the dock frame with the funnel cone
    fig = plt.figure(figsize=(8, 6))
    ax = fig.add_subplot(projection="3d")
    ax.plot(along, lateral, vertical, "b-", label="optimal plan")
    if closed_loop is not None:
        cl = problem.dock_frame(closed_loop.X)
        ax.plot(cl[0], cl[1], cl[2], "r--", label="closed loop (TVLQR)")
    fun = sc.funnel
    d = np.linspace(0, fun["length"], 12)
    phi = np.linspace(0, 2 * math.pi, 36)
    D, PHI = np.meshgrid(d, phi)
    Rr = fun["mouth_radius"] + D * math.tan(fun["half_angle"])
    ax.plot_wireframe(-D, Rr * np.cos(PHI), Rr * np.sin(PHI), color="gray", linewidth=0.4, alpha=0.6)
    ax.set_xlabel("along dock axis [m]")
    ax.set_ylabel("lateral [m]")
    ax.set_zlabel("vertical (down) [m]")
    ax.invert_zaxis()
    ax.legend()
    ax.set_title(f"{sc.name}: approach path and funnel")
    written.append(folder / "path3d.png")
    _save(fig, written[-1])
    plt.close(fig)

    # offsets vs distance to dock
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    dist = -along
    cone = fun["mouth_radius"] + np.clip(dist, 0, fun["length"]) * math.tan(fun["half_angle"])
    inside = dist <= fun["length"]
    for ax, value, label in ((axes[0], vertical, "vertical offset (down) [m]"),
                             (axes[1], lateral, "lateral offset [m]")):
        ax.plot(dist, value, "b-", label="plan")
        if closed_loop is not None:
            cl = problem.dock_frame(closed_loop.X)
            ax.plot(-cl[0], cl[2] if ax is axes[0] else cl[1], "r--", label="closed loop")
        ax.plot(dist[inside], cone[inside], "k:", dist[inside], -cone[inside], "k:")
        ax.set_ylabel(label)
        ax.grid(True)
    axes[0].invert_yaxis()
    axes[1].set_xlabel("distance to dock plane [m]")
    axes[1].invert_xaxis()
    axes[0].legend()
    written.append(folder / "offsets.png")
    _save(fig, written[-1])
    plt.close(fig)

    # speed
    fig, ax = plt.subplots(figsize=(8, 4))
    for name in ("u", "v", "w"):
        if name in dyn.state_names:
            ax.plot(solution.t, solution.X[:, problem.index(name)], label=f"{name} [m/s]")
    ax.axhline(sc.terminal["speed_max"], color="k", linestyle=":", label="max entry speed")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("body velocity [m/s]")
    ax.grid(True)
    ax.legend()
    written.append(folder / "speed.png")
    _save(fig, written[-1])
    plt.close(fig)

    # actuators
    fig, axes = plt.subplots(dyn.na, 1, figsize=(8, 1.6 * dyn.na), sharex=True)
    for j, name in enumerate(dyn.actuator_names):
        value = dyn.actuator_scale[j] * solution.X[:, dyn.nx + j]
        fin = name.startswith("delta")
        axes[j].plot(solution.t, np.degrees(value) if fin else value)
        axes[j].set_ylabel(f"{name}\n[{'deg' if fin else 'RPM'}]")
        axes[j].grid(True)
    axes[-1].set_xlabel("t [s]")
    written.append(folder / "actuators.png")
    _save(fig, written[-1])
    plt.close(fig)

    # CTT vs fin usage over speed (share of each actuator's limit)
    fig, ax = plt.subplots(figsize=(8, 4))
    u = solution.X[:, problem.index("u")]
    for j, name in enumerate(dyn.actuator_names):
        if name != "n_prop":
            style = "-" if name.startswith("delta") else "--"
            ax.plot(u, np.abs(solution.X[:, dyn.nx + j]), style, label=name)
    ax.set_xlabel("surge speed u [m/s]")
    ax.set_ylabel("|actuator| / limit")
    ax.set_title("fins (solid) vs cross-tunnel thrusters (dashed) along the approach")
    ax.invert_xaxis()
    ax.grid(True)
    ax.legend(fontsize=8)
    written.append(folder / "ctt_vs_fins.png")
    _save(fig, written[-1])
    plt.close(fig)
    return written


def write_capture_map(path: str | Path, result: StudyResult, bins: tuple[int, int] = (6, 4)) -> Path:
    """Capture-probability map of a study over initial bearing (from the dock axis) and range.

    Each cell of a ``bins = (bearing bins, range bins)`` grid is coloured by its captured fraction and
    labelled ``captured/runs``; the runs are drawn on top (dots captured, crosses missed, open squares
    where the solver did not converge).

    Parameters
    ----------
    path : str or Path
        PNG file to write (atomically).
    result : ocp.study.StudyResult
        The study; each case gives ``bearing`` [rad], ``range`` [m], ``captured`` and ``converged``.
    bins : tuple of int
        Number of (bearing, range) cells; bearing spans +-max |bearing| [deg], range its min to max [m].

    Returns
    -------
    Path
        The file written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cases = result.cases
    bearing = np.degrees([c["bearing"] for c in cases])
    ranges = np.array([c["range"] for c in cases])
    captured = np.array([bool(c["captured"]) for c in cases])
    converged = np.array([bool(c["converged"]) for c in cases])
    span = max(float(np.max(np.abs(bearing))), 1e-3)
    b_edges = np.linspace(-span, span, bins[0] + 1)
    r_edges = np.linspace(float(ranges.min()), float(ranges.max()) + 1e-9, bins[1] + 1)
    runs, _, _ = np.histogram2d(bearing, ranges, [b_edges, r_edges])
    hits, _, _ = np.histogram2d(bearing[captured], ranges[captured], [b_edges, r_edges])
    fraction = np.where(runs > 0, hits / np.maximum(runs, 1), np.nan)
    fig, ax = plt.subplots(figsize=(8, 5))
    mesh = ax.pcolormesh(b_edges, r_edges, fraction.T, cmap="RdYlGn", vmin=0.0, vmax=1.0, shading="flat")
    fig.colorbar(mesh, ax=ax, label="capture probability")
    for i in range(bins[0]):
        for j in range(bins[1]):
            if runs[i, j]:
                ax.text(0.5 * (b_edges[i] + b_edges[i + 1]), 0.5 * (r_edges[j] + r_edges[j + 1]),
                        f"{int(hits[i, j])}/{int(runs[i, j])}", ha="center", va="center", fontsize=9)
    ax.plot(bearing[captured], ranges[captured], "k.", markersize=4, label="captured")
    ax.plot(bearing[~captured & converged], ranges[~captured & converged], "kx", label="missed")
    ax.plot(bearing[~converged], ranges[~converged], "ks", markerfacecolor="none", label="solver failed")
    ax.set_xlabel("initial bearing from the dock axis [deg]")
    ax.set_ylabel("initial range [m]")
    ax.set_title(f"{result.scenario}: captured {int(captured.sum())}/{len(cases)} runs")
    ax.legend(fontsize=8, loc="upper right")
    path = Path(path)
    _save(fig, path)
    plt.close(fig)
    return path
