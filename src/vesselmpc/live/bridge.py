"""What the live controller tells the bridge each step: sentences from its results.

:class:`Bridge` turns a step's command and plan into ``$PVMC,CMD``, ``HTC``,
``APB``/``XTE`` (the route's active leg; these go out first), ``TXT`` (the planner's reason, when it
changes), ``RTE``/``WPL`` (the nominal route ``VMROUTE`` and, while manoeuvring, the
planned manoeuvre ``VMPLAN``, every ``route_interval`` s and when the decision
changes) and ``ALR`` (each alarm on change and every ``alarm_interval`` s);
:mod:`vesselmpc.nmea.orders` writes them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vesselmpc.conventions import FloatArray, StateIndex
from vesselmpc.geodesy import LocalFrame
from vesselmpc.nmea import orders
from vesselmpc.planning.decision import Decision
from vesselmpc.planning.route import Route

ARRIVAL_RADIUS = 0.1 * orders.NM
"""Arrival circle of a waypoint, m (APB)."""
ROUTE_END = 5.0 * orders.NM
"""The route's first and last legs as sent, m at most (the planner extends them
far beyond their waypoints)."""
PLAN_SPACING = 60.0
"""s between the planned manoeuvre's waypoints."""
PLAN_POINTS = 20


@dataclass
class Bridge:
    """Sentences of the steps; the alarms' states (name -> active)."""

    frame: LocalFrame
    route: Route | None
    route_interval: float
    alarm_interval: float
    alarms: dict[str, bool] = field(default_factory=lambda: dict.fromkeys(orders.ALARMS,
                                                                          False))
    _sent_alarms: dict[str, bool] = field(default_factory=dict)
    _next_alarm: float = -math.inf
    _next_route: float = -math.inf
    _reason: str = ""
    _behaviour: tuple[float, float, bool] | None = None

    def step_sentences(self, cmd: orders.Command, plan_states: FloatArray | None,
                       decision: Decision | None,
                       position: FloatArray | None) -> list[str]:
        """The command and the orders (they leave first: :meth:`later_sentences`
        follows)."""
        out = [orders.command(cmd)]
        if plan_states is not None and plan_states.shape[0] > 1:
            nxt = plan_states[1]
            heading = float(nxt[StateIndex.PSI])
            track = heading + math.atan2(float(nxt[StateIndex.V]), float(nxt[StateIndex.U]))
            out.append(orders.htc(heading, float(nxt[StateIndex.R]), track))
            if self.route is not None and position is not None:
                leg = self._leg(position)
                out += [orders.apb(leg, heading), orders.xte(leg)]
        return out

    def later_sentences(self, t: float, decision: Decision | None) -> list[str]:
        """The planner's reason when it changed, and the routes when due."""
        later: list[str] = []
        if decision is not None:
            if decision.reason != self._reason:
                self._reason = decision.reason
                later += orders.txt(decision.reason)
            behaviour = (decision.course_offset, decision.speed_factor, decision.manoeuvring)
            if behaviour != self._behaviour:
                self._behaviour = behaviour
                self._next_route = -math.inf
        later += self.routes(t, decision)
        return later

    def _leg(self, position: FloatArray) -> orders.Leg:
        route = self.route
        if route is None:
            raise RuntimeError("no route")
        leg_arr, cross = route.nearest_leg(position[:2])
        leg = int(leg_arr)
        end = route.waypoints[leg + 1]
        to_end = end - position[:2]
        return orders.Leg(cross_track=float(cross), origin_bearing=float(route.courses[leg]),
                          bearing_to_end=math.atan2(float(to_end[1]), float(to_end[0])),
                          end_id=f"WP{leg + 1:02d}",
                          arrived=bool(np.hypot(*to_end) < ARRIVAL_RADIUS))

    def routes(self, t: float, decision: Decision | None) -> list[str]:
        """RTE/WPL when due (every ``route_interval`` s, and at a new behaviour)."""
        if t < self._next_route:
            return []
        self._next_route = t + self.route_interval
        out = []
        if self.route is not None:
            points = self._trimmed(self.route.waypoints)
            out += orders.route("VMROUTE", self._named(points, "WP"),
                                working=decision is None or not decision.manoeuvring)
        if decision is not None and decision.manoeuvring:
            traj = decision.trajectory
            times = np.arange(traj.t[0], traj.t[-1] + 1e-9, PLAN_SPACING)[:PLAN_POINTS]
            points = np.column_stack([np.interp(times, traj.t, traj.north),
                                      np.interp(times, traj.t, traj.east)])
            if len(points) >= 2:
                out += orders.route("VMPLAN", self._named(points, "PL"), working=True)
        return out

    def _named(self, points: FloatArray, prefix: str) -> list[tuple[str, float, float]]:
        named = []
        for i, (north, east) in enumerate(points):
            lat, lon = self.frame.to_geodetic(float(north), float(east))
            named.append((f"{prefix}{i:02d}", lat, lon))
        return named

    @staticmethod
    def _trimmed(waypoints: FloatArray) -> FloatArray:
        pts = np.array(waypoints, dtype=float)
        for end, near in ((0, 1), (-1, -2)):
            gap = pts[end] - pts[near]
            length = float(np.hypot(*gap))
            if length > ROUTE_END:
                pts[end] = pts[near] + gap / length * ROUTE_END
        return pts

    def alarm_sentences(self, t: float, utc_s: float) -> list[str]:
        """ALR of every alarm that changed, and of all every ``alarm_interval`` s."""
        due = t >= self._next_alarm
        if due:
            self._next_alarm = t + self.alarm_interval
        out = []
        for name, active in self.alarms.items():
            if due or self._sent_alarms.get(name) != active:
                out.append(orders.alr(name, active, utc_s))
                self._sent_alarms[name] = active
        return out
