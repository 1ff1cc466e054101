"""Atomic file output (a reader sees the old file or the new one, never half of one), and a check that a
folder can be written."""

from __future__ import annotations

import io
import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np

__all__ = ["atomic_write_text", "atomic_write_bytes", "atomic_write_netcdf", "probe_writable"]


def _default_mode() -> int:
    """The permissions ``open()`` would give a new file (0o666 less the umask); mkstemp uses 0o600."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to a temporary file beside ``path``, fsync it, then rename it over ``path``.

    The file gets the permissions of an ordinary new file (those of ``path`` if it already exists).

    Parameters
    ----------
    path : str or Path
        File to write; missing folders are created.
    data : bytes
        The whole content.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    OSError
        Of the type and errno of the failure, its message naming ``path`` (never the hidden
        temporary file, which is removed).
    """
    path = Path(path)
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        mode = path.stat().st_mode & 0o777 if path.exists() else _default_mode()
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        os.fchmod(fd, mode)
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(exc, OSError) and exc.errno is not None:
            raise _naming(exc, path) from exc
        raise
    return path


def _naming(exc: OSError, path: Path) -> OSError:
    """``exc`` again (same type and errno), its message naming ``path`` instead of the temporary file
    (and the folder in the way, if that is what failed)."""
    where = {str(name) for name in (exc.filename, exc.filename2)
             if name is not None and Path(name).parent != path.parent}  # not path itself nor its temporary
    detail = f" ({', '.join(sorted(where))})" if where else ""
    return type(exc)(exc.errno, f"cannot write {path}: {exc.strerror}{detail}")


def probe_writable(folder: str | Path) -> None:
    """Check that a file can be created in ``folder`` by creating one (unnamed where the system allows) and
    removing it: permissions, ACLs, read-only file systems and quotas all count, for root too.

    Parameters
    ----------
    folder : str or Path
        An existing folder.

    Raises
    ------
    OSError
        If no file can be created there.
    """
    with tempfile.TemporaryFile(dir=folder):
        pass


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically, like :func:`atomic_write_bytes`."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_netcdf(path: str | Path, dimension: str, variables: dict[str, tuple[np.ndarray, str | None]],
                        attributes: dict[str, str] | None = None) -> Path:
    """Write one-dimensional variables as NetCDF-3 (``scipy.io.netcdf_file``, no extra dependency), atomically.

    Parameters
    ----------
    path : str or Path
        File to write.
    dimension : str
        Name of the one dimension (e.g. "time"); every variable has its length.
    variables : dict
        Variable name -> (values, units or None); the names must be NetCDF names (letters, digits, ``_``).
    attributes : dict, optional
        Global text attributes (e.g. title, status).

    Returns
    -------
    Path
        The file written.
    """
    import numpy as np  # here, not at the top: the command line imports this module for every command
    from scipy.io import netcdf_file

    lengths = {np.size(values) for values, _ in variables.values()}
    if len(lengths) != 1:
        raise ValueError(f"NetCDF variables along {dimension!r} need one length, got {sorted(lengths)}")
    buffer = io.BytesIO()
    nc = netcdf_file(buffer, "w")
    for key, value in (attributes or {}).items():
        setattr(nc, key, value)
    nc.createDimension(dimension, lengths.pop())
    for name, (values, units) in variables.items():
        var = nc.createVariable(name, "d", (dimension,))
        var[:] = np.asarray(values, float)
        if units:
            var.units = units
    nc.flush()
    data = buffer.getvalue()
    nc.close()
    return atomic_write_bytes(path, data)
