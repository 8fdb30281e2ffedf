"""Seamanship figures of a run (issue 10), measured on the plant's fine time grid.

Definitions (all from own HEADING, never from the course over ground, which flips
when the surge speed is near zero):

- *baseline heading*: own heading when the first target is labelled (not safe);
  own ship is on its route then.
- *first alteration* of a target: the first excursion of own heading by more than
  ``ALTERATION_THRESHOLD_DEG`` from the baseline that is under way when the target is
  labelled or starts after it (so an alteration already made for another target
  counts for this one too, from its start). ``t_s`` its start (where the heading
  began to turn that way), ``range_m`` the
  target's range then, ``tcpa_s`` the constant-velocity time to the CPA then,
  ``side`` the side of the excursion, ``size_deg`` the largest heading change on that
  side within ``ALTERATION_WINDOW_S`` of the start.
- *rule-17(c) port turn*: while a target is labelled crossing stand-on (rule 17(c)
  is written for "a crossing situation"; an overtaken ship may turn either way) and
  lies on own port side, own heading goes more than the threshold to port of its
  heading at the label.
- *speed excursions*: control steps with surge speed outside ``[min_surge_speed,
  max_surge_ratio x route speed]`` of the scenario's envelope; *rate-of-turn
  excursions*: steps with ``|r|`` above its bound (2 % tolerance); steps the
  controller reports as last-resort action are counted apart.
- *crossing ahead*: for a target labelled crossing give-way, own ship's first crossing
  of the target's heading line is ahead of the target (``crossed_ahead_m``: how far).
- *back on route*: the first time after the last CPA from which own ship stays
  within ``BACK_ON_ROUTE_M`` of the route, in seconds after the last CPA (None: not
  within the run); ``back_on_route`` is True when that is at most
  ``BACK_ON_ROUTE_S``; ``last_cpa_s`` is the time of the last CPA (s), so a run that
  ended less than ``BACK_ON_ROUTE_S`` after it can be told apart.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from vesselmpc.control.envelope import Envelope
from vesselmpc.conventions import FloatArray, StateIndex, wrap_angle
from vesselmpc.sim.recording import SimulationRecord
from vesselmpc.targets.motion import KinematicsColumn

ALTERATION_THRESHOLD_DEG = 5.0
ALTERATION_WINDOW_S = 300.0
BACK_ON_ROUTE_M = 50.0
BACK_ON_ROUTE_S = 600.0
_TOLERANCE = 0.02
_RULE_17C = ("crossing_stand_on",)  # the labels rule 17(c) binds


def _polyline_distance(points: FloatArray, path: FloatArray) -> FloatArray:
    a = path[:-1]
    seg = path[1:] - a
    length_sq = np.maximum(np.einsum("ij,ij->i", seg, seg), 1e-12)
    best = np.full(points.shape[0], np.inf)
    for start in range(0, points.shape[0], 2048):
        p = points[start:start + 2048, None, :]
        s = np.clip(np.einsum("kij,ij->ki", p - a[None], seg) / length_sq, 0.0, 1.0)
        proj = a[None] + s[..., None] * seg[None]
        best[start:start + 2048] = np.hypot(*(p - proj).transpose(2, 0, 1)).min(axis=1)
    return best


def route_of(record: SimulationRecord) -> tuple[FloatArray, float]:
    """The route (``(n, 2)`` m) and route speed (m/s): the planner's in planned mode,
    else the reference path and its median surge speed."""
    planner = record.planner or {}
    if "route" in planner and "route_speed" in planner:
        return np.asarray(planner["route"], dtype=float), float(planner["route_speed"])
    return (np.asarray(record.x_ref[:, StateIndex.X:StateIndex.Y + 1], dtype=float),
            float(np.median(record.x_ref[:, StateIndex.U])))


def _envelope(record: SimulationRecord) -> Envelope:
    section = (record.scenario.get("controller") or {}).get("envelope")
    if isinstance(section, dict):
        try:
            return Envelope.model_validate(section)
        except ValueError:
            pass
    return Envelope()


def _labelled(record: SimulationRecord, target_id: str) -> list[tuple[float, float, str]]:
    """``(start, end, label)`` intervals of the non-safe labels of a target."""
    hist = sorted(record.situation_history.get(target_id, []))
    out = []
    end_t = float(record.fine_t[-1])
    for j, (t, label) in enumerate(hist):
        if label == "safe":
            continue
        t_end = float(hist[j + 1][0]) if j + 1 < len(hist) else end_t
        out.append((float(t), t_end, str(label)))
    return out


def _excursion_start(dev: FloatArray, at: int, threshold: float) -> int | None:
    """Index where the heading excursion under way at ``at`` (or the next one) starts."""
    outside = np.abs(dev) > threshold
    if outside[at]:
        inside = np.flatnonzero(~outside[:at])
        return int(inside[-1] + 1) if inside.size else 0
    later = np.flatnonzero(outside[at:])
    return None if later.size == 0 else int(at + later[0])


def _crossed_ahead(rel: FloatArray, heading: FloatArray) -> float | None:
    """How far ahead of the target (m) own ship first crosses its heading line, or
    None when it crosses astern or not at all (``rel`` target minus own, ``(n, 2)``)."""
    hn, he = np.cos(heading), np.sin(heading)
    along = -(rel[:, 0] * hn + rel[:, 1] * he)  # own position along the target's heading
    side = -(hn * rel[:, 1] - he * rel[:, 0])
    change = np.flatnonzero(np.sign(side[1:]) != np.sign(side[:-1]))
    if change.size == 0:
        return None
    ahead = float(along[change[0] + 1])
    return ahead if ahead > 0.0 else None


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
    labels = {info.id: _labelled(record, info.id) for info in record.targets}
    starts = [iv[0] for ivs in labels.values() for iv in ivs]
    per_target: list[dict[str, Any]] = []
    threshold = math.radians(ALTERATION_THRESHOLD_DEG)
    if starts:
        k0 = int(np.searchsorted(ft, min(starts)))
        k0 = min(k0, ft.size - 1)
        dev = wrap_angle(psi - psi[k0])
    else:
        dev = np.zeros_like(psi)
    step = float(ft[1] - ft[0]) if ft.size > 1 else 1.0
    window = max(1, round(ALTERATION_WINDOW_S / max(step, 1e-9)))
    own_v = np.stack([own[:, StateIndex.U] * np.cos(psi) - own[:, StateIndex.V] * np.sin(psi),
                      own[:, StateIndex.U] * np.sin(psi) + own[:, StateIndex.V] * np.cos(psi)],
                     axis=1)
    cpa_times = []
    for i, info in enumerate(record.targets):
        tgt = record.targets_fine[i]
        rel = tgt[:, KinematicsColumn.NORTH:KinematicsColumn.EAST + 1] \
            - own[:, StateIndex.X:StateIndex.Y + 1]
        dist = np.hypot(rel[:, 0], rel[:, 1])
        cpa_times.append(float(ft[int(np.argmin(dist))]))
        item: dict[str, Any] = {"id": info.id, "first_alteration": None,
                                "port_turn_17c": False, "crossed_ahead_m": None}
        ivs = labels[info.id]
        if ivs:
            item["label"] = ivs[0][2]
            ka = min(int(np.searchsorted(ft, ivs[0][0])), ft.size - 1)
            ks = _excursion_start(dev, ka, threshold)
            if ks is not None:
                side = 1.0 if dev[ks] > 0 else -1.0
                # back to where the turn began: time, range and TCPA are taken there,
                # with the velocities before the alteration (a 5 deg heading change
                # alone moves the TCPA of a nearly parallel target by minutes)
                while ks > 0 and side * dev[ks - 1] < side * dev[ks]:
                    ks -= 1
                seg = dev[ks:ks + window]
                tv = tgt[ks, KinematicsColumn.V_NORTH:KinematicsColumn.V_EAST + 1]
                rv = tv - own_v[ks]
                vv = float(rv @ rv)
                tcpa = -float(rel[ks] @ rv) / vv if vv > 1e-9 else math.inf
                item["first_alteration"] = {
                    "t_s": float(ft[ks]), "range_m": float(dist[ks]), "tcpa_s": tcpa,
                    "side": "starboard" if side > 0 else "port",
                    "size_deg": float(np.degrees(np.max(side * seg)))}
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
            if any(label == "crossing_give_way" for _, _, label in ivs):
                item["crossed_ahead_m"] = _crossed_ahead(rel, tgt[:, KinematicsColumn.HEADING])
        per_target.append(item)
    out["targets"] = per_target
    out["crossings_ahead"] = int(sum(t["crossed_ahead_m"] is not None for t in per_target))
    out["port_turns_17c"] = int(sum(t["port_turn_17c"] for t in per_target))
    last_cpa = max(cpa_times)
    out["last_cpa_s"] = float(last_cpa)
    off = _polyline_distance(own[:, StateIndex.X:StateIndex.Y + 1], route)
    out["max_route_deviation_m"] = float(np.max(off))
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
