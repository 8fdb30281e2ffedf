"""One NMEA 0183 line in: to the own ship's sensors or to AIS, every line counted.

Each non-blank line lands in exactly one bucket of :class:`LineCounts`:
``over_long`` (longer than :data:`MAX_LINE`: cut by the stream reader),
``malformed`` (not ASCII, no ``$``/``!`` start, no ``*hh`` checksum, fields pynmea2
cannot parse), ``bad_checksum``, ``unsupported`` (a valid sentence of a type not
read), ``own_ship`` (GGA, RMC, VTG, HDT, THS, ROT: used, or rejected for an invalid
status, :class:`~vesselmpc.nmea.own_ship.SensorCounts`) or ``ais`` (``!..VDM``,
``!..VDO`` and tag blocks: handed to :class:`vesselmpc.ais.AisFeed`, which counts
them in turn, :class:`vesselmpc.ais.AisCounts`).
"""

from __future__ import annotations

import re
from dataclasses import asdict, dataclass

import pynmea2

from vesselmpc.ais.reports import PositionReport
from vesselmpc.ais.sources import AisFeed
from vesselmpc.ais.tracker import TrackerConfig
from vesselmpc.geodesy import LocalFrame
from vesselmpc.nmea.framing import checksum
from vesselmpc.nmea.own_ship import OWN_SHIP_TYPES, OwnShipSensors

MAX_LINE = 256
"""Longest line accepted, bytes (an NMEA sentence is at most 82 characters; an AIS
sentence with an NMEA 4.10 tag block may be longer)."""
_TALKER = re.compile(r"^\$([A-Z0-9]{2})([A-Z]{3}),(.*)\*([0-9A-Fa-f]{2})$")


@dataclass
class LineCounts:
    """What became of the lines read (the module docstring)."""

    lines: int = 0
    over_long: int = 0
    malformed: int = 0
    bad_checksum: int = 0
    unsupported: int = 0
    own_ship: int = 0
    ais: int = 0

    def as_dict(self) -> dict[str, int]:
        return asdict(self)


class NmeaReader:
    """The own ship's sensors and the AIS feed of one live run.

    Args:
        frame: the local NED frame positions are given in.
        tracker: the AIS tracker's settings (its table bounded by ``max_tracks``).
    """

    def __init__(self, frame: LocalFrame, tracker: TrackerConfig) -> None:
        self.own = OwnShipSensors(frame)
        self.ais = AisFeed(frame, tracker)
        self.counts = LineCounts()

    def feed(self, line: bytes, t: float, ais_time: float, wall: float) -> str | None:
        """Take one line that arrived at ``t`` (live clock, s; ``ais_time`` the same
        instant on the AIS tracker's UTC-based clock, s; ``wall`` its
        ``time.monotonic()``). Returns the own-ship sentence type it updated
        (``"GGA"``...), ``"VDO"``, or None."""
        stripped = line.strip()
        if not stripped:
            return None
        self.counts.lines += 1
        if len(line) > MAX_LINE:
            self.counts.over_long += 1
            return None
        try:
            text = stripped.decode("ascii")
        except UnicodeDecodeError:
            self.counts.malformed += 1
            return None
        if text.startswith("!") or text.startswith("\\"):
            self.counts.ais += 1
            return self._ais(text, t, ais_time, wall)
        match = _TALKER.match(text)
        if match is None:
            self.counts.malformed += 1
            return None
        _, kind, fields, given = match.groups()
        if checksum(text[1:text.rindex("*")]) != given.upper():
            self.counts.bad_checksum += 1
            return None
        if kind not in OWN_SHIP_TYPES:
            self.counts.unsupported += 1
            return None
        data = fields.split(",")
        if kind != "THS":  # pynmea2 has no THS: its two fields are read as they are
            try:
                data = list(pynmea2.parse(text, check=True).data)
            except (pynmea2.ParseError, ValueError):
                self.counts.malformed += 1
                return None
        self.counts.own_ship += 1
        return kind if self.own.ingest(kind, data, t, wall) else None

    def _ais(self, text: str, t: float, ais_time: float, wall: float) -> str | None:
        used = None
        for report in self.ais.ingest(text, ais_time):
            if report.own and isinstance(report, PositionReport):
                before = self.own.fix_wall
                self.own.ingest_vdo(report, t, wall)
                if self.own.fix_wall != before:
                    used = "VDO"
        return used
