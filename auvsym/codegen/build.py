"""Compile CasADi Functions to shared libraries with the system C compiler and load them back.

The library comes from the hash-keyed cache of :mod:`auvsym.codegen.cache`: an unchanged function
loads in milliseconds, a changed one is rebuilt.
"""

from __future__ import annotations

import warnings

import casadi as ca

from .cache import CFLAGS, CompilerNotFound, cached_library

__all__ = ["compile_function", "generate_c", "CFLAGS"]


def generate_c(function: ca.Function) -> str:
    """The C translation unit CasADi generates for ``function`` (text, no header).

    Parameters
    ----------
    function : casadi.Function
        Any CasADi Function that supports code generation.

    Returns
    -------
    str
        The C source.
    """
    generator = ca.CodeGenerator(f"{function.name()}.c", {"with_header": False})
    generator.add(function)
    return generator.dump()


def compile_function(function: ca.Function) -> ca.Function:
    """Generate C for ``function``, compile it with ``cc`` (cached) and return the loaded ``casadi.external``.

    Falls back to the (slower, equally exact) CasADi virtual machine with a warning when no C
    compiler is available.

    Parameters
    ----------
    function : casadi.Function
        Any CasADi Function that supports code generation.

    Returns
    -------
    casadi.Function
        Same name, inputs and outputs, evaluated by the compiled library.
    """
    try:
        library = cached_library(generate_c(function))
    except CompilerNotFound as exc:
        warnings.warn(f"{exc}; using the CasADi virtual machine (slower, same results)", RuntimeWarning,
                      stacklevel=2)
        return function
    return ca.external(function.name(), str(library))
