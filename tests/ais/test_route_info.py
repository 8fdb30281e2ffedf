"""Route-information messages (IMO SN.1/Circ.289) through pyais.

The expected bit strings are written out field by field from the circular's table
("Route information", broadcast FI 27 and addressed FI 28: Message Linkage ID 10 bits,
Sender classification 3, Route type 5, start month 4, day 5, hour 5, minute 6, Duration
18, Number of waypoints 5, then per waypoint longitude 28 and latitude 27 bits in
1/10 000 min), after the ITU-R M.1371 headers of messages 8 and 6.
"""

from __future__ import annotations

import datetime as dt

import pytest
from pyais import decode
from pyais.messages import MessageType6Default, MessageType8Dac1Fid27

from vesselmpc.ais.decoder import AisDecoder
from vesselmpc.ais.route_info import (
    RouteIntent,
    RouteMessageError,
    encode_route,
    route_from_message,
)

START = dt.datetime(2024, 5, 6, 12, 54, tzinfo=dt.UTC).timestamp()
# waypoints on the 1/10 000 min grid (so that the round trip is exact): lat, lon deg
CODES = [(35256000, 6294000), (35256674, 6300720), (-20100000, -42150000)]
WAYPOINTS = tuple((lat / 600000.0, lon / 600000.0) for lat, lon in CODES)


def _bits(value: int, width: int) -> str:
    return format(value & ((1 << width) - 1), f"0{width}b")


def _expected_application(linkage: int, duration: int) -> str:
    # the circular's table, field by field
    bits = (_bits(linkage, 10) + _bits(0, 3) + _bits(5, 5)  # linkage, sender ship, type 5
            + _bits(5, 4) + _bits(6, 5) + _bits(12, 5) + _bits(54, 6)  # 6 May 12:54 UTC
            + _bits(duration, 18) + _bits(len(CODES), 5))
    for lat, lon in CODES:
        bits += _bits(lon, 28) + _bits(lat, 27)
    return bits


def _payload_bits(sentences: list[str]) -> str:
    """De-armour the six-bit payload of (single-sentence) NMEA lines by hand."""
    (line,) = sentences
    fields = line.split(",")
    payload, fill = fields[5], int(fields[6].split("*")[0])
    bits = ""
    for ch in payload:
        v = ord(ch) - 48
        if v > 40:
            v -= 8
        bits += format(v, "06b")
    return bits[:len(bits) - fill] if fill else bits


def test_broadcast_matches_the_circulars_table_and_round_trips_through_pyais() -> None:
    intent = RouteIntent(mmsi=257900001, start_utc=START, duration_min=12,
                         waypoints=WAYPOINTS, linkage=7)
    sentences = encode_route(intent)
    header = _bits(8, 6) + _bits(0, 2) + _bits(257900001, 30) + _bits(0, 2) \
        + _bits(1, 10) + _bits(27, 6)
    assert _payload_bits(sentences) == header + _expected_application(7, 12)
    msg = decode(*sentences)
    assert isinstance(msg, MessageType8Dac1Fid27)
    assert (msg.mmsi, msg.dac, msg.fid, msg.linkage, msg.sender, msg.rtype) == \
        (257900001, 1, 27, 7, 0, 5)
    assert (msg.month, msg.day, msg.hour, msg.minute, msg.duration, msg.waycount) == \
        (5, 6, 12, 54, 12, 3)
    for got, (lat, lon) in zip(msg.waypoints, WAYPOINTS, strict=True):
        assert got["lat"] == pytest.approx(lat, abs=1e-5)  # pyais rounds to 1e-5 deg
        assert got["lon"] == pytest.approx(lon, abs=1e-5)
    back = route_from_message(msg, START + 90.0)
    assert back == intent  # every field, the waypoints exactly


def test_addressed_form_matches_the_table_and_round_trips() -> None:
    intent = RouteIntent(mmsi=257900000, start_utc=START, duration_min=262142,
                         waypoints=WAYPOINTS, linkage=1023, destination=257900001,
                         sequence=3, retransmit=True)
    sentences = encode_route(intent)
    header = (_bits(6, 6) + _bits(0, 2) + _bits(257900000, 30) + _bits(3, 2)
              + _bits(257900001, 30) + _bits(1, 1) + _bits(0, 1) + _bits(1, 10)
              + _bits(28, 6))
    assert _payload_bits(sentences) == header + _expected_application(1023, 262142)
    msg = decode(*sentences)
    assert isinstance(msg, MessageType6Default)
    assert (msg.dac, msg.fid, msg.dest_mmsi, msg.seqno, msg.retransmit) == \
        (1, 28, 257900001, 3, True)
    assert route_from_message(msg, START - 30.0) == intent


def test_the_receiver_keeps_routes_and_counts_them_as_decoded() -> None:
    intent = RouteIntent(mmsi=257900002, start_utc=START, duration_min=3,
                         waypoints=WAYPOINTS[:2])
    decoder = AisDecoder()
    assert decoder.feed(encode_route(intent)[0], START + 5.0) == []  # no position report
    assert decoder.counts.decoded == 1
    ((received, route),) = decoder.take_routes()
    assert received == START + 5.0 and route == intent
    assert decoder.take_routes() == []


def test_waypoint_times_are_equal_steps_over_the_duration() -> None:
    intent = RouteIntent(mmsi=1, start_utc=START, duration_min=4, waypoints=WAYPOINTS)
    assert intent.waypoint_times() == (START, START + 120.0, START + 240.0)


def test_the_start_year_is_the_one_nearest_the_reception() -> None:
    new_year = dt.datetime(2024, 12, 31, 23, 59, tzinfo=dt.UTC).timestamp()
    intent = RouteIntent(mmsi=1, start_utc=new_year, duration_min=5, waypoints=WAYPOINTS)
    msg = decode(*encode_route(intent))
    received_next_year = dt.datetime(2025, 1, 1, 0, 1, tzinfo=dt.UTC).timestamp()
    assert route_from_message(msg, received_next_year).start_utc == new_year


@pytest.mark.parametrize("bad", [
    {"waypoints": ()},
    {"waypoints": WAYPOINTS * 6},  # 18 > 16
    {"start_utc": START + 30.0},  # not a whole minute
    {"duration_min": 262144},
    {"waypoints": ((91.0, 0.0), (0.0, 0.0))},
])
def test_a_message_out_of_the_table_is_refused(bad: dict[str, object]) -> None:
    args: dict[str, object] = {"mmsi": 1, "start_utc": START, "duration_min": 5,
                               "waypoints": WAYPOINTS, **bad}
    with pytest.raises(RouteMessageError):
        RouteIntent(**args)  # type: ignore[arg-type]
