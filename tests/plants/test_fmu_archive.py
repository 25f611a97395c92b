"""Broken .fmu files (plants/fmu_archive.py): check_fmu_archive, FmuHandle and load_scenario refuse each with
one line naming the file and the problem, and no failure or interrupt while loading leaves a temp folder."""

from __future__ import annotations

import io
import os
import tempfile
import zipfile
from collections.abc import Callable
from pathlib import Path

import pytest
import yaml
from fmpy.fmi2 import FMU2Slave

from orchestrator.errors import ScenarioError
from orchestrator.scenario import load_scenario
from plants.fmu import FmuError, FmuHandle
from plants.fmu_archive import FmuArchiveError, check_fmu_archive
from plants.fmu_component import FmuComponent

DIST = Path(__file__).resolve().parents[2] / "fmus" / "dist"
INERTIA = DIST / "Inertia.fmu"
XML = "modelDescription.xml"
SO = "binaries/linux64/Inertia.so"

Members = dict[str, bytes]


@pytest.fixture(scope="module")
def inertia() -> Members:
    """Every member of the built Inertia.fmu, by name (directory entries included), to rebuild broken copies."""
    if not INERTIA.is_file():
        pytest.skip(f"{INERTIA} is not built: run `make fmus` (or `.venv/bin/kneecosim build`) first")
    with zipfile.ZipFile(INERTIA) as zf:
        return {name: zf.read(name) for name in zf.namelist()}


@pytest.fixture(autouse=True)
def private_tmp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A temp dir of the test's own for mkdtemp, so 'nothing left behind' means an empty folder."""
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setenv("TMPDIR", str(tmp))
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    monkeypatch.chdir(tmp_path)  # a test that loses the working directory does not take the next one along
    return tmp


def _zip(members: Members) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, data in members.items():
            zf.writestr(zipfile.ZipInfo(name), data)  # ZipInfo keeps the name as given ('/abs', '..')
    return buf.getvalue()


def _xml(members: Members, old: str, new: str) -> Members:
    text = members[XML].decode()
    assert old in text
    return {**members, XML: text.replace(old, new, 1).encode()}


def _element(members: Members, tag: str) -> str:
    """The text of a one-line empty element <tag .../> of the model description."""
    text = members[XML].decode()
    start = text.index(f"<{tag} ")
    return text[start : text.index("/>", start) + 2]


def _line_of(members: Members, needle: str) -> int:
    return members[XML].decode()[: members[XML].decode().index(needle)].count("\n") + 1


# name -> (bytes of the broken .fmu, the exact problem reported after "'<path>': ")
Case = Callable[[Members], tuple[bytes, str]]
CASES: dict[str, Case] = {
    "not_a_zip": lambda m: (b"this is a text file, not an FMU\n", "not a zip archive (File is not a zip file)"),
    "truncated_zip": lambda m: (
        _zip(m)[: len(_zip(m)) // 2],
        "truncated or damaged zip archive (File is not a zip file)",
    ),
    "absolute_member": lambda m: (
        _zip({**m, "/abs/path": b"x"}),
        "member '/abs/path' has an absolute path (or a drive letter)",
    ),
    "dotdot_member": lambda m: (
        _zip({**m, "../x": b"x"}),
        "member '../x' has a '..' component (it would be extracted outside the FMU folder)",
    ),
    "xml_syntax_error": lambda m: (
        _zip(_xml(m, "</ModelVariables>", "</ModelVariablez>")),
        f"modelDescription.xml line {_line_of(m, '</ModelVariables>')}, column 20: Opening and ending tag "
        f"mismatch: ModelVariables line {_line_of(m, '<ModelVariables>')} and ModelVariablez",
    ),
    "no_linux64_binary": lambda m: (
        _zip({("binaries/win64/Inertia.dll" if n == SO else n): d for n, d in m.items() if n != "binaries/linux64/"}),
        "no binary for this platform (binaries/linux64/Inertia.so); the archive has binaries for win64 only",
    ),
    "model_identifier_mismatch": lambda m: (
        _zip(_xml(m, 'modelIdentifier="Inertia"', 'modelIdentifier="Flywheel"')),
        "no binary named binaries/linux64/Flywheel.so for modelIdentifier 'Flywheel'; found "
        "binaries/linux64/Inertia.so: the modelIdentifier in modelDescription.xml does not match it",
    ),
    "no_model_description": lambda m: (
        _zip({f"Inertia/{n}": d for n, d in m.items()}),
        "no modelDescription.xml at the top of the archive (found 'Inertia/modelDescription.xml': "
        "zip the FMU folder's contents, not the folder)",
    ),
    "schema_violation": lambda m: (
        _zip(_xml(m, 'variableNamingConvention="structured"', 'variableNamingConvention="dotted"')),
        "modelDescription.xml is not valid FMI 2.0: ERROR (line 2, column 0): Element 'fmiModelDescription', "
        "attribute 'variableNamingConvention': [facet 'enumeration'] The value 'dotted' is not an element "
        "of the set {'flat', 'structured'}.",
    ),
    "model_exchange_only": lambda m: (
        _zip(_xml(m, _element(m, "CoSimulation"), '<ModelExchange modelIdentifier="Inertia"/>')),
        "modelDescription.xml declares no CoSimulation (kneecosim steps co-simulation FMUs)",
    ),
}
MAIN = ("not_a_zip", "truncated_zip", "absolute_member", "dotdot_member", "xml_syntax_error")
MAIN += ("no_linux64_binary", "model_identifier_mismatch")


def _broken(inertia: Members, tmp_path: Path, case: str) -> tuple[Path, str]:
    data, problem = CASES[case](inertia)
    path = tmp_path / f"{case}.fmu"
    path.write_bytes(data)
    return path, problem


@pytest.mark.parametrize("fmu", sorted(DIST.glob("*.fmu")), ids=lambda p: p.stem)
def test_every_built_fmu_passes(fmu: Path) -> None:
    """The shipped FMUs pass, and the check names the binary fmpy will load and the platforms present."""
    info = check_fmu_archive(fmu)
    assert info.model_identifier == fmu.stem == info.model_description.coSimulation.modelIdentifier
    assert (info.binary, info.platforms) == (f"binaries/linux64/{fmu.stem}.so", ("linux64",))


@pytest.mark.parametrize("case", sorted(CASES))
def test_check_names_file_and_problem_on_one_line(inertia: Members, tmp_path: Path, case: str) -> None:
    """Each broken archive gets its own one-line reason, prefixed by the file; nothing is extracted."""
    path, problem = _broken(inertia, tmp_path, case)
    with pytest.raises(FmuArchiveError) as err:
        check_fmu_archive(path)
    assert err.value.problem == problem
    assert str(err.value) == f"'{path}': {problem}" and "\n" not in str(err.value)
    assert isinstance(err.value, ValueError)


@pytest.mark.parametrize("case", sorted(CASES))
def test_fmu_handle_raises_the_same_message_and_leaves_no_folder(
    inertia: Members, tmp_path: Path, private_tmp: Path, case: str
) -> None:
    """Plain API users get the check's message as an FmuError, and the temp dir stays empty."""
    path, problem = _broken(inertia, tmp_path, case)
    with pytest.raises(FmuError) as err:
        FmuHandle(path, "body")
    assert str(err.value) == f"'{path}': {problem}"
    assert list(private_tmp.iterdir()) == []


@pytest.mark.parametrize("case", MAIN)
def test_load_scenario_names_the_fmu_field(inertia: Members, tmp_path: Path, private_tmp: Path, case: str) -> None:
    """A scenario naming a broken .fmu stops while loading, at components.<name>.fmu with the check's reason."""
    path, problem = _broken(inertia, tmp_path, case)
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text(yaml.safe_dump(_scenario(path.name), sort_keys=False))
    with pytest.raises(ScenarioError) as err:
        load_scenario(scenario, output_dir=tmp_path / "out")
    assert err.value.field == "components.body.fmu"
    assert err.value.problem == f"'{path}': {problem}"
    message = str(err.value)
    assert "\n" not in message and message.startswith(f"{scenario}:") and err.value.line is not None
    assert list(private_tmp.iterdir()) == [] and not (tmp_path / "out").exists()


def _scenario(fmu: str) -> dict[str, object]:
    """An Inertia-only scenario with constant inputs (loads as is with the built Inertia.fmu)."""
    inputs = {"tau": 0.0, "other.phi": 0.0, "other.w": 0.0}
    components = {"body": {"kind": "fmu", "fmu": fmu, "inputs": inputs}}
    return {"name": "broken_fmu", "step_s": 0.001, "duration": {"seconds": 0.01}, "components": components}


def test_the_minimal_scenario_loads_with_the_intact_fmu(inertia: Members, tmp_path: Path) -> None:
    """The scenario of the tests above is valid: only the broken archive makes it fail."""
    (tmp_path / "intact.fmu").write_bytes(_zip(inertia))
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text(yaml.safe_dump(_scenario("intact.fmu"), sort_keys=False))
    assert load_scenario(scenario, output_dir=tmp_path / "out").fmus["body"].path == tmp_path / "intact.fmu"


# ---------------------------------------------------------------- failures the archive check cannot see


def test_failed_instantiation_leaves_no_folder(inertia: Members, tmp_path: Path, private_tmp: Path) -> None:
    """A GUID the binary does not know: fmi2Instantiate returns NULL, the FMU's reason is in the error."""
    path = tmp_path / "guid.fmu"
    path.write_bytes(_zip(_xml(inertia, 'guid="{', 'guid="{0')))
    with pytest.raises(FmuError, match=r"^body \(guid.fmu\): instantiate failed: fmi2Instantiate: GUID '\{0c3ba"):
        FmuHandle(path, "body")
    assert list(private_tmp.iterdir()) == []


def test_unloadable_binary_leaves_no_folder_and_keeps_the_working_directory(
    inertia: Members, tmp_path: Path, private_tmp: Path
) -> None:
    """A binary the loader refuses: fmpy chdirs into binaries/linux64 and does not come back; we do."""
    path = tmp_path / "garbage.fmu"
    path.write_bytes(_zip({**inertia, SO: b"not a shared library\n" * 20}))
    with pytest.raises(FmuError) as err:
        FmuHandle(path, "body")
    text = str(err.value)
    assert text.startswith(f"body (garbage.fmu): cannot load {SO}: Failed to load shared library ")
    assert "invalid ELF header" in text and "\n" not in text
    assert os.getcwd() == str(tmp_path)
    assert list(private_tmp.iterdir()) == []


class _Spy:
    """Counts calls of a method patched on FMU2Slave (and still runs it)."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch, name: str) -> None:
        self.calls = 0
        original = getattr(FMU2Slave, name)

        def spy(slave: FMU2Slave) -> None:
            self.calls += 1
            original(slave)

        monkeypatch.setattr(FMU2Slave, name, spy)


def _raise(exc: type[BaseException]) -> Callable[..., None]:
    def fail(*args: object, **kwargs: object) -> None:
        raise exc("interrupted")

    return fail


@pytest.mark.parametrize("exc", [KeyboardInterrupt, SystemExit], ids=["KeyboardInterrupt", "SystemExit"])
@pytest.mark.parametrize("where", ["extract", "load_functions", "instantiate", "after_instantiate"])
def test_interrupt_while_loading_leaves_nothing(
    monkeypatch: pytest.MonkeyPatch, private_tmp: Path, where: str, exc: type[BaseException]
) -> None:
    """Ctrl-C (or SIGTERM turned into SystemExit) at any point of __init__: the exception propagates
    unchanged, the library is unloaded or the instance freed, and the unpacked FMU is deleted."""
    if not INERTIA.is_file():
        pytest.skip(f"{INERTIA} is not built")
    free_library, free_instance = _Spy(monkeypatch, "freeLibrary"), _Spy(monkeypatch, "freeInstance")
    if where == "extract":
        monkeypatch.setattr("plants.fmu.extract", _raise(exc))
    elif where == "load_functions":  # the library is loaded, its entry points not yet resolved
        monkeypatch.setattr(FMU2Slave, "_loadFunctions", _raise(exc))
    elif where == "instantiate":
        monkeypatch.setattr(FMU2Slave, "instantiate", _raise(exc))
    else:
        original = FmuHandle._call

        def interrupt_after(handle: FmuHandle, what: str, fn: Callable[..., object], *args: object) -> object:
            result = original(handle, what, fn, *args)
            if what == "instantiate":
                raise exc("interrupted")
            return result

        monkeypatch.setattr(FmuHandle, "_call", interrupt_after)
    with pytest.raises(exc, match="interrupted"):
        FmuHandle(INERTIA, "body")
    assert list(private_tmp.iterdir()) == []
    expected = {"extract": (0, 0), "load_functions": (1, 0), "instantiate": (1, 0), "after_instantiate": (1, 1)}
    # freeInstance unloads the library itself (one freeLibrary call either way)
    assert (free_library.calls, free_instance.calls) == expected[where]


def test_fmu_component_releases_its_handle_when_its_init_fails(
    monkeypatch: pytest.MonkeyPatch, private_tmp: Path
) -> None:
    """An interrupt after the handle is loaded, while FmuComponent builds its buffers, closes the handle."""
    if not INERTIA.is_file():
        pytest.skip(f"{INERTIA} is not built")
    free_instance = _Spy(monkeypatch, "freeInstance")
    monkeypatch.setattr(FmuHandle, "buffer", _raise(KeyboardInterrupt))
    with pytest.raises(KeyboardInterrupt):
        FmuComponent("body", INERTIA, {})
    assert list(private_tmp.iterdir()) == [] and free_instance.calls == 1


def test_close_deletes_the_folder_even_when_freeing_fails(monkeypatch: pytest.MonkeyPatch, private_tmp: Path) -> None:
    """close() removes the unpacked FMU although fmi2FreeInstance raised; later calls are refused clearly."""
    if not INERTIA.is_file():
        pytest.skip(f"{INERTIA} is not built")
    handle = FmuHandle(INERTIA, "body")
    assert len(list(private_tmp.iterdir())) == 1
    original = FMU2Slave.freeInstance

    def failing(slave: FMU2Slave) -> None:
        original(slave)
        raise RuntimeError("fmi2FreeInstance failed")

    with monkeypatch.context() as patch:
        patch.setattr(FMU2Slave, "freeInstance", failing)
        with pytest.raises(RuntimeError, match="fmi2FreeInstance failed"):
            handle.close()
    assert list(private_tmp.iterdir()) == []
    handle.close()  # nothing left to free: harmless
    with pytest.raises(FmuError, match=r"^body \(Inertia.fmu\): the FMU is closed$"):
        handle.set_values({"J": 2.0})
