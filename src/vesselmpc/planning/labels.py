"""The planner's situation labels: a target is engaged (labelled with its COLREGs
situation) when it becomes a risk of collision within the action window, keeps the
label while it is one, and is released once past and clear (rules 8, 13-17; see
docs/planning.md). Ranges m, times s, angles rad."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from vesselmpc.colav.colregs import ColregsConfig, Situation, classify_geometry
from vesselmpc.colav.cpa import closest_approach
from vesselmpc.conventions import BoolArray, FloatArray, wrap_angle
from vesselmpc.planning import cost as costs
from vesselmpc.planning.predicted_paths import OwnStart
from vesselmpc.planning.settings import PlannerSettings

# rad: own course within this of the route's course is on it (for the labels' reference)
_ON_COURSE = math.radians(5.0)
# m/s: below this a target's course over ground is not a course
_MOVING = 0.5
WIDE_RELEASE_AFTER_S = 60.0
"""A stand-on label is released for passing wide (both on the present course and on
the route resumed) only once it has been held this long, s."""


_AHEAD_AGAIN = 0.25 * math.pi
"""rad: a ship labelled overtaken before is overtaken afresh when she is within this
of own bow again (ahead: own ship dropped back behind her), not when she bears
further aft (own ship returning to the route ahead of her, rule 13(d))."""


@dataclass
class Label:
    """One target's label: its situation and what the rules bind with it."""

    situation: Situation = Situation.SAFE
    stand_on_free: bool = False
    floor: float = math.nan  # rule 17(c): own heading when labelled stand-on, rad
    # rule 13(d): re-engaged after an overtaking label, which it keeps; own ship has
    # already made its readily apparent alteration for it
    repeat: bool = False
    # the target's course over ground (rad) and speed (m/s) when labelled: a give-way
    # ship that has kept both has not acted (rule 17(a)(ii))
    seen: tuple[float, float] | None = None
    # a give-way duty (head-on, crossing give-way, overtaking) that is due: the
    # target's pass has been within action_tcpa with the target within
    # give_way_due_range, not only grouped with another from further off
    due: bool = False
    history: list[tuple[float, str]] = field(default_factory=list)


def engaged_targets(labels: list[Label]) -> list[int]:
    """The indices of the targets labelled other than safe, ascending."""
    return [i for i, lab in enumerate(labels) if lab.situation is not Situation.SAFE]


def motion(row: FloatArray) -> tuple[float, float]:
    """A target row's course over ground (rad; its heading when nearly stopped) and
    speed (m/s)."""
    speed = float(np.hypot(row[2], row[3]))
    course = float(math.atan2(row[3], row[2])) if speed > _MOVING else float(row[4])
    return course, speed


def behaviour_changed(row: FloatArray, seen: tuple[float, float] | None,
                      settings: PlannerSettings) -> bool:
    """The target of ``row`` has changed course by more than ``change_course`` or
    speed by more than ``change_speed`` since it had the motion ``seen`` (course rad,
    speed m/s; None: not seen, no change)."""
    if seen is None:
        return False
    course, speed = motion(row)
    turned = abs(wrap_angle(course - seen[0])) > settings.change_course \
        and min(speed, seen[1]) > _MOVING
    return bool(turned or abs(speed - seen[1]) > settings.change_speed)


def committed(settings: PlannerSettings, labels: list[Label]) -> bool:
    """The committed manoeuvre applies: ``manoeuvre = "committed"`` and own ship gives
    way to an engaged ship (head-on, crossing give-way, overtaking), with or without
    stand-on ships engaged beside it (they keep their rule-17 floors and releases).
    With only stand-on ships engaged the earlier choice decides: its floors and
    releases were built for rule 17 (held to a stand-on ship's CPA, a 30 deg
    alteration made for a head-on ship ran 2.9 km off the route beside a crossing
    ship converging from the port quarter that never drew ahead, Imazu case 13)."""
    return settings.manoeuvre == "committed" and (
        any(lab.situation.give_way for lab in labels)
        or not any(lab.situation.stand_on for lab in labels))


def pass_margin(settings: PlannerSettings, situation: Situation) -> float:
    """The margin beyond the domains' contact distance the planner keeps from a target
    in ``situation``, m: ``give_way_pass_margin`` from every ship own ship keeps out
    of the way of (head-on, crossing give-way, overtaking: the one passing distance;
    it acts on every such ship predicted to pass closer, and keeps it when it acts),
    else ``pass_margin``.

    Overtaking too: with ``pass_margin`` (250 m from the Imazu circles) own ship
    steadied on a parallel track inside the scoring's risk distance (DCPA 500 m), so
    the ship she was overtaking entered the risk window again after the alteration,
    which then counted as none (``random_200`` run 160, rule 13 0.49)."""
    if situation.give_way:
        return settings.give_way_pass_margin
    return settings.pass_margin


def at_risk(settings: PlannerSettings, k: int, rows: FloatArray, here: FloatArray,
            own_v: FloatArray, nominal: costs.Geometry, t_rel: FloatArray,
            tcpa_limit: float, range_limit: float | None = None,
            margin: float | None = None) -> bool:
    """Target ``k`` is a risk of collision to act on: its pass on the nominal
    behaviour comes inside the preferred distance (contact plus ``margin``, m;
    default ``pass_margin``) within ``tcpa_limit`` s, it is within ``range_limit`` m
    (default: the action range) and the range is closing."""
    s = settings
    margin = s.pass_margin if margin is None else margin
    limit = s.action_range if range_limit is None else range_limit
    rel = rows[k, 0:2] - here
    i_cpa = int(nominal.cpa_index[0, k])
    contact = float(nominal.contact[0, k, i_cpa])
    return bool(float(nominal.min_distance[0, k]) < contact + margin
                and t_rel[i_cpa] <= tcpa_limit and float(np.hypot(*rel)) <= limit
                and float(rel @ (rows[k, 2:4] - own_v)) <= 0.0)


def update_labels(labels: list[Label], t: float, own_state: FloatArray, start: OwnStart,
                  rows: FloatArray, nominal: costs.Geometry, t_rel: FloatArray,
                  route_course: float, resumed: costs.Geometry, *,
                  settings: PlannerSettings, colregs: ColregsConfig, holding: bool,
                  released: BoolArray,
                  without_floor: Callable[[int], costs.Geometry | None]) -> tuple[bool, bool]:
    """Engage, hold and release the situation labels; whether the set changed and
    whether a give-way or head-on target was engaged afresh.

    ``holding``: own ship holds a manoeuvre (a behaviour other than the nominal one);
    ``released``: the targets engaged before past and clear
    (:meth:`~vesselmpc.planning.stand_on_floors.StandOnFloors.released`);
    ``without_floor(k)``: the geometry of the nominal behaviour with the rule-17(c)
    floors of the targets engaged before other than ``k`` (None when none binds).

    A target engaged while own ship is manoeuvring for another, or turning back
    to the route after it, is classified
    against the route's course (``route_course``, rad), not the manoeuvre's: the
    situation is that of the ships on their courses (a head-on target seen 30
    degrees to port during a starboard alteration is still head-on, not a crossing
    from port whose rule 17 would forbid the return to the route).
    """
    s = settings
    # manoeuvring, or turning back to the route after a manoeuvre (the nominal
    # behaviour on a line of sight that still differs from the route's course)
    manoeuvring = holding or abs(wrap_angle(start.course - route_course)) > _ON_COURSE
    ref_course = route_course if manoeuvring else start.course
    ref_heading = route_course if manoeuvring else float(own_state[2])
    changed = False
    fresh_give_way = False
    own_v = start.speed * np.array([math.cos(start.course), math.sin(start.course)])
    engaged_before = engaged_targets(labels)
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
    # the situation a safe target would be labelled with, and the margin that
    # engages it (pass_margin)
    seen: dict[int, Situation] = {}
    margins: dict[int, float] = {}
    commit = committed(s, labels)
    for k, lab in enumerate(labels):
        if lab.situation is Situation.SAFE:
            rel = rows[k, 0:2] - here
            alpha = wrap_angle(math.atan2(rel[1], rel[0]) + math.pi - float(rows[k, 4]))
            course_t = math.atan2(rows[k, 3], rows[k, 2]) if np.hypot(
                *rows[k, 2:4]) > 1e-6 else float(rows[k, 4])
            ref_bearing = wrap_angle(math.atan2(rel[1], rel[0]) - ref_heading)
            seen[k] = classify_geometry(ref_bearing, alpha, wrap_angle(course_t - ref_course),
                                        colregs)
            margins[k] = pass_margin(s, seen[k]) if commit else s.pass_margin
    grouped = bool(engaged_before) or any(
        at_risk(s, k, rows, here, own_v, nominal, t_rel, s.action_tcpa, margin=margins[k])
        for k in seen)
    for k, lab in enumerate(labels):
        rel = rows[k, 0:2] - here
        rng = float(np.hypot(*rel))
        rel_v = rows[k, 2:4] - own_v
        opening = float(rel @ rel_v) > 0.0
        bearing = wrap_angle(math.atan2(rel[1], rel[0]) - heading)
        i_cpa = int(nominal.cpa_index[0, k])
        contact = float(nominal.contact[0, k, i_cpa])
        if lab.situation is Situation.SAFE:
            m = margins[k]
            risk = at_risk(s, k, rows, here, own_v, nominal, t_rel, s.action_tcpa,
                           margin=m) or (
                grouped and at_risk(s, k, rows, here, own_v, nominal, t_rel,
                                    max(s.action_tcpa, s.group_tcpa), math.inf, margin=m))
            if risk:
                situation = seen[k]
                previous = _last_label(lab.history)
                # rule 13(d): a subsequent alteration of the bearing does not make
                # the overtaking vessel a crossing vessel until she is finally past
                # and clear; a risk again (own ship returning to the route across
                # the bow of the vessel she has just overtaken) means she is not
                # (not when she is ahead again: own ship dropped back behind her, for
                # a third ship, and now overtakes her afresh, random_200 run 45)
                lab.repeat = previous is Situation.OVERTAKEN or (
                    previous is Situation.OVERTAKING and abs(bearing) >= _AHEAD_AGAIN)
                lab.situation = previous if lab.repeat and previous is not None \
                    else situation
                lab.stand_on_free = False
                lab.seen = motion(rows[k])
                lab.due = lab.situation.give_way and at_risk(
                    s, k, rows, here, own_v, nominal, t_rel, s.action_tcpa,
                    s.give_way_due_range, margin=m)
                # rule 17(c) binds "in a crossing situation" only: a ship being
                # overtaken may turn to port out of the overtaker's way (rule 17(a)(ii))
                lab.floor = heading if lab.situation is Situation.CROSSING_STAND_ON \
                    else math.nan
                fresh_give_way |= lab.situation.give_way and not lab.repeat
                lab.history.append((t, lab.situation.value))
                changed = True
            elif not lab.history:
                lab.history.append((t, Situation.SAFE.value))
            continue
        kept = pass_margin(s, lab.situation) if commit else s.pass_margin
        if lab.situation.give_way and not lab.due:
            lab.due = at_risk(s, k, rows, here, own_v, nominal, t_rel, s.action_tcpa,
                              s.give_way_due_range, margin=kept)
        if lab.situation.stand_on and not lab.stand_on_free:
            soon = t_rel[i_cpa] <= s.stand_on_action_tcpa and (
                rng <= s.stand_on_action_range
                or t_rel[i_cpa] <= 0.5 * s.stand_on_action_tcpa)
            # rule 17(a)(ii): only once the give-way ship is observed not to act
            # (its course and speed those of the label, within change_course and
            # change_speed); one that has acted is trusted until close quarters,
            # the pass within half stand_on_action_tcpa (rule 17(b))
            acted = behaviour_changed(rows[k], lab.seen, s) and s.manoeuvre == "committed"
            close_quarters = t_rel[i_cpa] <= 0.5 * s.stand_on_action_tcpa
            lab.stand_on_free = (float(nominal.min_distance[0, k]) < contact + s.pass_margin
                                 and soon and (close_quarters or not acted))
        behind = abs(bearing) >= 0.5 * math.pi or rng >= 3.0 * s.release_range
        # hysteresis: not while resuming the route (predicted without the
        # 17(c) floors) would bring it inside the preferred distance again
        # (the label would flicker, and every new stand-on label would move
        # the rule-17(c) floor)
        i_again = int(resumed.cpa_index[0, k])
        again = (float(resumed.min_distance[0, k])
                 < float(resumed.contact[0, k, i_again]) + kept and i_again > 0)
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
            others = without_floor(k)
            if others is not None:
                i_o = int(others.cpa_index[0, k])
                again = (float(others.min_distance[0, k])
                         < float(others.contact[0, k, i_o]) + kept and i_o > 0)
        # a stand-on target that passes wide whether own ship holds its present
        # course or resumes the route now (predicted without the floor) brings no
        # risk of collision: rule 17 (and its 17(c) floor) no longer applies
        wide = contact + 2.0 * s.pass_margin
        # ... once the label has been held WIDE_RELEASE_AFTER_S: engaged on the
        # nominal path with the other ships' floors and released on the route
        # resumed without them, a label flickered on and off every step
        # (seamanship_dense run 0, T9, for 400 s)
        held_for = t - lab.history[-1][0] if lab.history else math.inf
        clear_anyway = (lab.situation.stand_on and not lab.stand_on_free
                        and held_for >= WIDE_RELEASE_AFTER_S
                        and rng >= s.release_range
                        and float(resumed.min_distance[0, k]) >= wide
                        and _wide_pass(rel, rows[k, 2:4], own_v, s.horizon, wide))
        if clear_anyway:
            # ... and on the path own ship takes once the label is gone (the route
            # with the other ships' floors), the test that engages it
            others = without_floor(k)
            if others is not None:
                clear_anyway = float(others.min_distance[0, k]) >= wide
        # a stand-on target whose rule-17(c) floor has lifted (past and clear: far,
        # the range opening on own course and with the route resumed) and which
        # resuming the route would not bring inside the preferred distance: its
        # label ends with the floor (a faster ship that has overtaken is past and
        # clear ahead long before the 1500 m of a target not abaft the beam)
        floor_clear = floor_off and not again
        # a head-on or give-way ship (committed manoeuvre) is past only once her CPA
        # on the route resumed now is past too: else the turn back closes on her
        # again and her CPA comes during the return
        ahead = (commit and i_again > 0
                 and lab.situation in (Situation.HEAD_ON, Situation.CROSSING_GIVE_WAY))
        if (std and not again and not ahead) or clear_anyway or floor_clear:
            lab.situation = Situation.SAFE
            lab.stand_on_free = False
            lab.due = False
            lab.floor = math.nan
            lab.history.append((t, Situation.SAFE.value))
            changed = True
    return changed, fresh_give_way


def _last_label(history: list[tuple[float, str]]) -> Situation | None:
    """The last label other than safe in a label history (None: never engaged)."""
    for _, value in reversed(history):
        if value != Situation.SAFE.value:
            return Situation(value)
    return None


def _wide_pass(rel: FloatArray, target_v: FloatArray, own_v: FloatArray, horizon: float,
               distance: float) -> bool:
    """True when the constant-velocity pass of a target (relative position ``rel`` m,
    velocity ``target_v`` m/s) with own velocity ``own_v`` within ``horizon`` s is at
    least ``distance`` m."""
    t = min(max(float(closest_approach((0.0, 0.0), own_v, rel, target_v).tcpa), 0.0), horizon)
    return float(np.hypot(*(rel + (target_v - own_v) * t))) >= distance
