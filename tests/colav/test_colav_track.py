import math

import numpy as np
import pytest

from vesselmpc.colav.track import TargetTrack
from vesselmpc.errors import ConfigError


def test_cv_prediction_is_a_straight_line_at_constant_velocity() -> None:
    # (7.1): x(t_k + dt) = x(t_k) + x_dot dt, heading = course of the velocity
    t = TargetTrack("a", [100.0, -50.0], [3.0, 4.0])
    p = t.predict([0.0, 10.0, 25.0])
    np.testing.assert_allclose(p, [[100, -50], [130, -10], [175, 50]])
    assert p.shape == (3, 2)
    assert t.speed == pytest.approx(5.0)
    assert t.heading == pytest.approx(math.atan2(4.0, 3.0))
    np.testing.assert_allclose(t.predict_heading([0.0, 50.0]), [t.heading] * 2)
    pose = t.predict_pose(np.array([2.0]))
    np.testing.assert_allclose(pose, [[106.0, -42.0, t.heading]])
    moved = t.advanced(10.0)
    np.testing.assert_allclose(moved.position, [130.0, -10.0])
    np.testing.assert_allclose(moved.predict([15.0]), t.predict([25.0]))


def test_heading_default_is_course_and_explicit_heading_is_wrapped() -> None:
    south = TargetTrack("s", [0.0, 0.0], [-2.0, 0.0])
    assert south.course == pytest.approx(math.pi)
    assert south.heading == pytest.approx(math.pi)
    west = TargetTrack("w", [0.0, 0.0], [0.0, -2.0])
    assert west.heading == pytest.approx(-math.pi / 2)  # NED: west is -90 deg
    # heading differs from course (drift): kept as given, wrapped to (-pi, pi]
    crab = TargetTrack("c", [0.0, 0.0], [1.0, 0.0], heading=-2 * math.pi + 0.1)
    assert crab.heading == pytest.approx(0.1)
    assert crab.course == pytest.approx(0.0)
    assert crab.length == 32.0 and crab.beam == 9.0


def test_constructors_from_course_speed_and_vessel_state() -> None:
    t = TargetTrack.from_course_speed("x", [0.0, 0.0], course=math.pi / 2, speed=5.0)
    np.testing.assert_allclose(t.velocity, [0.0, 5.0], atol=1e-12)
    assert t.heading == pytest.approx(math.pi / 2)
    still = TargetTrack.from_course_speed("y", [1.0, 2.0], course=1.0, speed=0.0)
    assert still.heading == pytest.approx(1.0)
    assert still.course == pytest.approx(1.0)
    # heading east, 5 m/s surge, 1 m/s sway to starboard (= south): v = [-1, 5]
    s = TargetTrack.from_vessel_state("z", [10, 20, math.pi / 2, 5.0, 1.0, 0.0], length=50)
    np.testing.assert_allclose(s.velocity, [-1.0, 5.0], atol=1e-12)
    assert s.heading == pytest.approx(math.pi / 2)
    assert s.length == 50.0


@pytest.mark.parametrize(("kwargs", "field"), [
    ({"id": "", "position": [0, 0], "velocity": [1, 0]}, "target.id"),
    ({"id": "a", "position": [0, 0, 0], "velocity": [1, 0]}, "target.position"),
    ({"id": "a", "position": [0, np.nan], "velocity": [1, 0]}, "target.position"),
    ({"id": "a", "position": [0, 0], "velocity": [1]}, "target.velocity"),
    ({"id": "a", "position": [0, 0], "velocity": [0, 0]}, "target.heading"),
    ({"id": "a", "position": [0, 0], "velocity": [1, 0], "heading": math.inf},
     "target.heading"),
    ({"id": "a", "position": [0, 0], "velocity": [1, 0], "length": 0.0}, "target.length"),
    ({"id": "a", "position": [0, 0], "velocity": [1, 0], "beam": -1.0}, "target.beam"),
])
def test_validation_names_the_field(kwargs: dict[str, object], field: str) -> None:
    with pytest.raises(ConfigError) as err:
        TargetTrack(**kwargs)  # type: ignore[arg-type]
    assert err.value.field == field


def test_prediction_rejects_non_finite_offsets() -> None:
    t = TargetTrack("a", [0.0, 0.0], [1.0, 0.0])
    with pytest.raises(ConfigError) as err:
        t.predict([0.0, np.nan])
    assert err.value.field == "dt_offsets"
    with pytest.raises(ConfigError):
        TargetTrack.from_course_speed("a", [0, 0], course=0.0, speed=-1.0)


def test_degrees_passed_as_radians_are_refused_and_named() -> None:
    """270 (deg meant) is 43 turns in rad: an error naming the argument, not a wrap."""
    with pytest.raises(ConfigError) as err:
        TargetTrack("t", [0.0, 0.0], [1.0, 0.0], heading=270.0)
    assert str(err.value) == ("target.heading: 270 rad is outside ±2π: radians here; 270 deg "
                              "would be 4.712 rad (math.radians)")
    with pytest.raises(ConfigError, match=r"^target\.course: 90 rad is outside ±2π"):
        TargetTrack.from_course_speed("t", [0.0, 0.0], course=90.0, speed=3.0)
    # a full turn either way is still an angle in rad
    assert TargetTrack("t", [0, 0], [1, 0], heading=-1.5 * math.pi).heading == pytest.approx(
        math.pi / 2)


def test_a_simulated_heading_that_ran_on_through_turns_is_wrapped() -> None:
    """A plant's heading is continuous across turns (here 3 turns and a quarter)."""
    psi = 6.5 * math.pi
    track = TargetTrack.from_vessel_state("own ship", [0.0, 0.0, psi, 5.0, 0.0, 0.0])
    assert track.heading == pytest.approx(math.pi / 2)
    assert track.velocity == pytest.approx([0.0, 5.0], abs=1e-9)
