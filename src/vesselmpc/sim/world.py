"""The simulated world of a scenario: the own ship's plant and the target ships.

:class:`Plant` is the plant side of :func:`vesselmpc.sim.runner.run_scenario` and,
through :mod:`vesselmpc`, a stand-in ship for an embedded controller (docs/api.md).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Sequence

import numpy as np
from numpy.typing import ArrayLike

from vesselmpc.ais.replay import RecordedTarget
from vesselmpc.colav.track import TargetTrack
from vesselmpc.conventions import FloatArray
from vesselmpc.models.parameters import VesselSpec
from vesselmpc.scenario.schema import Scenario
from vesselmpc.sim import build
from vesselmpc.sim.controlled_target import ControlledTarget
from vesselmpc.sim.planned_target import world_targets
from vesselmpc.sim.plant import Segment, Simulator
from vesselmpc.solver_output import capture_solver_output
from vesselmpc.targets.motion import TargetShip

WorldTarget = TargetShip | ControlledTarget | RecordedTarget


class Plant:
    """The own ship (plant vessel, environment, actuator) and the targets of
    ``scenario``, as ``vesselmpc run`` simulates them.

    Args:
        scenario: a validated scenario.
        backend: solver backend of the targets that have their own NMPC (default:
            ``controller.backend``).
        targets: in place of the scenario's targets (e.g. an AIS recording's).
        capture_output: keep what the targets' solvers print on
            :attr:`solver_output`; False leaves file descriptor 1 alone (the caller
            captures it, as ``vesselmpc run`` does).
    """

    def __init__(self, scenario: Scenario, backend: str | None = None,
                 targets: Sequence[WorldTarget] | None = None,
                 capture_output: bool = True) -> None:
        self._capture = capture_output
        self.solver_output = ""
        """What the targets' solvers printed (with ``capture_output``)."""
        with self._captured():
            self._build(scenario, backend, targets)

    @contextlib.contextmanager
    def _captured(self) -> Iterator[None]:
        if not self._capture:
            yield
            return
        with capture_solver_output() as printed:
            yield
        self.solver_output += printed.text

    def _build(self, scenario: Scenario, backend: str | None,
               targets: Sequence[WorldTarget] | None) -> None:
        setup = build.build_plant(scenario)
        self.simulator: Simulator = setup.simulator
        self.spec: VesselSpec = setup.spec
        self.targets: Sequence[WorldTarget] = (
            world_targets(scenario, backend or scenario.controller.backend)
            if targets is None else targets)
        self.sample_time = scenario.controller.horizon.sample_time
        self._avoids = build.domain_shape(scenario) is not None
        self._own_domain = build.own_domain(scenario)
        self._controlled = [tg for tg in self.targets if isinstance(tg, ControlledTarget)]

    @property
    def t(self) -> float:
        """The plant's time, s."""
        return self.simulator.t

    @property
    def state(self) -> FloatArray:
        """The own ship's true state ``[x, y, psi, u, v, r]`` (a copy; NED, m, rad,
        m/s, rad/s)."""
        return self.simulator.state.copy()

    def tracks(self) -> list[TargetTrack]:
        """The targets as reported now, seen directly (no AIS link, no sensor errors);
        none when the scenario has no collision avoidance."""
        if not self._avoids:
            return []
        t = self.simulator.t
        return [tg.track(t) for tg in self.targets]

    def advance(self, command: ArrayLike, duration: float | None = None) -> Segment:
        """Apply ``command`` ``[tau_u, tau_r]`` (N, N·m) for ``duration`` s (default:
        one sample time); the targets with their own NMPC act first, seeing the own
        ship now. Returns the fine-grid segment (``t``, ``x``, delivered ``tau``, ``w``)."""
        dt = self.sample_time if duration is None else float(duration)
        if self._controlled:
            geometry = self.spec.geometry
            own = TargetTrack.from_vessel_state("own ship", self.simulator.state.copy(),
                                                geometry.length, geometry.beam,
                                                self._own_domain)
            with self._captured():
                for tg in self._controlled:
                    tg.step(self.simulator.t, own, dt)
        return self.simulator.advance(np.asarray(command, dtype=float), dt)
