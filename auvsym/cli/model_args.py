"""The model-shaping command-line options (``--dof``, ``--roll``, ``--pitch-righting``), declared once."""

from __future__ import annotations

from ..equations.hydrostatics import PITCH_RIGHTING
from ..model import Model, build_model
from ..vehicle import Vehicle

__all__ = ["add_model_arguments", "model_from_args"]


def add_model_arguments(parser) -> None:
    """Add ``--dof``, ``--roll`` and ``--pitch-righting`` (see :class:`auvsym.ModelOptions`) to ``parser``."""
    parser.add_argument("--dof", type=int, choices=(3, 6), default=6)
    parser.add_argument("--roll", choices=("locked", "free"), default="locked")
    parser.add_argument("--pitch-righting", choices=PITCH_RIGHTING, default="mpb")


def model_from_args(vehicle: Vehicle, args) -> Model:
    """The Model of ``vehicle`` with the options parsed by :func:`add_model_arguments`."""
    return build_model(vehicle, dof=args.dof, roll=args.roll, pitch_righting=args.pitch_righting)
