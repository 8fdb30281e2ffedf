"""The scenario-based COLREGs planner above the NMPC.

Every step, :meth:`ScenarioPlanner.plan` simulates a finite set of behaviours (course
offsets times speed factors) over a long horizon against constant-velocity
predictions of ALL targets, scores each (collision risk with the ship domains, rules
13-17, deviation, transition) and picks the cheapest, held with hysteresis. Targets
are labelled when they become a risk within the action window (TCPA and range
thresholds) and keep the label until past and clear; without an engaged target the
ship follows its route. See docs/planning.md for the design and its sources.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from vesselmpc.charts.field import ObstacleField
from vesselmpc.colav.colregs import ColregsConfig, Situation, classify_geometry
from vesselmpc.colav.cpa import closest_approach
from vesselmpc.conventions import wrap_angle
from vesselmpc.errors import ConfigError
from vesselmpc.planning import cost as costs
from vesselmpc.planning.contact import DomainSet
from vesselmpc.planning.decision import Decision, PlannedTrajectory
from vesselmpc.planning.prediction import (
    OwnStart,
    Prediction,
    ReturnMemo,
    floor_released,
    select,
    simulate,
    take,
)
from vesselmpc.planning.robust import RobustMargin
from vesselmpc.planning.route import Route
from vesselmpc.planning.settings import PlannerSettings
from vesselmpc.planning.target_motion import TargetMotion, TargetScenarios

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
IntArray = NDArray[np.intp]
_STARBOARD_SIDE = math.radians(120.0)  # rad: bearings 0..this are "on the starboard side"
_ASTERN_SECTOR = math.radians(112.5)  # rad: bearings beyond this are in the stern sector
# rad: own course within this of the route's course is on it (for the labels' reference)
_ON_COURSE = math.radians(5.0)


@dataclass(frozen=True)
class PlannerTarget:
    """Static data of one target: id and domain (circle radius or ellipse semi-axes, m)."""

    id: str
    radius: float | None = None
    semi_major: float | None = None
    semi_minor: float | None = None


@dataclass
class _Label:
    situation: Situation = Situation.SAFE
    stand_on_free: bool = False
    floor: float = math.nan  # rule 17(c): own heading when labelled stand-on, rad
    # rule 13(d): re-engaged after an overtaking label, which it keeps; own ship has
    # already made its readily apparent alteration for it
    repeat: bool = False
    history: list[tuple[float, str]] = field(default_factory=list)


class ScenarioPlanner:
    """Scenario-based planner (after Johansen et al. 2016), one decision for all targets.

    Args:
        route: the nominal route.
        route_speed: nominal speed, m/s.
        targets: static data of every target, in the order of the rows given to
            :meth:`plan`.
        own_radius: own circular domain radius, m (circles).
        own_axes: own elliptical domain ``(a, b)``, m (ellipses).
        safety_distance: added to every contact distance, m.
        settings: the planner's settings.
        colregs: the sectors of the situation classifier.
        hazards: the chart's buffered hazards (None: open sea); a behaviour whose
            path enters them is scored as worse than a collision
            (:func:`~vesselmpc.planning.cost.land_penalty`).
        robust: the prediction-uncertainty growth of every target's domain, the same
            as the NMPC's tightening (None or disabled: the nominal domains; see
            :mod:`vesselmpc.planning.contact`).
    """

    def __init__(self, route: Route, route_speed: float, targets: Sequence[PlannerTarget],
                 own_radius: float | None = None, own_axes: tuple[float, float] | None = None,
                 safety_distance: float = 0.0, settings: PlannerSettings | None = None,
                 colregs: ColregsConfig | None = None,
                 hazards: ObstacleField | None = None,
                 robust: RobustMargin | None = None) -> None:
        if not route_speed > 0.0:
            raise ConfigError("reference.speed", f"the route speed must be positive, got "
                              f"{route_speed!r}")
        self.route = route
        self.route_speed = float(route_speed)
        self.settings = settings or PlannerSettings()
        self.colregs = colregs or ColregsConfig()
        self.targets = list(targets)
        self.hazards = hazards
        ellipse = own_axes is not None
        if not ellipse and own_radius is None:
            raise ConfigError("own_ship.domain", "give a radius or semi-axes")
        for i, tg in enumerate(self.targets):
            if ellipse and (tg.semi_major is None or tg.semi_minor is None):
                raise ConfigError(f"targets.{i}.domain.semi_major",
                                  "required for elliptical domains")
            if not ellipse and tg.radius is None:
                raise ConfigError(f"targets.{i}.domain.radius", "required for circular domains")
        margin = None
        if robust is not None and robust.enabled:
            times = np.arange(self.settings.steps + 1, dtype=float) * self.settings.time_step
            margin = robust.margin(times)
        self.domains = DomainSet(
            ellipse=ellipse, own_radius=float(own_radius or 0.0),
            own_axes=own_axes or (0.0, 0.0),
            radii=np.array([float(tg.radius or 0.0) for tg in self.targets]),
            axes=np.array([[float(tg.semi_major or 0.0), float(tg.semi_minor or 0.0)]
                           for tg in self.targets]).reshape(len(self.targets), 2),
            safety_distance=float(safety_distance), margin=margin)
        s = self.settings
        # the grid of offsets x speed factors, plus the parallel track (offset 0 held
        # off the route until clear) as the last behaviour
        grid = [(o, f) for f in s.speed_factors for o in s.course_offsets] + [(0.0, 1.0)]
        self.offsets = np.array([g[0] for g in grid], dtype=float)
        self.factors = np.array([g[1] for g in grid], dtype=float)
        self.nominal_index = int(np.flatnonzero((self.offsets == 0.0) & (self.factors == 1.0))[0])
        self.parallel_index = len(grid) - 1
        self._nominal = np.arange(self.offsets.size) == self.nominal_index
        self._labels = [_Label() for _ in self.targets]
        self._clear_settings = dataclasses.replace(
            self.settings, max_intercept=self.settings.clear_intercept)
        self._motion = TargetMotion(len(self.targets), self.settings.target_motion)
        self._current: int = self.nominal_index
        self._since = -math.inf
        self._last_course: float | None = None
        self._fresh_give_way = False
        self._memo: ReturnMemo = {}
        self._step_cache: dict[tuple[object, ...], FloatArray | BoolArray] = {}
        self.decisions: list[Decision] = []

    # -- public -----------------------------------------------------------------------
    def history(self) -> dict[str, list[tuple[float, str]]]:
        """Per target: the ``(time, label)`` changes of the planner's labels."""
        return {tg.id: list(lab.history) for tg, lab in zip(self.targets, self._labels,
                                                           strict=True)}

    def plan(self, t: float, own_state: FloatArray, target_rows: FloatArray) -> Decision:
        """Decide at time ``t`` (s) from own state ``[x, y, psi, u, v, r]`` and target rows
        ``[north, east, v_north, v_east, heading]`` (one per target, in order).

        While no target is engaged (from the last step) the return to the route may
        intercept it at ``settings.clear_intercept`` in open water; with one engaged,
        at ``max_intercept`` (the turn back is then part of the encounter), and so
        with a chart (a steeper cut back across confined waters: in ``chart_100`` it
        raised the failed QPs from 88 to 125)."""
        configured = self.settings
        if not self._engaged() and self.hazards is None:
            self.settings = self._clear_settings
        try:
            return self._plan(t, own_state, target_rows, configured)
        finally:
            self.settings = configured

    def _plan(self, t: float, own_state: FloatArray, target_rows: FloatArray,
              configured: PlannerSettings) -> Decision:
        """:meth:`plan` with the settings of this step (``configured``: those with
        ``max_intercept``, taken up again as soon as a target is engaged)."""
        start_clock = time.perf_counter()
        start_cpu = time.process_time()
        rows = np.asarray(target_rows, dtype=float).reshape(-1, 5)
        if rows.shape[0] != len(self.targets):
            raise ConfigError("targets", f"expected {len(self.targets)} target rows, got "
                              f"{rows.shape[0]}")
        s = self.settings
        start = self._start(own_state)
        t_rel = np.arange(s.steps + 1) * s.time_step
        self._motion.observe(t, rows)  # constant velocity, or a turn in progress
        # every target's prediction, and the further hypotheses of a turning one (the
        # worst is scored: costs.worst_case)
        scen = self._motion.scenarios(rows, t_rel)
        hold = float(self.route.path_course(np.array([start.north, start.east])))
        release = self.domains.mean_contact() + s.pass_margin

        # the geometry of each distinct predicted path, computed once this step
        geometry = _GeometryMemo(lambda p: self._geometry(p, scen, rows))
        # the labels need the nominal behaviour only (and the route resumed now, with
        # no rule-17(c) floor, for releasing stand-on labels; the nominal behaviour
        # itself when no floor binds): every behaviour is predicted once, after them
        # (the return-to-route rule depends on the engaged targets)
        self._memo = {}  # the returns to the route predicted this step
        self._step_cache = {}  # floors and released targets this step, by engaged set
        nominal, resumed, every = self._simulate_nominal(start, hold, scen, rows, release)
        nominal_geo = geometry(nominal)
        resumed_geo = nominal_geo if resumed is None else geometry(resumed)
        changed = self._update_labels(t, own_state, start, rows, nominal_geo, nominal.t, hold,
                                      resumed_geo, scen, release)
        if self._engaged() and self.settings is not configured:
            # engaged now: the decision is made with the encounter's return intercept
            self.settings = configured
            self._memo, self._step_cache, every = {}, {}, None
        pred = every if every is not None and not changed else \
            self._simulate(start, hold, scen, rows, release)
        geo = geometry(pred)
        engaged = self._engaged()
        situations = {tg.id: lab.situation.value for tg, lab in zip(self.targets, self._labels,
                                                                    strict=True)}
        land = self._land(pred, start, hold, scen, rows, release)
        if not engaged:
            choice, reason, total = self.nominal_index, self._idle_reason(), 0.0
            if land[self.nominal_index] > 0.0 and np.any(land == 0.0):
                # the way back to the route runs onto the chart's hazards: the
                # cheapest behaviour that keeps off them until the route is clear
                total_b = land + costs.deviation(self.offsets, self.factors, self._nominal, s)
                choice = int(np.argmin(total_b))
                total = float(total_b[choice])
                reason = (f"keep off the land: course offset "
                          f"{math.degrees(self.offsets[choice]):+.0f} deg, speed "
                          f"x{self.factors[choice]:.2f} (the route's way back is blocked)")
        else:
            choice, reason, total = self._choose(t, geo, pred, engaged, rows, start, land,
                                                 geometry.last)
        if choice != self._current:
            self._since = t
        self._current = choice
        traj = PlannedTrajectory(t=t + pred.t, north=pred.position[choice, :, 0].copy(),
                                 east=pred.position[choice, :, 1].copy(),
                                 course=pred.course[choice].copy(),
                                 speed=pred.speed[choice].copy(), rate=pred.rate[choice].copy())
        self._last_course = float(traj.course[0])
        decision = Decision(t=t, course_offset=float(self.offsets[choice]),
                            speed_factor=float(self.factors[choice]),
                            manoeuvring=choice != self.nominal_index, situations=situations,
                            engaged=tuple(self.targets[i].id for i in engaged), reason=reason,
                            cost=float(total), trajectory=traj,
                            compute_time=time.perf_counter() - start_clock,
                            cpu_time=time.process_time() - start_cpu)
        self.decisions.append(decision)
        return decision

    # -- steps --------------------------------------------------------------------------
    def _start(self, own_state: FloatArray) -> OwnStart:
        x = np.asarray(own_state, dtype=float).reshape(-1)
        if x.size < 6 or not np.all(np.isfinite(x[:6])):
            raise ConfigError("own_state", "expected 6 finite states [x, y, psi, u, v, r]")
        u, v = float(x[3]), float(x[4])
        # course from the heading (plus sideslip when under way): the course over
        # ground flips when u ~ 0
        course = float(x[2]) + (math.atan2(v, u) if u > 0.5 else 0.0)
        if self._last_course is not None:  # stay continuous with the last plan
            course += 2.0 * math.pi * round((self._last_course - course) / (2.0 * math.pi))
        return OwnStart(float(x[0]), float(x[1]), course, math.hypot(u, v))

    def _engaged(self) -> list[int]:
        return [i for i, lab in enumerate(self._labels) if lab.situation is not Situation.SAFE]

    def _floor_release(self, engaged: list[int]) -> FloatArray:
        """``(len(engaged),)`` m: a rule-17(c) floor stops binding once its target is
        past and clear at least this far (the release range, and twice the margin
        beyond the contact distance)."""
        s = self.settings
        return np.maximum(s.release_range,
                          self.domains.mean_contact()[engaged] + 2.0 * s.pass_margin)

    def _floors(self, start: OwnStart, rows: FloatArray, engaged: list[int]) -> FloatArray:
        """Rule 17(c): the course floors of the engaged targets (NaN: none), rad: those
        of the stand-on targets neither clearly on own starboard side now (bow to beam:
        a target near dead astern changes sides when own ship turns to port) nor past
        and clear (:func:`~vesselmpc.planning.prediction.floor_released`: far enough,
        the range opening on own course and with the route resumed; a faster ship
        that has overtaken stays labelled until 1500 m ahead, and its floor must not
        hold own ship on a parallel track into whatever lies ahead)."""
        key = ("floors", tuple(engaged),
               np.array([self._labels[i].floor for i in engaged], dtype=float).tobytes())
        known = self._step_cache.get(key)
        if known is None:
            known = self._step_cache[key] = self._floors_now(start, rows, engaged)
        return np.array(known, dtype=float)

    def _floors_now(self, start: OwnStart, rows: FloatArray, engaged: list[int]) -> FloatArray:
        """:meth:`_floors`, computed (once per step and engaged set)."""
        heading = math.atan2(math.sin(start.course), math.cos(start.course))
        floors = np.array([math.nan if 0.0 <= wrap_angle(math.atan2(
            rows[i, 1] - start.east, rows[i, 0] - start.north) - heading) <= _STARBOARD_SIDE
            else self._labels[i].floor for i in engaged], dtype=float)
        if not np.isfinite(floors).any():
            return floors
        return np.where(self._released(start, rows, engaged), math.nan, floors)

    def _released(self, start: OwnStart, rows: FloatArray, engaged: list[int]) -> BoolArray:
        """``(len(engaged),)``: the targets past and clear now
        (:func:`~vesselmpc.planning.prediction.floor_released`)."""
        if not engaged:
            return np.zeros(0, dtype=bool)
        key = ("released", tuple(engaged))
        known = self._step_cache.get(key)
        if known is None:
            known = self._step_cache[key] = self._released_now(start, rows, engaged)
        return np.array(known, dtype=bool)

    def _released_now(self, start: OwnStart, rows: FloatArray,
                      engaged: list[int]) -> BoolArray:
        """:meth:`_released`, computed (once per step and engaged set)."""
        s = self.settings
        here = np.array([[start.north, start.east]])
        back = float(self.route.los_course(here, s.lookahead, s.max_intercept)[0])
        own = start.speed * np.array([math.cos(start.course), math.sin(start.course)])
        rel = rows[engaged, 0:2] - here
        far = self._floor_release(engaged)
        # a target past and drawing away in own astern sector (more than 22.5 deg
        # abaft the beam, where an overtaking ship would come up): the way back to
        # port opens the range too, and the preferred passing distance is enough
        bearing = np.array([wrap_angle(math.atan2(r[1], r[0]) - start.course) for r in rel])
        astern = np.abs(bearing) > _ASTERN_SECTOR
        far = np.where(astern, self.domains.mean_contact()[engaged] + s.pass_margin, far)
        return floor_released(rel[None, :, 0], rel[None, :, 1], rows[engaged, 2],
                              rows[engaged, 3], own[:1], own[1:],
                              np.array([self.route_speed * math.cos(back)]),
                              np.array([self.route_speed * math.sin(back)]), far)[0]

    def _land(self, pred: Prediction, start: OwnStart, hold: float, scen: TargetScenarios,
              rows: FloatArray, release: FloatArray) -> FloatArray:
        """``(B,)`` the chart's penalty (:func:`~vesselmpc.planning.cost.land_penalty`)
        of every behaviour on the path it will take.

        The behaviours' prediction holds the rule-17(c) floors over the whole horizon
        (the NMPC is not handed a return to port before the label is released). The
        ship returns to its route once the label is released, so a behaviour whose
        floor-held path meets the chart is checked again on its path with each floor
        lifted at its target's predicted release (``simulate(floor_release=...)``):
        otherwise every starboard alteration for a stand-on target ran straight on
        into whatever land lay ahead and counted as blocked.

        A behaviour is taken up only with ``land_hysteresis`` m to spare beyond the
        safety distance; the one held now and the route are judged by the safety
        distance itself. Without the band a path that grazes the safety distance is
        clear one step and blocked the next, and the decision flips for one step
        (``chart_narrow_channel`` at 210 s: a 15 deg alteration with a stop, taken at
        48.4 m from the grown shore and dropped at 41.9 m five seconds later).
        """
        s = self.settings
        margin = np.full(pred.position.shape[0], s.land_hysteresis)
        margin[[self._current, self.nominal_index]] = 0.0
        land = costs.land_penalty(pred, self.hazards, s, margin)
        hit = np.flatnonzero(land > 0.0)
        engaged = self._engaged()
        if hit.size == 0 or not engaged:
            return land
        floors = self._floors(start, rows, engaged)
        if not np.isfinite(floors).any():
            return land
        hyp, idx = _hypotheses(scen, engaged)
        owner = scen.owner[hyp]
        again = simulate(self.route, s, start, self.route_speed, self.offsets[hit],
                         self.factors[hit], self._nominal[hit], hold, scen.position[hyp],
                         rows[owner, 2:4], release[owner], floors=floors[idx],
                         pass_astern=self._pass_astern(engaged)[idx],
                         floor_release=self._floor_release(engaged)[idx])
        land[hit] = costs.land_penalty(again, self.hazards, s, margin[hit])
        return land

    def _geometry(self, pred: Prediction, scen: TargetScenarios,
                  rows: FloatArray) -> costs.Geometry:
        """The geometry of every behaviour and target, the worst of each target's
        hypotheses (:func:`~vesselmpc.planning.cost.worst_case`)."""
        domains = self.domains if scen.single else self.domains.take(scen.owner)
        geo = costs.geometry(pred, scen.position, rows[scen.owner, 4], domains.contact,
                             4.0 * self.settings.action_range)
        return costs.worst_case(geo, scen.owner, len(self.targets))

    def _pass_astern(self, engaged: list[int]) -> BoolArray:
        """``(K,)`` the engaged targets that also count as clear when the straight
        return passes astern of them (the stand-on ones, :func:`simulate`)."""
        return np.array([self._labels[i].situation.stand_on for i in engaged], dtype=bool)

    def _simulate(self, start: OwnStart, hold: float, scen: TargetScenarios,
                  rows: FloatArray, release: FloatArray,
                  behaviours: IntArray | None = None, exempt: bool = False) -> Prediction:
        """The prediction of the ``behaviours`` (indices; None: all), with ``exempt``
        one more: the nominal behaviour exempt from the rule-17(c) floors. A behaviour
        returns to the route once every hypothesis of every engaged target is past
        and clear."""
        engaged = self._engaged()
        hyp, idx = _hypotheses(scen, engaged)
        tpos, tvel = scen.position[hyp], rows[scen.owner[hyp], 2:4]
        rel_d = release[scen.owner[hyp]]
        floors = self._floors(start, rows, engaged)
        astern = self._pass_astern(engaged)[idx]
        which = np.arange(self.offsets.size) if behaviours is None else behaviours
        free = None
        if exempt:
            which = np.append(which, self.nominal_index)
            free = np.arange(which.size) == which.size - 1
        return simulate(self.route, self.settings, start, self.route_speed,
                        self.offsets[which], self.factors[which], self._nominal[which], hold,
                        tpos, tvel, rel_d, floors=floors, floor_exempt=free,
                        pass_astern=astern, memo=self._memo)

    def _simulate_nominal(self, start: OwnStart, hold: float, scen: TargetScenarios,
                          rows: FloatArray, release: FloatArray
                          ) -> tuple[Prediction, Prediction | None, Prediction | None]:
        """The nominal behaviour's prediction and, with a binding rule-17(c) floor, the
        route resumed now without the floors (else None), one row each (the same
        numbers as those rows of :meth:`_simulate` of every behaviour). On a route of
        one leg they are predicted alone (each in Python floats, much cheaper than
        a step of every behaviour, :func:`~vesselmpc.planning.prediction.simulate`);
        on a route of more legs every behaviour is predicted with them, the third
        item (else None)."""
        engaged = self._engaged()
        n = self.offsets.size
        alone = self.route.n_legs == 1
        which = np.array([self.nominal_index]) if alone else None
        if not np.isfinite(self._floors(start, rows, engaged)).any():
            pred = self._simulate(start, hold, scen, rows, release, which)
            if alone:
                return pred, None, None
            return _rows(pred, self.nominal_index, 1), None, pred
        both = self._simulate(start, hold, scen, rows, release, which, exempt=True)
        m = both.clear_step.size - 1  # the exempt row
        every = None if alone else select(both, slice(0, n))
        return _rows(both, 0 if alone else self.nominal_index, 1), _rows(both, m, 1), every

    def _nominal_without_floor(self, k: int, start: OwnStart, hold: float,
                               scen: TargetScenarios, rows: FloatArray, release: FloatArray,
                               engaged: list[int]) -> costs.Geometry | None:
        """The geometry of the nominal behaviour with the rule-17(c) floors of the
        ``engaged`` targets other than ``k`` (None when none of them binds: then it is
        the route resumed without floors)."""
        floors = self._floors(start, rows, engaged)
        if k in engaged:
            floors[engaged.index(k)] = math.nan
        if not np.isfinite(floors).any():
            return None
        hyp, idx = _hypotheses(scen, engaged)
        n = slice(self.nominal_index, self.nominal_index + 1)
        pred = simulate(self.route, self.settings, start, self.route_speed, self.offsets[n],
                        self.factors[n], self._nominal[n], hold, scen.position[hyp],
                        rows[scen.owner[hyp], 2:4], release[scen.owner[hyp]],
                        floors=floors[idx], pass_astern=self._pass_astern(engaged)[idx])
        return self._geometry(pred, scen, rows)

    def _at_risk(self, k: int, rows: FloatArray, here: FloatArray, own_v: FloatArray,
                 nominal: costs.Geometry, t_rel: FloatArray, tcpa_limit: float,
                 range_limit: float | None = None) -> bool:
        """Target ``k`` is a risk of collision to act on: its pass on the nominal
        behaviour comes inside the preferred distance within ``tcpa_limit`` s, it is
        within ``range_limit`` m (default: the action range) and the range is
        closing."""
        s = self.settings
        limit = s.action_range if range_limit is None else range_limit
        rel = rows[k, 0:2] - here
        i_cpa = int(nominal.cpa_index[0, k])
        contact = float(nominal.contact[0, k, i_cpa])
        return bool(float(nominal.min_distance[0, k]) < contact + s.pass_margin
                    and t_rel[i_cpa] <= tcpa_limit and float(np.hypot(*rel)) <= limit
                    and float(rel @ (rows[k, 2:4] - own_v)) <= 0.0)

    def _update_labels(self, t: float, own_state: FloatArray, start: OwnStart,
                       rows: FloatArray, nominal: costs.Geometry, t_rel: FloatArray,
                       route_course: float, resumed: costs.Geometry,
                       scen: TargetScenarios, release: FloatArray) -> bool:
        """Engage, hold and release the situation labels; True when the set changed.

        A target engaged while own ship is manoeuvring for another, or turning back
        to the route after it, is classified
        against the route's course (``route_course``, rad), not the manoeuvre's: the
        situation is that of the ships on their courses (a head-on target seen 30
        degrees to port during a starboard alteration is still head-on, not a crossing
        from port whose rule 17 would forbid the return to the route).
        """
        s = self.settings
        # manoeuvring, or turning back to the route after a manoeuvre (the nominal
        # behaviour on a line of sight that still differs from the route's course)
        manoeuvring = (self._current != self.nominal_index
                       or abs(wrap_angle(start.course - route_course)) > _ON_COURSE)
        ref_course = route_course if manoeuvring else start.course
        ref_heading = route_course if manoeuvring else float(own_state[2])
        changed = False
        self._fresh_give_way = False
        own_v = start.speed * np.array([math.cos(start.course), math.sin(start.course)])
        engaged_before = self._engaged()
        released = self._released(start, rows, engaged_before)
        heading = float(own_state[2])
        here = np.array([start.north, start.east])
        # one decision for every target in the conflict (rule 8, issue 10): while a
        # target is engaged, or becomes engaged now, the others whose pass comes
        # inside the preferred distance within group_tcpa are engaged with it, so
        # the manoeuvre made now is chosen for them too
        # inside the action window (TCPA and range) a target is engaged alone; a
        # grouped one needs only its pass within group_tcpa, at any range: a head-on
        # ship closing at twice own speed is 6-7 km away 10 minutes before its pass,
        # and a decision made now without it (the route's way back, the side chosen)
        # runs into it (random_200 runs 6 and 99: a first alteration to port for the
        # target engaged, the head-on ship 4.8-6.6 km ahead left out)
        grouped = bool(engaged_before) or any(
            self._at_risk(k, rows, here, own_v, nominal, t_rel, s.action_tcpa)
            for k, lab in enumerate(self._labels) if lab.situation is Situation.SAFE)
        for k, lab in enumerate(self._labels):
            rel = rows[k, 0:2] - here
            rng = float(np.hypot(*rel))
            rel_v = rows[k, 2:4] - own_v
            opening = float(rel @ rel_v) > 0.0
            bearing = wrap_angle(math.atan2(rel[1], rel[0]) - heading)
            i_cpa = int(nominal.cpa_index[0, k])
            contact = float(nominal.contact[0, k, i_cpa])
            at_risk = self._at_risk(k, rows, here, own_v, nominal, t_rel, s.action_tcpa) or (
                grouped and self._at_risk(k, rows, here, own_v, nominal, t_rel,
                                          max(s.action_tcpa, s.group_tcpa), math.inf))
            if lab.situation is Situation.SAFE:
                if at_risk:
                    alpha = wrap_angle(math.atan2(rel[1], rel[0]) + math.pi - float(rows[k, 4]))
                    course_t = math.atan2(rows[k, 3], rows[k, 2]) if np.hypot(
                        *rows[k, 2:4]) > 1e-6 else float(rows[k, 4])
                    ref_bearing = wrap_angle(math.atan2(rel[1], rel[0]) - ref_heading)
                    situation = classify_geometry(ref_bearing, alpha,
                                                  wrap_angle(course_t - ref_course),
                                                  self.colregs)
                    previous = _last_label(lab.history)
                    # rule 13(d): a subsequent alteration of the bearing does not make
                    # the overtaking vessel a crossing vessel until she is finally past
                    # and clear; a risk again (own ship returning to the route across
                    # the bow of the vessel she has just overtaken) means she is not
                    lab.repeat = previous in (Situation.OVERTAKING, Situation.OVERTAKEN)
                    lab.situation = previous if lab.repeat and previous is not None \
                        else situation
                    lab.stand_on_free = False
                    # rule 17(c) binds "in a crossing situation" only: a ship being
                    # overtaken may turn to port out of the overtaker's way (rule 17(a)(ii))
                    lab.floor = heading if lab.situation is Situation.CROSSING_STAND_ON \
                        else math.nan
                    self._fresh_give_way |= lab.situation.give_way and not lab.repeat
                    lab.history.append((t, lab.situation.value))
                    changed = True
                elif not lab.history:
                    lab.history.append((t, Situation.SAFE.value))
                continue
            if lab.situation.stand_on and not lab.stand_on_free:
                soon = t_rel[i_cpa] <= s.stand_on_action_tcpa and (
                    rng <= s.stand_on_action_range
                    or t_rel[i_cpa] <= 0.5 * s.stand_on_action_tcpa)
                lab.stand_on_free = (float(nominal.min_distance[0, k]) < contact + s.pass_margin
                                     and soon)
            behind = abs(bearing) >= 0.5 * math.pi or rng >= 3.0 * s.release_range
            # hysteresis: not while resuming the route (predicted without the
            # 17(c) floors) would bring it inside the preferred distance again
            # (the label would flicker, and every new stand-on label would move
            # the rule-17(c) floor)
            i_again = int(resumed.cpa_index[0, k])
            again = (float(resumed.min_distance[0, k])
                     < float(resumed.contact[0, k, i_again]) + s.pass_margin and i_again > 0)
            std = opening and rng >= s.release_range and behind
            floor_off = (lab.situation.stand_on and k in engaged_before
                         and bool(released[engaged_before.index(k)]))
            if (std or floor_off) and not again:
                # ... nor while the path own ship will take once the label is gone, the
                # nominal behaviour with the other targets' rule-17(c) floors, would:
                # that is the test that engages a target (random_200 run 155: a
                # stand-on label released on the route resumed without floors, engaged
                # again on the nominal path one step later, six times over, each time
                # with a new floor)
                others = self._nominal_without_floor(k, start, route_course, scen, rows,
                                                     release, engaged_before)
                if others is not None:
                    i_o = int(others.cpa_index[0, k])
                    again = (float(others.min_distance[0, k])
                             < float(others.contact[0, k, i_o]) + s.pass_margin and i_o > 0)
            # a stand-on target that passes wide whether own ship holds its present
            # course or resumes the route now (predicted without the floor) brings no
            # risk of collision: rule 17 (and its 17(c) floor) no longer applies
            wide = contact + 2.0 * s.pass_margin
            clear_anyway = (lab.situation.stand_on and not lab.stand_on_free
                            and rng >= s.release_range
                            and float(resumed.min_distance[0, k]) >= wide
                            and _wide_pass(rel, rows[k, 2:4], own_v, s.horizon, wide))
            # a stand-on target whose rule-17(c) floor has lifted (past and clear: far,
            # the range opening on own course and with the route resumed) and which
            # resuming the route would not bring inside the preferred distance: its
            # label ends with the floor (a faster ship that has overtaken is past and
            # clear ahead long before the 1500 m of a target not abaft the beam)
            floor_clear = floor_off and not again
            if (std and not again) or clear_anyway or floor_clear:
                lab.situation = Situation.SAFE
                lab.stand_on_free = False
                lab.floor = math.nan
                lab.history.append((t, Situation.SAFE.value))
                changed = True
        return changed

    def _choose(self, t: float, geo: costs.Geometry, pred: Prediction, engaged: list[int],
                rows: FloatArray, start: OwnStart, land: FloatArray,
                paths: IntArray) -> tuple[int, str, float]:
        """The behaviour to take, why and its cost (``paths`` ``(B,)``: the same number
        for behaviours of the same path, :class:`_GeometryMemo`)."""
        s = self.settings
        labels = [lab.situation for lab in self._labels]
        port_side = []
        for k in range(len(self.targets)):
            rel = rows[k, 0:2] - np.array([start.north, start.east])
            port_side.append(wrap_angle(math.atan2(rel[1], rel[0]) - start.course) < 0.0)
        trusted = np.array([lab.situation.stand_on and not lab.stand_on_free
                            for lab in self._labels], dtype=bool)
        # the risk of each distinct path once (the nominal behaviour's on its own:
        # it trusts the stand-on targets)
        _, first, inverse = np.unique(2 * paths + self._nominal, return_index=True,
                                      return_inverse=True)
        risk = costs.risk(_take_rows(geo, first), pred.t, s, trusted,
                          self._nominal[first])[inverse] + land
        rules = costs.colregs_penalty(geo, labels, [lab.stand_on_free for lab in self._labels],
                                      port_side, self.offsets, self._nominal, s)
        dev = (costs.deviation(self.offsets, self.factors, self._nominal, s)
               + costs.detour(pred, s, self.route))
        trans = costs.transition(self.offsets, self.factors, self._current, self._nominal, s)
        total = risk + rules + dev + trans
        magnitude = np.abs(self.offsets)
        give_way = any(labels[k] in (Situation.CROSSING_GIVE_WAY, Situation.OVERTAKING)
                       and not self._labels[k].repeat for k in engaged)
        head_on = any(labels[k] is Situation.HEAD_ON for k in engaged)
        minimum = max(s.min_give_way_offset if give_way else 0.0,
                      s.min_head_on_offset if head_on else 0.0)
        current = self._current
        # a give-way or head-on target engaged now while own ship holds a port
        # alteration (made for another target, rule 13 lets an overtaking ship pass
        # either side): the decision is made again, to starboard (rules 14, 15)
        wrong_side = self._fresh_give_way and self.offsets[current] < 0.0
        fresh = self._fresh_give_way and (abs(self.offsets[current]) < minimum - 1e-9
                                          or wrong_side)
        if current == self.nominal_index or fresh:
            # the first alteration is readily apparent, also for a give-way or head-on
            # target engaged while own ship makes a smaller alteration for another
            # (a stand-on ship's action under rule 17(a)(ii))
            small = (magnitude < minimum - 1e-9) & ~self._nominal
            starboard = (self.offsets > 0.0) & (magnitude >= minimum - 1e-9)
            if minimum > 0.0 and np.any(starboard) and np.all(land[starboard] > 0.0):
                # the chart blocks every readily apparent starboard alteration: a
                # substantial speed reduction on the course is readily apparent too
                # (rules 8(b), 8(e)), where a turn to port would cross the target's
                # intentions (rules 15, 17(c))
                small &= ~((self.offsets == 0.0) & (self.factors <= 0.5) & (land == 0.0))
            total = np.where(small, np.inf, total)
        if self.hazards is not None and (give_way or head_on):
            # near land, with a head-on or give-way target engaged, a turn to port
            # crosses the target's intentions and, in a fairway, leaves the starboard
            # side (rules 9, 14, 15): a starboard alteration or a speed reduction is
            # the action, a port turn only when every other behaviour is predicted to
            # collide or runs aground
            port = self.offsets < 0.0
            if np.any(~port & np.isfinite(total) & (risk < s.weights.collision)):
                total = np.where(port, np.inf, total)
        if current != self.nominal_index and pred.clear_step[current] > 0 \
                and risk[current] < s.weights.clearance:
            # hold the manoeuvre until the engaged targets are past and clear (the
            # prediction's return rule), unless the route passes them with twice the
            # margin and breaks no rule: resuming earlier would turn back into the
            # encounter
            n = self.nominal_index
            wide = all(geo.min_distance[n, k] >= float(geo.contact[n, k, geo.cpa_index[n, k]])
                       + 2.0 * s.pass_margin for k in engaged)
            if not (wide and rules[n] == 0.0):
                total[n] = np.inf
            if self.hazards is not None and self.factors[current] < 1.0 \
                    and np.isfinite(total[current]):
                # near land a speed reduction (the action when the chart blocks the
                # turn) is held the same way: no faster behaviour until the targets
                # are past and clear, unless it passes them with twice the margin
                # (rule 8(d)); not once the reduction itself is no longer admissible
                # (a port turn with a stop, ruled out now that a starboard or steady
                # behaviour keeps clear: holding its speed left only the stops, with
                # a predicted collision, chart_narrow_channel at 5 s)
                contact = np.take_along_axis(geo.contact, geo.cpa_index[..., None],
                                             axis=2)[..., 0]
                clear = np.all(geo.min_distance[:, engaged] >= contact[:, engaged]
                               + 2.0 * s.pass_margin, axis=1)
                faster = self.factors > self.factors[current]
                total = np.where(faster & ~clear, np.inf, total)
        best = int(np.argmin(total))
        held = (self._current != self.nominal_index and t - self._since < s.hold_time
                and not wrong_side and np.isfinite(total[self._current])
                and risk[self._current] < s.weights.collision)
        if held:
            best = self._current
        names = ", ".join(f"{self.targets[k].id} {labels[k].value}" for k in engaged)
        nominal_pass = float(np.min(geo.min_distance[self.nominal_index, engaged]))
        chosen_pass = float(np.min(geo.min_distance[best, engaged]))
        if best == self.nominal_index:
            what = "keep course and speed" if any(labels[k].stand_on for k in engaged) \
                else "follow the route"
        else:
            side = "starboard" if self.offsets[best] > 0 else "port"
            what = (f"alter {abs(math.degrees(self.offsets[best])):.0f} deg to {side}"
                    if self.offsets[best] != 0 else "steady on the route's course")
            if self.factors[best] < 1.0:
                what += f", speed x{self.factors[best]:.2f}"
        reason = (f"{names}: {what} (planned pass {chosen_pass:.0f} m; on the route "
                  f"{nominal_pass:.0f} m){' [held]' if held else ''}")
        return best, reason, float(total[best])

    def _idle_reason(self) -> str:
        s = self.settings
        if self._current != self.nominal_index:
            return "past and clear: resume the route (rule 8(d))"
        return (f"follow the route: no target inside the preferred passing distance within "
                f"{s.action_tcpa:.0f} s and {s.action_range:.0f} m")


class _GeometryMemo:
    """The geometry (:meth:`ScenarioPlanner._geometry`, given as ``compute``) of
    predicted paths against one step's target predictions, computed once per distinct
    path: behaviours whose paths are the same to the last bit (those that return to
    the route at once, every one without an engaged target) and the paths a later
    prediction of the step shares with an earlier one (the nominal behaviour predicted
    alone, then with every behaviour) take the rows computed before. Each behaviour's
    geometry depends on its own path only, so the result is the same as computing
    every row."""

    def __init__(self, compute: Callable[[Prediction], costs.Geometry]) -> None:
        self._compute = compute
        self._index: dict[bytes, int] = {}
        self._parts: list[costs.Geometry] = []
        self._bank: costs.Geometry | None = None
        self.last: IntArray = np.zeros(0, dtype=np.intp)
        """Of the last prediction: every behaviour's path (the same number for the
        same path)."""

    def __call__(self, pred: Prediction) -> costs.Geometry:
        keys = [p.tobytes() + c.tobytes() for p, c in zip(pred.position, pred.course,
                                                          strict=True)]
        new: dict[bytes, int] = {}
        for b, key in enumerate(keys):
            if key not in self._index and key not in new:
                new[key] = b
        if new:
            part = self._compute(take(pred, np.fromiter(new.values(), dtype=np.intp)))
            base = len(self._index)
            for j, key in enumerate(new):
                self._index[key] = base + j
            self._parts.append(part)
            self._bank = None
        if self._bank is None:
            self._bank = _concat(self._parts)
        self.last = np.array([self._index[k] for k in keys], dtype=np.intp)
        return _take_rows(self._bank, self.last)


def _concat(parts: list[costs.Geometry]) -> costs.Geometry:
    """Geometries of behaviours one after the other (first axis)."""
    if len(parts) == 1:
        return parts[0]
    fields = [f.name for f in dataclasses.fields(costs.Geometry)]
    return costs.Geometry(**{f: np.concatenate([np.broadcast_to(
        getattr(g, f), g.distance.shape if f == "contact" else getattr(g, f).shape)
        for g in parts], axis=0) for f in fields})


def _take_rows(geo: costs.Geometry, index: IntArray) -> costs.Geometry:
    """The geometry of the behaviours ``index``."""
    contact = np.broadcast_to(geo.contact, geo.distance.shape)
    return costs.Geometry(distance=geo.distance[index], contact=contact[index],
                          cpa_index=geo.cpa_index[index], min_distance=geo.min_distance[index],
                          lateral_at_cpa=geo.lateral_at_cpa[index],
                          crosses_ahead=geo.crosses_ahead[index],
                          ahead_distance=geo.ahead_distance[index])


def _last_label(history: list[tuple[float, str]]) -> Situation | None:
    """The last label other than safe in a label history (None: never engaged)."""
    for _, value in reversed(history):
        if value != Situation.SAFE.value:
            return Situation(value)
    return None


def _rows(pred: Prediction, first: int, count: int) -> Prediction:
    """``count`` behaviours of a prediction from ``first`` on."""
    return select(pred, slice(first, first + count))


def _wide_pass(rel: FloatArray, target_v: FloatArray, own_v: FloatArray, horizon: float,
               distance: float) -> bool:
    """True when the constant-velocity pass of a target (relative position ``rel`` m,
    velocity ``target_v`` m/s) with own velocity ``own_v`` within ``horizon`` s is at
    least ``distance`` m."""
    t = min(max(float(closest_approach((0.0, 0.0), own_v, rel, target_v).tcpa), 0.0), horizon)
    return float(np.hypot(*(rel + (target_v - own_v) * t))) >= distance


def _hypotheses(scen: TargetScenarios, engaged: list[int]) -> tuple[IntArray, IntArray]:
    """The hypotheses of the engaged targets (indices into ``scen``) and, for each,
    its target's place in ``engaged`` (ascending target indices)."""
    hyp = np.flatnonzero(np.isin(scen.owner, engaged))
    return hyp, np.searchsorted(np.asarray(engaged, dtype=int), scen.owner[hyp])
