"""A closed-loop run against recorded AIS traffic: the scenario and its traffic.

The own ship (the scenario's ``own_ship.vessel``, default ``abdelaal2018``) starts
where the recording's own ship starts, or at a given position, course and speed, and
tracks a route of waypoints at its speed with the NMPC; the recorded ships are the
targets, seen only through the replayed AIS reports
(:class:`~vesselmpc.ais.replay.ReplayTraffic`). The recorded ships do not react to
the own ship (they sail as recorded).

Own ship from its reports (AIVDO, or AIVDM of ``own_mmsi``): the first report gives
the start (position, course over ground, speed over ground), sim time 0 is its
message time, the route is its reported track simplified to waypoints
(Ramer-Douglas-Peucker, 25 m), the speed the mean reported SOG. Given a start and a
route instead, sim time 0 is the first position report in the file. The local
frame's origin is the own ship's start. Target domains follow their AIS size
(:func:`~vesselmpc.targets.domain_size.domain_for_size`).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vesselmpc.ais.replay import RecordedTarget, Recording, ReplayTraffic, recorded_rows
from vesselmpc.ais.reports import PositionReport
from vesselmpc.ais.tracker import AisTracker, TrackerConfig
from vesselmpc.colav.domains import Domain, DomainShape
from vesselmpc.conventions import FloatArray
from vesselmpc.errors import ConfigError
from vesselmpc.geodesy import LocalFrame
from vesselmpc.scenario.loader import validate_with_overrides
from vesselmpc.scenario.schema import Scenario
from vesselmpc.targets.domain_size import domain_for_size

ROUTE_TOLERANCE = 25.0
"""m: largest distance of a recorded own-ship position from the simplified route."""

BASE: dict[str, Any] = {
    "own_ship": {"vessel": "abdelaal2018",
                 "domain": {"radius": 40.0, "semi_major": 96.0, "semi_minor": 13.5}},
    "controller": {"horizon": {"steps": 40, "sample_time": 5.0, "substeps": 4},
                   "weights": {"state": [5.0, 5.0, 5.0, 0.2, 0.2, 0.2],
                               "inputs": [1e-3, 1e-3]}},
    "collision": {"domain": "circle", "safety_distance": 20.0},
}
"""The settings of a replay before ``--set``: those of the chapter 7 scenarios."""


@dataclass(frozen=True)
class OwnStart:
    """Own ship given by hand: position (deg), course (rad), speed (m/s), route (deg)."""

    lat_deg: float
    lon_deg: float
    course: float
    speed: float
    route: Sequence[tuple[float, float]]


@dataclass
class Replay:
    """What ``vesselmpc replay`` runs: the scenario and the recorded traffic."""

    scenario: Scenario
    traffic: ReplayTraffic
    own_mmsi: int | None


def simplify(points: FloatArray, tolerance: float) -> FloatArray:
    """Ramer-Douglas-Peucker: the fewest points of ``points`` (n, 2) within
    ``tolerance`` (m) of the polyline."""
    if len(points) <= 2:
        return points
    a, b = points[0], points[-1]
    seg = b - a
    length = float(np.hypot(*seg))
    rel = points - a
    if length < 1e-9:
        dist = np.hypot(rel[:, 0], rel[:, 1])
    else:
        dist = np.abs(seg[0] * rel[:, 1] - seg[1] * rel[:, 0]) / length
    k = int(np.argmax(dist))
    if dist[k] <= tolerance:
        return np.array([a, b])
    left = simplify(points[:k + 1], tolerance)
    right = simplify(points[k:], tolerance)
    return np.vstack([left[:-1], right])


def _own_reports(recording: Recording, own_mmsi: int | None) -> list[PositionReport]:
    reports = recording.positions(own_mmsi, own=own_mmsi is None)
    if len(reports) < 2:
        who = f"--own-mmsi {own_mmsi}" if own_mmsi is not None else "an AIVDO own ship"
        raise ConfigError(recording.path, f"{who}: needs at least two position reports in "
                          f"the file, found {len(reports)} (give --own-start and --route "
                          "instead)")
    return reports


def _own_ship(recording: Recording, own_mmsi: int | None,
              start: OwnStart | None) -> tuple[LocalFrame, float, list[float], FloatArray,
                                               float, int | None]:
    """Frame, t0, initial state, route waypoints (NED) and speed of the own ship."""
    if start is not None:
        frame = LocalFrame(start.lat_deg, start.lon_deg)
        route = np.array([[0.0, 0.0]] + [list(frame.to_ned(lat, lon))
                                         for lat, lon in start.route])
        if np.any(np.hypot(*np.diff(route, axis=0).T) < 1.0):
            raise ConfigError("--route", "consecutive waypoints (and the start) must be at "
                              "least 1 m apart")
        x0 = [0.0, 0.0, start.course, start.speed, 0.0, 0.0]
        return frame, recording.first_time, x0, route, start.speed, None
    reports = _own_reports(recording, own_mmsi)
    first = reports[0]
    if first.lat_deg is None or first.lon_deg is None:  # positions() keeps only fixes
        raise ConfigError(recording.path, "own ship's first report has no position")
    frame = LocalFrame(first.lat_deg, first.lon_deg)
    points = np.array([frame.to_ned(r.lat_deg or 0.0, r.lon_deg or 0.0) for r in reports])
    route = simplify(points, ROUTE_TOLERANCE)
    if float(np.hypot(*(route[-1] - route[0]))) < 1.0:
        raise ConfigError(recording.path, "the own ship does not move in the recording: "
                          "give --own-start and --route")
    speeds = [r.sog for r in reports if r.sog is not None]
    speed = float(np.mean(speeds)) if speeds else 0.0
    if speed <= 0.1:
        raise ConfigError(recording.path, "the own ship's reported speed is ~0: give "
                          "--own-start and --route")
    course = first.cog if first.cog is not None else math.atan2(*(route[1] - route[0])[::-1])
    x0 = [0.0, 0.0, course, first.sog or speed, 0.0, 0.0]
    mmsi = own_mmsi if own_mmsi is not None else first.mmsi
    return frame, first.time, x0, route, speed, mmsi


def _target_domain(shape: str, length: float, beam: float) -> Domain:
    sized = domain_for_size(length, beam)
    return Domain.from_sizes(shape, sized.radius, sized.semi_major, sized.semi_minor,
                             "target.domain")


def build_replay(recording: Recording, *, own_mmsi: int | None = None,
                 start: OwnStart | None = None, duration: float | None = None,
                 overrides: Iterable[str] = ()) -> Replay:
    """The scenario and traffic of a replay of ``recording`` (see the module docstring).

    ``overrides`` (``key.path=value``) apply to the generated scenario as in
    ``vesselmpc run --set``.
    """
    frame, t0, x0, route, speed, mmsi = _own_ship(recording, own_mmsi, start)
    config = TrackerConfig(own_mmsi=mmsi)
    full = AisTracker(frame, config)  # the whole file: who is there, and their sizes
    full.update_all(recording.reports)
    ships = sorted(full.ever_tracked)
    end = recording.last_time - t0
    length = duration if duration is not None else end
    if not length > 0:
        raise ConfigError("--duration", f"the replay has no time to run ({length:g} s after "
                          "the own ship's start)")
    data = copy.deepcopy(BASE)
    data["scenario"] = {"name": f"replay_{Path(recording.path).stem}",
                        "description": f"own ship's NMPC against the AIS traffic of "
                                       f"{recording.path}",
                        "duration": float(length)}
    data["own_ship"]["initial"] = {"north": 0.0, "east": 0.0,
                                   "heading_deg": math.degrees(x0[2]), "surge": x0[3]}
    data["reference"] = {"type": "waypoints", "waypoints": route.tolist(), "speed": speed}
    if abs(frame.lat0_deg) <= 85.0:  # plots label lat/lon (the schema's origin range)
        data["origin"] = {"lat_deg": frame.lat0_deg, "lon_deg": frame.lon0_deg}
    data["collision"]["max_targets"] = max(1, len(ships))
    overrides = list(overrides)
    if any(o.split("=", 1)[0].strip().split(".")[0] == "targets" for o in overrides):
        raise ConfigError("--set", "targets: a replay's targets are the recorded ships")
    scenario = validate_with_overrides(data, overrides, recording.path)
    shape = DomainShape.CIRCLE if scenario.collision is None else DomainShape(
        scenario.collision.domain)
    targets = []
    for ship in ships:
        track = full.track(ship)
        size = (track.size(config) if track is not None
                else (config.default_length, config.default_beam))
        times, rows = recorded_rows(recording.positions(ship), frame, t0)
        if times.size == 0:
            continue
        targets.append(RecordedTarget(str(ship), size[0], size[1],
                                      _target_domain(shape.value, *size), times, rows))
    return Replay(scenario, ReplayTraffic(recording, frame, t0, targets, config), mmsi)
