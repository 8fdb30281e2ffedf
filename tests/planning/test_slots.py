"""The planner that writes the OCP's target slots (no solver involved)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vesselmpc.colav.colregs import ColregsConfig, Situation
from vesselmpc.colav.domains import Domain, DomainShape
from vesselmpc.colav.track import TargetTrack
from vesselmpc.control.ocp import CollisionSettings, Horizon, OcpDescription, TargetField
from vesselmpc.errors import ConfigError
from vesselmpc.models import get_vessel
from vesselmpc.planning.robust import RobustMargin
from vesselmpc.planning.slots import CollisionAvoidance
from vesselmpc.planning.target_motion import (
    TargetMotion,
    TargetMotionSettings,
    predict_manoeuvre,
)

NOMINAL = RobustMargin(enabled=False)

SPEC = get_vessel("abdelaal2018")
OWN = np.array([0.0, 0.0, 0.0, 5.0, 0.0, 0.0])  # heading north at 5 m/s


def description(shape: DomainShape = DomainShape.CIRCLE, slots: int = 1) -> OcpDescription:
    return OcpDescription(vessel=SPEC, limits=SPEC.limits, horizon=Horizon(steps=4),
                          collision=CollisionSettings(domain=shape, max_targets=slots))


def head_on(id: str = "T1", north: float = 250.0, domain: Domain | None = None) -> TargetTrack:
    return TargetTrack(id, [north, 0.0], [-5.0, 0.0], math.pi,
                       domain=domain or Domain.circle(40.0))


def filled(planner: CollisionAvoidance, desc: OcpDescription, t: float = 0.0) -> np.ndarray:
    params = np.zeros((desc.horizon.steps + 1, desc.layout.size))
    times = t + np.arange(desc.horizon.steps + 1) * desc.horizon.sample_time
    planner.fill(t, OWN, times, params)
    return params


def test_circle_slot_holds_the_prediction_and_table_7_1_radius() -> None:
    desc = description()
    planner = CollisionAvoidance(desc, Domain.circle(40.0), safety_distance=20.0,
                                 robust=NOMINAL)
    state = planner.update(10.0, OWN, [head_on()])
    assert state.situations == [Situation.HEAD_ON]
    assert state.track_side == [1]  # port to port: own ship to port of the target's track
    slot = filled(planner, desc, t=10.0)[:, desc.layout.target(0)]
    np.testing.assert_allclose(slot[:, TargetField.NORTH], 250.0 - 5.0 * 5.0 * np.arange(5))
    np.testing.assert_allclose(slot[:, TargetField.SIZE_1], 100.0)  # R = 40 + 40 + 20
    assert np.all(slot[:, TargetField.HARD] == 1.0)


def test_ellipse_slot_enlarges_the_target_by_the_safety_distance() -> None:
    desc = description(DomainShape.ELLIPSE)
    planner = CollisionAvoidance(desc, Domain.ellipse(96.0, 13.5), safety_distance=10.0,
                                 robust=NOMINAL)
    planner.update(0.0, OWN, [head_on(domain=Domain.ellipse(96.0, 13.5))])
    params = filled(planner, desc)
    slot = params[:, desc.layout.target(0)]
    np.testing.assert_allclose(slot[:, TargetField.SIZE_1], 106.0)
    np.testing.assert_allclose(slot[:, TargetField.SIZE_2], 23.5)
    np.testing.assert_allclose(params[:, desc.layout.OWN_SIZE], [[96.0, 13.5]] * 5)


def test_most_urgent_targets_get_the_slots_and_the_rest_are_parked() -> None:
    desc = description(slots=1)  # horizon 20 s: own ship at 10 m/s + target at 5 m/s
    planner = CollisionAvoidance(desc, Domain.circle(40.0), safety_distance=20.0,
                                 screening_speed=10.0)
    # "far" cannot come within 100 m in 20 s (500 - 15 * 20 = 200 m): screened out;
    # "near" meets own ship first
    state = planner.update(0.0, OWN, [head_on("far", 500.0), head_on("mid", 250.0),
                                      head_on("near", 150.0)])
    assert state.slot_of == {"near": 0}
    desc2 = description(slots=3)
    planner2 = CollisionAvoidance(desc2, Domain.circle(40.0), safety_distance=20.0,
                                  screening_speed=10.0)
    state2 = planner2.update(0.0, OWN, [head_on("far", 500.0), head_on("near", 150.0)])
    # slots for every target: nothing is screened (the side rows act far out)
    assert state2.slot_of == {"near": 0, "far": 1}
    slot = filled(planner, desc)[:, desc.layout.target(0)]
    assert slot[0, TargetField.NORTH] == pytest.approx(150.0)
    planner.update(5.0, OWN, [])  # no targets this step: the slot is switched off
    slot = filled(planner, desc, t=5.0)[:, desc.layout.target(0)]
    assert np.all(slot[:, TargetField.HARD] == 0.0)


def test_colregs_off_keeps_the_domain_but_no_side_rows() -> None:
    desc = description()
    planner = CollisionAvoidance(desc, Domain.circle(40.0), 20.0, ColregsConfig(enabled=False))
    state = planner.update(0.0, OWN, [head_on()])
    assert state.situations == [Situation.HEAD_ON] and state.side_active == [False]
    slot = filled(planner, desc)[:, desc.layout.target(0)]
    assert np.all(slot[:, TargetField.HARD] == 1.0)


def test_targets_need_a_domain_of_the_ocps_shape() -> None:
    desc = description()
    planner = CollisionAvoidance(desc, Domain.circle(40.0), safety_distance=20.0)
    with pytest.raises(ConfigError) as err:
        planner.update(0.0, OWN, [TargetTrack("T9", [100.0, 0.0], [1.0, 0.0])])
    assert err.value.field == "targets.T9.domain"
    with pytest.raises(ConfigError) as err:
        planner.update(0.0, OWN, [head_on(domain=Domain.ellipse(96.0, 13.5))])
    assert err.value.field == "targets.T1.domain.shape"
    with pytest.raises(ConfigError):
        CollisionAvoidance(desc, Domain.ellipse(96.0, 13.5))
    with pytest.raises(ConfigError) as err:
        planner.update(0.0, OWN, [head_on(), head_on()])
    assert err.value.field == "targets"
    with pytest.raises(ConfigError) as err:
        CollisionAvoidance(desc, Domain.circle(40.0), safety_distance=-1.0)
    assert err.value.field == "collision.safety_distance"


def test_robust_margin_grows_along_the_horizon_and_is_capped() -> None:
    robust = RobustMargin(position_std=2.0, velocity_std=0.5, manoeuvre_acceleration=0.02,
                          confidence=2.0, max_margin=40.0)
    t = np.array([0.0, 10.0, 20.0, 40.0, 200.0])
    expected = 2.0 * np.sqrt(4.0 + (0.5 * t) ** 2 + (0.01 * t ** 2) ** 2)
    np.testing.assert_allclose(robust.margin(t), np.minimum(expected, 40.0))
    assert np.all(np.diff(robust.margin(np.linspace(0, 200, 41))) >= 0.0)
    assert robust.margin(np.array([1e4]))[0] == 40.0


def test_robust_planner_inflates_each_stage_by_the_time_since_the_report() -> None:
    robust = RobustMargin(position_std=0.0, velocity_std=0.5, manoeuvre_acceleration=0.0,
                          confidence=1.0, max_margin=1e3)
    for shape, own, nominal in ((DomainShape.CIRCLE, Domain.circle(40.0), (80.0, None)),
                                (DomainShape.ELLIPSE, Domain.ellipse(96.0, 13.5), (96.0, 13.5))):
        desc = description(shape)
        planner = CollisionAvoidance(desc, own, robust=robust)
        planner.update(10.0, OWN, [head_on(domain=own)])
        # solve 2 s after the report: stage k is 2 + 5 k s ahead of it
        slot = filled(planner, desc, t=12.0)[:, desc.layout.target(0)]
        grow = 0.5 * (2.0 + 5.0 * np.arange(5))
        if shape is DomainShape.CIRCLE:
            np.testing.assert_allclose(slot[:, TargetField.SIZE_1], 80.0 + grow)  # 40 + 40
        else:
            np.testing.assert_allclose(slot[:, TargetField.SIZE_1], nominal[0] + grow)
            np.testing.assert_allclose(slot[:, TargetField.SIZE_2], 13.5 + grow)


def test_robust_margin_rejects_negative_settings() -> None:
    with pytest.raises(ConfigError, match=r"collision\.robust\.velocity_std"):
        RobustMargin(velocity_std=-0.1)


def turning_track(t: float, rate: float, speed: float = 10.0, t_turn: float = 0.0,
                  domain: Domain | None = None) -> TargetTrack:
    """A target 400 m south-west of own ship going north at ``speed`` until ``t_turn``
    (s), then turning at ``rate`` (rad/s, + starboard) for good: its report at ``t``."""
    north0, east0 = -400.0, -100.0
    if t <= t_turn:
        c, n, e = 0.0, north0 + speed * t, east0
    else:
        c = rate * (t - t_turn)
        radius = speed / rate
        n = north0 + speed * t_turn + radius * math.sin(c)
        e = east0 + radius * (1.0 - math.cos(c))
    return TargetTrack("T1", [n, e], [speed * math.cos(c), speed * math.sin(c)], c,
                       domain=domain or Domain.circle(40.0))


def test_slots_follow_a_detected_turn_as_the_planner_predicts_it() -> None:
    """With the planner's rate-of-turn estimate (planned mode), a target turning to
    starboard is predicted in the slots on the planner's bounded arc: positions, the
    chord velocity the OCP moves it along between nodes, and a heading that turns."""
    settings = TargetMotionSettings()
    rate = math.radians(1.0)
    for shape, own in ((DomainShape.CIRCLE, Domain.circle(40.0)),
                       (DomainShape.ELLIPSE, Domain.ellipse(96.0, 13.5))):
        desc = OcpDescription(vessel=SPEC, limits=SPEC.limits,
                              horizon=Horizon(steps=12, sample_time=5.0),
                              collision=CollisionSettings(domain=shape, max_targets=1))
        slots = CollisionAvoidance(desc, own, robust=NOMINAL, target_motion=settings)
        straight = CollisionAvoidance(desc, own, robust=NOMINAL)
        planner_motion = TargetMotion(1, settings)
        t = 0.0
        for k in range(10):  # 10 s straight, then 35 s of the turn reported
            t = 5.0 * k
            track = turning_track(t, rate, t_turn=10.0, domain=own)
            slots.update(t, OWN, [track])
            straight.update(t, OWN, [track])
            row = np.array([*track.position, *track.velocity, track.heading])
            planner_m = planner_motion.observe(t, row[None, :])[0]
        # the same reports give the NMPC's slots the planner's estimate
        slot_m = slots.manoeuvre("T1")
        assert slot_m is not None
        assert slot_m.turn_rate == pytest.approx(planner_m.turn_rate, abs=1e-12)
        assert planner_m.turn_rate > settings.turn_rate_threshold
        slot = filled(slots, desc, t=t)[:, desc.layout.target(0)]
        times = np.arange(13) * 5.0
        expected = predict_manoeuvre(row, planner_m, times, settings)
        np.testing.assert_allclose(slot[:, [TargetField.NORTH, TargetField.EAST]], expected,
                                   atol=1e-9)
        # the OCP's check points (position + fraction of a stage times V) lie on the
        # chords between the predicted stage positions
        chord = np.diff(expected, axis=0) / 5.0
        np.testing.assert_allclose(slot[:-1, [TargetField.V_NORTH, TargetField.V_EAST]],
                                   chord, atol=1e-9)
        # the heading turns to starboard with the predicted course, for the bounded
        # 30 deg (30 s at 1 deg/s), then holds
        turn = np.diff(slot[:, TargetField.HEADING])
        assert np.all(turn[:6] > 0.0) and np.all(turn >= -1e-12)
        assert slot[-1, TargetField.HEADING] - slot[0, TargetField.HEADING] == pytest.approx(
            settings.turn_angle, rel=1e-9)
        # 30 s ahead (the turn still predicted) the slot is on the target's true arc,
        # where the constant-velocity slot is tens of metres off it; at 60 s it lies
        # well to starboard (east) of the straight line
        cv = filled(straight, desc, t=t)[:, desc.layout.target(0)]
        truth = turning_track(t + 30.0, rate, t_turn=10.0).position
        xy = [TargetField.NORTH, TargetField.EAST]
        assert np.hypot(*(slot[6, xy] - truth)) < 1.0
        assert np.hypot(*(cv[6, xy] - truth)) > 40.0
        assert slot[-1, TargetField.EAST] > cv[-1, TargetField.EAST] + 100.0


def test_straight_targets_keep_the_constant_velocity_slots_exactly() -> None:
    """Below the rate threshold (and with ``target_motion`` None, the source's mode)
    the slots hold the constant-velocity prediction (7.1), bit for bit."""
    desc = description()
    with_motion = CollisionAvoidance(desc, Domain.circle(40.0), 20.0,
                                     target_motion=TargetMotionSettings())
    without = CollisionAvoidance(desc, Domain.circle(40.0), 20.0)
    for k in range(12):
        t = 5.0 * k
        track = head_on(north=250.0 - 25.0 * k)
        with_motion.update(t, OWN, [track])
        without.update(t, OWN, [track])
        assert np.array_equal(filled(with_motion, desc, t), filled(without, desc, t))
    m = with_motion.manoeuvre("T1")
    assert m is not None and m.straight
    assert without.manoeuvre("T1") is None
