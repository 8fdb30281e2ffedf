"""Whether own ship held its alteration for a ship until past and clear (issue 27).

One measure for the run summary (per target ``engaged``, ``starboard_alteration``,
``held``, ``given_up_before_cpa_s``, ``cpa_heading_deviation_deg``,
``port_of_route_at_cpa``; for the run ``engaged_targets``, ``not_held_targets``,
``port_at_cpa_targets``) and the campaign tables. Definitions:

- *engaged*: a ship classified from the geometry at the start of the run (own ship
  and the target on their initial courses, :func:`vesselmpc.colav.classify_geometry`)
  as head-on or a give-way crossing, with a constant-velocity DCPA below
  ``ENGAGED_DCPA_M`` (1 km) and a positive TCPA: the ships own ship must keep out of
  the way of by a starboard alteration (rules 14 and 15). The label the planner gave
  it does not enter, so a ship the planner never acted on still counts.
- *the alteration for it*: the first course alteration of
  :mod:`vesselmpc.evaluation.manoeuvres` under way at the target's first label (at
  the start when it was never labelled) or starting after it, before its CPA;
  ``starboard_alteration`` is True when that alteration is to starboard.
- *starboard excursion*: own heading more than ``ALTERATION_THRESHOLD_DEG`` (5 deg)
  to starboard of the route's course, held for 10 s
  (:func:`vesselmpc.evaluation.manoeuvres.excursion_mask`).
- *held*: the heading is still in a starboard excursion ``HOLD_UNTIL_S`` (60 s)
  before the target's CPA (an alteration begun later: it reaches a starboard
  excursion before the CPA). Not held
  means that more than 60 s before the CPA the heading was back within 5 deg of the
  route's course, or to port of it, with no new starboard alteration since: the
  issue's measure. ``given_up_before_cpa_s``: the time from the end of the last
  starboard excursion before that moment to the CPA (s; None when held, or when no
  starboard excursion came before). None for ships not engaged, or without a
  starboard alteration.
- ``cpa_heading_deviation_deg``: own heading minus the route's course at the target's
  CPA (deg, + starboard), for every target; ``port_of_route_at_cpa`` (engaged ships)
  when that is more than 5 deg to port.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from vesselmpc.colav.colregs import Situation, classify_geometry
from vesselmpc.colav.cpa import closest_approach
from vesselmpc.conventions import StateIndex, wrap_angle
from vesselmpc.evaluation.alteration import ALTERATION_THRESHOLD_DEG, heading_deviation
from vesselmpc.evaluation.labels import labelled
from vesselmpc.evaluation.manoeuvres import Change, excursion_mask
from vesselmpc.targets.motion import KinematicsColumn

ENGAGED_DCPA_M = 1000.0
HOLD_UNTIL_S = 60.0
_ENGAGED = (Situation.HEAD_ON, Situation.CROSSING_GIVE_WAY)


def engaged_at_start(record: Any, i: int) -> bool:
    """Target ``i`` is head-on or a give-way crossing at the start, DCPA below 1 km."""
    own = np.asarray(record.fine_x, dtype=float)[0]
    tgt = np.asarray(record.targets_fine[i], dtype=float)[0]
    psi = float(own[StateIndex.PSI])
    c, s = math.cos(psi), math.sin(psi)
    u, v = float(own[StateIndex.U]), float(own[StateIndex.V])
    own_v = np.array([u * c - v * s, u * s + v * c])
    pos = own[StateIndex.X:StateIndex.Y + 1]
    tpos = tgt[KinematicsColumn.NORTH:KinematicsColumn.EAST + 1]
    tvel = tgt[KinematicsColumn.V_NORTH:KinematicsColumn.V_EAST + 1]
    cpa = closest_approach(pos, own_v, tpos, tvel)
    if not (float(cpa.dcpa) < ENGAGED_DCPA_M and float(cpa.tcpa) > 0.0):
        return False
    rel = tpos - pos
    bearing = math.atan2(rel[1], rel[0])
    beta = wrap_angle(bearing - psi)
    alpha = wrap_angle(bearing + math.pi - float(tgt[KinematicsColumn.HEADING]))
    own_course = math.atan2(own_v[1], own_v[0]) if np.hypot(*own_v) > 1e-3 else psi
    dcourse = wrap_angle(math.atan2(tvel[1], tvel[0]) - own_course)
    return classify_geometry(beta, alpha, dcourse) in _ENGAGED


def _alteration_for(course: list[Change], t_from: float, t_cpa: float) -> Change | None:
    """The first course alteration under way at ``t_from`` or starting after it, before
    ``t_cpa`` (s)."""
    under_way = None
    for c in course:
        if c.t > t_cpa:
            break
        if c.t <= t_from:
            under_way = c if c.kind == "alteration" else None
        elif c.kind == "alteration":
            return under_way or c
    return under_way


def holding_metrics(record: Any, cpa_times: dict[str, float],
                    course: list[Change]) -> dict[str, Any]:
    """Per target (``{id: figures}`` under ``"targets"``) and run counts (see the module
    docstring); ``cpa_times``: each target's CPA time (s); ``course``: the run's course
    changes (:func:`vesselmpc.evaluation.manoeuvres.course_changes`)."""
    ft = np.asarray(record.fine_t, dtype=float)
    dev = heading_deviation(record)
    threshold = math.radians(ALTERATION_THRESHOLD_DEG)
    starboard = excursion_mask(ft, dev, threshold) > 0.0
    per: dict[str, dict[str, Any]] = {}
    for i, info in enumerate(record.targets):
        t_cpa = cpa_times[info.id]
        k_cpa = min(int(np.searchsorted(ft, t_cpa)), ft.size - 1)
        item: dict[str, Any] = {"engaged": engaged_at_start(record, i),
                                "cpa_heading_deviation_deg": math.degrees(dev[k_cpa]),
                                "starboard_alteration": None, "held": None,
                                "given_up_before_cpa_s": None, "port_of_route_at_cpa": None}
        per[info.id] = item
        if not item["engaged"]:
            continue
        item["port_of_route_at_cpa"] = bool(dev[k_cpa] < -threshold)
        ivs = labelled(record, info.id)
        alt = _alteration_for(course, ivs[0][0] if ivs else float(ft[0]), t_cpa)
        item["starboard_alteration"] = bool(alt is not None and alt.value > 0.0)
        if alt is None or alt.value <= 0.0:
            continue
        k_ref = min(int(np.searchsorted(ft, t_cpa - HOLD_UNTIL_S)), ft.size - 1)
        k_alt = min(int(np.searchsorted(ft, alt.t)), ft.size - 1)
        # an alteration begun within the last minute is judged on its own excursion
        item["held"] = bool(starboard[k_ref] if k_alt <= k_ref
                            else np.any(starboard[k_alt:k_cpa + 1]))
        if not item["held"]:
            ends = np.flatnonzero(starboard[:k_ref])
            item["given_up_before_cpa_s"] = (float(t_cpa - ft[ends[-1]]) if ends.size
                                             else None)
    engaged = [p for p in per.values() if p["engaged"]]
    return {"targets": per, "engaged_targets": len(engaged),
            "not_held_targets": sum(p["held"] is False for p in engaged),
            "no_starboard_alteration_targets": sum(not p["starboard_alteration"]
                                                   for p in engaged),
            "port_at_cpa_targets": sum(bool(p["port_of_route_at_cpa"]) for p in engaged)}
