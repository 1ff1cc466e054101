"""Matplotlib figures of a run: depth vs goal vs logged, pitch, speed, heading, actuators, 3D track."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io import atomic_write_bytes
from .results import SimResult

__all__ = ["plot_result", "save_plots"]


def _figure(rows, title):
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(rows, 1, figsize=(9, 2.4 * rows), sharex=True, squeeze=False)
    fig.suptitle(title)
    return fig, axes[:, 0]


def _logged(result, column):
    log = result.log
    if log is not None and column in log.track:
        return log.track[column].times, log.track[column].values
    return None


def plot_result(result: SimResult, title: str = "auvsym simulation") -> dict:
    """Figures of ``result``: ``{"motion": Figure, "actuators": Figure, "track": Figure}``.

    Parameters
    ----------
    result : SimResult
        The run; its commands and (if replayed) logged track are drawn with the model response.
    title : str
        Figure title (each figure's title starts with it).

    Returns
    -------
    dict of str -> matplotlib.figure.Figure
        Depth, pitch, speed (and heading) against time; the actuators after saturation; the 3D track.
    """
    import matplotlib.pyplot as plt

    t = result.time
    rows = [("depth", "depth [m]", "depth_cmd"), ("pitch_deg", "pitch [deg]", None), ("speed", "speed [m/s]", None)]
    if "psi" in result.state_names:
        rows.append(("heading_deg", "heading [deg]", "heading_cmd"))
    motion, axes = _figure(len(rows), title)
    for ax, (column, label, command) in zip(axes, rows, strict=True):
        ax.plot(t, result[column], label="model")
        if command in result.given_commands:
            goal = result[f"cmd_{command}"]
            ax.plot(t, np.degrees(goal) if column == "heading_deg" else goal, "--", label="goal")
        logged = _logged(result, column)
        if logged:
            ax.plot(*logged, ":", label="logged")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        if column == "depth":
            ax.invert_yaxis()
        ax.legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    actuators = [n for n in result.input_names if not n.startswith("current_")]
    act_fig, act_axes = _figure(len(actuators), f"{title}: actuators (after saturation)")
    for ax, name in zip(act_axes, actuators, strict=True):
        value = result[name]
        ax.plot(t, np.degrees(value) if name.startswith("delta") else value)
        ax.set_ylabel(f"{name} [{'deg' if name.startswith('delta') else 'RPM'}]", fontsize=8)
        ax.grid(True, alpha=0.3)
    act_axes[-1].set_xlabel("time [s]")
    track = plt.figure(figsize=(7, 6))
    ax3 = track.add_subplot(projection="3d")
    east = result["y"] if "y" in result.state_names else np.zeros_like(t)
    ax3.plot(east, result["x"], result["depth"])
    ax3.set_xlabel("east [m]")
    ax3.set_ylabel("north [m]")
    ax3.set_zlabel("depth [m]")
    ax3.invert_zaxis()
    ax3.set_title(f"{title}: track")
    return {"motion": motion, "actuators": act_fig, "track": track}


def save_plots(result: SimResult, folder: str | Path, title: str = "auvsym simulation") -> list[Path]:
    """Write the figures of :func:`plot_result` as PNG files into ``folder`` (atomically).

    Parameters
    ----------
    result : SimResult
        The run to draw.
    folder : str or Path
        Output folder (created if missing): ``motion.png``, ``actuators.png``, ``track.png``.
    title : str
        Figure title.

    Returns
    -------
    list of Path
        The files written.
    """
    import io

    import matplotlib.pyplot as plt

    folder = Path(folder)
    paths = []
    for name, fig in plot_result(result, title).items():
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=100, bbox_inches="tight")
        plt.close(fig)
        paths.append(atomic_write_bytes(folder / f"{name}.png", buffer.getvalue()))
    return paths
