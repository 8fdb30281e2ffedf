"""The scenario-based COLREGs planner above the NMPC.

Every step, :meth:`ScenarioPlanner.plan` simulates a finite set of behaviours (course
offsets times speed factors, :mod:`vesselmpc.planning.behaviours`) over a long horizon
against constant-velocity predictions of ALL targets
(:mod:`vesselmpc.planning.prediction`), scores each (collision risk with the ship
domains, rules 13-17, deviation, transition: :mod:`vesselmpc.planning.cost`) and picks
the cheapest, held with hysteresis (:mod:`vesselmpc.planning.choice`). Targets are
labelled when they become a risk within the action window (TCPA and range thresholds)
and keep the label until past and clear (:mod:`vesselmpc.planning.labels`, with the
rule-17(c) floors of :mod:`vesselmpc.planning.stand_on_floors`); without an engaged
target the ship follows its route. See docs/planning.md for the design and its sources.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vesselmpc.charts.field import ObstacleField
from vesselmpc.colav.colregs import ColregsConfig, Situation
from vesselmpc.conventions import BoolArray, FloatArray, IntArray
from vesselmpc.errors import ConfigError
from vesselmpc.planning import cost as costs
from vesselmpc.planning.behaviours import Behaviours
from vesselmpc.planning.choice import choose, choose_idle
from vesselmpc.planning.contact import DomainSet
from vesselmpc.planning.decision import Decision, PlannedTrajectory
from vesselmpc.planning.geometry_memo import GeometryMemo
from vesselmpc.planning.labels import (
    Label,
    behaviour_changed,
    committed,
    engaged_targets,
    motion,
    update_labels,
)
from vesselmpc.planning.predicted_paths import OwnStart, Prediction, ReturnMemo, select
from vesselmpc.planning.prediction import simulate
from vesselmpc.planning.received_routes import ReceivedRoutes
from vesselmpc.planning.return_intercept import (
    STEADY_INTERCEPT,
    MeetingWatch,
    closing_on_steep_return,
)
from vesselmpc.planning.robust import RobustMargin
from vesselmpc.planning.route import Route
from vesselmpc.planning.settings import PlannerSettings
from vesselmpc.planning.stand_on_floors import StandOnFloors
from vesselmpc.planning.target_motion import TargetMotion, TargetScenarios


@dataclass(frozen=True)
class PlannerTarget:
    """Static data of one target: id and domain (circle radius or ellipse semi-axes, m)."""

    id: str
    radius: float | None = None
    semi_major: float | None = None
    semi_minor: float | None = None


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
        if hazards is not None and self.settings.manoeuvre == "committed":
            # confined waters: a fairway is narrower than the passing distance of
            # the committed manoeuvre; the earlier choice with pass_margin decides
            # (docs/planning.md)
            self.settings = dataclasses.replace(
                self.settings, manoeuvre="eased",
                give_way_pass_margin=min(self.settings.give_way_pass_margin,
                                         self.settings.pass_margin))
        self.colregs = colregs or ColregsConfig()
        self.targets = list(targets)
        self.hazards = hazards
        ellipse = own_axes is not None
        if not ellipse and own_radius is None:
            raise ConfigError("own_ship.domain", "give a radius or semi-axes")
        for i, tg in enumerate(self.targets):
            _check_domain(f"targets.{i}", tg, ellipse)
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
        self.behaviours = Behaviours.grid(self.settings)
        self._labels = [Label() for _ in self.targets]
        self._clear_settings = dataclasses.replace(
            self.settings, max_intercept=self.settings.clear_intercept)
        self._steady_settings = dataclasses.replace(self.settings,
                                                    max_intercept=STEADY_INTERCEPT)
        self._meeting = MeetingWatch()
        self._motion = TargetMotion(len(self.targets), self.settings.target_motion)
        self._current: int = self.behaviours.nominal_index
        self._since = -math.inf
        self._last_course: float | None = None
        self._fresh_give_way = False
        self._memo: ReturnMemo = {}
        # the engaged targets' course and speed when the manoeuvre held was decided
        # (or when they joined it): a change beyond the thresholds lets the
        # committed manoeuvre be decided again
        self._seen: dict[int, tuple[float, float]] = {}
        # per target: forward of own beam at this step's start (for _cpa_past)
        self._forward: BoolArray = np.zeros(len(self.targets), dtype=bool)
        self._floors = StandOnFloors(route, self.route_speed, self.domains, self._labels,
                                     self.settings)
        self.decisions: list[Decision] = []
        self.received: ReceivedRoutes | None = None
        """The routes the targets broadcast (``[intent]``): a target with a trusted
        route is predicted along it (:mod:`vesselmpc.planning.received_routes`)."""

    # -- public -----------------------------------------------------------------------
    def history(self) -> dict[str, list[tuple[float, str]]]:
        """Per target: the ``(time, label)`` changes of the planner's labels."""
        return {tg.id: list(lab.history) for tg, lab in zip(self.targets, self._labels,
                                                           strict=True)}

    def add_target(self, target: PlannerTarget) -> None:
        """Plan for one more target from the next :meth:`plan` on (a ship first seen
        during the run); its row follows the others'. Its label starts safe."""
        if any(tg.id == target.id for tg in self.targets):
            raise ConfigError(f"targets.{target.id}", "is known to the planner already")
        _check_domain(f"targets.{target.id}", target, self.domains.ellipse)
        self.targets.append(target)
        self.domains = self.domains.with_target(
            float(target.radius or 0.0),
            (float(target.semi_major or 0.0), float(target.semi_minor or 0.0)))
        self._labels.append(Label())  # the floors share this list
        self._motion.add()
        self._floors.set_domains(self.domains)

    def plan(self, t: float, own_state: FloatArray, target_rows: FloatArray) -> Decision:
        """Decide at time ``t`` (s) from own state ``[x, y, psi, u, v, r]`` and target rows
        ``[north, east, v_north, v_east, heading]`` (one per target, in order).

        While no target is engaged (from the last step) the return to the route may
        intercept it at ``settings.clear_intercept`` in open water; with one engaged,
        at ``max_intercept`` (the turn back is then part of the encounter), and so
        with a chart (a steeper cut back across confined waters: in ``chart_100`` it
        raised the failed QPs from 88 to 125). With ``manoeuvre = "committed"``
        not while a target within ``action_range`` would be closing on that steeper
        return (a ship just released, drawing clear of the held alteration, that the
        steeper turn back would close again)."""
        configured = self.settings
        if self._engaged():
            self._meeting.reset()
        elif self.hazards is None:
            if self._meeting.update(self.route, self.settings, self.route_speed,
                                    own_state, target_rows):
                self.settings = self._steady_settings
            elif not closing_on_steep_return(self.route, self.settings, self.route_speed,
                                             own_state, target_rows):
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
        self._forward = np.abs(start.bearings(rows)) < 0.5 * math.pi
        t_rel = np.arange(s.steps + 1) * s.time_step
        self._motion.observe(t, rows)  # constant velocity, or a turn in progress
        # every target's prediction, and the further hypotheses of a turning one (the
        # worst is scored: costs.worst_case)
        scen = self._motion.scenarios(rows, t_rel)
        if self.received is not None:  # a broadcast route replaces the motion's
            scen = self.received.predict(t, [tg.id for tg in self.targets], rows, t_rel, scen)
        hold = float(self.route.path_course(np.array([start.north, start.east])))
        release = self.domains.mean_contact() + s.pass_margin

        # the geometry of each distinct predicted path, computed once this step
        geometry = GeometryMemo(lambda p: self._geometry(p, scen, rows))
        # the labels need the nominal behaviour only (and the route resumed now, with
        # no rule-17(c) floor, for releasing stand-on labels; the nominal behaviour
        # itself when no floor binds): every behaviour is predicted once, after them
        # (the return-to-route rule depends on the engaged targets)
        self._memo = {}  # the returns to the route predicted this step
        self._floors.new_step(s)  # floors and released targets this step, by engaged set
        nominal, resumed, every = self._simulate_nominal(start, hold, scen, rows, release)
        nominal_geo = geometry(nominal)
        resumed_geo = nominal_geo if resumed is None else geometry(resumed)
        before = self._engaged()
        changed, self._fresh_give_way = update_labels(
            self._labels, t, own_state, start, rows, nominal_geo, nominal.t, hold, resumed_geo,
            settings=s, colregs=self.colregs,
            holding=self._current != self.behaviours.nominal_index,
            released=self._floors.released(start, rows, before),
            without_floor=lambda k: self._nominal_without_floor(k, start, hold, scen, rows,
                                                                release, before))
        if self._engaged() and self.settings is not configured:
            # engaged now: the decision is made with the encounter's return intercept
            self.settings = configured
            self._memo, every = {}, None
            self._floors.new_step(configured)
        pred = every if every is not None and not changed else \
            self._simulate(start, hold, scen, rows, release)
        geo = geometry(pred)
        engaged = self._engaged()
        situations = {tg.id: lab.situation.value for tg, lab in zip(self.targets, self._labels,
                                                                    strict=True)}
        land = self._land(pred, start, hold, scen, rows, release)
        b = self.behaviours
        if not engaged:
            choice, reason, total = choose_idle(land, behaviours=b, current=self._current,
                                                settings=self.settings)
        else:
            altered = [k for k in engaged
                       if behaviour_changed(rows[k], self._seen.get(k), self.settings)]
            choice, reason, total = choose(
                t, geo, pred, engaged, rows, start, land, geometry.last, behaviours=b,
                labels=self._labels, ids=[tg.id for tg in self.targets],
                current=self._current, since=self._since,
                fresh_give_way=self._fresh_give_way, near_land=self.hazards is not None,
                route=self.route, settings=self.settings, changed=altered)
        if choice != self._current:
            self._since = t
            self._seen = {}
        self._seen = {k: self._seen.get(k) or motion(rows[k]) for k in engaged}
        self._current = choice
        traj = PlannedTrajectory(t=t + pred.t, north=pred.position[choice, :, 0].copy(),
                                 east=pred.position[choice, :, 1].copy(),
                                 course=pred.course[choice].copy(),
                                 speed=pred.speed[choice].copy(), rate=pred.rate[choice].copy())
        self._last_course = float(traj.course[0])
        decision = Decision(t=t, course_offset=float(b.offsets[choice]),
                            speed_factor=float(b.factors[choice]),
                            manoeuvring=choice != b.nominal_index, situations=situations,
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
        return engaged_targets(self._labels)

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
        margin[[self._current, self.behaviours.nominal_index]] = 0.0
        land = costs.land_penalty(pred, self.hazards, s, margin)
        hit = np.flatnonzero(land > 0.0)
        engaged = self._engaged()
        if hit.size == 0 or not engaged:
            return land
        floors = self._floors.floors(start, rows, engaged)
        if not np.isfinite(floors).any():
            return land
        hyp, idx = _hypotheses(scen, engaged)
        owner = scen.owner[hyp]
        b = self.behaviours
        again = simulate(self.route, s, start, self.route_speed, b.offsets[hit],
                         b.factors[hit], b.nominal[hit], hold, scen.position[hyp],
                         rows[owner, 2:4], release[owner], floors=floors[idx],
                         pass_astern=self._pass_astern(engaged)[idx],
                         cpa_past=self._cpa_past(engaged)[idx],
                         floor_release=self._floors.release_range(engaged)[idx])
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

    def _cpa_past(self, engaged: list[int]) -> BoolArray:
        """``(K,)`` the engaged targets clear only once their CPA is past (head-on
        and crossing ships, ``manoeuvre = "committed"``: :func:`simulate`)."""
        if not committed(self.settings, self._labels):
            return np.zeros(len(engaged), dtype=bool)
        # a crossing stand-on ship forward of the beam is on own port bow: the
        # return to the route, a turn to port, waits for her CPA too (rule 17(c));
        # abaft the beam (converging from the port quarter, she may never draw
        # ahead) the return waits only until it passes astern of her or the range
        # opens, as for the other stand-on ships
        return np.array([self._labels[i].situation in (Situation.HEAD_ON,
                                                       Situation.CROSSING_GIVE_WAY)
                         or (self._labels[i].situation is Situation.CROSSING_STAND_ON
                             and bool(self._forward[i]))
                         for i in engaged], dtype=bool)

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
        floors = self._floors.floors(start, rows, engaged)
        astern = self._pass_astern(engaged)[idx]
        b = self.behaviours
        which = np.arange(b.offsets.size) if behaviours is None else behaviours
        free = None
        if exempt:
            which = np.append(which, b.nominal_index)
            free = np.arange(which.size) == which.size - 1
        return simulate(self.route, self.settings, start, self.route_speed, b.offsets[which],
                        b.factors[which], b.nominal[which], hold, tpos, tvel, rel_d,
                        floors=floors, floor_exempt=free, pass_astern=astern,
                        cpa_past=self._cpa_past(engaged)[idx], memo=self._memo)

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
        n = self.behaviours.offsets.size
        nominal = self.behaviours.nominal_index
        alone = self.route.n_legs == 1
        which = np.array([nominal]) if alone else None
        if not np.isfinite(self._floors.floors(start, rows, engaged)).any():
            pred = self._simulate(start, hold, scen, rows, release, which)
            if alone:
                return pred, None, None
            return _rows(pred, nominal, 1), None, pred
        both = self._simulate(start, hold, scen, rows, release, which, exempt=True)
        m = both.clear_step.size - 1  # the exempt row
        every = None if alone else select(both, slice(0, n))
        return _rows(both, 0 if alone else nominal, 1), _rows(both, m, 1), every

    def _nominal_without_floor(self, k: int, start: OwnStart, hold: float,
                               scen: TargetScenarios, rows: FloatArray, release: FloatArray,
                               engaged: list[int]) -> costs.Geometry | None:
        """The geometry of the nominal behaviour with the rule-17(c) floors of the
        ``engaged`` targets other than ``k`` (None when none of them binds: then it is
        the route resumed without floors)."""
        floors = self._floors.floors(start, rows, engaged)
        if k in engaged:
            floors[engaged.index(k)] = math.nan
        if not np.isfinite(floors).any():
            return None
        hyp, idx = _hypotheses(scen, engaged)
        b = self.behaviours
        n = slice(b.nominal_index, b.nominal_index + 1)
        pred = simulate(self.route, self.settings, start, self.route_speed, b.offsets[n],
                        b.factors[n], b.nominal[n], hold, scen.position[hyp],
                        rows[scen.owner[hyp], 2:4], release[scen.owner[hyp]],
                        floors=floors[idx], pass_astern=self._pass_astern(engaged)[idx],
                        cpa_past=self._cpa_past(engaged)[idx])
        return self._geometry(pred, scen, rows)


def _check_domain(where: str, target: PlannerTarget, ellipse: bool) -> None:
    """A target's domain has the sizes of the run's shape (``where``: its field)."""
    if ellipse and (target.semi_major is None or target.semi_minor is None):
        raise ConfigError(f"{where}.domain.semi_major", "required for elliptical domains")
    if not ellipse and target.radius is None:
        raise ConfigError(f"{where}.domain.radius", "required for circular domains")


def _rows(pred: Prediction, first: int, count: int) -> Prediction:
    """``count`` behaviours of a prediction from ``first`` on."""
    return select(pred, slice(first, first + count))


def _hypotheses(scen: TargetScenarios, engaged: list[int]) -> tuple[IntArray, IntArray]:
    """The hypotheses of the engaged targets (indices into ``scen``) and, for each,
    its target's place in ``engaged`` (ascending target indices)."""
    hyp = np.flatnonzero(np.isin(scen.owner, engaged))
    return hyp, np.searchsorted(np.asarray(engaged, dtype=int), scen.owner[hyp])
