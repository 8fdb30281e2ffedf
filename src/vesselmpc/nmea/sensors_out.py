"""The sentences a ship's sensors send, from its state (software in the loop).

A GNSS receiver (talker ``GP``: ``GGA``, ``RMC``, ``VTG``), a gyro compass (``HE``:
``HDT``) and a rate-of-turn indicator (``TI``: ``ROT``); the inverse of
:mod:`vesselmpc.nmea.own_ship`. Positions to 1e-6 min (2 mm), speed to 0.001 kn,
angles to 0.001 deg, rate of turn to 0.001 deg/min.
"""

from __future__ import annotations

import math

from vesselmpc.conventions import KNOT, FloatArray
from vesselmpc.geodesy import LocalFrame
from vesselmpc.nmea.framing import date_field, lat_field, lon_field, talker_sentence, utc_field


def sensor_sentences(frame: LocalFrame, state: FloatArray, utc_s: float) -> list[str]:
    """GGA, RMC, VTG, HDT, ROT of the state ``[x, y, psi, u, v, r]`` (NED, m, rad,
    m/s, rad/s; ``u``, ``v`` over ground) at UTC ``utc_s`` (POSIX s: the time of day
    in every sentence, the date in RMC)."""
    north, east, psi, u, v, r = (float(value) for value in state[:6])
    lat, lon = frame.to_geodetic(north, east)
    v_north = u * math.cos(psi) - v * math.sin(psi)
    v_east = u * math.sin(psi) + v * math.cos(psi)
    sog_kn = f"{math.hypot(v_north, v_east) / KNOT:.3f}"
    cog_deg = f"{math.degrees(math.atan2(v_east, v_north)) % 360.0:.3f}"
    time = utc_field(utc_s)
    position = [*lat_field(lat), *lon_field(lon)]
    return [
        talker_sentence("GGA", [time, *position, "1", "12", "0.8", "0.0", "M", "0.0", "M",
                                "", ""], talker="GP"),
        talker_sentence("RMC", [time, "A", *position, sog_kn, cog_deg, date_field(utc_s), "", "",
                                "A"], talker="GP"),
        talker_sentence("VTG", [cog_deg, "T", "", "M", sog_kn, "N",
                                f"{float(sog_kn) * 1.852:.3f}", "K", "A"], talker="GP"),
        talker_sentence("HDT", [f"{math.degrees(psi) % 360.0:.3f}", "T"], talker="HE"),
        talker_sentence("ROT", [f"{math.degrees(r) * 60.0:.3f}", "A"], talker="TI"),
    ]
