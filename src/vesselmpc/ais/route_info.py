"""The IMO route-information message (SN.1/Circ.289): a ship's intended route over AIS.

Two forms carry the same application data:

- broadcast, binary message 8 with DAC 1, FI 27 (pyais decodes it as
  ``MessageType8Dac1Fid27`` and encodes it from its fields);
- addressed to one MMSI, binary message 6 with DAC 1, FI 28 (pyais 3.3.1 has no class
  for it: the payload is built here from the circular's field table and armoured with
  pyais's six-bit encoder; pyais decodes it as a type 6 with raw ``data``, which is read
  here with the same table).

The application data after the DAC/FI (SN.1/Circ.289, "Route information", the
parameter table; bits in order):

==================== ==== ==================================================
parameter            bits values
==================== ==== ==================================================
Message Linkage ID   10   0 not used; 1-1023 a running number of the source
Sender classification 3   0 ship, 1 authority, 2-7 not used
Route type           5    0 undefined, 1 mandatory, 2 recommended, 3 alternative,
                          4 recommended through ice, 5 ship route plan, 31 cancel
Start month (UTC)    4    1-12; 0 not available
Start day (UTC)      5    1-31; 0 not available
Start hour (UTC)     5    0-23; 24 not available
Start minute (UTC)   6    0-59; 60 not available
Duration             18   minutes from the start; 0 cancel; 262143 undefined
Number of waypoints  5    1-16
Waypoint longitude   28   1/10 000 min, east positive (each waypoint, then:)
Waypoint latitude    27   1/10 000 min, north positive
==================== ==== ==================================================

The circular gives one start time and a duration for the whole route, no time per
waypoint. vesselmpc sends its planned trajectory with the waypoints at equal time
steps from the start to its end (``duration / (n - 1)`` each, docs/intent.md), so a
receiver that knows the convention reads a time at every waypoint; any other
receiver reads a route valid from the start for the duration.
"""

from __future__ import annotations

import calendar
import datetime as dt
from dataclasses import dataclass
from typing import Any, Literal

from pyais.encode import ais_to_nmea_0183
from pyais.messages import MessageType8Dac1Fid27
from pyais.util import SixBitNibleEncoder

DAC = 1
FI_BROADCAST = 27
FI_ADDRESSED = 28
MAX_WAYPOINTS = 16
ROUTE_SHIP_PLAN = 5
"""Route type 5: ship route plan (what a ship broadcasts of its own plan)."""
DURATION_UNDEFINED = 262143
_MINUTE = 600000.0  # 1/10 000 min per degree
APPLICATION_FIELDS: tuple[tuple[str, int], ...] = (
    ("linkage", 10), ("sender", 3), ("route_type", 5), ("month", 4), ("day", 5),
    ("hour", 5), ("minute", 6), ("duration", 18), ("waypoint_count", 5))
"""The application data's fields before the waypoints: (name, bits)."""
WAYPOINT_BITS = 55
_Table = tuple[tuple[str, int], ...]
_HEADER_8: _Table = (("msg_type", 6), ("repeat", 2), ("mmsi", 30), ("spare", 2), ("dac", 10),
             ("fi", 6))
_HEADER_6: _Table = (("msg_type", 6), ("repeat", 2), ("mmsi", 30), ("seqno", 2),
             ("dest_mmsi", 30), ("retransmit", 1), ("spare", 1), ("dac", 10), ("fi", 6))


class RouteMessageError(ValueError):
    """A route-information message that cannot be coded or read."""


@dataclass(frozen=True)
class RouteIntent:
    """One route-information message, in the circular's units.

    Attributes:
        mmsi: the sender.
        start_utc: start of the route, UTC POSIX s (a whole minute).
        duration_min: minutes from the start that the route is valid for.
        waypoints: ``(lat_deg, lon_deg)`` per waypoint, 1 to 16.
        linkage: Message Linkage ID (1-1023; 0 not used).
        route_type: 5 (ship route plan) for a ship's own plan.
        sender: sender classification (0 ship).
        destination: the addressee's MMSI (addressed form, FI 28), None to broadcast.
        sequence: sequence number 0-3 of an addressed message.
        retransmit: retransmit flag of an addressed message.
    """

    mmsi: int
    start_utc: float
    duration_min: int
    waypoints: tuple[tuple[float, float], ...]
    linkage: int = 0
    route_type: int = ROUTE_SHIP_PLAN
    sender: int = 0
    destination: int | None = None
    sequence: int = 0
    retransmit: bool = False

    def __post_init__(self) -> None:
        if not 1 <= len(self.waypoints) <= MAX_WAYPOINTS:
            raise RouteMessageError(f"waypoints: 1 to {MAX_WAYPOINTS}, got "
                                    f"{len(self.waypoints)}")
        if not 0 <= self.duration_min <= DURATION_UNDEFINED:
            raise RouteMessageError(f"duration_min: 0 to {DURATION_UNDEFINED}")
        for lat, lon in self.waypoints:
            if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0):
                raise RouteMessageError(f"waypoint ({lat}, {lon}): not a position (deg)")
        if self.start_utc % 60.0:
            raise RouteMessageError("start_utc: a whole minute (the message codes minutes)")

    def waypoint_times(self) -> tuple[float, ...]:
        """UTC s of every waypoint by vesselmpc's convention (equal time steps from the
        start to the end of the duration; one waypoint: the start)."""
        n = len(self.waypoints)
        if n == 1:
            return (self.start_utc,)
        step = 60.0 * self.duration_min / (n - 1)
        return tuple(self.start_utc + i * step for i in range(n))

    @property
    def addressed(self) -> bool:
        return self.destination is not None

    def is_for(self, mmsi: int) -> bool:
        """True when a station of ``mmsi`` is to read it: broadcast, or addressed to it."""
        return self.destination is None or self.destination == mmsi


def _put(value: int, bits: int, signed: bool = False) -> str:
    low, high = (-(1 << (bits - 1)), 1 << (bits - 1)) if signed else (0, 1 << bits)
    if not low <= value < high:
        raise RouteMessageError(f"{value} does not fit {bits} bits")
    return format(value & ((1 << bits) - 1), f"0{bits}b")


def _get(bits: str, start: int, width: int, signed: bool = False) -> int:
    value = int(bits[start:start + width], 2)
    if signed and value >= 1 << (width - 1):
        value -= 1 << width
    return value


def _start_fields(start_utc: float) -> dict[str, int]:
    t = dt.datetime.fromtimestamp(start_utc, tz=dt.UTC)
    return {"month": t.month, "day": t.day, "hour": t.hour, "minute": t.minute}


def application_fields(intent: RouteIntent) -> dict[str, int]:
    """The application data's field values (:data:`APPLICATION_FIELDS`)."""
    return {"linkage": intent.linkage, "sender": intent.sender,
            "route_type": intent.route_type, **_start_fields(intent.start_utc),
            "duration": intent.duration_min, "waypoint_count": len(intent.waypoints)}


def waypoint_codes(intent: RouteIntent) -> list[tuple[int, int]]:
    """``(longitude, latitude)`` of every waypoint in 1/10 000 min (rounded)."""
    return [(round(lon * _MINUTE), round(lat * _MINUTE)) for lat, lon in intent.waypoints]


def application_bits(intent: RouteIntent) -> str:
    """The application data as a bit string (``"0"``/``"1"``), the circular's order."""
    values = application_fields(intent)
    head = "".join(_put(values[name], bits) for name, bits in APPLICATION_FIELDS)
    return head + "".join(_put(lon, 28, signed=True) + _put(lat, 27, signed=True)
                          for lon, lat in waypoint_codes(intent))


def binary_data_bits(intent: RouteIntent) -> str:
    """The binary data of the message as a station hands it to its transponder (the
    BBM/ABM sentences' encapsulated data): the DAC and FI (10 + 6 bits) and the
    application data; the transponder adds the message ID, repeat indicator and
    source (and, addressed, the sequence number, destination and retransmit flag)."""
    fi = FI_BROADCAST if intent.destination is None else FI_ADDRESSED
    return _put(DAC, 10) + _put(fi, 6) + application_bits(intent)


def route_from_binary(bits: str, mmsi: int, received_utc: float,
                      destination: int | None = None, sequence: int = 0) -> RouteIntent:
    """The route of binary data as :func:`binary_data_bits` gives it (DAC 1 and FI 27
    broadcast, FI 28 addressed), from ``mmsi``.

    Raises:
        RouteMessageError: another application (DAC/FI) or fields out of range.
    """
    if len(bits) < 16:
        raise RouteMessageError("message too short")
    fi = FI_BROADCAST if destination is None else FI_ADDRESSED
    if _get(bits, 0, 10) != DAC or _get(bits, 10, 6) != fi:
        raise RouteMessageError(f"not route information (DAC {_get(bits, 0, 10)}, "
                                f"FI {_get(bits, 10, 6)})")
    return read_application(bits[16:], received_utc, mmsi, destination=destination,
                            sequence=sequence)


def header_bits(msg_type: int, mmsi: int, destination: int | None = None,
                sequence: int = 0, retransmit: bool = False) -> str:
    """The ITU-R M.1371 header of binary message 8 (``destination`` None) or 6, what a
    transponder puts before the binary data."""
    if destination is None:
        header = {"msg_type": msg_type, "repeat": 0, "mmsi": mmsi, "spare": 0}
        table: _Table = _HEADER_8[:4]
    else:
        header = {"msg_type": msg_type, "repeat": 0, "mmsi": mmsi, "seqno": sequence,
                  "dest_mmsi": destination, "retransmit": int(retransmit), "spare": 0}
        table = _HEADER_6[:7]
    return "".join(_put(header[name], bits) for name, bits in table)


def message_bits(intent: RouteIntent) -> str:
    """The whole binary message (type 8 FI 27, or type 6 FI 28 when addressed)."""
    msg_type = 8 if intent.destination is None else 6
    return header_bits(msg_type, intent.mmsi, intent.destination, intent.sequence,
                       intent.retransmit) + binary_data_bits(intent)


def armour(bits: str) -> tuple[str, int]:
    """Six-bit armour of a bit string (pyais's encoder): payload and fill bits."""
    return SixBitNibleEncoder().encode(_bits_bytes(bits), len(bits))


def message_sentences(bits: str, talker_id: str = "AI",
                      sentence_type: Literal["VDM", "VDO"] = "VDM",
                      channel: Literal["A", "B"] = "A", seq_id: int | None = None) -> list[str]:
    """The VDM/VDO sentences of a whole AIS message ``bits`` (pyais frames them)."""
    payload, fill = armour(bits)
    return list(ais_to_nmea_0183(payload, talker_id, sentence_type, channel, fill,
                                 seq_id=seq_id))


def encode_route(intent: RouteIntent, talker_id: str = "AI",
                 sentence_type: Literal["VDM", "VDO"] = "VDM",
                 channel: Literal["A", "B"] = "A", seq_id: int | None = None) -> list[str]:
    """The NMEA 0183 sentences of a route-information message.

    The broadcast form is made by pyais (``MessageType8Dac1Fid27``), the addressed form
    from :func:`message_bits` with pyais's six-bit armour.
    """
    if intent.destination is not None:
        return message_sentences(message_bits(intent), talker_id, sentence_type, channel,
                                 seq_id)
    values = application_fields(intent)
    codes = application_bits(intent)[sum(b for _, b in APPLICATION_FIELDS):]
    data = _bits_bytes(codes)  # left-aligned, as pyais takes a bytes field
    msg = MessageType8Dac1Fid27.create(
        mmsi=intent.mmsi, linkage=values["linkage"], sender=values["sender"],
        rtype=values["route_type"], month=values["month"], day=values["day"],
        hour=values["hour"], minute=values["minute"], duration=values["duration"],
        waycount=values["waypoint_count"], waypoints_data=data)
    payload, fill = msg.encode()
    return list(ais_to_nmea_0183(payload, talker_id, sentence_type, channel, fill,
                                 seq_id=seq_id))


def is_route_message(msg: Any) -> bool:
    """True for a decoded pyais message of route information (8/27 or 6/28)."""
    msg_type = int(getattr(msg, "msg_type", 0) or 0)
    dac = int(getattr(msg, "dac", -1) or 0)
    fid = int(getattr(msg, "fid", -1) or 0)
    return dac == DAC and ((msg_type == 8 and fid == FI_BROADCAST)
                           or (msg_type == 6 and fid == FI_ADDRESSED))


def _bits_bytes(bits: str) -> bytes:
    """A bit string as bytes, left-aligned (zeros after the last bit)."""
    padded = bits + "0" * ((-len(bits)) % 8)
    return int(padded, 2).to_bytes(len(padded) // 8, "big") if padded else b""


def _bytes_bits(data: bytes | None, width: int | None = None) -> str:
    bits = "".join(format(b, "08b") for b in (data or b""))
    return bits if width is None else bits[:width]


def _start_utc(fields: dict[str, int], received_utc: float) -> float:
    """The start time of the month/day/hour/minute fields nearest ``received_utc`` (the
    message has no year)."""
    month, day, hour, minute = (fields["month"], fields["day"], fields["hour"],
                                fields["minute"])
    if not (1 <= month <= 12 and 1 <= day <= 31 and hour < 24 and minute < 60):
        raise RouteMessageError("start time not available")
    year = dt.datetime.fromtimestamp(received_utc, tz=dt.UTC).year
    best: float | None = None
    for y in (year - 1, year, year + 1):
        if day > calendar.monthrange(y, month)[1]:
            continue
        t = dt.datetime(y, month, day, hour, minute, tzinfo=dt.UTC).timestamp()
        if best is None or abs(t - received_utc) < abs(best - received_utc):
            best = t
    if best is None:
        raise RouteMessageError(f"no day {day} in month {month}")
    return best


def read_application(bits: str, received_utc: float, mmsi: int,
                     destination: int | None = None, sequence: int = 0,
                     retransmit: bool = False) -> RouteIntent:
    """A :class:`RouteIntent` from the application data ``bits`` (the circular's table)."""
    fields: dict[str, int] = {}
    at = 0
    for name, width in APPLICATION_FIELDS:
        if at + width > len(bits):
            raise RouteMessageError("message too short")
        fields[name] = _get(bits, at, width)
        at += width
    n = fields["waypoint_count"]
    if not 1 <= n <= MAX_WAYPOINTS or at + n * WAYPOINT_BITS > len(bits):
        raise RouteMessageError(f"waypoint count {n} does not match the message")
    waypoints = []
    for i in range(n):
        base = at + i * WAYPOINT_BITS
        lon = _get(bits, base, 28, signed=True) / _MINUTE
        lat = _get(bits, base + 28, 27, signed=True) / _MINUTE
        waypoints.append((lat, lon))
    return RouteIntent(mmsi=mmsi, start_utc=_start_utc(fields, received_utc),
                       duration_min=fields["duration"], waypoints=tuple(waypoints),
                       linkage=fields["linkage"], route_type=fields["route_type"],
                       sender=fields["sender"], destination=destination,
                       sequence=sequence, retransmit=retransmit)


def route_from_message(msg: Any, received_utc: float) -> RouteIntent:
    """The route of a decoded pyais message (:func:`is_route_message`); the waypoints
    are read from the raw bits (pyais's ``waypoints`` property rounds them to 1e-5 deg).

    Raises:
        RouteMessageError: not route information, or fields out of range.
    """
    if not is_route_message(msg):
        raise RouteMessageError("not a route-information message")
    mmsi = int(msg.mmsi)
    if int(msg.msg_type) == 8:
        head = {"linkage": msg.linkage, "sender": msg.sender, "route_type": msg.rtype,
                "month": msg.month, "day": msg.day, "hour": msg.hour, "minute": msg.minute,
                "duration": msg.duration, "waypoint_count": msg.waycount}
        bits = "".join(_put(int(head[name]), width) for name, width in APPLICATION_FIELDS)
        bits += _bytes_bits(msg.waypoints_data, int(msg.waycount) * WAYPOINT_BITS)
        return read_application(bits, received_utc, mmsi)
    return read_application(_bytes_bits(msg.data), received_utc, mmsi,
                            destination=int(msg.dest_mmsi), sequence=int(msg.seqno),
                            retransmit=bool(msg.retransmit))
