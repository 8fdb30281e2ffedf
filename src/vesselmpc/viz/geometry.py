"""Geometry for the figures (numpy only): hulls, domains, distances, closest approach.

All positions are NED metres, headings rad clockwise from north. Outlines are
returned in PLOT coordinates, columns ``[east, north]``, because every plan view
draws east on the horizontal and north on the vertical axis.

Domains (the record's ``own["domain"]`` and ``targets[i].domain``) belong to each
ship: a circle of radius ``R_i`` or an ellipse ``(a_i, b_i)``, major axis along the
ship's heading. The record's ``safety_distance`` ``D_s`` is kept between them
(as :mod:`vesselmpc.evaluation.encounter` measures it). Domain lines of the
distance plots:

- circular domains: the centre distance must stay at least the safety radius
  ``R = R_own + R_target + D_s`` ((7.3); Table 7.1: 40 + 40 + 20 = 100 m); the line
  is ``R``.
- elliptical domains: own domain ``(a, b)`` and the target's enlarged by ``D_s``,
  ``(a_t + D_s, b_t + D_s)``. The two (centred ellipses, major axis along each
  ship's heading) overlap exactly when the relative position ``p_own - p_target``
  lies inside the Minkowski sum of the two ellipses. The *contact distance* is the
  radius of that sum along the current line of sight, i.e. the centre distance at
  which the domains would touch given the present headings and bearing. The domains
  overlap when the centre distance is below it. The support function of the sum is
  the sum of the two ellipses' support functions ``sqrt(a² cos²(θ-ψ) + b² sin²(θ-ψ))``;
  its radius along ``φ`` is ``min_δ h(φ + δ) / cos δ`` over ``|δ| < 90°``, evaluated on
  a grid of ``δ`` (error well below 0.1 m for the 96 m x 13.5 m domains of Table 7.2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial

import numpy as np
from numpy.typing import ArrayLike

from vesselmpc.colav.domains import Domain, DomainShape
from vesselmpc.conventions import FloatArray
from vesselmpc.sim.recording import SimulationRecord
from vesselmpc.viz.values import finite_float

_HULL = np.array([  # body frame [forward, starboard] in units of (length, beam)
    [-0.5, -0.5], [0.2, -0.5], [0.38, -0.35], [0.5, 0.0], [0.38, 0.35], [0.2, 0.5],
    [-0.5, 0.5], [-0.5, -0.5],
])


_positive = partial(finite_float, positive=True)


def hull_outline(north: float, east: float, psi: float, length: float, beam: float,
                 scale: float = 1.0) -> FloatArray:
    """Closed hull polygon (M, 2) ``[east, north]`` in m, bow along the heading ``psi``.

    Args:
        north, east: centre of the ship, m.
        psi: heading, rad clockwise from north.
        length, beam: main dimensions, m.
        scale: drawing magnification of the hull (1: true size).
    """
    fwd = _HULL[:, 0] * length * scale
    stbd = _HULL[:, 1] * beam * scale
    c, s = math.cos(psi), math.sin(psi)
    n = north + fwd * c - stbd * s
    e = east + fwd * s + stbd * c
    return np.column_stack([e, n])


def ellipse_outline(north: float, east: float, psi: float, semi_major: float,
                    semi_minor: float, points: int = 90) -> FloatArray:
    """Closed outline (M, 2) ``[east, north]`` of an ellipse, major axis along ``psi``, m."""
    theta = np.linspace(0.0, 2.0 * np.pi, points)
    fwd = semi_major * np.cos(theta)
    stbd = semi_minor * np.sin(theta)
    c, s = math.cos(psi), math.sin(psi)
    return np.column_stack([east + fwd * s + stbd * c, north + fwd * c - stbd * s])


@dataclass(frozen=True)
class DomainAxes:
    """Semi-axes of a domain, m (equal for a circle)."""

    kind: str  # "circle" or "ellipse"
    semi_major: float
    semi_minor: float

    def outline(self, north: float, east: float, psi: float) -> FloatArray:
        """The domain outline (M, 2) ``[east, north]`` around a ship at this pose."""
        return ellipse_outline(north, east, psi, self.semi_major, self.semi_minor)


def domain_axes(domain: Domain | None) -> DomainAxes | None:
    """The drawable semi-axes of a ship's domain, or None."""
    if domain is None:
        return None
    return DomainAxes(domain.shape.value, *domain.axes)


def own_domain(record: SimulationRecord) -> DomainAxes | None:
    """Own ship's domain in the record (None when it has none)."""
    return domain_axes(record.own_domain)


def target_domain(record: SimulationRecord, index: int) -> DomainAxes | None:
    """Domain of target ``index`` (None when the run has no domains)."""
    return domain_axes(record.targets[index].domain)


def target_distances(record: SimulationRecord) -> FloatArray:
    """Centre distance own ship - target on the fine grid, (n_targets, n) m."""
    tf = np.asarray(record.targets_fine, dtype=float)
    if tf.shape[0] == 0:
        return np.zeros((0, len(record.fine_t)))
    own = np.asarray(record.fine_x, dtype=float)
    return np.hypot(own[None, :, 0] - tf[:, :, 0], own[None, :, 1] - tf[:, :, 1])


def cpa_indices(record: SimulationRecord) -> list[int]:
    """Fine-grid index of each target's closest point of approach (min centre distance)."""
    dist = target_distances(record)
    return [int(np.nanargmin(d)) for d in dist] if dist.size else []


def contact_distance(own_psi: ArrayLike, target_psi: ArrayLike, bearing: ArrayLike,
                     own_axes: tuple[float, float], target_axes: tuple[float, float],
                     samples: int = 241) -> FloatArray:
    """Centre distance (m) at which two elliptical domains touch (module docstring).

    Args:
        own_psi, target_psi: headings, rad (broadcast together with ``bearing``).
        bearing: direction of ``p_own - p_target``, rad clockwise from north.
        own_axes, target_axes: ``(semi_major, semi_minor)``, m.
        samples: grid points of the angle ``δ`` in (-90°, 90°).
    """
    po, pt, phi = np.broadcast_arrays(np.asarray(own_psi, dtype=float),
                                      np.asarray(target_psi, dtype=float),
                                      np.asarray(bearing, dtype=float))
    delta = np.linspace(-0.5 * np.pi, 0.5 * np.pi, samples + 2)[1:-1]
    out = np.empty(po.shape)
    flat_po, flat_pt, flat_phi, flat_out = po.ravel(), pt.ravel(), phi.ravel(), out.ravel()
    chunk = 4096
    for start in range(0, flat_po.size, chunk):
        sl = slice(start, start + chunk)
        theta = flat_phi[sl, None] + delta[None, :]
        h = (_support(theta - flat_po[sl, None], own_axes)
             + _support(theta - flat_pt[sl, None], target_axes))
        flat_out[sl] = np.min(h / np.cos(delta)[None, :], axis=1)
    return out


def _support(angle: FloatArray, axes: tuple[float, float]) -> FloatArray:
    a, b = axes
    return np.sqrt((a * np.cos(angle)) ** 2 + (b * np.sin(angle)) ** 2)


@dataclass(frozen=True)
class DomainLine:
    """The separation a distance plot compares with: constant (circle) or per sample."""

    kind: str  # "circle" or "ellipse"
    t: FloatArray  # s, the fine grid
    value: FloatArray  # m, same length as ``t``
    label: str


def domain_line(record: SimulationRecord, index: int) -> DomainLine | None:
    """The domain line of target ``index`` on the fine grid (module docstring), or None."""
    pair = record.domain_pair(index)
    if pair is None:
        return None
    t = np.asarray(record.fine_t, dtype=float)
    ds = pair.safety_distance
    if pair.shape is DomainShape.CIRCLE:
        radius = pair.radius
        parts = f"{pair.own.axes[0]:g} + {pair.target.axes[0]:g} + {ds:g}"
        return DomainLine("circle", t, np.full(t.shape, radius),
                          f"safety radius R = {parts} = {radius:g} m")
    fx = np.asarray(record.fine_x, dtype=float)
    tf = np.asarray(record.targets_fine[index], dtype=float)
    bearing = np.arctan2(fx[:, 1] - tf[:, 1], fx[:, 0] - tf[:, 0])
    value = contact_distance(fx[:, 2], tf[:, 4], bearing, pair.own.axes,
                             pair.target_with_safety.axes)
    extra = f" + D_s {ds:g} m" if ds > 0 else ""
    return DomainLine("ellipse", t, value, f"contact distance of the ellipses{extra}")


COURSE_MIN_SPEED = 0.5
"""Speed over ground (m/s) below which a course over ground is not shown. Near rest
``atan2(v, u)`` turns with every small sway or reversal of surge (a ship stopping to
give way drew spikes of tens of degrees); 0.5 m/s (about 1 kn) is the default of the
scoring's ``course_min_speed`` (:mod:`vesselmpc.evaluation.scoring_config`)."""


def course(x: FloatArray, min_speed: float = COURSE_MIN_SPEED) -> FloatArray:
    """Course over ground ``chi = psi + atan2(v, u)`` (rad) of states (..., 6), NaN
    where the speed over ground ``hypot(u, v)`` is below ``min_speed`` (m/s)."""
    chi = np.asarray(x[..., 2] + np.arctan2(x[..., 4], x[..., 3]), dtype=float)
    return np.where(np.hypot(x[..., 3], x[..., 4]) >= min_speed, chi, np.nan)


def nice_scale(value: float) -> float:
    """The smallest of 1, 2, 5, 10, 20, ... that is at least ``value`` (>= 1)."""
    if value <= 1.0:
        return 1.0
    exponent = math.floor(math.log10(value))
    for mantissa in (1.0, 2.0, 5.0, 10.0):
        candidate = mantissa * 10.0**exponent
        if candidate >= value - 1e-9:
            return candidate
    return 10.0 ** (exponent + 1)


def hull_scale(extent: float, length: float, fraction: float = 0.025,
               cap: float | None = None) -> float:
    """Magnification (1, 2, 5, 10, ...) so that a hull of ``length`` (m) spans at least
    ``fraction`` of a plot ``extent`` (m); at most ``cap`` (e.g. so that a magnified hull
    never looks larger than the domain around it); 1 when the true size is visible."""
    if length <= 0.0 or extent <= 0.0:
        return 1.0
    scale = nice_scale(fraction * extent / length)
    if cap is not None and scale > cap:
        options = [c for c in (1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0) if c <= cap]
        scale = options[-1] if options else 1.0
    return scale


def step_at(record: SimulationRecord, time: float) -> int:
    """Index of the control step at or just before ``time`` (s)."""
    t = np.asarray(record.t, dtype=float)
    return int(np.clip(np.searchsorted(t, time, side="right") - 1, 0, max(len(t) - 1, 0)))


def reference_at(record: SimulationRecord, times: ArrayLike) -> FloatArray:
    """The reference pose ``[north, east, psi]`` (m, m, rad) at ``times`` (s), shape (n, 3).

    The record holds the reference at the control steps only; in between (the plant's
    fine grid) it is interpolated linearly in time, heading unwrapped, and after the
    last step extrapolated with the last step's rate. It equals ``record.x_ref`` at
    the control steps, so an error measured against it equals the record's there.
    Holding the step's value instead would compare a reference up to one sample time
    old with the current position (an error of speed x Ts that is not there).
    """
    t = np.asarray(record.t, dtype=float)
    xr = np.asarray(record.x_ref, dtype=float)
    query = np.atleast_1d(np.asarray(times, dtype=float))
    if not len(t):
        return np.full((query.size, 3), np.nan)
    cols = [xr[:, 0], xr[:, 1], np.unwrap(xr[:, 2])]
    out = np.column_stack([np.interp(query, t, c) for c in cols])
    if len(t) >= 2:
        late = query > t[-1]
        dt = t[-1] - t[-2]
        for j, c in enumerate(cols):
            out[late, j] = c[-1] + (c[-1] - c[-2]) / dt * (query[late] - t[-1])
    return out


def fine_at(record: SimulationRecord, time: float) -> int:
    """Index of the fine sample nearest to ``time`` (s)."""
    t = np.asarray(record.fine_t, dtype=float)
    return int(np.clip(np.searchsorted(t, time), 0, len(t) - 1))


def own_dimensions(record: SimulationRecord) -> tuple[float, float]:
    """Own ship ``(length, beam)``, m (32 m x 9 m, appendix A, when not recorded)."""
    length = _positive(record.own.get("length")) or 32.0
    beam = _positive(record.own.get("beam")) or 9.0
    return length, beam
