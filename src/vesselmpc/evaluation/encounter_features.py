"""The features of one encounter on the fine grid, which the COLREGs scores judge.

- the hulls and domains of own ship and a target (:class:`PairGeometry`) and where
  they overlap (:func:`hull_contact`, :func:`domain_overlap`);
- the risk entry (:func:`entry_index`, :func:`risk_entry`): the first sample before
  the CPA with a risk of collision (DCPA, TCPA and range thresholds of
  :class:`~vesselmpc.evaluation.scoring_config.ScoringConfig`);
- the situation from the angles (:func:`classify_at`, with
  :func:`vesselmpc.colav.classify_geometry`, the classifier the NMPC and the planner
  use), for tracks that carry no recorded label;
- own ship's course and speed changes (:func:`manoeuvre_between`) and the start of a
  course excursion under way (:func:`excursion_start`);
- bearing, aspect and passing side (:func:`bearing_and_aspect`, :func:`passing_side_at`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vesselmpc.colav.colregs import Situation, classify_geometry
from vesselmpc.colav.cpa import closest_approach
from vesselmpc.colav.domains import Domain, DomainPair
from vesselmpc.conventions import BoolArray, FloatArray, wrap_angle
from vesselmpc.errors import ConfigError, DimensionError
from vesselmpc.evaluation.scoring_config import ScoringConfig
from vesselmpc.evaluation.tracks import Track


def _table_7_1() -> DomainPair:
    return DomainPair(Domain.circle(40.0), Domain.circle(40.0), 20.0)


@dataclass(frozen=True)
class PairGeometry:
    """Hull sizes (m) of own ship and one target, and their domains as the NMPC reads
    them (default: Table 7.1, circles of 40 m and D_s = 20 m, R = 100 m).

    The hulls are ellipses of half length and half beam.
    """

    own_length: float = 32.0
    own_beam: float = 9.0
    target_length: float = 32.0
    target_beam: float = 9.0
    domains: DomainPair = field(default_factory=_table_7_1)

    def __post_init__(self) -> None:
        for name in ("own_length", "own_beam", "target_length", "target_beam"):
            value = getattr(self, name)
            if not math.isfinite(value) or value <= 0.0:
                raise ConfigError(f"geometry.{name}", f"must be positive, got {value!r}")

    def hulls(self, margin: float = 0.0) -> DomainPair:
        """The hull ellipses grown by ``margin`` (m), as a pair with no safety distance."""
        return DomainPair(_hull(self.own_length, self.own_beam, margin),
                          _hull(self.target_length, self.target_beam, margin))


def _hull(length: float, beam: float, margin: float) -> Domain:
    return Domain.ellipse(0.5 * length + margin, 0.5 * beam + margin)


@dataclass
class Manoeuvre:
    """Own ship's course/speed changes between the entry and the CPA (rad, m/s)."""

    onset: int | None = None
    starboard: float = 0.0
    port: float = 0.0
    dominant: float = 0.0
    initial_port: bool = False
    speed_increase: float = 0.0
    speed_reduction: float = 0.0


# -- geometry on the fine grid ---------------------------------------------------------
def same_grid(own: Track, target: Track) -> None:
    if own.size != target.size or not np.allclose(own.t, target.t):
        raise DimensionError("target.t", "own and target tracks must share the time grid")


def _poses(track: Track) -> FloatArray:
    return np.stack([track.north, track.east, track.heading], axis=-1)


def hull_contact(own: Track, target: Track, geometry: PairGeometry,
                 margin: float = 0.0) -> BoolArray:
    """Samples where the hulls (ellipses of half length/beam, + margin) overlap."""
    same_grid(own, target)
    return geometry.hulls(margin).violated(_poses(own), _poses(target))


def domain_overlap(own: Track, target: Track, geometry: PairGeometry) -> BoolArray:
    """Samples where the ship domains overlap (see the module docstring)."""
    same_grid(own, target)
    return geometry.domains.violated(_poses(own), _poses(target))


# -- encounter features ----------------------------------------------------------------
def entry_index(own: Track, target: Track, cpa_index: int, cfg: ScoringConfig) -> int | None:
    """First sample at or before the CPA with a risk of collision (None: never)."""
    p_o = np.stack([own.north, own.east], axis=-1)
    p_t = np.stack([target.north, target.east], axis=-1)
    v_o = np.stack([own.v_north, own.v_east], axis=-1)
    v_t = np.stack([target.v_north, target.v_east], axis=-1)
    cpa = closest_approach(p_o[:cpa_index + 1], v_o[:cpa_index + 1], p_t[:cpa_index + 1],
                           v_t[:cpa_index + 1])
    risk = ((cpa.dcpa < cfg.entry_dcpa) & (cpa.tcpa > 0.0) & (cpa.tcpa < cfg.entry_tcpa)
            & (cpa.range < cfg.entry_range))
    hits = np.flatnonzero(risk)
    return int(hits[0]) if hits.size else None


def bearing_and_aspect(own: Track, target: Track, i: int) -> tuple[float, float]:
    """Relative bearing of the target from own bow and aspect of own ship from the
    target's bow at sample ``i`` (rad, positive to starboard)."""
    dn, de = target.north[i] - own.north[i], target.east[i] - own.east[i]
    true_bearing = math.atan2(de, dn)
    beta = wrap_angle(true_bearing - float(own.heading[i]))
    alpha = wrap_angle(true_bearing + math.pi - float(target.heading[i]))
    return beta, alpha


def classify_at(own: Track, target: Track, i: int, cfg: ScoringConfig,
                reference: int | None = None) -> Situation:
    """The COLREGs situation at sample ``i`` from the angles (risk assumed).

    ``reference``: the sample whose own heading and course stand for own ship's
    (the start of a manoeuvre already under way at ``i``: the situation is that of
    the ships on their courses, not of own ship's alteration for another vessel).
    """
    k = i if reference is None else reference
    beta, alpha = bearing_and_aspect(own, target, i)
    beta = wrap_angle(beta + float(own.heading[i]) - float(own.heading[k]))
    dcourse = wrap_angle(float(target.course[i]) - float(own.course[k]))
    return classify_geometry(beta, alpha, dcourse, cfg.colregs())


def manoeuvre_between(own: Track, start: int, stop: int, cfg: ScoringConfig) -> Manoeuvre:
    """Course and speed changes of own ship from sample ``start`` to ``stop`` (inclusive)."""
    stop = max(stop, start)
    chi = own.course_over_ground(cfg.course_min_speed)[start:stop + 1]
    speed = own.speed[start:stop + 1]
    dchi = wrap_angle(chi - chi[0])
    dspeed = speed - speed[0]
    md_chi, md_u = cfg.course_change_detectable_rad, cfg.speed_change_detectable
    moved = np.flatnonzero((np.abs(dchi) > md_chi) | (np.abs(dspeed) > md_u))
    port_hits = np.flatnonzero(dchi < -cfg.port_turn_rad)
    stbd_hits = np.flatnonzero(dchi > md_chi)
    initial_port = bool(port_hits.size and (not stbd_hits.size or port_hits[0] < stbd_hits[0]))
    dominant = float(dchi[int(np.argmax(np.abs(dchi)))])
    return Manoeuvre(onset=int(start + moved[0]) if moved.size else None,
                     starboard=max(0.0, float(dchi.max())), port=max(0.0, float(-dchi.min())),
                     dominant=dominant, initial_port=initial_port,
                     speed_increase=max(0.0, float(dspeed.max())),
                     speed_reduction=max(0.0, float(-dspeed.min())))


def passing_side_at(own: Track, target: Track, i: int) -> str:
    """Side of own ship on which the target is at sample ``i``."""
    beta, _ = bearing_and_aspect(own, target, i)
    if abs(beta) < 1e-9 or abs(abs(beta) - math.pi) < 1e-9:
        return "none"
    return "starboard" if beta > 0.0 else "port"


def excursion_start(own: Track, baseline: int, at: int, cfg: ScoringConfig) -> int:
    """Start of the course excursion under way at sample ``at``, measured from own
    course at ``baseline`` (``at`` itself when own ship is on that course then).

    In multi-target traffic own ship may already have altered for another target when
    this one becomes a risk; its manoeuvre for this target then started with that
    alteration, and the return towards the route is not its first alteration. The
    excursion is under way also when own ship is back on the baseline course but
    still off the baseline track by more than ``cfg.excursion_offset`` (a parallel
    track after the alteration, before the return): it started with the first
    course change after the baseline.
    """
    if baseline >= at:
        return at
    chi = own.course_over_ground(cfg.course_min_speed)[baseline:at + 1]
    dchi = np.abs(wrap_angle(chi - chi[0]))
    detectable = cfg.course_change_detectable_rad
    if dchi[-1] <= detectable:
        dn = own.north[at] - own.north[baseline]
        de = own.east[at] - own.east[baseline]
        lateral = -math.sin(chi[0]) * dn + math.cos(chi[0]) * de
        turned = np.flatnonzero(dchi > detectable)
        if abs(lateral) <= cfg.excursion_offset or not turned.size:
            return at
        j = int(turned[0])
    else:
        inside = np.flatnonzero(dchi <= detectable)
        j = int(inside[-1]) if inside.size else 0
    while j > 0 and dchi[j - 1] < dchi[j]:  # back to where the turn began
        j -= 1
    return baseline + j


def risk_entry(own: Track, target: Track, cfg: ScoringConfig) -> int | None:
    """The entry sample of a target (see :func:`entry_index`), from its own CPA."""
    same_grid(own, target)
    rng = np.hypot(target.north - own.north, target.east - own.east)
    return entry_index(own, target, int(np.argmin(rng)), cfg)
