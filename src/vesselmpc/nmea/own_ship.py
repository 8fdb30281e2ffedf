"""The own ship's sensor sentences to its measured state ``[x, y, psi, u, v, r]``.

Read (fields by position, after the checksum is checked, docs/live.md):

- ``GGA`` (fix quality > 0) and ``RMC`` (status ``A``): position, and the UTC time of
  day of the fix; ``RMC`` also speed and course over ground;
- ``VTG`` (mode not ``N``): speed (knots) and course over ground (true);
- ``HDT``, ``THS`` (mode ``A``, ``E``, ``M`` or ``S``; ``V`` is invalid): true heading;
- ``ROT`` (status ``A``): rate of turn, deg/min, negative to port;
- ``AIVDO`` (the own transponder, through :mod:`vesselmpc.ais`): position, SOG/COG and
  heading, used only while no GGA/RMC position has ever arrived.

:meth:`OwnShipSensors.state` dead-reckons the latest readings to the step's time:
position along the velocity over ground, heading along the rate of turn; the body
velocities are the velocity over ground in the body frame (``u = V cos(chi - psi)``,
``v = V sin(chi - psi)``; a ship without a speed log measures no water speed), the
heading is the course over ground when no heading sensor has reported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vesselmpc.ais.reports import PositionReport
from vesselmpc.conventions import KNOT, FloatArray, wrap_angle
from vesselmpc.geodesy import LocalFrame
from vesselmpc.nmea.framing import parse_date, parse_lat_lon, parse_utc

OWN_SHIP_TYPES = ("GGA", "RMC", "VTG", "HDT", "THS", "ROT")
"""The own-ship sentence types read."""
_VALID_THS = ("A", "E", "M", "S")


@dataclass
class SensorCounts:
    """Own-ship sentences used and those rejected for an invalid status or value."""

    position: int = 0
    course_speed: int = 0
    heading: int = 0
    rate: int = 0
    invalid: int = 0


@dataclass
class OwnShipSensors:
    """The latest own-ship readings; times on the live clock (s), ``wall`` the
    arrival's ``time.monotonic()`` (s, for the latency)."""

    frame: LocalFrame
    position: tuple[float, float, float] | None = None
    """``(north, east, t)``, m, m, s."""
    velocity: tuple[float, float, float] | None = None
    """``(sog, cog, t)``, m/s, rad, s."""
    heading: tuple[float, float] | None = None
    """``(psi, t)``, rad, s."""
    rate: tuple[float, float] | None = None
    """``(r, t)``, rad/s, s."""
    utc: float | None = None
    """UTC time of day of the last fix that gave one, s after midnight."""
    date: float | None = None
    """Midnight UTC (POSIX s) of the date of the last RMC that gave one."""
    fix_wall: float | None = None
    """``time.monotonic()`` at the last position fix's arrival, s."""
    gnss: bool = False
    counts: SensorCounts = field(default_factory=SensorCounts)

    def ingest(self, kind: str, data: list[str], t: float, wall: float) -> bool:
        """Take one checked sentence of ``kind`` (``GGA``...) with its fields; False
        when its status or a value makes it invalid (counted)."""
        ok = _READERS[kind](self, data, t, wall)
        if not ok:
            self.counts.invalid += 1
        return ok

    def ingest_vdo(self, report: PositionReport, t: float, wall: float) -> None:
        """The own transponder's report (AIVDO), while no GNSS position has come."""
        if self.gnss or report.lat_deg is None or report.lon_deg is None:
            return
        self._fix(report.lat_deg, report.lon_deg, t, wall, None)
        if report.sog is not None and report.cog is not None:
            self._course_speed(report.sog, report.cog, t)
        if report.heading is not None:
            self._heading(report.heading, t)

    def _fix(self, lat: float, lon: float, t: float, wall: float, utc: float | None) -> None:
        north, east = self.frame.to_ned(lat, lon)
        self.position = (north, east, t)
        self.fix_wall = wall
        if utc is not None:
            self.utc = utc
        self.counts.position += 1

    def _course_speed(self, sog: float, cog: float, t: float) -> None:
        self.velocity = (sog, cog, t)
        self.counts.course_speed += 1

    def _heading(self, psi: float, t: float) -> None:
        self.heading = (float(wrap_angle(psi)), t)
        self.counts.heading += 1

    def fix_age(self, t: float) -> float | None:
        """Time since the last position fix, s (None: none yet)."""
        return None if self.position is None else t - self.position[2]

    def state(self, t: float) -> FloatArray | None:
        """The measured state at ``t`` (s), dead-reckoned; None before a position and
        a course and speed have arrived."""
        if self.position is None or self.velocity is None:
            return None
        north, east, t_fix = self.position
        sog, cog, _ = self.velocity
        r = 0.0 if self.rate is None else self.rate[0]
        psi = cog if self.heading is None else self.heading[0] + r * (t - self.heading[1])
        v_north, v_east = sog * math.cos(cog), sog * math.sin(cog)
        dt = t - t_fix
        c, s = math.cos(psi), math.sin(psi)
        return np.array([north + v_north * dt, east + v_east * dt, float(wrap_angle(psi)),
                         c * v_north + s * v_east, -s * v_north + c * v_east, r])


def _number(text: str) -> float | None:
    try:
        value = float(text)
    except ValueError:
        return None
    return value if math.isfinite(value) else None


def _field(data: list[str], i: int) -> str:
    return data[i] if i < len(data) else ""


def _gnss_fix(sensors: OwnShipSensors, data: list[str], first: int, t: float,
              wall: float) -> bool:
    """A GNSS position (lat/lon in fields ``first`` to ``first + 3``, UTC in 0)."""
    pos = parse_lat_lon(*(_field(data, i) for i in range(first, first + 4)))
    if pos is None:
        return False
    sensors.gnss = True
    sensors._fix(*pos, t, wall, parse_utc(_field(data, 0)))
    return True


def _gga(sensors: OwnShipSensors, data: list[str], t: float, wall: float) -> bool:
    return _field(data, 5) not in ("", "0") and _gnss_fix(sensors, data, 1, t, wall)


def _rmc(sensors: OwnShipSensors, data: list[str], t: float, wall: float) -> bool:
    if _field(data, 1) != "A" or not _gnss_fix(sensors, data, 2, t, wall):
        return False
    date = parse_date(_field(data, 8))
    if date is not None:
        sensors.date = date
    return _speed_course(sensors, _field(data, 6), _field(data, 7), t, required=False)


def _vtg(sensors: OwnShipSensors, data: list[str], t: float, wall: float) -> bool:
    if _field(data, 8) == "N":
        return False
    return _speed_course(sensors, _field(data, 4), _field(data, 0), t, required=True)


def _speed_course(sensors: OwnShipSensors, sog_kn: str, cog_deg: str, t: float,
                  required: bool) -> bool:
    sog = _number(sog_kn)
    cog = _number(cog_deg)
    if sog is None or sog < 0.0 or (cog is None and sog > 0.0):
        return not required and sog_kn == "" and cog_deg == ""
    sensors._course_speed(sog * KNOT, math.radians(cog or 0.0), t)
    return True


def _hdt(sensors: OwnShipSensors, data: list[str], t: float, wall: float) -> bool:
    value = _number(_field(data, 0))
    if value is None or not 0.0 <= value <= 360.0:
        return False
    sensors._heading(math.radians(value), t)
    return True


def _ths(sensors: OwnShipSensors, data: list[str], t: float, wall: float) -> bool:
    if _field(data, 1) not in _VALID_THS:
        return False
    return _hdt(sensors, data, t, wall)


def _rot(sensors: OwnShipSensors, data: list[str], t: float, wall: float) -> bool:
    value = _number(_field(data, 0))
    if _field(data, 1) != "A" or value is None or abs(value) > 3600.0:
        return False
    sensors.rate = (math.radians(value) / 60.0, t)
    sensors.counts.rate += 1
    return True


_READERS = {"GGA": _gga, "RMC": _rmc, "VTG": _vtg, "HDT": _hdt, "THS": _ths, "ROT": _rot}
