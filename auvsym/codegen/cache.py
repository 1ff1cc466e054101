"""A content-addressed cache of compiled shared libraries.

An entry is keyed by the SHA-256 of the C source text, the generator version, the compiler's identity
(``cc --version``) and the flags, so any change to the equations, the options, the generator or the
toolchain builds a new entry and nothing is ever reused because a file name matches. Entries are built
in a private temporary folder and renamed into place in one step, so concurrent builders cannot leave
a half-written entry; the manifest, written last, carries checksums that are verified on every load,
and an entry that fails them is moved aside and rebuilt.

The compiler runs in a process group of its own: Ctrl-C (or a set ``stop`` event, for compiles in
threads) kills the whole group (driver, ``cc1``, assembler, linker) at once and leaves no entry. When the
cache folder cannot be written, the fallback is a per-user folder in the temporary directory, created
private (mode 0700) and refused if it is someone else's, writable by others, or a link: the cache holds
code that is loaded and run.
"""

from __future__ import annotations

import functools
import getpass
import hashlib
import json
import os
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import threading
import uuid
import warnings
from collections.abc import Iterable
from pathlib import Path

from ..errors import AuvsymError
from ..io import probe_writable

__all__ = ["GENERATOR_VERSION", "CFLAGS", "CompilerNotFound", "CompileStopped", "cache_dir", "compiler",
           "compiler_identity", "is_cached", "cache_key", "digest", "cached_library", "entry_is_valid"]

#: Bumped whenever the generated code or its build changes in a way the C text does not capture.
GENERATOR_VERSION = "1"
#: Compiler flags: optimised, position independent, no fast-math (results must match the reference).
CFLAGS = ("-O3", "-fPIC", "-shared")
_LIBS = ("-lm",)
_LIBRARY = "library.so"
_SOURCE = "source.c"
_MANIFEST = "manifest.json"
#: How often [s] a compile in a thread looks at its ``stop`` event.
_STOP_POLL = 0.05
#: How long [s] a compiler may take to exit after SIGTERM before its group is killed.
_TERM_GRACE = 0.5


class CompilerNotFound(AuvsymError):
    """No C compiler on the PATH (``$CC`` or ``cc``)."""


class CompileStopped(AuvsymError):
    """A compile was stopped by its ``stop`` event (its compiler killed, no cache entry left)."""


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
    return digest((source, GENERATOR_VERSION, compiler_identity(), " ".join(flags + _LIBS)))


def digest(parts: Iterable[str]) -> str:
    """SHA-256 of text parts, each followed by a NUL (so no two part lists share a digest).

    Parameters
    ----------
    parts : iterable of str

    Returns
    -------
    str
        64 hexadecimal digits.
    """
    sha = hashlib.sha256()
    for part in parts:
        sha.update(part.encode("utf-8"))
        sha.update(b"\0")
    return sha.hexdigest()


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


def cached_library(source: str, root: Path | None = None, flags: tuple[str, ...] = CFLAGS, *,
                   stop: threading.Event | None = None) -> Path:
    """Path of the shared library compiled from ``source``, building it into the cache if needed.

    Parameters
    ----------
    source : str
        Complete C translation unit.
    root : Path, optional
        Cache folder; default :func:`cache_dir`.
    flags : tuple of str
        Compiler flags (default :data:`CFLAGS`; they must include ``-fPIC -shared``).
    stop : threading.Event, optional
        For a compile in a thread (where Ctrl-C does not land): setting it kills the compiler within
        about 0.1 s. In the main thread, Ctrl-C kills it anyway.

    Returns
    -------
    Path
        The library inside its (verified) cache entry.

    Raises
    ------
    CompilerNotFound
        Without a C compiler.
    CompileStopped
        When ``stop`` was set; no entry is left.
    AuvsymError
        If the compiler rejects the source (its message is included), or, when the cache folder
        cannot be written, the fallback folder in the temporary directory is not this user's alone.
    """
    key = cache_key(source, flags)
    if root is None:
        configured = cache_dir() / key[:2] / key
        if entry_is_valid(configured, key):  # a read-only cache still serves what it holds
            return configured / _LIBRARY
        root = _writable(cache_dir())
    entry = Path(root) / key[:2] / key
    for _ in range(3):
        if entry_is_valid(entry, key):
            return entry / _LIBRARY
        if entry.exists():
            _discard(entry)
        _build(entry, key, source, flags, stop)
    if entry_is_valid(entry, key):
        return entry / _LIBRARY
    raise AuvsymError(f"cache entry {entry} keeps failing its checksums; delete it or set AUVSYM_CACHE_DIR")


def _writable(root: Path) -> Path:
    """``root``, or a private per-user folder in the temporary directory if ``root`` cannot be written.

    The fallback lives where anyone may create files, so it is created with mode 0700 and used only if
    it is a real folder (not a link), owned by this user and writable by nobody else: otherwise anyone
    could plant a library, with a matching manifest, that this process would load and run.
    """
    try:
        root.mkdir(parents=True, exist_ok=True)
        probe_writable(root)
        return root
    except OSError as exc:
        fallback = Path(tempfile.gettempdir()) / f"auvsym-cache-{getpass.getuser()}"
        _private_folder(fallback)
        warnings.warn(f"cache folder {root} is not usable ({exc.strerror}); using {fallback} "
                      "(set AUVSYM_CACHE_DIR to choose)", RuntimeWarning, stacklevel=3)
        return fallback


def _private_folder(folder: Path) -> None:
    """Create ``folder`` with mode 0700, or check that the existing one is this user's alone."""
    try:
        folder.mkdir(mode=0o700)
        os.chmod(folder, 0o700)  # exactly 0700, whatever the umask
    except FileExistsError:
        pass
    except OSError as exc:
        raise AuvsymError(f"cannot create the cache folder {folder} ({exc.strerror}); set AUVSYM_CACHE_DIR "
                          "to a folder of your own") from None
    info = os.lstat(folder)
    if not stat.S_ISDIR(info.st_mode):
        problem = "is not a folder (a link or a file)"
    elif hasattr(os, "getuid") and info.st_uid != os.getuid():
        problem = f"belongs to someone else (uid {info.st_uid}, you are {os.getuid()})"
    elif info.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        problem = f"is writable by others (mode {stat.S_IMODE(info.st_mode):o})"
    else:
        return
    raise AuvsymError(f"cache folder {folder} {problem}: refusing to load compiled code from it; set "
                      "AUVSYM_CACHE_DIR to a folder of your own")


def _discard(entry: Path) -> None:
    """Move a corrupt entry aside (atomic), then delete it; a concurrent builder may have done so first."""
    trash = entry.with_name(f".corrupt-{entry.name}-{uuid.uuid4().hex}")
    try:
        os.rename(entry, trash)
    except OSError:
        return
    shutil.rmtree(trash, ignore_errors=True)


def _build(entry: Path, key: str, source: str, flags: tuple[str, ...], stop: threading.Event | None = None) -> None:
    entry.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=f".build-{key[:12]}-", dir=entry.parent))
    try:
        (work / _SOURCE).write_text(source, encoding="utf-8")
        command = [compiler(), *flags, str(work / _SOURCE), "-o", str(work / _LIBRARY), *_LIBS]
        returncode, stderr = _compile(command, stop)
        if returncode != 0:
            raise AuvsymError(f"C compiler failed ({' '.join(command)}):\n{stderr.strip()}")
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


def _compile(command: list[str], stop: threading.Event | None) -> tuple[int, str]:
    """Run the compiler in a process group of its own and return (exit code, standard error).

    On any exception (Ctrl-C in the main thread) or when ``stop`` is set, the whole group is killed
    before this returns: a compiler driver killed alone leaves ``cc1`` running to the end.
    """
    if stop is not None and stop.is_set():
        raise CompileStopped(f"compile stopped before it started ({command[0]})")
    with subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          start_new_session=True) as process:
        try:
            while True:
                try:
                    _, stderr = process.communicate(timeout=None if stop is None else _STOP_POLL)
                    return process.returncode, stderr
                except subprocess.TimeoutExpired:
                    if stop.is_set():
                        raise CompileStopped(f"compile stopped ({command[0]} killed)") from None
        except BaseException:
            _kill_group(process)
            raise


def _kill_group(process: subprocess.Popen) -> None:
    """SIGTERM to the compiler's process group (gcc then removes its temporary files), SIGKILL to what is left."""
    if not hasattr(os, "killpg"):  # pragma: no cover - Windows: no process groups to signal
        process.kill()
        process.wait()
        return
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(process.pid, sig)
        except OSError:  # the group is gone
            break
        try:
            process.wait(timeout=_TERM_GRACE)
        except subprocess.TimeoutExpired:
            pass
    process.wait()
