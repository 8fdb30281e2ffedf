"""Seamanship figures of a run (issue 10), measured on the plant's fine time grid.

Definitions (all from own HEADING, never from the course over ground, which flips
when the surge speed is near zero):

- *first alteration* of a target: see :mod:`vesselmpc.evaluation.alteration` (own
  heading against the heading the route asks for, so a crab angle or a turn of the
  route is not an alteration).
- *rule-17(c) port turn*: while a target is labelled crossing stand-on (rule 17(c)
  is written for "a crossing situation"; an overtaken ship may turn either way) and
  lies on own port side, own heading goes more than the threshold to port of its
  heading at the label.
- *speed excursions*: control steps with surge speed outside ``[min_surge_speed,
  max_surge_ratio x route speed]`` of the scenario's envelope; *rate-of-turn
  excursions*: steps with ``|r|`` above its bound (2 % tolerance); steps the
  controller reports as last-resort action are counted apart.
- *crossing ahead*: for a target labelled crossing give-way, own ship's nearest
  crossing ahead of the target of its heading line from the label on
  (``crossed_ahead_m``: how far; :mod:`vesselmpc.evaluation.crossing`).
- *back on route*: the first time after the last CPA from which own ship stays
  within ``BACK_ON_ROUTE_M`` of the route, in seconds after the last CPA (None: not
  within the run); ``back_on_route`` is True when that is at most
  ``BACK_ON_ROUTE_S``; ``last_cpa_s`` is the time of the last CPA (s), so a run that
  ended less than ``BACK_ON_ROUTE_S`` after it can be told apart.
- *route deviation*: ``max_route_deviation_m``, the largest distance (m) of own ship
  from the route over the run (cross-track, :mod:`vesselmpc.evaluation.route`);
  ``route_deviation_end_m`` that distance at the end of the run, ``on_route_at_end``
  True when it is at most ``BACK_ON_ROUTE_M``.
- *alterations* (run and per target) and their episodes:
  :mod:`vesselmpc.evaluation.manoeuvres`; whether an alteration for a head-on or
  give-way ship was held until past and clear, and own heading at its CPA:
  :mod:`vesselmpc.evaluation.holding`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from vesselmpc.control.envelope import Envelope
from vesselmpc.conventions import StateIndex, wrap_angle
from vesselmpc.evaluation.alteration import ALTERATION_THRESHOLD_DEG, first_alterations
from vesselmpc.evaluation.crossing import crossed_ahead_distance
from vesselmpc.evaluation.holding import holding_metrics
from vesselmpc.evaluation.labels import labelled
from vesselmpc.evaluation.manoeuvres import alteration_metrics, course_changes
from vesselmpc.evaluation.route import polyline_distance, route_of
from vesselmpc.sim.recording import SimulationRecord
from vesselmpc.targets.motion import KinematicsColumn

BACK_ON_ROUTE_M = 50.0
BACK_ON_ROUTE_S = 600.0
_TOLERANCE = 0.02
_RULE_17C = ("crossing_stand_on",)  # the labels rule 17(c) binds
_PORT_TURN_DEG = ALTERATION_THRESHOLD_DEG  # deg: a turn to port beyond this is one


def _envelope(record: SimulationRecord) -> Envelope:
    section = (record.scenario.get("controller") or {}).get("envelope")
    if isinstance(section, dict):
        try:
            return Envelope.model_validate(section)
        except ValueError:
            pass
    return Envelope()


def seamanship_metrics(record: SimulationRecord) -> dict[str, Any]:
    """Run-level and per-target seamanship figures (see the module docstring)."""
    out: dict[str, Any] = {}
    env = _envelope(record)
    route, route_speed = route_of(record)
    u = record.x[:, StateIndex.U]
    r = record.x[:, StateIndex.R]
    last_resort = (record.last_resort if record.last_resort.size == u.size
                   else np.zeros(u.size, dtype=bool))
    u_hi = max(env.max_surge_ratio * route_speed, env.min_surge_speed + 0.5)
    speed_out = (u < env.min_surge_speed * (1 - _TOLERANCE)) | (u > u_hi * (1 + _TOLERANCE))
    rot_out = np.abs(r) > env.max_rate_of_turn * (1 + _TOLERANCE)
    out["speed_excursion_steps"] = int(np.sum(speed_out & ~last_resort))
    out["rate_of_turn_excursion_steps"] = int(np.sum(rot_out & ~last_resort))
    out["surge_range_m_s"] = [float(np.min(u)), float(np.max(u))]
    out["surge_bounds_m_s"] = [float(env.min_surge_speed), float(u_hi)]
    out["max_rate_of_turn_deg_s"] = float(np.degrees(np.max(np.abs(r))))
    out["rate_of_turn_bound_deg_s"] = float(env.max_rate_of_turn_deg_s)
    if record.n_targets == 0:
        return out
    ft = record.fine_t
    own = record.fine_x
    psi = own[:, StateIndex.PSI]
    threshold = math.radians(_PORT_TURN_DEG)
    per_target: list[dict[str, Any]] = []
    cpa_times = []
    for i, (info, first) in enumerate(zip(record.targets, first_alterations(record),
                                          strict=True)):
        tgt = record.targets_fine[i]
        rel = tgt[:, KinematicsColumn.NORTH:KinematicsColumn.EAST + 1] \
            - own[:, StateIndex.X:StateIndex.Y + 1]
        dist = np.hypot(rel[:, 0], rel[:, 1])
        cpa_times.append(float(ft[int(np.argmin(dist))]))
        item: dict[str, Any] = {"id": info.id, "first_alteration": first,
                                "port_turn_17c": False, "crossed_ahead_m": None}
        ivs = labelled(record, info.id)
        if ivs:
            item["label"] = ivs[0][2]
            for t_a, t_b, label in ivs:
                if label not in _RULE_17C:
                    continue
                sel = (ft >= t_a) & (ft <= t_b)
                if not np.any(sel):
                    continue
                kk = int(np.flatnonzero(sel)[0])
                bearing = wrap_angle(np.arctan2(rel[:, 1], rel[:, 0]) - psi)
                turn = wrap_angle(psi - psi[kk])
                if np.any(sel & (bearing < 0.0) & (turn < -threshold)):
                    item["port_turn_17c"] = True
            give_way = [t_a for t_a, _, label in ivs if label == "crossing_give_way"]
            if give_way:
                k_gw = min(int(np.searchsorted(ft, give_way[0])), ft.size - 1)
                item["crossed_ahead_m"] = crossed_ahead_distance(
                    own[:, StateIndex.X:StateIndex.Y + 1],
                    tgt[:, KinematicsColumn.NORTH:KinematicsColumn.EAST + 1],
                    tgt[:, KinematicsColumn.HEADING], k_gw)
        per_target.append(item)
    cpa_by_id = {t["id"]: t_cpa for t, t_cpa in zip(per_target, cpa_times, strict=True)}
    course = course_changes(record)
    alterations = alteration_metrics(record, cpa_by_id, course)
    holding = holding_metrics(record, cpa_by_id, course)
    for item in per_target:
        item["alterations"] = alterations["target_alterations"][item["id"]]
        item.update(holding["targets"][item["id"]])
    out.update({k: v for k, v in alterations.items() if k != "target_alterations"})
    out.update({k: v for k, v in holding.items() if k != "targets"})
    out["targets"] = per_target
    out["crossings_ahead"] = int(sum(t["crossed_ahead_m"] is not None for t in per_target))
    out["port_turns_17c"] = int(sum(t["port_turn_17c"] for t in per_target))
    last_cpa = max(cpa_times)
    out["last_cpa_s"] = float(last_cpa)
    off = polyline_distance(own[:, StateIndex.X:StateIndex.Y + 1], route)
    out["max_route_deviation_m"] = float(np.max(off))
    out["route_deviation_end_m"] = float(off[-1])
    out["on_route_at_end"] = bool(off[-1] <= BACK_ON_ROUTE_M)
    after = ft >= last_cpa
    bad = np.flatnonzero(after & (off > BACK_ON_ROUTE_M))
    if bad.size == 0:
        back: float | None = 0.0
    elif bad[-1] == ft.size - 1:
        back = None
    else:
        back = float(ft[bad[-1] + 1] - last_cpa)
    out["back_on_route_after_last_cpa_s"] = back
    # a run that ends before 600 s after its last CPA is judged by what it shows
    out["back_on_route"] = back is not None and back <= BACK_ON_ROUTE_S
    return out
