"""The sweep file format and the points it means: pydantic models, override text, point names.

A sweep runs one base scenario (`base`, relative to the sweep file) many times with `--set`
overrides: `set` applies to every point, then `grid` (a Cartesian product in file order, last key
varying fastest, like nested loops) or `points` (an explicit list) gives each point its own.
Optional: `output_dir` (default results/<name>/), `metrics` to tabulate (default: every float
metric), `columns` (extra table columns read from each point's summary.json by dotted path, e.g.
`ratio: calculated_parameters.act.ratio_nominal`), `x` (the column or swept key the plot puts on its x axis),
`description`. Values are scalars; 5e-4 reads as a float (YAML 1.2), unlike in PyYAML.
"""

from __future__ import annotations

import itertools
import math
import re
from dataclasses import dataclass
from typing import Annotated, Any

import yaml
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, model_validator

from orchestrator.errors import did_you_mean

_NAME = r"^[A-Za-z_][A-Za-z0-9_]*$"
_KEY = re.compile(r"^[A-Za-z_][\w\[\]]*(\.[\w\[\]]+)*$")
_SUMMARY_PATH = r"^[A-Za-z_]\w*(\.[A-Za-z_]\w*)+$"  # a dotted path into a point's summary.json
_UNSAFE = re.compile(r"[^A-Za-z0-9._=+-]")
ID_MAX_CHARS = 120  # point folder names stay well below file-system limits
RESERVED_KEYS = {"output_dir": "the sweep places every point's results; set the sweep's output_dir instead"}

Scalar = bool | int | float | str


def _scalar(value: Any) -> Scalar:
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"{value} is not finite")
    if isinstance(value, str) and ("\n" in value or not value.strip()):
        raise ValueError("a string value must be one non-empty line")
    if not isinstance(value, bool | int | float | str):
        raise ValueError(f"must be a number, true/false or a string, not {type(value).__name__}")
    return value


def _key(value: str) -> str:
    if not _KEY.match(value):
        raise ValueError(f"'{value}' is not a key path like leg.K_h or duration.seconds")
    return value


Key = Annotated[str, AfterValidator(_key)]
Value = Annotated[Any, AfterValidator(_scalar)]


class SweepFile(BaseModel):
    """Top level of a sweep YAML."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str = Field(pattern=_NAME)
    description: str = ""
    base: str = Field(min_length=1)
    fixed: dict[Key, Value] = Field(default_factory=dict, alias="set")
    grid: Annotated[dict[Key, Annotated[list[Value], Field(min_length=1)]], Field(min_length=1)] | None = None
    points: Annotated[list[dict[Key, Value]], Field(min_length=1)] | None = None
    output_dir: str | None = None
    metrics: Annotated[list[Annotated[str, Field(pattern=_NAME)]], Field(min_length=1)] | None = None
    columns: dict[Annotated[str, Field(pattern=_NAME)], Annotated[str, Field(pattern=_SUMMARY_PATH)]] = Field(
        default_factory=dict
    )
    x: str | None = None

    @model_validator(mode="after")
    def _x_known(self) -> SweepFile:
        if self.x is None:
            return self
        keys = list(self.grid or {}) + [k for p in self.points or [] for k in p]
        if self.x not in self.columns and self.x not in keys:
            names = list(self.columns) + list(dict.fromkeys(keys))
            hint = did_you_mean(self.x, names)
            raise ValueError(f"x '{self.x}' is neither a column nor a swept key{hint} (allowed: {', '.join(names)})")
        return self

    @model_validator(mode="after")
    def _grid_or_points(self) -> SweepFile:
        if (self.grid is None) == (self.points is None):
            raise ValueError("give exactly one of grid (a Cartesian product) or points (an explicit list)")
        return self


def allowed_keys() -> list[str]:
    """Top-level keys of a sweep file, as written in YAML."""
    return [f.alias or name for name, f in SweepFile.model_fields.items()]


class SweepLoader(yaml.SafeLoader):
    """Safe YAML that also reads 5e-4 as a float (YAML 1.2), as sweep values naturally are written."""


SweepLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


def value_text(value: Scalar) -> str:
    """The value as `--set` text that the scenario loader reads back as the same value and type."""
    text = yaml.safe_dump(value, default_flow_style=True, width=10**6)
    return text.removesuffix("\n").removesuffix("\n...")


def display_text(value: Scalar) -> str:
    """The value as a table cell or in a folder name: strings bare, other values as in YAML."""
    return value if isinstance(value, str) else value_text(value)


@dataclass(frozen=True)
class SweepPoint:
    """One run of the sweep: its name, the swept values, where each came from in the sweep file."""

    point_id: str
    values: dict[str, Scalar]
    locations: dict[str, tuple[object, ...]]  # swept key -> key path in the sweep file

    def overrides(self) -> list[str]:
        return [f"{k}={value_text(v)}" for k, v in self.values.items()]


def point_id(index: int, width: int, values: dict[str, Scalar]) -> str:
    """Readable, stable folder name: p<index>_<key>=<value>_..., file-system safe, sorted by index."""
    tail = "".join(f"_{k}={display_text(v)}" for k, v in values.items())
    return f"p{index:0{width}d}" + _UNSAFE.sub("-", tail)[:ID_MAX_CHARS]


def expand(spec: SweepFile) -> list[SweepPoint]:
    """Every point of the sweep, in run-table order (grid: file order, last key fastest)."""
    if spec.grid is not None:
        keys = list(spec.grid)
        combos = itertools.product(*(list(enumerate(spec.grid[k])) for k in keys))
        raw = [
            (
                {k: v for k, (_, v) in zip(keys, combo, strict=True)},
                {k: ("grid", k, i) for k, (i, _) in zip(keys, combo, strict=True)},
            )
            for combo in combos
        ]
    else:
        assert spec.points is not None
        raw = [(dict(p), {k: ("points", n, k) for k in p}) for n, p in enumerate(spec.points)]
    width = max(3, len(str(len(raw) - 1)))
    return [SweepPoint(point_id(n, width, values), values, where) for n, (values, where) in enumerate(raw)]


def swept_keys(points: list[SweepPoint]) -> list[str]:
    """Keys that vary, in order of first appearance: the table's value columns."""
    return list(dict.fromkeys(k for p in points for k in p.values))
