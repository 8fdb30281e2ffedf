"""The planner's choice among the scored behaviours. While targets are engaged
(:func:`choose`): the cheapest behaviour by risk, the COLREGs rules, deviation and
transition, within the readily apparent alteration (rules 8(b), 14-16), the chart's
constraints and the hold of a manoeuvre until the targets are past and clear (rule
8(d)); with none (:func:`choose_idle`): the route, unless its way back runs aground."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from vesselmpc.colav.colregs import Situation
from vesselmpc.conventions import FloatArray, IntArray
from vesselmpc.planning import cost as costs
from vesselmpc.planning.behaviours import Behaviours
from vesselmpc.planning.geometry_memo import take_rows
from vesselmpc.planning.labels import Label, committed, pass_margin
from vesselmpc.planning.predicted_paths import OwnStart, Prediction
from vesselmpc.planning.route import Route
from vesselmpc.planning.settings import PlannerSettings


def choose(t: float, geo: costs.Geometry, pred: Prediction, engaged: list[int],
           rows: FloatArray, start: OwnStart, land: FloatArray, paths: IntArray, *,
           behaviours: Behaviours, labels: list[Label], ids: Sequence[str], current: int,
           since: float, fresh_give_way: bool, near_land: bool, route: Route,
           settings: PlannerSettings, changed: Sequence[int] = ()) -> tuple[int, str, float]:
    """The behaviour to take, why and its cost (``paths`` ``(B,)``: the same number
    for behaviours of the same path,
    :class:`~vesselmpc.planning.geometry_memo.GeometryMemo`).

    ``current``: the behaviour held now, taken at ``since`` s; ``fresh_give_way``: a
    give-way or head-on target engaged this step; ``near_land``: the plan has a chart;
    ``changed``: the engaged targets whose course or speed has changed beyond the
    thresholds since the manoeuvre was decided
    (:func:`~vesselmpc.planning.labels.behaviour_changed`).

    With ``settings.manoeuvre == "committed"`` a manoeuvre, once taken, is held
    until its own prediction returns to the route (every ship it was made for past
    and clear), unless it no longer keeps the passing distance
    (:data:`HOLD_SHORTFALL`), a give-way or head-on ship engaged now finds it on the
    wrong side, or a ship in ``changed`` has changed its behaviour; a decision made
    again is never an easing of the one held nor the route, unless a ship changed.
    """
    s = settings
    b = behaviours
    situations = [lab.situation for lab in labels]
    bearing = start.bearings(rows)
    port_side = [bool(x) for x in bearing < 0.0]
    trusted = np.array([lab.situation.stand_on and not lab.stand_on_free
                        for lab in labels], dtype=bool)
    # the risk of each distinct path once (the nominal behaviour's on its own:
    # it trusts the stand-on targets)
    _, first, inverse = np.unique(2 * paths + b.nominal, return_index=True,
                                  return_inverse=True)
    commit = committed(s, labels)
    margins = np.array([pass_margin(s, lab.situation) if commit else s.pass_margin
                        for lab in labels])
    risk = costs.risk(take_rows(geo, first), pred.t, s, trusted,
                      b.nominal[first], margins)[inverse] + land
    rules = costs.colregs_penalty(geo, situations, [lab.stand_on_free for lab in labels],
                                  port_side, b.offsets, b.nominal, s)
    # the committed manoeuvre is own ship's as the give-way ship (head-on,
    # crossing, overtaking); with a stand-on ship in the encounter the earlier
    # choice and cost, built with the rule-17 floors and releases, decide
    dev = costs.deviation(b.offsets, b.factors, b.nominal, s) + costs.detour(
        pred, s, route, route_deviation=commit)
    trans = costs.transition(b.offsets, b.factors, current, b.nominal, s)
    total = risk + rules + dev + trans
    # own ship overtaking, and no other duty: once the alteration has opened the
    # passing distance she steadies on a parallel track past the overtaken ship
    # (rule 13 keeps her clear until finally past and clear; a 30 deg alteration
    # held past a ship 1.5 m/s slower led 1.7 km off the route, Imazu case 3)
    overtaking = bool(engaged) and all(situations[k] is Situation.OVERTAKING
                                       for k in engaged)
    abaft = _head_on_abaft(engaged, situations, bearing) if commit else []
    # once taken for head-on ships abaft the beam, the parallel track is theirs until
    # they are past and clear (seen from the route's course they are forward of the
    # beam again)
    steadied = current == b.parallel_index and bool(engaged) and all(
        situations[k] is Situation.HEAD_ON for k in engaged)
    if commit and not overtaking and not abaft and not steadied:
        # no parallel track: the alteration is held until past and clear, not
        # stepped back to the old heading beside the ships it was made for
        total[b.parallel_index] = np.inf
    magnitude = np.abs(b.offsets)
    give_way = any(situations[k] in (Situation.CROSSING_GIVE_WAY, Situation.OVERTAKING)
                   and not labels[k].repeat for k in engaged)
    head_on = any(situations[k] is Situation.HEAD_ON for k in engaged)
    minimum = max(s.min_give_way_offset if give_way else 0.0,
                  s.min_head_on_offset if head_on else 0.0)
    # a give-way or head-on target engaged now while own ship holds a port
    # alteration (made for another target, rule 13 lets an overtaking ship pass
    # either side): the decision is made again, to starboard (rules 14, 15)
    wrong_side = fresh_give_way and b.offsets[current] < 0.0
    fresh = fresh_give_way and (abs(b.offsets[current]) < minimum - 1e-9 or wrong_side)
    if current == b.nominal_index or fresh:
        # the first alteration is readily apparent, also for a give-way or head-on
        # target engaged while own ship makes a smaller alteration for another
        # (a stand-on ship's action under rule 17(a)(ii))
        small = (magnitude < minimum - 1e-9) & ~b.nominal
        starboard = (b.offsets > 0.0) & (magnitude >= minimum - 1e-9)
        if minimum > 0.0 and np.any(starboard) and np.all(land[starboard] > 0.0):
            # the chart blocks every readily apparent starboard alteration: a
            # substantial speed reduction on the course is readily apparent too
            # (rules 8(b), 8(e)), where a turn to port would cross the target's
            # intentions (rules 15, 17(c))
            small &= ~((b.offsets == 0.0) & (b.factors <= 0.5) & (land == 0.0))
        total = np.where(small, np.inf, total)
    if s.manoeuvre == "committed" and any(labels[k].situation is Situation.CROSSING_STAND_ON
                         and port_side[k] for k in engaged):
        # rule 17(c): a stand-on ship never turns to port for a vessel on her own
        # port side, unless every other behaviour is predicted to collide
        port = b.offsets < 0.0
        if np.any(~port & np.isfinite(total) & (risk < s.weights.collision)):
            total = np.where(port, np.inf, total)
    if near_land and (give_way or head_on):
        # near land, with a head-on or give-way target engaged, a turn to port
        # crosses the target's intentions and, in a fairway, leaves the starboard
        # side (rules 9, 14, 15): a starboard alteration or a speed reduction is
        # the action, a port turn only when every other behaviour is predicted to
        # collide or runs aground
        port = b.offsets < 0.0
        if np.any(~port & np.isfinite(total) & (risk < s.weights.collision)):
            total = np.where(port, np.inf, total)
    # overtaking alone: the route may be taken back while it passes the overtaken
    # ship with the passing distance and breaks no rule (the return is predicted)
    route_clear = overtaking and rules[b.nominal_index] == 0.0
    route_wide = route_clear and _keeps_passes(geo, b.nominal_index, engaged, margins,
                                               shortfall=0.0)
    # ... and once she is abeam (being passed) within the hold's own tolerance: with
    # the route's pass hovering at the passing distance, the return and a new
    # alteration took turns every 5-15 s (seamanship_dense run 3)
    route_kept = route_wide or (route_clear and all(
        abs(float(bearing[k])) >= OVERTAKEN_ABEAM for k in engaged)
        and _keeps_passes(geo, b.nominal_index, engaged, margins))
    if current != b.nominal_index and pred.clear_step[current] > 0 \
            and risk[current] < s.weights.clearance:
        # hold the manoeuvre until the engaged targets are past and clear (the
        # prediction's return rule), unless the route passes them with twice the
        # margin and breaks no rule: resuming earlier would turn back into the
        # encounter
        n = b.nominal_index
        wide = all(geo.min_distance[n, k] >= float(geo.contact[n, k, geo.cpa_index[n, k]])
                   + 2.0 * s.pass_margin for k in engaged)
        if (commit and not route_wide) or not (commit or (wide and rules[n] == 0.0)):
            total[n] = np.inf
        if near_land and b.factors[current] < 1.0 and np.isfinite(total[current]):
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
            faster = b.factors > b.factors[current]
            total = np.where(faster & ~clear, np.inf, total)
    if commit and current == b.nominal_index and not near_land and _short_passes(
            geo, b.nominal_index, [k for k in engaged if situations[k].give_way], margins,
            shortfall=0.0) and np.any(np.isfinite(total) & ~b.nominal
                                      & (risk < s.weights.collision)):
        # one passing distance: a ship own ship gives way to that the route passes
        # inside it is acted on, however long the alteration for her lasts (an
        # overtaken ship met again after own ship had dropped back was passed at 313
        # m on the route: the detour of overtaking a ship 2 m/s slower cost more than
        # the shortfall, random_200 run 45)
        total[b.nominal_index] = np.inf
    best = int(np.argmin(total))
    note = ""
    if commit and current == b.nominal_index and best != current:
        waiting = _stand_on_first(engaged, labels, ids)
        if waiting:
            best, note = b.nominal_index, waiting
        elif route_kept and risk[b.nominal_index] < s.weights.clearance:
            # back on the route past the overtaken ship: no new alteration
            best, note = b.nominal_index, " (the route passes the overtaken ship wide enough)"
    if commit:
        short: list[int] = []
        entered: list[int] = []
        if current != b.nominal_index:  # the ships that make a new decision necessary
            short = _short_passes(geo, current, [k for k in engaged if not trusted[k]],
                                  margins)
            # predicted inside a domain: short of the contact distance itself
            entered = _short_passes(geo, current, list(range(len(ids))),
                                    np.zeros(len(ids)), shortfall=0.0)
        best, held, note = _committed(best, total, risk, pred, current, wrong_side,
                                      [ids[k] for k in changed], b, s,
                                      [ids[k] for k in short], [ids[k] for k in entered])
        if current == b.nominal_index and best != current and not near_land:
            best, note = _stand_by(best, geo, pred, engaged, situations, margins, b, s)
            if not note:
                best, note = _slower(best, geo, pred, route, engaged, situations, margins,
                                     total, risk, rules, b, s)
        p, route_n = b.parallel_index, b.nominal_index

        def takes(i: int, shortfall: float) -> bool:
            """Behaviour ``i`` is admissible, clear of risk and keeps the passes."""
            return bool(np.isfinite(total[i]) and risk[i] < s.weights.clearance
                        and _keeps_passes(geo, i, engaged, margins, shortfall=shortfall))
        if held and route_wide and np.isfinite(total[route_n]) \
                and risk[route_n] < s.weights.clearance:
            best, held, note = route_n, False, (" (the route passes the overtaken ship wide "
                                                "enough: return to the route)")
        elif overtaking and held and current != p and b.offsets[current] != 0.0 \
                and takes(p, 0.0):
            best, held, note = p, False, " (steady on a parallel track past the overtaken ship)"
        if abaft and held and b.offsets[current] > 0.0 and takes(p, HOLD_SHORTFALL):
            # a head-on ship abaft the beam is past: back to the route's course
            # (not towards the route) until she is clear, so that at her CPA the
            # ships pass port to port on their courses (rule 14)
            best, held, note = p, False, (f" ({', '.join(ids[k] for k in abaft)} abaft "
                                          "the beam: the route's course until past and "
                                          "clear)")
    else:
        held = (current != b.nominal_index and t - since < s.hold_time
                and not wrong_side and np.isfinite(total[current])
                and risk[current] < s.weights.collision)
        if held:
            best = current
    names = ", ".join(f"{ids[k]} {situations[k].value}" for k in engaged)
    nominal_pass = float(np.min(geo.min_distance[b.nominal_index, engaged]))
    chosen_pass = float(np.min(geo.min_distance[best, engaged]))
    if best == b.nominal_index:
        what = "keep course and speed" if any(situations[k].stand_on for k in engaged) \
            else "follow the route"
    else:
        side = "starboard" if b.offsets[best] > 0 else "port"
        what = (f"alter {abs(math.degrees(b.offsets[best])):.0f} deg to {side}"
                if b.offsets[best] != 0 else "steady on the route's course")
        if b.factors[best] < 1.0:
            what += f", speed x{b.factors[best]:.2f}"
    reason = (f"{names}: {what} (planned pass {chosen_pass:.0f} m; on the route "
              f"{nominal_pass:.0f} m){' [held]' if held else ''}{note}")
    return best, reason, float(total[best])


ABAFT_BEAM = math.radians(105.0)
"""A head-on ship is abaft own beam once her relative bearing from own course is at
least this, rad, 15 deg abaft the beam (past: own ship may come back to the route's
course). With 95 deg, ships passing 1.2-2.2 km off were given up 60-90 s before
their CPA (the holding measure's limit is 60 s); with 30 deg held the ship is on the
route's beam at a bearing of 120 deg."""


def _head_on_abaft(engaged: list[int], situations: list[Situation],
                   bearing: FloatArray) -> list[int]:
    """The engaged head-on ships, when each is abaft own beam on own present course
    (``bearing``: every target's relative bearing, rad; :data:`ABAFT_BEAM`) and every
    engaged ship is head-on; else []."""
    if not engaged or any(situations[k] is not Situation.HEAD_ON for k in engaged):
        return []
    if any(abs(float(bearing[k])) < ABAFT_BEAM for k in engaged):
        return []
    return list(engaged)


OVERTAKEN_ABEAM = math.radians(67.5)
"""An overtaken ship at least this far from own bow (rad; within 22.5 deg of the
beam or abaft it) is being passed: the route may be kept within the hold's
tolerance of her passing distance."""


def _stand_on_first(engaged: list[int], labels: list[Label], ids: Sequence[str]) -> str:
    """A note when own ship, stand-on to an engaged ship that is not yet free to act
    (rule 17(a)(i)), keeps her course and speed because none of the ships she gives
    way to is due yet (:attr:`~vesselmpc.planning.labels.Label.due`: they are engaged
    with the stand-on ship from further off, one decision for the conflict); else "".

    The give-way alteration comes when the first of them is due (rule 16, early):
    from then on the stand-on duty yields to the duty to keep out of the way
    (rule 17(a)(i) binds "where one of two vessels is to keep out of the way"); made
    before, it is a stand-on ship leaving her course and speed with no ship yet to
    give way to."""
    stand_on = [k for k in engaged
                if labels[k].situation.stand_on and not labels[k].stand_on_free]
    give_way = [k for k in engaged if labels[k].situation.give_way]
    if not stand_on or not give_way or any(labels[k].due for k in give_way):
        return ""
    return (f" (stand-on to {', '.join(ids[k] for k in stand_on)}: course and speed "
            f"kept until the alteration for {', '.join(ids[k] for k in give_way)} is "
            "due)")


STAND_BY_EXCESS = 1.15
"""The alteration for head-on and give-way ships waits while the one chosen, started
now, would pass every one of them more than this many times the passing distance
(and each pass is more than ``latest_action_tcpa`` away)."""


def _stand_by(best: int, geo: costs.Geometry, pred: Prediction, engaged: list[int],
              situations: list[Situation], margins: FloatArray, b: Behaviours,
              s: PlannerSettings) -> tuple[int, str]:
    """The first alteration, or the route kept while it may wait
    (:data:`STAND_BY_EXCESS`): the least readily apparent alteration started early
    passes a head-on or crossing ship far wider than needed, and, held until she is
    past and clear, leads far from the route (no bigger than needed)."""
    n = b.nominal_index
    if not engaged or any(situations[k] not in (Situation.HEAD_ON,
                                                Situation.CROSSING_GIVE_WAY)
                          for k in engaged):
        return best, ""
    contact = np.take_along_axis(geo.contact, geo.cpa_index[..., None], axis=2)[..., 0]
    wanted = contact[best, engaged] + margins[engaged]
    wide = geo.min_distance[best, engaged] > STAND_BY_EXCESS * wanted
    later = pred.t[geo.cpa_index[n, engaged]] > s.latest_action_tcpa
    if bool(np.all(wide & later)):
        return n, (f" (stand by: the alteration now would pass "
                   f"{float(np.min(geo.min_distance[best, engaged])):.0f} m, "
                   f"{float(np.max(wanted)):.0f} m are kept)")
    return best, ""


SLOWEST_KEPT = 0.4
"""The smallest speed factor :func:`_slower` takes (a stop stays the last resort of
rule 8(e)); 0.4 is a reduction of 60 %, beyond the scoring's apparent one (50 %)."""
SLOWER_SHARE = 0.85
"""... and only when it leads at most this share as far off the route."""


def _slower(best: int, geo: costs.Geometry, pred: Prediction, route: Route,
            engaged: list[int], situations: list[Situation], margins: FloatArray,
            total: FloatArray, risk: FloatArray, rules: FloatArray, b: Behaviours,
            s: PlannerSettings) -> tuple[int, str]:
    """The first alteration for ships own ship gives way to, at reduced speed when
    that is enough (no bigger than needed, rule 8(e)); not for an overtaken ship
    alone.

    The readily apparent starboard alteration chosen at full speed is made instead as
    the starboard alteration at a reduced speed (at least :data:`SLOWEST_KEPT`) that
    is admissible (readily apparent too), keeps every engaged ship's passing
    distance, breaks no rule the full-speed one does not and leads at most
    :data:`SLOWER_SHARE` as far off the route over the horizon; of several, the one
    leading least far (the faster of two equal): held until past and clear, 30 deg
    at full speed for a head-on ship engaged at 5 km leads 1.45 km off the route, at
    0.4 of the speed about 0.7 km, the pass still about 1.4 times the distance kept.
    """
    give_way = [k for k in engaged if situations[k].give_way]
    if (b.factors[best] < 1.0 or b.offsets[best] <= 0.0
            or all(situations[k] is Situation.OVERTAKING for k in give_way)):
        # overtaking alone (or no ship to give way to): a slower ship only takes
        # longer to be past and clear of the one she overtakes (rule 13(d))
        return best, ""
    off = costs.largest_off_route(pred, route)
    slower = [j for j in range(b.offsets.size)
              if b.offsets[j] > 0.0 and SLOWEST_KEPT <= b.factors[j] < 1.0
              and np.isfinite(total[j]) and risk[j] < s.weights.clearance
              and rules[j] <= rules[best] + 1e-9 and off[j] <= SLOWER_SHARE * off[best]
              and _keeps_passes(geo, j, engaged, margins, shortfall=0.0)]
    if not slower:
        return best, ""
    j = min(slower, key=lambda i: (off[i], -b.factors[i], total[i]))
    return j, (f" (no bigger than needed: with speed x{b.factors[j]:.2f} it leads "
               f"{off[j]:.0f} m off the route, at full speed {off[best]:.0f} m)")


HOLD_SHORTFALL = 0.5
"""A committed manoeuvre is decided again once its predicted pass of a ship it was
made for falls short of the passing distance by more than this share of that ship's
margin (:func:`~vesselmpc.planning.labels.pass_margin`), or its path is predicted to
enter the domain of any ship."""


def _short_passes(geo: costs.Geometry, current: int, engaged: list[int],
                  margins: FloatArray, shortfall: float = HOLD_SHORTFALL) -> list[int]:
    """The engaged ships that behaviour ``current`` passes closer than their passing
    distance less ``shortfall`` (a share of the margin)."""
    short = []
    for k in engaged:
        contact = float(geo.contact[current, k, geo.cpa_index[current, k]])
        wanted = contact + (1.0 - shortfall) * float(margins[k])
        if float(geo.min_distance[current, k]) < wanted:
            short.append(k)
    return short


def _keeps_passes(geo: costs.Geometry, current: int, engaged: list[int],
                  margins: FloatArray, shortfall: float = HOLD_SHORTFALL) -> bool:
    """The behaviour ``current`` passes every engaged ship within ``shortfall`` (a
    share of the margin) of its passing distance."""
    return not _short_passes(geo, current, engaged, margins, shortfall)


def _committed(best: int, total: FloatArray, risk: FloatArray, pred: Prediction,
               current: int, wrong_side: bool, changed: list[str], b: Behaviours,
               s: PlannerSettings, short: list[str], entered: list[str]
               ) -> tuple[int, bool, str]:
    """The choice under ``manoeuvre = "committed"`` (see :func:`choose`): the
    behaviour, whether it is the one held, and a note for the reason (naming the
    ships that make a new decision necessary: ``changed`` changed course or speed,
    the held manoeuvre passes ``short`` inside their passing distance and enters the
    domains of ``entered``)."""
    n = b.nominal_index
    if current == n:
        return best, False, ""
    if pred.clear_step[current] == 0 and np.isfinite(total[n]) \
            and risk[n] < s.weights.clearance:
        # the held manoeuvre's own prediction returns now: every ship it was
        # made for is past and clear (rule 8(d))
        return n, False, " (past and clear: return to the route)"
    # the ships it was made for keep their passing distance (within HOLD_SHORTFALL)
    # and no other ship's domain is predicted to be entered
    keeps = (np.isfinite(total[current]) and not wrong_side and not short
             and risk[current] < s.weights.collision)
    if keeps and not changed:
        return current, True, ""
    if changed:
        return best, False, f" (decided again: {', '.join(changed)} changed course or speed)"
    # decided again for the same ships: never an easing of the alteration held,
    # never back to the route before they are past and clear
    now, f_now = b.offsets[current], b.factors[current]
    easing = ((np.abs(b.offsets) < abs(now)) & (b.offsets * now >= 0.0)
              & (b.factors >= f_now)) | b.nominal
    narrowed = np.where(easing, np.inf, total)
    if np.isfinite(narrowed).any():
        best = int(np.argmin(narrowed))
    if wrong_side:
        why = "a give-way ship on the other side"
    elif short:
        why = f"the held alteration no longer passes {', '.join(short)} wide enough"
    elif entered:
        why = f"the held alteration is predicted to enter the domain of {', '.join(entered)}"
    elif not np.isfinite(total[current]):
        why = "the held alteration is no longer admissible"
    else:
        why = "the held alteration no longer keeps the passing distance"
    return best, False, f" (decided again: {why})"


def choose_idle(land: FloatArray, *, behaviours: Behaviours, current: int,
                settings: PlannerSettings) -> tuple[int, str, float]:
    """With no target engaged: the behaviour to take, why and its cost. The route (the
    nominal behaviour), resumed after a manoeuvre (``current``: the behaviour held
    now), unless its way back runs onto the chart's hazards (``land`` ``(B,)``, the
    chart's penalties): then the cheapest behaviour that keeps off them."""
    s = settings
    b = behaviours
    choice, reason, total = b.nominal_index, _idle_reason(current, b, s), 0.0
    if land[b.nominal_index] > 0.0 and np.any(land == 0.0):
        # the way back to the route runs onto the chart's hazards: the
        # cheapest behaviour that keeps off them until the route is clear
        total_b = land + costs.deviation(b.offsets, b.factors, b.nominal, s)
        choice = int(np.argmin(total_b))
        total = float(total_b[choice])
        reason = (f"keep off the land: course offset "
                  f"{math.degrees(b.offsets[choice]):+.0f} deg, speed "
                  f"x{b.factors[choice]:.2f} (the route's way back is blocked)")
    return choice, reason, total


def _idle_reason(current: int, behaviours: Behaviours, settings: PlannerSettings) -> str:
    s = settings
    if current != behaviours.nominal_index:
        return "past and clear: resume the route (rule 8(d))"
    return (f"follow the route: no target inside the preferred passing distance within "
            f"{s.action_tcpa:.0f} s and {s.action_range:.0f} m")
