"""An FMU of a Model: the files of the archive, its GUID, and the ``.fmu`` (ZIP) written atomically.

``modelDescription.xml`` at the top, ``sources/`` with the stamped model C (the text of ``generated/``),
its header and the FMI wrapper (a source FMU: any platform with a C99 compiler builds it),
``binaries/<platform>/`` with the library built on this machine through the project's cache, and
``documentation/`` with the license notice of the FMI headers the binary is compiled against. The
archive is reproducible: fixed member order and time stamps, so one Model gives the same bytes.
"""

from __future__ import annotations

import hashlib
import io
import uuid
import warnings
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from ..codegen.cache import CompilerNotFound
from ..codegen.csource import c_source
from ..errors import AuvsymError
from ..io import atomic_write_bytes, atomic_write_text
from .binary import build_binary, fmi_header, platform_folder
from .description import model_description
from .options import KIND_CHOICES
from .variables import DEFAULT_STEP, FmuVariables, fmu_variables
from .wrapper import wrapper_source

if TYPE_CHECKING:
    from ..model import Model

__all__ = ["Fmu", "build_fmu", "export_fmu", "write_model_description", "KIND_CHOICES"]

_ZIP_TIME = (1980, 1, 1, 0, 0, 0)
_GUID_PLACEHOLDER = "{00000000-0000-0000-0000-000000000000}"


@dataclass(frozen=True)
class Fmu:
    """The contents of one FMU, before or after it is written.

    Attributes
    ----------
    model_identifier : str
        File stem of the binary and prefix of the model's C functions (``remus100_cavr_6dof``).
    guid : str
        ``{8-4-4-4-12}``: a hash of the model description and the sources, so it changes with either.
    kinds : tuple of {"me", "cs"}
    variables : FmuVariables
    model_description : str
        Text of ``modelDescription.xml``.
    sources : dict of str to str
        ``sources/`` file name -> text.
    binary : Path or None
        The compiled library in the cache; None for a source-only FMU.
    """

    model_identifier: str
    guid: str
    kinds: tuple[str, ...]
    variables: FmuVariables
    model_description: str
    sources: dict
    binary: Path | None

    def archive(self) -> bytes:
        """The ``.fmu`` file: a ZIP archive (deflate), members in a fixed order with fixed time stamps.

        Returns
        -------
        bytes
        """
        members = [("modelDescription.xml", self.model_description.encode("utf-8"))]
        members += [(f"sources/{name}", text.encode("utf-8")) for name, text in self.sources.items()]
        if self.binary is not None:
            folder, suffix = platform_folder()
            members.append((f"binaries/{folder}/{self.model_identifier}{suffix}", self.binary.read_bytes()))
        members.append(("documentation/licenses/fmi2-headers.txt", _header_notice().encode("utf-8")))
        buffer = io.BytesIO()
        with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
            for name, data in members:
                info = zipfile.ZipInfo(name, date_time=_ZIP_TIME)
                info.compress_type = zipfile.ZIP_DEFLATED
                info.external_attr = (0o755 if name.startswith("binaries/") else 0o644) << 16
                archive.writestr(info, data)
        return buffer.getvalue()


def _header_notice() -> str:
    text = fmi_header("fmi2Functions.h")
    start = text.index("Copyright (C) 2008")
    end = text.index("*/", start)
    notice = "\n".join(line.strip() for line in text[start:end].splitlines()).strip()
    return ("The binaries of this FMU are compiled against the FMI 2.0.1 header files of the Modelica\n"
            "Association Project \"FMI\" (as shipped by FMPy), under this license:\n\n" + notice + "\n")


def build_fmu(model: Model, kind: str = "both", step: float = DEFAULT_STEP, compile: bool = True,
              cache: Path | None = None) -> Fmu:
    """Assemble the FMU of ``model`` (FMI 2.0) and, with ``compile``, build its binary for this machine.

    Parameters
    ----------
    model : Model
        From :func:`auvsym.build_model`; every table coefficient it reads becomes a parameter.
    kind : {"both", "me", "cs"}
        Model Exchange, Co-Simulation, or both interfaces in one FMU.
    step : float
        Start value of the ``rk4_step`` parameter [s]: the fixed RK4 step of ``fmi2DoStep``.
    compile : bool
        Build the binary (through the compile cache). Without a C compiler the FMU is source-only,
        with a warning.
    cache : Path, optional
        Compile-cache folder (default: :func:`auvsym.codegen.cache.cache_dir`).

    Returns
    -------
    Fmu

    Raises
    ------
    ValueError
        Unknown ``kind``.
    AuvsymError
        ``step`` is not positive, a name cannot be an FMU variable, or the compiler rejects the sources.

    Warns
    -----
    RuntimeWarning
        No C compiler: the FMU has ``sources/`` but no ``binaries/``.
    """
    if kind not in KIND_CHOICES:
        raise ValueError(f"FMU kind {kind!r} is not one of {', '.join(KIND_CHOICES)}")
    kinds = KIND_CHOICES[kind]
    variables = fmu_variables(model, step=step, co_simulation="cs" in kinds)
    source = c_source(model)
    prefix = source.prefix
    wrapper_name = f"{prefix}_fmu.c"
    roots = (f"{prefix}.c", wrapper_name)

    def render(guid: str) -> tuple[str, dict[str, str]]:
        sources = {f"{prefix}.c": source.source, f"{prefix}.h": source.header,
                   wrapper_name: wrapper_source(variables, source, guid, kinds)}
        return model_description(variables, prefix, guid, kinds, roots), sources

    # The GUID hashes everything the FMU is made of, rendered with a placeholder GUID.
    draft_xml, draft_sources = render(_GUID_PLACEHOLDER)
    digest = hashlib.sha256()
    for text in (draft_xml, *draft_sources.values()):
        digest.update(text.encode("utf-8"))
        digest.update(b"\0")
    guid = "{" + str(uuid.UUID(bytes=digest.digest()[:16], version=4)) + "}"
    xml, sources = render(guid)
    binary = None
    if compile:
        try:
            binary = build_binary(sources, roots, cache)
        except CompilerNotFound as exc:
            warnings.warn(f"{exc}; the FMU is source-only (no binaries/)", RuntimeWarning, stacklevel=2)
    return Fmu(prefix, guid, kinds, variables, xml, sources, binary)


def export_fmu(model: Model, path: str | Path, kind: str = "both", step: float = DEFAULT_STEP,
               cache: Path | None = None) -> Fmu:
    """Write the FMU of ``model`` to ``path`` (atomically: a reader sees the old file or the new one).

    Parameters
    ----------
    model : Model
        From :func:`auvsym.build_model`.
    path : str or Path
        The ``.fmu`` file to write; its folder is created if missing.
    kind : {"both", "me", "cs"}
        Interfaces: Model Exchange, Co-Simulation or both.
    step : float
        Start value of the ``rk4_step`` parameter [s].
    cache : Path, optional
        Compile-cache folder.

    Returns
    -------
    Fmu
        What was written (``binary`` is None for a source-only FMU).

    Raises
    ------
    AuvsymError
        ``path`` does not end in ``.fmu``, or see :func:`build_fmu`.
    """
    path = Path(path)
    if path.suffix != ".fmu":
        raise AuvsymError(f"{path}: an FMU file name ends in .fmu")
    fmu = build_fmu(model, kind=kind, step=step, cache=cache)
    atomic_write_bytes(path, fmu.archive())
    return fmu



def write_model_description(model: Model, folder: str | Path) -> dict:
    """Write ``{prefix}.modelDescription.xml`` of the model's FMU (both kinds, default step) into ``folder``.

    The text is that of :func:`export_fmu` with the same arguments, GUID included: ``generated/``
    keeps it for review, and the staleness test regenerates it.

    Parameters
    ----------
    model : Model
        From :func:`auvsym.build_model`.
    folder : str or Path
        Output folder (created if missing).

    Returns
    -------
    dict
        ``{"file": name, "sha256": hex digest of the text}``.
    """
    fmu = build_fmu(model, compile=False)
    path = atomic_write_text(Path(folder) / f"{fmu.model_identifier}.modelDescription.xml", fmu.model_description)
    return {"file": path.name, "sha256": hashlib.sha256(fmu.model_description.encode("utf-8")).hexdigest()}
