"""``auvsym docs NAME``: Markdown documentation of a model, generated from the Model itself."""

from __future__ import annotations

from pathlib import Path

from ..io import atomic_write_text
from ._common import Output, declare_files
from .model_args import add_model_arguments, model_from_args


def register(sub) -> None:
    parser = sub.add_parser("docs", help="document every equation term: seed equation, code, table keys")
    parser.add_argument("name", help="bundled vehicle name or vehicle TOML path")
    add_model_arguments(parser)
    parser.add_argument("--out", type=Path, metavar="FILE.md", help="write here instead of standard output")
    parser.set_defaults(run=_run)
    declare_files(parser, inputs=("name",), outputs=(Output("out", (".md",)),))


def _run(args) -> int:
    from ..docs import model_documentation
    from ..vehicle import load_vehicle

    model = model_from_args(load_vehicle(args.name), args)
    text = model_documentation(model)
    if args.out:
        atomic_write_text(args.out, text)
        print(f"wrote {args.out}")
    else:
        print(text, end="")
    return 0
