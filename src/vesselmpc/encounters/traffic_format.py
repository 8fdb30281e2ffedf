"""The ``TrafficSituation`` JSON document (DNV trafficgen / maritime-schema): the fields
this import reads, and where a ship starts (deg, knots, as the format writes them)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

from vesselmpc.errors import ConfigError
from vesselmpc.geodesy import LocalFrame
from vesselmpc.validation import Finite, NonNegative, Positive


class _Model(BaseModel):
    model_config = ConfigDict(extra="ignore", populate_by_name=True, frozen=True)


class TSPosition(_Model):
    """Geodetic position, deg (WGS-84)."""

    lat: Annotated[float, Field(ge=-90.0, le=90.0, allow_inf_nan=False)]
    lon: Annotated[float, Field(ge=-180.0, le=360.0, allow_inf_nan=False)]


class TSInitial(_Model):
    """Initial state: position, speed over ground (knots), course/heading (deg); the
    current schema leaves position, sog and cog to the waypoints."""

    position: TSPosition | None = None
    sog: NonNegative | None = None
    cog: Finite | None = None
    heading: Finite | None = None
    nav_status: str | None = Field(default=None, alias="navStatus")


class TSLeg(_Model):
    sog: NonNegative | None = None


class TSWaypoint(_Model):
    position: TSPosition
    turn_radius: NonNegative | None = Field(default=None, alias="turnRadius")
    leg: TSLeg | None = None


class TSDimensions(_Model):
    length: Positive | None = None
    width: Positive | None = None


class TSStatic(_Model):
    """Static ship data; length and width (m) directly or under ``dimensions``."""

    id: int | str | None = None
    name: str | None = None
    mmsi: int | None = None
    length: Positive | None = None
    width: Positive | None = None
    dimensions: TSDimensions | None = None
    ship_type: str | None = Field(default=None, alias="shipType")

    def size(self) -> tuple[float | None, float | None]:
        dims = self.dimensions or TSDimensions()
        return (dims.length if dims.length is not None else self.length,
                dims.width if dims.width is not None else self.width)


class TSShip(_Model):
    initial: TSInitial = TSInitial()
    waypoints: list[TSWaypoint] | None = None
    static: TSStatic | None = None


class TrafficSituation(_Model):
    """A ``TrafficSituation`` document (the fields this import uses)."""

    title: str | None = None
    description: str | None = None
    start_time: str | None = Field(default=None, alias="startTime")
    own_ship: TSShip = Field(alias="ownShip")
    target_ships: list[TSShip] = Field(default_factory=list, alias="targetShips")


@dataclass(frozen=True)
class ShipStart:
    """Where and how a ship starts (deg, knots), from ``initial`` or its waypoints."""

    lat: float
    lon: float
    sog: float
    cog: float
    heading: float | None


def ship_start(ship: TSShip, where: str) -> ShipStart:
    """The ship's start; ``where`` names it in errors (``ownShip``, ``targetShips.0``).

    Missing ``initial.position`` / ``sog`` / ``cog`` come from the waypoints (the
    current maritime-schema form): the first waypoint, the first leg's ``sog``, the
    bearing to the next distinct waypoint.
    """
    init = ship.initial
    wps = ship.waypoints or []
    position = init.position or (wps[0].position if wps else None)
    if position is None:
        raise ConfigError(f"{where}.initial.position",
                          "required field is missing (and there are no waypoints)")
    sog = init.sog
    if sog is None:
        sog = next((w.leg.sog for w in wps if w.leg is not None and w.leg.sog is not None),
                   None)
    if sog is None:
        raise ConfigError(f"{where}.initial.sog",
                          "required field is missing (and no waypoint leg gives a sog)")
    cog = init.cog
    if cog is None:
        frame = LocalFrame(position.lat, position.lon)
        for w in wps:
            n, e = frame.to_ned(w.position.lat, w.position.lon)
            if math.hypot(n, e) > 1.0:
                cog = math.degrees(math.atan2(e, n)) % 360.0
                break
    if cog is None:
        cog = init.heading
    if cog is None:
        raise ConfigError(f"{where}.initial.cog",
                          "required field is missing (and no second waypoint or heading "
                          "gives a course)")
    return ShipStart(position.lat, position.lon, sog, cog, init.heading)
