"""Check a .fmu file without extracting it: zip structure, member paths, model description, binary.

A broken FMU otherwise fails deep inside fmpy or the dynamic loader with a bare `Exception` or a
multi-line report; this module says in one line what is wrong and where, before anything is unpacked,
so a scenario can refuse it while loading and FmuHandle can raise the same message.
"""

from __future__ import annotations

import re
import zipfile
import zlib
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

import fmpy
from fmpy import read_model_description
from fmpy.model_description import ModelDescription, ValidationError
from lxml import etree

MODEL_DESCRIPTION = "modelDescription.xml"
_MAX_PROBLEMS = 3  # schema problems quoted in a message; the rest are counted


class FmuArchiveError(ValueError):
    """A .fmu file that cannot be run: `problem` says what is wrong, the message also names the file."""

    def __init__(self, path: Path, problem: str) -> None:
        self.path = path
        self.problem = _one_line(problem)
        super().__init__(f"'{path}': {self.problem}")


@dataclass(frozen=True)
class ArchiveInfo:
    """What a checked FMU offers: its parsed model description and the binary this platform loads."""

    path: Path
    model_description: ModelDescription
    model_identifier: str
    binary: str  # archive member, e.g. binaries/linux64/Leg.so
    platforms: tuple[str, ...]  # every binaries/<platform> folder holding a file


def _one_line(text: str) -> str:
    """Join the lines of a (possibly multi-line) report with '; ' so every error stays on one line."""
    return "; ".join(part.strip() for part in text.splitlines() if part.strip())


def _open(path: Path) -> zipfile.ZipFile:
    """The FMU as a zip archive, or an FmuArchiveError telling unreadable, damaged and non-zip files apart."""
    try:
        with path.open("rb") as fh:
            head = fh.read(4)
        return zipfile.ZipFile(path)
    except OSError as exc:  # missing, a directory, no permission
        raise FmuArchiveError(path, f"cannot be read ({exc.strerror or exc})") from None
    except (zipfile.BadZipFile, zipfile.LargeZipFile, EOFError, ValueError) as exc:
        if head == b"PK\x03\x04":  # starts like a zip: the central directory at the end is missing or damaged
            raise FmuArchiveError(path, f"truncated or damaged zip archive ({exc})") from None
        raise FmuArchiveError(path, f"not a zip archive ({exc})") from None


def _member_problem(name: str) -> str | None:
    """Why an archive member may not be extracted (it would land outside the unpack folder), or None."""
    if "\\" in name:
        return f"member '{name}' has a backslash in its path (FMU paths use forward slashes)"
    if name.startswith("/") or ":" in name:
        return f"member '{name}' has an absolute path (or a drive letter)"
    if ".." in PurePosixPath(name).parts:
        return f"member '{name}' has a '..' component (it would be extracted outside the FMU folder)"
    return None


def _check_members(path: Path, zf: zipfile.ZipFile) -> list[str]:
    """Names of the file members, after refusing unsafe paths and members whose data is damaged."""
    names = zf.namelist()
    for name in names:
        problem = _member_problem(name)
        if problem is not None:
            raise FmuArchiveError(path, problem)
    try:
        bad = zf.testzip()
    except (zipfile.BadZipFile, zlib.error, EOFError, OSError, NotImplementedError) as exc:
        raise FmuArchiveError(path, f"damaged zip archive ({exc})") from None
    if bad is not None:
        raise FmuArchiveError(path, f"member '{bad}' is damaged (CRC check failed)")
    return [n for n in names if not n.endswith("/")]


def _parse_xml(path: Path, zf: zipfile.ZipFile, files: list[str]) -> None:
    """Refuse a missing or malformed modelDescription.xml and FMI versions other than 2.0."""
    if MODEL_DESCRIPTION not in files:
        nested = [n for n in files if n.endswith("/" + MODEL_DESCRIPTION)]
        hint = f" (found '{nested[0]}': zip the FMU folder's contents, not the folder)" if nested else ""
        raise FmuArchiveError(path, f"no {MODEL_DESCRIPTION} at the top of the archive{hint}")
    try:
        root = etree.fromstring(zf.read(MODEL_DESCRIPTION))
    except etree.XMLSyntaxError as exc:
        line, column = exc.position
        text = re.sub(r",? line \d+, column \d+$", "", exc.msg or str(exc))
        raise FmuArchiveError(path, f"{MODEL_DESCRIPTION} line {line}, column {column}: {text}") from None
    version = root.get("fmiVersion")
    if root.tag != "fmiModelDescription" or version != "2.0":
        found = f"<{root.tag}> with fmiVersion {version!r}" if root.tag == "fmiModelDescription" else f"<{root.tag}>"
        raise FmuArchiveError(path, f"{MODEL_DESCRIPTION} is {found}; kneecosim runs FMI 2.0 co-simulation FMUs")


def _model_description(path: Path) -> ModelDescription:
    """fmpy's parse and schema validation, its problems reported on one line (the first few, then a count)."""
    try:
        return read_model_description(str(path))
    except ValidationError as exc:
        problems = [_one_line(p) for p in exc.problems]
        more = f" (and {len(problems) - _MAX_PROBLEMS} more)" if len(problems) > _MAX_PROBLEMS else ""
        listed = "; ".join(problems[:_MAX_PROBLEMS])
        raise FmuArchiveError(path, f"{MODEL_DESCRIPTION} is not valid FMI 2.0: {listed}{more}") from None
    except Exception as exc:  # fmpy raises bare Exceptions (undefined declaredType, bad attribute combination)
        raise FmuArchiveError(path, f"{MODEL_DESCRIPTION}: {exc}") from None


def _binary(path: Path, files: list[str], identifier: str) -> tuple[str, tuple[str, ...]]:
    """The shared library fmpy will load on this platform, and every platform the archive has binaries for."""
    expected = f"binaries/{fmpy.platform}/{identifier}{fmpy.sharedLibraryExtension}"
    platforms = tuple(sorted({n.split("/")[1] for n in files if n.startswith("binaries/") and n.count("/") >= 2}))
    if expected in files:
        return expected, platforms
    here = sorted(
        n for n in files if n.startswith(f"binaries/{fmpy.platform}/") and n.endswith(fmpy.sharedLibraryExtension)
    )
    if here:
        raise FmuArchiveError(
            path,
            f"no binary named {expected} for modelIdentifier '{identifier}'; found {', '.join(here)}: "
            f"the modelIdentifier in {MODEL_DESCRIPTION} does not match it",
        )
    if platforms:
        raise FmuArchiveError(
            path, f"no binary for this platform ({expected}); the archive has binaries for {', '.join(platforms)} only"
        )
    sources = (
        " (it has sources/, which kneecosim does not compile)" if any(n.startswith("sources/") for n in files) else ""
    )
    raise FmuArchiveError(path, f"no binaries at all: {expected} is missing{sources}")


def check_fmu_archive(path: Path) -> ArchiveInfo:
    """Check that a .fmu file is an FMI 2.0 co-simulation FMU loadable here, without extracting it.

    Raises FmuArchiveError (one line: the file and what is wrong) for an unreadable or non-zip file,
    unsafe or damaged members, a missing, malformed or invalid modelDescription.xml, a model without
    co-simulation, or no binary for this platform under the model identifier's name.
    """
    path = Path(path)
    with _open(path) as zf:
        files = _check_members(path, zf)
        _parse_xml(path, zf, files)
    md = _model_description(path)
    if md.coSimulation is None:
        raise FmuArchiveError(
            path, f"{MODEL_DESCRIPTION} declares no CoSimulation (kneecosim steps co-simulation FMUs)"
        )
    identifier = md.coSimulation.modelIdentifier
    binary, platforms = _binary(path, files, identifier)
    return ArchiveInfo(path, md, identifier, binary, platforms)


#: Where an FMU marks an input that has no sensible default. FMI 2.0 gives every input a start value, so the
#: mark is a tool annotation any FMU can carry: <Annotations><Tool name="kneecosim"><Input required="true"/>.
_REQUIRED_MARK = "Annotations/Tool[@name='kneecosim']/Input"


def fmu_inputs(path: Path) -> dict[str, bool]:
    """Every input of the FMU's modelDescription, in its order, and whether the FMU marks it required."""
    with zipfile.ZipFile(path) as zf:
        root = etree.fromstring(zf.read("modelDescription.xml"))
    return {
        str(sv.get("name")): any(mark.get("required") in ("true", "1") for mark in sv.iterfind(_REQUIRED_MARK))
        for sv in root.iterfind("ModelVariables/ScalarVariable[@causality='input']")
    }


def required_inputs(path: Path) -> frozenset[str]:
    """Inputs the FMU's modelDescription marks required (no sensible default): a scenario must connect or
    set them; every other input keeps its start value when left out, as FMI 2.0 defines for any FMU."""
    return frozenset(name for name, required in fmu_inputs(path).items() if required)
