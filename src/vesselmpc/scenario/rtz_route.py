"""The own ship's route from an RTZ file: ``[reference] type = "waypoints"`` with
``rtz = "FILE.rtz"`` (IEC 61174; :mod:`vesselmpc.rtz.route`).

Before validation the file is read (relative to the scenario's folder first) and its
waypoints become ``waypoints_deg``; the planned speed (the legs' schedule ``speed``,
else ``speedMax``) becomes ``speed`` unless the scenario gives one; a scenario without
``[origin]`` gets its origin at the route's first waypoint. The legs' cross-track
limits and the file's name are kept on the reference (``xtd_m``, ``rtz``): the summary
compares the run's largest cross-track deviation with them. A scenario that gives
``rtz`` and waypoints too is an error.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from vesselmpc.errors import ConfigError
from vesselmpc.rtz.route import read_rtz


def expand_rtz(data: dict[str, Any], base_dir: Path | None) -> None:
    """Fill ``data["reference"]`` from its ``rtz`` file, in place (see the module)."""
    ref = data.get("reference")
    if not isinstance(ref, dict) or ref.get("rtz") is None:
        return
    name = ref["rtz"]
    if not isinstance(name, str):
        raise ConfigError("reference.rtz", "must be a file name")
    if ref.get("type") != "waypoints":
        raise ConfigError("reference.rtz", "only for type = 'waypoints'")
    for key in ("waypoints", "waypoints_deg"):
        if ref.get(key) is not None:
            raise ConfigError(f"reference.{key}", "the route is given by reference.rtz; "
                              "give it one way")
    path = Path(name)
    if not path.is_absolute() and base_dir is not None and (base_dir / path).is_file():
        path = base_dir / path
    route = read_rtz(path)
    ref["waypoints_deg"] = [[w.lat_deg, w.lon_deg] for w in route.waypoints]
    if ref.get("speed") is None:
        try:
            speed = route.planned_speed()
        except ConfigError as exc:
            raise ConfigError(str(path), f"/route/{exc.field}: {exc.problem}") from None
        if speed is None:
            raise ConfigError("reference.speed", f"{path} gives no planned speed "
                              "(schedule speed or leg speedMax): give reference.speed")
        ref["speed"] = speed
    ref["xtd_m"] = [[w.portside_xtd, w.starboard_xtd] for w in route.waypoints[1:]]
    if data.get("origin") is None:
        first = route.waypoints[0]
        data["origin"] = {"lat_deg": first.lat_deg, "lon_deg": first.lon_deg}
