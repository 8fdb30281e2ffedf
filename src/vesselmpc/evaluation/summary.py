"""The run summary: the figures ``vesselmpc run --json`` prints."""

from __future__ import annotations

from typing import Any

import numpy as np

from vesselmpc.evaluation.encounter import encounter_metrics
from vesselmpc.evaluation.grounding import grounding_summary
from vesselmpc.evaluation.intent import intent_summary, target_mismatch
from vesselmpc.evaluation.tracking import tracking_metrics
from vesselmpc.evaluation.xtd import xtd_summary
from vesselmpc.sim.recording import SimulationRecord


def run_summary(record: SimulationRecord) -> dict[str, Any]:
    summary: dict[str, Any] = {"scenario": record.name, "backend": record.backend}
    summary.update(tracking_metrics(record))
    summary.update(encounter_metrics(record))
    summary.update(grounding_summary(record.scenario, record.fine_t, record.fine_x,
                                     float(record.own["length"]), float(record.own["beam"])))
    summary.update(record.chart)
    if record.ais is not None:
        summary["ais"] = {**record.ais, **_track_ages(record)}
    xtd = xtd_summary(record)
    if xtd is not None:
        summary["rtz_xtd"] = xtd
    intent = intent_summary(record)
    if intent is not None:
        summary["intent"] = intent
        for entry in summary.get("targets", []):
            entry["intent_mismatch"] = target_mismatch(record, entry["id"])
    published = {k: v for k, v in record.scenario.get("published", {}).items()
                 if v not in (None, "")}
    if published:
        summary["published"] = published
    return summary


def _track_ages(record: SimulationRecord) -> dict[str, float | None]:
    """Age (s) of the targets' last AIS reports as the controller saw them: largest and
    mean over the steps a target was heard (None: never heard)."""
    ages = record.track_age[np.isfinite(record.track_age)]
    if ages.size == 0:
        return {"max_track_age_s": None, "mean_track_age_s": None}
    return {"max_track_age_s": float(ages.max()), "mean_track_age_s": float(ages.mean())}
