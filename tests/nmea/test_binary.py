"""BBM and ABM (IEC 61162-1): the own route handed to the transponder, over a real
localhost socket; read back with its checksum, the transponder's AIS message decoded by
pyais; a route addressed to another station is counted and ignored."""

from __future__ import annotations

import datetime as dt
import socket

import pytest
from pyais import decode

from vesselmpc.ais.route_info import (
    RouteIntent,
    RouteMessageError,
    encode_route,
    route_from_binary,
    route_from_message,
    waypoint_codes,
)
from vesselmpc.ais.tracker import TrackerConfig
from vesselmpc.errors import ConfigError
from vesselmpc.geodesy import LocalFrame
from vesselmpc.live.intent import LiveIntent
from vesselmpc.live.sockets import LineOutputs
from vesselmpc.nmea.binary import BinaryReader, route_sentences, transponder_sentences
from vesselmpc.nmea.framing import MAX_SENTENCE, checksum
from vesselmpc.nmea.reader import NmeaReader
from vesselmpc.planning.received_routes import IntentSettings

START = dt.datetime(2024, 5, 6, 12, 54, tzinfo=dt.UTC).timestamp()
CODES = [(35256000 + 700 * i, 6294000 + 900 * i) for i in range(8)]  # 1/10 000 min
WAYPOINTS = tuple((lat / 600000.0, lon / 600000.0) for lat, lon in CODES)
OWN = 257900000


def _intent(destination: int | None = None, mmsi: int = OWN) -> RouteIntent:
    return RouteIntent(mmsi=mmsi, start_utc=START, duration_min=10, waypoints=WAYPOINTS,
                       linkage=7, destination=destination, sequence=2)


def _over_udp(lines: list[str]) -> list[str]:
    """``lines`` sent by the live runtime's output to a localhost UDP port, as read."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as recv:
        recv.bind(("127.0.0.1", 0))
        recv.settimeout(5.0)
        out = LineOutputs([f"udp://127.0.0.1:{recv.getsockname()[1]}"])
        try:
            out.send(lines)
            data = recv.recv(65535).decode("ascii")
        finally:
            out.close()
    return [line for line in data.split("\r\n") if line]


def _same(a: RouteIntent, b: RouteIntent) -> None:
    assert waypoint_codes(a) == waypoint_codes(b)
    for name in ("mmsi", "start_utc", "duration_min", "linkage", "route_type", "sender",
                 "destination"):
        assert getattr(a, name) == getattr(b, name), name


@pytest.mark.parametrize("destination", [None, 257900001], ids=["BBM", "ABM"])
def test_the_route_for_the_transponder_round_trips_over_a_socket(destination: int | None,
                                                                  ) -> None:
    sent = route_sentences(_intent(destination), sequence=3)
    kind = "BBM" if destination is None else "ABM"
    assert len(sent) == 2  # 8 waypoints: 16 + 61 + 440 bits, two sentences
    for i, line in enumerate(sent):
        assert line.startswith(f"!VM{kind},2,{i + 1},3,") and len(line) <= MAX_SENTENCE
        assert line[-2:] == checksum(line[1:-3])
        fields = line[1:-3].split(",")
        if kind == "ABM":
            assert fields[4:7] == ["257900001", "3", "6"]  # destination, both channels, msg 6
        else:
            assert fields[4:6] == ["3", "8"]  # both channels, message 8
        assert fields[-1] == ("0" if i == 0 else str((-(16 + 61 + 8 * 55)) % 6))
    reader = BinaryReader()
    got = [reader.feed(line) for line in _over_udp(sent)]
    assert got[0] is None and got[1] is not None
    message = got[1]
    assert message.kind == kind and message.message_id == (8 if kind == "BBM" else 6)
    assert message.destination == destination and message.sequence == 3
    _same(route_from_binary(message.bits, OWN, START, destination, message.sequence),
          _intent(destination))
    # what the transponder transmits: its header, the same data; pyais decodes it
    (ais,) = [decode(*transponder_sentences(message, OWN, own=False))]
    assert ais.msg_type == (8 if kind == "BBM" else 6) and ais.mmsi == OWN
    _same(route_from_message(ais, START), _intent(destination))


def test_a_bad_checksum_or_a_missing_part_is_counted_not_read() -> None:
    first, second = route_sentences(_intent(), sequence=1)
    reader = BinaryReader()
    assert reader.feed(first[:-2] + "00") is None
    assert reader.counts.bad_checksum == 1
    assert reader.feed(second) is None  # its first part never came
    assert reader.counts.malformed == 1 and reader.counts.messages == 0
    assert reader.feed("$VMTXT,01,01,01,hello*00") is None  # not BBM/ABM: not counted
    assert reader.counts.sentences == 2


def test_a_route_addressed_to_another_station_is_counted_and_ignored() -> None:
    frame = LocalFrame(58.76, 10.49)
    intent = LiveIntent(IntentSettings(), frame, OWN, str, None)
    near = tuple(frame.to_geodetic(100.0 * i, 50.0 * i) for i in range(8))
    routes = [RouteIntent(mmsi=257900001, start_utc=START, duration_min=10, waypoints=near,
                          destination=dest) for dest in (None, OWN, 257900002)]
    routes.append(RouteIntent(mmsi=OWN, start_utc=START, duration_min=10, waypoints=near))
    reader = NmeaReader(frame, TrackerConfig())  # the live runtime's input, AIS and all
    for route in routes:
        for line in encode_route(route):
            reader.feed(line.encode(), 5.0, START + 5.0, 0.0)
    assert reader.counts.ais == sum(len(encode_route(r)) for r in routes)
    routes.append(RouteIntent(mmsi=257900003, start_utc=START, duration_min=10,
                              waypoints=near))  # a ship not heard
    for line in encode_route(routes[-1]):
        reader.feed(line.encode(), 5.0, START + 5.0, 0.0)
    intent.take(reader.ais.decoder.take_routes(), START, lambda mmsi: mmsi == 257900001)
    assert intent.counts == {"routes_received": 2, "not_addressed": 1, "not_tracked": 1,
                             "own_echo": 1, "messages_sent": 0, "sentences_sent": 0}
    route = intent.routes.routes["257900001"]
    assert route.received == pytest.approx(5.0) and route.t[0] == pytest.approx(0.0)
    assert route.position[3] == pytest.approx([300.0, 150.0], abs=0.5)


def test_the_most_waypoints_a_setting_allows_fit_both_forms() -> None:
    many = tuple((58.0 + 0.001 * i, 10.0) for i in range(15))
    for destination in (None, 257900001):
        intent = RouteIntent(mmsi=OWN, start_utc=START, duration_min=10, waypoints=many,
                             destination=destination)
        assert len(route_sentences(intent, 0)) <= 9
    with pytest.raises(ConfigError):
        IntentSettings(waypoints=16)
    sixteen = RouteIntent(mmsi=OWN, start_utc=START, duration_min=10,
                          waypoints=(*many, (58.1, 10.0)), destination=257900001)
    with pytest.raises(RouteMessageError):  # 957 bits of data: more than five slots
        route_sentences(sixteen, 0)
