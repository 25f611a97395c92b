"""`kneecosim list` and `kneecosim describe`: everything a new user looks for is shown, computed here on its own
(from the sources, the schema and the FMU's XML) and checked against the printed text."""

from __future__ import annotations

import ast
import re
import shutil
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest

from controllers.prosthesis.pid import KneePid
from orchestrator import paths
from orchestrator.catalog import scenario_unions, union_members
from orchestrator.cli import main

_VARIABLE_TYPES = ("Real", "Integer", "Boolean", "Enumeration", "String")


def _flat(text: str) -> str:
    """Text with every run of whitespace made one space, so wrapped lines compare as one."""
    return " ".join(text.split())


def _controller_refs_from_source() -> set[str]:
    """`module:Class` of every class under controllers/ that derives from Controller, read with ast."""
    bases: dict[str, tuple[str, set[str], bool]] = {}  # class -> (module, base names, declares abstract)
    for path in sorted((paths.ROOT / "controllers").rglob("*.py")):
        module = ".".join(path.relative_to(paths.ROOT).with_suffix("").parts)
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ClassDef):
                names = {b.id if isinstance(b, ast.Name) else ast.unparse(b).rsplit(".", 1)[-1] for b in node.bases}
                abstract = "abstractmethod" in ast.unparse(node)
                bases[node.name] = (module, names, abstract)
    controllers = {"Controller"}
    while True:
        more = {c for c, (_, names, _) in bases.items() if names & controllers} - controllers
        if not more:
            break
        controllers |= more
    return {f"{bases[c][0]}:{c}" for c in controllers - {"Controller"} if not bases[c][2]}


def _tags(union: object) -> list[str]:
    return [tag for tag, _ in union_members(union)]


def _xml_variables(fmu: Path) -> list[tuple[str, str, str, ET.Element]]:
    """(name, causality, type, type element) of every ScalarVariable of an FMU's modelDescription.xml."""
    with zipfile.ZipFile(fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    out = []
    for sv in root.iter("ScalarVariable"):
        elem = next(e for e in sv if e.tag in _VARIABLE_TYPES)
        out.append((sv.get("name", ""), sv.get("causality", "local"), elem.tag, elem))
    return out


def _row(out: str, name: str) -> str:
    """The table row of a variable: the line that starts with its name after the indent."""
    rows = [line for line in out.splitlines() if re.match(rf"^  {re.escape(name)}(\s|$)", line)]
    assert len(rows) == 1, f"{name}: {len(rows)} rows"
    return rows[0]


def _range(row: str) -> tuple[float, float]:
    """(min, max) of the '[lo, hi]' range printed in a row; '(-inf' and 'inf)' stand for open ends."""
    found = re.search(r"(\[\S+|\(-inf), (\S+\]|inf\))", row)
    assert found, row
    return float(found.group(1).lstrip("[(")), float(found.group(2).rstrip("])"))


def test_list_shows_every_model_controller_and_kind(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    models = sorted(p.parent.name for p in (paths.ROOT / "fmus").glob("*/variables.yaml"))
    assert models and all(re.search(rf"^  {m}\s", out, re.MULTILINE) for m in models)
    refs = _controller_refs_from_source()
    assert "controllers.prosthesis.pid:KneePid" in refs
    missing = [r for r in refs if not re.search(rf"^  {re.escape(r)}(\s|$)", out, re.MULTILINE)]
    assert not missing
    assert "controllers.excitation:PlantInputInjection" in out
    unions = scenario_unions()
    for union in unions.values():
        for tag in _tags(union):
            assert re.search(rf"^  {tag}\s", out, re.MULTILINE), tag
    metric_docs = [model.__doc__ for _, model in union_members(unions["metrics"])]
    assert len(metric_docs) >= 3  # the gait studies' rmse, gait_phase_rmse and saturation at least
    for doc in metric_docs:  # the summary starts with the docstring's first words
        assert _flat(doc)[:40] in _flat(out)
    assert max(len(line) for line in out.splitlines()) <= 100


def test_list_names_models_that_are_not_built(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    shutil.copy(paths.fmu_path("Leg"), tmp_path / "Leg.fmu")
    monkeypatch.setattr(paths, "FMU_DIST", tmp_path)
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    others = [m for m in paths.fmu_names() if m != "Leg"]
    assert "not built yet" not in _row(out, "Leg")
    assert all("not built yet" in _row(out, m) for m in others)
    assert main(["describe", others[0]]) == 2
    assert "not built yet" in capsys.readouterr().err


def test_describe_leg_shows_every_variable_of_the_xml(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["describe", "Leg"]) == 0
    out = capsys.readouterr().out
    flat = _flat(out)
    variables = _xml_variables(paths.fmu_path("Leg"))
    shown = [v for v in variables if v[1] in ("input", "output", "parameter", "calculatedParameter")]
    assert {v[1] for v in shown} >= {"input", "output", "parameter"}
    for name, causality, vtype, elem in shown:
        row = _row(out, name)
        unit = (elem.get("unit") or "1") if vtype == "Real" else vtype
        assert unit in row.split(), (name, unit, row)
        if causality == "parameter":
            assert row.split()[1] == elem.get("start"), (name, row)
            if elem.get("min") is not None or elem.get("max") is not None:
                assert _range(row) == (float(elem.get("min", "-inf")), float(elem.get("max", "inf"))), (name, row)
    for name, causality, _, _ in shown:  # every parameter's source, as fmugen put it into the description
        if causality == "parameter" and name != "solver.h_max":
            with zipfile.ZipFile(paths.fmu_path("Leg")) as z:
                text = z.read("modelDescription.xml").decode()
            description = re.search(rf'name="{re.escape(name)}"[^>]*description="([^"]*)"', text)
            assert description and ". Source: " in description.group(1)
            source = description.group(1).split(". Source: ", 1)[1].replace("&quot;", '"').replace("&amp;", "&")
            assert _flat(f"source: {source}") in flat, name
    lines = out.splitlines()
    # connector groups read together: thigh.* then ref.* among the inputs, knee.* among the outputs
    inputs = [line.split()[0] for line in lines if line.startswith("  thigh.") or line.startswith("  ref.")]
    assert inputs == [v[0] for v in variables if v[0].startswith(("thigh.", "ref."))]
    assert max(len(line) for line in lines) <= 100


def test_describe_foreign_fmu_says_source_not_recorded(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    foreign = tmp_path / "Other.fmu"
    with zipfile.ZipFile(paths.fmu_path("Leg")) as src, zipfile.ZipFile(foreign, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                data = re.sub(rb"\. Source: [^\"]*", b"", data)
            dst.writestr(item, data)
    assert main(["describe", str(foreign)]) == 0
    out = capsys.readouterr().out
    assert "Leg.fmu" not in out.splitlines()[0] and str(foreign) in out
    assert "source: not recorded" in out and "Winter" not in out


def test_describe_controller_shows_every_port_and_parameter(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["describe", "controllers.prosthesis.pid:KneePid"]) == 0
    out = capsys.readouterr().out
    flat = _flat(out)
    assert "class: controllers.prosthesis.pid:KneePid" in out
    for port in (*KneePid.inputs, *KneePid.outputs):
        row = _row(out, port.name)
        assert port.unit in row.split() and _flat(port.description) in _flat(row)
    for key, spec in KneePid.parameters.items():
        row = _row(out, key).split()
        if spec.default is None:  # a required parameter: a scenario must give it
            assert row[1] == "required" and row[2] == spec.unit
        else:
            assert float(row[1]) == spec.default and row[2] == spec.unit
        assert _range(" ".join(row)) == (spec.min, spec.max)
        assert _flat(f"{spec.description}; source: {spec.source}") in flat
    assert main(["describe", "KneePid"]) == 0  # a unique class name is enough
    assert capsys.readouterr().out == out


def test_typo_gives_one_line_with_close_matches(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["describe", "Lge"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.splitlines()
    assert len(lines) == 1 and "Traceback" not in captured.err
    assert lines[0].startswith("error: describe: unknown 'Lge' (did you mean Leg?); allowed: ")
    assert "KneePid" in lines[0] and "Actuator" in lines[0]
    assert main(["describe", "controllers.prosthesis.pid:KneePdi"]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "(did you mean KneePid?)" in err
    # describe resolves a controller as a scenario does: a module outside the project is never imported.
    assert main(["describe", "this:x"]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and len(captured.err.splitlines()) == 1 and "project's packages" in captured.err


def test_describe_marks_the_inputs_a_scenario_must_connect(capsys: pytest.CaptureFixture[str]) -> None:
    """Required inputs (the spec's `required: true`, read back from the XML annotation) carry a '*'; the
    others, which keep their start values, do not."""
    from plants.fmu_archive import fmu_inputs

    for model in ("Leg", "Sensors"):
        assert main(["describe", model]) == 0
        out = capsys.readouterr().out
        marks = fmu_inputs(paths.fmu_path(model))
        assert any(marks.values()) and not all(marks.values())
        for name, required in marks.items():
            starred = re.search(rf"^  {re.escape(name)} \*  ", out, re.MULTILINE) is not None
            assert starred == required, (model, name)
