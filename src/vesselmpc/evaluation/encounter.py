"""Collision-avoidance figures of a run, measured on the plant's fine time grid.

The NMPC constrains the domains at its shooting nodes only; these metrics look at
every plant step (0.1 s by default), where a fast target may be tens of metres from
its position at the nearest node.

Definitions:

- ``distance``: centre-to-centre distance, m.
- circles: the domain constraint is ``distance >= R`` with ``R = R_own + R_target + D_s``
  (7.3); ``clearance = distance - R``; a *domain violation* is a sample with
  ``distance < R``.
- ellipses: own domain ``(a, b)`` along own heading, target domain ``(a_t + D_s,
  b_t + D_s)`` along the target's; a violation is a sample where the two elliptic disks
  are not separate by the exact test of Theorem B.1; ``clearance`` is the distance
  between the disks (negative: depth of the deepest boundary point inside the other),
  see :func:`vesselmpc.colav.geometry.ellipse_clearance`.
- *collision*: the hulls touch, each hull taken as the ellipse inscribed in its
  length x beam rectangle.
- ``passing_side``: the side of OWN ship on which the target is at the closest point
  of approach (relative bearing of the target from own bow: negative = port).
- ``first_course_change``: the side of own ship's earliest first alteration over the
  targets (:mod:`vesselmpc.evaluation.alteration`), so it always agrees with them.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vesselmpc.colav.domains import Domain, DomainPair, DomainShape
from vesselmpc.conventions import FloatArray, StateIndex, wrap_angle
from vesselmpc.evaluation.alteration import earliest_side
from vesselmpc.evaluation.route import polyline_distance
from vesselmpc.evaluation.seamanship import seamanship_metrics
from vesselmpc.evaluation.tracking import position_errors
from vesselmpc.sim.recording import SimulationRecord
from vesselmpc.targets.motion import KinematicsColumn

_POSITION = slice(StateIndex.X, StateIndex.Y + 1)


def cross_track_deviation(record: SimulationRecord) -> FloatArray:
    """Distance (m) of own ship, on the fine grid, from the reference path."""
    path = record.x_ref[:, _POSITION]
    return polyline_distance(record.fine_x[:, _POSITION], path)


def _target_metrics(record: SimulationRecord, i: int) -> dict[str, Any]:
    own = record.fine_x
    tgt = record.targets_fine[i]
    info = record.targets[i]
    rel = tgt[:, KinematicsColumn.NORTH:KinematicsColumn.EAST + 1] - own[:, _POSITION]
    dist = np.hypot(rel[:, 0], rel[:, 1])
    k = int(np.argmin(dist))
    bearing = wrap_angle(np.arctan2(rel[k, 1], rel[k, 0]) - own[k, StateIndex.PSI])
    out: dict[str, Any] = {
        "id": info.id,
        "min_distance_m": float(dist[k]),
        "t_cpa_s": float(record.fine_t[k]),
        "passing_side": "starboard" if bearing > 0 else "port",
        "relative_bearing_at_cpa_deg": float(np.degrees(bearing)),
        "labels": [[float(t), label] for t, label in record.situation_history.get(info.id, [])],
    }
    own_poses = own[:, [StateIndex.X, StateIndex.Y, StateIndex.PSI]]
    tgt_poses = tgt[:, [KinematicsColumn.NORTH, KinematicsColumn.EAST, KinematicsColumn.HEADING]]
    pair = record.domain_pair(i)
    if pair is not None:
        out["domain_violations"] = int(np.sum(pair.violated(own_poses, tgt_poses)))
        if pair.shape is DomainShape.CIRCLE:
            out["domain_radius_m"] = pair.radius
            out["min_clearance_m"] = float(np.min(pair.clearance(own_poses, tgt_poses)))
        else:
            out["min_clearance_m"] = _ellipse_min_clearance(pair, own_poses, tgt_poses, dist)
    hulls = DomainPair(Domain.ellipse(0.5 * float(record.own["length"]),
                                      0.5 * float(record.own["beam"])),
                       Domain.ellipse(0.5 * info.length, 0.5 * info.beam))
    out["collision"] = bool(np.any(hulls.violated(own_poses, tgt_poses)))
    return out


def _ellipse_min_clearance(pair: DomainPair, own_poses: FloatArray, tgt_poses: FloatArray,
                           dist: FloatArray) -> float:
    """Smallest clearance of two elliptical domains over the WHOLE run (fine grid).

    Exact pruning: the distance between the disks is at least the centre distance
    minus the two largest radii (semi-major axes plus the safety distance), so only
    samples where that lower bound is below the clearance found at the closest
    approach can hold a smaller one; all of them are evaluated.
    """
    reach = (float(pair.own.semi_major or 0.0) + float(pair.target.semi_major or 0.0)
             + pair.safety_distance)
    k = int(np.argmin(dist))
    best = float(pair.clearance(own_poses[k:k + 1], tgt_poses[k:k + 1])[0])
    cand = np.flatnonzero(dist - reach <= best)
    for start in range(0, cand.size, 4096):
        idx = cand[start:start + 4096]
        best = min(best, float(np.min(pair.clearance(own_poses[idx], tgt_poses[idx]))))
    return best


def return_time(record: SimulationRecord, after: float, tolerance: float = 1.0) -> float | None:
    """Seconds after ``after`` until the position error stays below ``tolerance`` (m)."""
    pos = position_errors(record)
    late = record.t >= after
    if not np.any(late):
        return None
    bad = np.flatnonzero(late & (pos >= tolerance))
    if bad.size == 0:
        return 0.0
    if bad[-1] == len(pos) - 1:
        return None  # never settles within the run
    return float(record.t[bad[-1] + 1] - after)


def encounter_metrics(record: SimulationRecord) -> dict[str, Any]:
    """The collision-avoidance part of the run summary (empty without targets)."""
    if record.n_targets == 0:
        return {}
    per_target = [_target_metrics(record, i) for i in range(record.n_targets)]
    out: dict[str, Any] = {
        "min_distance_m": min(t["min_distance_m"] for t in per_target),
        "collision": any(t["collision"] for t in per_target),
        "max_cross_track_deviation_m": float(np.max(cross_track_deviation(record))),
        "targets": per_target,
    }
    if all("min_clearance_m" in t for t in per_target):
        out["min_clearance_m"] = min(t["min_clearance_m"] for t in per_target)
        out["domain_violations"] = int(sum(t["domain_violations"] for t in per_target))
    out["first_course_change"] = None
    # steps whose plan could not keep every domain (e.g. a target already inside)
    out["infeasible_steps"] = int(np.sum(record.constraint_slack > 1e-4))
    sea = seamanship_metrics(record)
    for item, extra in zip(per_target, sea.pop("targets", []), strict=True):
        item.update({k: v for k, v in extra.items() if k != "id"})
    out.update(sea)
    # the side of the earliest first alteration: one measure with the targets' own
    out["first_course_change"] = earliest_side(t.get("first_alteration") for t in per_target)
    last_cpa = max(t["t_cpa_s"] for t in per_target)
    out["return_to_reference_after_cpa_s"] = return_time(record, last_cpa)
    return out
