"""Plausibility ranges of an imported traffic situation (positions, speeds).

The import maps every position into one flat NED frame at the own ship's position
(:class:`~vesselmpc.geodesy.LocalFrame`), which is only accurate near that
origin and away from the poles; a traffic situation is also a local encounter. So
positions farther than :data:`MAX_RANGE_M` from the own ship (along the ellipsoid), an own latitude
beyond :data:`MAX_ABS_LATITUDE_DEG` and speeds above :data:`MAX_SOG_KN` are refused,
each naming the field as written in the file (camelCase, list indices).
"""

from __future__ import annotations

from vesselmpc.encounters.traffic_format import TrafficSituation, TSShip, ship_start
from vesselmpc.errors import ConfigError
from vesselmpc.geodesy import geodesic_distance

MAX_ABS_LATITUDE_DEG = 85.0
"""Own-ship latitude beyond which the local frame is refused, deg."""

MAX_RANGE_M = 100_000.0
"""Largest distance of any position from the own ship's initial position, m."""

MAX_SOG_KN = 100.0
"""Largest speed over ground of any ship or leg, knots."""


def _ship_fields(origin: tuple[float, float], ship: TSShip, where: str, source: str) -> None:
    sog = ship.initial.sog
    if sog is not None and sog > MAX_SOG_KN:
        raise ConfigError(f"{where}.initial.sog", f"{sog:g} kn is faster than any ship "
                          f"(at most {MAX_SOG_KN:g} kn) (in {source})")
    points = ([(f"{where}.initial.position", ship.initial.position)]
              if ship.initial.position is not None else [])
    points += [(f"{where}.waypoints.{i}.position", w.position)
               for i, w in enumerate(ship.waypoints or [])]
    for field, pos in points:
        distance = geodesic_distance(origin[0], origin[1], pos.lat, pos.lon)
        if distance > MAX_RANGE_M:
            raise ConfigError(field, f"lat {pos.lat:g}, lon {pos.lon:g} deg lies "
                              f"{distance / 1000.0:.0f} km from the own ship; a traffic "
                              f"situation must lie within {MAX_RANGE_M / 1000.0:g} km of it "
                              f"(in {source})")
    for i, w in enumerate(ship.waypoints or []):
        if w.leg is not None and w.leg.sog is not None and w.leg.sog > MAX_SOG_KN:
            raise ConfigError(f"{where}.waypoints.{i}.leg.sog", f"{w.leg.sog:g} kn is faster "
                              f"than any ship (at most {MAX_SOG_KN:g} kn) (in {source})")


def check_ranges(ts: TrafficSituation, source: str) -> None:
    """:class:`ConfigError` for a position or speed outside the ranges above."""

    own = ship_start(ts.own_ship, "ownShip")
    if abs(own.lat) > MAX_ABS_LATITUDE_DEG:
        field = ("ownShip.initial.position.lat" if ts.own_ship.initial.position is not None
                 else "ownShip.waypoints.0.position.lat")
        raise ConfigError(field,
                          f"{own.lat:g} deg is too close to a pole for the local flat-earth "
                          f"frame (|lat| at most {MAX_ABS_LATITUDE_DEG:g} deg) (in {source})")
    origin = (own.lat, own.lon)
    _ship_fields(origin, ts.own_ship, "ownShip", source)
    for i, ship in enumerate(ts.target_ships):
        _ship_fields(origin, ship, f"targetShips.{i}", source)
