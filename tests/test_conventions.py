import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from vesselmpc import conventions as cv

angles = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False)


@given(angles)
def test_wrap_angle_range_and_equivalence(a: float) -> None:
    w = cv.wrap_angle(a)
    assert -np.pi < w <= np.pi
    assert np.isclose(np.cos(w), np.cos(a), atol=1e-9)
    assert np.isclose(np.sin(w), np.sin(a), atol=1e-9)


@given(angles)
def test_wrap_angle_of_a_float_is_the_array_result_exactly(a: float) -> None:
    # floats take Python's % (the per-step path), arrays numpy's mod
    assert cv.wrap_angle(float(a)) == float(cv.wrap_angle(np.array([a]))[0])


def test_wrap_angle_boundaries() -> None:
    assert cv.wrap_angle(np.pi) == pytest.approx(np.pi)
    assert cv.wrap_angle(-np.pi) == pytest.approx(np.pi)
    assert cv.wrap_angle(3 * np.pi / 2) == pytest.approx(-np.pi / 2)
    np.testing.assert_allclose(cv.wrap_angle(np.array([0.0, 2 * np.pi, -0.1])), [0, 0, -0.1],
                               atol=1e-12)


@given(angles)
def test_rotations_are_orthogonal(psi: float) -> None:
    R = cv.rotation_3dof(psi)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    R2 = cv.rotation_2d(psi)
    np.testing.assert_allclose(R2 @ R2.T, np.eye(2), atol=1e-12)


def test_rotation_derivative_matches_finite_difference() -> None:
    psi, r, h = 0.7, 0.03, 1e-6
    numeric = (cv.rotation_3dof(psi + r * h) - cv.rotation_3dof(psi - r * h)) / (2 * h)
    np.testing.assert_allclose(cv.rotation_3dof_derivative(psi, r), numeric, atol=1e-8)


def test_ned_convention_heading_east_moves_east() -> None:
    # heading 90 deg = east: surge takes the ship east, sway (starboard) takes it south
    np.testing.assert_allclose(cv.body_to_ned([1.0, 0.0], np.pi / 2), [0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(cv.body_to_ned([0.0, 1.0], np.pi / 2), [-1.0, 0.0], atol=1e-12)
    v = np.array([0.3, -2.0])
    np.testing.assert_allclose(cv.ned_to_body(cv.body_to_ned(v, 1.1), 1.1), v, atol=1e-12)


def test_bearing_and_relative_bearing() -> None:
    assert cv.bearing(0, 0, 0, 10) == pytest.approx(np.pi / 2)  # due east
    assert cv.bearing(0, 0, -10, 0) == pytest.approx(np.pi)  # due south
    # own ship heading north, target to the east: on the starboard side (positive)
    assert cv.relative_bearing(0.0, np.pi / 2) == pytest.approx(np.pi / 2)
    assert cv.relative_bearing(np.pi / 2, 0.0) == pytest.approx(-np.pi / 2)


def test_course_and_sideslip() -> None:
    assert cv.sideslip_angle(5.0, 0.0) == 0.0
    # sliding to starboard: course is to starboard of the heading
    beta = cv.sideslip_angle(5.0, 0.5)
    assert beta > 0
    assert cv.course_angle(0.2, 5.0, 0.5) == pytest.approx(0.2 + np.arctan2(0.5, 5.0))
    vel = cv.velocity_ned(0.2, 5.0, 0.5)
    assert np.arctan2(vel[1], vel[0]) == pytest.approx(cv.course_angle(0.2, 5.0, 0.5))


def test_degree_helpers() -> None:
    assert cv.deg2rad(180.0) == pytest.approx(np.pi)
    assert cv.rad2deg(np.pi / 2) == pytest.approx(90.0)
    np.testing.assert_allclose(cv.course_speed_to_velocity(np.pi / 2, 2.0), [0.0, 2.0],
                               atol=1e-12)


def test_angle_difference_is_wrapped() -> None:
    assert cv.angle_difference(np.radians(350.0), np.radians(10.0)) == pytest.approx(
        np.radians(-20.0))
    assert cv.angle_difference(-3.0, 3.0) == pytest.approx(2 * np.pi - 6.0)
