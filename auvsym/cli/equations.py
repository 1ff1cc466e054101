"""``auvsym equations NAME``: the equations of motion as text or LaTeX."""

from __future__ import annotations

from pathlib import Path

from ..io import atomic_write_text
from ._common import Output, declare_files
from .model_args import add_model_arguments, model_from_args


def register(sub) -> None:
    parser = sub.add_parser("equations", help="print the equations of motion (LaTeX or text)")
    parser.add_argument("name", help="bundled vehicle name or vehicle TOML path")
    add_model_arguments(parser)
    parser.add_argument("--latex", action="store_true", help="write a LaTeX document instead of plain text")
    parser.add_argument("--out", type=Path, help="write to this file (.txt, or .tex with --latex) instead of "
                                                 "standard output")
    parser.set_defaults(run=_run)
    declare_files(parser, inputs=("name",), outputs=(Output("out", (".txt", ".tex")),))


def _run(args) -> int:
    from ..vehicle import load_vehicle

    model = model_from_args(load_vehicle(args.name), args)
    if args.latex:
        body = "\n".join(f"\\subsection*{{{name}}}\n\\begin{{dmath*}}\n{tex}\n\\end{{dmath*}}"
                         for name, tex in model.latex().items())
        text = ("\\documentclass{article}\n\\usepackage{amsmath,breqn}\n\\begin{document}\n"
                f"\\section*{{{model.vehicle.title}: {args.dof}DOF, roll {args.roll}}}\n{body}\n\\end{{document}}\n")
    else:
        text = "\n\n".join(f"{name}:\n  {eq}" for name, eq in model.text().items()) + "\n"
    if args.out:
        atomic_write_text(args.out, text)
        print(f"wrote {args.out}")
    else:
        print(text, end="")
    return 0
