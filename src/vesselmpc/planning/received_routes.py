"""Targets predicted from the routes they broadcast, within a trust envelope.

A ship that runs vesselmpc with ``[intent] exchange = true`` broadcasts its planned
route (the IMO route-information message, :mod:`vesselmpc.ais.route_info`; docs/intent.md).
The planner (:class:`~vesselmpc.planning.planner.ScenarioPlanner`) then predicts that
target along its received route instead of from its motion
(:mod:`vesselmpc.planning.target_motion`), within the trust envelope of
:class:`IntentSettings`:

- a route is used only ``trust_horizon`` s ahead; beyond it, and beyond the route's end,
  the target goes on at the velocity of the route at that point;
- a route not refreshed for ``max_age`` s is dropped;
- the route is shifted to pass through the target's reported position now (what the
  route says of its course and speed is kept, not its offset from the track);
- every step the target's reported position is checked against its route: a
  cross-track distance beyond ``cross_track_tolerance`` m, or a lead or lag beyond
  ``time_tolerance`` s along it, flags the target (:class:`Mismatch`). A flagged target
  is predicted from its motion for the rest of the run and what it broadcasts is no
  longer used. A route is used only once its target has been reported on it (within the
  tolerances): a route from a ship not heard yet, or one far from where the ship is,
  waits (and cannot flag it).

Only the planner reads a route. The NMPC's hard domain constraints keep the measured
tracks whatever a target broadcasts, so safety never depends on a broadcast.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Annotated

import numpy as np
from numpy.typing import ArrayLike
from pydantic import Field

from vesselmpc.conventions import FloatArray
from vesselmpc.errors import ConfigError
from vesselmpc.planning.target_motion import TargetScenarios
from vesselmpc.validation import Positive, Section


@dataclass(frozen=True)
class IntentSettings(Section, path="intent"):
    """Intent exchange between the ships of a scenario (s, m, deg).

    Attributes:
        exchange: every ship that runs vesselmpc broadcasts its planned route and
            the own ship's planner predicts a target from the route it broadcasts.
        period: a plan is broadcast this often, s (and at once when it changes).
        waypoints: waypoints per message (2-15, at equal time steps along the plan;
            the circular allows 16, but 16 do not fit the five slots of a message:
            binary data of at most 952 bits for message 8 and 920 for message 6).
        change_distance: a new plan whose shape leaves the last route sent by more
            than this within ``change_horizon`` from now is sent at once, m: the two
            are compared as a receiver uses them, both through the ship's position now
            (a plan that only moves with the ship's own track is no change).
        change_horizon: how far ahead a plan is compared with the last one sent, s
            (at most ``trust_horizon``): a change further ahead goes out with the
            next periodic message, before it matters to a receiver.
        min_interval: a plan of a new decision or shape goes out at once, but not
            sooner than this after the last message, s (the period is not held by it).
        broadcast: send the broadcast form (type 8, FI 27).
        addressed_to: also send the addressed form (type 6, FI 28) to each of these
            MMSIs (a ship does not address itself); a receiver reads an addressed
            message only when it is its own MMSI.
        trust_horizon: a received route is used this far ahead, s.
        max_age: a route not refreshed for this long is dropped, s.
        cross_track_tolerance: a target further than this off its route is flagged, m.
        time_tolerance: ... and so is one further ahead or behind its route's times
            than this, s.
        liar_turn_deg: what a liar (``targets.N.intent = "liar"``) broadcasts: a turn
            of this much to starboard from where it is, held (it sails its own plan).

    Also the scenario section ``[intent]``: defaults and bounds are these.
    """

    exchange: bool = True
    period: Positive = 30.0
    waypoints: Annotated[int, Field(ge=2, le=15)] = 8
    change_distance: Positive = 40.0
    change_horizon: Positive = 120.0
    min_interval: Positive = 15.0
    broadcast: bool = True
    addressed_to: tuple[Annotated[int, Field(ge=0, le=999_999_999)], ...] = ()
    trust_horizon: Positive = 600.0
    max_age: Positive = 120.0
    cross_track_tolerance: Positive = 100.0
    time_tolerance: Positive = 30.0
    liar_turn_deg: Annotated[float, Field(gt=0.0, le=90.0)] = 30.0

    def __post_init__(self) -> None:
        super().__post_init__()  # the bounds of the annotations
        if self.exchange and not self.broadcast and not self.addressed_to:
            raise ConfigError("intent.broadcast", "false with no intent.addressed_to: "
                              "nothing would be sent (give the MMSIs to address)")


@dataclass(frozen=True)
class ReceivedRoute:
    """A decoded route in the scenario's frame: waypoint times ``t`` (s, increasing)
    and ``position`` ``(n, 2)`` north/east (m); ``received`` its arrival time (s)."""

    t: FloatArray
    position: FloatArray
    received: float

    def at(self, times: FloatArray) -> FloatArray:
        """Positions ``(T, 2)`` on the route at ``times`` (clamped to its ends), m."""
        return np.column_stack([np.interp(times, self.t, self.position[:, 0]),
                                np.interp(times, self.t, self.position[:, 1])])

    def velocity(self, time: float) -> FloatArray:
        """Velocity ``(2,)`` of the leg at ``time`` (the last leg after the end), m/s."""
        i = int(np.clip(np.searchsorted(self.t, time, side="right") - 1, 0,
                        len(self.t) - 2))
        dt = float(self.t[i + 1] - self.t[i])
        return (self.position[i + 1] - self.position[i]) / dt if dt > 0 else np.zeros(2)


@dataclass(frozen=True)
class Mismatch:
    """A target that left its broadcast route: when (s), how far off it (m) and how
    far ahead (+) or behind (-) its route's times (s)."""

    t: float
    cross_track: float
    time_error: float

    def record(self) -> dict[str, float]:
        return {"detected_s": self.t, "cross_track_m": self.cross_track,
                "time_error_s": self.time_error}


def route_deviation(route: ReceivedRoute, t: float, position: FloatArray) -> tuple[float, float]:
    """Cross-track distance (m) of ``position`` from the route's polyline and its lead
    along it (s: where the route passes the nearest point minus ``t``)."""
    p = np.asarray(position, dtype=float)
    a, b = route.position[:-1], route.position[1:]
    d = b - a
    length2 = np.einsum("ij,ij->i", d, d)
    s = np.where(length2 > 0, np.einsum("ij,ij->i", p - a, d) / np.maximum(length2, 1e-12),
                 0.0)
    s = np.clip(s, 0.0, 1.0)
    nearest = a + s[:, None] * d
    dist = np.hypot(*(p - nearest).T)
    i = int(np.argmin(dist))
    passing = float(route.t[i] + s[i] * (route.t[i + 1] - route.t[i]))
    return float(dist[i]), passing - t


@dataclass
class ReceivedRoutes:
    """The routes received from the targets (by id), checked and used as the module
    says; :attr:`mismatches` the flagged targets, :attr:`used_steps` how many plans
    predicted each target from its route."""

    settings: IntentSettings = field(default_factory=IntentSettings)
    routes: dict[str, ReceivedRoute] = field(default_factory=dict)
    mismatches: dict[str, Mismatch] = field(default_factory=dict)
    used_steps: dict[str, int] = field(default_factory=dict)
    received: dict[str, int] = field(default_factory=dict)
    confirmed: set[str] = field(default_factory=set)
    """The targets seen on their routes once: only their routes are used (a route whose
    target has not been reported on it, e.g. one not heard yet, waits)."""

    def receive(self, target_id: str, route: ReceivedRoute) -> None:
        """A route from ``target_id`` (ignored once the target is flagged)."""
        self.received[target_id] = self.received.get(target_id, 0) + 1
        if target_id not in self.mismatches and len(route.t) >= 2:
            self.routes[target_id] = route

    def check(self, t: float, ids: Sequence[str], rows: FloatArray) -> None:
        """Drop stale routes and flag the targets that left theirs (reports ``rows``
        ``[north, east, v_north, v_east, heading]`` in the order of ``ids``)."""
        s = self.settings
        for k, tid in enumerate(ids):
            route = self.routes.get(tid)
            if route is None:
                continue
            if t - route.received > s.max_age or t > route.t[-1]:
                del self.routes[tid]
                continue
            if t < route.received or t < route.t[0]:
                continue
            cross, lead = route_deviation(route, t, rows[k, 0:2])
            if cross <= s.cross_track_tolerance and abs(lead) <= s.time_tolerance:
                self.confirmed.add(tid)
            elif tid in self.confirmed:
                self.mismatches[tid] = Mismatch(t, cross, lead)
                del self.routes[tid]

    def predict(self, t: float, ids: Sequence[str], rows: FloatArray, t_rel: ArrayLike,
                scen: TargetScenarios) -> TargetScenarios:
        """``scen`` with every target that has a trusted route predicted along it (its
        further hypotheses dropped); the others as they were. Checks first
        (:meth:`check`)."""
        self.check(t, ids, rows)
        if not self.routes:
            return scen
        position = scen.position.copy()
        routed = []
        for k, tid in enumerate(ids):
            route = self.routes.get(tid)
            if route is None or tid not in self.confirmed:
                continue
            position[k] = self._along(route, t, rows[k], t_rel)
            routed.append(k)
            self.used_steps[tid] = self.used_steps.get(tid, 0) + 1
        if not routed:
            return scen
        keep = np.arange(scen.owner.size) < len(ids)
        keep |= ~np.isin(scen.owner, routed)
        return TargetScenarios(position=position[keep], owner=scen.owner[keep])

    def _along(self, route: ReceivedRoute, t: float, row: FloatArray,
               t_rel: ArrayLike) -> FloatArray:
        """Positions ``(T, 2)`` of a target along its route at ``t + t_rel``, through its
        reported position now, straight on beyond the trust horizon or the route's end."""
        end = min(float(route.t[-1]), t + self.settings.trust_horizon)
        times = t + np.asarray(t_rel, dtype=float)
        on = route.at(np.minimum(times, end))
        beyond = np.maximum(times - end, 0.0)
        on += beyond[:, None] * route.velocity(end - 1e-9)[None, :]
        offset = np.asarray(row[0:2], dtype=float) - route.at(np.array([t]))[0]
        return on + offset[None, :]

    def record(self, ids: Sequence[str]) -> dict[str, dict[str, object]]:
        """Per target: routes received, plans that used one, the mismatch (or None)."""
        return {tid: {"routes_received": self.received.get(tid, 0),
                      "plans_on_route": self.used_steps.get(tid, 0),
                      "intent_mismatch": None if tid not in self.mismatches
                      else self.mismatches[tid].record()} for tid in ids}

