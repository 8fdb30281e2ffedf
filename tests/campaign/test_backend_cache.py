"""The campaign's per-process backend cache: one solver object per controller."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, ClassVar

import pytest

from vesselmpc.campaign import backend_cache
from vesselmpc.control.backends import register_backend
from vesselmpc.control.ocp import OcpDescription
from vesselmpc.paths import resolve_scenario
from vesselmpc.scenario.loader import load_scenario
from vesselmpc.sim import build
from vesselmpc.sim.controlled_target import ControlledTarget

PROBE = "cache_probe"


class ProbeBackend:
    """Cheap stand-in for a solver: remembers its options and counts resets."""

    name = PROBE
    rescue_options: ClassVar[dict[str, Any]] = {"mode": "rescue"}

    def __init__(self, description: OcpDescription, **options: Any) -> None:
        self.description = description
        self.options = options
        self.resets = 0

    def reset(self) -> None:
        self.resets += 1


@pytest.fixture
def cached() -> Iterator[str]:
    register_backend(PROBE, ProbeBackend)
    backend_cache.clear_cache()
    yield backend_cache.cached_backend_name(PROBE)
    backend_cache.clear_cache()


def _controllers(name: str) -> list[Any]:
    # a crossing whose stand-on target runs its own NMPC with avoidance, sailing the own
    # ship's vessel: its OCP has the same digest as the own ship's
    scenario = load_scenario(resolve_scenario("crossing_circle"), [
        "targets.0.controller=nmpc", "targets.0.avoid=true"])
    description = build.build_description(scenario)
    targets = build.build_targets(scenario, name)
    avoidance = build.build_collision_avoidance(scenario, description)
    own = build.build_controller(scenario, description, name, build.build_reference(scenario),
                                 None, avoidance)
    (target,) = targets
    assert isinstance(target, ControlledTarget)
    assert target.controller.description.digest() == description.digest()
    return [own, target.controller]


def test_controllers_in_one_run_get_their_own_solvers(cached: str) -> None:
    with backend_cache.run_session():
        own, target = _controllers(cached)
        objects = [own.backend, own.rescue, target.backend, target.rescue]
        # before the fix the target got the own ship's solver and rescue solver: two
        # controllers overwrote each other's warm starts
        assert len({id(b) for b in objects}) == 4
        assert own.rescue.options == target.rescue.options == {"mode": "rescue"}
        assert own.backend.options == target.backend.options == {}


def test_solvers_are_reused_across_runs_after_a_reset(cached: str) -> None:
    with backend_cache.run_session():
        first = _controllers(cached)
    built = backend_cache.cache_stats()["built"]
    with backend_cache.run_session():
        second = _controllers(cached)
    stats = backend_cache.cache_stats()
    assert stats["built"] == built  # nothing new was built for the second run
    assert stats["leased"] == 0
    before = {id(c.backend) for c in first} | {id(c.rescue) for c in first}
    after = {id(c.backend) for c in second} | {id(c.rescue) for c in second}
    assert before == after
    assert all(c.backend.resets >= 1 for c in second)  # handed out reset: starts cold
