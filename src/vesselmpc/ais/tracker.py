"""AIS reports to target tracks in the local NED frame, one per MMSI.

Each track keeps the last accepted position report (position of the hull centre in
NED, velocity over ground, heading, report time) and the ship's dimensions from its
static data. :meth:`AisTracker.tracks` hands the NMPC a
:class:`~vesselmpc.targets.TargetTrack` per live ship, dead-reckoned (constant
velocity, 7.1) from the report's own time to the time asked for: a report that
arrives late is moved forward by its age (latency compensation by message time),
and between reports the track coasts.

Rules (all thresholds in :class:`TrackerConfig`):

- position: the GNSS antenna position moved to the hull centre with the antenna
  offsets of message 5/19/24 (``(to_bow - to_stern) / 2`` ahead,
  ``(to_starboard - to_port) / 2`` to starboard) once the heading (or course) is known;
- velocity: SOG/COG as reported, refined by the track's own positions: AIS codes
  SOG to 0.1 kn and COG to 0.1 deg (5 m over a 200 s prediction at 10 kn), the
  positions to about 0.2 m. While the reports of the last ``fit_window`` s lie on a
  straight line at constant speed (every residual of the least-squares fit within
  ``fit_tolerance``), the velocity is the fitted one, kept inside the reported
  SOG/COG's quantisation cell (one step either way: a transponder may round or
  truncate); a turn or a speed change breaks the fit and the oldest reports are
  dropped until the rest fit again (or fewer than ``fit_min_reports`` remain: the
  reported SOG/COG alone);
- not available values (lat 91, lon 181, SOG 102.3, COG 360, heading 511): a report
  without position is ignored; without SOG or COG the velocity is the finite
  difference of the last two positions (zero for the first); without heading the
  heading is the course;
- outliers: a report is rejected when its SOG exceeds ``max_speed``, when it implies
  a speed from the last accepted position above ``max_speed``, or when it lies farther
  than ``gate + gate_rate * dt`` from the dead-reckoned position; ``reacquire``
  consecutive rejected reports that agree with each other (the ship really moved, the
  old track was wrong) restart the track from the latest;
- reports older than the track's last one (out of order) are ignored;
- stale tracks (no report for ``stale_after`` s) are dropped;
- a bounded table (``max_tracks``, the live runtime's): a new ship beyond it evicts
  the track heard longest ago (counted), and the static data kept is bounded alike;
- size: ``length = to_bow + to_stern``, ``beam = to_port + to_starboard`` (m); until
  static data arrives, ``default_length`` and ``default_beam``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vesselmpc.ais.reports import (
    COG_RESOLUTION,
    SOG_RESOLUTION,
    PositionReport,
    Report,
    StaticReport,
)
from vesselmpc.colav.track import TargetTrack
from vesselmpc.conventions import FloatArray
from vesselmpc.errors import ConfigError
from vesselmpc.geodesy import LocalFrame
from vesselmpc.targets.domain_size import SizedDomain, domain_for_size


@dataclass(frozen=True)
class TrackerConfig:
    """Track management thresholds (m, s, m/s).

    Attributes:
        stale_after: drop a track this long after its last report, s (class A at
            anchor reports every 3 min, ITU-R M.1371-5).
        max_speed: fastest credible speed over ground, m/s (about 58 kn).
        gate: distance from the dead-reckoned position always accepted, m.
        gate_rate: growth of the gate with the time since the last report, m/s.
        reacquire: consecutive, mutually consistent rejected reports that restart a
            track.
        default_length, default_beam: size before static data, m (appendix A's ship).
        own_mmsi: the own ship's MMSI, never a target (AIVDO reports never are).
        fit_window: positions kept to refine the velocity, s (0: SOG/COG only).
        fit_tolerance: largest residual of a straight constant-speed fit, m.
        fit_min_reports: fewest positions (over at least ``fit_min_span`` s) a fit needs.
        fit_min_span: shortest time the fitted positions span, s.
        max_tracks: most tracks (and static records) kept; None: unbounded (a
            recording). With a bound the MMSIs ever tracked are counted, not kept.
    """

    stale_after: float = 180.0
    max_speed: float = 30.0
    gate: float = 200.0
    gate_rate: float = 10.0
    reacquire: int = 3
    default_length: float = 32.0
    default_beam: float = 9.0
    own_mmsi: int | None = None
    fit_window: float = 120.0
    fit_tolerance: float = 2.0
    fit_min_reports: int = 3
    fit_min_span: float = 20.0
    max_tracks: int | None = None

    def __post_init__(self) -> None:
        for name in ("stale_after", "max_speed", "gate", "gate_rate", "default_length",
                     "default_beam", "fit_tolerance", "fit_min_span"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ConfigError(f"ais.{name}", f"must be a positive number, got {value!r}")
        if not isinstance(self.fit_window, (int, float)) or not math.isfinite(self.fit_window) \
                or self.fit_window < 0:
            raise ConfigError("ais.fit_window", f"must be a non-negative number of s, got "
                              f"{self.fit_window!r}")
        if self.max_tracks is not None and (not isinstance(self.max_tracks, int)
                                            or self.max_tracks < 1):
            raise ConfigError("ais.max_tracks", f"must be an integer >= 1, got "
                              f"{self.max_tracks!r}")
        for name in ("reacquire", "fit_min_reports"):
            value = getattr(self, name)
            least = 1 if name == "reacquire" else 2
            if not isinstance(value, int) or value < least:
                raise ConfigError(f"ais.{name}", f"must be an integer >= {least}, got "
                                  f"{value!r}")


@dataclass
class TrackerStats:
    """What the tracker did with the position reports it was given."""

    accepted: int = 0
    """Reports that started a track or moved one on."""
    rejected: int = 0
    """Reports implausible against their track (speed, jump, gate), or too fast to start one."""
    out_of_order: int = 0
    """Reports older than their track's last fix."""
    no_position: int = 0
    """Reports without a position (lat/lon not available)."""
    dropped_stale: int = 0
    """Tracks forgotten after ``stale_after`` s without a report."""
    reacquired: int = 0
    """Tracks restarted at ``reacquire`` consistent rejected reports."""
    started: int = 0
    """Tracks started (a ship heard again after being dropped starts again)."""
    evicted: int = 0
    """Tracks dropped to keep the table within ``max_tracks``."""


@dataclass
class _Fix:
    time: float
    antenna: FloatArray
    velocity: FloatArray
    heading: float | None


@dataclass
class AisTrack:
    """One ship as the tracker knows it (NED, m, m/s, rad, s)."""

    mmsi: int
    fix: _Fix
    station_class: str
    static: StaticReport | None = None
    """The ship's static data, merged over its reports (None before any arrives)."""
    rejected: list[_Fix] = field(default_factory=list)
    reports: int = 1
    history: list[tuple[float, FloatArray]] = field(default_factory=list)
    """(time, antenna position) of the recent accepted reports, for the velocity fit."""

    @property
    def time(self) -> float:
        """Time of the last accepted report, s."""
        return self.fix.time

    @property
    def name(self) -> str | None:
        """The ship's name from its static data, or None."""
        return None if self.static is None else self.static.name

    def size(self, config: TrackerConfig) -> tuple[float, float]:
        """``(length, beam)`` in m from static data, else the configured default."""
        length = None if self.static is None else self.static.length
        beam = None if self.static is None else self.static.beam
        return (config.default_length if length is None else length,
                config.default_beam if beam is None else beam)

    def heading(self) -> float:
        """Heading (rad): reported, else the course, else 0 (stationary, unknown)."""
        if self.fix.heading is not None:
            return self.fix.heading
        if float(np.hypot(*self.fix.velocity)) > 1e-6:
            return math.atan2(float(self.fix.velocity[1]), float(self.fix.velocity[0]))
        return 0.0

    def centre_offset(self) -> FloatArray:
        """NED offset (m) from the antenna to the hull centre (zero without offsets)."""
        offset = None if self.static is None else self.static.centre_offset()
        if offset is None:
            return np.zeros(2)
        ahead, starboard = offset
        psi = self.heading()
        return np.array([ahead * math.cos(psi) - starboard * math.sin(psi),
                         ahead * math.sin(psi) + starboard * math.cos(psi)])

    def domain(self, config: TrackerConfig) -> SizedDomain:
        """Its domain from its size (:func:`~vesselmpc.targets.domain_size.domain_for_size`)."""
        return domain_for_size(*self.size(config))

    def target(self, now: float, config: TrackerConfig) -> TargetTrack:
        """The track as the controller sees it at ``now`` (dead-reckoned)."""
        dt = now - self.fix.time
        position = self.fix.antenna + self.centre_offset() + dt * self.fix.velocity
        length, beam = self.size(config)
        return TargetTrack(str(self.mmsi), position, self.fix.velocity.copy(),
                           self.heading(), length, beam)


class AisTracker:
    """Tracks keyed by MMSI in the NED frame ``frame``; see the module docstring."""

    def __init__(self, frame: LocalFrame, config: TrackerConfig | None = None) -> None:
        self.frame = frame
        self.config = config or TrackerConfig()
        self.stats = TrackerStats()
        self._tracks: dict[int, AisTrack] = {}
        self._static: dict[int, StaticReport] = {}
        self.ever_tracked: set[int] = set()

    def __len__(self) -> int:
        return len(self._tracks)

    @property
    def mmsis(self) -> list[int]:
        return sorted(self._tracks)

    def track(self, mmsi: int) -> AisTrack | None:
        return self._tracks.get(mmsi)

    def update(self, report: Report) -> None:
        """Take one report (position or static)."""
        if report.own or (self.config.own_mmsi is not None
                          and report.mmsi == self.config.own_mmsi):
            return
        if isinstance(report, StaticReport):
            self._update_static(report)
        else:
            self._update_position(report)

    def update_all(self, reports: list[Report]) -> None:
        for report in reports:
            self.update(report)

    def _update_static(self, report: StaticReport) -> None:
        known = self._static.get(report.mmsi)
        merged = StaticReport(
            mmsi=report.mmsi, received=report.received, msg_type=report.msg_type,
            name=report.name or (known.name if known else None),
            ship_type=report.ship_type if report.ship_type is not None
            else (known.ship_type if known else None),
            to_bow=_either(report.to_bow, known.to_bow if known else None),
            to_stern=_either(report.to_stern, known.to_stern if known else None),
            to_port=_either(report.to_port, known.to_port if known else None),
            to_starboard=_either(report.to_starboard, known.to_starboard if known else None))
        self._static[report.mmsi] = merged
        limit = self.config.max_tracks
        if limit is not None and len(self._static) > limit:
            for mmsi in [m for m in self._static if m not in self._tracks]:
                if len(self._static) <= limit:
                    break
                del self._static[mmsi]  # oldest first: dicts keep insertion order
        track = self._tracks.get(report.mmsi)
        if track is not None:
            track.static = merged

    def _fix(self, report: PositionReport, lat_deg: float, lon_deg: float,
             previous: _Fix | None) -> _Fix:
        antenna = np.array(self.frame.to_ned(lat_deg, lon_deg))
        if report.sog is not None and report.cog is not None:
            velocity = report.sog * np.array([math.cos(report.cog), math.sin(report.cog)])
        elif report.sog is not None and report.sog < 1e-6:
            velocity = np.zeros(2)
        elif previous is not None and report.time - previous.time >= 1.0:
            velocity = (antenna - previous.antenna) / (report.time - previous.time)
        else:
            velocity = np.zeros(2)
        return _Fix(report.time, antenna, velocity, report.heading)

    def _update_position(self, report: PositionReport) -> None:
        lat, lon = report.lat_deg, report.lon_deg
        if lat is None or lon is None:
            self.stats.no_position += 1
            return
        cfg = self.config
        track = self._tracks.get(report.mmsi)
        if track is None:
            fix = self._fix(report, lat, lon, None)
            if (report.sog is not None and report.sog > cfg.max_speed) \
                    or float(np.hypot(*fix.velocity)) > cfg.max_speed:
                self.stats.rejected += 1
                return
            track = AisTrack(report.mmsi, fix, report.station_class,
                             self._static.get(report.mmsi),
                             history=[(fix.time, fix.antenna)])
            limit = cfg.max_tracks
            if limit is not None and len(self._tracks) >= limit:
                oldest = min(self._tracks, key=lambda m: self._tracks[m].fix.time)
                del self._tracks[oldest]
                self.stats.evicted += 1
            self._tracks[report.mmsi] = track
            if limit is None:
                self.ever_tracked.add(report.mmsi)
            self.stats.started += 1
            self.stats.accepted += 1
            return
        if report.time < track.fix.time:
            self.stats.out_of_order += 1
            return
        fix = self._fix(report, lat, lon, track.fix)
        if self._plausible(track.fix, fix, report):
            track.fix = self._refined(track, fix, report)
            track.rejected.clear()
            track.reports += 1
            track.station_class = report.station_class
            self.stats.accepted += 1
            return
        self.stats.rejected += 1
        if track.rejected and not self._plausible(track.rejected[-1], fix, report):
            track.rejected.clear()
        track.rejected.append(fix)
        if len(track.rejected) >= cfg.reacquire:
            track.fix = fix
            track.history = [(fix.time, fix.antenna)]
            track.rejected.clear()
            track.reports += 1
            self.stats.reacquired += 1

    def _refined(self, track: AisTrack, fix: _Fix, report: PositionReport) -> _Fix:
        """``fix`` with its velocity refined by the track's straight recent positions
        (see the module docstring); updates the track's position history."""
        cfg = self.config
        history = [(t, p) for t, p in track.history if t > fix.time - cfg.fit_window
                   and t < fix.time]
        history.append((fix.time, fix.antenna))
        fitted = None
        while len(history) >= cfg.fit_min_reports:
            fitted = _straight_fit(history, cfg.fit_tolerance)
            if fitted is not None:
                break
            history.pop(0)
        track.history = history
        if (fitted is None or report.sog is None or report.cog is None
                or history[-1][0] - history[0][0] < cfg.fit_min_span):
            return fix
        return _Fix(fix.time, fix.antenna, _within_cell(fitted, report.sog, report.cog),
                    fix.heading)

    def _plausible(self, last: _Fix, fix: _Fix, report: PositionReport) -> bool:
        cfg = self.config
        if report.sog is not None and report.sog > cfg.max_speed:
            return False
        if float(np.hypot(*fix.velocity)) > cfg.max_speed:
            return False
        dt = fix.time - last.time
        jump = float(np.hypot(*(fix.antenna - last.antenna)))
        # AIS times have 1 s resolution: judge speed over at least a second
        if jump / max(dt, 1.0) > cfg.max_speed:
            return False
        predicted = last.antenna + dt * last.velocity
        miss = float(np.hypot(*(fix.antenna - predicted)))
        return miss <= cfg.gate + cfg.gate_rate * dt

    def drop_stale(self, now: float) -> list[int]:
        """Forget the tracks without a report for ``stale_after`` s; their MMSIs."""
        gone = [m for m, t in self._tracks.items()
                if now - t.fix.time > self.config.stale_after]
        for mmsi in gone:
            del self._tracks[mmsi]
        self.stats.dropped_stale += len(gone)
        return gone

    def tracks(self, now: float) -> list[TargetTrack]:
        """The live tracks at ``now`` (s), dead-reckoned, stale ones dropped first."""
        self.drop_stale(now)
        return [self._tracks[m].target(now, self.config) for m in sorted(self._tracks)]


def _straight_fit(history: list[tuple[float, FloatArray]],
                  tolerance: float) -> FloatArray | None:
    """Velocity (m/s) of the least-squares constant-velocity line through the
    ``(time, position)`` points, or None when a point lies farther than ``tolerance``
    (m) from it."""
    times = np.array([t for t, _ in history])
    points = np.array([p for _, p in history])
    dt = times - times.mean()
    spread = float(dt @ dt)
    if spread <= 0.0:
        return None
    velocity = (dt @ (points - points.mean(axis=0))) / spread
    residual = points - points.mean(axis=0) - np.outer(dt, velocity)
    if float(np.max(np.hypot(residual[:, 0], residual[:, 1]))) > tolerance:
        return None
    return np.asarray(velocity, dtype=float)


def _within_cell(velocity: FloatArray, sog: float, cog: float) -> FloatArray:
    """``velocity`` (m/s, NED) moved into the quantisation cell of the reported SOG
    (m/s) and COG (rad): speed within one SOG step, course within one COG step."""
    speed = float(np.clip(np.hypot(*velocity), max(sog - SOG_RESOLUTION, 0.0),
                          sog + SOG_RESOLUTION))
    course = cog
    if float(np.hypot(*velocity)) > 1e-6:
        off = math.remainder(math.atan2(float(velocity[1]), float(velocity[0])) - cog,
                             2.0 * math.pi)
        course = cog + float(np.clip(off, -COG_RESOLUTION, COG_RESOLUTION))
    return speed * np.array([math.cos(course), math.sin(course)])


def _either(new: float | None, old: float | None) -> float | None:
    return new if new is not None else old

