"""The sentences the live controller writes, and the command sentence read back.

Field by field in docs/live.md. Angles go out in degrees true, rates in deg/min,
distances in nautical miles as NMEA 0183 has them; the proprietary ``$PVMC,CMD``
carries the NMPC's command exactly (shortest round-trip decimal of each float).

- ``HTC`` heading/track control command: the heading to steer and rate of turn the
  NMPC's plan holds one sample ahead, in heading-control mode (``H``);
- ``APB``, ``XTE``: the cross-track error from the route's active leg and the
  bearing to its end waypoint;
- ``RTE`` and ``WPL``: a route as waypoints (the nominal route and the planned
  manoeuvre);
- ``ALR``: an alarm's state (:data:`ALARMS`);
- ``TXT``: a line of text for the navigator (the planner's reason);
- ``$PVMC,CMD``: ``[tau_u, tau_r]`` and how it was obtained; ``$PVMC,STA``: the status.

There is no ``ROR`` (rudder order): the vessel model's input is a yaw moment, not a
rudder angle, and ``$PVMC,CMD`` carries it exactly.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import pynmea2

from vesselmpc.nmea.framing import (
    MANUFACTURER,
    MAX_SENTENCE,
    lat_field,
    lon_field,
    proprietary_sentence,
    talker_sentence,
    utc_field,
)

NM = 1852.0
"""Metres per nautical mile."""
ALARMS = {
    "engaged": (1, "COLLISION AVOIDANCE ENGAGED"),
    "fail_safe": (2, "FAIL-SAFE ACTION APPLIED"),
    "sensor_lost": (3, "OWN SHIP POSITION LOST: DEAD RECKONING"),
    "deadline": (4, "CONTROL STEP MISSED ITS DEADLINE"),
    "intent_mismatch": (5, "TARGET LEFT ITS BROADCAST ROUTE"),
}
"""Alarm name -> (ALR identifier, text)."""
STATUS_CODES = {"ok": "O", "rescued": "R", "fallback": "F", "last_resort": "L",
                "boxed_in": "B", "fail_safe": "S"}
"""How a command was obtained -> its one-letter code in ``$PVMC,CMD``."""
_STATUS_OF = {code: name for name, code in STATUS_CODES.items()}


def _deg(angle_rad: float) -> str:
    return f"{math.degrees(angle_rad) % 360.0:.1f}"


def htc(heading: float, rate: float, track: float) -> str:
    """``$VMHTC``: heading to steer ``heading`` (rad), rate of turn ``rate`` (rad/s),
    track ``track`` (rad); heading-control mode, turn by rate."""
    return talker_sentence("HTC", ["V", "", "", "H", "T", "", "", "",
                                   f"{math.degrees(rate) * 60.0:.1f}", _deg(heading), "",
                                   _deg(track), "T"])


@dataclass(frozen=True)
class Leg:
    """The route's active leg as the own ship sees it."""

    cross_track: float
    """m, + the own ship is to starboard of the leg."""
    origin_bearing: float
    """Course of the leg, rad."""
    bearing_to_end: float
    """From the own ship to the leg's end, rad."""
    end_id: str
    arrived: bool


def apb(leg: Leg, heading_to_steer: float) -> str:
    """``$VMAPB``: autopilot sentence B for ``leg``."""
    side = "L" if leg.cross_track > 0.0 else "R"
    return talker_sentence("APB", [
        "A", "A", f"{abs(leg.cross_track) / NM:.3f}", side, "N",
        "A" if leg.arrived else "V", "V", _deg(leg.origin_bearing), "T", leg.end_id,
        _deg(leg.bearing_to_end), "T", _deg(heading_to_steer), "T", "A"])


def xte(leg: Leg) -> str:
    """``$VMXTE``: the cross-track error of ``leg`` and the side to steer."""
    side = "L" if leg.cross_track > 0.0 else "R"
    return talker_sentence("XTE", ["A", "A", f"{abs(leg.cross_track) / NM:.3f}", side, "N",
                                   "A"])


def route(name: str, waypoints: Sequence[tuple[str, float, float]],
          working: bool = False) -> list[str]:
    """``$VMRTE`` sentences (as many as the ids need) then one ``$VMWPL`` per
    waypoint ``(id, lat_deg, lon_deg)``; ``working``: the route in use (``w``),
    else complete (``c``)."""
    ids = [wp[0] for wp in waypoints]
    groups: list[list[str]] = [[]]
    head = len(f"$VMRTE,9,9,c,{name}") + 3
    for wid in ids:
        if head + sum(len(i) + 1 for i in groups[-1]) + len(wid) + 1 > MAX_SENTENCE:
            groups.append([])
        groups[-1].append(wid)
    out = [talker_sentence("RTE", [str(len(groups)), str(i + 1), "w" if working else "c",
                                   name, *group]) for i, group in enumerate(groups)]
    for wid, lat, lon in waypoints:
        out.append(talker_sentence("WPL", [*lat_field(lat), *lon_field(lon), wid]))
    return out


def alr(name: str, active: bool, utc_s: float) -> str:
    """``$VMALR``: alarm ``name`` (:data:`ALARMS`) at UTC time of day ``utc_s``."""
    number, text = ALARMS[name]
    return talker_sentence("ALR", [utc_field(utc_s), f"{number:03d}", "A" if active else "V",
                                   "V", text])


def txt(text: str, ident: int = 1) -> list[str]:
    """``$VMTXT`` sentences carrying ``text`` (printable ASCII, 61 characters each)."""
    clean = "".join(c if 32 <= ord(c) < 127 and c not in "$!*,\\^~" else " " for c in text)
    chunks = [clean[i:i + 61] for i in range(0, max(len(clean), 1), 61)][:99]
    return [talker_sentence("TXT", [f"{len(chunks):02d}", f"{i + 1:02d}", f"{ident:02d}",
                                    chunk]) for i, chunk in enumerate(chunks)]


@dataclass(frozen=True)
class Command:
    """An NMPC command as ``$PVMC,CMD`` carries it."""

    t: float
    """The step's time on the live clock, s."""
    step: int
    tau_u: float
    """Surge force, N."""
    tau_r: float
    """Yaw moment, N·m."""
    status: str
    """How it was obtained (a key of :data:`STATUS_CODES`)."""


def command(cmd: Command) -> str:
    """``$PVMC,CMD,t,step,tau_u,tau_r,code``: the exact command."""
    return proprietary_sentence(["CMD", f"{cmd.t:.3f}", str(cmd.step), repr(float(cmd.tau_u)),
                                 repr(float(cmd.tau_r)), STATUS_CODES[cmd.status]])


def parse_command(line: str) -> Command | None:
    """The command of a ``$PVMC,CMD`` line, None if it is not one (or its checksum is
    bad)."""
    try:
        msg = pynmea2.parse(line.strip(), check=True)
    except (pynmea2.ParseError, ValueError):
        return None
    if not isinstance(msg, pynmea2.ProprietarySentence) or msg.manufacturer != MANUFACTURER:
        return None
    data = list(msg.data)
    if data and data[0] == "":
        data = data[1:]
    if len(data) != 6 or data[0] != "CMD" or data[5] not in _STATUS_OF:
        return None
    try:
        values = float(data[1]), int(data[2]), float(data[3]), float(data[4])
    except ValueError:
        return None
    if not all(math.isfinite(v) for v in values):
        return None
    return Command(values[0], values[1], values[2], values[3], _STATUS_OF[data[5]])


def status(t: float, step: int, mode: str, misses: int, latency_ms: float, targets: int,
           lines: int, rejected: int, dropped: int, flagged: int = 0) -> str:
    """``$PVMC,STA``: time (s), step, mode (``C`` controlling, ``D`` dead reckoning,
    ``S`` fail-safe, ``W`` waiting for a fix), deadline misses, the last step's
    fix-to-command latency (ms), targets given to the controller, lines read, lines
    rejected (malformed, bad checksum, over-long), lines dropped (flood), targets
    flagged for leaving their broadcast route (``[intent]``)."""
    return proprietary_sentence(["STA", f"{t:.1f}", str(step), mode, str(misses),
                                 f"{latency_ms:.1f}", str(targets), str(lines), str(rejected),
                                 str(dropped), str(flagged)])
