"""Pydantic validation errors of a scenario told in the user's terms: the path in their YAML (without the
tags pydantic adds for unions) and a problem that names what is allowed and the closest allowed name."""

from __future__ import annotations

import functools
import re
import types
from typing import Annotated, Any, Literal, Union, get_args, get_origin

from pydantic import BaseModel

from orchestrator.errors import did_you_mean


def _models_in(tp: Any, seen: set[type[BaseModel]]) -> None:
    """Every model reachable from a type (through unions, lists, dicts, Annotated and model fields)."""
    tp = _unwrapped(tp)
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        if tp not in seen:
            seen.add(tp)
            for f in tp.model_fields.values():
                _models_in(f.annotation, seen)
        return
    for arg in get_args(tp):
        _models_in(arg, seen)


@functools.cache
def union_tags(model: type[BaseModel]) -> frozenset[str]:
    """Every discriminator value of the format's tagged unions (component kinds, signal types, metric kinds):
    the `kind` / `type` Literal of every model reachable from `model`, so that a new member needs no edit here."""
    seen: set[type[BaseModel]] = set()
    _models_in(model, seen)
    tags: set[str] = set()
    for m in seen:
        for key in ("kind", "type"):
            f = m.model_fields.get(key)
            if f is not None and get_origin(f.annotation) is Literal:
                tags.update(str(v) for v in get_args(f.annotation))
    return frozenset(tags)


_TYPE_TAGS = {"bool", "int", "float", "str", "FromSource", "list", "dict"}


def data_loc(data: Any, loc: tuple[Any, ...], model: type[BaseModel]) -> tuple[Any, ...]:
    """A pydantic error location as a path in the user's data: the tags pydantic inserts for unions
    (the discriminator value after a component or signal, the member type such as 'float') are
    dropped; real keys, indices and a missing key stay."""
    kinds = union_tags(model)
    out: list[Any] = []
    node = data
    tagged: object = None
    for part in loc:
        is_tag = isinstance(node, dict) and part in kinds and part in (node.get("kind"), node.get("type"))
        if is_tag and tagged is not node:
            tagged = node  # the discriminator tag of a tagged union, once per level
            continue
        present = (isinstance(node, dict) and part in node) or (
            isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node)
        )
        if not present and (part in _TYPE_TAGS or str(part).startswith(("function-", "union["))):
            continue  # member of a plain union
        out.append(part)
        node = node[part] if present else None
    return tuple(out)


def _unwrapped(tp: Any) -> Any:
    """A type without its Annotated metadata (constraints, validators, discriminators)."""
    while get_origin(tp) is Annotated:
        tp = get_args(tp)[0]
    return tp


def _union_member(tp: Any, tag: object) -> Any:
    """The member of a union that a pydantic location tag names: a discriminator value ('fmu') or a
    member's type name ('FromSource', 'float'); None when `tag` names none."""
    for member in (_unwrapped(m) for m in get_args(tp)):
        if getattr(member, "__name__", None) == tag:
            return member
        if isinstance(member, type) and issubclass(member, BaseModel):
            for f in member.model_fields.values():
                if get_origin(f.annotation) is Literal and tag in get_args(f.annotation):
                    return member
    return None


def _allowed_keys(loc: tuple[Any, ...], model: type[BaseModel]) -> list[str]:
    """The keys (as written in YAML) of the model holding the unknown key at pydantic location `loc`,
    found by walking the schema from the scenario model, so that every model's list stays in the schema."""
    node: Any = model
    for part in loc[:-1]:
        node = _unwrapped(node)
        origin = get_origin(node)
        if isinstance(node, type) and issubclass(node, BaseModel):
            fields = {f.alias or n: f for n, f in node.model_fields.items()}
            node = fields[part].annotation if part in fields else None
        elif origin is dict:
            node = get_args(node)[1]
        elif origin is list:
            node = get_args(node)[0]
        elif origin in (Union, types.UnionType):
            node = _union_member(node, part)
        else:
            node = None
        if node is None:
            return []
    node = _unwrapped(node)
    if get_origin(node) in (Union, types.UnionType):  # e.g. a parameter value: its one model member
        models = [m for m in map(_unwrapped, get_args(node)) if isinstance(m, type) and issubclass(m, BaseModel)]
        node = models[0] if len(models) == 1 else None
    if isinstance(node, type) and issubclass(node, BaseModel):
        return [f.alias or n for n, f in node.model_fields.items()]
    return []


def schema_problem(err: Any, loc: tuple[Any, ...], model: type[BaseModel]) -> str:
    """One pydantic error as the problem of a one-line message; unknown keys, unknown kinds and values
    outside a fixed set name what is allowed and the closest allowed name."""
    value = err.get("input")
    shown = "" if isinstance(value, dict | list) or value is None else f" (got {value!r})"
    problem: str = err["msg"].removeprefix("Value error, ")
    if err["type"] == "extra_forbidden":
        allowed = _allowed_keys(tuple(err["loc"]), model)
        hint = did_you_mean(str(loc[-1]), allowed) if loc else ""
        return f"unknown key{hint}; allowed: {', '.join(allowed)}" if allowed else "unknown key"
    ctx = err.get("ctx") or {}
    if err["type"] == "union_tag_invalid":
        tags = re.findall(r"'([^']*)'", str(ctx.get("expected_tags", "")))
        key = str(ctx.get("discriminator", "")).strip("'")
        tag = str(ctx.get("tag", ""))
        return f"unknown {key} '{tag}'{did_you_mean(tag, tags)}; allowed: {', '.join(tags)}"
    if err["type"] == "literal_error" and isinstance(value, str):
        problem += did_you_mean(value, re.findall(r"'([^']*)'", str(ctx.get("expected", ""))))
    return problem + shown
