"""A content-addressed cache of compiled shared libraries.

An entry is keyed by the SHA-256 of the C source text, the generator version, the compiler's identity
(``cc --version``) and the flags, so any change to the equations, the options, the generator or the
toolchain builds a new entry and nothing is ever reused because a file name matches. Entries are built
in a private temporary folder and renamed into place in one step, so concurrent builders cannot leave
a half-written entry; the manifest, written last, carries checksums that are verified on every load,
and an entry that fails them is moved aside and rebuilt.
"""

from __future__ import annotations

import functools
import getpass
import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import uuid
import warnings
from pathlib import Path

from ..errors import AuvsymError

__all__ = ["GENERATOR_VERSION", "CFLAGS", "CompilerNotFound", "cache_dir", "compiler", "compiler_identity", "is_cached",
           "cache_key", "cached_library", "entry_is_valid"]

#: Bumped whenever the generated code or its build changes in a way the C text does not capture.
GENERATOR_VERSION = "1"
#: Compiler flags: optimised, position independent, no fast-math (results must match the reference).
CFLAGS = ("-O3", "-fPIC", "-shared")
_LIBS = ("-lm",)
_LIBRARY = "library.so"
_SOURCE = "source.c"
_MANIFEST = "manifest.json"


class CompilerNotFound(AuvsymError):
    """No C compiler on the PATH (``$CC`` or ``cc``)."""


def cache_dir() -> Path:
    """The cache folder: ``$AUVSYM_CACHE_DIR``, else the platform's user cache folder plus ``auvsym``.

    Returns
    -------
    Path
        Not created here (the first build creates it).
    """
    override = os.environ.get("AUVSYM_CACHE_DIR")
    if override:
        return Path(override).expanduser()
    if sys.platform == "win32":
        base = Path(os.environ.get("LOCALAPPDATA", Path.home() / "AppData" / "Local"))
    elif sys.platform == "darwin":
        base = Path.home() / "Library" / "Caches"
    else:
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "auvsym"


def compiler() -> str:
    """Absolute path of the C compiler (``$CC``, default ``cc``).

    Returns
    -------
    str

    Raises
    ------
    CompilerNotFound
        The compiler is not on the PATH.
    """
    name = os.environ.get("CC", "cc")
    path = shutil.which(name)
    if path is None:
        raise CompilerNotFound(f"no C compiler {name!r} on the PATH (set CC to one)")
    return path


@functools.lru_cache(maxsize=8)
def _identity(path: str) -> str:
    run = subprocess.run([path, "--version"], capture_output=True, text=True, check=False)
    return f"{path}\n{run.stdout.strip()}"


def compiler_identity() -> str:
    """Compiler path and ``--version`` output: part of every cache key.

    Returns
    -------
    str

    Raises
    ------
    CompilerNotFound
        The compiler is not on the PATH.
    """
    return _identity(compiler())


def cache_key(source: str, flags: tuple[str, ...] = CFLAGS) -> str:
    """SHA-256 over the C source, generator version, compiler identity and flags.

    Parameters
    ----------
    source : str
        Complete C translation unit.
    flags : tuple of str
        Compiler flags (default :data:`CFLAGS`).

    Returns
    -------
    str
        64 hexadecimal digits.

    Raises
    ------
    CompilerNotFound
        The compiler is not on the PATH.
    """
    digest = hashlib.sha256()
    for part in (source, GENERATOR_VERSION, compiler_identity(), " ".join(flags + _LIBS)):
        digest.update(part.encode("utf-8"))
        digest.update(b"\0")
    return digest.hexdigest()


def _sha256_file(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def entry_is_valid(entry: Path, key: str) -> bool:
    """True if ``entry`` has a manifest for ``key`` whose checksums match its source and library.

    Parameters
    ----------
    entry : Path
        A cache entry folder.
    key : str
        The expected :func:`cache_key`.

    Returns
    -------
    bool
        False also for a missing or unreadable entry.
    """
    try:
        manifest = json.loads((entry / _MANIFEST).read_text(encoding="utf-8"))
        return (manifest.get("key") == key
                and manifest.get("library_sha256") == _sha256_file(entry / _LIBRARY)
                and manifest.get("source_sha256") == _sha256_file(entry / _SOURCE))
    except (OSError, ValueError, AttributeError):
        return False


def is_cached(source: str, flags: tuple[str, ...] = CFLAGS, root: Path | None = None) -> bool:
    """True if :func:`cached_library` would load ``source`` without compiling it.

    Parameters
    ----------
    source : str
        Complete C translation unit.
    flags : tuple of str
        Compiler flags.
    root : Path, optional
        Cache folder; default :func:`cache_dir`.

    Returns
    -------
    bool
        False also without a C compiler.
    """
    try:
        key = cache_key(source, flags)
    except CompilerNotFound:
        return False
    root = Path(root) if root is not None else cache_dir()
    return entry_is_valid(root / key[:2] / key, key)


def cached_library(source: str, root: Path | None = None, flags: tuple[str, ...] = CFLAGS) -> Path:
    """Path of the shared library compiled from ``source``, building it into the cache if needed.

    Parameters
    ----------
    source : str
        Complete C translation unit.
    root : Path, optional
        Cache folder; default :func:`cache_dir`.
    flags : tuple of str
        Compiler flags (default :data:`CFLAGS`; they must include ``-fPIC -shared``).

    Returns
    -------
    Path
        The library inside its (verified) cache entry.

    Raises
    ------
    CompilerNotFound
        Without a C compiler.
    AuvsymError
        If the compiler rejects the source (its message is included).
    """
    root = Path(root) if root is not None else _writable(cache_dir())
    key = cache_key(source, flags)
    entry = root / key[:2] / key
    for _ in range(3):
        if entry_is_valid(entry, key):
            return entry / _LIBRARY
        if entry.exists():
            _discard(entry)
        _build(entry, key, source, flags)
    if entry_is_valid(entry, key):
        return entry / _LIBRARY
    raise AuvsymError(f"cache entry {entry} keeps failing its checksums; delete it or set AUVSYM_CACHE_DIR")


def _writable(root: Path) -> Path:
    """``root``, or a per-user folder in the temporary directory if ``root`` cannot be created."""
    try:
        root.mkdir(parents=True, exist_ok=True)
        return root
    except OSError as exc:
        fallback = Path(tempfile.gettempdir()) / f"auvsym-cache-{getpass.getuser()}"
        warnings.warn(f"cache folder {root} is not usable ({exc.strerror}); using {fallback} "
                      "(set AUVSYM_CACHE_DIR to choose)", RuntimeWarning, stacklevel=3)
        fallback.mkdir(parents=True, exist_ok=True)
        return fallback


def _discard(entry: Path) -> None:
    """Move a corrupt entry aside (atomic), then delete it; a concurrent builder may have done so first."""
    trash = entry.with_name(f".corrupt-{entry.name}-{uuid.uuid4().hex}")
    try:
        os.rename(entry, trash)
    except OSError:
        return
    shutil.rmtree(trash, ignore_errors=True)


def _build(entry: Path, key: str, source: str, flags: tuple[str, ...]) -> None:
    entry.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=f".build-{key[:12]}-", dir=entry.parent))
    try:
        (work / _SOURCE).write_text(source, encoding="utf-8")
        command = [compiler(), *flags, str(work / _SOURCE), "-o", str(work / _LIBRARY), *_LIBS]
        run = subprocess.run(command, capture_output=True, text=True, check=False)
        if run.returncode != 0:
            raise AuvsymError(f"C compiler failed ({' '.join(command)}):\n{run.stderr.strip()}")
        manifest = {"key": key, "generator_version": GENERATOR_VERSION, "compiler": compiler_identity(),
                    "flags": list(flags + _LIBS), "source_sha256": _sha256_file(work / _SOURCE),
                    "library_sha256": _sha256_file(work / _LIBRARY)}
        with open(work / _MANIFEST, "w", encoding="utf-8") as handle:
            json.dump(manifest, handle, indent=1)
            handle.flush()
            os.fsync(handle.fileno())
        try:
            os.rename(work, entry)  # atomic; fails if another process got there first
        except OSError:
            if not entry_is_valid(entry, key):
                raise
    finally:
        shutil.rmtree(work, ignore_errors=True)
