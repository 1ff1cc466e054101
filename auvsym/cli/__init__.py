"""The ``auvsym`` command line: one module per command group, each with a ``register(subparsers)``.

Only the module of the command given is imported (``auvsym --help`` lists the commands from
:data:`COMMANDS` without importing any of them), and a command module imports the numerical
libraries in the function that runs its command (its options come from plain-data modules such as
:mod:`auvsym.linear.options`), so ``auvsym --help`` and ``auvsym COMMAND --help`` answer at once and
the numerical libraries are loaded only for a command that needs them.

Every failure ends as one line on standard error, ``auvsym COMMAND: error: ...``, and a non-zero exit
code (2: bad input or usage, 3: an internal error, 130: interrupted); ``--debug`` (before or after the
command) shows the traceback instead.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import warnings

from .. import __version__
from ..codegen.background import BackgroundBuild, background_builds
from ..errors import AuvsymError, VehicleError, VehicleWarning
from ._common import check_files

__all__ = ["COMMANDS", "build_parser", "main"]

#: Command -> (its module in this package, its line in ``auvsym --help``), in --help order. A new command
#: adds its line here (the test suite checks the lines against what each module registers).
COMMANDS = {
    "vehicle": ("vehicle", "list, show, start or check a vehicle table"),
    "equations": ("equations", "print the equations of motion (LaTeX or text)"),
    "generate": ("generate", "write the generated C of a vehicle model and compile it"),
    "export-fmu": ("fmu", "write an FMI 2.0 FMU (Model Exchange and/or Co-Simulation) of a vehicle model"),
    "bench": ("bench", "time the generated code against a numpy baseline"),
    "simulate": ("simulate", "simulate a mission file (commands, CSV log replay, waypoints)"),
    "trim": ("linear", "trim for a speed and depth within the actuator limits"),
    "linearize": ("linear", "trim and linearise over a speed grid; name the modes; export A, B, C, D"),
    "tune": ("linear", "design a depth or heading autopilot on the sampled linear loop and verify it on the "
                       "nonlinear model"),
    "dock": ("dock", "optimal docking approach: solve, verify in closed loop, plot"),
    "dock-study": ("dock", "Monte-Carlo capture probability of a docking scenario"),
    "docs": ("docs", "document every equation term: seed equation, code, table keys"),
    "reynolds": ("reynolds", "Reynolds number vs speed and where constant C_d holds (seed 2.19, 9.1)"),
    "sensitivity": ("sensitivity", "rank the coefficients by their effect on an outcome, with each one's confidence"),
    "fit-thrust": ("ident", "fit a propeller or CTT force law to thrust-stand data (CSV: rpm, force)"),
    "identify": ("ident", "identify coefficients from a logged mission (multiple shooting)"),
}

EXIT_USAGE = 2
EXIT_INTERNAL = 3
EXIT_INTERRUPTED = 130


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error as one line (and lets :func:`main` return the code)."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {_one_line(message)} (see {self.prog} --help)\n")


def _one_line(message) -> str:
    return " ".join(str(message).split())


_GLOBAL_FLAGS = (("--debug", "show the full traceback on errors"),
                 ("--wait-for-build", "wait for the C compiler instead of running on CasADi's virtual machine while "
                                      "the code is compiled in the background for the next run"))


def _add_global_flags(parser: argparse.ArgumentParser) -> None:
    """Accept the global flags after the command too (``auvsym dock --debug``)."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for subparser in action.choices.values():
                for flag, text in _GLOBAL_FLAGS:
                    subparser.add_argument(flag, action="store_true", default=argparse.SUPPRESS, help=text)
                _add_global_flags(subparser)


def _show_warning(command: str, fallback):
    """A ``warnings.showwarning`` that prints a :class:`VehicleWarning` or a background build as one line."""
    def show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, (VehicleWarning, BackgroundBuild)):
            print(f"auvsym {command}: warning: {_one_line(message)}", file=sys.stderr)
        else:
            fallback(message, category, filename, lineno, file, line)

    return show


def build_parser(command: str | None = "*") -> argparse.ArgumentParser:
    """The ``auvsym`` argument parser.

    Parameters
    ----------
    command : str or None
        ``"*"`` (default): every command, each module imported and registered. A command name: only that
        command's module is imported and registered; the other commands are listed with their help line
        only. None: no module is imported (enough for ``auvsym --help``).

    Returns
    -------
    argparse.ArgumentParser
    """
    parser = _Parser(
        prog="auvsym",
        description="Symbolic AUV models with cross-tunnel thrusters: vehicle tables, equations of motion, "
                    "generated code, simulation, linear models and docking optimal control.")
    parser.add_argument("--version", action="version", version=f"auvsym {__version__}")
    for flag, text in _GLOBAL_FLAGS:
        parser.add_argument(flag, action="store_true", help=text)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    wanted = {module for module, _ in COMMANDS.values()} if command == "*" else (
        {COMMANDS[command][0]} if command in COMMANDS else set())
    registered: set[str] = set()
    for name, (module, text) in COMMANDS.items():
        if module in wanted:
            if module not in registered:
                importlib.import_module(f".{module}", __name__).register(sub)
                registered.add(module)
        else:
            sub.add_parser(name, help=text)  # listed in --help; its module is not needed now
    _add_global_flags(parser)
    return parser


def _command(argv: list[str]) -> str | None:
    """The command word of ``argv`` (its first word that is not an option), or None."""
    return next((word for word in argv if not word.startswith("-")), None)


def main(argv: list[str] | None = None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``) and return the exit code."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(_command(argv))
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # usage errors, --help and --version
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE
    if not getattr(args, "run", None):
        parser.print_help()
        return 1
    try:
        check_files(args)  # every output a command declared, before it does any work
        with warnings.catch_warnings(), background_builds(not args.wait_for_build):
            warnings.showwarning = _show_warning(args.command, warnings.showwarning)
            return int(args.run(args) or 0)
    except KeyboardInterrupt:
        print(f"auvsym {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # `auvsym ... | head`: the reader left early, which is not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except (AuvsymError, ValueError, KeyError, OSError) as exc:
        if args.debug:
            raise
        message = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
        # A vehicle file's problems come together, one line each.
        lines = str(message).split("\n") if isinstance(exc, VehicleError) else [message]
        for line in lines:
            print(f"auvsym {args.command}: error: {_one_line(line)}", file=sys.stderr)
        return EXIT_USAGE
    except Exception as exc:  # a bug: still one line, with the way to the traceback
        if args.debug:
            raise
        print(f"auvsym {args.command}: internal error: {type(exc).__name__}: {_one_line(exc)} "
              "(run with --debug for the traceback and please report it)", file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
