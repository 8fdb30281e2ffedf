"""The cost of every behaviour: collision risk, COLREGs penalties, deviation, transition.

Structure after the hazard of Johansen, Perez and Cristofaro (2016, IEEE T-ITS 17(12)):
the collision term is the maximum over targets and time of a time-discounted risk, to
which COLREGs-violation penalties, the deviation from the nominal behaviour and the
cost of changing behaviour are added. Here the risk is measured against the ship
domains (contact distance ``d_c``, preferred passing distance ``d_c + pass_margin``),
undiscounted inside the action window and discounted as ``(t_a / t)^2`` beyond it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from shapely.geometry import LineString, Point

from vesselmpc.charts.field import ObstacleField
from vesselmpc.colav.colregs import Situation
from vesselmpc.conventions import BoolArray, FloatArray
from vesselmpc.planning.predicted_paths import Prediction
from vesselmpc.planning.route import Route
from vesselmpc.planning.settings import PlannerSettings

_RIGHT_ANGLE = 0.5 * np.pi

ContactFunction = Callable[[FloatArray, FloatArray, FloatArray, FloatArray], FloatArray]
"""``(rel (B,K,T,2), own course (B,T), target heading (K,), distance (B,K,T)) ->
contact distance``."""


@dataclass(frozen=True)
class Geometry:
    """Predicted own-target geometry of all behaviours, ``(B, K, T+1)`` arrays (m)."""

    distance: FloatArray
    contact: FloatArray
    cpa_index: NDArray[np.int64]  # (B, K)
    min_distance: FloatArray  # (B, K)
    lateral_at_cpa: FloatArray  # (B, K): target across own heading, + starboard
    crosses_ahead: BoolArray  # (B, K): own crosses the target's track ahead of it
    ahead_distance: FloatArray  # (B, K): how far ahead of it, m (inf: not ahead)


@dataclass(frozen=True)
class CostBreakdown:
    """Per behaviour ``(B,)``: the terms and the total."""

    risk: FloatArray
    colregs: FloatArray
    deviation: FloatArray
    transition: FloatArray
    total: FloatArray


def geometry(pred: Prediction, target_position: FloatArray, target_heading: FloatArray,
             contact_fn: ContactFunction, ahead_limit: float) -> Geometry:
    """Distances, contact distances, CPA, side and bow crossing of every pair.

    ``contact_fn`` is :meth:`vesselmpc.planning.contact.DomainSet.contact`.
    """
    rel = target_position[None, :, :, :] - pred.position[:, None, :, :]  # (B, K, T, 2)
    dist = np.hypot(rel[..., 0], rel[..., 1])
    contact = np.broadcast_to(contact_fn(rel, pred.course, target_heading, dist), dist.shape)
    idx = np.argmin(dist - contact, axis=2)
    min_d = np.take_along_axis(dist, idx[..., None], axis=2)[..., 0]
    rel_cpa = np.take_along_axis(rel, idx[..., None, None], axis=2)[:, :, 0, :]
    course_cpa = np.take_along_axis(pred.course, idx, axis=1)
    lateral = np.cos(course_cpa) * rel_cpa[..., 1] - np.sin(course_cpa) * rel_cpa[..., 0]
    # own position relative to the target, in the target's frame: on its starboard
    # side when -(hn rel_e - he rel_n) > 0, i.e. hn rel_e - he rel_n < 0
    hn, he = np.cos(target_heading)[None, :, None], np.sin(target_heading)[None, :, None]
    sign = hn * rel[..., 1] - he * rel[..., 0] < 0.0
    change = sign[..., 1:] != sign[..., :-1]
    first = np.argmax(change, axis=2)
    crossed = change.any(axis=2)
    # how far ahead of the target, where own ship first crosses its track
    rel_at = np.take_along_axis(rel[:, :, 1:], first[..., None, None], axis=2)[:, :, 0, :]
    along_at = -(rel_at[..., 0] * hn[..., 0] + rel_at[..., 1] * he[..., 0])
    ahead = crossed & (along_at > 0.0) & (along_at < ahead_limit)
    return Geometry(distance=dist, contact=contact, cpa_index=idx, min_distance=min_d,
                    lateral_at_cpa=lateral, crosses_ahead=ahead,
                    ahead_distance=np.where(crossed & (along_at > 0.0), along_at, np.inf))


def worst_case(geo: Geometry, owner: NDArray[np.int64], n_targets: int) -> Geometry:
    """The geometry of ``n_targets`` targets from that of their hypotheses, the worst
    hypothesis of each target taken (``geo`` of ``M`` hypotheses, ``owner (M,)`` their
    targets, ``owner[:n_targets] = 0..n_targets-1``; :class:`~vesselmpc.planning.
    target_motion.TargetScenarios`).

    At every behaviour and time the distance and contact distance are those of the
    hypothesis deepest inside (largest ``contact - distance``), so :func:`risk`, a
    maximum over time, is the maximum over the hypotheses; the CPA and the side of the
    pass are those of the hypothesis with the closest pass; a bow crossing of any
    hypothesis counts (the nearest one for ``ahead_distance``). As the cost is a
    maximum (risk) plus a sum (rules) over targets, it is then the worst over every
    combination of the targets' hypotheses.
    """
    if owner.size == n_targets:
        return geo
    full_contact = np.broadcast_to(geo.contact, geo.distance.shape)
    dist = geo.distance[:, :n_targets].copy()
    contact = full_contact[:, :n_targets].copy()
    # which hypothesis is deepest, per behaviour, target and time
    source = np.broadcast_to(np.arange(n_targets)[None, :, None], dist.shape).copy()
    ahead = geo.crosses_ahead[:, :n_targets].copy()
    ahead_d = geo.ahead_distance[:, :n_targets].copy()
    for m in range(n_targets, owner.size):
        k = int(owner[m])
        deeper = full_contact[:, m] - geo.distance[:, m] > contact[:, k] - dist[:, k]
        dist[:, k] = np.where(deeper, geo.distance[:, m], dist[:, k])
        contact[:, k] = np.where(deeper, full_contact[:, m], contact[:, k])
        source[:, k] = np.where(deeper, m, source[:, k])
        ahead[:, k] |= geo.crosses_ahead[:, m]
        ahead_d[:, k] = np.minimum(ahead_d[:, k], geo.ahead_distance[:, m])
    idx = np.argmin(dist - contact, axis=2)
    min_d = np.take_along_axis(dist, idx[..., None], axis=2)[..., 0]
    # the hypothesis of the closest pass is deepest at its own CPA: its side there
    src = np.take_along_axis(source, idx[..., None], axis=2)[..., 0]
    lateral = np.take_along_axis(geo.lateral_at_cpa, src, axis=1)
    return Geometry(distance=dist, contact=contact, cpa_index=idx, min_distance=min_d,
                    lateral_at_cpa=lateral, crosses_ahead=ahead, ahead_distance=ahead_d)


def risk(geo: Geometry, t: FloatArray, settings: PlannerSettings,
         trusted: BoolArray | None = None, nominal: BoolArray | None = None,
         margins: FloatArray | None = None) -> FloatArray:
    """Max over targets and time of the discounted domain risk, ``(B,)``.

    ``trusted`` (K,) marks stand-on targets whose give-way ship still has room (rule
    17(a)(i)): keeping course and speed (the ``nominal`` behaviour) carries no risk
    from them; every other behaviour is judged against them as usual. ``margins``
    (K,): the margin kept from each target beyond the contact distance, m (default
    ``pass_margin`` for all; :func:`~vesselmpc.planning.labels.pass_margin`).
    """
    w = settings.weights
    margin: FloatArray | float = max(settings.pass_margin, 1.0)
    if margins is not None and geo.distance.shape[1] == len(margins):
        margin = np.maximum(np.asarray(margins, dtype=float), 1.0)[None, :, None]
    discount = np.where(t <= settings.action_tcpa, 1.0,
                        (settings.action_tcpa / np.maximum(t, 1e-9)) ** 2)
    shortfall = np.clip((geo.contact + margin - geo.distance) / margin, 0.0, 1.0)
    inside = geo.distance < geo.contact
    depth = np.clip((geo.contact - geo.distance) / np.maximum(geo.contact, 1e-9), 0.0, 1.0)
    value = w.clearance * shortfall ** 2 + np.where(inside, w.collision * (1.0 + depth), 0.0)
    value = value * discount[None, None, :]
    if trusted is not None and nominal is not None:
        value = np.where((nominal[:, None] & trusted[None, :])[..., None], 0.0, value)
    if value.shape[1] == 0:
        return np.zeros(value.shape[0])
    return np.asarray(value.max(axis=(1, 2)), dtype=float)


def colregs_penalty(geo: Geometry, labels: list[Situation], stand_on_free: list[bool],
                    port_side: list[bool], offsets: FloatArray, nominal: BoolArray,
                    settings: PlannerSettings) -> FloatArray:
    """Rules 13-17 for the engaged targets (label not SAFE), ``(B,)``.

    Args:
        geo: the predicted geometry.
        labels: held situation of every target.
        stand_on_free: per target, rule 17(a)(ii)/(b) permits the stand-on ship to act.
        port_side: per target, it is on own port side now.
        offsets: ``(B,)`` course offsets (rad).
        nominal: ``(B,)`` True for the nominal behaviour.
        settings: weights and the preferred passing distance.
    """
    w = settings.weights
    out = np.zeros(offsets.size)
    port = offsets < 0.0
    for k, label in enumerate(labels):
        if label is Situation.SAFE:
            continue
        close = geo.min_distance[:, k] < 2.0 * (geo.contact.max(axis=2)[:, k]
                                                + settings.pass_margin)
        if label is Situation.HEAD_ON:
            out += np.where(close & (geo.lateral_at_cpa[:, k] > 0.0), w.starboard_pass, 0.0)
            out += np.where(port, w.give_way_port, 0.0)
        elif label is Situation.OVERTAKING:
            # rule 13: keep clear until finally past; no cutting across its bow
            near = 2.0 * (geo.contact.max(axis=2)[:, k] + settings.pass_margin)
            out += np.where(geo.ahead_distance[:, k] < near, w.crossing_ahead, 0.0)
        elif label is Situation.CROSSING_GIVE_WAY:
            out += np.where(geo.crosses_ahead[:, k], w.crossing_ahead, 0.0)
            out += np.where(port, w.give_way_port, 0.0)
        elif label.stand_on:
            if not stand_on_free[k]:
                out += np.where(nominal, 0.0, w.stand_on)
            if port_side[k]:
                out += np.where(port, w.port_turn_17c, 0.0)
    return out


def deviation(offsets: FloatArray, factors: FloatArray, nominal: BoolArray,
              settings: PlannerSettings) -> FloatArray:
    """Cost of leaving the nominal behaviour (port offsets cost more), ``(B,)``.

    A behaviour off the route without a course offset (the parallel track) costs
    ``weights.parallel``.
    """
    w = settings.weights
    course = w.course * (offsets / _RIGHT_ANGLE) ** 2 * np.where(offsets < 0.0, w.port_factor,
                                                                 1.0)
    off_route = np.where(nominal, 0.0, w.parallel)
    return np.asarray(course + w.speed * (1.0 - factors) + off_route, dtype=float)


def detour(pred: Prediction, settings: PlannerSettings, route: Route,
           route_deviation: bool = True) -> FloatArray:
    """Fraction of the horizon before the return to the route, weighted, plus the
    distance still off the route at the horizon's end and the largest distance off
    it over the horizon (the route deviation, ``weights.route_deviation`` per km;
    not with ``route_deviation`` False), ``(B,)``.

    The fraction saturates at 1 for a behaviour that never returns; the distance
    left does not: holding an alteration beside a ship that never draws clear (same
    speed, on a near-parallel course) costs more the further it leads from the route,
    so a speed reduction that lets her draw ahead and returns astern of her wins.
    """
    w = settings.weights
    steps = max(pred.t.size - 1, 1)
    fraction = np.minimum(pred.clear_step, steps) / steps
    left = np.abs(route.cross_track(pred.position[:, -1, :]))
    out = w.detour * fraction + w.off_route * left / 1000.0
    if route_deviation and w.route_deviation > 0.0:
        out = out + w.route_deviation * largest_off_route(pred, route) / 1000.0
    return np.asarray(out, dtype=float)


def largest_off_route(pred: Prediction, route: Route) -> FloatArray:
    """Each behaviour's largest distance off the route over the horizon, m, ``(B,)``."""
    n_b, n_t = pred.position.shape[:2]
    off = np.abs(route.cross_track(pred.position.reshape(-1, 2))).reshape(n_b, n_t)
    return np.asarray(off.max(axis=1), dtype=float)


def transition(offsets: FloatArray, factors: FloatArray, current: int | None,
               nominal: BoolArray, settings: PlannerSettings) -> FloatArray:
    """Cost of changing from the current behaviour (hysteresis), ``(B,)``.

    Returning to the nominal behaviour (the route) is free, and easing a manoeuvre
    (a smaller offset on the same side, at the same or a higher speed) costs only the
    course change: the hysteresis holds a manoeuvre against new ones, never against
    coming back once that is safe and compliant (rule 8(d)).
    """
    if current is None:
        return np.zeros(offsets.size)
    w = settings.weights
    now = offsets[current]
    changed = (offsets != now) | (factors != factors[current])
    easing = ((np.abs(offsets) <= abs(now)) & (offsets * now >= 0.0)
              & (factors >= factors[current]))
    step = ((offsets - now) / _RIGHT_ANGLE) ** 2
    value = np.where(changed & ~easing, w.switch, 0.0) + np.where(changed, w.course_change * step,
                                                                  0.0)
    return np.asarray(np.where(nominal, 0.0, value), dtype=float)


LAND_FACTOR = 2.5
"""A behaviour whose path enters a buffered hazard costs this many times
``weights.collision``: more than any predicted collision (at most twice it), so the
planner never trades land for traffic, and the NMPC's obstacle rows are not what
keeps a planned manoeuvre off the land."""


def land_penalty(pred: Prediction, hazards: ObstacleField | None,
                 settings: PlannerSettings, margin: FloatArray | float = 0.0) -> FloatArray:
    """``(B,)``: ``LAND_FACTOR * weights.collision`` for every behaviour whose predicted
    path (straight between the samples) comes within the chart's safety distance (plus
    ``margin`` m, scalar or ``(B,)``) of a hazard, else 0 (no discount: land does not
    move out of the way)."""
    out = np.zeros(pred.position.shape[0])
    if hazards is None or not hazards.hazards:
        return out
    extra = np.broadcast_to(np.asarray(margin, dtype=float), out.shape)
    for b, path in enumerate(pred.position):
        line = LineString(path) if len(path) > 1 else Point(path[0])
        if hazards.meeting(line, hazards.safety_distance_m + float(extra[b])):
            out[b] = LAND_FACTOR * settings.weights.collision
    return out
