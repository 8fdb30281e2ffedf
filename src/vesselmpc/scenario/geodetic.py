"""Positions given in lat/lon in a scenario file, converted to the NED metres inside.

A scenario with an ``[origin]`` (``lat_deg``, ``lon_deg``: where its NED origin is on
the earth, WGS-84) may give positions geodetically instead of in metres:

- ``own_ship.initial`` and ``reference.initial``: ``lat_deg``, ``lon_deg`` instead of
  ``north``, ``east``;
- ``reference.waypoints_deg`` (``[[lat, lon], ...]``) instead of ``waypoints``;
- ``targets.N``: ``lat_deg``, ``lon_deg`` instead of ``north``, ``east``, and
  ``waypoints_deg`` instead of ``waypoints``.

:func:`resolve_geodetic` fills the metric fields from them with
:class:`vesselmpc.geodesy.LocalFrame` (pymap3d's ``geodetic2ned`` on the tangent plane
at the origin) before the scenario is validated, so everything downstream sees metres.
The geodetic fields stay in the scenario (a saved run shows both); both forms in one
place are accepted only when they agree to :data:`AGREE_M`, so a scenario written back
from a run validates again, and a ``--set own_ship.initial.north=...`` on a lat/lon
scenario is an error rather than silently ignored. Positions farther than
:data:`MAX_RANGE_M` from the origin are errors (the tangent plane is a chart for
encounters, docs/ais.md#geodesy).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from typing import Any

from vesselmpc.errors import ConfigError
from vesselmpc.geodesy import LocalFrame

AGREE_M = 0.01
"""Largest disagreement (m) of a metric and a geodetic position given together."""
MAX_RANGE_M = 50_000.0
"""Farthest position from the origin (m) a scenario may give in lat/lon."""
MAX_LAT_DEG = 85.0


def _number(value: Any, where: str, limit: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value):
        raise ConfigError(where, f"must be a number of degrees, got {value!r}")
    if abs(value) > limit:
        raise ConfigError(where, f"must lie in [-{limit:g}, {limit:g}] deg, got {value!r}")
    return float(value)


def _origin(data: dict[str, Any]) -> LocalFrame | None:
    origin = data.get("origin")
    if origin is None:
        return None
    if not isinstance(origin, dict):
        raise ConfigError("origin", "must be a table with lat_deg and lon_deg")
    for key in ("lat_deg", "lon_deg"):
        if key not in origin:
            raise ConfigError(f"origin.{key}", "required field is missing")
    return LocalFrame(_number(origin["lat_deg"], "origin.lat_deg", MAX_LAT_DEG),
                      _number(origin["lon_deg"], "origin.lon_deg", 180.0))


def _to_ned(frame: LocalFrame | None, lat: Any, lon: Any, where: str) -> tuple[float, float]:
    """``(north, east)`` of ``lat``/``lon`` (deg) at ``where`` (the field path of the
    latitude; the longitude's is its sibling)."""
    if frame is None:
        raise ConfigError(where, "a position in lat/lon needs the scenario's [origin] "
                          "(lat_deg, lon_deg)")
    lat_deg = _number(lat, where, 90.0)
    lon_deg = _number(lon, where.removesuffix("lat_deg") + "lon_deg"
                      if where.endswith("lat_deg") else where, 180.0)
    north, east = frame.to_ned(lat_deg, lon_deg)
    if math.hypot(north, east) > MAX_RANGE_M:
        raise ConfigError(where, f"({lat_deg}, {lon_deg}) lies "
                          f"{math.hypot(north, east) / 1000.0:.1f} km from [origin]; "
                          f"give positions within {MAX_RANGE_M / 1000.0:g} km of it")
    return north, east


def _position(frame: LocalFrame | None, node: Any, where: str) -> None:
    """Fill ``north``/``east`` of the table ``node`` from its ``lat_deg``/``lon_deg``."""
    if not isinstance(node, dict) or (node.get("lat_deg") is None
                                      and node.get("lon_deg") is None):
        return  # (a saved scenario has them as None)
    for key in ("lat_deg", "lon_deg"):
        if node.get(key) is None:
            raise ConfigError(f"{where}.{key}", "required with "
                              f"{'lon_deg' if key == 'lat_deg' else 'lat_deg'} "
                              "(a position in lat/lon needs both)")
    north, east = _to_ned(frame, node["lat_deg"], node["lon_deg"], f"{where}.lat_deg")
    for key, value in (("north", north), ("east", east)):
        given = node.get(key)
        if given is None:
            node[key] = value
        elif not isinstance(given, (int, float)) or abs(given - value) > AGREE_M:
            raise ConfigError(f"{where}.{key}", f"{given!r} m disagrees with lat_deg/"
                              f"lon_deg ({value:.2f} m): give the position one way")


def _waypoints(frame: LocalFrame | None, node: Any, where: str) -> None:
    """Fill ``waypoints`` of the table ``node`` from its ``waypoints_deg``."""
    if not isinstance(node, dict) or node.get("waypoints_deg") is None:
        return
    points = node["waypoints_deg"]
    path = f"{where}.waypoints_deg"
    if not isinstance(points, list):
        raise ConfigError(path, "must be a list of [lat_deg, lon_deg] pairs")
    metric = []
    for i, point in enumerate(points):
        if not isinstance(point, list) or len(point) != 2:
            raise ConfigError(f"{path}.{i}", f"must be a [lat_deg, lon_deg] pair, got "
                              f"{point!r}")
        metric.append(list(_to_ned(frame, point[0], point[1], f"{path}.{i}")))
    given = node.get("waypoints")
    if given is None:
        node["waypoints"] = metric
        return
    agree = isinstance(given, list) and len(given) == len(metric) and all(
        isinstance(g, list) and len(g) == 2
        and all(isinstance(v, (int, float)) for v in g)
        and math.hypot(g[0] - m[0], g[1] - m[1]) <= AGREE_M
        for g, m in zip(given, metric, strict=True))
    if not agree:
        raise ConfigError(f"{where}.waypoints", "disagrees with waypoints_deg: give the "
                          "waypoints one way")


def resolve_geodetic(data: Any) -> Any:
    """The raw scenario mapping ``data`` with the metric positions filled from the
    geodetic ones (a copy; see the module docstring). ConfigError names the field."""
    if not isinstance(data, dict):
        return data
    data = copy.deepcopy(data)
    frame = _origin(data)
    steps: list[tuple[Callable[[LocalFrame | None, Any, str], None], Any, str]] = []
    own = data.get("own_ship")
    if isinstance(own, dict):
        steps.append((_position, own.get("initial"), "own_ship.initial"))
    reference = data.get("reference")
    if isinstance(reference, dict):
        steps += [(_position, reference.get("initial"), "reference.initial"),
                  (_waypoints, reference, "reference")]
    targets = data.get("targets")
    if isinstance(targets, list):
        for i, target in enumerate(targets):
            steps += [(_position, target, f"targets.{i}"),
                      (_waypoints, target, f"targets.{i}")]
    for step, node, where in steps:
        step(frame, node, where)
    return data
