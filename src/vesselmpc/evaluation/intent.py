"""The intent exchange of a run (``[intent]``; docs/intent.md).

``intent``: per ship the route messages (and NMEA sentences) it broadcast and its
honesty; per target what the own ship's planner made of its routes: routes received,
plans that predicted it along one, and ``intent_mismatch``: None, or when (s) its
observed motion left its broadcast route and by how much (cross-track m, lead or lag
s), after which it was predicted from its motion; ``not_addressed``: addressed messages
(type 6 FI 28) a receiver read that named another station (ignored). Every target of the summary's
``targets`` list carries its ``intent_mismatch`` too (None also for a target that
broadcast nothing).
"""

from __future__ import annotations

from typing import Any

from vesselmpc.sim.recording import SimulationRecord


def intent_summary(record: SimulationRecord) -> dict[str, Any] | None:
    """The ``intent`` entry of the run summary (None: the run had no exchange)."""
    if record.intent is None:
        return None
    return {"ships": record.intent.get("ships", {}),
            "targets": record.intent.get("targets", {}),
            "not_addressed": record.intent.get("not_addressed", 0)}


def target_mismatch(record: SimulationRecord, target_id: str) -> dict[str, float] | None:
    """A target's ``intent_mismatch`` (None: never flagged, or no exchange)."""
    if record.intent is None:
        return None
    entry = record.intent.get("targets", {}).get(target_id)
    return None if entry is None else entry.get("intent_mismatch")
