"""A simulated AIS link: true target motion -> encoded sentences -> decoded tracks.

The simulator's targets can reach the controller the way real ones do: each ship
reports at its ITU-R M.1371-5 interval (:mod:`vesselmpc.ais.intervals`: by class,
speed and rate of turn), every report is encoded with pyais (position quantised as
coded, a whole-second UTC time stamp), each sentence is lost with probability
``dropout`` and delivered ``latency`` (+ up to ``latency_jitter``) s later, and the
receiving side is the same :class:`~vesselmpc.ais.sources.AisFeed` that reads files
and sockets. Static data (type 5 / 24) goes out with the first report and every
6 min, so sizes (and domains) arrive through the link too; a dropped static message
leaves the default size until the next one.

Give it the targets' kinematics as a function of time and call :meth:`AisLink.tracks`
(or :meth:`AisLink.heard`, which adds each track's age and report count) at each
controller step; a scenario's ``[target_link]`` section does this in the closed loop
(:mod:`vesselmpc.sim.runner`).

With ``compensate`` off, the tracker takes the arrival time as the report time (a
receiver that ignores the UTC second), to show what latency costs without
compensation.
"""

from __future__ import annotations

import dataclasses
import heapq
import math
import random
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Annotated, Literal, Protocol

import numpy as np
from numpy.typing import ArrayLike
from pydantic import Field

from vesselmpc.ais.encoder import position_sentences, static_sentences
from vesselmpc.ais.inflation import AgeInflation
from vesselmpc.ais.intervals import STATIC_INTERVAL, position_interval
from vesselmpc.ais.reports import PositionReport
from vesselmpc.ais.sources import AisFeed
from vesselmpc.ais.tracker import TrackerConfig
from vesselmpc.colav.domains import Domain
from vesselmpc.colav.track import TargetTrack
from vesselmpc.conventions import FloatArray
from vesselmpc.errors import ConfigError
from vesselmpc.geodesy import LocalFrame
from vesselmpc.validation import NonNegative, check_fields

Probability = Annotated[float, Field(ge=0.0, lt=1.0)]
"""A loss probability in [0, 1)."""
Kinematics = Callable[[float], Sequence[float]]
"""``t`` (s) -> ``[north, east, v_north, v_east, heading]`` (m, m/s, rad)."""

DEFAULT_EPOCH = 1715000040.0  # 2024-05-06T12:54:00Z: sim time 0 in UTC
FIRST_MMSI = 257900001
"""The MMSI of a scenario's first target (then one up per target)."""


@dataclass(frozen=True)
class LinkShip:
    """One transmitting ship: scenario id, MMSI, class, size (m), true motion."""

    id: str
    mmsi: int
    kinematics: Kinematics
    station_class: Literal["A", "B"] = "A"
    length: float = 32.0
    beam: float = 9.0
    name: str = ""


class SimulatedTarget(Protocol):
    """What the link needs of a simulated target (``vesselmpc.targets.TargetShip``)."""

    @property
    def id(self) -> str: ...

    @property
    def length(self) -> float: ...

    @property
    def beam(self) -> float: ...

    @property
    def domain(self) -> Domain | None: ...

    def kinematics(self, t: ArrayLike) -> FloatArray: ...


def link_ships(targets: Sequence[SimulatedTarget], first_mmsi: int = FIRST_MMSI,
               station_class: Literal["A", "B"] = "A",
               classes: Sequence[Literal["A", "B"] | None] | None = None) -> list[LinkShip]:
    """Transmitters for simulated targets, MMSIs numbered from ``first_mmsi``; each of
    class ``classes[i]`` when given (not None), else ``station_class``."""
    def row_of(target: SimulatedTarget) -> Kinematics:
        return lambda t: [float(v) for v in target.kinematics(t)[0]]
    chosen = list(classes) if classes is not None else [None] * len(targets)
    return [LinkShip(t.id, first_mmsi + i, row_of(t), chosen[i] or station_class,
                     float(t.length), float(t.beam)) for i, t in enumerate(targets)]


def planner_targets(tracks: Sequence[TargetTrack],
                    targets: Sequence[SimulatedTarget]) -> list[TargetTrack]:
    """The AIS tracks in the order of the simulated ``targets``, each with that target's
    domain (AIS reports a size, not a domain): what ``controller.step(targets=...)``
    takes. ConfigError when a target has no track."""
    by_id = {t.id: t for t in tracks}
    missing = [t.id for t in targets if t.id not in by_id]
    if missing:
        raise ConfigError("target_link", f"no AIS track (yet) for {', '.join(missing)}")
    return [replace(by_id[t.id], domain=t.domain) for t in targets]


@dataclass(frozen=True)
class HeardTarget:
    """A track as the receiver has it: dead-reckoned track, the age (s) of its last
    accepted position report (from the report's message time) and the reports
    accepted so far."""

    track: TargetTrack
    age: float
    reports: int


def seen_targets(heard: Sequence[HeardTarget], targets: Sequence[SimulatedTarget],
                 inflation: AgeInflation | None = None) -> list[TargetTrack]:
    """What the controller gets in closed loop: the heard tracks in the order of the
    simulated ``targets``, each with that target's domain grown for its age
    (``inflation``); targets not heard (yet, or stale) are left out."""
    by_id = {h.track.id: h for h in heard}
    out = []
    for target in targets:
        h = by_id.get(target.id)
        if h is None:
            continue
        domain = target.domain
        if domain is not None and inflation is not None:
            domain = inflation.domain(domain, h.age)
        out.append(replace(h.track, domain=domain))
    return out


@dataclass(frozen=True)
class LinkConfig:
    """Link impairments (s, probability) and the receiving tracker's settings."""

    latency: NonNegative = 0.0
    latency_jitter: NonNegative = 0.0
    dropout: Probability = 0.0
    seed: int = 0
    compensate: bool = True
    epoch: float = DEFAULT_EPOCH
    tracker: TrackerConfig = field(default_factory=TrackerConfig)

    def __post_init__(self) -> None:
        check_fields(self, "target_link", ("latency", "latency_jitter", "dropout"))


@dataclass
class LinkStats:
    """What went over the link, counted from the start of the run.

    ``messages``: AIS messages made (position reports and static data); ``sentences``:
    the NMEA sentences they took (a static message takes two); ``dropped``: sentences
    lost (``dropout``); ``delivered``: sentences that reached the receiver.
    """

    messages: int = 0
    sentences: int = 0
    dropped: int = 0
    delivered: int = 0


@dataclass(order=True)
class _InFlight:
    arrival: float
    order: int
    line: str = field(compare=False)


class AisLink:
    """Targets through AIS: see the module docstring.

    Args:
        frame: the scenario's local frame (its origin's lat/lon).
        ships: the transmitting ships.
        config: latency, dropout, seed, tracker settings.
    """

    def __init__(self, frame: LocalFrame, ships: Sequence[LinkShip],
                 config: LinkConfig | None = None) -> None:
        self.frame = frame
        self.ships = list(ships)
        self.config = config or LinkConfig()
        if len({s.mmsi for s in self.ships}) != len(self.ships):
            raise ConfigError("target_link", "every ship needs its own MMSI")
        self.feed = AisFeed(frame, self.config.tracker)
        self.stats = LinkStats()
        self._rng = random.Random(self.config.seed)
        self._next_report = [0.0 for _ in self.ships]
        self._next_static = [0.0 for _ in self.ships]
        self._made_until = -math.inf
        self._queue: list[_InFlight] = []
        self._order = 0
        self._seq = 0
        self._channel: Literal["A", "B"] = "A"

    def _send(self, made: float, sentences: list[str]) -> None:
        self.stats.messages += 1
        delay = self.config.latency + self._rng.uniform(0.0, self.config.latency_jitter)
        for sentence in sentences:
            self.stats.sentences += 1
            if self._rng.random() < self.config.dropout:
                self.stats.dropped += 1
                continue
            heapq.heappush(self._queue, _InFlight(made + delay, self._order, sentence))
            self._order += 1

    def transmit(self, t: float, sentences: list[str]) -> None:
        """Send one more message made at ``t`` (s), e.g. route information
        (:mod:`vesselmpc.ais.route_info`): it travels with the reports' latency and
        loss, and what arrives is decoded by the same receiver (a route lands on
        ``feed.decoder.routes``) when :meth:`heard` delivers it."""
        self._send(t, sentences)

    def _report(self, i: int, t: float) -> None:
        ship = self.ships[i]
        row = np.asarray(ship.kinematics(t), dtype=float)
        before = np.asarray(ship.kinematics(max(t - 1.0, 0.0)), dtype=float)
        rate = (math.remainder(float(row[4] - before[4]), 2.0 * math.pi)
                / max(min(t, 1.0), 1e-9)) if t > 0 else 0.0
        sog = float(np.hypot(row[2], row[3]))
        cog = math.atan2(float(row[3]), float(row[2])) if sog > 1e-6 else float(row[4])
        lat, lon = self.frame.to_geodetic(float(row[0]), float(row[1]))
        utc_second = int(self.config.epoch + t) % 60
        if t >= self._next_static[i]:
            for message in static_sentences(ship.mmsi, ship.name or ship.id, ship.length,
                                            ship.beam, station_class=ship.station_class,
                                            channel="B", seq_id=self._seq % 10):
                self._send(t, message)
            self._seq += 1
            self._next_static[i] = t + STATIC_INTERVAL
        self._send(t, position_sentences(ship.mmsi, lat, lon, sog, cog, float(row[4]),
                                         utc_second, ship.station_class, self._channel))
        self._channel = "B" if self._channel == "A" else "A"
        self._next_report[i] = t + position_interval(ship.station_class, sog, rate)

    def _make(self, t: float) -> None:
        """Make every report due up to ``t``: at whole seconds (the GNSS fix of a
        report is stamped with its UTC second)."""
        while True:
            due = [(math.ceil(self._next_report[i] - 1e-9), i) for i in range(len(self.ships))]
            if not due:
                return
            when, i = min(due)
            if when > t + 1e-9:
                return
            self._report(i, float(when))

    def _deliver(self, t: float) -> None:
        epoch = self.config.epoch
        while self._queue and self._queue[0].arrival <= t + 1e-9:
            item = heapq.heappop(self._queue)
            self.stats.delivered += 1
            received = epoch + item.arrival
            if self.config.compensate:
                self.feed.ingest(item.line, received)
                continue
            for report in self.feed.decoder.feed(item.line, received):
                self.feed.tracker.update(dataclasses.replace(report, time=received)
                                         if isinstance(report, PositionReport) else report)

    def arrivals(self, t: float) -> list[str]:
        """The sentences that reach a receiver up to sim time ``t`` (s), for a receiver
        elsewhere (software in the loop): the reports due are made, impaired as
        configured, and handed out instead of to this link's own feed."""
        self._make(t)
        self._made_until = max(self._made_until, t)
        out = []
        while self._queue and self._queue[0].arrival <= t + 1e-9:
            out.append(heapq.heappop(self._queue).line)
            self.stats.delivered += 1
        return out

    def summary(self) -> dict[str, int]:
        """The receiver's line counts (``lines, decoded, bad_checksum, malformed,
        non_ais, tracks``) and what went over the link (``messages`` made, sentences
        ``sent``, ``dropped``, ``delivered``)."""
        return {**self.feed.counts.as_dict(), "messages": self.stats.messages,
                "sent": self.stats.sentences, "dropped": self.stats.dropped,
                "delivered": self.stats.delivered}

    def tracks(self, t: float) -> list[TargetTrack]:
        """The tracks the receiver has at sim time ``t`` (s), dead-reckoned to ``t``,
        with the scenario's target ids; ships not heard yet (or stale) are absent."""
        return [h.track for h in self.heard(t)]

    def heard(self, t: float) -> list[HeardTarget]:
        """:meth:`tracks` with each track's report age (s) and report count."""
        if t < self._made_until - 1e-9:
            raise ConfigError("target_link", f"time went back from {self._made_until} "
                              f"to {t} s")
        self._make(t)
        self._made_until = t
        self._deliver(t)
        by_mmsi = {str(s.mmsi): s.id for s in self.ships}
        now = self.config.epoch + t
        out = []
        for track in self.feed.tracker.tracks(now):
            state = self.feed.tracker.track(int(track.id))
            age = math.nan if state is None else now - state.time
            out.append(HeardTarget(
                TargetTrack(by_mmsi.get(track.id, track.id), track.position, track.velocity,
                            track.heading, track.length, track.beam),
                age, 0 if state is None else state.reports))
        return out
