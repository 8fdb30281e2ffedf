"""The "avoidable by construction" test of a generated encounter.

A draw is avoidable when (1) no target starts inside or near a domain: the initial
centre distance exceeds the domain extent (circle: R; ellipse: the sum of the two
semi-major axes, an upper bound of the contact distance) by ``spawn_margin``; and
(2) a simple escape manoeuvre within the own ship's manoeuvrability keeps every
domain clear until the end of the run. The escape candidates are kinematic: own
ship holds course and speed for the reaction time plus its yaw time constant
``m33/d33``, then turns at ``turn_rate_fraction`` of its largest steady yaw rate
``tau_r_max/d33`` by a fixed course change and/or slows down with the surge time
constant ``m11/d11``; targets move at constant velocity (the source's prediction
model (7.1), :meth:`~vesselmpc.colav.track.TargetTrack.predict_pose`). The circle
test is the centre distance against ``R + clearance_margin``;
the ellipse test is the exact separation test of Theorem B.1
(:func:`vesselmpc.colav.exact_separate`) with both semi-axes inflated by the margin.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vesselmpc.colav.domains import DomainPair, DomainShape
from vesselmpc.colav.track import TargetTrack
from vesselmpc.conventions import FloatArray
from vesselmpc.encounters.settings import AvoidabilityConfig, DomainSizes, DomainType
from vesselmpc.models.parameters import VesselSpec


@dataclass(frozen=True)
class AvoidabilityResult:
    """Outcome of the test: the flag, its parts and the escape found (or why not)."""

    avoidable: bool
    spawn_ok: bool
    escape: str
    reason: str


def spawn_clearance(targets: Sequence[TargetTrack], domain: DomainType,
                    sizes: DomainSizes) -> float:
    """Smallest initial centre distance minus the domain extent over the targets (m)."""
    extent = sizes.pair(domain).reach
    if not targets:
        return math.inf
    return min(math.hypot(*t.position) for t in targets) - extent


def _escape_track(t: FloatArray, speed0: float, course_change: float, speed_factor: float,
                  spec: VesselSpec, cfg: AvoidabilityConfig) -> tuple[FloatArray, ...]:
    """Own ship's kinematic escape from (0, 0), course north: (north, east, course)."""
    p = spec.diagonal()
    rate = cfg.turn_rate_fraction * spec.limits.tau_r_max / p.d33
    t_turn = cfg.reaction_time + p.m33 / p.d33
    turned = np.minimum(abs(course_change), rate * np.maximum(t - t_turn, 0.0))
    course = math.copysign(1.0, course_change) * turned
    late = np.maximum(t - cfg.reaction_time, 0.0)
    speed_f = speed_factor * speed0
    speed = speed_f + (speed0 - speed_f) * np.exp(-late / (p.m11 / p.d11))
    dt = np.diff(t)
    vn, ve = speed * np.cos(course), speed * np.sin(course)
    north = np.concatenate([[0.0], np.cumsum(0.5 * (vn[1:] + vn[:-1]) * dt)])
    east = np.concatenate([[0.0], np.cumsum(0.5 * (ve[1:] + ve[:-1]) * dt)])
    return north, east, course


def _clear(t: FloatArray, own: tuple[FloatArray, ...], targets: Sequence[TargetTrack],
           domain: DomainType, sizes: DomainSizes, margin: float) -> bool:
    north, east, course = own
    pair = _inflated(sizes.pair(domain), margin)
    own_poses = np.stack([north, east, course], axis=-1)
    return not any(np.any(pair.violated(own_poses, tg.predict_pose(t))) for tg in targets)


def _inflated(pair: DomainPair, margin: float) -> DomainPair:
    """The domains kept clear with ``margin`` (m): added to R for circles, to every
    semi-axis of both ellipses."""
    if pair.shape is DomainShape.CIRCLE:
        return DomainPair(pair.own, pair.target, pair.safety_distance + margin)
    return DomainPair(pair.own.enlarged(margin), pair.target.enlarged(margin),
                      pair.safety_distance)


def _describe(course_change_deg: float, speed_factor: float) -> str:
    parts = []
    if course_change_deg == 0.0:
        parts.append("keep course")
    else:
        side = "starboard" if course_change_deg > 0 else "port"
        parts.append(f"{side} {abs(course_change_deg):g} deg")
    if speed_factor < 1.0:
        parts.append(f"{100 * speed_factor:g} % speed")
    return ", ".join(parts)


def check_avoidable(targets: Sequence[TargetTrack], own_speed: float, duration: float,
                    domain: DomainType, sizes: DomainSizes, spec: VesselSpec,
                    cfg: AvoidabilityConfig) -> AvoidabilityResult:
    """Run the two-part test of the module docstring (m, m/s, s)."""
    spawn = spawn_clearance(targets, domain, sizes)
    if spawn < cfg.spawn_margin:
        return AvoidabilityResult(False, False, "", f"a target starts {spawn:.0f} m outside "
                                  f"the domain extent (< spawn margin {cfg.spawn_margin:g} m)")
    t = np.arange(0.0, duration + cfg.step, cfg.step)
    candidates = [(0.0, 1.0)] + [(c, f) for f in cfg.speed_factors for c in cfg.course_changes_deg]
    candidates += [(0.0, f) for f in cfg.speed_factors if f < 1.0]
    for change_deg, factor in candidates:
        own = _escape_track(t, own_speed, math.radians(change_deg), factor, spec, cfg)
        if _clear(t, own, targets, domain, sizes, cfg.clearance_margin):
            return AvoidabilityResult(True, True, _describe(change_deg, factor),
                                      "an escape manoeuvre keeps every domain clear")
    return AvoidabilityResult(False, True, "", "no escape candidate keeps every domain clear")


def contact_distance(domain: DomainType, sizes: DomainSizes, own_heading: float,
                     target_heading: float, direction: float, iterations: int = 50) -> float:
    """Centre distance (m) at which the domains touch, target in ``direction`` (rad, NED
    bearing) from own ship: R for circles, by bisection on the exact test for ellipses."""
    pair = sizes.pair(domain)
    if pair.shape is DomainShape.CIRCLE:
        return pair.radius
    lo, hi = 0.0, pair.reach
    cn, ce = math.cos(direction), math.sin(direction)
    own = np.array([0.0, 0.0, own_heading])
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        separate = bool(pair.separate(own, np.array([mid * cn, mid * ce, target_heading])))
        lo, hi = (lo, mid) if separate else (mid, hi)
    return hi


@dataclass(frozen=True)
class LateEscape:
    """The best kinematic escape from a recorded own-ship state (see :func:`late_escape`)."""

    avoidable: bool
    clearance: float
    escape: str


def late_escape(t: FloatArray, own_start: FloatArray, target_poses: Sequence[FloatArray],
                pair: DomainPair, spec: VesselSpec, cfg: AvoidabilityConfig) -> LateEscape:
    """Could own ship still keep every domain from ``own_start`` on?

    The classification of a domain entry after a target's manoeuvre: ``t`` (s, from
    0) is the time grid from the moment the manoeuvre could be seen, ``own_start`` the
    own state then (``[north, east, psi, u, v, ...]``, m, rad, m/s), ``target_poses``
    each target's TRUE ``(T, 3)`` poses ``[north, east, heading]`` on that grid (the
    manoeuvre included). The escape candidates are those of :func:`check_avoidable`
    (keep course, the course changes and speed factors of ``cfg``, after its reaction
    time), rotated onto own ship's heading. ``clearance`` is the best candidate's
    smallest margin to the domain contact, m: for circles the centre distance less R;
    for ellipses the largest inflation of both semi-axes (bisection to 1 m) that still
    separates at every sample, -1 when even the nominal domains overlap. ``avoidable``
    when it is at least ``cfg.clearance_margin``.
    """
    speed = float(np.hypot(own_start[3], own_start[4]))
    psi = float(own_start[2])
    c, s = math.cos(psi), math.sin(psi)
    best, best_name = -math.inf, ""
    candidates = [(0.0, 1.0)] + [(ch, f) for f in cfg.speed_factors
                                 for ch in cfg.course_changes_deg]
    candidates += [(0.0, f) for f in cfg.speed_factors if f < 1.0]
    for change_deg, factor in candidates:
        north, east, course = _escape_track(t, speed, math.radians(change_deg), factor, spec,
                                            cfg)
        own = np.stack([own_start[0] + north * c - east * s, own_start[1] + north * s + east * c,
                        psi + course], axis=-1)
        margin = _clearance(own, target_poses, pair)
        if margin > best:
            best, best_name = margin, _describe(change_deg, factor)
    return LateEscape(best >= cfg.clearance_margin, best, best_name)


def _clearance(own: FloatArray, target_poses: Sequence[FloatArray], pair: DomainPair) -> float:
    """Smallest margin (m) of the own poses to every target's domain contact."""
    if pair.shape is DomainShape.CIRCLE:
        return min((float(np.min(np.hypot(*(np.asarray(p)[:, :2] - own[:, :2]).T)))
                    - pair.radius for p in target_poses), default=math.inf)
    if any(np.any(pair.violated(own, p)) for p in target_poses):
        return -1.0
    lo, hi = 0.0, 400.0
    while hi - lo > 1.0:
        mid = 0.5 * (lo + hi)
        inflated = _inflated(pair, mid)
        lo, hi = ((mid, hi) if not any(np.any(inflated.violated(own, p)) for p in target_poses)
                  else (lo, mid))
    return lo
