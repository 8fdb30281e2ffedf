"""AIS from a file and from live UDP / TCP streams (loopback only, bounded in time)."""

from __future__ import annotations

import math
import socket
import threading
import time
from pathlib import Path

import pytest

from vesselmpc.ais.encoder import position_sentences, static_sentences
from vesselmpc.ais.sources import AisFeed, read_nmea_file, tcp_lines, udp_lines
from vesselmpc.conventions import KNOT
from vesselmpc.errors import ConfigError
from vesselmpc.geodesy import LocalFrame


def _lines(second: int = 10) -> list[str]:
    pos = position_sentences(257000001, 60.01, 5.0, 8.0 * KNOT, math.pi, math.pi, second)
    five = static_sentences(257000001, "FERRY", 60.0, 12.0)[0]
    return [*pos, *five, "$GPRMC,garbage*00", pos[0][:20]]


def test_file_without_times_decodes_and_tracks(tmp_path: Path) -> None:
    path = tmp_path / "rec.nmea"
    path.write_text("\n".join(_lines()) + "\n")
    feed = read_nmea_file(path)
    assert feed.frame.lat0_deg == pytest.approx(60.01, abs=1e-6)
    assert feed.counts.as_dict() == {"lines": 5, "decoded": 2, "bad_checksum": 0,
                                     "malformed": 1, "non_ais": 1, "tracks": 1}
    (track,) = feed.tracker.tracks(0.0)
    assert track.length == 60.0 and track.speed == pytest.approx(8.0 * KNOT, abs=0.03)


def test_missing_file_and_file_without_positions_are_config_errors(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="cannot read"):
        read_nmea_file(tmp_path / "absent.nmea")
    empty = tmp_path / "empty.nmea"
    empty.write_text("$GPGGA,1*00\n")
    with pytest.raises(ConfigError, match="no valid AIS position"):
        read_nmea_file(empty)


def test_udp_stream_on_loopback() -> None:
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    port = sock.getsockname()[1]

    sent: list[float] = []

    def send() -> None:
        out = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        time.sleep(0.1)
        sent.append(time.time())
        for line in _lines(int(sent[0]) % 60):  # stamped now: no latency
            out.sendto(line.encode() + b"\r\n", ("127.0.0.1", port))
        out.close()

    sender = threading.Thread(target=send)
    sender.start()
    feed = AisFeed(LocalFrame(60.0, 5.0))
    started = time.monotonic()
    feed.ingest_stream(udp_lines("127.0.0.1", port, duration=1.0, ready=sock))
    sender.join()
    assert time.monotonic() - started < 60.0  # a safety net: the stream ends on its own
    assert feed.counts.as_dict() == {"lines": 5, "decoded": 2, "bad_checksum": 0,
                                     "malformed": 1, "non_ais": 1, "tracks": 1}
    now = time.time()
    (track,) = feed.tracker.tracks(now)
    # 0.01 deg north, coasting south at 8 kn since the stamped second (1-2 s on a quiet
    # machine, more on a loaded one)
    north, _ = LocalFrame(60.0, 5.0).to_ned(60.01, 5.0)
    coasted = 8.0 * KNOT * (now - math.floor(sent[0]))
    assert north - coasted - 8.0 < track.position[0] < north - coasted + 8.0


def test_tcp_stream_on_loopback_split_across_packets() -> None:
    server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    server.bind(("127.0.0.1", 0))
    server.listen(1)
    port = server.getsockname()[1]
    payload = ("\r\n".join(_lines()) + "\r\n").encode()

    def serve() -> None:
        conn, _ = server.accept()
        for i in range(0, len(payload), 17):  # lines split across segments
            conn.sendall(payload[i:i + 17])
            time.sleep(0.002)
        conn.close()
        server.close()

    thread = threading.Thread(target=serve)
    thread.start()
    feed = AisFeed(LocalFrame(60.0, 5.0))
    feed.ingest_stream(tcp_lines("127.0.0.1", port, duration=3.0))
    thread.join()
    assert feed.counts.as_dict() == {"lines": 5, "decoded": 2, "bad_checksum": 0,
                                     "malformed": 1, "non_ais": 1, "tracks": 1}


def test_tcp_refused_is_a_config_error() -> None:
    probe = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    probe.bind(("127.0.0.1", 0))
    port = probe.getsockname()[1]
    probe.close()  # nothing listens there now
    with pytest.raises(ConfigError, match="cannot connect"):
        list(tcp_lines("127.0.0.1", port, duration=0.5, connect_timeout=0.5))
