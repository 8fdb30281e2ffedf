"""Where the shipped data lives (scenario files, campaigns)."""

from __future__ import annotations

import os
from pathlib import Path

from vesselmpc.errors import ConfigError

_REPO_ROOT = Path(__file__).resolve().parents[2]


def scenario_dir() -> Path:
    """The shipped scenarios: ``$VESSELMPC_SCENARIOS`` or ``scenarios/`` of the checkout."""
    env = os.environ.get("VESSELMPC_SCENARIOS")
    return Path(env) if env else _REPO_ROOT / "scenarios"


def campaign_dir() -> Path:
    """The shipped campaign specifications (``campaigns/`` of the checkout)."""
    return _REPO_ROOT / "campaigns"


def resolve_scenario(name_or_path: str) -> Path:
    """A scenario file: an existing path, or the name of a shipped scenario."""
    path = Path(name_or_path)
    if path.is_file():
        return path
    if path.is_dir():
        raise ConfigError(name_or_path, "is a directory, not a scenario file (give a .toml "
                          "file or the name of a shipped scenario)")
    shipped = scenario_dir() / (name_or_path if name_or_path.endswith(".toml")
                                else f"{name_or_path}.toml")
    if shipped.is_file():
        return shipped
    raise FileNotFoundError(f"no scenario file {name_or_path!r} (not a path, and not in "
                            f"{scenario_dir()}); `vesselmpc list` shows the shipped ones")


def chart_dir() -> Path:
    """The shipped charts, inside the package: ``vesselmpc/data/charts`` (GeoJSON), and
    S-57 cells in ``enc/NAME/NAME.000`` below it."""
    return Path(__file__).resolve().parent / "data" / "charts"


def resolve_chart(name_or_path: str, base_dir: Path | None = None) -> Path:
    """A chart file: a path (relative to ``base_dir``, e.g. the scenario's folder), or
    the name of a shipped chart (``fjord_approach``, or the cell ``US4MD81M``)."""
    path = Path(name_or_path)
    candidates = [path] if path.is_absolute() or base_dir is None else [base_dir / path, path]
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    shipped = chart_dir() / (name_or_path if name_or_path.endswith(".geojson")
                             else f"{name_or_path}.geojson")
    if shipped.is_file():
        return shipped
    stem = name_or_path.removesuffix(".000")
    cell = chart_dir() / "enc" / stem / f"{stem}.000"
    if cell.is_file():
        return cell
    names = ", ".join(sorted([p.stem for p in chart_dir().glob("*.geojson")]
                             + [p.stem for p in chart_dir().glob("enc/*/*.000")])) or "none"
    raise FileNotFoundError(f"no chart file {name_or_path!r} (not a path, and not a shipped "
                            f"chart: {names})")
