"""Compiled functions derived from other functions, loaded without deriving them again.

:func:`auvsym.codegen.compile_functions` finds a library by the hash of its C source, so a warm run
still builds the functions (a second derivative through the RK4 sub-steps) and generates their C
(about a second for the docking stage derivatives) only to learn that the libraries are cached.
:func:`compile_derived` records, under a hash of what the functions are derived *from* (the inputs'
serialised graphs and the text of the code that derives them), the names and cache keys of their
libraries; a later run with the same inputs loads those libraries directly. The index only points
into the hash-keyed cache, whose entries keep their own checksums: a missing or failing entry, or
any change of inputs, derivation code, CasADi, generator, compiler or flags, falls back to deriving
and compiling as before (and rewrites the index).
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable

import casadi as ca

from .build import CFLAGS, compile_functions, generate_c
from .cache import GENERATOR_VERSION, CompilerNotFound, cache_dir, cache_key, compiler_identity, digest, entry_is_valid

__all__ = ["compile_derived", "derived_key"]

_INDEX = "derived"  # folder of the index files inside the cache folder


def derived_key(inputs: list[str], flags: tuple[str, ...] = CFLAGS) -> str:
    """SHA-256 over the inputs' texts, CasADi's version, the generator version, compiler identity and flags.

    Parameters
    ----------
    inputs : list of str
        Everything the derived functions depend on, as text (serialised functions, derivation source).
    flags : tuple of str
        Compiler flags of the libraries.

    Returns
    -------
    str
        64 hexadecimal digits.

    Raises
    ------
    CompilerNotFound
    """
    return digest((*inputs, ca.__version__, GENERATOR_VERSION, compiler_identity(), " ".join(flags)))


def _load_index(path) -> list[ca.Function] | None:
    """The libraries an index file names, loaded; None if it is missing, unreadable or any entry is not valid."""
    try:
        with open(path, encoding="utf-8") as handle:
            entries = json.load(handle)
        root = cache_dir()
        loaded = []
        for name, key in entries:
            entry = root / key[:2] / key
            if not entry_is_valid(entry, key):
                return None
            loaded.append(ca.external(name, str(entry / "library.so")))
        return loaded
    except (OSError, ValueError, TypeError, RuntimeError):
        return None


def compile_derived(inputs: list[str], build: Callable[[], list[ca.Function]], flags: tuple[str, ...] = CFLAGS,
                    description: str = "compiling") -> list[ca.Function]:
    """``compile_functions(build(), flags)``, without calling ``build`` when the index has its libraries.

    Parameters
    ----------
    inputs : list of str
        Texts that determine what ``build`` returns (see :func:`derived_key`).
    build : callable
        Returns the functions to compile; called only when the index cannot serve them.
    flags : tuple of str
        Compiler flags.
    description : str
        Label of the progress bar of a compile.

    Returns
    -------
    list of casadi.Function
        In ``build``'s order: the loaded libraries, or what :func:`compile_functions` returns (the CasADi
        virtual machine for a library being built in the background, or without a compiler).
    """
    try:
        key = derived_key(inputs, flags)
    except CompilerNotFound:
        return compile_functions(build(), flags, description)
    path = cache_dir() / _INDEX / f"{key}.json"
    loaded = _load_index(path)
    if loaded is not None:
        return loaded
    functions = build()
    sources = [generate_c(f) for f in functions]
    compiled = compile_functions(functions, flags, description, sources=sources)
    keys = [cache_key(source, flags) for source in sources]
    root = cache_dir()
    if all(entry_is_valid(root / k[:2] / k, k) for k in keys):  # not while a background build is pending
        _write_index(path, [[f.name(), k] for f, k in zip(functions, keys, strict=True)])
    return compiled


def _write_index(path, entries) -> None:
    """Write the index file atomically (a concurrent reader sees the old file or the new one); a cache
    folder that cannot be written just means the next run derives again."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, temporary = tempfile.mkstemp(prefix=".index-", dir=path.parent)
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            json.dump(entries, handle)
        os.replace(temporary, path)
    except OSError:
        pass
