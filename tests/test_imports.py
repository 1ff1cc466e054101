"""What importing costs: ``import auvsym`` loads no numerical library until a name that needs one is used."""

import json
import subprocess
import sys

import pytest

from auvsym.cli import COMMANDS

HEAVY = ("casadi", "sympy", "control", "matplotlib", "scipy", "pint")


def _loaded(code: str) -> list[str]:
    """The heavy modules a fresh interpreter has loaded after running ``code``."""
    probe = f"{code}\nimport sys, json\nprint(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def test_import_auvsym_loads_no_numerical_library():
    assert _loaded("import auvsym") == []
    assert _loaded("import auvsym; auvsym.AuvsymError; auvsym.__version__") == []


def test_a_name_loads_what_it_needs_and_nothing_else():
    assert "control" not in _loaded("import auvsym; auvsym.build_model")
    assert "control" not in _loaded("import auvsym; auvsym.trim")
    assert "control" in _loaded("import auvsym; auvsym.linearize")
    assert "casadi" in _loaded("import auvsym; auvsym.simulate")


def test_auvsym_help_loads_no_numerical_library():
    assert _loaded("from auvsym.cli import main\nmain(['--help'])") == []
    # reading vehicle tables needs units (pint) and geometry formulas (scipy), not the model or a solver
    assert set(_loaded("from auvsym.cli import main\nmain(['vehicle', 'list'])")) <= {"pint", "scipy"}


@pytest.mark.parametrize("command", COMMANDS)
def test_command_help_loads_no_numerical_library(command):
    # the options are built from plain-data modules; the numerical libraries are imported when the command runs
    assert _loaded(f"from auvsym.cli import main\nassert main([{command!r}, '--help']) == 0") == []


def test_a_lazy_name_spelt_like_its_module_stays_the_name():
    # auvsym.sim.simulate is a function and a module: importing the module first (as the command line does)
    # must not hide the function the package exports
    code = ("import types, auvsym.sim.simulate, auvsym.analysis.sensitivity\n"
            "import auvsym\nfrom auvsym.analysis import sensitivity\nfrom auvsym.sim import simulate\n"
            "assert all(isinstance(f, types.FunctionType) for f in (simulate, sensitivity, auvsym.simulate))")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_the_help_table_is_what_each_command_module_registers():
    import argparse

    from auvsym import cli

    parser = cli.build_parser()  # every module
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    registered = {choice.dest: choice.help for choice in sub._choices_actions}
    assert registered == {name: text for name, (_, text) in cli.COMMANDS.items()}
