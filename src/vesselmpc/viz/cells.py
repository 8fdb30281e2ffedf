"""Text of the report's table cells, for a reader: numbers to 3-4 digits with units,
yes/no, situation labels with times, a first alteration as a sentence. Every value of
a summary may be missing, None or of an older shape; no cell shows raw JSON."""

from __future__ import annotations

import html
from typing import Any

from vesselmpc.viz.values import finite_float

DASH = "–"
"""What a cell shows for a missing value."""

UNITS = {"_m": "m", "_deg": "deg", "_s": "s", "_ms": "ms", "_m_s": "m/s", "_deg_s": "deg/s"}
"""Unit of a summary key by its suffix (the longest suffix that matches wins)."""


def fmt(value: Any) -> str:
    """A number for a table cell (3-4 significant digits), yes/no, or an en dash
    (escaped for HTML)."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    number = finite_float(value)
    if number is None:
        return DASH if value is None or isinstance(value, float) else html.escape(str(value))
    if number != 0.0 and (abs(number) >= 1e5 or abs(number) < 1e-2):
        return f"{number:.3g}"
    return f"{number:.4g}" if abs(number) < 1e4 else f"{number:.0f}"


def _split_unit(key: str) -> tuple[str, str]:
    """``min_clearance_m`` -> ``("min clearance", "m")``; no unit: ``(name, "")``."""
    for suffix, unit in sorted(UNITS.items(), key=lambda kv: -len(kv[0])):
        if key.endswith(suffix):
            return key[: -len(suffix)].replace("_", " "), unit
    return key.replace("_", " "), ""


def heading(key: str) -> str:
    """Column heading of a summary key: ``min_clearance_m`` -> ``min clearance [m]``."""
    name, unit = _split_unit(key)
    return f"{name} [{unit}]" if unit else name


def labels_text(labels: Any) -> str:
    """Situation labels with their times in any of the usual shapes (plain text)."""
    if labels is None:
        return DASH
    if isinstance(labels, str):
        return labels
    if isinstance(labels, dict):
        return ", ".join(f"{k} ({fmt(v)} s)" for k, v in labels.items())
    parts = []
    for item in labels if isinstance(labels, list) else [labels]:
        if isinstance(item, dict):
            time = next((item[k] for k in ("t", "time", "time_s", "t_s", "start") if k in item),
                        None)
            name = next((item[k] for k in ("label", "situation", "name") if k in item), item)
            parts.append(f"{name} from {fmt(time)} s" if time is not None else str(name))
        elif isinstance(item, list | tuple) and len(item) == 2:
            first, second = item
            if finite_float(first) is not None:
                parts.append(f"{second} from {fmt(first)} s")
            else:
                parts.append(f"{first} from {fmt(second)} s")
        else:
            parts.append(str(item))
    return "; ".join(parts) if parts else DASH


def distance_text(metres: float) -> str:
    """A range for a reader: ``850 m``, ``2.1 km``."""
    if abs(metres) >= 1000.0:
        return f"{metres / 1000.0:.1f} km"
    return f"{metres:.0f} m"


ALTERATION_KEYS = ("side", "size_deg", "t_s", "range_m", "tcpa_s")
"""The fields of a first alteration that :func:`alteration_text` puts into its sentence."""


def alteration_text(value: Any) -> str:
    """A first alteration as ``starboard 32° at 412 s, 2.1 km, TCPA 380 s`` (plain
    text); missing or None fields are left out, other fields follow as ``name value``;
    None (no alteration) is ``none``."""
    if value is None:
        return "none"
    if not isinstance(value, dict):
        return plain_text(value)
    side = value.get("side")
    size = finite_float(value.get("size_deg"))
    time = finite_float(value.get("t_s"))
    rng = finite_float(value.get("range_m"))
    tcpa = finite_float(value.get("tcpa_s"))
    turn = " ".join(p for p in (str(side) if side else "", f"{size:.0f}°" if size is not None
                                else "") if p)
    head = " ".join(p for p in (turn, f"at {time:.0f} s" if time is not None else "") if p)
    parts = [p for p in (head, distance_text(rng) if rng is not None else "",
                         f"TCPA {tcpa:.0f} s" if tcpa is not None else "") if p]
    rest = {k: v for k, v in value.items() if k not in ALTERATION_KEYS and v is not None}
    if rest:
        parts.append(plain_text(rest))
    return ", ".join(parts) if parts else DASH


def plain_text(value: Any) -> str:
    """Any summary value as plain text: numbers formatted, a mapping as ``name value
    unit; ...``, a list as its items joined with commas."""
    if isinstance(value, dict):
        items = []
        for key, item in value.items():
            name, unit = _split_unit(str(key))
            text = plain_text(item)
            items.append(f"{name} {text} {unit}" if unit and text != DASH else f"{name} {text}")
        return "; ".join(items) if items else DASH
    if isinstance(value, list | tuple):
        return ", ".join(plain_text(v) for v in value) if value else DASH
    if isinstance(value, str):
        return value
    return html.unescape(fmt(value))


CELL_TEXT = {"first_alteration": alteration_text, "labels": labels_text}
"""Summary keys whose cells get their own wording."""


def cell(key: str, value: Any) -> str:
    """The HTML of a table cell for the summary value ``value`` under ``key``."""
    if key in CELL_TEXT:
        return html.escape(CELL_TEXT[key](value))
    if isinstance(value, dict | list | tuple):
        return html.escape(plain_text(value))
    return fmt(value)
