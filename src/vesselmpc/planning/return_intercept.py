"""How steeply the return to the route may cut back, with no target engaged
(:meth:`vesselmpc.planning.planner.ScenarioPlanner.plan`).

Own ship comes back to her route by line of sight at ``max_intercept`` (30 deg);
in open water, once every ship is past and clear, at ``clear_intercept`` (45 deg)
unless a ship within ``action_range`` would close on that steeper return
(:func:`closing_on_steep_return`); and on the route's course (a parallel track,
:data:`STEADY_INTERCEPT`) while a ship meeting own ship on her port side is not yet
past (:class:`MeetingWatch`): the return, a turn to port, would turn towards her
(rules 8(d), 14). Committed manoeuvre only (``manoeuvre = "committed"``).

Own state ``[x, y, psi, u, v, r]`` (m, rad, m/s, rad/s); target rows ``[north, east,
v_north, v_east, heading]`` (m, m/s, rad).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vesselmpc.conventions import BoolArray, FloatArray, wrap_angle
from vesselmpc.planning.route import Route
from vesselmpc.planning.settings import PlannerSettings

STEADY_INTERCEPT = math.radians(1.0)
"""rad: the return's intercept while a ship meets own ship on her port side
(:class:`MeetingWatch`): the route's course, a parallel track."""
MEETING_SECTOR = math.radians(45.0)
"""rad: a ship whose course is within this of the route's reciprocal meets own ship
(head-on, or nearly: the encounters of rule 14 and their neighbours)."""
RETURN_OFF_ROUTE = 50.0
"""m: own ship further than this to starboard of the route has a return to port to
come (the back-on-route distance of the measures)."""


def _rows(target_rows: FloatArray) -> FloatArray:
    return np.asarray(target_rows, dtype=float).reshape(-1, 5)


def _closing(rel: FloatArray, rows: FloatArray, velocity: FloatArray) -> BoolArray:
    """``(K,)`` True where the range closes with own ship at ``velocity`` (m/s)."""
    return np.asarray(np.einsum("ij,ij->i", rel, rows[:, 2:4] - velocity[None, :]) < 0.0)


def _return_velocity(route: Route, here: FloatArray, settings: PlannerSettings,
                     route_speed: float, intercept: float) -> FloatArray:
    """Own velocity (m/s, north/east) on the return at ``intercept`` (rad)."""
    chi = float(route.los_course(here[None, :], settings.lookahead, intercept)[0])
    return route_speed * np.array([math.cos(chi), math.sin(chi)])


def closing_on_steep_return(route: Route, settings: PlannerSettings, route_speed: float,
                            own_state: FloatArray, target_rows: FloatArray) -> bool:
    """A target within ``action_range`` whose range closes on the return at
    ``clear_intercept`` (committed manoeuvre only)."""
    rows = _rows(target_rows)
    if settings.manoeuvre != "committed" or rows.shape[0] == 0:
        return False
    here = np.asarray(own_state, dtype=float).reshape(-1)[:2]
    rel = rows[:, 0:2] - here[None, :]
    v_back = _return_velocity(route, here, settings, route_speed, settings.clear_intercept)
    near = np.hypot(rel[:, 0], rel[:, 1]) <= settings.action_range
    return bool(np.any(_closing(rel, rows, v_back) & near))


@dataclass
class MeetingWatch:
    """Whether the return waits on the route's course for a ship meeting own ship on
    her port side, from step to step.

    Such a ship is on a course within :data:`MEETING_SECTOR` of the route's
    reciprocal, within ``action_range``, on own port side, while own ship is more
    than :data:`RETURN_OFF_ROUTE` to starboard of the route. The wait starts for one
    forward of own beam whose range closes on the return at ``max_intercept``, and
    lasts while any of them is not yet past: her range still closing on own motion
    or on the return. A ship past (both opening) stays past while within range: own
    ship's turn back can bring the range closing again for a while, and with it a
    new wait (judged by bearing, which flips about the beam, the return was taken
    and given up by turns). Such ships were never engaged: in ``seamanship_dense``
    runs 3 and 6 they passed 1.7-2.1 km off and the return at 30 deg towards them
    had the heading 30 deg to port of the route's course at their CPA.

    Attributes:
        waiting: the return waits now.
        past: the targets (indices) past for this rule.
    """

    waiting: bool = False
    past: set[int] = field(default_factory=set)

    def reset(self) -> None:
        """A target is engaged: the encounter's own return rules apply."""
        self.waiting = False

    def update(self, route: Route, settings: PlannerSettings, route_speed: float,
               own_state: FloatArray, target_rows: FloatArray) -> bool:
        """Whether the return waits this step (see the class)."""
        rows = _rows(target_rows)
        x = np.asarray(own_state, dtype=float).reshape(-1)
        here = x[:2]
        if settings.manoeuvre != "committed" or rows.shape[0] == 0 \
                or float(route.cross_track(here[None, :])[0]) <= RETURN_OFF_ROUTE:
            self.waiting = False  # on the route or to port of it: no turn to port
            return False
        path = float(route.path_course(here))
        rel = rows[:, 0:2] - here[None, :]
        heading = float(x[2])
        bearing = wrap_angle(np.arctan2(rel[:, 1], rel[:, 0]) - heading)
        course = np.arctan2(rows[:, 3], rows[:, 2])
        meeting = np.abs(wrap_angle(course - path - math.pi)) <= MEETING_SECTOR
        near = np.hypot(rel[:, 0], rel[:, 1]) <= settings.action_range
        to_come = _closing(rel, rows,
                           float(x[3]) * np.array([math.cos(heading), math.sin(heading)]))
        closing = _closing(rel, rows, _return_velocity(route, here, settings, route_speed,
                                                       settings.max_intercept))
        port = meeting & near & (bearing < 0.0)
        self.past = {k for k in self.past if near[k]} | {
            int(k) for k in np.flatnonzero(port & ~to_come & ~closing)}
        done = np.zeros(rows.shape[0], dtype=bool)
        done[list(self.past)] = True
        watched = port & (to_come | closing) & ~done
        starts = watched & closing & (bearing > -0.5 * math.pi)
        self.waiting = bool(np.any(starts) or (self.waiting and np.any(watched)))
        return self.waiting
