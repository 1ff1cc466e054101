"""Trajectory file and figures of a docking solution (matplotlib, Agg backend: no screen needed)."""

from __future__ import annotations

import io
import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from auvsym.io import atomic_write_bytes, atomic_write_netcdf, atomic_write_text

if TYPE_CHECKING:  # type hints only: plotting needs no solver
    from matplotlib.figure import Figure

    from .problem import DockingProblem
    from .solve import Solution
    from .study import StudyResult
    from .verify import DockingOutcome

__all__ = ["trajectory_table", "write_trajectory", "write_plots", "write_capture_map", "funnel_figure",
           "alignment_figure"]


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


def _figure(figsize: tuple[float, float]) -> Figure:
    """A figure of its own, outside pyplot's state: no figure manager to close, and pyplot (with its backend
    machinery, 0.4-0.8 s to import here) is never loaded."""
    from matplotlib.figure import Figure

    return Figure(figsize=figsize)


def _save(fig, path):
    buffer = io.BytesIO()
    # zlib level 1: 13 % faster to write than the default 6 here, 15 % larger files
    fig.savefig(buffer, format="png", dpi=110, bbox_inches="tight", pil_kwargs={"compress_level": 1})
    atomic_write_bytes(path, buffer.getvalue())


def _hull_outline(problem: DockingProblem, X: np.ndarray, view: str) -> np.ndarray:
    """The hull's outline (a rectangle of the hull's length and diameter) of one extended state, projected
    on the dock frame's horizontal (``view="top"``: along, lateral) or vertical plane (``"side"``: along,
    vertical), shape (5, 2) [m]."""
    geometry = problem.geometry
    along, lateral, vertical, heading, pitch = (float(v) for v in problem.dock_frame(X))
    if view == "top":
        angle, second = heading, lateral
        length = math.cos(pitch)  # the hull's axis foreshortened in this projection
    else:
        angle, second = -pitch, vertical  # nose down (theta < 0) points the bow down (+vertical)
        length = math.cos(heading)
    axis = np.array([math.cos(angle), math.sin(angle)])
    normal = np.array([-axis[1], axis[0]])
    centre = np.array([along, second])
    bow, stern = centre + geometry.bow * length * axis, centre - geometry.stern * length * axis
    r = geometry.radius * normal
    return np.array([bow + r, stern + r, stern - r, bow - r, bow + r])


def _funnel_section(problem: DockingProblem, ax, view: str, paths: list, instants: np.ndarray) -> None:
    """One section of the funnel figure: the wall and the dock's tube, the CB paths, hull outlines."""
    sc, geometry = problem.scenario, problem.geometry
    fun = sc.funnel
    rm, L, tan = fun["mouth_radius"], fun["length"], math.tan(fun["half_angle"])
    from .geometry import WALL_THICKNESS

    for sign in (1, -1):
        wall = np.array([[0, rm], [-L, rm + L * tan], [-L, rm + L * tan + WALL_THICKNESS], [0, rm + WALL_THICKNESS]])
        ax.fill(wall[:, 0], sign * wall[:, 1], color="0.6", label="funnel wall" if sign > 0 else None)
        tube = np.array([[0, rm], [geometry.tube_length, rm], [geometry.tube_length, rm + WALL_THICKNESS],
                         [0, rm + WALL_THICKNESS]])
        ax.fill(tube[:, 0], sign * tube[:, 1], color="0.35", label="dock" if sign > 0 else None)
    column = 1 if view == "top" else 2
    for (_t, X, style, label) in paths:
        frame = problem.dock_frame(X)
        ax.plot(frame[0], frame[column], style, label=label, linewidth=1.2)
    t, X = paths[0][0], paths[0][1]
    for k, instant in enumerate(instants):
        outline = _hull_outline(problem, X[int(np.argmin(np.abs(t - instant)))], view)
        ax.plot(outline[:, 0], outline[:, 1], "b-", linewidth=0.8, label="hull (plan)" if k == 0 else None)
    ax.set_xlim(-1.3 * L - 1.0, geometry.tube_length + 0.5)
    ax.set_ylim(-(rm + L * tan + 1.5), rm + L * tan + 1.5)
    ax.set_aspect("equal")
    ax.set_ylabel("lateral (starboard) [m]" if view == "top" else "vertical (down) [m]")
    if view == "side":
        ax.invert_yaxis()
    ax.grid(True, linewidth=0.3)


def funnel_figure(problem: DockingProblem, paths: list, instants: np.ndarray | None = None) -> Figure:
    """The funnel from above and from the side with the dock, the CB paths and the hull's outline.

    Parameters
    ----------
    problem : DockingProblem
    paths : list of tuple
        ``(t [s] (M,), X (M, nX) extended states, matplotlib style, label)``; the hull is drawn on the first.
    instants : numpy.ndarray, optional
        Times [s] of the hull outlines (default: six from where the first path comes within 1.2 funnel
        lengths of the dock plane to its end).

    Returns
    -------
    matplotlib.figure.Figure
    """
    sc = problem.scenario
    if instants is None:
        t, X = paths[0][0], paths[0][1]
        near = np.nonzero(-problem.dock_frame(X)[0] <= 1.2 * sc.funnel["length"])[0]
        instants = np.linspace(t[near[0]] if near.size else t[0], t[-1], 6)
    fig = _figure((10, 8))
    axes = fig.subplots(2, 1, sharex=True)
    for ax, view in zip(axes, ("top", "side"), strict=True):
        _funnel_section(problem, ax, view, paths, instants)
    axes[0].set_title(f"{sc.name}: the hull at {len(instants)} instants in the funnel (top and side views)")
    axes[1].set_xlabel("along the dock axis [m] (dock plane at 0)")
    axes[0].legend(fontsize=8, loc="upper left")
    return fig


def alignment_figure(problem: DockingProblem, paths: list) -> Figure:
    """Lateral and vertical offsets (with the wall's inner offset by the hull's radius), heading error,
    pitch and lateral speed (with the alignment corridor) against the distance to the dock plane.

    Parameters
    ----------
    problem : DockingProblem
    paths : list of tuple
        ``(t [s] (M,), X (M, nX) extended states, matplotlib style, label)``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    sc, geometry = problem.scenario, problem.geometry
    fun = sc.funnel
    fig = _figure((8, 11 if sc.dof == 6 else 5))
    axes = fig.subplots(5 if sc.dof == 6 else 2, 1, sharex=True)

    dist = np.linspace(0, 1.3 * fun["length"], 200)
    inner = geometry.inner_radius(dist, geometry.radius)
    bounds = dict(zip(("heading", "pitch", "lateral_speed") if sc.dof == 6 else ("pitch",),
                      geometry.corridor_bounds(dist), strict=True))
    within = dist <= fun["length"]
    rows = [("vertical", 2, "vertical offset (down) [m]", None, inner, 1.0)]
    if sc.dof == 6:
        rows.insert(0, ("lateral", 1, "lateral offset [m]", None, inner, 1.0))
        rows.append(("heading", 3, "heading error [deg]", None, bounds["heading"], 180 / math.pi))
    rows.append(("pitch", 4, "pitch [deg]", None, bounds["pitch"], 180 / math.pi))
    if sc.dof == 6:
        rows.append(("lateral speed", None, "lateral speed [m/s]", problem.lateral_speed, bounds["lateral_speed"], 1.0))
    for ax, (name, column, label, function, bound, factor) in zip(axes, rows, strict=True):
        for _t, X, style, path_label in paths:
            frame = problem.dock_frame(X)
            value = function(X) if function is not None else frame[column]
            ax.plot(-frame[0], factor * value, style, label=path_label)
        corridor = "wall offset by the hull's radius" if name in ("lateral", "vertical") else "alignment corridor"
        ax.plot(dist[within], factor * bound[within], "k:", dist[within], -factor * bound[within], "k:")
        ax.plot([], [], "k:", label=corridor)
        ax.set_ylabel(label)
        ax.grid(True)
        ax.legend(fontsize=7, loc="upper left")
    axes[-1].set_xlabel("distance to the dock plane [m]")
    axes[-1].set_xlim(1.3 * fun["length"], -0.5)
    axes[0].set_title(f"{sc.name}: alignment in the funnel")
    return fig


def write_plots(folder: str | Path, problem: DockingProblem, solution: Solution,
                closed_loop: DockingOutcome | None = None) -> list[Path]:
    """Write the figures into ``folder``.

    ``path3d.png`` (the path and the funnel), ``funnel.png`` (top and side views of the funnel and the
    dock with the hull's outline at instants inside the funnel), ``alignment.png`` (lateral and vertical
    offsets with the wall's inner offset for the hull's axis, heading error, pitch and lateral speed
    with the alignment corridor, all against the distance to the dock plane), ``speed.png``,
    ``actuators.png`` (with the vehicle's limits and the plan's), ``ctt_vs_fins.png``.

    Parameters
    ----------
    folder : str or Path
        Output folder (created if missing); existing figures are replaced atomically.
    problem : DockingProblem
        The problem ``solution`` solves.
    solution : Solution
        The plan.
    closed_loop : ocp.verify.DockingOutcome, optional
        A closed-loop flight, drawn beside the plan.

    Returns
    -------
    list of Path
        The six PNG files written.
    """
    from .verify import plan_path

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    sc, dyn = problem.scenario, problem.dyn
    t_plan, X_plan = plan_path(problem, solution)
    paths = [(t_plan, X_plan, "b-", "plan")]
    if closed_loop is not None:
        paths.append((closed_loop.t, closed_loop.X, "r--", "closed loop (TVLQR)"))
    written = []

    # 3D path in the dock frame with the funnel cone
    fig = _figure((8, 6))
    ax = fig.add_subplot(projection="3d")
    for _t, X, style, label in paths:
        frame = problem.dock_frame(X)
        ax.plot(frame[0], frame[1], frame[2], style, label=label)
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

    fig = funnel_figure(problem, paths)
    written.append(folder / "funnel.png")
    _save(fig, written[-1])
    fig = alignment_figure(problem, paths)
    written.append(folder / "alignment.png")
    _save(fig, written[-1])
    # speed
    fig = _figure((8, 4))
    ax = fig.subplots()
    for name in ("u", "v", "w"):
        if name in dyn.state_names:
            ax.plot(t_plan, X_plan[:, problem.index(name)], label=f"{name} [m/s]")
    ax.axhline(sc.terminal["speed_max"], color="k", linestyle=":", label="max entry speed")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("body velocity [m/s]")
    ax.grid(True)
    ax.legend()
    written.append(folder / "speed.png")
    _save(fig, written[-1])

    # actuators, with the vehicle's limits and the plan's share of them
    fig = _figure((8, 1.8 * dyn.na))
    axes = fig.subplots(dyn.na, 1, sharex=True)
    for j, name in enumerate(dyn.actuator_names):
        fin = name.startswith("delta")
        unit = (lambda v: np.degrees(v)) if fin else (lambda v: v)  # noqa: E731
        for t, X, style, label in paths:
            axes[j].plot(t, unit(dyn.actuator_scale[j] * X[:, dyn.nx + j]), style, label=label)
        full, planned = problem.actuators[name], problem.plan_actuators[name]
        for bound in (full.low, full.high):
            axes[j].axhline(unit(bound), color="r", linewidth=0.8, label="limit" if bound == full.high else None)
        for bound in (planned.low, planned.high):
            axes[j].axhline(unit(bound), color="r", linestyle=":", linewidth=0.8,
                            label=f"plan limit ({sc.limits['plan_fraction']:.0%})" if bound == planned.high else None)
        axes[j].set_ylabel(f"{name}\n[{'deg' if fin else 'RPM'}]")
        axes[j].grid(True)
    axes[0].legend(fontsize=7, loc="upper right", ncol=4)
    axes[-1].set_xlabel("t [s]")
    written.append(folder / "actuators.png")
    _save(fig, written[-1])

    # CTT vs fin usage over speed (share of each actuator's limit)
    fig = _figure((8, 4))
    ax = fig.subplots()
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
    return written


def write_capture_map(path: str | Path, result: StudyResult, bins: tuple[int, int] = (6, 4)) -> Path:
    """Capture-probability map of a study over initial bearing (from the dock axis) and range.

    Each cell of a ``bins = (bearing bins, range bins)`` grid is coloured by its captured fraction and
    labelled ``captured/runs``; the runs are drawn on top (dots captured, crosses missed, red crosses
    where the hull went through the funnel wall, open squares where the solver did not converge, open
    triangles where the physical checks refused the case). Below, the outcomes stacked over the share of
    the current across the dock axis (what decides most of them: the tunnel thrusters' authority).
    Captured is the hull rule of :class:`auvsym.ocp.verify.DockingOutcome`.

    Parameters
    ----------
    path : str or Path
        PNG file to write (atomically).
    result : ocp.study.StudyResult
        The study; each case gives ``bearing`` [rad], ``range`` [m], ``current_direction`` [rad],
        ``captured``, ``converged``, and
        (optional) ``verdict`` and ``clearance`` [m].
    bins : tuple of int
        Number of (bearing, range) cells; bearing spans +-max |bearing| [deg], range its min to max [m].

    Returns
    -------
    Path
        The file written.
    """
    cases = result.cases
    bearing = np.degrees([c["bearing"] for c in cases])
    ranges = np.array([c["range"] for c in cases])
    captured = np.array([bool(c["captured"]) for c in cases])
    converged = np.array([bool(c["converged"]) for c in cases])
    impossible = np.array([c.get("verdict") == "impossible" for c in cases])
    through = np.array([bool(np.isfinite(c.get("clearance", np.nan)) and c["clearance"] < 0) for c in cases])
    span = max(float(np.max(np.abs(bearing))), 1e-3)
    b_edges = np.linspace(-span, span, bins[0] + 1)
    r_edges = np.linspace(float(ranges.min()), float(ranges.max()) + 1e-9, bins[1] + 1)
    runs, _, _ = np.histogram2d(bearing, ranges, [b_edges, r_edges])
    hits, _, _ = np.histogram2d(bearing[captured], ranges[captured], [b_edges, r_edges])
    fraction = np.where(runs > 0, hits / np.maximum(runs, 1), np.nan)
    fig = _figure((8, 8.5))
    ax, by_current = fig.subplots(2, 1, height_ratios=(5, 2.5))
    mesh = ax.pcolormesh(b_edges, r_edges, fraction.T, cmap="RdYlGn", vmin=0.0, vmax=1.0, shading="flat")
    fig.colorbar(mesh, ax=ax, label="capture probability")
    for i in range(bins[0]):
        for j in range(bins[1]):
            if runs[i, j]:
                ax.text(0.5 * (b_edges[i] + b_edges[i + 1]), 0.5 * (r_edges[j] + r_edges[j + 1]),
                        f"{int(hits[i, j])}/{int(runs[i, j])}", ha="center", va="center", fontsize=9)
    ax.plot(bearing[captured], ranges[captured], "k.", markersize=4, label="captured")
    ax.plot(bearing[~captured & converged & ~through], ranges[~captured & converged & ~through], "kx",
            label="missed")
    ax.plot(bearing[through], ranges[through], "rx", label="hull through the wall")
    ax.plot(bearing[~converged & ~impossible], ranges[~converged & ~impossible], "ks", markerfacecolor="none",
            label="solver failed")
    ax.plot(bearing[impossible], ranges[impossible], "k^", markerfacecolor="none",
            label="impossible (physical check)")
    ax.set_xlabel("initial bearing from the dock axis [deg]")
    ax.set_ylabel("initial range [m]")
    ax.set_title(f"{result.scenario}: captured {int(captured.sum())}/{len(cases)} runs")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.25, 1.0))
    _outcomes_by_current(by_current, cases, captured, converged, impossible, through)
    path = Path(path)
    _save(fig, path)
    return path


def _outcomes_by_current(ax, cases: list, captured, converged, impossible, through, bins: int = 10) -> None:
    """Stacked counts of the outcomes over the share of the current's speed across the dock axis."""
    across = np.abs(np.sin([c["current_direction"] for c in cases]))
    edges = np.linspace(0.0, 1.0, bins + 1)
    groups = (("captured", captured, "tab:green"), ("hull through the wall", through & ~captured, "tab:red"),
              ("missed", converged & ~captured & ~through, "0.4"), ("solver failed", ~converged & ~impossible, "0.75"),
              ("impossible (physical check)", impossible, "white"))
    bottom = np.zeros(bins)
    for label, mask, colour in groups:
        counts, _ = np.histogram(across[mask], edges)
        ax.bar(edges[:-1], counts, width=np.diff(edges), bottom=bottom, align="edge", color=colour,
               edgecolor="k", linewidth=0.5, label=label)
        bottom += counts
    ax.set_xlabel("share of the current's speed across the dock axis, |sin(direction)|")
    ax.set_ylabel("runs")
    ax.set_xlim(0.0, 1.0)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
