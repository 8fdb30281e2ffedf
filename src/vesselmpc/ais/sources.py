"""Where AIS lines come from: a recorded file, a UDP port, a TCP server.

pyais' own streams (``FileReaderStream``, ``UDPReceiver``, ``TCPConnection``) skip bad
lines silently; vesselmpc needs to count them, so the sockets here hand raw lines to
:class:`~vesselmpc.ais.decoder.AisDecoder`. Network reads are bounded in time
(``duration``) and stamp each line with its arrival time (``time.time()``) unless the
line carries its own.
"""

from __future__ import annotations

import dataclasses
import socket
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from vesselmpc.ais.decoder import AisCounts, AisDecoder
from vesselmpc.ais.reports import PositionReport, Report
from vesselmpc.ais.tracker import AisTracker, TrackerConfig
from vesselmpc.errors import ConfigError
from vesselmpc.geodesy import LocalFrame

MAX_LINE = 4096
"""Longest line kept from a stream, bytes (an NMEA sentence is at most 82)."""


def file_lines(path: str | Path) -> Iterator[bytes]:
    """The lines of a recorded NMEA file (bytes; ``error:`` if it cannot be read)."""
    file = Path(path)
    try:
        with file.open("rb") as handle:
            yield from handle
    except OSError as exc:
        raise ConfigError(str(file), f"cannot read the NMEA file: {exc.strerror}") from None


def _received(sock: socket.socket, end: float, size: int,
              stream: bool) -> Iterator[tuple[bytes, float]]:
    """What ``sock`` receives until the monotonic time ``end`` (s), each chunk with its
    arrival time (s); a stream ends early when the peer closes it (an empty read)."""
    while (left := end - time.monotonic()) > 0.0:
        sock.settimeout(left)
        try:
            data = sock.recv(size)
        except TimeoutError:
            return
        if stream and not data:
            return
        yield data, time.time()


def udp_lines(host: str, port: int, duration: float,
              ready: socket.socket | None = None) -> Iterator[tuple[bytes, float]]:
    """Lines of the datagrams arriving on ``host:port`` for ``duration`` s, with their
    arrival time (s). ``ready``: an already bound socket to read instead."""
    sock = ready or socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        if ready is None:
            sock.bind((host, port))
        for data, arrived in _received(sock, time.monotonic() + duration, 65535, stream=False):
            for line in data.splitlines():
                yield line[:MAX_LINE], arrived
    finally:
        sock.close()


def tcp_lines(host: str, port: int, duration: float,
              connect_timeout: float = 5.0) -> Iterator[tuple[bytes, float]]:
    """Lines read from a TCP server at ``host:port`` for ``duration`` s (or until it
    closes), with their arrival time (s)."""
    end = time.monotonic() + duration
    try:
        sock = socket.create_connection((host, port), timeout=connect_timeout)
    except OSError as exc:
        raise ConfigError(f"tcp://{host}:{port}", f"cannot connect: {exc}") from None
    buffer = b""
    try:
        for data, arrived in _received(sock, end, 4096, stream=True):
            buffer += data
            *lines, buffer = buffer.split(b"\n")
            for line in lines:
                yield line[:MAX_LINE], arrived
            buffer = buffer[-MAX_LINE:]
        if buffer.strip():
            yield buffer[:MAX_LINE], time.time()
    finally:
        sock.close()


@dataclass
class AisFeed:
    """Decoder and tracker together: lines in, tracks and counts out."""

    frame: LocalFrame
    config: TrackerConfig = field(default_factory=TrackerConfig)
    decoder: AisDecoder = field(default_factory=AisDecoder)
    tracker: AisTracker = field(init=False)
    latest_time: float | None = None

    def __post_init__(self) -> None:
        self.tracker = AisTracker(self.frame, self.config)

    def ingest(self, line: str | bytes, received: float | None = None) -> list[Report]:
        """Decode one line and update the tracks; the reports it gave."""
        reports = self.decoder.feed(line, received)
        for report in reports:
            self.tracker.update(report)
            if isinstance(report, PositionReport):
                self.latest_time = max(report.received, self.latest_time or report.received)
        return reports

    def ingest_file(self, path: str | Path) -> None:
        for line in file_lines(path):
            self.ingest(line)
        self.decoder.finish()

    def ingest_stream(self, lines: Iterator[tuple[bytes, float]]) -> None:
        for line, arrived in lines:
            self.ingest(line, arrived)
        self.decoder.finish()

    @property
    def counts(self) -> AisCounts:
        """Line counts; ``tracks``: the ships ever tracked (own ship excluded; with
        a bounded table, the tracks started)."""
        tracker = self.tracker
        tracks = (len(tracker.ever_tracked) if tracker.config.max_tracks is None
                  else tracker.stats.started)
        return dataclasses.replace(self.decoder.counts, tracks=tracks)


def read_nmea_file(path: str | Path, frame: LocalFrame | None = None,
                   config: TrackerConfig | None = None) -> AisFeed:
    """Decode and track a whole NMEA file. Without ``frame`` the origin is the first
    valid position in the file."""
    if frame is None:
        frame = _first_position(path)
    feed = AisFeed(frame, config or TrackerConfig())
    feed.ingest_file(path)
    return feed


def _first_position(path: str | Path) -> LocalFrame:
    decoder = AisDecoder()
    for line in file_lines(path):
        for report in decoder.feed(line):
            if isinstance(report, PositionReport) and report.lat_deg is not None \
                    and report.lon_deg is not None and abs(report.lat_deg) <= 89.0:
                return LocalFrame(report.lat_deg, report.lon_deg)
    raise ConfigError(str(path), "no valid AIS position report in the file")
