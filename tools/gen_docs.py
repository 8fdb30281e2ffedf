"""Generate docs/scenario-reference.md (from the pydantic schema) and docs/cli.md.

Run ``python tools/gen_docs.py`` after changing the schema or the CLI; a test fails
when the committed files are out of date.
"""

from __future__ import annotations

import argparse
import dataclasses
import inspect
import io
import os
import sys
import types
import typing
from contextlib import redirect_stdout
from pathlib import Path
from typing import Any

from pydantic import BaseModel
from pydantic.fields import FieldInfo
from pydantic_core import PydanticUndefined

from vesselmpc.cli import build_parser
from vesselmpc.scenario import schema

ROOT = Path(__file__).resolve().parents[1]
os.environ["COLUMNS"] = "100"  # argparse wraps help text to the terminal width


def _is_section(annotation: Any) -> bool:
    """A pydantic model or a dataclass used as a section (``models.parameters`` classes)."""
    return isinstance(annotation, type) and (issubclass(annotation, BaseModel)
                                             or dataclasses.is_dataclass(annotation))


def _fields(model: type) -> dict[str, FieldInfo]:
    """The fields of a section as pydantic sees them (bounds from ``Annotated``)."""
    if issubclass(model, BaseModel):
        return dict(model.model_fields)
    hints = typing.get_type_hints(model, include_extras=True)
    return {f.name: FieldInfo.from_annotated_attribute(
        hints[f.name], PydanticUndefined if f.default is dataclasses.MISSING else f.default)
        for f in dataclasses.fields(model)}


def _type_name(annotation: Any) -> str:
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return _type_name(typing.get_args(annotation)[0])
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_type_name(a) for a in typing.get_args(annotation))
    if origin is typing.Literal:
        return " | ".join(repr(a) for a in typing.get_args(annotation))
    if origin in (list, tuple):
        args = typing.get_args(annotation)
        return f"list of {_type_name(args[0])}" if args else "list"
    if origin is dict:
        _key, value = typing.get_args(annotation)
        return f"table of {_type_name(value)}"
    if _is_section(annotation):
        return f"[{annotation.__name__}](#{annotation.__name__.lower()})"
    if annotation is type(None):
        return "none"
    return getattr(annotation, "__name__", str(annotation))


def _models(model: type, seen: dict[str, type]) -> None:
    if model.__name__ in seen:
        return
    seen[model.__name__] = model
    for field in _fields(model).values():
        for sub in _nested(field.annotation):
            _models(sub, seen)


def _nested(annotation: Any) -> list[type]:
    if _is_section(annotation):
        return [annotation]
    out: list[type] = []
    for arg in typing.get_args(annotation):
        out += _nested(arg)
    return out


def _default(field: Any) -> str:
    if field.default is PydanticUndefined and field.default_factory is None:
        return "**required**"
    value = field.default_factory() if field.default_factory is not None else field.default
    if isinstance(value, BaseModel) or (dataclasses.is_dataclass(value)
                                        and not isinstance(value, type)):
        return "(section defaults)"
    return f"`{value!r}`"


def _constraints(field: Any) -> str:
    parts = []
    for meta in field.metadata:
        for name, symbol in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<="),
                             ("min_length", "length >="), ("max_length", "length <=")):
            value = getattr(meta, name, None)
            if value is not None:
                parts.append(f"{symbol} {value}")
    return ", ".join(parts)


def scenario_reference() -> str:
    seen: dict[str, type] = {}
    _models(schema.Scenario, seen)
    lines = ["# Scenario file reference", "",
             "Generated from `vesselmpc.scenario.schema` by `tools/gen_docs.py`; do not edit.", "",
             "A scenario is a TOML file. Unknown keys are errors that name the key; values",
             "are checked (types, ranges) and errors name the field. Lengths in m, speeds in",
             "m/s, forces in N, moments in N·m, times in s; angles only in fields named",
             "`*_deg` (degrees, clockwise from north) and rates in `*_deg_s`. Override any",
             "field from the command line: `vesselmpc run FILE --set key.path=value`",
             "(list elements by index: `--set targets.0.speed=4`).", ""]
    for name, model in seen.items():
        doc = inspect.cleandoc(model.__doc__ or "")
        lines += [f"## {name}", "", doc, "",
                  "| key | type | default | constraints |", "|---|---|---|---|"]
        for key, field in _fields(model).items():
            lines.append(f"| `{key}` | {_type_name(field.annotation)} | {_default(field)} | "
                         f"{_constraints(field)} |")
        lines.append("")
    return "\n".join(lines)


def _help(parser: argparse.ArgumentParser) -> str:
    buf = io.StringIO()
    with redirect_stdout(buf):
        parser.print_help()
    return buf.getvalue()


def cli_reference() -> str:
    parser = build_parser()
    lines = ["# Command-line reference", "",
             "Generated from the argument parsers by `tools/gen_docs.py`; do not edit.", "",
             "```text", _help(parser).rstrip(), "```", ""]
    sub_actions = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    for action in sub_actions:
        for name, sub in action.choices.items():
            lines += [f"## vesselmpc {name}", "", "```text", _help(sub).rstrip(), "```", ""]
    return "\n".join(lines)


OUTPUTS = {"docs/scenario-reference.md": scenario_reference, "docs/cli.md": cli_reference}


def main() -> int:
    check = "--check" in sys.argv
    stale = []
    for rel, make in OUTPUTS.items():
        text = make()
        path = ROOT / rel
        if check:
            if not path.is_file() or path.read_text() != text:
                stale.append(rel)
        else:
            path.write_text(text)
            print(f"wrote {rel}")
    if stale:
        print("out of date (run python tools/gen_docs.py): " + ", ".join(stale))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
