"""Export of linear models across speed: A, B, C, D with the names and units of every signal.

One file holds the models at every trim of a sweep, stacked along the first axis (``A`` of shape
``(n_speeds, n_x, n_x)`` ...), with the speeds, the trim points and, for each of states, inputs and
outputs, the names and the units (:func:`auvsym.linear.signal_units`):

* ``.npz`` (numpy): string arrays ``states`` (the names), ``state_units``, ``inputs``, ...;
* ``.mat`` (MATLAB, ``scipy.io.savemat``; ``scipy.io.loadmat`` and MATLAB's ``load`` read it): the
  names and units as cell arrays of strings;
* ``.json``: lists.

The trim points ``x0`` and ``u0`` are in the model's full state and input orders
(``trim_state_names``, ``trim_input_names``), which include the inert roll states and the current
that the linear models leave out.
"""

from __future__ import annotations

import io
import json
from collections.abc import Sequence
from pathlib import Path

import control
import numpy as np

from ..io import atomic_write_bytes, atomic_write_text
from .operating_point import OperatingPoint
from .options import LINEAR_FORMATS
from .state_space import SIGNAL_UNITS, signal_units

__all__ = ["LINEAR_FORMATS", "linear_models_data", "export_linear_models"]


def linear_models_data(ops: Sequence[OperatingPoint], systems: Sequence[control.StateSpace]) -> dict:
    """The arrays and names of an export (module docstring).

    Parameters
    ----------
    ops : sequence of OperatingPoint, length n
        The trims, by speed.
    systems : sequence of control.StateSpace, length n
        Their linear models (same signals).

    Returns
    -------
    dict
        ``speeds`` (n,) [m/s], ``depth`` [m], ``A`` (n, n_x, n_x), ``B`` (n, n_x, n_u), ``C`` (n, n_y, n_x),
        ``D`` (n, n_y, n_u), ``x0`` (n, n_state), ``u0`` (n, n_input), and lists ``states``,
        ``state_units``, ``inputs``, ``input_units``, ``outputs``, ``output_units`` (names and units of
        the linear models' signals), ``trim_state_names``, ``trim_state_units``, ``trim_input_names``,
        ``trim_input_units`` (of ``x0`` and ``u0``).
    """
    if len(ops) != len(systems):
        raise ValueError(f"{len(ops)} trims but {len(systems)} linear models")
    data = {"speeds": np.array([op.speed for op in ops]), "depth": np.array([op.depth for op in ops]),
            "A": np.array([s.A for s in systems]), "B": np.array([s.B for s in systems]),
            "C": np.array([s.C for s in systems]), "D": np.array([s.D for s in systems]),
            "x0": np.array([op.x for op in ops]), "u0": np.array([op.u for op in ops])}
    if systems:
        units = signal_units(systems[0])
        for kind, key in (("states", "state"), ("inputs", "input"), ("outputs", "output")):
            data[kind] = list(units[kind])
            data[f"{key}_units"] = list(units[kind].values())
        model = ops[0].model
        data["trim_state_names"] = list(model.state_names)
        data["trim_state_units"] = [SIGNAL_UNITS[n] for n in model.state_names]
        data["trim_input_names"] = list(model.input_names)
        data["trim_input_units"] = [SIGNAL_UNITS[n] for n in model.input_names]
    return data


def export_linear_models(path: str | Path, ops: Sequence[OperatingPoint],
                         systems: Sequence[control.StateSpace]) -> Path:
    """Write the linear models across speed to ``path`` (``.npz``, ``.mat`` or ``.json``; atomic).

    Parameters
    ----------
    path : str or Path
        The file; its ending picks the format.
    ops : sequence of OperatingPoint
        The trims, by speed.
    systems : sequence of control.StateSpace
        Their linear models.

    Returns
    -------
    Path

    Raises
    ------
    ValueError
        An ending other than :data:`LINEAR_FORMATS` (the message names the allowed ones).
    """
    path = Path(path)
    data = linear_models_data(ops, systems)
    suffix = path.suffix.lower()
    if suffix == ".npz":
        buffer = io.BytesIO()
        np.savez(buffer, **{k: np.array(v) for k, v in data.items()})
        return atomic_write_bytes(path, buffer.getvalue())
    if suffix == ".mat":
        import scipy.io

        buffer = io.BytesIO()
        scipy.io.savemat(buffer, {k: (np.array(v, dtype=object) if isinstance(v, list) else v)
                                  for k, v in data.items()}, do_compression=True, oned_as="column")
        return atomic_write_bytes(path, buffer.getvalue())
    if suffix == ".json":
        return atomic_write_text(path, json.dumps({k: (v.tolist() if isinstance(v, np.ndarray) else v)
                                                   for k, v in data.items()}) + "\n")
    raise ValueError(f"--out {path}: unknown format {path.suffix!r}; use {', '.join(LINEAR_FORMATS)}")
