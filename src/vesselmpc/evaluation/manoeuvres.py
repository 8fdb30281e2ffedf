"""Own ship's alterations of course and speed in a run, counted one by one (issue 27).

One measure for the run summary (``alterations``, ``course_alterations``,
``speed_alterations``, ``alteration_episodes``; per target ``alterations``), the
campaign tables and the report's heading plot.

Course is measured as in :mod:`vesselmpc.evaluation.alteration`: own heading against
the heading the route asks for (:func:`~vesselmpc.evaluation.alteration.heading_deviation`,
so a crab angle or a turn of the route is no alteration). Speed is own surge speed
against the route's speed (:func:`~vesselmpc.evaluation.route.route_of`).

Definitions, on the deviation resampled to 1 s:

- *held level*: a stretch of at least ``LEVEL_HOLD_S`` (30 s; speed
  ``SPEED_HOLD_S``, 60 s) over which the deviation stays within a band
  ``2 x LEVEL_BAND_DEG`` (5 deg; speed ``2 x SPEED_BAND_M_S``, 0.5 m/s) wide; its
  value is the mean over the stretch. The deviation is cut into levels greedily from
  the start. This is what another ship sees as a course (or speed) being kept.
- *excursion*: the deviation beyond ``ALTERATION_THRESHOLD_DEG`` (5 deg, the
  threshold of the first alteration; speed ``SPEED_THRESHOLD_M_S``, 0.5 m/s, 10 % of
  a 5 m/s route speed) on one side, held for ``ALTERATION_HELD_S`` (10 s) or more;
  dips back inside shorter than that do not end it (the yaw of a ship keeping its
  course). A course excursion without a held level beyond the threshold (a turn
  given up at once) stands as one level at its peak. A speed excursion counts only
  through its held levels: the speed a ship loses in a turn (about 1 m/s for up to a
  minute on the source's vessel) is not a speed alteration.
- the levels are read in order, from the route's course (deviation 0). A level
  beyond the threshold is an *alteration* when it is on the other side of the
  route's course than the level before (or the level before was within the
  threshold), or on the same side and at least ``STEP_DEG`` (10 deg; speed
  ``SPEED_STEP_M_S``, 1 m/s) further from it than the level before: a new, apparent
  change the other ship can see (rule 8(b)). A level closer to the route's course than
  the level before by more than the band's width (5 deg; 0.5 m/s) is an *easing*;
  smaller changes are the same alteration drifting. (Each level is compared with the
  one before, so a slow drift is no new alteration; a renewed turn after an easing
  is.)
  A course level that heads the ship back towards its route while it is more than
  ``OFF_ROUTE_M`` (50 m, the back-on-route distance) off it (to port of the route's
  course while to starboard of the route, or the reverse) is a *return*, never an
  alteration: regaining the route after the encounter is rule 8(d)'s business, not a
  new manoeuvre. A speed level has no return: back towards the route's speed is an
  easing.
- a change starts where the turn (or the change of speed) towards the new level began:
  from the end of the level before, back while the deviation keeps moving that way
  faster than a twenty-fifth of the band per second (0.1 deg/s; 0.01 m/s per s).
- *alterations* of the run: the course and speed alterations, a speed alteration
  starting within ``MERGE_S`` (60 s) of a course alteration counted once with it
  (course and speed together are one manoeuvre, rule 8(e)). ``course_alterations``
  and ``speed_alterations`` count each kind alone.
- *alterations of a target*: the run's alterations under way at the target's first
  label (the latest alteration before it, when no easing, return or level within the
  threshold has come since) or starting after it and before the target's CPA (0 when
  the target was never labelled).
- *episodes* (for the heading plot): an ``alteration`` episode from an alteration's
  start to the next change of level; a ``return`` episode from an easing or return to
  the next level within the threshold (back on the route's course) or the next
  alteration (consecutive easings and returns are one episode).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from vesselmpc.conventions import FloatArray, StateIndex
from vesselmpc.evaluation.alteration import (
    ALTERATION_HELD_S,
    ALTERATION_THRESHOLD_DEG,
    heading_deviation,
)
from vesselmpc.evaluation.labels import labelled
from vesselmpc.evaluation.route import cross_track, route_of

LEVEL_HOLD_S = 30.0
SPEED_HOLD_S = 60.0
LEVEL_BAND_DEG = 2.5
STEP_DEG = 10.0
SPEED_THRESHOLD_M_S = 0.5
SPEED_BAND_M_S = 0.25
SPEED_STEP_M_S = 1.0
OFF_ROUTE_M = 50.0
MERGE_S = 60.0
_GRID_S = 1.0
_POSITION = slice(StateIndex.X, StateIndex.Y + 1)


@dataclass(frozen=True)
class Level:
    """A held level of the deviation: ``start``/``end`` (s), ``value`` (rad or m/s)."""

    start: float
    end: float
    value: float


@dataclass(frozen=True)
class Change:
    """A change of level: ``kind`` is ``"alteration"``, ``"easing"``, ``"return"`` or
    ``"on_course"`` (back within the threshold); ``t`` (s) where it began, ``value``
    the new level (rad or m/s)."""

    t: float
    kind: str
    value: float


@dataclass(frozen=True)
class Thresholds:
    """The settings of one signal (rad for course, m/s for speed)."""

    threshold: float
    band: float
    step: float
    hold: float
    """s a level must last"""


COURSE = Thresholds(math.radians(ALTERATION_THRESHOLD_DEG), math.radians(LEVEL_BAND_DEG),
                    math.radians(STEP_DEG), LEVEL_HOLD_S)
SPEED = Thresholds(SPEED_THRESHOLD_M_S, SPEED_BAND_M_S, SPEED_STEP_M_S, SPEED_HOLD_S)


def excursion_mask(t: FloatArray, signal: FloatArray, threshold: float) -> FloatArray:
    """Per sample: +1 inside an excursion above ``threshold``, -1 below ``-threshold``,
    0 elsewhere (held ``ALTERATION_HELD_S``; shorter dips inside do not end one)."""
    dt = float(np.median(np.diff(t))) if t.size > 1 else 1.0
    n_held = max(1, round(ALTERATION_HELD_S / max(dt, 1e-9)))
    out = np.zeros(t.size)
    for side in (1.0, -1.0):
        out[_held_runs(side * signal > threshold, n_held)] = side
    return out


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """``[start, stop)`` index pairs of the True runs of ``mask``."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
    return [(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def _held_runs(mask: np.ndarray, n: int) -> np.ndarray:
    """``mask`` with its gaps shorter than ``n`` samples between two runs filled, then
    its runs shorter than ``n`` dropped (a run reaching the end of the record stays)."""
    out = mask.copy()
    for a, b in _runs(~out):
        if a > 0 and b < out.size and b - a < n:
            out[a:b] = True
    for a, b in _runs(out):
        if b - a < n and b < out.size:
            out[a:b] = False
    return out


def held_levels(t: FloatArray, signal: FloatArray, band: float,
                hold: float = LEVEL_HOLD_S) -> list[Level]:
    """The held levels of ``signal`` on the 1 s grid ``t`` (see the module docstring)."""
    out: list[Level] = []
    n = t.size
    i = 0
    while i < n:
        lo = hi = signal[i]
        j = i
        while j + 1 < n:
            nxt = signal[j + 1]
            if max(hi, nxt) - min(lo, nxt) > 2.0 * band:
                break
            lo, hi = min(lo, nxt), max(hi, nxt)
            j += 1
        if t[j] - t[i] >= hold:
            out.append(Level(float(t[i]), float(t[j]), float(np.mean(signal[i:j + 1]))))
            i = j + 1
        else:
            i += 1
    return out


def _with_excursion_peaks(t: FloatArray, signal: FloatArray, levels: list[Level],
                          threshold: float) -> list[Level]:
    """``levels`` plus one level at the peak of every excursion that holds none beyond
    the threshold."""
    mask = excursion_mask(t, signal, threshold)
    extra = []
    runs = [(side, a, b) for side in (1.0, -1.0) for a, b in _runs(mask == side)]
    for side, a, b in runs:
        inside = [lv for lv in levels if lv.start <= t[b - 1] and lv.end >= t[a]
                  and side * lv.value > threshold]
        if not inside:
            k = a + int(np.argmax(side * signal[a:b]))
            extra.append(Level(float(t[a]), float(t[b - 1]), float(signal[k])))
    return sorted([*levels, *extra], key=lambda lv: lv.start)


def _turn_start(t: FloatArray, signal: FloatArray, at: float, side: float,
                not_before: float, rate: float) -> float:
    """Where the change of ``signal`` towards ``side`` that is under way at ``at`` (s)
    began: back while the signal keeps moving that way faster than ``rate`` (per s),
    not before ``not_before`` (s)."""
    k = min(int(np.searchsorted(t, at)), t.size - 1)
    while (k > 0 and t[k - 1] >= not_before
           and side * (signal[k] - signal[k - 1]) > rate * (t[k] - t[k - 1])):
        k -= 1
    return float(t[k])


def level_changes(levels: list[Level], limits: Thresholds, t: FloatArray, signal: FloatArray,
                  towards: list[bool] | None = None) -> list[Change]:
    """The changes of level in order (see the module docstring), on the 1 s grid ``t``
    of ``signal``; ``towards[i]``: the level ``i`` heads back towards the route from
    off it (course only)."""
    out: list[Change] = []
    prev_start = levels[0].start if levels else 0.0
    prev_value, prev_end = 0.0, levels[0].start if levels else 0.0
    for i, lv in enumerate(levels):
        v, p = lv.value, prev_value
        start = _turn_start(t, signal, prev_end, float(np.sign(v - p)), prev_start,
                            limits.band / 25.0)
        prev_value, prev_end, prev_start = v, lv.end, lv.start
        if abs(v) <= limits.threshold:
            if abs(p) > limits.threshold:
                out.append(Change(start, "on_course", v))
            continue
        new_side = abs(p) <= limits.threshold or np.sign(v) != np.sign(p)
        if new_side or abs(v) >= abs(p) + limits.step:
            kind = "return" if towards is not None and towards[i] else "alteration"
            out.append(Change(start, kind, v))
        elif abs(v) <= abs(p) - 2.0 * limits.band:
            out.append(Change(start, "easing", v))
    return out


def _resampled(record: Any, signal: FloatArray) -> tuple[FloatArray, FloatArray]:
    ft = np.asarray(record.fine_t, dtype=float)
    grid = np.arange(ft[0], ft[-1] + 1e-9, _GRID_S)
    return grid, np.asarray(np.interp(grid, ft, signal))


def course_changes(record: Any) -> list[Change]:
    """The course changes of a run (heading deviation, rad)."""
    grid, dev = _resampled(record, heading_deviation(record))
    levels = _with_excursion_peaks(grid, dev, held_levels(grid, dev, COURSE.band, COURSE.hold),
                                   COURSE.threshold)
    ft = np.asarray(record.fine_t, dtype=float)
    off = np.interp(grid, ft, cross_track(record, np.asarray(record.fine_x)[:, _POSITION]))
    towards = [bool(np.sign(lv.value) * off[min(int(np.searchsorted(grid, lv.start)),
                                                 grid.size - 1)] < -OFF_ROUTE_M)
               for lv in levels]
    return level_changes(levels, COURSE, grid, dev, towards)


def speed_changes(record: Any) -> list[Change]:
    """The speed changes of a run (surge speed minus the route's speed, m/s)."""
    surge = np.asarray(record.fine_x, dtype=float)[:, StateIndex.U]
    grid, du = _resampled(record, surge - route_of(record)[1])
    return level_changes(held_levels(grid, du, SPEED.band, SPEED.hold), SPEED, grid, du)


def merged_alterations(course: list[Change], speed: list[Change]) -> list[float]:
    """Start times (s) of the run's alterations: course and speed, a speed alteration
    within ``MERGE_S`` of a course alteration counted with it."""
    times = [c.t for c in course if c.kind == "alteration"]
    for c in speed:
        if c.kind == "alteration" and all(abs(c.t - t) > MERGE_S for t in times):
            times.append(c.t)
    return sorted(times)


def episodes(changes: list[Change], end: float) -> list[dict[str, Any]]:
    """Alteration and return episodes of the course changes (until ``end``, s): each
    ``{"kind", "start_s", "end_s", "side", "size_deg"}``."""
    out: list[dict[str, Any]] = []
    for k, c in enumerate(changes):
        stop = changes[k + 1].t if k + 1 < len(changes) else end
        side = "starboard" if c.value > 0 else "port"
        if c.kind == "alteration":
            out.append({"kind": "alteration", "start_s": c.t, "end_s": stop, "side": side,
                        "size_deg": math.degrees(abs(c.value))})
        elif c.kind in ("easing", "return"):
            if k > 0 and changes[k - 1].kind in ("easing", "return"):
                out[-1]["end_s"] = stop
            else:
                out.append({"kind": "return", "start_s": c.t, "end_s": stop, "side": side,
                            "size_deg": math.degrees(abs(c.value))})
    return out


def target_alterations(record: Any, target_id: str, t_cpa: float,
                       course: list[Change], starts: list[float]) -> int:
    """Alterations of one target (see the module docstring)."""
    ivs = labelled(record, target_id)
    if not ivs:
        return 0
    t_label = ivs[0][0]
    count = sum(t_label <= t <= t_cpa for t in starts)
    before = [t for t in starts if t < t_label]
    if before:
        since = [c for c in course if before[-1] < c.t <= t_label and c.kind != "alteration"]
        count += not since
    return int(count)


def alteration_metrics(record: Any, cpa_times: dict[str, float],
                       course: list[Change]) -> dict[str, Any]:
    """``alterations``, ``course_alterations``, ``speed_alterations``,
    ``alteration_episodes`` of the run and ``target_alterations`` (``{id: count}``);
    ``cpa_times``: each target's CPA time (s); ``course``: :func:`course_changes`."""
    speed = speed_changes(record)
    starts = merged_alterations(course, speed)
    end = float(np.asarray(record.fine_t)[-1])
    return {
        "alterations": len(starts),
        "course_alterations": sum(c.kind == "alteration" for c in course),
        "speed_alterations": sum(c.kind == "alteration" for c in speed),
        "alteration_episodes": episodes(course, end),
        "target_alterations": {tid: target_alterations(record, tid, t_cpa, course, starts)
                               for tid, t_cpa in cpa_times.items()},
    }
