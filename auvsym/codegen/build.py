"""Compile CasADi Functions to shared libraries with the system C compiler and load them back.

First version: compiles into a temporary folder each time. (The hash-keyed cache is issue 3.)
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
import warnings

import casadi as ca

__all__ = ["compile_function"]

CFLAGS = ("-O3", "-fPIC", "-shared")


def compile_function(function: ca.Function) -> ca.Function:
    """Generate C for ``function``, compile it with ``cc`` and return the loaded ``casadi.external``.

    Falls back to the (slower, equally exact) CasADi virtual machine with a warning when no C
    compiler is available.
    """
    compiler = shutil.which(os.environ.get("CC", "cc"))
    if compiler is None:
        warnings.warn("no C compiler found (set CC); using the CasADi virtual machine", RuntimeWarning, stacklevel=2)
        return function
    folder = tempfile.mkdtemp(prefix="auvsym-")
    source = function.generate(f"{function.name()}.c", {"with_header": False})
    shutil.move(source, os.path.join(folder, source))
    library = os.path.join(folder, f"{function.name()}.so")
    subprocess.run([compiler, *CFLAGS, os.path.join(folder, source), "-o", library, "-lm"], check=True,
                   capture_output=True)
    return ca.external(function.name(), library)
