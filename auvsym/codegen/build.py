"""Compile CasADi Functions to shared libraries with the system C compiler and load them back.

The library comes from the hash-keyed cache of :mod:`auvsym.codegen.cache`: an unchanged function
loads in milliseconds, a changed one is rebuilt. Ctrl-C during a compile kills the compilers (those
running in threads too) and leaves no cache entry.
"""

from __future__ import annotations

import threading
import warnings
from concurrent.futures import ThreadPoolExecutor

import casadi as ca
from tqdm.auto import tqdm

from .background import BackgroundBuild, build_in_background, building_in_background
from .cache import CFLAGS, CompilerNotFound, cached_library, is_cached

__all__ = ["compile_function", "compile_functions", "generate_c", "CFLAGS", "FAST_BUILD_FLAGS"]

#: For very large generated functions (second derivatives: 10^5 instructions), where -O3 costs minutes
#: of compiler time for a few tens of per cent of run time.
FAST_BUILD_FLAGS = ("-O1", "-fPIC", "-shared")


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


def compile_function(function: ca.Function, flags: tuple[str, ...] = CFLAGS) -> ca.Function:
    """Generate C for ``function``, compile it with ``cc`` (cached) and return the loaded ``casadi.external``.

    Falls back to the (slower, equally exact) CasADi virtual machine with a warning when no C
    compiler is available.

    Parameters
    ----------
    function : casadi.Function
        Any CasADi Function that supports code generation.
    flags : tuple of str
        Compiler flags (default :data:`CFLAGS`; :data:`FAST_BUILD_FLAGS` for huge functions).

    Returns
    -------
    casadi.Function
        Same name, inputs and outputs, evaluated by the compiled library.
    """
    return _load(function, generate_c(function), flags)


def _load(function: ca.Function, source: str, flags: tuple[str, ...],
          stop: threading.Event | None = None) -> ca.Function:
    try:
        library = cached_library(source, flags=flags, stop=stop)
    except CompilerNotFound as exc:
        warnings.warn(f"{exc}; using the CasADi virtual machine (slower, same results)", RuntimeWarning,
                      stacklevel=3)
        return function
    return ca.external(function.name(), str(library))


def compile_functions(functions: list[ca.Function], flags: tuple[str, ...] = CFLAGS,
                      description: str = "compiling", *, sources: list[str] | None = None) -> list[ca.Function]:
    """:func:`compile_function` for several functions, two compilers at a time, with a progress bar
    when anything has to be built (a cache hit is silent).

    On Ctrl-C (or the first failure) the compilers running are killed, the compiles not started are
    dropped, and the exception is raised once every thread has stopped (no cache entry is left half
    built). Inside :func:`auvsym.codegen.background.background_builds` nothing waits: the missing
    libraries are built by a detached process for the next run, this one gets the CasADi virtual
    machine for them (with a :class:`BackgroundBuild` warning saying so).

    Parameters
    ----------
    functions : list of casadi.Function
    flags : tuple of str
        Compiler flags for all of them.
    description : str
        Label of the progress bar.
    sources : list of str, optional
        Their C (:func:`generate_c`), if the caller has generated it already.

    Returns
    -------
    list of casadi.Function
        In the order given.
    """
    sources = [generate_c(f) for f in functions] if sources is None else list(sources)
    cached = [is_cached(source, flags) for source in sources]
    missing = cached.count(False)
    if missing and building_in_background():
        try:
            build_in_background([s for s, hit in zip(sources, cached, strict=True) if not hit], flags)
        except CompilerNotFound as exc:
            warnings.warn(f"{exc}; using the CasADi virtual machine (slower, same results)", RuntimeWarning,
                          stacklevel=2)
            return list(functions)
        warnings.warn(f"{description}: {missing} of {len(functions)} functions are being compiled in the background "
                      "for the next run; this one uses the CasADi virtual machine (slower, same results)",
                      BackgroundBuild, stacklevel=2)
        return [_load(f, source, flags) if hit else f
                for f, source, hit in zip(functions, sources, cached, strict=True)]
    stop = threading.Event()  # Ctrl-C lands in this thread only; the event carries it to the compiles
    pool = ThreadPoolExecutor(max_workers=2)
    # The bar counts kilobytes of C, not functions: compile time grows with the source, and one second
    # derivative can be most of it, so an ETA per function would say "1 s" and then stall for a minute.
    sizes = [0 if hit else len(source) / 1024 for source, hit in zip(sources, cached, strict=True)]
    with tqdm(total=round(sum(sizes)), desc=description, unit="kB of C", disable=missing == 0) as bar:
        def build(job):
            function, source, size = job
            compiled = _load(function, source, flags, stop)
            bar.update(round(size))
            return compiled
        jobs = list(zip(functions, sources, sizes, strict=True))
        # the largest first: with two compilers the longest compile then overlaps all the others
        order = sorted(range(len(jobs)), key=lambda i: -sizes[i])
        futures = {i: pool.submit(build, jobs[i]) for i in order}
        try:
            return [futures[i].result() for i in range(len(jobs))]
        except BaseException:
            stop.set()
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
