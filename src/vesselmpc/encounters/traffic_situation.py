"""Import of ``TrafficSituation`` JSON files (DNV trafficgen / maritime-schema).

The format (public, camelCase keys): ``ownShip`` and ``targetShips``, each with
``initial`` (``position`` ``{lat, lon}`` in deg, ``sog`` in knots, ``cog`` and
``heading`` in deg clockwise from north), optional ``waypoints`` (each a
``position`` and an optional ``leg`` with its ``sog``) and optional ``static``
(``length``/``width`` in m, directly or under ``dimensions``; ``id``, ``name``,
``mmsi``, ``shipType``). Other keys (``title``, ``description``, ``startTime``,
``navStatus``, ``environment``, ...) are accepted; those not listed are ignored.

Both forms of ``initial`` are read:

- the older one gives ``position``, ``sog`` and ``cog`` in ``initial``;
- the current one (trafficgen 0.9, maritime-schema 0.2) leaves them out of
  ``initial`` (which keeps ``heading`` and ``navStatus``) and puts the ship on its
  waypoints: the position is the first waypoint's, ``sog`` the first leg's, ``cog``
  the bearing from the first to the next distinct waypoint.

Mapping to a :class:`~vesselmpc.scenario.schema.Scenario`:

- a local NED frame at the own ship's initial position
  (:class:`~vesselmpc.geodesy.LocalFrame`: pymap3d's tangent plane at that point,
  flat-earth NED inside);
- own ship: initial state at the origin with heading ``heading`` (``cog`` if absent)
  and surge ``sog``; reference: its waypoints (the initial position first), or a
  straight line along ``cog``, followed at the initial ``sog``; the prediction model is
  the chosen vessel (default: the source's 32 m ship), whatever the file's size; its
  domain is the options' (per ship: 40 m circle, 96 m x 13.5 m ellipse, Tables 7.1/7.2);
- target ships: on their waypoints at their initial ``sog`` when they have any
  (and move), else at constant velocity along ``cog``; ``length``/``width`` become
  ``length``/``beam``, and a target with a size gets a domain in the source's
  proportions (:func:`~vesselmpc.targets.domain_size.domain_for_size`);
- ``duration`` defaults to the latest constant-velocity TCPA + 300 s (at least
  300 s).
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import Field

from vesselmpc.colav.cpa import closest_approach
from vesselmpc.control.ocp import Horizon
from vesselmpc.conventions import KNOT
from vesselmpc.encounters.settings import CAMPAIGN_HORIZON
from vesselmpc.encounters.traffic_format import (
    ShipStart,
    TrafficSituation,
    TSShip,
    TSStatic,
    ship_start,
)
from vesselmpc.encounters.traffic_ranges import check_ranges
from vesselmpc.errors import ConfigError
from vesselmpc.geodesy import LocalFrame
from vesselmpc.scenario.loader import validate_with_overrides
from vesselmpc.scenario.schema import Scenario
from vesselmpc.targets.domain_size import domain_for_size
from vesselmpc.validation import (
    Strict,
    read_text_file,
    validate_model,
)


class ImportOptions(Strict):
    """How an imported situation becomes a scenario (m, s).

    ``duration`` None: latest constant-velocity TCPA + 300 s (at least 300 s).
    ``radius`` (circle) and ``semi_major``/``semi_minor`` (ellipse): the own ship's
    domain and that of targets without a size, per ship (Tables 7.1, 7.2).
    """

    name: str | None = None
    duration: Annotated[float, Field(gt=0.0, allow_inf_nan=False)] | None = None
    domain: Literal["circle", "ellipse"] = "circle"
    radius: Annotated[float, Field(gt=0.0, allow_inf_nan=False)] = 40.0
    semi_major: Annotated[float, Field(gt=0.0, allow_inf_nan=False)] = 96.0
    semi_minor: Annotated[float, Field(gt=0.0, allow_inf_nan=False)] = 13.5
    own_vessel: str = "abdelaal2018"
    target_vessel: str = "abdelaal2018"
    horizon: Horizon = CAMPAIGN_HORIZON


def parse_traffic_situation(data: Any, source: str = "<traffic situation>") -> TrafficSituation:
    """Validate a decoded JSON document; :class:`ConfigError` names the bad field."""
    if not isinstance(data, dict):
        raise ConfigError(source, "a TrafficSituation must be a JSON object")
    ts = validate_model(TrafficSituation, data, source=source, root="<traffic situation>",
                        schema="TrafficSituation")
    check_ranges(ts, source)
    return ts


def read_traffic_situation(path: str | Path) -> TrafficSituation:
    """Read and validate a ``TrafficSituation`` JSON file."""
    file = Path(path)
    try:
        data = json.loads(read_text_file(file))
    except json.JSONDecodeError as exc:
        raise ConfigError(str(file), f"not valid JSON: {exc}") from None
    return parse_traffic_situation(data, source=str(file))


def _dedupe(points: list[list[float]]) -> list[list[float]]:
    out: list[list[float]] = []
    for p in points:
        if not out or math.hypot(p[0] - out[-1][0], p[1] - out[-1][1]) > 0.01:
            out.append(p)
    return out


def _track(frame: LocalFrame, start: ShipStart, ship: TSShip) -> list[list[float]]:
    """Initial position followed by the waypoints, in the local frame (m)."""
    first = list(frame.to_ned(start.lat, start.lon))
    pts = [list(frame.to_ned(w.position.lat, w.position.lon)) for w in ship.waypoints or []]
    return _dedupe([first, *pts])


def _default_duration(own_v: tuple[float, float], frame: LocalFrame,
                      starts: list[ShipStart]) -> float:
    """Latest constant-velocity TCPA + 300 s, rounded up to 10 s, at least 300 s."""
    latest = 0.0
    for start in starts:
        n, e = frame.to_ned(start.lat, start.lon)
        v = start.sog * KNOT
        c = math.radians(start.cog)
        cpa = closest_approach([0.0, 0.0], own_v, [n, e], [v * math.cos(c), v * math.sin(c)])
        latest = max(latest, float(cpa.tcpa))
    return max(300.0, math.ceil((latest + 300.0) / 10.0) * 10.0)


def _sized_domain(opt: ImportOptions, length: float | None,
                  width: float | None) -> dict[str, float] | None:
    """A target's domain from its size (None: it takes the own ship's)."""
    if length is None:
        return None
    sized = domain_for_size(length, width if width is not None else length / 3.5)
    if opt.domain == "circle":
        return {"radius": max(opt.radius, sized.radius)}
    return {"semi_major": max(opt.semi_major, sized.semi_major),
            "semi_minor": max(opt.semi_minor, sized.semi_minor)}


def traffic_situation_to_data(ts: TrafficSituation, options: ImportOptions | None = None
                              ) -> dict[str, Any]:
    """The raw scenario mapping of a traffic situation (see the module docstring)."""
    opt = options or ImportOptions()
    own = ts.own_ship
    own_start = ship_start(own, "ownShip")
    frame = LocalFrame(own_start.lat, own_start.lon)
    speed = own_start.sog * KNOT
    if speed <= 0.0:
        raise ConfigError("ownShip.initial.sog", "the own ship must be under way (sog > 0)")
    cog = math.radians(own_start.cog)
    heading_deg = own_start.heading if own_start.heading is not None else own_start.cog
    targets: list[dict[str, Any]] = []
    starts: list[ShipStart] = []
    used: set[str] = set()
    for i, ship in enumerate(ts.target_ships):
        start = ship_start(ship, f"targetShips.{i}")
        starts.append(start)
        static = ship.static or TSStatic()
        tid = str(static.name or static.id or f"T{i + 1}")
        while tid in used:
            tid = f"{tid}_{i + 1}"
        used.add(tid)
        length, width = static.size()
        target: dict[str, Any] = {"id": tid, "vessel": opt.target_vessel}
        if length is not None:
            target["length"] = length
        if width is not None:
            target["beam"] = width
        domain = _sized_domain(opt, length, width)
        if domain is not None:
            target["domain"] = domain
        sog = start.sog * KNOT
        path = _track(frame, start, ship)
        if len(path) >= 2 and sog > 0.0:
            target.update(waypoints=path, speed=sog)
        else:
            target.update(north=path[0][0], east=path[0][1], course_deg=start.cog,
                          speed=sog)
        targets.append(target)
    duration = opt.duration or _default_duration(
        (speed * math.cos(cog), speed * math.sin(cog)), frame, starts)
    route = _track(frame, own_start, own)
    if len(route) < 2:
        length_m = speed * (duration + opt.horizon.duration) + 1000.0
        route = [[0.0, 0.0], [length_m * math.cos(cog), length_m * math.sin(cog)]]
    domain = ({"radius": opt.radius} if opt.domain == "circle"
              else {"semi_major": opt.semi_major, "semi_minor": opt.semi_minor})
    title = ts.title or "traffic situation"
    return {
        "scenario": {"name": opt.name or title, "duration": float(duration),
                     "description": ts.description or title,
                     "source": f"TrafficSituation import (origin lat {frame.lat0_deg:.6f}, "
                               f"lon {frame.lon0_deg:.6f})"},
        # the NED origin on the earth: plots label lat/lon, an AIS link codes around it
        **({"origin": {"lat_deg": frame.lat0_deg, "lon_deg": frame.lon0_deg}}
           if abs(frame.lat0_deg) <= 85.0 else {}),
        "own_ship": {"vessel": opt.own_vessel,
                     "initial": {"north": 0.0, "east": 0.0, "heading_deg": heading_deg,
                                 "surge": speed},
                     "domain": domain},
        "reference": {"type": "waypoints", "waypoints": route, "speed": speed},
        "controller": {"horizon": opt.horizon.model_dump()},
        "collision": {"enabled": True, "domain": opt.domain},
        "targets": targets,
    }


def load_traffic_situation(path: str | Path, options: ImportOptions | None = None,
                           overrides: Iterable[str] = ()) -> Scenario:
    """Read a ``TrafficSituation`` JSON file into a validated scenario; ``overrides``
    (``key.path=value``, as ``vesselmpc run --set``) apply to the imported scenario."""
    opt = options or ImportOptions(name=Path(path).stem)
    data = traffic_situation_to_data(read_traffic_situation(path), opt)
    return validate_with_overrides(data, overrides, str(path))


def is_traffic_situation_file(path: str | Path) -> bool:
    """Whether a scenario argument is a JSON file (by suffix, else by its first byte),
    to be read as a ``TrafficSituation`` rather than as a TOML scenario."""
    file = Path(path)
    if file.suffix.lower() == ".json":
        return True
    try:
        with file.open("rb") as handle:
            head = handle.read(256).lstrip()
    except OSError:
        return False
    return head.startswith(b"{")
