"""``auvsym docs NAME``: Markdown documentation of a model, generated from the Model itself."""

from __future__ import annotations

from pathlib import Path

from ..docs import model_documentation
from ..io import atomic_write_text
from ..model import build_model
from ..vehicle import load_vehicle


def register(sub) -> None:
    parser = sub.add_parser("docs", help="document every equation term: seed equation, code, table keys")
    parser.add_argument("name", help="bundled vehicle name or vehicle TOML path")
    parser.add_argument("--dof", type=int, choices=(3, 6), default=6)
    parser.add_argument("--roll", choices=("locked", "free"), default="locked")
    parser.add_argument("--pitch-righting", choices=("mpb", "uncorrected", "w_plus_b"), default="mpb")
    parser.add_argument("--out", type=Path, metavar="FILE.md", help="write here instead of standard output")
    parser.set_defaults(run=_run)


def _run(args) -> int:
    model = build_model(load_vehicle(args.name), dof=args.dof, roll=args.roll, pitch_righting=args.pitch_righting)
    text = model_documentation(model)
    if args.out:
        atomic_write_text(args.out, text)
        print(f"wrote {args.out}")
    else:
        print(text, end="")
    return 0
