"""RTZ routes (IEC 61174 route exchange format, schema 1.1): read, write, validate.

An RTZ file holds a route's waypoints (``waypoint/position`` lat/lon deg, ``radius`` NM),
each waypoint's ``leg`` (the leg from the previous waypoint to it: cross-track limits
``portsideXTD``/``starboardXTD`` NM, ``speedMin``/``speedMax`` kn, ``geometryType``) and
optional schedules (``scheduleElement`` per waypoint: ``eta`` and ``speed`` kn). Inside
vesselmpc a route is :class:`RtzRoute`, SI units (m, m/s, UTC s); the nautical units
stay in the file.

What :func:`write_rtz` writes is validated against the published schema shipped in
``vesselmpc/data/rtz`` (xmlschema); :func:`read_rtz` validates a file before it reads
it. Every problem is an :class:`~vesselmpc.errors.ConfigError` naming the file and the
element (``FILE: /route/waypoints/waypoint[2]/position: ...``).
"""

from __future__ import annotations

import datetime as dt
import math
import re
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

import xmlschema

from vesselmpc.errors import ConfigError

NAMESPACE = "http://www.cirm.org/RTZ/1/1"
NM = 1852.0
"""One nautical mile, m."""
KNOT = NM / 3600.0
"""One knot, m/s."""
_NS = {"rtz": NAMESPACE}


def schema_path() -> Path:
    """The shipped RTZ 1.1 schema (see ``data/rtz/NOTICE.md``)."""
    return Path(__file__).resolve().parent.parent / "data" / "rtz" / \
        "RTZ_Schema_version_1_1.xsd"


@cache
def _schema() -> xmlschema.XMLSchema:
    return xmlschema.XMLSchema(str(schema_path()))


@dataclass(frozen=True)
class RtzWaypoint:
    """One waypoint and the leg that ends at it (SI; None: not given).

    ``lat_deg``/``lon_deg`` WGS-84; ``radius`` turn radius m; ``portside_xtd`` and
    ``starboard_xtd`` the leg's cross-track limits m; ``speed_min``/``speed_max`` the
    leg's speeds m/s; ``speed`` the schedule's planned speed on the leg m/s; ``eta`` the
    schedule's arrival UTC s.
    """

    id: int
    lat_deg: float
    lon_deg: float
    name: str | None = None
    radius: float | None = None
    portside_xtd: float | None = None
    starboard_xtd: float | None = None
    speed_min: float | None = None
    speed_max: float | None = None
    geometry: str | None = None
    speed: float | None = None
    eta: float | None = None


@dataclass(frozen=True)
class RtzRoute:
    """A route: its name and at least two waypoints, in order."""

    name: str
    waypoints: tuple[RtzWaypoint, ...]
    vessel_name: str | None = None
    vessel_mmsi: int | None = None

    def planned_speed(self) -> float | None:
        """The one planned speed of every leg (schedule ``speed``, else ``speedMax``),
        m/s; None when no leg gives one.

        Raises:
            ConfigError: the legs give different speeds.
        """
        speeds = {round(s, 6) for s in (w.speed if w.speed is not None else w.speed_max
                                        for w in self.waypoints[1:]) if s is not None}
        if not speeds:
            return None
        if len(speeds) > 1:
            raise ConfigError("waypoints", "the legs give different planned speeds "
                              f"({', '.join(f'{s / KNOT:g} kn' for s in sorted(speeds))})")
        return speeds.pop()

    def info(self) -> dict[str, Any]:
        """JSON-able description (the file's units: deg, NM, kn, ISO times)."""
        def leg(w: RtzWaypoint) -> dict[str, Any]:
            return {"portside_xtd_nm": _nm(w.portside_xtd),
                    "starboard_xtd_nm": _nm(w.starboard_xtd),
                    "speed_min_kn": _kn(w.speed_min), "speed_max_kn": _kn(w.speed_max),
                    "geometry": w.geometry, "planned_speed_kn": _kn(w.speed),
                    "eta": None if w.eta is None else _iso(w.eta)}
        lengths = [_distance(a, b) for a, b in zip(self.waypoints, self.waypoints[1:],
                                                   strict=False)]
        return {"name": self.name, "vessel_name": self.vessel_name,
                "vessel_mmsi": self.vessel_mmsi, "waypoints": len(self.waypoints),
                "length_nm": sum(lengths) / NM,
                "points": [{"id": w.id, "name": w.name, "lat_deg": w.lat_deg,
                            "lon_deg": w.lon_deg, "radius_nm": _nm(w.radius),
                            **({} if i == 0 else {"leg": leg(w),
                                                  "leg_length_nm": lengths[i - 1] / NM})}
                           for i, w in enumerate(self.waypoints)]}


def _nm(value: float | None) -> float | None:
    return None if value is None else value / NM


def _kn(value: float | None) -> float | None:
    return None if value is None else value / KNOT


def _iso(t: float) -> str:
    return dt.datetime.fromtimestamp(t, tz=dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def _distance(a: RtzWaypoint, b: RtzWaypoint) -> float:
    """Great-circle distance, m (spherical earth of radius 6371 km)."""
    p1, p2 = math.radians(a.lat_deg), math.radians(b.lat_deg)
    dl = math.radians(b.lon_deg - a.lon_deg)
    h = math.sin((p2 - p1) / 2) ** 2 + math.cos(p1) * math.cos(p2) * math.sin(dl / 2) ** 2
    return 2.0 * 6371000.0 * math.asin(min(1.0, math.sqrt(h)))


def _check(document: str | bytes, where: str) -> ET.Element:
    """Parse and validate; ConfigError naming ``where`` and the element."""
    try:
        root = ET.fromstring(document)
    except ET.ParseError as exc:
        raise ConfigError(where, f"not XML: {exc}") from None
    error = next(iter(_schema().iter_errors(root)), None)
    if error is not None:
        path = re.sub(r"\{[^}]*\}", "", error.path or "/")
        reason = error.reason or str(error.message)
        raise ConfigError(where, f"{path}: {reason} (RTZ 1.1 schema)")
    return root


def _float(el: ET.Element | None, name: str, scale: float = 1.0) -> float | None:
    if el is None or el.get(name) is None:
        return None
    return float(el.get(name, "nan")) * scale


def _time(text: str | None) -> float | None:
    """UTC s of an ``xsd:dateTime`` (no zone: UTC)."""
    if text is None:
        return None
    t = dt.datetime.fromisoformat(text.replace("Z", "+00:00"))
    return (t if t.tzinfo is not None else t.replace(tzinfo=dt.UTC)).timestamp()


def parse_rtz(document: str | bytes, where: str = "<rtz>") -> RtzRoute:
    """An RTZ 1.1 document (validated first)."""
    root = _check(document, where)
    info = root.find("rtz:routeInfo", _NS)
    schedule: dict[int, tuple[float | None, float | None]] = {}
    for kind in ("calculated", "manual"):  # manual values win
        for el in root.iterfind(f"rtz:schedules/rtz:schedule/rtz:{kind}/"
                                "rtz:scheduleElement", _NS):
            schedule[int(el.get("waypointId", "0"))] = (
                _float(el, "speed", KNOT), _time(el.get("eta")))
    waypoints: list[RtzWaypoint] = []
    for el in root.iterfind("rtz:waypoints/rtz:waypoint", _NS):
        pos = el.find("rtz:position", _NS)
        leg = el.find("rtz:leg", _NS)
        wid = int(el.get("id", "0"))
        speed, eta = schedule.get(wid, (None, None))
        if pos is None:  # the schema requires it
            raise ConfigError(where, f"/route/waypoints/waypoint[{len(waypoints) + 1}]: "
                              "no position")
        waypoints.append(RtzWaypoint(
            id=wid, lat_deg=float(pos.get("lat", "nan")), lon_deg=float(pos.get("lon", "nan")),
            name=el.get("name"), radius=_float(el, "radius", NM),
            portside_xtd=_float(leg, "portsideXTD", NM),
            starboard_xtd=_float(leg, "starboardXTD", NM),
            speed_min=_float(leg, "speedMin", KNOT), speed_max=_float(leg, "speedMax", KNOT),
            geometry=None if leg is None else leg.get("geometryType"), speed=speed, eta=eta))
    ids = [w.id for w in waypoints]
    if len(set(ids)) != len(ids):
        raise ConfigError(where, "/route/waypoints: waypoint ids must be unique")
    mmsi = None if info is None or info.get("vesselMMSI") is None else \
        int(info.get("vesselMMSI", "0"))
    return RtzRoute(name="" if info is None else info.get("routeName", ""),
                    waypoints=tuple(waypoints),
                    vessel_name=None if info is None else info.get("vesselName"),
                    vessel_mmsi=mmsi)


def read_rtz(path: str | Path) -> RtzRoute:
    """Read and validate an RTZ file; ConfigError naming the file and the element."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise ConfigError(str(path), f"cannot read: {exc.strerror or exc}") from None
    return parse_rtz(data, str(path))


def _fmt(value: float, digits: int = 9) -> str:
    """A decimal with at most ``digits`` decimals, no trailing zeros (a value read from
    a file with as many decimals or fewer is written back as it was)."""
    text = f"{value:.{digits}f}".rstrip("0")
    return text + "0" if text.endswith(".") else text


def rtz_document(route: RtzRoute) -> bytes:
    """The RTZ 1.1 document of a route, validated against the schema before it is
    returned (ConfigError if it does not validate)."""
    ET.register_namespace("", NAMESPACE)
    q = f"{{{NAMESPACE}}}"
    root = ET.Element(f"{q}route", {"version": "1.1"})
    info = {"routeName": route.name}
    if route.vessel_name:
        info["vesselName"] = route.vessel_name
    if route.vessel_mmsi is not None:
        info["vesselMMSI"] = str(route.vessel_mmsi)
    ET.SubElement(root, f"{q}routeInfo", info)
    wps = ET.SubElement(root, f"{q}waypoints")
    for i, w in enumerate(route.waypoints):
        attrs = {"id": str(w.id)}
        if w.name:
            attrs["name"] = w.name
        if w.radius is not None:
            attrs["radius"] = _fmt(w.radius / NM)
        el = ET.SubElement(wps, f"{q}waypoint", attrs)
        ET.SubElement(el, f"{q}position", {"lat": _fmt(w.lat_deg),
                                             "lon": _fmt(w.lon_deg)})
        leg = {name: _fmt(value / scale) for name, value, scale in (
            ("starboardXTD", w.starboard_xtd, NM), ("portsideXTD", w.portside_xtd, NM),
            ("speedMin", w.speed_min, KNOT), ("speedMax", w.speed_max, KNOT))
            if value is not None}
        if w.geometry:
            leg["geometryType"] = w.geometry
        if leg and i > 0:
            ET.SubElement(el, f"{q}leg", leg)
    timed = [w for w in route.waypoints if w.eta is not None or w.speed is not None]
    if timed:
        sch = ET.SubElement(ET.SubElement(root, f"{q}schedules"), f"{q}schedule",
                            {"id": "1", "name": "planned"})
        calc = ET.SubElement(sch, f"{q}calculated")
        for w in timed:
            attrs = {"waypointId": str(w.id)}
            if w.eta is not None:
                attrs["eta"] = _iso(w.eta)
            if w.speed is not None:
                attrs["speed"] = _fmt(w.speed / KNOT)
            ET.SubElement(calc, f"{q}scheduleElement", attrs)
    ET.indent(root)
    document = ET.tostring(root, encoding="utf-8", xml_declaration=True)
    _check(document, f"route {route.name!r} as written")
    return document


def write_rtz(route: RtzRoute, path: str | Path) -> Path:
    """Write a route as a validated RTZ 1.1 file."""
    out = Path(path)
    out.write_bytes(rtz_document(route))
    return out
