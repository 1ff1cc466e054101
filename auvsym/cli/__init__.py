"""The ``auvsym`` command line: one module per command group, each with a ``register(subparsers)``."""

from __future__ import annotations

import argparse
import sys

from .. import __version__
from ..errors import AuvsymError
from . import dock, equations, vehicle

#: Command modules, in --help order. A new command adds its module here.
COMMANDS = [vehicle, equations, dock]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="auvsym",
        description="Symbolic AUV models with cross-tunnel thrusters: vehicle tables, equations of motion, "
                    "generated code, simulation, linear models and docking optimal control.")
    parser.add_argument("--version", action="version", version=f"auvsym {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the full traceback on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in COMMANDS:
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "run", None):
        parser.print_help()
        return 1
    try:
        return int(args.run(args) or 0)
    except (AuvsymError, ValueError, KeyError, OSError) as exc:
        if args.debug:
            raise
        message = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
        print(f"auvsym {args.command}: error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"auvsym {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
