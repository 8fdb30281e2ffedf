"""Reading and validating user files: TOML decoding and pydantic errors as :class:`ConfigError`.

The scenario, campaign and traffic-situation readers share these two steps, so a
bad file reads the same way whichever reader found it: ``field.path: problem (in
file)``.
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
import re
import tomllib
import types
from collections.abc import Collection, Mapping
from pathlib import Path
from typing import Annotated, Any, ClassVar, TypeVar, Union, get_args, get_origin, get_type_hints

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError

from vesselmpc.conventions import KNOT
from vesselmpc.errors import ConfigError

ModelT = TypeVar("ModelT", bound=BaseModel)

Finite = Annotated[float, Field(allow_inf_nan=False)]
"""A finite float (NaN and infinities are errors)."""
NonNegative = Annotated[float, Field(ge=0.0, allow_inf_nan=False)]
Positive = Annotated[float, Field(gt=0.0, allow_inf_nan=False)]

_UNKNOWN_KEY = ("extra_forbidden", "unexpected_keyword_argument")


class Strict(BaseModel):
    """Base of every settings section (scenario, campaign, and runtime settings such as
    :class:`vesselmpc.control.ocp.Horizon`): frozen, unknown keys are errors.

    Read from a file (:func:`validate_model`), a bad value is a :class:`ConfigError`
    naming the field path; built in code, pydantic's ``ValidationError`` names it.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)


class Section:
    """Base of a runtime dataclass that is also a scenario section.

    ``class Name(Section, path="collision.robust")`` under ``@dataclass``: reading a
    file, pydantic applies the field annotations (``Positive``, ...) and refuses unknown
    keys; built in code, ``__post_init__`` applies the same annotations
    (:func:`check_fields`), naming ``path.field``. A subclass with further checks calls
    ``super().__post_init__()`` first.
    """

    __pydantic_config__ = ConfigDict(extra="forbid")
    section_path: ClassVar[str] = ""

    def __init_subclass__(cls, path: str = "", **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        cls.section_path = path

    def __post_init__(self) -> None:
        check_fields(self, self.section_path)


def check_fields(obj: Any, where: str, names: Collection[str] | None = None) -> None:
    """Apply the bounds in a dataclass's field annotations (``Positive``, ``NonNegative``,
    ...) to an instance built in code; :class:`ConfigError` naming ``where.field``.

    A dataclass that is also a scenario section gets the same bounds from pydantic when
    a file is read, so each bound has one definition, its annotation. ``names``: the
    fields to check (default: all).
    """
    for f in dataclasses.fields(obj):
        if names is not None and f.name not in names:
            continue
        value = getattr(obj, f.name)
        try:
            _field_adapter(obj.__class__, f.name).validate_python(value)
        except ValidationError as exc:
            problem = str(exc.errors()[0]["msg"])
            raise ConfigError(f"{where}.{f.name}", f"{problem}, got {value!r}") from None


@functools.cache
def _field_adapter(cls: type, name: str) -> TypeAdapter[Any]:
    return TypeAdapter(get_type_hints(cls, include_extras=True)[name])


MAX_FILE_BYTES = 16 * 1024 * 1024
"""Larger input files are refused (a scenario or campaign is a few kB)."""


def read_text_file(path: str | Path) -> str:
    """The text of a UTF-8 file (a leading BOM is dropped); :class:`ConfigError` naming
    the file when it is a directory, unreadable, too large or not UTF-8 text."""
    file = Path(path)
    if file.is_dir():
        raise ConfigError(str(file), "is a directory, not a file")
    try:
        size = file.stat().st_size
        if size > MAX_FILE_BYTES:
            raise ConfigError(str(file), f"is {size} bytes, more than the {MAX_FILE_BYTES} "
                              "bytes an input file may have")
        raw = file.read_bytes()
    except FileNotFoundError:
        raise
    except OSError as exc:
        raise ConfigError(str(file), f"cannot be read ({exc.strerror or exc})") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ConfigError(str(file), f"is not UTF-8 text (undecodable byte at offset "
                          f"{exc.start}); is it the right file?") from None
    if "\x00" in text:
        raise ConfigError(str(file), "is not a text file (it contains NUL bytes)")
    return text


def read_toml(path: str | Path) -> dict[str, Any]:
    """Decode a TOML file; a syntax error is a :class:`ConfigError` naming the file."""
    file = Path(path)
    text = read_text_file(file)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(str(file), f"not valid TOML: {exc}") from None


def validate_model(model: type[ModelT], data: Any, *, source: str, root: str, schema: str,
                   tagged: Collection[str] = (), first: Collection[str] = ()) -> ModelT:
    """``model.model_validate(data)``, with every error reported as one :class:`ConfigError`.

    Args:
        model: the pydantic model to validate against.
        data: the decoded document.
        source: where ``data`` came from (a file name), appended to the message.
        root: the field named when an error has no location, e.g. ``"<scenario>"``.
        schema: the schema's name in "unknown key" messages, e.g. ``"scenario"``.
        tagged: sections whose type is chosen by a ``type`` key; pydantic puts the
            tag into the location, which a user never wrote, so it is dropped.
        first: field paths (e.g. of ``--set`` options) whose errors are reported first.
    """
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        reports = [_report(model, item, root, schema, tagged) for item in exc.errors()]
    reports.sort(key=lambda report: not any(
        report[0] == path or report[0].startswith(path + ".") for path in first))
    field, problem = reports[0]
    if len(reports) > 1:
        problem += "; also " + "; ".join(f"{f}: {p}" for f, p in reports[1:])
    raise ConfigError(field, f"{problem} (in {source})")


def _report(model: type[BaseModel], item: Mapping[str, Any], root: str, schema: str,
            tagged: Collection[str]) -> tuple[str, str]:
    cause = (item.get("ctx") or {}).get("error")
    field = _location(item["loc"], tagged) or root
    if isinstance(cause, ConfigError):
        # A runtime object used as a section names its fields from its own name
        # (``limits.tau_u_min``): put the path of the section in front.
        parent, _, section = field.rpartition(".")
        if parent and cause.field.split(".")[0] == section:
            return f"{parent}.{cause.field}", cause.problem
        return cause.field, cause.problem
    if item["type"] in _UNKNOWN_KEY:
        hint = _did_you_mean(model, item["loc"], item.get("input"))
        return field, f"unknown key (not part of the {schema} schema{hint})"
    if item["type"] == "missing":
        return field, "required field is missing"
    if item["type"] == "float_parsing" and isinstance(item.get("input"), str):
        return field, _not_a_number(field, item["input"])
    text = str(item["msg"]).removeprefix("Value error, ")
    named = _NAMED.match(text)
    if named and field == root:  # a check across sections names its field first
        return named.group(1), named.group(2)  # "own_ship.vessel: ..."
    given = item.get("input")
    if named and isinstance(given, Mapping) and named.group(1).split(".")[0] in given:
        # a section's check names one of its fields: "targets.0" + "planner: ..."
        return f"{field}.{named.group(1)}", named.group(2)
    return field, text


_NAMED = re.compile(r"^([A-Za-z_]\w*(?:\.\w+)*): (.+)$", re.DOTALL)


_KNOTS = re.compile(r"^\s*([-+]?\d+(?:\.\d*)?|[-+]?\.\d+)\s*(?:kn|kt|kts|knots?)\s*$",
                    re.IGNORECASE)


def _unit(name: str) -> str:
    """The unit of a field, from its name: ``*_deg`` deg, ``*_deg_s`` deg/s, speeds m/s."""
    if name.endswith("_deg_s"):
        return "deg/s"
    if name.endswith("_deg"):
        return "deg"
    if "speed" in name or name in ("surge", "sway"):
        return "m/s"
    return ""


def _not_a_number(field: str, text: str) -> str:
    """The problem of a number given as text (``"8 kn"``): the unit the field takes."""
    unit = _unit(field.rsplit(".", 1)[-1])
    problem = f"{text!r} is not a number: give the number alone"
    if not unit:
        return problem + " (SI units; angles in deg in the *_deg fields)"
    problem += f", in {unit}"
    knots = _KNOTS.match(text)
    if knots and unit == "m/s":
        value = float(knots.group(1))
        problem += f" ({value:g} kn is {value * KNOT:.3g} m/s)"
    return problem


def _did_you_mean(model: type[BaseModel], loc: tuple[int | str, ...], value: Any) -> str:
    """``"; did you mean horizon?"`` for an unknown key, from the names (and aliases) of
    the section it is in; ``"; did you mean heading_deg = 270? ..."`` when the key is an
    angle whose field is in degrees; ``""`` without a close name."""
    key = str(loc[-1])
    names = _field_names(_section_at(model, loc[:-1]))
    for suffix in ("_deg", "_deg_s"):
        if key + suffix in names:
            shown = f" = {value!r}" if isinstance(value, (int, float)) else ""
            units = "angles are in degrees" if suffix == "_deg" else "rates are in deg/s"
            return f"; did you mean {key}{suffix}{shown}? {units} here"
    close = difflib.get_close_matches(key, names, n=2)
    if not close:
        return ""
    return "; did you mean " + " or ".join(close) + "?"


def _section_at(model: Any, loc: tuple[int | str, ...]) -> Any:
    """The type of the section at ``loc`` in ``model`` (None when it cannot be followed)."""
    current: Any = model
    for part in loc:
        if isinstance(part, str) and part.startswith("function-"):
            continue
        current = _child(current, part)
        if current is None:
            return None
    return _strip(current, None)[0]


def _strip(tp: Any, part: int | str | None) -> tuple[Any, bool]:
    """``tp`` without ``Annotated`` and ``None``; a union's member named or tagged by
    ``part`` (then True: ``part`` is used up)."""
    while True:
        origin = get_origin(tp)
        if origin is Annotated:
            tp = get_args(tp)[0]
            continue
        if origin is Union or origin is types.UnionType:
            members = [a for a in get_args(tp) if a is not type(None)]
            if len(members) == 1:
                tp = members[0]
                continue
            for member in members:
                if part is not None and part in (getattr(member, "__name__", None),
                                                 _tag(member)):
                    return member, True
            sections = [m for m in members if _field_names(_strip(m, None)[0])]
            return (sections[0] if sections else tp), False
        return tp, False


def _tag(member: Any) -> Any:
    fields = getattr(member, "model_fields", {})
    tag = fields.get("type")
    args = get_args(tag.annotation) if tag is not None else ()
    return args[0] if len(args) == 1 else None


def _child(tp: Any, part: int | str) -> Any:
    tp, used = _strip(tp, part)
    if used:
        return tp
    origin = get_origin(tp)
    if origin in (list, tuple):
        args = [a for a in get_args(tp) if a is not Ellipsis]
        return args[0] if args else None
    if origin is dict:
        return get_args(tp)[1]
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        for name, info in tp.model_fields.items():
            if part in (name, info.alias):
                return info.annotation
        return None
    if dataclasses.is_dataclass(tp) and isinstance(tp, type):
        return get_type_hints(tp, include_extras=True).get(str(part))
    return None


def _field_names(tp: Any) -> list[str]:
    """The keys a section takes: field names and their aliases."""
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        names = list(tp.model_fields)
        names += [i.alias for i in tp.model_fields.values() if i.alias]
        return names
    if dataclasses.is_dataclass(tp) and isinstance(tp, type):
        return [f.name for f in dataclasses.fields(tp)]
    return []


def _location(loc: tuple[int | str, ...], tagged: Collection[str]) -> str:
    parts: list[str] = []
    skip_next = False
    for i, part in enumerate(loc):
        if skip_next:
            skip_next = False
            continue
        text = str(part)
        if text.startswith("function-"):
            continue
        parts.append(text)
        if text in tagged and i + 1 < len(loc) and isinstance(loc[i + 1], str):
            skip_next = True
    return ".".join(parts)
