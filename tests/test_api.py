"""The public API (docs/api.md): its names, their documentation, and the embedded
controller against ``vesselmpc run`` of the same scenario."""

from __future__ import annotations

import ast
import dataclasses
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import vesselmpc

ROOT = Path(__file__).resolve().parents[1]


def test_public_names_are_documented() -> None:
    names = vesselmpc.__all__
    assert len(names) >= 5
    text = (ROOT / "docs" / "api.md").read_text()
    headings = {name for line in text.splitlines() if line.startswith("### ")
                for name in re.findall(r"`([A-Za-z_]+)", line)}
    assert set(names) <= headings, set(names) - headings
    assert "semantic versioning" in text
    for name in names:  # each resolves
        assert getattr(vesselmpc, name) is not None
    assert sorted(vesselmpc._PUBLIC) == sorted(set(names) - {"__version__"})


def test_examples_use_only_the_public_api() -> None:
    for example in sorted((ROOT / "examples").glob("*.py")):
        tree = ast.parse(example.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            else:
                continue
            inner = [n for n in names if n.startswith("vesselmpc.")]
            assert not inner, f"{example.name} imports {inner}"
            if isinstance(node, ast.ImportFrom) and node.module == "vesselmpc":
                assert {a.name for a in node.names} <= set(vesselmpc.__all__)


def test_import_is_light() -> None:
    code = ("import sys, vesselmpc; print(sorted(m for m in ('numpy', 'casadi', "
            "'vesselmpc.sim', 'vesselmpc.api', 'pydantic') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=60).stdout
    assert out.strip() == "[]"


def test_unknown_attribute() -> None:
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        _ = vesselmpc.nope  # type: ignore[attr-defined]


def test_load_scenario_sources(tmp_path: Path) -> None:
    by_name = vesselmpc.load_scenario("tracking_circle", ["scenario.duration=60"])
    assert by_name.scenario.duration == 60.0
    data = by_name.model_dump(mode="json", exclude_unset=True)
    from_dict = vesselmpc.load_scenario(data, ["controller.observer.enabled=false"])
    assert not from_dict.controller.observer.enabled
    assert vesselmpc.load_scenario(by_name) is by_name
    again = vesselmpc.load_scenario(by_name, ["scenario.duration=30"])
    assert again.scenario.duration == 30.0 and by_name.scenario.duration == 60.0
    with pytest.raises(vesselmpc.ConfigError, match=r"--set controller\.horizn=3"):
        vesselmpc.load_scenario(data, ["controller.horizn=3"])
    bad = {**data, "controller": {"horizon": {"steps": -3}}}
    with pytest.raises(vesselmpc.ConfigError) as err:
        vesselmpc.load_scenario(bad)
    assert err.value.field.startswith("controller.horizon")


def _embedded(scenario: vesselmpc.Scenario, steps: int,
              config: vesselmpc.Scenario | None = None
              ) -> tuple[np.ndarray, np.ndarray, list[vesselmpc.StepResult]]:
    """A user's loop: the controller (of ``config``, default the scenario) against the
    scenario's own plant, the observer fed every ``measurement_interval`` s as
    ``vesselmpc run`` feeds it."""
    controller = vesselmpc.Controller(scenario if config is None else config)
    plant = vesselmpc.Plant(scenario)
    every = round(scenario.controller.observer.measurement_interval / scenario.plant.dt)
    xs, taus, results = [], [], []
    for _ in range(steps):
        t, x = plant.t, plant.state
        result = controller.step(t, x, plant.tracks())
        segment = plant.advance(result.command)
        idx = np.arange(every, len(segment.t), every)
        if idx.size == 0 or idx[-1] != len(segment.t) - 1:
            idx = np.append(idx, len(segment.t) - 1)
        controller.measure(segment.t[idx], segment.x[idx])
        xs.append(x)
        taus.append(result.command)
        results.append(result)
    return np.array(xs), np.array(taus), results


@pytest.mark.acados
@pytest.mark.parametrize(("name", "duration"), [("multi_target", 150.0),
                                                ("tracking_circle_disturbed", 60.0)])
def test_embedding_matches_run(name: str, duration: float,
                               capfd: pytest.CaptureFixture[str]) -> None:
    scenario = vesselmpc.load_scenario(name, [f"scenario.duration={duration}"])
    expected = vesselmpc.run(scenario)
    capfd.readouterr()
    x, tau, results = _embedded(scenario, len(expected.record.t))
    assert capfd.readouterr().out == ""  # a step prints nothing
    np.testing.assert_array_equal(x, expected.record.x)
    np.testing.assert_array_equal(tau, expected.record.tau)
    np.testing.assert_array_equal([r.disturbance for r in results], expected.record.b_hat)
    np.testing.assert_array_equal([r.plan.states for r in results],
                                  expected.record.predicted_x)
    last = results[-1]
    assert last.counts.steps == len(results)
    assert last.counts.failures == expected.summary["fallback_steps"]
    planned = scenario.collision is not None and scenario.collision.mode == "planned"
    assert (last.plan.decision is not None) == planned
    assert (last.plan.route is not None) == planned
    if planned:
        assert last.plan.decision is not None
        assert set(last.plan.decision.situations) == {"T1", "T2", "T3"}


@pytest.mark.acados
def test_targets_first_seen_in_a_step_are_planned_for() -> None:
    """A configuration without ``[[targets]]``: the planner takes each new track id
    as a known target, and acts as with the targets declared (their domains are
    the own ship's, as the tracks' are)."""
    scenario = vesselmpc.load_scenario("multi_target", ["scenario.duration=100"])
    data = scenario.model_dump(mode="json", exclude_unset=True)
    del data["targets"]
    config = vesselmpc.load_scenario(data)
    x_declared, tau_declared, _ = _embedded(scenario, 20)
    x, tau, results = _embedded(scenario, 20, config)
    np.testing.assert_array_equal(x, x_declared)
    np.testing.assert_array_equal(tau, tau_declared)
    decision = results[-1].plan.decision
    assert decision is not None and set(decision.situations) == {"T1", "T2", "T3"}


@pytest.mark.acados
def test_step_result(capfd: pytest.CaptureFixture[str]) -> None:
    scenario = vesselmpc.load_scenario("tracking_circle", ["scenario.duration=10"])
    controller = vesselmpc.Controller(scenario)
    state = scenario.own_ship.initial.vector()
    result = controller.step(0.0, state)
    assert capfd.readouterr().out == ""
    assert result.status is vesselmpc.StepStatus.OK
    assert result.message
    assert result.command.shape == (2,) and not result.command.flags.writeable
    n = scenario.controller.horizon.steps
    assert result.plan.states.shape == (n + 1, 6) and result.plan.inputs.shape == (n, 2)
    np.testing.assert_allclose(result.plan.t, np.arange(n + 1) * controller.sample_time)
    assert result.plan.decision is None  # no collision avoidance
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.status = vesselmpc.StepStatus.FALLBACK  # type: ignore[misc]
    track = vesselmpc.TargetTrack("T1", position=[500.0, 0.0], velocity=[-4.0, 0.0])
    with pytest.raises(vesselmpc.ConfigError, match="targets"):
        controller.step(5.0, state, [track])
    with pytest.raises(vesselmpc.VesselMPCError, match="shape"):
        controller.step(5.0, [0.0, 0.0, 0.0])
    assert controller.counts().steps == 1
