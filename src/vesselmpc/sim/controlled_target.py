"""A target ship with an NMPC of its own (``controller = "nmpc"`` in a scenario).

The target is simulated like the own ship: its own plant, its own NMPC tracking a
straight course (or its waypoints), and, with ``avoid``, collision avoidance with
respect to the own ship (constant-velocity prediction, its own COLREGs classifier). It
sees the own ship exactly as the own ship sees it: position and velocity now.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike

from vesselmpc.colav.domains import Domain
from vesselmpc.colav.track import TargetTrack
from vesselmpc.control.ocp import OcpDescription
from vesselmpc.control.result import ControlStep
from vesselmpc.conventions import FloatArray, StateIndex, velocity_ned
from vesselmpc.sim.plant import Simulator
from vesselmpc.targets.motion import KinematicsColumn, kinematics_track


class TargetController(Protocol):
    """What drives a controlled target: an NMPC
    (:class:`~vesselmpc.control.controller.NMPCController`) or a whole vesselmpc
    controller (:class:`~vesselmpc.sim.planned_target.PlannedShip`); ``planner`` is
    None when it does not avoid the own ship."""

    @property
    def planner(self) -> object | None: ...

    @property
    def description(self) -> OcpDescription: ...

    def step(self, t: float, x: FloatArray,
             targets: Sequence[TargetTrack] = ()) -> ControlStep: ...


def state_row(x: FloatArray) -> FloatArray:
    """``[north, east, v_north, v_east, heading]`` of a ship state (:class:`KinematicsColumn`)."""
    psi = float(x[StateIndex.PSI])
    v = velocity_ned(psi, float(x[StateIndex.U]), float(x[StateIndex.V]))
    return np.array([x[StateIndex.X], x[StateIndex.Y], v[0], v[1], psi])


@dataclass(eq=False)
class ControlledTarget:
    """A target driven by its own NMPC; it logs its fine-grid track as it goes.

    ``length`` and ``beam`` in m; ``controller`` has a planner exactly when the target
    avoids the own ship.
    """

    id: str
    length: float
    beam: float
    domain: Domain | None
    controller: TargetController
    simulator: Simulator
    _t: list[float] = field(init=False, repr=False)
    _rows: list[FloatArray] = field(init=False, repr=False)
    _acted: float = field(init=False, default=-math.inf, repr=False)
    last_step: ControlStep | None = field(init=False, default=None, repr=False)
    """The NMPC's last step (its predicted trajectory: :meth:`planned_track`)."""

    def __post_init__(self) -> None:
        self._t = [self.simulator.t]
        self._rows = [state_row(self.simulator.state)]

    def step(self, t: float, own_ship: TargetTrack, duration: float) -> None:
        """Act at ``t`` seeing the own ship as ``own_ship``, then sail ``duration`` s.

        The controller acts once per its sample time: called more often (``vesselmpc
        sil`` advances the world on the plant's fine grid), the target sails on with
        its last command until the next sample is due."""
        ts = self.controller.description.horizon.sample_time
        if self.last_step is None or t >= self._acted + ts - 1e-6:
            x = self.simulator.state.copy()
            seen = (own_ship,) if self.controller.planner is not None else ()
            self.last_step = self.controller.step(t, x, targets=seen)
            self._acted = t
        segment = self.simulator.advance(self.last_step.tau, duration)
        for tk, xk in zip(segment.t[1:], segment.x[1:], strict=True):
            self._t.append(float(tk))
            self._rows.append(state_row(xk))

    def planned_track(self) -> tuple[FloatArray, FloatArray] | None:
        """The NMPC's last predicted trajectory: stage times (s) and north/east
        ``(N+1, 2)`` (m); None before the first step (what the target broadcasts with
        ``[intent]``)."""
        if self.last_step is None:
            return None
        stages = np.asarray(self.last_step.solution.X)[:, :2]
        ts = self.controller.description.horizon.sample_time
        times = self.last_step.t + ts * np.arange(stages.shape[0], dtype=float)
        return np.asarray(times, dtype=float), stages.copy()

    def kinematics(self, t: ArrayLike) -> FloatArray:
        """Rows ``[north, east, v_north, v_east, heading]`` at times ``t`` (logged track,
        linearly interpolated; the heading unwrapped)."""
        times = np.atleast_1d(np.asarray(t, dtype=float))
        track = np.array(self._rows)
        track[:, KinematicsColumn.HEADING] = np.unwrap(track[:, KinematicsColumn.HEADING])
        grid = np.array(self._t)
        return np.stack([np.interp(times, grid, track[:, c]) for c in KinematicsColumn], axis=1)

    def track(self, t: float) -> TargetTrack:
        """What the target reports at time ``t`` (s)."""
        return kinematics_track(self.id, self.kinematics(t)[0], self.length, self.beam,
                                self.domain)
