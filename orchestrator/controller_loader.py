"""The controller class a scenario's `class: package.module:Class` names, found without running code
the user did not point at.

A name is checked before anything is imported: it must be dotted Python names, and its module must be a
file of the project's own packages or of a folder the user named (the scenario's folder, `--controllers
DIR`). Project modules import normally. A user module is executed from the very file that was checked,
under a private package name per folder (`_kneecosim_user_<hash>.a.b`), so it can neither shadow nor be
shadowed by an installed package of the same name. Its siblings import either relatively (`from . import
helpers`, at any time) or absolutely (`import helpers`, at module top level): the folder is on sys.path
only while the module executes, and top-level modules loaded from it are then dropped from sys.modules so
that they never stand in for an installed package or another folder's module of the same name.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import inspect
import keyword
import sys
import threading
from collections.abc import Iterator, Sequence
from contextlib import contextmanager, suppress
from pathlib import Path
from types import ModuleType

from kneecosim.component import Controller
from orchestrator import paths
from orchestrator.errors import ScenarioError, did_you_mean

#: The project's top-level packages (pyproject.toml [tool.setuptools]); all live in paths.ROOT.
PROJECT_PACKAGES = ("controllers", "kneecosim", "plants", "orchestrator", "analyses")
_USER_PREFIX = "_kneecosim_user_"
_SYS_PATH_LOCK = threading.RLock()  # sys.path and sys.modules are process-wide


class ControllerRefError(Exception):
    """Why a `class:` value names no usable controller, in one line; the caller adds file, line and field."""


def check_folders(folders: Sequence[Path] | None) -> tuple[Path, ...]:
    """`--controllers` folders made absolute (a sweep's workers may run elsewhere); a missing one is an error."""
    resolved = []
    for folder in folders or ():
        path = Path(folder).expanduser().resolve()
        if not path.is_dir():
            raise ScenarioError("--controllers", str(folder), "is not a folder")
        resolved.append(path)
    return tuple(dict.fromkeys(resolved))


def _module_file(folder: Path, parts: list[str]) -> Path | None:
    """The file of module a.b in folder, in the import system's order: a/b/__init__.py, then a/b.py."""
    stem = folder.joinpath(*parts)
    for candidate in (stem / "__init__.py", stem.parent / f"{parts[-1]}.py"):
        if candidate.is_file():
            return candidate
    return None


def _refused(ref: str, scenario_dir: Path, folders: Sequence[Path]) -> ControllerRefError:
    extra = f" ({', '.join(map(str, folders))})" if folders else ""
    return ControllerRefError(
        f"'{ref}' is not in the project's packages ({', '.join(PROJECT_PACKAGES)}), the scenario's folder "
        f"({scenario_dir}) or a --controllers folder{extra}"
    )


def _project_module(module_name: str) -> ModuleType:
    """Import a module of the project's packages, after making sure the top-level name means the project's
    package and not one of the same name earlier on sys.path (finding a top-level spec runs no code)."""
    top = module_name.split(".")[0]
    spec = importlib.util.find_spec(top)
    expected = paths.ROOT / top / "__init__.py"
    origin = Path(spec.origin).resolve() if spec is not None and spec.origin else None
    if origin != expected:
        raise ControllerRefError(f"'{top}' on sys.path is {origin or 'not a file'}, not the project's package")
    return importlib.import_module(module_name)


def _found_in(folder: Path, name: str, module: ModuleType) -> bool:
    """Whether the sys.path entry `folder` is where module `name` was found: its file is folder/<top>.py or
    lies under folder/<top>/ (an installed package that merely lives somewhere below folder does not count)."""
    top = name.partition(".")[0]
    spec = getattr(module, "__spec__", None)
    places = [getattr(module, "__file__", None), *(getattr(spec, "submodule_search_locations", None) or [])]
    for place in places:
        if place is not None and Path(place).is_relative_to(folder):
            parts = Path(place).relative_to(folder).parts
            if parts and parts[0].partition(".")[0] == top:
                return True
    return False


@contextmanager
def _on_sys_path(folder: Path) -> Iterator[None]:
    """The folder first on sys.path for the duration; then the modules found there are dropped from
    sys.modules (the project's packages, and everything when the folder already was on sys.path, stay)."""
    with _SYS_PATH_LOCK:
        before = set(sys.modules)
        already = folder in {Path(p).resolve() for p in sys.path if p}
        sys.path.insert(0, str(folder))
        try:
            yield
        finally:
            with suppress(ValueError):  # the module may have edited sys.path itself
                sys.path.remove(str(folder))
            for name in set(sys.modules) - before:
                keep = already or name.startswith(_USER_PREFIX) or name.partition(".")[0] in PROJECT_PACKAGES
                if not keep and _found_in(folder, name, sys.modules[name]):
                    del sys.modules[name]


def _user_module(folder: Path, parts: list[str], file: Path) -> ModuleType:
    """Execute the checked file as `<private package of folder>.a.b` (once per process, like any import)."""
    root = _USER_PREFIX + hashlib.sha256(str(folder).encode()).hexdigest()[:16]
    name = ".".join([root, *parts])
    if name in sys.modules:
        return sys.modules[name]
    if root not in sys.modules:
        package = importlib.util.module_from_spec(importlib.util.spec_from_loader(root, None, is_package=True))
        package.__path__ = [str(folder)]
        sys.modules[root] = package
    is_package = file.name == "__init__.py"
    spec = importlib.util.spec_from_file_location(
        name, file, submodule_search_locations=[str(file.parent)] if is_package else None
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    with _on_sys_path(folder):
        if len(parts) > 1:
            importlib.import_module(".".join([root, *parts[:-1]]))  # a/__init__.py runs first, as in any import
        sys.modules[name] = module
        try:
            spec.loader.exec_module(module)
        except BaseException:
            del sys.modules[name]
            raise
    return module


def import_module_ref(ref: str, module_name: str, scenario_dir: Path, folders: Sequence[Path]) -> ModuleType:
    """The module a `module:name` reference names, looked up as a scenario's `class:` is (the project's
    packages, the scenario's folder, the --controllers folders, nothing else); ControllerRefError naming `ref`."""
    parts = module_name.split(".")
    try:
        if parts[0] in PROJECT_PACKAGES and _module_file(paths.ROOT, parts) is not None:
            return _project_module(module_name)
        for folder in dict.fromkeys([scenario_dir, *folders]):
            file = _module_file(folder, parts)
            if file is not None:
                return _user_module(folder, parts, file)
    except SyntaxError as exc:
        raise ControllerRefError(f"'{ref}': {exc.filename}:{exc.lineno}: invalid Python ({exc.msg})") from None
    except ImportError as exc:
        raise ControllerRefError(f"'{ref}' cannot be imported ({exc.__class__.__name__}: {exc})") from None
    raise _refused(ref, scenario_dir, folders)


def _usable(value: object) -> bool:
    return isinstance(value, type) and issubclass(value, Controller) and not inspect.isabstract(value)


def resolve_class(ref: str, scenario_dir: Path, folders: Sequence[Path] = ()) -> type[Controller]:
    """The concrete Controller subclass `ref` ('package.module:Class') names, looked up in the project's
    packages, then scenario_dir, then folders; raises ControllerRefError before importing a module that is
    in none of them."""
    module_name, _, class_name = ref.partition(":")
    names = [*module_name.split("."), class_name]
    if not all(n.isidentifier() and not keyword.iskeyword(n) for n in names):
        raise ControllerRefError(f"'{ref}' must read package.module:Class, Python names separated by dots")
    scenario_dir = Path(scenario_dir).resolve()
    folders = [Path(f).resolve() for f in folders]
    module = import_module_ref(ref, module_name, scenario_dir, folders)
    shown = f"'{module_name}'" + (f" ({module.__file__})" if module.__name__.startswith(_USER_PREFIX) else "")
    missing = object()
    cls = getattr(module, class_name, missing)
    if cls is missing:
        candidates = sorted(n for n, v in vars(module).items() if _usable(v))
        hint = did_you_mean(class_name, candidates)
        raise ControllerRefError(
            f"module {shown} has no class '{class_name}'{hint}; its controllers: {', '.join(candidates) or 'none'}"
        )
    if not isinstance(cls, type):
        raise ControllerRefError(f"'{ref}' is not a class (it is a {type(cls).__name__})")
    if not issubclass(cls, Controller):
        raise ControllerRefError(f"'{ref}' is a class but not a kneecosim.component.Controller")
    if inspect.isabstract(cls):
        todo = ", ".join(sorted(getattr(cls, "__abstractmethods__", ())))
        raise ControllerRefError(f"'{ref}' is abstract: it does not implement {todo}")
    return cls
