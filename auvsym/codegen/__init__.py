"""From the SymPy Model to fast numerical code: CasADi functions, generated C, compiled and cached."""

from .build import compile_function
from .translate import casadi_functions, to_casadi

__all__ = ["casadi_functions", "compile_function", "to_casadi"]
