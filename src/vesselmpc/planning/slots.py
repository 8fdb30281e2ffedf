"""Collision avoidance inside the NMPC: targets -> stage parameters, every step.

:class:`CollisionAvoidance` keeps one COLREGs tracker per target, predicts every
target with the constant-velocity model (7.1) over the horizon (in planned mode, a
target whose turn the planner's estimate detects on the planner's bounded arc:
:mod:`vesselmpc.planning.target_motion`), and writes the target slots of the stage
parameters (:class:`~vesselmpc.control.ocp.TargetField`): the
hard domain constraint is ON for every target in every situation (rule 17(b): unlike
the source, own ship never runs without collision constraints), the COLREGs side
constraint (7.15) only when own ship has to give way. Nothing is rebuilt: unused
slots are switched off by parameters.

It sits above the control layer: the controller hands it the targets of each step
(:meth:`vesselmpc.control.controller.NMPCController.step`), it writes the slots.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from vesselmpc.colav.colregs import ColregsConfig, ColregsTracker, Situation
from vesselmpc.colav.domains import Domain, DomainPair, DomainShape
from vesselmpc.colav.track import TargetTrack
from vesselmpc.control.ocp import N_TARGET_FIELDS, OcpDescription, TargetField
from vesselmpc.conventions import FloatArray, StateIndex, velocity_ned, wrap_angle
from vesselmpc.errors import ConfigError
from vesselmpc.planning.robust import RobustMargin
from vesselmpc.planning.selection import Candidate, select_slots
from vesselmpc.planning.target_motion import (
    Manoeuvre,
    TargetMotion,
    TargetMotionSettings,
    predict_course,
    predict_manoeuvre,
)

SITUATION_CODES: dict[Situation, int] = {s: i for i, s in enumerate(Situation)}
SITUATION_LABELS: list[str] = [s.value for s in Situation]
_FAR = 1e6  # m: where unused slots are parked
_POSITION = slice(StateIndex.X, StateIndex.Y + 1)


@dataclass
class AvoidanceState:
    """What the planner decided at the last step, per target (in the order given).

    ``track_side`` (+-1: head-on, overtaking), ``astern`` (1: crossing give-way) and
    ``side`` (+-1: the source's form on own heading line) switch the COLREGs rows;
    see :meth:`vesselmpc.control.problem.SymbolicOcp._side_row`.
    """

    situations: list[Situation] = field(default_factory=list)
    side: list[int] = field(default_factory=list)
    track_side: list[int] = field(default_factory=list)
    astern: list[int] = field(default_factory=list)
    slot_of: dict[str, int] = field(default_factory=dict)

    @property
    def side_active(self) -> list[bool]:
        return [a != 0 or b != 0 or c != 0
                for a, b, c in zip(self.side, self.track_side, self.astern, strict=True)]


class CollisionAvoidance:
    """Fills the target slots of the NMPC's stage parameters.

    Args:
        description: the OCP (its collision settings fix the domain type and slots).
        own_domain: own ship's domain (of the OCP's shape).
        safety_distance: D_s of (7.3), m, added to every target's domain.
        colregs: classifier thresholds and own ship's response (default:
            :class:`~vesselmpc.colav.colregs.ColregsConfig`): ``enabled`` False
            switches the COLREGs rows off (situations are still classified and
            recorded; the domain constraint stays on); ``overtaking_side``, ``form``
            and ``stand_on_action_time`` as documented there.
        screening_speed: own ship's top speed for screening targets out of the slots,
            m/s (the present speed is used when higher; see
            :mod:`vesselmpc.planning.selection`).
        robust: the per-stage inflation of every target's domain by its prediction
            uncertainty (default :class:`~vesselmpc.planning.robust.RobustMargin`;
            ``RobustMargin(enabled=False)``: the nominal domains).
        target_motion: None (the default): every target at constant velocity (7.1);
            else the planner's rate-of-turn estimate with these settings
            (:class:`~vesselmpc.planning.target_motion.TargetMotion`, one per target
            id, fed the same reports): a target whose turn is detected is predicted
            in the slots by the same bounded turn as in the planner (positions,
            velocity and heading per stage), so that both layers expect the same
            motion.
    """

    def __init__(self, description: OcpDescription, own_domain: Domain,
                 safety_distance: float = 0.0, colregs: ColregsConfig | None = None,
                 screening_speed: float = 10.0,
                 robust: RobustMargin | None = None,
                 target_motion: TargetMotionSettings | None = None) -> None:
        settings = description.collision
        if settings is None:
            raise ConfigError("collision", "the OCP has no collision constraints")
        if own_domain.shape is not settings.domain:
            raise ConfigError("own_ship.domain", f"the OCP is built for {settings.domain.value} "
                              f"domains, own ship's is a {own_domain.shape.value}")
        self.colregs = colregs or ColregsConfig()
        self.robust = robust or RobustMargin()
        self.heading_form = self.colregs.form == "heading"
        self.description = description
        self.settings = settings
        self.layout = description.layout
        self.own_domain = own_domain
        self.safety_distance = DomainPair(own_domain, own_domain, safety_distance).safety_distance
        self.tracker = ColregsTracker(self.colregs)
        self.overtaking_sign = 1 if self.colregs.overtaking_side == "starboard" else -1
        self.screening_speed = screening_speed
        self.horizon = description.horizon.duration
        self.state = AvoidanceState()
        self._tracks: list[TargetTrack] = []
        self._pairs: list[DomainPair] = []
        self._t = float("nan")
        self.target_motion = target_motion
        self._motion: dict[str, TargetMotion] = {}
        self._estimates: dict[str, Manoeuvre] = {}
        self._unused: FloatArray | None = None

    # -- per step ------------------------------------------------------------------
    def update(self, t: float, own_state: FloatArray,
               targets: Sequence[TargetTrack]) -> AvoidanceState:
        """Take the targets reported at time ``t`` (s); each must carry its domain."""
        ids = [target.id for target in targets]
        if len(set(ids)) != len(ids):
            raise ConfigError("targets", f"ids must be unique, got {ids}")
        pairs = []
        for target in targets:
            if target.domain is None:
                raise ConfigError(f"targets.{target.id}.domain",
                                  "required for collision avoidance")
            try:
                pairs.append(DomainPair(self.own_domain, target.domain, self.safety_distance))
            except ConfigError as exc:
                raise ConfigError(f"targets.{target.id}.{exc.field}", exc.problem) from None
        self._t = t
        self._tracks = list(targets)
        self._pairs = pairs
        self._observe_motion(t)
        psi = float(own_state[StateIndex.PSI])
        own_v = velocity_ned(psi, float(own_state[StateIndex.U]), float(own_state[StateIndex.V]))
        labels = self.tracker.update(t, own_state[_POSITION], own_v, psi, self._tracks)
        situations = [labels[tr.id] for tr in self._tracks]
        sides = [self._sides(sit, self._stand_on_side(tr, pair, own_state))
                 for sit, tr, pair in zip(situations, self._tracks, pairs, strict=True)]
        # the targets that can matter within the horizon, most urgent first, get slots
        candidates = [Candidate(tr.id, tr.position, tr.velocity, pair.reach)
                      for tr, pair in zip(self._tracks, pairs, strict=True)]
        speed = max(self.screening_speed, float(np.hypot(*own_v)))
        slot_of = select_slots(own_state[_POSITION], own_v, speed, candidates, self.horizon,
                               self.layout.n_target_slots, self.state.slot_of)
        self.state = AvoidanceState(situations, [a for a, _, _ in sides],
                                    [b for _, b, _ in sides], [c for _, _, c in sides],
                                    slot_of)
        return self.state

    def _observe_motion(self, t: float) -> None:
        """Feed the reports of ``t`` (s) to every target's rate-of-turn history; the
        estimate is made for the targets that get a slot (:meth:`manoeuvre`)."""
        if self.target_motion is None:
            return
        self._estimates = {}
        for track in self._tracks:
            motion = self._motion.get(track.id)
            if motion is None:
                motion = self._motion[track.id] = TargetMotion(1, self.target_motion)
            motion.record(t, [_row(track)])

    def manoeuvre(self, target_id: str) -> Manoeuvre | None:
        """The estimated manoeuvre of a target reported in the last update (None
        without turn estimates or for an unknown id)."""
        motion = self._motion.get(target_id)
        if self.target_motion is None or motion is None:
            return None
        m = self._estimates.get(target_id)
        if m is None:
            m = self._estimates[target_id] = motion.estimate(0)
        return m

    def predict(self, track: TargetTrack,
                dt: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Predicted positions ``(T, 2)`` (m), velocities over ground ``(T, 2)`` (m/s)
        and headings ``(T,)`` (rad) of a target ``dt`` s after its report (increasing):
        constant velocity, or the bounded turn of a target whose turn is detected.

        The velocity at stage ``k < T - 1`` is the chord to stage ``k + 1`` (the OCP
        moves the target along it between nodes); the heading turns with the course.
        """
        m = self.manoeuvre(track.id)
        n = dt.shape[0]
        if m is None or m.straight or self.target_motion is None:
            return (track.predict(dt), np.tile(track.velocity, (n, 1)),
                    np.full(n, float(track.heading)))
        ahead = np.maximum(dt, 0.0)
        row = _row(track)
        pos = predict_manoeuvre(row, m, ahead, self.target_motion)
        course = predict_course(row, m, ahead, self.target_motion)
        speed = track.speed
        vel = speed * np.column_stack([np.cos(course), np.sin(course)])
        if n > 1:
            step = np.maximum(np.diff(ahead), 1e-9)
            vel[:-1] = np.diff(pos, axis=0) / step[:, None]
        heading = wrap_angle(float(track.heading) + course - course[0])
        return pos, vel, heading

    def _stand_on_side(self, track: TargetTrack, pair: DomainPair,
                       own_state: FloatArray) -> int:
        """Rule 17(b) for a stand-on vessel: 0 while keeping course and speed, else the
        side of the target's track (+1 port, -1 starboard) own ship is to keep to.

        Action is required when the target is close in time (``0 < TCPA <
        stand_on_action_time``) and would pass inside the domains (DCPA below 1.5
        times the contact distance). Own ship then keeps the side of the target's
        track it is on, moving away from it, or, when still close to that track, its
        starboard side (never a turn to port for a vessel on the port side, 17(c)).
        """
        tracker = self.tracker.trackers.get(track.id)
        last = None if tracker is None else tracker.last
        action_time = self.colregs.stand_on_action_time
        if last is None or action_time <= 0:
            return 0
        contact = pair.contact_distance
        if not (0.0 < last.tcpa < action_time and last.dcpa < 1.5 * contact):
            return 0
        rel = np.asarray(own_state[_POSITION]) - track.position
        starboard = -np.sin(track.heading) * rel[0] + np.cos(track.heading) * rel[1]
        if abs(starboard) < contact:
            return -1
        return -1 if starboard > 0 else 1

    def _sides(self, situation: Situation, stand_on_side: int = 0) -> tuple[int, int, int]:
        """``(side, track_side, astern)`` for a situation.

        Head-on: own ship to port of the target's track (port to port, rule 14).
        Overtaking: own ship to the target's starboard side (default) or port side.
        Crossing give-way (rule 15): pass astern of the target (or, with
        ``colregs_form="heading"``, keep it to port of own course line).
        Stand-on (overtaken, crossing stand-on): nothing, keep course and speed
        (rule 17(a)), until action is required (rule 17(b), see
        :meth:`_stand_on_side`): then own ship keeps to ``stand_on_side`` of the
        target's track.
        The hard domain constraint holds in every case; this only tells it which
        way round, where alone it may see no first-order reason to turn at all (a
        target dead astern or dead ahead is symmetric).
        """
        if not self.colregs.enabled:
            return 0, 0, 0
        if situation.stand_on:
            return 0, stand_on_side, 0
        if situation is Situation.HEAD_ON:
            return (1, 0, 0) if self.heading_form else (0, 1, 0)
        if situation is Situation.OVERTAKING:
            if self.heading_form:
                return self.overtaking_sign, 0, 0
            return 0, -self.overtaking_sign, 0
        if situation is Situation.CROSSING_GIVE_WAY:
            return (1, 0, 0) if self.heading_form else (0, 0, 1)
        return 0, 0, 0

    def fill(self, t: float, x: FloatArray, stage_times: FloatArray, params: FloatArray) -> None:
        """Write the collision entries of ``params`` (N+1, n_p) for a solve at ``t``."""
        lay = self.layout
        params[:, lay.NODE_CHECK] = 1.0
        params[0, lay.NODE_CHECK] = 0.0
        own_a, own_b = self.own_domain.axes
        params[:, lay.OWN_SIZE] = (own_a, own_b)
        slots = slice(lay.TARGETS_START,
                      lay.TARGETS_START + N_TARGET_FIELDS * lay.n_target_slots)
        params[:, slots] = self._unused_slots(params.shape[0])
        if not self._tracks:
            return
        dt = stage_times - self._t
        grow = self.robust.margin(dt)  # m per stage: the prediction grows less certain
        for i, (track, pair) in enumerate(zip(self._tracks, self._pairs, strict=True)):
            target_slot = self.state.slot_of.get(track.id)
            if target_slot is None:
                continue
            sl = lay.target(target_slot)
            block = params[:, sl]
            pos, vel, heading = self.predict(track, dt)
            block[:, TargetField.NORTH] = pos[:, 0]
            block[:, TargetField.EAST] = pos[:, 1]
            block[:, TargetField.V_NORTH] = vel[:, 0]
            block[:, TargetField.V_EAST] = vel[:, 1]
            block[:, TargetField.HEADING] = heading
            block[:, TargetField.HARD] = 1.0
            block[:, TargetField.SIDE] = self.state.side[i]
            block[:, TargetField.TRACK_SIDE] = self.state.track_side[i]
            block[:, TargetField.ASTERN] = self.state.astern[i]
            if pair.shape is DomainShape.CIRCLE:
                radius = pair.radius
                block[:, TargetField.SIZE_1] = radius + grow
                block[:, TargetField.SIDE_OFFSET] = radius
                block[:, TargetField.ASTERN_OFFSET] = radius
            else:
                a, b = pair.target_with_safety.axes
                block[:, TargetField.SIZE_1] = a + grow
                block[:, TargetField.SIZE_2] = b + grow
                # passing abeam, thin domains touch at b_own + b_target; ask for twice
                # that, so the hard constraint is not the only thing keeping them apart
                block[:, TargetField.SIDE_OFFSET] = 2.0 * (b + own_b)
                # astern of the target's stern tip by own half-beam twice over
                block[:, TargetField.ASTERN_OFFSET] = a + 2.0 * own_b
            params[:, sl] = block

    def _unused_slots(self, stages: int) -> FloatArray:
        """Every target slot unused, ``(stages, N_TARGET_FIELDS * slots)``: far away
        (each slot elsewhere), all rows off, offsets 1 m (the rows divide by them)."""
        if self._unused is None or self._unused.shape[0] != stages:
            fields = np.zeros(N_TARGET_FIELDS)
            fields[[TargetField.SIZE_1, TargetField.SIZE_2, TargetField.SIDE_OFFSET,
                    TargetField.ASTERN_OFFSET]] = 1.0
            fields[TargetField.EAST] = _FAR
            n = self.layout.n_target_slots
            block = np.tile(fields, (stages, n)).reshape(stages, n, N_TARGET_FIELDS)
            block[:, :, TargetField.NORTH] = _FAR * np.arange(1, n + 1)
            self._unused = block.reshape(stages, n * N_TARGET_FIELDS)
        return self._unused

    def codes(self) -> list[int]:
        """Situation codes of the last step (index into :data:`SITUATION_LABELS`)."""
        return [SITUATION_CODES[s] for s in self.state.situations]

    def history(self) -> dict[str, list[tuple[float, str]]]:
        """Per target: the ``(time, label)`` changes."""
        return {tid: [(t, s.value) for t, s in tr.history]
                for tid, tr in self.tracker.trackers.items()}


def _row(track: TargetTrack) -> FloatArray:
    """A report as the planner's row ``[north, east, v_north, v_east, heading]``."""
    return np.array([*track.position, *track.velocity, track.heading], dtype=float)
