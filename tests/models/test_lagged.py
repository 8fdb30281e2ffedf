"""The lagged prediction model and the mismatch preset."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vesselmpc.errors import ConfigError
from vesselmpc.models import VesselModel, get_vessel
from vesselmpc.models.actuators import Actuator, ActuatorDynamics
from vesselmpc.models.lagged import LaggedVesselModel
from vesselmpc.models.mismatch import Mismatch, full_config, mismatched_hull
from vesselmpc.models.parameters import FullParameters
from vesselmpc.scenario import vessels
from vesselmpc.scenario.schema import Scenario

SPEC = get_vessel("abdelaal2018")


def test_lagged_step_matches_a_fine_simulation_of_the_lagged_plant() -> None:
    dyn = ActuatorDynamics(3.0, 1.5)
    lagged = LaggedVesselModel(VesselModel(SPEC), dyn).rk4_step(5.0, 4)
    x0 = np.array([0.0, 0.0, 0.3, 5.0, 0.1, 0.002, 1.0e5, -5e4])
    command = np.array([2.0e5, 1.5e5])
    out = np.asarray(lagged(x0, command, np.zeros(10))).ravel()
    # reference: the plant's actuator (exact lag, impulse per fine step) + fine RK4
    act = Actuator(SPEC.limits, initial=x0[6:], dynamics=dyn)
    step = VesselModel(SPEC).rk4_step(0.001)
    x = x0[:6]
    for _ in range(5000):
        x = np.asarray(step(x, act.step_mean(command, 0.001), np.zeros(10))).ravel()
    np.testing.assert_allclose(out[6:], act.output, rtol=1e-12)
    np.testing.assert_allclose(out[:6], x, rtol=1e-4, atol=1e-4)
    # and differs clearly from predicting the command as delivered at once
    instant = np.asarray(VesselModel(SPEC).rk4_step(5.0, 4)(x0[:6], command,
                                                            np.zeros(10))).ravel()
    assert abs(instant[3] - x[3]) > 20 * abs(out[3] - x[3])


def test_zero_time_constant_channel_is_the_command() -> None:
    lagged = LaggedVesselModel(VesselModel(SPEC), ActuatorDynamics(0.0, 0.0)).rk4_step(5.0, 4)
    x0 = np.array([0.0, 0.0, 0.3, 5.0, 0.1, 0.002, 0.0, 0.0])
    out = np.asarray(lagged(x0, [1e5, 1e4], np.zeros(10))).ravel()
    plain = np.asarray(VesselModel(SPEC).rk4_step(5.0, 4)(x0[:6], [1e5, 1e4],
                                                          np.zeros(10))).ravel()
    np.testing.assert_allclose(out[:6], plain, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(out[6:], [1e5, 1e4])


def test_mismatched_hull_masses_coupling_and_damping() -> None:
    d = SPEC.diagonal()
    full = mismatched_hull(d, Mismatch(mass_scale=(1.15, 0.85, 1.15), coupling=0.05,
                                       quadratic_damping=0.2))
    approx = full.diagonal_approximation()
    assert approx.m11 == pytest.approx(1.15 * d.m11)
    assert approx.m22 == pytest.approx(0.85 * d.m22)
    assert approx.m33 == pytest.approx(1.15 * d.m33)
    assert (approx.d11, approx.d22, approx.d33) == (d.d11, d.d22, d.d33)
    m23 = full.m * full.x_g - full.Y_rdot
    assert m23 == pytest.approx(0.05 * math.sqrt(approx.m22 * approx.m33))
    assert -full.X_uu * 5.0 == pytest.approx(0.2 * d.d11)  # 20 % of linear drag at 5 m/s
    # the full model really differs from the diagonal one: steady surge at 120 kN
    plant, model = VesselModel(vessels.resolve_vessel(_scenario(full), "mismatched")), \
        VesselModel(SPEC)
    x = np.array([0.0, 0.0, 0.0, 120e3 / d.d11, 0.0, 0.0])
    assert model.f(x, [120e3, 0.0])[3] == pytest.approx(0.0, abs=1e-12)
    assert plant.f(x, [120e3, 0.0])[3] < -0.01


def _scenario(full: FullParameters) -> Scenario:
    lim = SPEC.limits
    return Scenario.model_validate({
        "scenario": {"name": "m", "duration": 10.0},
        "vessels": {"mismatched": {"length": 32.0, "beam": 9.0, "full": full_config(full),
                                   "limits": {"tau_u_min": lim.tau_u_min,
                                              "tau_u_max": lim.tau_u_max,
                                              "tau_r_min": lim.tau_r_min,
                                              "tau_r_max": lim.tau_r_max}}},
        "plant": {"vessel": "mismatched"},
        "reference": {"type": "waypoints", "waypoints": [[0, 0], [100, 0]], "speed": 5.0}})


@pytest.mark.parametrize("kwargs, field", [
    ({"mass_scale": (1.0, -1.0, 1.0)}, "mismatch.mass_scale.1"),
    ({"coupling": 1.0}, "mismatch.coupling"),
    ({"quadratic_damping": -0.1}, "mismatch.quadratic_damping"),
])
def test_bad_mismatch_names_the_field(kwargs: dict[str, object], field: str) -> None:
    with pytest.raises(ConfigError) as info:
        Mismatch(**kwargs)  # type: ignore[arg-type]
    assert info.value.field == field
