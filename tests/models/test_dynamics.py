from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from vesselmpc.errors import ConfigError, DimensionError
from vesselmpc.models import (
    N_DISTURBANCES,
    DisturbanceIndex,
    InputLimits,
    VesselModel,
    VesselSpec,
    get_vessel,
    vessel_names,
)
from vesselmpc.models.actuators import Actuator
from vesselmpc.models.parameters import DiagonalParameters, FullParameters, Geometry

LIMITS = InputLimits(-1e6, 1e6, -1e7, 1e7)


def simplified() -> VesselModel:
    """The source's model exactly: no wind load (still air drag is part of the wind model)."""
    return VesselModel(get_vessel("abdelaal2018").without_wind())


def integrate(model: VesselModel, x0: np.ndarray, u: np.ndarray, t_end: float,
              w: np.ndarray | None = None, dt: float = 0.1) -> np.ndarray:
    steps = round(t_end / dt)
    step = model.fine_grid_integrator(dt, steps)
    W = np.zeros((N_DISTURBANCES, steps)) if w is None else np.tile(w[:, None], (1, steps))
    X = np.asarray(step(x0, np.tile(u[:, None], (1, steps)), W))
    return X[:, -1]


def test_steady_surge_speed_is_tau_over_d11() -> None:
    model = simplified()
    x = integrate(model, np.zeros(6), np.array([120e3, 0.0]), t_end=200.0)
    assert x[3] == pytest.approx(120e3 / 215.0e2, rel=1e-6)  # 5.58 m/s
    assert x[3] == pytest.approx(5.58, abs=0.005)
    assert abs(x[4]) < 1e-12 and abs(x[5]) < 1e-12


def test_kinetic_energy_decays_without_input() -> None:
    model = simplified()
    x = np.array([0.0, 0.0, 0.3, 5.0, 0.8, 0.02])
    energies = [model.kinetic_energy(x)]
    for _ in range(20):
        x = integrate(model, x, np.zeros(2), t_end=5.0)
        energies.append(model.kinetic_energy(x))
    assert np.all(np.diff(energies) < 0)
    # energy balance: dE/dt = -nu^T D nu (C is skew-symmetric)
    d = model.spec.diagonal()
    x0 = np.array([0.0, 0.0, 0.3, 5.0, 0.8, 0.02])
    xdot = model.f(x0, np.zeros(2))
    e_dot = d.m11 * x0[3] * xdot[3] + d.m22 * x0[4] * xdot[4] + d.m33 * x0[5] * xdot[5]
    assert e_dot == pytest.approx(-(d.d11 * 25.0 + d.d22 * 0.64 + d.d33 * 0.0004), rel=1e-12)


def test_numpy_and_casadi_evaluations_agree() -> None:
    rng = np.random.default_rng(1)
    for name in vessel_names():
        model = VesselModel(get_vessel(name))
        xs, us, ws = ca.SX.sym("x", 6), ca.SX.sym("u", 2), ca.SX.sym("w", N_DISTURBANCES)
        expr = model.rhs(xs, us, ws)
        for _ in range(20):
            x, u, w = rng.normal(size=6), rng.normal(size=2) * 1e3, rng.normal(size=10)
            numeric = model.f(x, u, w)
            symbolic = np.asarray(ca.evalf(ca.substitute(
                expr, ca.vertcat(xs, us, ws), ca.DM(np.concatenate([x, u, w]))))).ravel()
            np.testing.assert_allclose(numeric, symbolic, rtol=1e-12, atol=1e-12)


def _full_from_diagonal(d: DiagonalParameters, m: float) -> FullParameters:
    return FullParameters(m=m, I_z=0.1 * d.m33, x_g=0.0, X_udot=m - d.m11, Y_vdot=m - d.m22,
                          Y_rdot=0.0, N_vdot=0.0, N_rdot=0.1 * d.m33 - d.m33, X_u=-d.d11,
                          Y_v=-d.d22, Y_r=0.0, N_v=0.0, N_r=-d.d33)


def test_full_model_reduces_to_simplified_without_extra_terms() -> None:
    diag = replace(get_vessel("abdelaal2018"), wind=get_vessel("abdelaal2018_full").wind)
    full = VesselSpec(name="reduced", geometry=diag.geometry,
                      dynamics=_full_from_diagonal(diag.diagonal(), 118e3), limits=diag.limits,
                      wind=diag.wind)
    a, b = VesselModel(diag), VesselModel(full)
    rng = np.random.default_rng(2)
    for _ in range(50):
        x = np.concatenate([rng.normal(size=3) * 100, rng.normal(size=3) * [3, 1, 0.05]])
        u = rng.normal(size=2) * [1e5, 1e5]
        w = np.zeros(N_DISTURBANCES)
        w[:3] = rng.normal(size=3) * 1e4
        w[DisturbanceIndex.WIND_NORTH:DisturbanceIndex.WIND_EAST + 1] = rng.normal(size=2) * 10
        w[DisturbanceIndex.FORCE_SURGE:] = rng.normal(size=3) * 1e3
        np.testing.assert_allclose(b.f(x, u, w), a.f(x, u, w), rtol=1e-9, atol=1e-12)


def test_full_model_current_drifts_a_passive_hull_with_the_water() -> None:
    model = VesselModel(get_vessel("abdelaal2018_full"))
    w = np.zeros(N_DISTURBANCES)
    w[DisturbanceIndex.CURRENT_NORTH], w[DisturbanceIndex.CURRENT_EAST] = 0.0, 1.0
    x = integrate(model, np.zeros(6), np.zeros(2), t_end=600.0, w=w)
    velocity_ned = np.array([np.cos(x[2]) * x[3] - np.sin(x[2]) * x[4],
                             np.sin(x[2]) * x[3] + np.cos(x[2]) * x[4]])
    np.testing.assert_allclose(velocity_ned, [0.0, 1.0], atol=1e-3)


def test_full_models_are_dissipative() -> None:
    for name in ("abdelaal2018_full", "cybership2"):
        model = VesselModel(get_vessel(name))
        scale = model.spec.geometry.length / 32.0
        x = np.array([0, 0, 0, 5.0 * np.sqrt(scale), 0.5 * np.sqrt(scale), 0.02 / np.sqrt(scale)])
        e0 = model.kinetic_energy(x)
        x = integrate(model, x, np.zeros(2), t_end=60.0, dt=0.05)
        assert model.kinetic_energy(x) < 0.5 * e0


def test_head_wind_retards_and_beam_wind_pushes_downwind() -> None:
    model = VesselModel(get_vessel("abdelaal2018_full"))
    x = np.array([0, 0, 0.0, 5.0, 0, 0])  # heading north
    w = np.zeros(N_DISTURBANCES)
    w[DisturbanceIndex.WIND_NORTH] = -15.0  # blowing towards the south: head wind
    assert model.f(x, np.zeros(2), w)[3] < model.f(x, np.zeros(2))[3]
    w[:] = 0
    w[DisturbanceIndex.WIND_EAST] = -15.0  # from the east (starboard), blowing west
    x_still = np.zeros(6)
    assert model.f(x_still, np.zeros(2), w)[4] < 0  # pushed to port


def test_bias_is_in_the_earth_frame() -> None:
    model = simplified()
    w = np.zeros(N_DISTURBANCES)
    w[DisturbanceIndex.B_EAST] = 1000.0
    # heading east: an eastward bias is a surge force
    xdot = model.f(np.array([0, 0, np.pi / 2, 0, 0, 0]), np.zeros(2), w)
    assert xdot[3] == pytest.approx(1000.0 / 120e3)
    assert abs(xdot[4]) < 1e-15


def test_bad_parameters_name_the_field() -> None:
    with pytest.raises(ConfigError, match=r"parameters\.m11"):
        DiagonalParameters(m11=-1.0, m22=1, m33=1, d11=1, d22=1, d33=1)
    with pytest.raises(ConfigError, match=r"geometry\.beam"):
        Geometry(length=10.0, beam=0.0)
    with pytest.raises(ConfigError, match=r"limits\.tau_u_min"):
        InputLimits(tau_u_min=5.0, tau_u_max=1.0, tau_r_min=-1.0, tau_r_max=1.0)
    with pytest.raises(ConfigError, match="unknown vessel 'titanic'"):
        get_vessel("titanic")
    with pytest.raises(DimensionError, match="x: expected 6"):
        simplified().f(np.zeros(5), np.zeros(2))


def test_actuator_saturates_and_lags() -> None:
    act = Actuator(InputLimits(-1.0, 2.0, -3.0, 3.0, time_constant_u=10.0))
    np.testing.assert_allclose(act.saturate([5.0, -7.0]), [2.0, -3.0])
    out = act.step([5.0, 1.0], dt=10.0)
    assert out[0] == pytest.approx(2.0 * (1 - np.exp(-1.0)))  # first-order lag, one T
    assert out[1] == pytest.approx(1.0)  # no lag on yaw
