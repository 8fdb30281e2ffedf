"""What the controller sees: commanded input, measured (noisy, filtered) states."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from vesselmpc.errors import ConfigError
from vesselmpc.experiments.lag import Case, scenario_for
from vesselmpc.scenario import vessels
from vesselmpc.scenario.loader import load_scenario
from vesselmpc.scenario.schema import Scenario
from vesselmpc.sensors.suite import Sensors
from vesselmpc.sim import build, runner
from vesselmpc.sim.runner import run_scenario

SCENARIO = """
[scenario]
name = "sensed"
duration = 60.0

[reference]
type = "waypoints"
waypoints = [[0.0, 0.0], [2000.0, 0.0]]
speed = 5.0

[own_ship]
initial = {{ surge = 5.0 }}

[plant.actuator]
time_constant_u = 3.0
time_constant_r = 3.0

{extra}
"""


def _scenario(tmp_path: Any, extra: str = "") -> Scenario:
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO.format(extra=extra))
    return load_scenario(path)


class _Recorder:
    """Wraps the scenario's observer and records the inputs it is fed."""

    def __init__(self, inner: Any) -> None:
        self.inner = inner
        self.inputs: list[np.ndarray] = []

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)

    def update_many(self, times: Any, states: Any, inputs: Any) -> Any:
        self.inputs.append(np.asarray(inputs).copy())
        return self.inner.update_many(times, states, inputs)


def _observer_inputs(scenario: Scenario, monkeypatch: pytest.MonkeyPatch) -> tuple[Any, Any]:
    made: list[_Recorder] = []
    original = build.build_observer

    def recording(sc: Scenario) -> Any:
        obs = original(sc)
        made.append(_Recorder(obs))
        return made[-1]

    monkeypatch.setattr(runner.build, "build_observer", recording)
    record = run_scenario(scenario)
    return record, made[0].inputs


@pytest.mark.acados
def test_observer_gets_the_command_not_the_delivered_force(
        tmp_path: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    record, fed = _observer_inputs(_scenario(tmp_path), monkeypatch)
    for k, inputs in enumerate(fed):  # every feed of step k is that step's command
        np.testing.assert_array_equal(inputs, np.tile(record.tau[k], (len(inputs), 1)))
    # the plant delivered something else (lag 3 s): what a ship does not measure
    assert np.max(np.abs(record.fine_tau[:50] - record.tau[0])) > 1e4


@pytest.mark.acados
def test_a_declared_force_sensor_feeds_the_delivered_force(
        tmp_path: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    record, fed = _observer_inputs(_scenario(tmp_path, "[sensors]\nforce = true"), monkeypatch)
    first = fed[0]  # mean delivered force over each 0.5 s feed interval of step 0
    np.testing.assert_allclose(first[0], record.fine_tau[:5].mean(axis=0))
    assert np.max(np.abs(first - record.tau[0])) > 1e4


def test_sensors_section_is_validated(tmp_path: Any) -> None:
    sc = _scenario(tmp_path, "[sensors]\ngnss_std = 2.0\nheading_std_deg = 0.5\nseed = 4")
    assert sc.sensors.noisy and sc.sensors.seed == 4
    assert not Sensors().noisy
    with pytest.raises(ConfigError, match=r"sensors\.gnss_sdt"):
        _scenario(tmp_path, "[sensors]\ngnss_sdt = 2.0")
    with pytest.raises(ConfigError, match=r"sensors\.gnss_std"):
        _scenario(tmp_path, "[sensors]\ngnss_std = -1.0")
    with pytest.raises(ConfigError, match="discrete observer"):  # the force would be unused
        _scenario(tmp_path, "[sensors]\nforce = true\n[controller.observer]\n"
                            "type = 'discrete'")


def test_noise_is_seeded() -> None:
    x0 = np.array([10.0, 20.0, 0.5, 5.0, 0.0, 0.0])
    model = vessels.own_vessel(scenario_for(Case("straight", "nominal", 0.0, "off"), 100.0,
                                          "acados")).diagonal()
    readings = []
    for seed in (1, 1, 2):
        nav = Sensors(gnss_std=2.0, heading_std_deg=0.5, seed=seed).navigation(0.0, x0, model)
        readings.append(nav.measure(x0))
    np.testing.assert_array_equal(readings[0], readings[1])
    assert not np.allclose(readings[0], readings[2])
    assert np.std(np.array([readings[0][:2] - x0[:2]])) > 0


@pytest.mark.slow
@pytest.mark.acados
def test_noisy_tracking_stays_within_metres_without_chattering() -> None:
    """GNSS 2 m, heading 0.5 deg on the mismatched hull with 4 s lag (issue 12)."""
    noisy = scenario_for(Case("straight", "mismatch+", 4.0, "model", 2.0, 0.5), 600.0, "acados")
    record = run_scenario(noisy)
    tail = record.t >= 300.0
    err = np.hypot(*(record.x[tail, :2] - record.x_ref[tail, :2]).T)
    assert err.mean() < 3.0
    # no bang-bang: the mean input change per step is a small part of the input range
    steps = np.abs(np.diff(record.tau[tail], axis=0)).mean(axis=0)
    assert steps[0] < 0.15 * 360e3 and steps[1] < 0.15 * 800e3
    assert not record.fallback.any()


def _head_on_track(t: float) -> Any:
    from vesselmpc.colav.track import TargetTrack
    return TargetTrack("T1", [2000.0 - 5.0 * t, 0.0], [-5.0, 0.0])


def test_target_report_errors_are_seeded_biased_and_correlated() -> None:
    from vesselmpc.sensors.suite import TargetErrors
    errors = TargetErrors(course_std_deg=3.0, speed_std=0.2, course_bias_deg=2.0,
                          speed_bias=-0.5, correlation_time=60.0, seed=3)
    assert errors.active and not TargetErrors().active
    times = np.arange(0.0, 20000.0, 5.0)
    runs = []
    for seed in (3, 3, 4):
        reporter = TargetErrors(**{**errors.model_dump(), "seed": seed}).reporter()
        runs.append([reporter.report(t, _head_on_track(t)) for t in times])
    courses = np.degrees([np.unwrap([tr.course for tr in run]) for run in runs])
    np.testing.assert_array_equal(courses[0], courses[1])
    assert not np.allclose(courses[0], courses[2])
    course_err = (courses[0] - 180.0 + 180.0) % 360.0 - 180.0
    speed_err = np.array([tr.speed for tr in runs[0]]) - 5.0
    # bias and spread as configured (a long run of a 60 s Gauss-Markov process)
    assert np.mean(course_err) == pytest.approx(2.0, abs=0.5)
    assert np.std(course_err) == pytest.approx(3.0, rel=0.2)
    assert np.mean(speed_err) == pytest.approx(-0.5, abs=0.05)
    assert np.std(speed_err) == pytest.approx(0.2, rel=0.2)
    # correlated: consecutive reports 5 s apart differ far less than the spread
    assert np.std(np.diff(course_err)) < 0.5 * np.std(course_err)
    # the heading turns with the reported course, the position is the true one
    np.testing.assert_allclose([tr.heading for tr in runs[0]],
                               [tr.course for tr in runs[0]], atol=1e-9)
    np.testing.assert_allclose(runs[0][7].position, _head_on_track(times[7]).position)


def test_target_manoeuvres_and_errors_in_the_schema(tmp_path: Any) -> None:
    target = ("[collision]\n[own_ship.domain]\nradius = 40.0\n[[targets]]\nid = 'T1'\n"
              "north = 2000.0\neast = 0.0\ncourse_deg = 180.0\nspeed = 5.0\n")
    sc = _scenario(tmp_path, target + "[[targets.manoeuvres]]\nt_s = 50.0\n"
                   "course_change_deg = 30.0\nspeed_factor = 1.2\n"
                   "[sensors.targets]\ncourse_std_deg = 2.0\n")
    assert sc.targets[0].manoeuvres[0].course_change_deg == 30.0
    assert sc.sensors.targets.course_std_deg == 2.0
    assert sc.collision is not None and sc.collision.robust.enabled
    ship = build.build_targets(sc)[0]
    rows = ship.kinematics([0.0, 200.0])
    assert math.degrees(rows[1, 4]) == pytest.approx(180.0 + 30.0 - 360.0)
    with pytest.raises(ConfigError, match=r"targets\.0\.manoeuvres\.0\.rate_deg_s"):
        _scenario(tmp_path, target + "[[targets.manoeuvres]]\nt_s = 5.0\nrate_deg_s = 0.0\n")
    with pytest.raises(ConfigError, match="in order of t_s"):
        _scenario(tmp_path, target + "[[targets.manoeuvres]]\nt_s = 50.0\n"
                  "[[targets.manoeuvres]]\nt_s = 10.0\n")
    with pytest.raises(ConfigError, match=r"collision\.robust\.max_margn"):
        _scenario(tmp_path, target.replace("[collision]\n", "[collision.robust]\n"
                                           "max_margn = 3.0\n"))


def test_own_ship_planner_gets_the_robust_margin(tmp_path: Any) -> None:
    from vesselmpc.planning.robust import RobustMargin
    target = ("[collision]\n[own_ship.domain]\nradius = 40.0\n[[targets]]\nid = 'T1'\n"
              "north = 2000.0\neast = 0.0\ncourse_deg = 180.0\nspeed = 5.0\n")
    for extra, expected in (("", RobustMargin()), ("[collision.robust]\nenabled = false\n",
                                                   RobustMargin(enabled=False))):
        sc = _scenario(tmp_path, target.replace("[collision]\n", "[collision]\n" + extra)
                       if extra else target)
        description = build.build_description(sc)
        avoidance = build.build_collision_avoidance(sc, description)
        assert avoidance is not None and avoidance.robust == expected
