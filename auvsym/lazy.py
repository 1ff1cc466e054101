"""Lazy package attributes (PEP 562): a package's public names are imported from their modules on first use.

So ``import auvsym`` and ``auvsym --help`` load no numerical library until a name that needs one is used.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
import types
from collections.abc import Callable

__all__ = ["attach"]


def attach(namespace: dict, names: dict[str, str]) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """The ``__getattr__`` and ``__dir__`` of a package whose attributes come from its modules on first use.

    Parameters
    ----------
    namespace : dict
        The package's ``globals()``: a name, once imported, is kept there (later lookups are ordinary).
    names : dict of str to str
        Public name -> the module (relative, e.g. ``".model"``) that defines it.

    Returns
    -------
    (__getattr__, __dir__)
        To assign at the package's top level. A name not in ``names`` that is a subpackage or module of
        the package is imported as such; any other is an ``AttributeError``. A name in ``names`` that is
        also a module of the package (``auvsym.sim.simulate``, the function) stays the name once that
        module is imported, as with an eager ``from .simulate import simulate``.
    """
    package = namespace["__name__"]

    class LazyPackage(types.ModuleType):
        def __setattr__(self, name: str, value: object) -> None:
            # The import system binds a submodule on its package once it has run, which would hide the
            # public name of the same spelling.
            if name in names and isinstance(value, types.ModuleType) and value.__name__ == f"{package}.{name}":
                value = getattr(importlib.import_module(names[name], package), name)
            super().__setattr__(name, value)

    sys.modules[package].__class__ = LazyPackage

    def __getattr__(name: str) -> object:
        if name in names:
            value = getattr(importlib.import_module(names[name], package), name)
            namespace[name] = value
            return value
        if importlib.util.find_spec(f"{package}.{name}") is not None:
            return importlib.import_module(f".{name}", package)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__() -> list[str]:
        return sorted({*namespace, *names})

    return __getattr__, __dir__
