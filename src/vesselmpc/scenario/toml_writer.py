"""A small TOML writer for scenario mappings (tables, arrays of tables, scalars, arrays).

The standard library reads TOML but does not write it; scenario files only need
strings, finite numbers, booleans, nested tables, arrays of scalars or arrays, and
arrays of tables (``[[targets]]``).
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping, Sequence
from typing import Any

from vesselmpc.errors import ConfigError

_BARE = re.compile(r"^[A-Za-z0-9_-]+$")


def _key(key: str) -> str:
    return key if _BARE.match(key) else json.dumps(key)


def _value(value: Any, where: str) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ConfigError(where, f"TOML cannot hold {value!r}")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, Mapping):
        inner = ", ".join(f"{_key(str(k))} = {_value(v, f'{where}.{k}')}"
                          for k, v in value.items() if v is not None)
        return "{ " + inner + " }" if inner else "{}"
    if isinstance(value, Sequence):
        return "[" + ", ".join(_value(v, f"{where}.{i}") for i, v in enumerate(value)) + "]"
    raise ConfigError(where, f"cannot write a {type(value).__name__} to TOML")


def _is_table_array(value: Any) -> bool:
    return (isinstance(value, Sequence) and not isinstance(value, str) and bool(value)
            and all(isinstance(v, Mapping) for v in value))


def _emit(table: Mapping[str, Any], path: list[str], lines: list[str]) -> None:
    scalars = [(k, v) for k, v in table.items()
               if v is not None and not isinstance(v, Mapping) and not _is_table_array(v)]
    for k, v in scalars:
        lines.append(f"{_key(k)} = {_value(v, '.'.join([*path, k]))}")
    for k, v in table.items():
        if isinstance(v, Mapping):
            sub = [*path, k]
            lines.append("")
            lines.append("[" + ".".join(_key(p) for p in sub) + "]")
            _emit(v, sub, lines)
        elif _is_table_array(v):
            sub = [*path, k]
            for item in v:
                lines.append("")
                lines.append("[[" + ".".join(_key(p) for p in sub) + "]]")
                _emit(item, sub, lines)


def dumps(data: Mapping[str, Any], header: Sequence[str] = ()) -> str:
    """TOML text of ``data``; ``header`` lines become leading ``#`` comments.

    ``None`` values are left out (TOML has no null).
    """
    lines = [f"# {line}" if line else "#" for line in header]
    _emit(data, [], lines)
    text = "\n".join(lines).lstrip("\n")
    return text + "\n"
