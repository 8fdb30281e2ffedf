"""NMEA 0183 codec: sensor sentences round trip, checksums, every line counted, the
orders parse back with pynmea2, the AIS table stays bounded."""

from __future__ import annotations

import math

import numpy as np
import pynmea2
import pytest

from vesselmpc.ais.encoder import position_sentences
from vesselmpc.ais.tracker import TrackerConfig
from vesselmpc.geodesy import LocalFrame
from vesselmpc.nmea import orders
from vesselmpc.nmea.framing import checksum, parse_lat_lon, parse_utc, utc_field
from vesselmpc.nmea.reader import MAX_LINE, NmeaReader
from vesselmpc.nmea.sensors_out import sensor_sentences

FRAME = LocalFrame(59.0, 10.5)


def _reader(max_tracks: int = 50) -> NmeaReader:
    return NmeaReader(FRAME, TrackerConfig(max_tracks=max_tracks))


def test_sensor_sentences_round_trip_the_state() -> None:
    state = np.array([1234.5, -567.8, 2.5, 5.2, -0.3, 0.01])
    reader = _reader()
    kinds = [reader.feed(s.encode(), 10.0, 10.0, 0.0) for s in sensor_sentences(FRAME, state,
                                                                            45296.37)]
    assert kinds == ["GGA", "RMC", "VTG", "HDT", "ROT"]
    measured = reader.own.state(10.0)
    assert measured is not None
    assert np.allclose(measured[:2], state[:2], atol=0.01)
    assert np.allclose(measured[2:], state[2:], atol=1e-3)
    assert reader.own.utc == pytest.approx(45296.37)
    # dead reckoning: one second later along the velocity over ground and the turn
    later = reader.own.state(11.0)
    assert later is not None
    v_north = 5.2 * math.cos(2.5) + 0.3 * math.sin(2.5)
    assert later[0] - measured[0] == pytest.approx(v_north, abs=1e-3)
    assert later[2] - measured[2] == pytest.approx(0.01, abs=1e-4)


def test_every_written_sentence_is_checksummed_and_parses() -> None:
    leg = orders.Leg(cross_track=120.0, origin_bearing=0.3, bearing_to_end=0.35,
                     end_id="WP02", arrived=False)
    lines = [orders.htc(0.5, 0.01, 0.4), orders.apb(leg, 0.45), orders.xte(leg),
             orders.alr("fail_safe", True, 3600.0), *orders.txt("give way, T1"),
             *orders.route("VMROUTE", [(f"WP{i:02d}", 59.0 + 0.01 * i, 10.5)
                                       for i in range(15)]),
             orders.status(12.0, 3, "C", 0, 4.2, 3, 100, 1, 0)]
    for line in lines:
        assert len(line) <= 82, line
        body, given = line[1:].split("*")
        assert checksum(body) == given
        if "HTC" not in line and "ALR" not in line:  # types pynmea2 does not know
            pynmea2.parse(line, check=True)  # raises on a bad checksum
    apb = pynmea2.parse(lines[1])
    assert apb.dir_steer == "L" and float(apb.cross_track_err_mag) == pytest.approx(
        120.0 / 1852.0, abs=1e-3)
    alr = lines[3].split(",")
    assert alr[2:4] == ["002", "A"]
    rte = [line for line in lines if "RTE" in line]
    ids = [i for line in rte for i in line.split("*")[0].split(",")[5:]]
    assert ids == [f"WP{i:02d}" for i in range(15)]  # split over sentences, none lost


def test_the_command_sentence_carries_the_floats_exactly() -> None:
    cmd = orders.Command(12.5, 3, -123456.78901234567, 1.2345678901234567e6, "rescued")
    back = orders.parse_command(orders.command(cmd))
    assert back == cmd
    bad = orders.command(cmd)[:-2] + "00"
    assert orders.parse_command(bad) is None
    assert orders.parse_command("$GPGGA,garbage") is None


def test_fields() -> None:
    assert parse_lat_lon("5900.600000", "N", "01030.000000", "W") == pytest.approx(
        (59.01, -10.5))
    assert parse_lat_lon("59xx", "N", "01030.0", "E") is None
    assert parse_lat_lon("5960.0", "N", "01030.0", "E") is None
    assert parse_utc(utc_field(45296.37)) == pytest.approx(45296.37)
    assert parse_utc("256000") is None


def test_hostile_lines_are_counted_never_raised() -> None:
    reader = _reader()
    good = sensor_sentences(FRAME, np.array([0.0, 0.0, 0.0, 5.0, 0.0, 0.0]), 0.0)[0]
    lines = [b"\xff\xfe garbage \x00", b"x" * (MAX_LINE + 1), good[:-2].encode() + b"00",
             b"$GPGGA,no checksum", b"$GPZDA,123456.00,01,01,2025,00,00*" +
             checksum("GPZDA,123456.00,01,01,2025,00,00").encode(),
             b"$HETHS,361.0,A*" + checksum("HETHS,361.0,A").encode(),
             b"$HETHS,12.5,V*" + checksum("HETHS,12.5,V").encode(),
             b"!AIVDM,1,1,,A,garbage,0*00", b"   ", good.encode()]
    for line in lines:
        reader.feed(line, 1.0, 1.0, 0.0)
    c = reader.counts
    assert (c.lines, c.malformed, c.over_long, c.bad_checksum, c.unsupported) == (9, 2, 1, 1, 1)
    assert (c.own_ship, c.ais) == (3, 1)
    assert reader.own.counts.invalid == 2 and reader.own.counts.position == 1
    assert reader.ais.counts.bad_checksum + reader.ais.counts.malformed == 1


def test_ths_heading() -> None:
    reader = _reader()
    body = "HETHS,90.0,A"
    assert reader.feed(f"${body}*{checksum(body)}".encode(), 0.0, 0.0, 0.0) == "THS"
    assert reader.own.heading is not None
    assert reader.own.heading[0] == pytest.approx(math.pi / 2)


def test_thousands_of_mmsis_keep_the_table_bounded() -> None:
    reader = _reader(max_tracks=50)
    for i in range(3000):
        for line in position_sentences(200000000 + i, 59.0 + (i % 50) * 1e-4, 10.5, 3.0, 0.5,
                                       0.5, i % 60):
            reader.feed(line.encode(), float(i), float(i), 0.0)
    tracker = reader.ais.tracker
    assert len(tracker) == 50
    assert tracker.stats.evicted == 3000 - 50 and tracker.stats.started == 3000
    assert not tracker.ever_tracked  # counted, not kept
    assert reader.ais.counts.tracks == 3000
    assert tracker.mmsis[-1] == 200000000 + 2999  # the newest kept, the oldest evicted


def test_vdo_gives_the_own_position_until_gnss_arrives() -> None:
    reader = _reader()
    for line in position_sentences(257000000, 59.001, 10.5, 5.0, 0.0, 0.0, 0):
        vdo = line.replace("!AIVDM", "!AIVDO")
        body = vdo[1:vdo.index("*")]
        assert reader.feed(f"!{body}*{checksum(body)}".encode(), 0.0, 0.0, 1.0) == "VDO"
    assert reader.own.position is not None
    assert reader.own.position[0] == pytest.approx(111.4, abs=1.0)
    assert len(reader.ais.tracker) == 0  # the own ship is never a target
