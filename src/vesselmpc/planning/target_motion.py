"""Target predictions of the planner: constant velocity, or a turn in progress.

The source predicts every target at constant velocity (7.1). A target that is turning
is then found step by step: each new report moves the straight prediction a little
further round, and the planner re-plans against a target that it always predicts to
stop turning now (docs/campaigns.md, robustness campaign, run 38).

:class:`TargetMotion` keeps the recent reports of every target and estimates its rate
of turn by a least-squares line through the reported course (unwrapped) over the last
``window`` s. Only a rate beyond the threshold counts. It lies well above what the
reports' course error makes of a straight target: a first-order Gauss-Markov error
(``[sensors.targets]``) of 3 deg and 60 s correlation time changes by about 2.7 deg
over a 30 s window, a slope of about 0.09 deg/s; the threshold is 0.35 deg/s. A target
below the threshold keeps the constant-velocity prediction exactly (the straight
targets of the Imazu and random campaigns are predicted as before). A turning target
is predicted by the constant-turn-rate model (the coordinated-turn model of target
tracking: Bar-Shalom, Li and Kirubarajan 2001, section 11.7) at its reported speed,
the turn bounded in duration (``turn_duration``) and angle (``turn_angle``), beyond
which it goes straight on: a ship's course change is a finite manoeuvre. The speed
stays the reported one (an acceleration term, tried, made run 54 of the robustness
campaign worse: docs/campaigns.md). The prediction is refreshed at every plan, so a
turn that ends brings the estimate, and the prediction, back to the straight line
within one window.

A turn seen in the reports may go on or may be about to end, and the bounded turn
over-predicts the one just as the straight line under-predicts the other (run 38 of
the robustness campaign). A turning target is therefore predicted under several
hypotheses (:meth:`TargetMotion.scenarios`): the bounded turn, and that turn cut to
the ``turn_fractions`` of its duration (for example 0 and 1/2: straight on at its
reported velocity, and a turn that ends halfway; off by default, see below; a pass
is not monotone in the turn angle, so the middle one is not covered by the two
ends), and the planner scores the worst of them
(:func:`vesselmpc.planning.cost.worst_case`): the scenario-based treatment of an
uncertain obstacle of Johansen, Perez and Cristofaro (2016, IEEE T-ITS 17(12)),
here with the hypotheses per target. Because the planner's cost is a maximum over
targets (risk) plus a sum over targets (rules), the worst over the product of every
target's hypotheses is the sum of the per-target worst cases, so ``K`` targets of
which ``n`` turn cost ``K + h n`` predicted targets (``h`` further hypotheses), not
``(h + 1)^n`` scenarios.

Off by default (``turn_fractions = []``): on the 200-run robustness campaign the set
``[0, 0.5]`` gave 2 runs in a domain against 1 with the bounded turn alone, and with
all 10 targets turning it raised the planner's p99 from 27 to 40 ms (docs/campaigns.md).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from typing import Annotated

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pydantic import Field

from vesselmpc.conventions import FloatArray, wrap_angle
from vesselmpc.validation import NonNegative, Positive, Section


@dataclass(frozen=True)
class TargetMotionSettings(Section, path="collision.planner.target_motion"):
    """The manoeuvre estimate, its bounded prediction and its hypotheses (s, deg, m/s).

    Attributes:
        window: reports used for the rate estimates, s.
        min_span: the reports must cover at least this much time, s.
        min_reports: ... and number at least this many.
        min_speed: below this speed the course is not used (no turn estimate), m/s.
        turn_rate_threshold_deg_s: smallest estimated rate of turn taken as a turn,
            deg/s (:attr:`turn_rate_threshold` in rad/s).
        turn_duration: the turn is predicted to go on for at most this long, s.
        turn_angle_deg: ... and through at most this angle, deg (:attr:`turn_angle`).
        substep: integration step of the turning prediction, s.
        turn_fractions: further hypotheses of a turning target: its bounded turn
            cut to these fractions (0: straight on from now); the planner scores the
            worst of them and the full bounded turn (empty, the default: the bounded
            turn only; ``[0, 0.5]``: straight on, and the turn ended halfway).
        in_slots: in planned mode the NMPC's target slots use the same estimate and
            bounded turn (True, the default; False: constant velocity in the slots,
            whatever the planner predicts).

    Also the scenario section ``[collision.planner.target_motion]``: defaults and
    bounds are these.
    """

    window: Positive = 30.0
    min_span: NonNegative = 15.0
    min_reports: Annotated[int, Field(ge=3)] = 4
    min_speed: Positive = 0.5
    turn_rate_threshold_deg_s: Annotated[float, Field(gt=0.0, le=10.0)] = 0.35
    turn_duration: NonNegative = 60.0
    turn_angle_deg: Annotated[float, Field(ge=0.0, le=180.0)] = 30.0
    substep: Positive = 1.0
    turn_fractions: Annotated[tuple[Annotated[float, Field(ge=0.0, lt=1.0)], ...],
                              Field(max_length=4)] = ()
    in_slots: bool = True

    @property
    def turn_rate_threshold(self) -> float:
        """Smallest estimated rate of turn taken as a turn, rad/s."""
        return math.radians(self.turn_rate_threshold_deg_s)

    @property
    def turn_angle(self) -> float:
        """Largest predicted course change of a turn, rad."""
        return math.radians(self.turn_angle_deg)


@dataclass(frozen=True)
class TargetScenarios:
    """Predicted positions of ``M >= K`` target hypotheses (m), ``position (M, T, 2)``.

    Rows ``0..K-1`` are every target's own prediction (the bounded turn, or constant
    velocity); the rows after them are further hypotheses (straight on) of turning
    targets; ``owner (M,)`` is the target each row belongs to (``owner[:K] = 0..K-1``).
    """

    position: FloatArray
    owner: NDArray[np.int64]

    @property
    def single(self) -> bool:
        """True when every target has one prediction (``M == K``)."""
        return bool(self.owner.size == 0 or self.owner.size == int(self.owner.max()) + 1)


@dataclass(frozen=True)
class Manoeuvre:
    """Estimated rate of turn of a target, rad/s (+ starboard); zero below the threshold."""

    turn_rate: float = 0.0

    @property
    def straight(self) -> bool:
        """True when the target is predicted at constant velocity."""
        return self.turn_rate == 0.0


@dataclass
class _History:
    times: deque[float] = field(default_factory=deque)
    courses: deque[float] = field(default_factory=deque)

    def clear(self) -> None:
        self.times.clear()
        self.courses.clear()


class TargetMotion:
    """Recent reports of ``n`` targets and their predictions (see the module)."""

    def __init__(self, n: int, settings: TargetMotionSettings | None = None) -> None:
        self.settings = settings or TargetMotionSettings()
        self._hist = [_History() for _ in range(n)]
        self.manoeuvres: list[Manoeuvre] = [Manoeuvre() for _ in range(n)]

    def add(self) -> None:
        """One more target, with no reports yet (its rows follow the others')."""
        self._hist.append(_History())
        self.manoeuvres.append(Manoeuvre())

    def observe(self, t: float, rows: ArrayLike) -> list[Manoeuvre]:
        """Take the reports ``[north, east, v_north, v_east, heading]`` (one per target)
        at time ``t`` (s) and return every target's estimated manoeuvre."""
        self.record(t, rows)
        self.manoeuvres = [self._estimate(h) for h in self._hist]
        return self.manoeuvres

    def estimate(self, k: int) -> Manoeuvre:
        """Target ``k``'s manoeuvre from the reports recorded so far (what
        :meth:`observe` returns for it; :attr:`manoeuvres` is not updated)."""
        return self._estimate(self._hist[k])

    def record(self, t: float, rows: ArrayLike) -> None:
        """Take the reports of time ``t`` (s) as :meth:`observe` does, without
        estimating (:meth:`estimate` then gives a target's manoeuvre on demand)."""
        s = self.settings
        for h, row in zip(self._hist, np.asarray(rows, dtype=float), strict=True):
            speed = float(math.hypot(row[2], row[3]))
            if h.times and t < h.times[-1] - 1e-9:  # time went back: start again
                h.clear()
            elif h.times and t <= h.times[-1] + 1e-9:  # the same time: the newer report
                h.times.pop()
                h.courses.pop()
            if speed < s.min_speed:  # no course: no turn estimate (too few reports)
                h.clear()
                continue
            course = math.atan2(row[3], row[2])
            if h.courses:  # unwrapped against the last report
                course = h.courses[-1] + wrap_angle(course - h.courses[-1])
            h.times.append(float(t))
            h.courses.append(course)
            while h.times[0] < t - s.window - 1e-9:
                h.times.popleft()
                h.courses.popleft()

    def _estimate(self, h: _History) -> Manoeuvre:
        s = self.settings
        if len(h.times) < s.min_reports or h.times[-1] - h.times[0] < s.min_span - 1e-9:
            return Manoeuvre()
        tt = np.asarray(h.times)
        dt = tt - tt.mean()
        den = float(dt @ dt)
        rate = float(dt @ (np.asarray(h.courses) - np.mean(h.courses))) / den
        return Manoeuvre(turn_rate=rate if abs(rate) >= s.turn_rate_threshold else 0.0)

    def predict(self, rows: ArrayLike, t_rel: ArrayLike) -> FloatArray:
        """Positions ``(K, T, 2)`` (m) of the targets at ``t_rel`` (s from now, from 0,
        increasing): constant velocity for a straight target, the bounded turn
        otherwise (the last :meth:`observe` estimates)."""
        rows = np.asarray(rows, dtype=float).reshape(-1, 5)
        t_rel = np.asarray(t_rel, dtype=float)
        pos = rows[:, None, 0:2] + rows[:, None, 2:4] * t_rel[None, :, None]
        for k, m in enumerate(self.manoeuvres):
            if not m.straight:
                pos[k] = predict_manoeuvre(rows[k], m, t_rel, self.settings)
        return pos

    def scenarios(self, rows: ArrayLike, t_rel: ArrayLike) -> TargetScenarios:
        """Every target's prediction (:meth:`predict`) and after them every turning
        target's further hypotheses, its turn cut to the ``turn_fractions`` (see
        :class:`TargetScenarios`)."""
        rows = np.asarray(rows, dtype=float).reshape(-1, 5)
        t_rel = np.asarray(t_rel, dtype=float)
        pos = [self.predict(rows, t_rel)]
        owner = list(range(rows.shape[0]))
        for k, m in enumerate(self.manoeuvres):
            if m.straight:
                continue
            for fraction in self.settings.turn_fractions:
                pos.append(predict_manoeuvre(rows[k], m, t_rel, self.settings,
                                             fraction)[None])
                owner.append(k)
        return TargetScenarios(position=np.concatenate(pos),
                               owner=np.asarray(owner, dtype=np.int64))


def _turn_time(m: Manoeuvre, s: TargetMotionSettings, fraction: float) -> float:
    """How long the predicted turn goes on, s (0 for a straight target)."""
    if m.turn_rate == 0.0:
        return 0.0
    return fraction * min(s.turn_duration, s.turn_angle / abs(m.turn_rate))


def predict_course(row: FloatArray, m: Manoeuvre, t_rel: FloatArray,
                   s: TargetMotionSettings, fraction: float = 1.0) -> FloatArray:
    """Course over ground ``(T,)`` (rad, unwrapped from the reported one) of the
    prediction of :func:`predict_manoeuvre` at ``t_rel`` s from now."""
    course0 = math.atan2(row[3], row[2])
    t = np.asarray(t_rel, dtype=float)
    return course0 + m.turn_rate * np.minimum(np.maximum(t, 0.0), _turn_time(m, s, fraction))


def predict_manoeuvre(row: FloatArray, m: Manoeuvre, t_rel: FloatArray,
                      s: TargetMotionSettings, fraction: float = 1.0) -> FloatArray:
    """Positions ``(T, 2)`` (m) of one target ``[north, east, v_north, v_east, heading]``
    turning at ``m.turn_rate`` at its reported speed within the bounds of ``s`` (times
    ``fraction`` of the bounded turn's duration), then straight on; at ``t_rel`` s from
    now."""
    end = float(t_rel[-1])
    n = max(1, math.ceil(end / s.substep - 1e-9))
    tau = np.linspace(0.0, end, n + 1)
    speed0 = float(math.hypot(row[2], row[3]))
    course0 = math.atan2(row[3], row[2])
    course = course0 + m.turn_rate * np.minimum(tau, _turn_time(m, s, fraction))
    vn, ve = speed0 * np.cos(course), speed0 * np.sin(course)
    step = np.diff(tau)
    north = np.concatenate([[0.0], np.cumsum(0.5 * (vn[1:] + vn[:-1]) * step)])
    east = np.concatenate([[0.0], np.cumsum(0.5 * (ve[1:] + ve[:-1]) * step)])
    return np.column_stack([row[0] + np.interp(t_rel, tau, north),
                            row[1] + np.interp(t_rel, tau, east)])
