"""Read scenario files, apply ``--set key.path=value`` overrides, validate.

Errors name the field: ``own_ship.initial.heading_dgs: unknown key``.
"""

from __future__ import annotations

import copy
import tomllib
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from vesselmpc.errors import ConfigError
from vesselmpc.scenario.budget import check_run_size
from vesselmpc.scenario.chart import check_chart
from vesselmpc.scenario.checks import check_scenario_settings
from vesselmpc.scenario.rtz_route import expand_rtz
from vesselmpc.scenario.schema import Scenario
from vesselmpc.validation import read_toml, validate_model


def parse_value(text: str) -> Any:
    """A ``--set`` value: any TOML literal (number, bool, string, array, inline table);
    bare words are strings."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def apply_override(data: dict[str, Any], assignment: str) -> None:
    """Apply one ``key.path=value`` to the raw scenario mapping (in place).

    List elements are addressed by index: ``targets.0.speed=4``. Keys that do not
    exist are created, so the schema reports them if they are unknown.
    """
    if "=" not in assignment:
        raise ConfigError("--set", f"expected key.path=value, got {assignment!r}")
    path_text, value_text = assignment.split("=", 1)
    path = [p for p in path_text.strip().split(".") if p]
    if not path:
        raise ConfigError("--set", f"empty key in {assignment!r}")
    node: Any = data
    for depth, key in enumerate(path[:-1]):
        where = ".".join(path[:depth + 1])
        if isinstance(node, list):
            node = node[_index(key, node, where)]
        elif isinstance(node, dict):
            nxt = node.get(key)
            if nxt is None:
                nxt = node[key] = {}
            elif not isinstance(nxt, (dict, list)):
                raise ConfigError(where, f"is a value ({nxt!r}), not a section")
            node = nxt
        else:
            raise ConfigError(where, "is not a section")
    last = path[-1]
    value = parse_value(value_text.strip())
    if isinstance(node, list):
        node[_index(last, node, path_text)] = value
    else:
        node[last] = value


def _index(key: str, node: list[Any], where: str) -> int:
    try:
        idx = int(key)
    except ValueError:
        raise ConfigError(where, f"{key!r} is not a list index") from None
    if not -len(node) <= idx < len(node):
        raise ConfigError(where, f"index {idx} out of range (list has {len(node)} items)")
    return idx


# Sections whose type is chosen by a "type" key: pydantic puts the tag in the location.
_TAGGED = {"reference", "bias"}


def validate_scenario(data: Mapping[str, Any], source: str = "<scenario>",
                      first: Iterable[str] = ()) -> Scenario:
    """Validate a raw mapping; :class:`ConfigError` names every bad field (those under
    the paths ``first`` first)."""
    scenario = validate_model(Scenario, dict(data), source=source, root="<scenario>",
                              schema="scenario", tagged=_TAGGED, first=tuple(first))
    check_run_size(scenario, source)
    check_scenario_settings(scenario, source)
    return check_chart(scenario, source)


def load_raw(path: str | Path) -> dict[str, Any]:
    """The decoded TOML of a scenario file, before overrides and validation."""
    return read_toml(path)


def validate_with_overrides(data: dict[str, Any], overrides: Iterable[str],
                            source: str) -> Scenario:
    """Apply ``overrides`` (``--set key.path=value``) to ``data`` (in place) and
    validate; an error in a field an override set names the option, not the file:
    ``--set controller.horizn=20: unknown key controller.horizn (...)``."""
    applied: list[tuple[str, str]] = []
    for assignment in overrides:
        try:
            apply_override(data, assignment)
        except ConfigError as exc:
            if exc.field == "--set":
                raise
            raise ConfigError(f"--set {assignment.strip()}",
                              f"{exc.field}: {exc.problem}") from None
        key = ".".join(p for p in assignment.split("=", 1)[0].strip().split(".") if p)
        applied.append((key, assignment.strip()))
    source_path = Path(source)
    expand_rtz(data, source_path.parent if source_path.is_file() else None)
    try:
        return validate_scenario(data, source=source, first=[key for key, _ in applied])
    except ConfigError as exc:
        raise _naming_option(exc, applied, source) from None


def _naming_option(exc: ConfigError, applied: list[tuple[str, str]],
                   source: str) -> ConfigError:
    """``exc`` told as an error of the last override that set its field (or a section
    around it), else ``exc`` itself."""
    field = exc.field
    for key, assignment in reversed(applied):
        if field == key or field.startswith(key + ".") or key.startswith(field + "."):
            problem = exc.problem
            if "; also " not in problem:
                problem = problem.removesuffix(f" (in {source})")
            if field != key:
                return ConfigError(f"--set {assignment}", f"{field}: {problem}")
            if problem.startswith("unknown key"):
                problem = f"unknown key {key}" + problem.removeprefix("unknown key")
            return ConfigError(f"--set {assignment}", problem)
    return exc


def load_scenario(path: str | Path, overrides: Iterable[str] = ()) -> Scenario:
    """Read ``path``, apply ``overrides`` (``key.path=value``) and validate; an error
    in a field an override set names the override (``--set key=value: ...``)."""
    data = copy.deepcopy(load_raw(path))
    return validate_with_overrides(data, overrides, str(path))
