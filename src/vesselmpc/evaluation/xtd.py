"""The own ship's cross-track deviation against the route's cross-track limits (an RTZ
route's legs, ``reference.xtd_m``: :mod:`vesselmpc.scenario.rtz_route`).

``rtz_xtd``: the largest deviation to port and to starboard of the nearest leg (m) and
the time (s, on the fine grid) the own ship spent outside its leg's limits (a leg
without a limit on one side counts as unlimited there). Only for a run whose route came
from an RTZ file with limits.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vesselmpc.evaluation.route import signed_leg_offsets
from vesselmpc.sim.recording import SimulationRecord


def xtd_summary(record: SimulationRecord) -> dict[str, Any] | None:
    """The ``rtz_xtd`` entry of the run summary (None without limits)."""
    ref = record.scenario.get("reference", {})
    limits = ref.get("xtd_m")
    if not limits or ref.get("waypoints") is None:
        return None
    route = np.asarray(ref["waypoints"], dtype=float)
    leg, offset = signed_leg_offsets(np.asarray(record.fine_x, dtype=float)[:, :2], route)
    port = np.array([np.inf if p is None else p for p, _ in limits])[leg]
    starboard = np.array([np.inf if s is None else s for _, s in limits])[leg]
    outside = (offset < -port) | (offset > starboard)
    dt = float(np.median(np.diff(record.fine_t))) if record.fine_t.size > 1 else 0.0
    return {"max_port_m": float(max(0.0, -offset.min())),
            "max_starboard_m": float(max(0.0, offset.max())),
            "outside_limits_s": float(outside.sum() * dt)}
