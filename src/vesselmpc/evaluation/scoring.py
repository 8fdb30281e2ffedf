"""Scoring of one run: safety on the fine grid, COLREGs compliance per target, tracking.

Per target (:func:`score_encounter`, on two :class:`~vesselmpc.evaluation.tracks.Track`):

- collision: the hulls, ellipses of half length and half beam, overlap at some
  fine-grid sample; domain violation: the ship domains overlap as the NMPC reads them
  (circle: centre distance below ``R = R_own + R_target + D_s``; ellipse: own domain
  ellipse and the target's enlarged by D_s overlap, the exact test of
  one test for all: :class:`vesselmpc.colav.domains.DomainPair`);
- minimum distance and its time (the CPA on the fine grid);
- entry: the first sample before the CPA with a risk of collision (DCPA, TCPA and
  range thresholds of :class:`ScoringConfig`);
- the situation: the run's label of the target (``label``: the first non-safe label
  of ``record.situation_history``, the one label the summary, the plots and the
  report show, :mod:`vesselmpc.evaluation.labels`); for tracks that carry none (a
  hand-built pair, a run without collision avoidance, a target the run never
  labelled) the situation at the entry is classified from the angles with
  :func:`vesselmpc.colav.classify_geometry`, the same classifier
  (:mod:`vesselmpc.evaluation.encounter_features`);
- the scores of :mod:`vesselmpc.evaluation.rules` that apply to that situation:
  head-on: range, 14, 16; overtaking: range, 13, 16; crossing give-way: range, 15,
  16; overtaken and crossing stand-on: range, 17; no risk: range only. Scores that
  do not apply are NaN.

Per run (:func:`score_record`): the per-target scores plus cross-track deviation
and time lost against the reference, and control effort.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from vesselmpc.colav.colregs import Situation
from vesselmpc.colav.domains import Domain, DomainPair
from vesselmpc.conventions import FloatArray
from vesselmpc.errors import DimensionError
from vesselmpc.evaluation import rules
from vesselmpc.evaluation.crossing import crossed_ahead_within
from vesselmpc.evaluation.encounter_features import (
    Manoeuvre,
    PairGeometry,
    bearing_and_aspect,
    classify_at,
    domain_overlap,
    entry_index,
    excursion_start,
    hull_contact,
    manoeuvre_between,
    passing_side_at,
    risk_entry,
    same_grid,
)
from vesselmpc.evaluation.labels import run_label
from vesselmpc.evaluation.scoring_config import ScoringConfig
from vesselmpc.evaluation.tracks import Track

__all__ = [  # the features are read from here too
    "PENALTIES", "RULES", "EncounterScore", "Manoeuvre", "PairGeometry", "RunScore",
    "bearing_and_aspect", "classify_at", "control_effort", "domain_overlap", "entry_index",
    "excursion_start", "hull_contact", "manoeuvre_between", "passing_side_at",
    "record_geometries", "risk_entry", "run_metrics", "score_encounter", "score_record",
    "score_trajectories", "tracking_deviation",
]
NAN = math.nan

RULES = ("range", "rule13", "rule14", "rule15", "rule16", "rule17")
"""Score names, in the order of the result columns."""


@dataclass
class EncounterScore:
    """Everything scored for one target (SI units, rad; NaN where not applicable)."""

    target_id: str
    min_distance: float
    time_cpa: float
    collision_time: float  # s, the first hull contact (NaN: none)
    violation_duration: float  # s with the domains overlapping (0: none)
    entered: bool = False
    entry_time: float = NAN
    # s: a stand-on target's release, from which rule 17(a)(ii)/(b) lets own ship act
    action_time: float = NAN
    situation: str = Situation.SAFE.value
    passing_side: str = "none"
    scores: dict[str, float] = field(default_factory=lambda: {r: NAN for r in RULES})
    penalties: dict[str, float] = field(default_factory=dict)
    manoeuvre: Manoeuvre = field(default_factory=Manoeuvre)

    @property
    def collision(self) -> bool:
        """The hulls touched at some sample."""
        return not math.isnan(self.collision_time)

    @property
    def domain_violation(self) -> bool:
        """The domains overlapped at some sample."""
        return self.violation_duration > 0.0

    def row(self) -> dict[str, Any]:
        """Flat mapping for the results table (angles in deg, fields ``*_deg``)."""
        out: dict[str, Any] = {
            "target_id": self.target_id, "min_distance_m": self.min_distance,
            "time_cpa_s": self.time_cpa, "collision": self.collision,
            "collision_time_s": self.collision_time, "domain_violation": self.domain_violation,
            "violation_duration_s": self.violation_duration, "entered": self.entered,
            "entry_time_s": self.entry_time, "situation": self.situation,
            "passing_side": self.passing_side,
            "course_change_starboard_deg": math.degrees(self.manoeuvre.starboard),
            "course_change_port_deg": math.degrees(self.manoeuvre.port),
            "speed_increase": self.manoeuvre.speed_increase,
            "speed_reduction": self.manoeuvre.speed_reduction,
        }
        out.update({f"score_{k}": v for k, v in self.scores.items()})
        for name in PENALTIES:
            out[f"p_{name}"] = self.penalties.get(name, NAN)
        return out


PENALTIES = ("delay", "non_apparent", "non_starboard", "starboard_passing", "ahead",
             "stand_on_course", "stand_on_speed", "port_turn")


def score_encounter(own: Track, target: Track, geometry: PairGeometry | None = None,
                    config: ScoringConfig | None = None, target_id: str = "target",
                    baseline: int | None = None,
                    give_way_spans: list[tuple[float, float]] | None = None,
                    label: str | None = None) -> EncounterScore:
    """Score own ship's behaviour towards one target (see the module docstring).

    ``label``: the run's situation label of this target (a
    :class:`~vesselmpc.colav.colregs.Situation` value), the situation scored when
    there is a risk entry; None: classified from the angles at the entry.

    ``baseline``: a sample at which own ship was on its route before any encounter
    (the earliest entry over all targets of the run); when a manoeuvre is already
    under way at this target's entry (see :func:`excursion_start`) the situation is
    classified on own heading and course at its start, and a give-way manoeuvre is
    measured from there. None: from the entry.

    ``give_way_spans``: ``(start, CPA)`` times (s) in which own ship manoeuvres
    lawfully for OTHER targets: from the entry of one to which she is the give-way
    vessel (head-on, crossing give-way, overtaking), and from the release of another
    stand-on target, where rule 17(a)(ii)/(b) lets her act (:func:`score_trajectories`).
    Rule 17(a)(i) binds "where one of two vessels is to keep out of the way"; when own
    ship must at the same time keep out of the way of a third vessel (rules 13-16), or
    may act for one that does not keep out of hers, the course and speed changes of
    that manoeuvre are not a stand-on breach towards this one. So for a stand-on
    target whose pre-action window overlaps such spans the course and speed are
    judged only up to the first of them (what own ship changed before it had a
    lawful reason still counts); the safety and the port-turn (17(c)) terms stay.
    """
    cfg = config or ScoringConfig()
    geo = geometry or PairGeometry()
    same_grid(own, target)
    rng = np.hypot(target.north - own.north, target.east - own.east)
    i_cpa = int(np.argmin(rng))
    r_cpa = float(rng[i_cpa])
    contact = hull_contact(own, target, geo, cfg.hull_margin)
    violation = domain_overlap(own, target, geo)
    dt = own.dt
    out = EncounterScore(
        target_id=target_id, min_distance=r_cpa, time_cpa=float(own.t[i_cpa]),
        collision_time=float(own.t[np.argmax(contact)]) if contact.any() else NAN,
        violation_duration=float(np.sum(dt[violation])),
        passing_side=passing_side_at(own, target, i_cpa))
    s_range = rules.range_score(r_cpa, cfg)
    out.scores["range"] = s_range
    i_entry = entry_index(own, target, i_cpa, cfg)
    if i_entry is None:
        return out
    # a manoeuvre for another target under way at the entry: the situation is
    # classified on own course before it, and a give-way manoeuvre measured from it
    under_way = i_entry if baseline is None else excursion_start(
        own, min(baseline, i_entry), i_entry, cfg)
    situation = (classify_at(own, target, i_entry, cfg, under_way) if label is None
                 else Situation(label))
    out.entered, out.entry_time, out.situation = True, float(own.t[i_entry]), situation.value
    start = under_way if situation.give_way else i_entry
    m = manoeuvre_between(own, start, i_cpa, cfg)
    out.manoeuvre = m
    if situation.give_way:
        _score_give_way(out, own, target, rng, i_entry, i_cpa, m, situation, s_range, cfg)
    else:
        _score_stand_on(out, own, rng, i_entry, i_cpa, situation, s_range, cfg,
                        give_way_spans or [])
    return out


def _score_give_way(out: EncounterScore, own: Track, target: Track, rng: FloatArray,
                    i_entry: int, i_cpa: int, m: Manoeuvre, situation: Situation,
                    s_range: float, cfg: ScoringConfig) -> None:
    r_man = None if m.onset is None else float(rng[m.onset])
    p_delay = rules.delay_penalty(float(rng[i_entry]), r_man, float(rng[i_cpa]))
    speed0 = float(own.speed[i_entry])
    reduction = m.speed_reduction / speed0 if speed0 > 0 else 0.0
    largest = max(m.starboard, m.port)
    p_na = rules.non_apparent_penalty(largest, reduction, cfg)
    s16 = rules.rule16_score(s_range, p_delay, p_na)
    out.scores["rule16"] = s16
    out.penalties.update(delay=p_delay, non_apparent=p_na)
    if situation is Situation.HEAD_ON:
        p_nsb = rules.non_starboard_penalty(m.dominant, m.initial_port, cfg)
        beta, alpha = bearing_and_aspect(own, target, i_cpa)
        p_sts = 1.0 - rules.port_to_port_score(beta, alpha)
        p_na_chi = rules.non_apparent_course_penalty(largest, cfg)
        out.scores["rule14"] = rules.rule14_score(p_nsb, p_delay, p_sts, p_na_chi, cfg)
        out.penalties.update(non_starboard=p_nsb, starboard_passing=p_sts)
    elif situation is Situation.OVERTAKING:
        ahead = float(_crossed_ahead(own, target, i_entry, cfg.ahead13_distance))
        out.scores["rule13"] = rules.rule13_score(s16, ahead, cfg)
        out.penalties["ahead"] = ahead
    else:
        ahead = float(_crossed_ahead(own, target, i_entry, cfg.ahead15_distance))
        out.scores["rule15"] = rules.rule15_score(s16, ahead, cfg)
        out.penalties["ahead"] = ahead


def _crossed_ahead(own: Track, target: Track, start: int, max_distance: float) -> bool:
    """Own ship crossed the target's heading line at most ``max_distance`` (m) ahead of
    it from sample ``start`` on (:mod:`vesselmpc.evaluation.crossing`)."""
    return crossed_ahead_within(np.stack([own.north, own.east], axis=-1),
                                np.stack([target.north, target.east], axis=-1),
                                target.heading, start, max_distance)


def _score_stand_on(out: EncounterScore, own: Track, rng: FloatArray, i_entry: int,
                    i_cpa: int, situation: Situation, s_range: float,
                    cfg: ScoringConfig, give_way_spans: list[tuple[float, float]]) -> None:
    window = rng[i_entry:i_cpa + 1]
    close = np.flatnonzero(window < cfg.stand_on_action_range)
    i_release = i_entry + int(close[0]) if close.size else i_cpa
    t_a, t_b = float(own.t[i_entry]), float(own.t[i_release])
    out.action_time = t_b
    # the course and speed are kept (rule 17(a)(i)) until own ship may act for this
    # target, or earlier for another (a lawful span overlapping the window)
    lawful = [a for a, b in give_way_spans if a <= t_b and b >= t_a]
    i_keep = i_release if not lawful else min(i_release, max(i_entry, int(
        np.searchsorted(own.t, min(lawful), side="right")) - 1))
    early = manoeuvre_between(own, i_entry, i_keep, cfg)
    p_course = rules.stand_on_course_penalty(max(early.starboard, early.port), cfg)
    p_speed = rules.stand_on_speed_penalty(max(early.speed_increase, early.speed_reduction),
                                           cfg)
    whole = out.manoeuvre
    port_turn = (situation is Situation.CROSSING_STAND_ON and whole.dominant < 0.0
                 and whole.port > cfg.port_turn_rad)
    p_port = 1.0 if port_turn else 0.0
    out.scores["rule17"] = rules.rule17_score(s_range, p_course, p_speed, p_port, cfg)
    out.penalties.update(stand_on_course=p_course, stand_on_speed=p_speed, port_turn=p_port)


# -- tracking and effort ---------------------------------------------------------------
def tracking_deviation(x: ArrayLike, x_ref: ArrayLike) -> dict[str, float]:
    """Cross-track deviation (m, max and RMS) and time lost (s) against the reference.

    ``x`` and ``x_ref`` are ``(K, 6)`` states on the control grid. The error is split
    along and across the reference heading; time lost is the along-track lag at the
    end divided by the reference speed (positive: behind the reference).
    """
    xs, xr = np.asarray(x, dtype=float), np.asarray(x_ref, dtype=float)
    if xs.shape != xr.shape or xs.ndim != 2 or xs.shape[1] < 5:
        raise DimensionError("x_ref", f"expected matching (K, 6) arrays, got {xs.shape} "
                             f"and {xr.shape}")
    dn, de = xs[:, 0] - xr[:, 0], xs[:, 1] - xr[:, 1]
    c, s = np.cos(xr[:, 2]), np.sin(xr[:, 2])
    lateral = -s * dn + c * de
    along = c * dn + s * de
    speed = float(np.hypot(xr[-1, 3], xr[-1, 4]))
    return {"cross_track_max_m": float(np.max(np.abs(lateral))),
            "cross_track_rms_m": float(np.sqrt(np.mean(lateral ** 2))),
            "time_lost_s": float(-along[-1] / speed) if speed > 0 else NAN}


def control_effort(tau: ArrayLike, limits: dict[str, float]) -> dict[str, float]:
    """Normalised RMS inputs: surge force about its median over the span of its bounds,
    yaw moment over its largest bound (dimensionless, 0..1); ``tau`` is ``(n, 2)``."""
    u = np.asarray(tau, dtype=float)
    if u.ndim != 2 or u.shape[1] != 2:
        raise DimensionError("tau", f"expected shape (n, 2), got {u.shape}")
    span_u = float(limits["tau_u_max"] - limits["tau_u_min"])
    max_r = float(max(abs(limits["tau_r_min"]), abs(limits["tau_r_max"])))
    surge = np.sqrt(np.mean((u[:, 0] - np.median(u[:, 0])) ** 2)) / span_u
    yaw = np.sqrt(np.mean(u[:, 1] ** 2)) / max_r
    return {"effort_surge": float(surge), "effort_yaw": float(yaw)}


# -- a whole run ----------------------------------------------------------------------
@dataclass
class RunScore:
    """Per-target scores and run-level figures of one simulation."""

    targets: list[EncounterScore]
    metrics: dict[str, Any]

    def as_dict(self) -> dict[str, Any]:
        return {"metrics": dict(self.metrics),
                "targets": [{**asdict(t), "collision": t.collision,
                             "domain_violation": t.domain_violation} for t in self.targets]}


def run_metrics(targets: list[EncounterScore]) -> dict[str, Any]:
    """Run-level safety figures and the mean of each score over the targets it applies to."""
    out: dict[str, Any] = {
        "collision": any(t.collision for t in targets),
        "domain_violation": any(t.domain_violation for t in targets),
        "min_distance_m": min((t.min_distance for t in targets), default=NAN),
    }
    times = [t.collision_time for t in targets if t.collision]
    out["collision_time_s"] = min(times) if times else NAN
    for name in RULES:
        values = [t.scores[name] for t in targets if not math.isnan(t.scores[name])]
        out[f"score_{name}"] = float(np.mean(values)) if values else NAN
    return out


def score_trajectories(t: ArrayLike, own_states: ArrayLike, targets: ArrayLike,
                       geometries: list[PairGeometry], config: ScoringConfig | None = None,
                       target_ids: list[str] | None = None,
                       labels: list[str | None] | None = None) -> list[EncounterScore]:
    """Score plain arrays: own states ``(n, 6)``, targets ``(m, n, 5)`` (recording layout);
    ``labels``: the run's label per target (None: classified, see the module docstring)."""
    own = Track.from_states(t, own_states)
    tk = np.asarray(targets, dtype=float).reshape(-1, own.size, 5)
    if len(geometries) != tk.shape[0]:
        raise DimensionError("geometries", f"expected {tk.shape[0]}, got {len(geometries)}")
    ids = target_ids or [f"T{i + 1}" for i in range(tk.shape[0])]
    given: list[str | None] = list(labels) if labels is not None else [None] * len(ids)
    if len(given) != tk.shape[0]:
        raise DimensionError("labels", f"expected {tk.shape[0]}, got {len(given)}")
    cfg = config or ScoringConfig()
    tracks = [Track.from_kinematics(t, tk[i]) for i in range(tk.shape[0])]
    entries = [e for e in (risk_entry(own, tr, cfg) for tr in tracks) if e is not None]
    baseline = min(entries) if entries else None
    scores = [score_encounter(own, tracks[i], geometries[i], cfg, ids[i], baseline,
                              label=given[i]) for i in range(tk.shape[0])]
    # own ship manoeuvres lawfully for a target from the entry of a give-way one, and
    # from the release of a stand-on one (rule 17(a)(ii)/(b)), to its CPA
    lawful = {i: ((sc.entry_time if Situation(sc.situation).give_way else sc.action_time),
                  sc.time_cpa) for i, sc in enumerate(scores) if sc.entered}
    for i, sc in enumerate(scores):  # stand-on while acting for another: see there
        others = [span for j, span in lawful.items() if j != i]
        if sc.entered and not Situation(sc.situation).give_way and others:
            scores[i] = score_encounter(own, tracks[i], geometries[i], cfg, ids[i], baseline,
                                        others, given[i])
    return scores


def record_geometries(record: Any, config: ScoringConfig | None = None) -> list[PairGeometry]:
    """Hull and domain sizes of each target of a :class:`SimulationRecord`.

    A run without domains (no collision avoidance) is scored against circles that
    touch at ``R = config.range_minimum`` (no safety distance).
    """
    cfg = config or ScoringConfig()
    out = []
    for i, tg in enumerate(record.targets):
        hull = {"own_length": float(record.own["length"]), "own_beam": float(record.own["beam"]),
                "target_length": float(tg.length), "target_beam": float(tg.beam)}
        pair = record.domain_pair(i)
        if pair is None:
            half = Domain.circle(cfg.range_minimum / 2.0)
            pair = DomainPair(half, half, 0.0)
        out.append(PairGeometry(**hull, domains=pair))
    return out


def score_record(record: Any, config: ScoringConfig | None = None) -> RunScore:
    """Score a :class:`~vesselmpc.sim.recording.SimulationRecord`."""
    cfg = config or ScoringConfig()
    history = getattr(record, "situation_history", None) or {}
    targets = score_trajectories(record.fine_t, record.fine_x, record.targets_fine,
                                 record_geometries(record, cfg), cfg,
                                 [tg.id for tg in record.targets],
                                 [run_label(history.get(tg.id, [])) for tg in record.targets])
    metrics = run_metrics(targets)
    metrics.update(tracking_deviation(record.x, record.x_ref))
    metrics.update(control_effort(record.fine_tau, record.limits))
    metrics["fallbacks"] = int(np.sum(record.fallback))
    metrics["max_solve_time_ms"] = float(np.max(record.solve_time) * 1e3)
    return RunScore(targets=targets, metrics=metrics)
