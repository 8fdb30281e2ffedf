"""Charts as GeoJSON files (RFC 7946) and back.

A chart file is a ``FeatureCollection`` of ``Polygon`` / ``MultiPolygon`` features with
properties ``name`` (unique), ``kind`` (``land``, ``island``, ``shoal``, ``pier``, or
``extent`` for the one polygon that outlines the area the chart covers), ``depth_m``
(shoals only: charted depth, m) and an optional free-text ``description``. Coordinates
are ``[lon, lat]`` degrees (WGS-84) as RFC 7946 says, converted around the scenario's
origin. A foreign member ``"vesselmpc"`` may give ``"origin": {"lat_deg", "lon_deg"}``
(used when the scenario gives none) and ``"frame": "ned"`` for a chart drawn in local
metres, whose coordinates are then ``[north, east]`` m.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from shapely.geometry import MultiPolygon, Polygon
from shapely.ops import unary_union

from vesselmpc.charts.chart import Chart
from vesselmpc.charts.obstacle import Obstacle, ObstacleKind, RingTransform, make_polygon
from vesselmpc.errors import ConfigError
from vesselmpc.geodesy import LocalFrame

EXTENT_KIND = "extent"
_PROPERTIES = frozenset({"name", "kind", "depth_m", "description"})
_KINDS = ", ".join([*(k.value for k in ObstacleKind), EXTENT_KIND])


def read_geojson(path: str | Path, origin: LocalFrame | None = None) -> Chart:
    """The chart in a GeoJSON file, in the NED frame at ``origin``.

    Args:
        path: the file.
        origin: the frame's origin; ``None`` takes the file's own ``vesselmpc.origin``.

    Raises:
        ConfigError: unreadable JSON, a document that is not a chart, or an invalid
            feature, naming the file and the feature (index and name).
    """
    file = Path(path)
    try:
        document = json.loads(file.read_text())
    except OSError as exc:
        raise ConfigError(str(file), f"cannot read the chart: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(str(file), f"not a GeoJSON file: not UTF-8 text (byte "
                          f"0x{exc.object[exc.start]:02x} at offset {exc.start}); a chart "
                          "is GeoJSON or an S-57 base cell (.000)") from None
    except json.JSONDecodeError as exc:
        raise ConfigError(str(file), f"not valid JSON: {exc}") from None
    return chart_from_geojson(document, source=str(file), origin=origin)


def chart_from_geojson(document: Any, *, source: str,
                       origin: LocalFrame | None = None) -> Chart:
    """The chart in a decoded GeoJSON document (see :func:`read_geojson`)."""
    if not isinstance(document, Mapping) or document.get("type") != "FeatureCollection":
        raise ConfigError("type", f"a chart is a GeoJSON FeatureCollection (in {source})")
    to_ned = _transform(document, source, origin)
    features = document.get("features")
    if not isinstance(features, list):
        raise ConfigError("features", f"must be a list of features (in {source})")
    obstacles: list[Obstacle] = []
    extents: list[Polygon] = []
    names: dict[str, int] = {}
    for index, feature in enumerate(features):
        where = f"features.{index}"
        name, kind, depth = _properties(feature, where, source)
        if name in names:
            raise ConfigError(f"{where}.properties.name", f"{name!r} is also the name of "
                              f"features.{names[name]}; names must be unique (in {source})")
        names[name] = index
        polygons = _polygons(feature, f"{where}.geometry", f"feature {name!r}", source, to_ned)
        if kind == EXTENT_KIND:
            extents.extend(polygons)
            continue
        obstacle_kind = ObstacleKind(kind)
        for part, polygon in enumerate(polygons, start=1):
            label = name if len(polygons) == 1 else f"{name} (part {part})"
            obstacles.append(Obstacle(label, obstacle_kind, polygon, depth))
    extent = unary_union(extents) if extents else None
    return Chart(tuple(obstacles), extent, name=Path(source).name)


def _transform(document: Mapping[str, Any], source: str,
               origin: LocalFrame | None) -> RingTransform | None:
    meta = document.get("vesselmpc", {})
    if not isinstance(meta, Mapping):
        raise ConfigError("vesselmpc", f"must be an object (in {source})")
    unknown = set(meta) - {"frame", "origin"}
    if unknown:
        raise ConfigError(f"vesselmpc.{sorted(unknown)[0]}",
                          f"unknown key (known: frame, origin) (in {source})")
    frame = meta.get("frame", "wgs84")
    crs = document.get("crs")
    if crs is not None and "CRS84" not in json.dumps(crs) and "4326" not in json.dumps(crs):
        raise ConfigError("crs", f"only WGS-84 lon/lat (RFC 7946) or \"vesselmpc\": "
                          f"{{\"frame\": \"ned\"}} are read, got {json.dumps(crs)} "
                          f"(in {source})")
    if frame == "ned":
        return None
    if frame != "wgs84":
        raise ConfigError("vesselmpc.frame", f"must be 'wgs84' or 'ned', got {frame!r} "
                          f"(in {source})")
    if origin is None:
        given = meta.get("origin")
        if given is None:
            raise ConfigError("vesselmpc.origin", "a chart in lat/lon needs an origin for the "
                              "local frame: give it in the scenario or in the file "
                              f"(in {source})")
        if (not isinstance(given, Mapping) or set(given) != {"lat_deg", "lon_deg"}
                or not all(isinstance(v, int | float) for v in given.values())):
            raise ConfigError("vesselmpc.origin", "must be {\"lat_deg\": number, "
                              f"\"lon_deg\": number}} (in {source})")
        try:
            origin = LocalFrame(float(given["lat_deg"]), float(given["lon_deg"]))
        except ConfigError as exc:
            raise ConfigError("vesselmpc.origin", f"{exc.problem} (in {source})") from None
    frame_origin = origin

    def lonlat_to_ned(ring: np.ndarray) -> np.ndarray:
        lon, lat = ring[:, 0], ring[:, 1]
        bad = np.flatnonzero((np.abs(lat) > 90.0) | (lon < -180.0) | (lon > 360.0))
        if bad.size:
            raise _RangeError(int(bad[0]), ring[bad[0]].tolist())
        return frame_origin.to_ned_array(lat, lon)

    return lonlat_to_ned


class _RangeError(ValueError):
    """A ``[lon, lat]`` point out of range (caught and reported with the feature)."""

    def __init__(self, index: int, point: list[float]) -> None:
        super().__init__(index, point)
        self.index, self.point = index, point


def _properties(feature: Any, where: str, source: str) -> tuple[str, str, float | None]:
    if not isinstance(feature, Mapping) or feature.get("type") != "Feature":
        raise ConfigError(where, f"must be a GeoJSON Feature (in {source})")
    props = feature.get("properties")
    if not isinstance(props, Mapping):
        raise ConfigError(f"{where}.properties", f"must be an object with name and kind "
                          f"(in {source})")
    name = props.get("name")
    if not isinstance(name, str) or not name.strip():
        raise ConfigError(f"{where}.properties.name", f"required: a non-empty string "
                          f"(in {source})")
    unknown = sorted(set(props) - _PROPERTIES)
    if unknown:
        raise ConfigError(f"{where}.properties.{unknown[0]}", f"feature {name!r}: unknown "
                          f"property (known: {', '.join(sorted(_PROPERTIES))}) (in {source})")
    kind = props.get("kind")
    if kind not in {k.value for k in ObstacleKind} | {EXTENT_KIND}:
        raise ConfigError(f"{where}.properties.kind", f"feature {name!r}: must be one of "
                          f"{_KINDS}, got {kind!r} (in {source})")
    depth = props.get("depth_m")
    if kind == ObstacleKind.SHOAL.value:
        if not isinstance(depth, int | float) or isinstance(depth, bool) or not depth >= 0.0 \
                or not np.isfinite(depth):
            raise ConfigError(f"{where}.properties.depth_m", f"feature {name!r}: a shoal "
                              f"needs its charted depth in m (>= 0), got {depth!r} "
                              f"(in {source})")
        return name, kind, float(depth)
    if depth is not None:
        raise ConfigError(f"{where}.properties.depth_m", f"feature {name!r}: only shoals "
                          f"have a depth (this is {kind!r}) (in {source})")
    return name, str(kind), None


def _polygons(feature: Mapping[str, Any], where: str, label: str, source: str,
              to_ned: RingTransform | None) -> list[Polygon]:
    geometry = feature.get("geometry")
    if not isinstance(geometry, Mapping):
        raise ConfigError(where, f"{label}: needs a Polygon or MultiPolygon geometry "
                          f"(in {source})")
    kind, coords = geometry.get("type"), geometry.get("coordinates")
    try:
        return _parts(kind, coords, where, label, source, to_ned)
    except _RangeError as exc:
        raise ConfigError(f"{where}.coordinates", f"{label}: point {exc.point} is not "
                          "[lon, lat] in degrees (lat within +-90, lon within -180..360) "
                          f"(in {source})") from None


def _parts(kind: Any, coords: Any, where: str, label: str, source: str,
           to_ned: RingTransform | None) -> list[Polygon]:
    if kind == "Polygon":
        return [make_polygon(_rings(coords, where, label, source), field=f"{where}.coordinates",
                             label=label, source=source, to_ned=to_ned)]
    if kind == "MultiPolygon" and isinstance(coords, list) and coords:
        return [make_polygon(_rings(part, where, label, source),
                             field=f"{where}.coordinates.{i}", label=label, source=source,
                             to_ned=to_ned)
                for i, part in enumerate(coords)]
    raise ConfigError(f"{where}.type", f"{label}: must be a Polygon or a non-empty "
                      f"MultiPolygon, got {kind!r} (in {source})")


def _rings(coords: Any, where: str, label: str,
           source: str) -> Sequence[Sequence[Sequence[float]]]:
    if not isinstance(coords, list):
        raise ConfigError(f"{where}.coordinates", f"{label}: must be a list of rings "
                          f"(in {source})")
    return coords


def chart_to_geojson(chart: Chart, origin: LocalFrame | None, *,
                     descriptions: Mapping[str, str] | None = None,
                     digits: int = 7) -> dict[str, Any]:
    """A GeoJSON document of ``chart``: ``[lon, lat]`` around ``origin``, or local
    ``[north, east]`` m with ``origin=None``. Coordinates are rounded to ``digits``
    decimals of a degree (7: 1e-7 deg, about 1 cm), or to 1 cm."""
    descriptions = descriptions or {}

    def ring(coords: Any) -> list[list[float]]:
        xy = np.asarray(coords, dtype=float)
        if origin is None:
            return [[round(float(n), 2), round(float(e), 2)] for n, e in xy]
        latlon = [origin.to_geodetic(float(n), float(e)) for n, e in xy]
        return [[round(lon, digits), round(lat, digits)] for lat, lon in latlon]

    def feature(name: str, kind: str, polygon: Polygon, depth: float | None) -> dict[str, Any]:
        props: dict[str, Any] = {"name": name, "kind": kind}
        if depth is not None:
            props["depth_m"] = depth
        if name in descriptions:
            props["description"] = descriptions[name]
        rings = [ring(polygon.exterior.coords), *(ring(h.coords) for h in polygon.interiors)]
        return {"type": "Feature", "properties": props,
                "geometry": {"type": "Polygon", "coordinates": rings}}

    features = [feature(o.name, o.kind.value, o.polygon, o.depth_m) for o in chart.obstacles]
    if chart.extent is not None:
        parts = (chart.extent.geoms if isinstance(chart.extent, MultiPolygon)
                 else [chart.extent])
        features.extend(feature(f"{chart.name} extent" if len(parts) == 1
                                else f"{chart.name} extent {i}", EXTENT_KIND, p, None)
                        for i, p in enumerate(parts, start=1))
    meta: dict[str, Any] = ({"frame": "ned"} if origin is None else
                            {"origin": {"lat_deg": origin.lat0_deg,
                                        "lon_deg": origin.lon0_deg}})
    return {"type": "FeatureCollection", "name": chart.name, "vesselmpc": meta,
            "features": features}
