"""Rule 17(c) in the planner: the course floors of the engaged stand-on targets, and
whether each engaged target is past and clear, computed once per planning step and
engaged set (ranges m, angles rad)."""

from __future__ import annotations

import math

import numpy as np

from vesselmpc.conventions import BoolArray, FloatArray, wrap_angle
from vesselmpc.planning.contact import DomainSet
from vesselmpc.planning.floors import floor_released
from vesselmpc.planning.labels import Label
from vesselmpc.planning.predicted_paths import OwnStart
from vesselmpc.planning.route import Route
from vesselmpc.planning.settings import PlannerSettings

_STARBOARD_SIDE = math.radians(120.0)  # rad: bearings 0..this are "on the starboard side"
_ASTERN_SECTOR = math.radians(112.5)  # rad: bearings beyond this are in the stern sector


class StandOnFloors:
    """The rule-17(c) floors of the planner's ``labels`` (the same list, read as it
    changes) on ``route`` at ``route_speed`` m/s, with the targets' ``domains``.

    :meth:`new_step` starts a planning step (or restarts it with other settings):
    the floors and releases are computed once per engaged set from then on.
    """

    def __init__(self, route: Route, route_speed: float, domains: DomainSet,
                 labels: list[Label], settings: PlannerSettings) -> None:
        self._route = route
        self._route_speed = route_speed
        self._domains = domains
        self._labels = labels
        self._settings = settings
        self._floors: dict[tuple[object, ...], FloatArray] = {}
        self._released: dict[tuple[int, ...], BoolArray] = {}

    def set_domains(self, domains: DomainSet) -> None:
        """The targets' domains from now on (a target added)."""
        self._domains = domains

    def new_step(self, settings: PlannerSettings) -> None:
        """Forget the floors and releases computed so far; judge by ``settings``."""
        self._settings = settings
        self._floors = {}
        self._released = {}

    def release_range(self, engaged: list[int]) -> FloatArray:
        """``(len(engaged),)`` m: a rule-17(c) floor stops binding once its target is
        past and clear at least this far (the release range, and twice the margin
        beyond the contact distance)."""
        s = self._settings
        return np.maximum(s.release_range,
                          self._domains.mean_contact()[engaged] + 2.0 * s.pass_margin)

    def floors(self, start: OwnStart, rows: FloatArray, engaged: list[int]) -> FloatArray:
        """Rule 17(c): the course floors of the engaged targets (NaN: none), rad: those
        of the stand-on targets neither clearly on own starboard side now (bow to beam:
        a target near dead astern changes sides when own ship turns to port) nor past
        and clear (:func:`~vesselmpc.planning.floors.floor_released`: far enough,
        the range opening on own course and with the route resumed; a faster ship
        that has overtaken stays labelled until 1500 m ahead, and its floor must not
        hold own ship on a parallel track into whatever lies ahead)."""
        key = (tuple(engaged),
               np.array([self._labels[i].floor for i in engaged], dtype=float).tobytes())
        known = self._floors.get(key)
        if known is None:
            known = self._floors[key] = self._floors_now(start, rows, engaged)
        return np.array(known, dtype=float)

    def released(self, start: OwnStart, rows: FloatArray, engaged: list[int]) -> BoolArray:
        """``(len(engaged),)``: the targets past and clear now
        (:func:`~vesselmpc.planning.floors.floor_released`)."""
        if not engaged:
            return np.zeros(0, dtype=bool)
        key = tuple(engaged)
        known = self._released.get(key)
        if known is None:
            known = self._released[key] = self._released_now(start, rows, engaged)
        return np.array(known, dtype=bool)

    def _floors_now(self, start: OwnStart, rows: FloatArray, engaged: list[int]) -> FloatArray:
        """:meth:`floors`, computed (once per step and engaged set)."""
        heading = math.atan2(math.sin(start.course), math.cos(start.course))
        floors = np.array([math.nan if 0.0 <= wrap_angle(math.atan2(
            rows[i, 1] - start.east, rows[i, 0] - start.north) - heading) <= _STARBOARD_SIDE
            else self._labels[i].floor for i in engaged], dtype=float)
        if not np.isfinite(floors).any():
            return floors
        return np.where(self.released(start, rows, engaged), math.nan, floors)

    def _released_now(self, start: OwnStart, rows: FloatArray,
                      engaged: list[int]) -> BoolArray:
        """:meth:`released`, computed (once per step and engaged set)."""
        s = self._settings
        here = np.array([[start.north, start.east]])
        back = float(self._route.los_course(here, s.lookahead, s.max_intercept)[0])
        own = start.speed * np.array([math.cos(start.course), math.sin(start.course)])
        rel = rows[engaged, 0:2] - here
        far = self.release_range(engaged)
        # a target past and drawing away in own astern sector (more than 22.5 deg
        # abaft the beam, where an overtaking ship would come up): the way back to
        # port opens the range too, and the preferred passing distance is enough
        bearing = np.array([wrap_angle(math.atan2(r[1], r[0]) - start.course) for r in rel])
        astern = np.abs(bearing) > _ASTERN_SECTOR
        far = np.where(astern, self._domains.mean_contact()[engaged] + s.pass_margin, far)
        return floor_released(rel[None, :, 0], rel[None, :, 1], rows[engaged, 2],
                              rows[engaged, 3], own[:1], own[1:],
                              np.array([self._route_speed * math.cos(back)]),
                              np.array([self._route_speed * math.sin(back)]), far)[0]
