"""Settings of the scenario-based planner (SI units, radians inside).

Built from the scenario section ``[collision.planner]``
(:class:`vesselmpc.scenario.schema.PlannerConfig`) by :mod:`vesselmpc.sim.build`; the
defaults here are the documented defaults of that section (docs/planning.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from vesselmpc.conventions import checked_radians
from vesselmpc.errors import ConfigError
from vesselmpc.planning.target_motion import TargetMotionSettings
from vesselmpc.validation import NonNegative, Positive, Section


@dataclass(frozen=True)
class CostWeights(Section, path="collision.planner.weights"):
    """Weights of the behaviour cost (dimensionless; see docs/planning.md).

    Attributes:
        collision: predicted domain contact (plus ``collision`` times the relative
            penetration depth).
        clearance: predicted pass inside the preferred passing distance, at full
            shortfall (quadratic in the shortfall).
        course: a 90-degree course offset (quadratic in the offset).
        port_factor: course cost multiplier for offsets to port.
        speed: stopping (linear in ``1 - speed factor``).
        crossing_ahead: crossing ahead of a give-way crossing target (rule 15), or close
            ahead of the vessel being overtaken (rule 13).
        starboard_pass: passing a head-on target starboard to starboard (rule 14).
        give_way_port: a give-way or head-on alteration to port (rules 14, 15, 16).
        stand_on: a stand-on ship leaving course and speed before rule 17(a)(ii)
            permits it.
        port_turn_17c: a stand-on ship turning to port for a vessel on its port side
            (rule 17(c)).
        parallel: any behaviour off the route (the parallel track costs only this).
        detour: the fraction of the horizon a behaviour spends before its return to
            the route (1 when it never returns: an encounter left unresolved).
        off_route: per km off the route at the end of the horizon.
        route_deviation: per km of the largest distance off the route over the
            horizon (the route deviation: of two alterations that keep the passing
            distance, the one that leads less far from the route).
        switch: starting a new manoeuvre (plus ``course_change`` per 90 degrees squared;
            easing a manoeuvre or resuming the route pays no ``switch``).
        course_change: see ``switch``.

    Also the scenario section ``[collision.planner.weights]``: its defaults and bounds
    (finite, >= 0) are these annotations, applied to weights built in code too
    (:class:`~vesselmpc.validation.Section`).
    """

    collision: NonNegative = 1000.0
    clearance: NonNegative = 60.0
    course: NonNegative = 8.0
    port_factor: NonNegative = 1.5
    speed: NonNegative = 10.0
    crossing_ahead: NonNegative = 120.0
    starboard_pass: NonNegative = 120.0
    give_way_port: NonNegative = 40.0
    stand_on: NonNegative = 80.0
    port_turn_17c: NonNegative = 150.0
    parallel: NonNegative = 0.3
    detour: NonNegative = 6.0
    off_route: NonNegative = 1.0
    route_deviation: NonNegative = 2.0
    switch: NonNegative = 1.5
    course_change: NonNegative = 2.0


MANOEUVRES = ("committed", "eased")
"""The planner's manoeuvre policies (:attr:`PlannerSettings.manoeuvre`)."""


def _default_offsets() -> tuple[float, ...]:
    """The default course offsets of the behaviour set: -90..90 degrees by 15, rad."""
    return tuple(math.radians(d) for d in range(-90, 91, 15))


@dataclass(frozen=True)
class PlannerSettings(Section, path="collision.planner"):
    """What the planner simulates and how it judges (s, m, rad, m/s).

    Attributes:
        horizon: prediction horizon of every behaviour, s (10-20 minutes).
        time_step: prediction step, s.
        course_offsets: course offsets of the behaviour set, rad (+ starboard).
        speed_factors: speed factors of the behaviour set (1 = route speed; a stop
            is the last resort of rule 8(e), and costs accordingly; the first
            alteration for the ships own ship gives way to takes a reduced speed of
            at least 0.4 when that leads less far off the route, ``choice._slower``).
        action_tcpa: a target is engaged (a manoeuvre decided for it) once the
            predicted pass on the route comes inside the preferred passing distance
            within this time, s (580: two prediction steps inside the scoring's risk
            entry, TCPA 600 s, so that action begins as soon as a risk of collision
            exists by the scoring's own test, rule 16 "early").
        action_range: ... and it is within this range, m (5000: the scoring's
            risk range, SPEC section 7; at 4500 a head-on ship closing at 10 m/s
            was acted on 50 s after the scoring's risk entry, a delay penalty of
            0.13 on rules 14 and 16 in ``random_200``).
        group_tcpa: while a target is engaged (or becomes engaged), every other
            target whose pass comes inside the preferred distance within this time
            (at any range: ``action_range`` holds back only a target engaged alone)
            is engaged with it: one decision for the whole conflict, not one per
            target as each crosses ``action_tcpa``, s.
        pass_margin: preferred passing distance = domain contact distance plus this, m.
        give_way_pass_margin: the same from a ship own ship keeps out of the way of
            (head-on, crossing give-way, overtaking), m: the one passing distance
            of those encounters (the planner acts on every such ship predicted to
            pass inside it, and keeps
            it when it acts: the least readily apparent alteration, started by
            ``latest_action_tcpa``, gives about that much).
        latest_action_tcpa: with ``manoeuvre = "committed"``, the alteration for a
            head-on or give-way ship may wait (the route kept, the ship watched)
            while the least readily apparent one started now would pass more than
            ``STAND_BY_EXCESS`` times the passing distance, but not once the pass is
            this close in time, s (no bigger than needed). The default, 600 s, at or
            beyond ``action_tcpa``, never waits: the alteration comes at the
            engagement (rule 16, early; waiting until 320 s cost the rule-14 to -16
            scores 0.03-0.16 on ``random_200`` runs 0-15 for 50 m of median Imazu
            route deviation, docs/planning.md).
        give_way_due_range: while a stand-on ship is engaged (and not yet free to
            act), own ship keeps her course and speed (rule 17(a)(i)) until one of the
            ships she gives way to (head-on, crossing give-way, overtaking; engaged
            with the stand-on ship from further off, ``group_tcpa``) has its pass
            within ``action_tcpa`` and is within this range, m: from then on the duty
            to keep out of the way comes first. 5000 m is the risk-of-collision range
            of the scoring (SPEC section 7): a give-way alteration made before it,
            with only a stand-on ship in the action window, is a stand-on ship
            leaving course and speed (random_200 runs 0, 6, 16, 34: rule-17 score 0).
        min_give_way_offset: smallest first course offset while a crossing give-way or
            an overtaken target is engaged (readily apparent, rules 8(b), 16), rad.
        min_head_on_offset: the same for a head-on target (rule 14), rad.
        stand_on_action_tcpa: a stand-on ship may act (rule 17(a)(ii)/(b)) when the
            give-way ship has not acted and the predicted pass inside the preferred
            distance is this close in time, s, ...
        stand_on_action_range: ... and the target within this range, m (the
            17(a)(ii) stage range of the scoring, SPEC section 7), unless the pass
            is within half of ``stand_on_action_tcpa`` (a fast-closing target).
        release_range: a target's label is released when it is past (range opening,
            abaft the beam or far) and at least this far, m.
        turn_rate: largest rate of turn of the response model, rad/s.
        course_time_constant: first-order course response, s.
        speed_time_constant: first-order speed response, s.
        acceleration: largest speed change, m/s^2.
        lookahead: line-of-sight lookahead of the return to the route, m.
        max_intercept: largest angle between the return course and the route, rad.
        clear_intercept: the same, once no target is engaged (every one past and
            clear, nothing a risk), in open water (no chart), rad: a steeper return
            when nothing is about.
        manoeuvre: ``"committed"`` (default): one alteration per encounter, held
            until every ship it was made for is past and clear (the prediction's
            return test), then the route; decided again only when it no longer keeps
            the passing distance, a ship joins the encounter that it does not clear,
            or a ship's course or speed changes beyond ``change_course`` /
            ``change_speed``, never eased and never a parallel track (except past
            an overtaken ship, and on the route's course once a head-on ship is
            15 deg abaft the beam: docs/planning.md).
            ``"eased"``: the earlier behaviour, held ``hold_time`` and then re-chosen
            every step (easing to a smaller offset, the parallel track).
        change_course: a target whose course over ground differs by more than this
            from the course it had when the manoeuvre was decided (or, for rule 17,
            when it was labelled) has changed its behaviour, rad.
        change_speed: the same for its speed, m/s.
        hold_time: with ``manoeuvre = "eased"``, the shortest time a new behaviour is
            held (hysteresis), s.
        land_hysteresis: with a chart, a behaviour other than the one held and the
            route is taken only if its predicted path keeps this much further off the
            hazards than the safety distance, m (the land test's hysteresis band).
        weights: the cost weights.
        target_motion: the targets' turn estimate, its bounded prediction and the
            straight-on hypothesis of a turning target.

    The bounds of the numbers (finite, > 0 or >= 0) are their annotations, applied by
    :class:`~vesselmpc.validation.Section` as for the weights.
    """

    horizon: Positive = 900.0
    time_step: Positive = 10.0
    course_offsets: tuple[float, ...] = field(default_factory=_default_offsets)
    speed_factors: tuple[float, ...] = (1.0, 0.5, 0.4, 0.0)
    action_tcpa: Positive = 580.0
    action_range: Positive = 5000.0
    group_tcpa: Positive = 720.0
    pass_margin: NonNegative = 150.0
    give_way_pass_margin: NonNegative = 400.0
    latest_action_tcpa: NonNegative = 600.0
    give_way_due_range: Positive = 5000.0
    min_give_way_offset: NonNegative = math.radians(30.0)
    min_head_on_offset: NonNegative = math.radians(20.0)
    stand_on_action_tcpa: NonNegative = 240.0
    stand_on_action_range: NonNegative = 1100.0
    release_range: NonNegative = 500.0
    turn_rate: Positive = math.radians(1.0)
    course_time_constant: Positive = 15.0
    speed_time_constant: Positive = 60.0
    acceleration: Positive = 0.05
    lookahead: Positive = 400.0
    max_intercept: Positive = math.radians(30.0)
    clear_intercept: Positive = math.radians(45.0)
    manoeuvre: str = "committed"
    change_course: Positive = math.radians(10.0)
    change_speed: Positive = 1.0
    hold_time: NonNegative = 120.0
    land_hysteresis: NonNegative = 15.0
    weights: CostWeights = CostWeights()
    target_motion: TargetMotionSettings = field(default_factory=TargetMotionSettings)

    def __post_init__(self) -> None:
        super().__post_init__()  # the bounds of the annotations (Positive, NonNegative)
        if self.time_step > self.horizon:
            raise ConfigError("collision.planner.time_step", "must not exceed the horizon")
        if 0.0 not in self.course_offsets:
            raise ConfigError("collision.planner.course_offsets_deg", "must contain 0")
        if any(abs(o) > math.pi for o in self.course_offsets):
            raise ConfigError("collision.planner.course_offsets_deg",
                              "must lie within [-180, 180] degrees")
        if self.manoeuvre not in MANOEUVRES:
            raise ConfigError("collision.planner.manoeuvre",
                              f"must be one of {', '.join(MANOEUVRES)}, got "
                              f"{self.manoeuvre!r}")
        for name in ("min_give_way_offset", "min_head_on_offset", "max_intercept",
                     "clear_intercept", "change_course"):
            checked_radians(f"collision.planner.{name}", getattr(self, name),
                            f"collision.planner.{name}_deg")
        if 1.0 not in self.speed_factors:
            raise ConfigError("collision.planner.speed_factors", "must contain 1")
        if any(not 0.0 <= f <= 1.0 for f in self.speed_factors):
            raise ConfigError("collision.planner.speed_factors", "must lie within [0, 1]")

    @property
    def steps(self) -> int:
        """Prediction steps (the horizon rounded up to whole steps)."""
        return math.ceil(self.horizon / self.time_step - 1e-9)
