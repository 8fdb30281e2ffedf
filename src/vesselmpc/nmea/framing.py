"""NMEA 0183 framing: checksums, rendering through pynmea2, lat/lon fields.

A sentence is ``$`` (or ``!`` for AIS), the talker and type, comma-separated fields,
``*`` and the checksum: two hex digits of the XOR of every character between the
start character and the ``*``. Every sentence vesselmpc writes is checksummed, and
every sentence it reads must carry a checksum that matches.
"""

from __future__ import annotations

import datetime as dt
import math
from collections.abc import Sequence

import pynmea2

TALKER = "VM"
"""Talker of the sentences vesselmpc writes (``VM``: vesselmpc, an integrated
navigation system in the IEC 61162-1 sense)."""
MANUFACTURER = "VMC"
"""Manufacturer code of vesselmpc's proprietary sentences (``$PVMC,...``)."""
MAX_SENTENCE = 82
"""Longest sentence NMEA 0183 allows, characters with ``$`` and ``*hh`` (no CR LF)."""


def checksum(body: str) -> str:
    """The two hex digits of ``body`` (the characters between ``$``/``!`` and ``*``)."""
    value = 0
    for char in body:
        value ^= ord(char)
    return f"{value:02X}"


def talker_sentence(kind: str, fields: Sequence[str], talker: str = TALKER) -> str:
    """``$TTKKK,f1,f2,...*hh`` (pynmea2 renders and checksums)."""
    return str(pynmea2.TalkerSentence(talker, kind, tuple(fields)).render())


def proprietary_sentence(fields: Sequence[str]) -> str:
    """``$PVMC,f1,f2,...*hh`` (pynmea2 renders and checksums)."""
    return str(pynmea2.ProprietarySentence(MANUFACTURER, ["", *fields]).render())


def lat_field(lat_deg: float) -> tuple[str, str]:
    """``(ddmm.mmmmmm, N|S)``: 1e-6 min is 2 mm, finer than any GNSS fix."""
    return _angle(lat_deg, 2), "N" if lat_deg >= 0.0 else "S"


def lon_field(lon_deg: float) -> tuple[str, str]:
    """``(dddmm.mmmmmm, E|W)``."""
    return _angle(lon_deg, 3), "E" if lon_deg >= 0.0 else "W"


def _angle(value_deg: float, width: int) -> str:
    micro = round(abs(value_deg) * 60e6)  # millionths of a minute
    degrees, minutes = divmod(micro, 60_000_000)
    return f"{degrees:0{width}d}{minutes // 1_000_000:02d}.{minutes % 1_000_000:06d}"


def parse_lat_lon(lat: str, lat_dir: str, lon: str, lon_dir: str) -> tuple[float, float] | None:
    """``(lat_deg, lon_deg)`` of NMEA position fields, None when empty or malformed."""
    try:
        lat_deg = _degrees(lat, 2)
        lon_deg = _degrees(lon, 3)
    except ValueError:
        return None
    if lat_dir not in ("N", "S") or lon_dir not in ("E", "W"):
        return None
    lat_deg = -lat_deg if lat_dir == "S" else lat_deg
    lon_deg = -lon_deg if lon_dir == "W" else lon_deg
    if not (math.isfinite(lat_deg) and math.isfinite(lon_deg)) or abs(lat_deg) > 90.0 \
            or abs(lon_deg) > 180.0:
        return None
    return lat_deg, lon_deg


def _degrees(text: str, width: int) -> float:
    if len(text) < width + 2 or not text[:width].isdigit():
        raise ValueError(text)
    minutes = float(text[width:])
    if not 0.0 <= minutes < 60.0:
        raise ValueError(text)
    return int(text[:width]) + minutes / 60.0


def utc_field(seconds_of_day: float) -> str:
    """``hhmmss.ss`` of a time of day (s after midnight UTC)."""
    centi = round((seconds_of_day % 86400.0) * 100.0) % 8_640_000
    hours, rest = divmod(centi, 360_000)
    minutes, rest = divmod(rest, 6000)
    return f"{hours:02d}{minutes:02d}{rest // 100:02d}.{rest % 100:02d}"


def date_field(utc_s: float) -> str:
    """``ddmmyy`` of the UTC date of a POSIX time (s)."""
    return dt.datetime.fromtimestamp(utc_s, tz=dt.UTC).strftime("%d%m%y")


def parse_date(text: str) -> float | None:
    """POSIX s of midnight UTC of a ``ddmmyy`` field (years 80-99: 1980s and 90s,
    else 20yy), None when malformed."""
    if len(text) != 6 or not text.isdigit():
        return None
    day, month, year = int(text[:2]), int(text[2:4]), int(text[4:])
    try:
        date = dt.datetime(year + (1900 if year >= 80 else 2000), month, day, tzinfo=dt.UTC)
    except ValueError:
        return None
    return date.timestamp()


def parse_utc(text: str) -> float | None:
    """Seconds after midnight of an ``hhmmss[.ss]`` field, None when malformed."""
    if len(text) < 6 or not text[:6].isdigit():
        return None
    hours, minutes = int(text[:2]), int(text[2:4])
    try:
        seconds = float(text[4:])
    except ValueError:
        return None
    if hours > 23 or minutes > 59 or not 0.0 <= seconds < 61.0:
        return None
    return hours * 3600.0 + minutes * 60.0 + seconds
