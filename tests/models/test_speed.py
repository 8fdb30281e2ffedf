"""The top speed is the steady state of the surge dynamics at the largest surge force."""

import math

import pytest

from vesselmpc.conventions import StateIndex
from vesselmpc.models import VesselModel, get_vessel, vessel_names
from vesselmpc.models.speed import steady_surge_speed, too_fast, top_speed


@pytest.mark.parametrize("name", vessel_names())
def test_at_the_top_speed_full_surge_force_is_all_spent_on_damping(name: str) -> None:
    spec = get_vessel(name)
    top = top_speed(spec)
    assert 0.0 < top < math.inf
    model = VesselModel(spec.without_wind())
    x = [0.0, 0.0, 0.3, top, 0.0, 0.0]
    u_dot = model.f(x, [spec.limits.tau_u_max, 0.0])[StateIndex.U]
    assert abs(u_dot) < 1e-9 * top
    # slower, the same force still accelerates the ship; faster, it decelerates
    assert model.f([0, 0, 0, 0.9 * top, 0, 0], [spec.limits.tau_u_max, 0.0])[StateIndex.U] > 0
    assert model.f([0, 0, 0, 1.1 * top, 0, 0], [spec.limits.tau_u_max, 0.0])[StateIndex.U] < 0


def test_the_source_hull_makes_11_2_m_s_and_less_with_less_force() -> None:
    spec = get_vessel("abdelaal2018")
    assert top_speed(spec) == pytest.approx(240e3 / 215e2)
    assert top_speed(spec, 120e3) == pytest.approx(120e3 / 215e2)
    assert steady_surge_speed(spec.dynamics, -1.0) == 0.0


def test_a_speed_above_the_top_speed_names_m_s_and_the_knots() -> None:
    assert too_fast(11.0, 11.16, "abdelaal2018") is None
    assert too_fast(12.0, 11.16, "abdelaal2018") == (
        "12 m/s is above the top speed of abdelaal2018 (11.2 m/s); speeds are in m/s "
        "(12 kn would be 6.17 m/s)")
