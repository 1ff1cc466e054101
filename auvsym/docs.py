"""Model documentation generated from the Model itself, so that it cannot drift from the code.

For every term of ``model.terms`` the document gives the equation it enters, its LaTeX form, the seed
(or cited) equation it comes from, the function that builds it and the vehicle-table keys it reads with
their value, units and confidence; then the mass matrix, the kinematics and every parameter with its
provenance. The code locations are resolved by import when the document is written, so a renamed or
removed builder makes generation (and its test) fail instead of leaving a stale pointer.
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Iterable
from pathlib import Path

import sympy as sp

from .equations.symbols import latex_names
from .model import Model, ModelTerm
from .schema import schema

__all__ = ["model_documentation", "BUILDERS", "builder_of"]

#: Which code builds a term of each kind: "module:function" (3DOF, 6DOF). Resolved by import when used.
BUILDERS: dict[str, tuple[str, str]] = {
    "hydrostatic": ("auvsym.equations.hydrostatics:hydrostatics_3dof",
                    "auvsym.equations.hydrostatics:hydrostatics_6dof"),
    "hydrodynamic": ("auvsym.equations.hydrodynamics:TERMS_3DOF", "auvsym.equations.hydrodynamics:TERMS_6DOF"),
    "added mass": ("auvsym.model:_build_3dof", "auvsym.model:_build_6dof"),
    "rigid body": ("auvsym.model:_build_3dof", "auvsym.equations.rigid_body:coriolis_from_mass"),
    "propeller": ("auvsym.equations.actuators:propeller_thrust", "auvsym.equations.actuators:propeller_thrust"),
    "CTT": ("auvsym.equations.actuators:vctt_force", "auvsym.equations.actuators:vctt_force"),
    "external": ("auvsym.model:_build_3dof", "auvsym.model:_build_6dof"),
}
_SPECIAL = {("propeller", "roll"): "auvsym.equations.actuators:propeller_torque",
            ("CTT", "sway"): "auvsym.equations.actuators:hctt_force",
            ("CTT", "yaw"): "auvsym.equations.actuators:hctt_force"}
_MASS = {3: "auvsym.model:_build_3dof", 6: "auvsym.equations.rigid_body:rigid_body_mass"}
_ADDED = "auvsym.vehicle:ADDED_MASS_KEYS"
_KINEMATICS = {3: "auvsym.equations.kinematics:kinematics_3dof", 6: "auvsym.equations.kinematics:kinematics_6dof"}
_ROOT = Path(__file__).resolve().parent.parent


def _resolve(target: str) -> str:
    """``module:name`` -> ``module.name (path:line)``; raises if the object no longer exists."""
    module_name, name = target.split(":")
    module = importlib.import_module(module_name)
    obj = getattr(module, name)  # AttributeError here means the documentation table is stale
    path = Path(inspect.getsourcefile(module)).resolve()
    try:
        line = inspect.getsourcelines(obj)[1]
    except TypeError:  # a data table: find its assignment
        source = path.read_text(encoding="utf-8").splitlines()
        line = next(i + 1 for i, text in enumerate(source) if text.startswith((f"{name}:", f"{name} =")))
    try:
        shown = path.relative_to(_ROOT)
    except ValueError:
        shown = path
    return f"`{module_name}.{name}` ({shown}:{line})"


def builder_of(term: ModelTerm, dof: int) -> str:
    """The code location that builds ``term`` in a model of ``dof`` degrees of freedom (see :data:`BUILDERS`)."""
    if term.kind not in BUILDERS:
        raise KeyError(f"term kind {term.kind!r} has no entry in auvsym.docs.BUILDERS")
    target = _SPECIAL.get((term.kind, term.equation), BUILDERS[term.kind][0 if dof == 3 else 1])
    return _resolve(target)


def _latex(expr, names) -> str:
    return sp.latex(expr, symbol_names=names)


def _cell(text: str) -> str:
    """A markdown table cell: pipes escaped (``X_{u|u|}``), one line."""
    return text.replace("|", r"\|").replace("\n", " ")


def _keys(expr, param_names: Iterable[str]) -> list[str]:
    names = {symbol.name for symbol in sp.sympify(expr).free_symbols}
    return [key for key in param_names if key in names]


def _key_cell(model: Model, keys: list[str]) -> str:
    vehicle = model.vehicle
    parts = []
    for key in keys:
        entry = vehicle.entries[key]
        flag = " ⚠" if entry.flagged else ""
        parts.append(f"`{key}` = {entry.value:.6g} {entry.units} ({entry.confidence}{flag})")
    return "<br>".join(parts) or "—"


def model_documentation(model: Model, show_current: bool = False) -> str:
    """The Markdown documentation of ``model``: terms, mass matrix, kinematics and parameters.

    Parameters
    ----------
    model : Model
        From :func:`auvsym.build_model`.
    show_current : bool
        Write the ocean-current inputs into the expressions (default: set them to 0 for readability;
        the hydrodynamic velocities are relative to the water either way).

    Returns
    -------
    str
        A Markdown document (LaTeX between ``$``), generated from ``model.terms``, ``model.mass_matrix``,
        ``model.kinematics`` and the vehicle table.
    """
    vehicle, options = model.vehicle, model.options
    specs = schema()
    symbols = set(model.forcing.free_symbols | model.mass_matrix.free_symbols | model.kinematics.free_symbols)
    names = latex_names(symbols)
    still = {} if show_current else {sp.Symbol(n, real=True): 0 for n in model.current_names}
    lines = [
        f"# {vehicle.title}: {model.dof}DOF model",
        "",
        f"Generated by `auvsym docs` from the Model of `{vehicle.name}` ({vehicle.origin}); options: "
        + ", ".join(f"{k}={v!r}" for k, v in vars(options).items()) + ".",
        "Every row below is read from the Model and the vehicle table when the document is written."
        + ("" if show_current else " Expressions are shown in still water (current inputs 0); the model "
           "itself uses velocities relative to the water."),
        "",
        "Conventions: NED earth frame, body x forward / y starboard / z down, origin at the centre of buoyancy; "
        "SI units, angles in rad, propeller and CTT speeds in RPM. Equations: "
        "$M \\dot\\nu = f(x, u, p)$, $\\dot\\eta = J(\\eta)\\nu$ (Fossen 2011).",
        "",
        f"States: {', '.join(f'`{n}`' for n in model.state_names)}"
        + (f" (inert: {', '.join(model.inert_states)})" if model.inert_states else "") + ".  ",
        f"Inputs: {', '.join(f'`{n}`' for n in model.input_names)}.  ",
        f"Parameters ({len(model.param_names)}): {', '.join(f'`{n}`' for n in model.param_names)}.",
        "",
        "## Forces and moments, term by term",
        "",
    ]
    by_equation: dict[str, list[ModelTerm]] = {}
    for term in model.terms:
        by_equation.setdefault(term.equation, []).append(term)
    for equation, terms in by_equation.items():
        lines += [f"### {equation}", "", "| kind | term | source | built by | table keys |", "|---|---|---|---|---|"]
        for term in terms:
            keys = _keys(term.expression, model.param_names)
            shown = term.expression.subs(still)
            formula = "$" + _latex(shown, names) + "$"
            if shown == 0 and term.expression != 0:  # a term that exists only in a current
                formula = "0 in still water; with a current: $" + _latex(term.expression, names) + "$"
            lines.append(f"| {term.kind} | {_cell(formula)} | "
                         f"{_cell(term.reference)} | {_cell(builder_of(term, model.dof))} | "
                         f"{_cell(_key_cell(model, keys))} |")
        lines.append("")
    lines += ["## Mass matrix (rigid body plus added mass)", "",
              f"Built by {_resolve(_MASS[model.dof])}; added-mass keys by position in {_resolve(_ADDED)}. "
              "Rows and columns in the order " + ", ".join(f"`{n}`" for n in model.velocity_names) + ".", "",
              "| row | column | entry | table keys |", "|---|---|---|---|"]
    rows, cols = model.mass_matrix.shape
    for i in range(rows):
        for j in range(cols):
            entry = model.mass_matrix[i, j]
            if entry != 0 and not (model.velocity_names[i] in model.inert_states and i == j and entry == 1):
                keys = _keys(entry, model.param_names)
                lines.append(f"| {model.velocity_names[i]} | {model.velocity_names[j]} | "
                             f"{_cell('$' + _latex(entry, names) + '$')} | {_cell(_key_cell(model, keys))} |")
    n_nu = rows
    lines += ["", "## Kinematics", "", f"Built by {_resolve(_KINEMATICS[model.dof])} (Fossen 2011 eqs. 2.18, 2.29).",
              "", "| rate | expression |", "|---|---|"]
    for name, expr in zip(model.state_names[n_nu:], model.kinematics, strict=True):
        if name not in model.inert_states:
            lines.append(f"| $\\dot{{{names.get(sp.Symbol(name, real=True), name)}}}$ | "
                         f"{_cell('$' + _latex(expr.subs(still), names) + '$')} |")
    lines += ["", "## Parameters", "",
              "Every coefficient the equations read, with the table's provenance (⚠ = low or placeholder confidence).",
              "", "| key | symbol | value | units | confidence | used in | source | formula |",
              "|---|---|---|---|---|---|---|---|"]
    used_in: dict[str, list[str]] = {key: [] for key in model.param_names}
    for term in model.terms:
        for key in _keys(term.expression, model.param_names):
            label = f"{term.equation} ({term.kind})"
            if label not in used_in[key]:
                used_in[key].append(label)
    for key in _keys(sp.Matrix(model.mass_matrix), model.param_names):
        used_in[key].append("mass matrix")
    for key in model.param_names:
        entry = vehicle.entries[key]
        flag = " ⚠" if entry.flagged else ""
        lines.append(f"| `{key}` | {_cell('$' + specs[key].symbol + '$')} | {entry.value:.6g} | {_cell(entry.units)} "
                     f"| {entry.confidence}{flag} | {_cell(', '.join(used_in[key]))} | {_cell(entry.source)} | "
                     f"{_cell(entry.formula or '')} |")
    return "\n".join(lines) + "\n"
