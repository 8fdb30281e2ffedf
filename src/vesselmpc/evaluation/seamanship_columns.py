"""The seamanship and accounting columns of the campaign tables (issue 10).

Flattens the run summary's honest accounting (``solver_failures``, ``rescued_steps``,
``fallback_steps``, ``last_resort_steps``, ``boxed_in_steps``, ``qp_failures``,
``qp_failure_steps``) and the seamanship figures of
:mod:`vesselmpc.evaluation.seamanship` (first alteration per target, rule-17(c) port turns,
crossings ahead, envelope excursions, back on route, whole-run domain clearance; the
alterations of :mod:`vesselmpc.evaluation.manoeuvres`, the holding figures of
:mod:`vesselmpc.evaluation.holding` and the route deviation at the end) into the run
row and the per-target rows.
"""

from __future__ import annotations

import math
from typing import Any

from vesselmpc.evaluation.alteration import earliest
from vesselmpc.evaluation.encounter import encounter_metrics
from vesselmpc.evaluation.tracking import tracking_metrics
from vesselmpc.sim.recording import SimulationRecord

_NAN = math.nan
_RUN_COUNTS = ("alterations", "course_alterations", "speed_alterations", "engaged_targets",
               "not_held_targets", "no_starboard_alteration_targets", "port_at_cpa_targets")
_TARGET_FLAGS = ("engaged", "starboard_alteration", "held", "port_of_route_at_cpa")
_ACCOUNTING = ("solver_failures", "rescued_steps", "fallback_steps", "last_resort_steps",
               "boxed_in_steps", "qp_failures", "qp_failure_steps")


def _num(value: Any) -> float:
    return _NAN if value is None else float(value)


def seamanship_columns(record: SimulationRecord) -> tuple[dict[str, Any],
                                                          dict[str, dict[str, Any]]]:
    """``(run columns, {target id: target columns})`` of a record."""
    track = tracking_metrics(record)
    enc = encounter_metrics(record)
    run: dict[str, Any] = {k: int(track[k]) for k in _ACCOUNTING}
    for key in ("speed_excursion_steps", "rate_of_turn_excursion_steps", "port_turns_17c",
                "crossings_ahead"):
        run[key] = int(enc.get(key, 0))
    for key in _RUN_COUNTS:
        run[key] = int(enc.get(key, 0))
    run["route_deviation_end_m"] = _num(enc.get("route_deviation_end_m"))
    run["on_route_at_end"] = bool(enc.get("on_route_at_end", True))
    run["domain_violation_samples"] = int(enc.get("domain_violations", 0))
    run["min_clearance_m"] = _num(enc.get("min_clearance_m"))
    surge = enc.get("surge_range_m_s", [_NAN, _NAN])
    run["surge_min"], run["surge_max"] = float(surge[0]), float(surge[1])
    run["max_rate_of_turn_deg_s"] = _num(enc.get("max_rate_of_turn_deg_s"))
    run["max_route_deviation_m"] = _num(enc.get("max_route_deviation_m"))
    run["back_on_route"] = bool(enc.get("back_on_route", True))
    run["back_on_route_after_last_cpa_s"] = _num(enc.get("back_on_route_after_last_cpa_s"))
    run["last_cpa_s"] = _num(enc.get("last_cpa_s"))
    targets: dict[str, dict[str, Any]] = {}
    for item in enc.get("targets", []):
        fa = item.get("first_alteration")
        row: dict[str, Any] = {
            "label": item.get("label"), "port_turn_17c": bool(item.get("port_turn_17c")),
            "crossed_ahead_m": _num(item.get("crossed_ahead_m")),
            "min_clearance_m": _num(item.get("min_clearance_m")),
            "domain_violation_samples": int(item.get("domain_violations", 0)),
            "alterations": int(item.get("alterations", 0)),
            "given_up_before_cpa_s": _num(item.get("given_up_before_cpa_s")),
            "cpa_heading_deviation_deg": _num(item.get("cpa_heading_deviation_deg"))}
        for key in _TARGET_FLAGS:  # None: does not apply (not engaged, no alteration)
            value = item.get(key)
            row[key] = None if value is None else bool(value)
        for key in ("t_s", "range_m", "tcpa_s", "size_deg"):
            row[f"first_alteration_{key}"] = _NAN if fa is None else float(fa[key])
        row["first_alteration_side"] = None if fa is None else fa["side"]
        targets[str(item["id"])] = row
    # the run's first alteration: the summary's first_course_change, one measure
    first = earliest(item.get("first_alteration") for item in enc.get("targets", []))
    run["first_alteration_side"] = None if first is None else first["side"]
    run["first_alteration_t_s"] = _NAN if first is None else float(first["t_s"])
    return run, targets
