"""The own ship's whole controller, built from a scenario: observer, NMPC, COLREGs
planner and chart, stepped from the measured state and the target tracks.

:class:`Controller` is the controller side of :func:`vesselmpc.sim.runner.run_scenario`
(the closed loop calls :meth:`Controller.advance` every step) and, through
:mod:`vesselmpc`, the embedding API (:meth:`Controller.step`, docs/api.md): one object,
so that an embedded controller built from a scenario acts as ``vesselmpc run`` does.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike

from vesselmpc.colav.domains import Domain
from vesselmpc.colav.track import TargetTrack
from vesselmpc.control.controller import NMPCController
from vesselmpc.control.ocp import OcpDescription
from vesselmpc.control.result import ControlStep
from vesselmpc.conventions import FloatArray
from vesselmpc.errors import ConfigError
from vesselmpc.guidance.base import Reference
from vesselmpc.planning.chart_slots import ChartSlots
from vesselmpc.planning.decision import Decision
from vesselmpc.planning.planner import PlannerTarget, ScenarioPlanner
from vesselmpc.planning.slots import CollisionAvoidance
from vesselmpc.scenario.chart import scenario_field
from vesselmpc.scenario.schema import Scenario
from vesselmpc.scenario.vessels import own_vessel
from vesselmpc.sim import build
from vesselmpc.sim.planning_setup import PlanningSetup, build_planning
from vesselmpc.sim.step_result import (
    Counts,
    Plan,
    StepResult,
    StepStatus,
    frozen_array,
    status_of,
)
from vesselmpc.solver_output import capture_solver_output, count_messages

_FAR = 1e6  # m: where the planner is told a target not heard (yet) is


Decide = Callable[[float, FloatArray, FloatArray, ScenarioPlanner], "Decision | None"]
"""A planner elsewhere: ``(t, measured, rows, planner) -> decision or None``."""


class KnownTarget(Protocol):
    """A target the planner knows in advance: its id and domain (None: no avoidance)."""

    @property
    def id(self) -> str: ...

    @property
    def domain(self) -> Domain | None: ...


@dataclass(frozen=True)
class DeclaredTarget:
    """A :class:`KnownTarget` of the scenario's ``[[targets]]``."""

    id: str
    domain: Domain | None


def declared_targets(scenario: Scenario) -> list[DeclaredTarget]:
    """The scenario's ``[[targets]]`` as the planner knows them (id and domain)."""
    return [DeclaredTarget(cfg.id, build.target_domain(scenario, i))
            for i, cfg in enumerate(scenario.targets)]


class Controller:
    """The own ship's controller of ``scenario``, with exactly its settings.

    Args:
        scenario: a validated scenario (:func:`vesselmpc.load_scenario`); its
            ``[[targets]]`` (if any) are the targets the COLREGs planner knows from
            the start (by id; a track of a new id joins them at its first step).
        backend: solver backend name (default: ``controller.backend``).
        targets: the planner's targets (id and domain) in place of the scenario's
            (the closed loop's, e.g. those of an AIS recording).
        wall_clock_deadlines: let ``controller.step_budget_ms`` cut a step's work on
            the wall clock (a live ship); off by default, so that a step repeats to
            the bit whatever the machine's load.
        capture_output: keep what the solvers print while the controller is built
            (code generation) on :attr:`solver_output`; False leaves file descriptor
            1 alone (the caller captures it, as ``vesselmpc run`` does).
    """

    def __init__(self, scenario: Scenario, backend: str | None = None,
                 targets: Sequence[KnownTarget] | None = None,
                 wall_clock_deadlines: bool = False, capture_output: bool = True) -> None:
        self._output: list[str] = []
        self._messages = 0
        if not capture_output:
            self._build(scenario, backend, targets, wall_clock_deadlines)
            return
        with capture_solver_output() as printed:  # acados generates and compiles here
            self._build(scenario, backend, targets, wall_clock_deadlines)
        self._keep(printed.text)

    def _build(self, scenario: Scenario, backend: str | None,
               targets: Sequence[KnownTarget] | None, wall_clock_deadlines: bool) -> None:
        self.scenario = scenario
        self.backend = backend or scenario.controller.backend
        self.description: OcpDescription = build.build_description(scenario)
        self.reference: Reference = build.build_reference(scenario)
        observer = build.build_observer(scenario)
        known = declared_targets(scenario) if targets is None else targets
        self.avoidance: CollisionAvoidance | None = build.build_collision_avoidance(
            scenario, self.description)
        # planned mode: the COLREGs planner hands the NMPC a modified reference
        self.planning: PlanningSetup | None = build_planning(
            scenario, own_vessel(scenario), self.reference, known)
        followed = self.reference if self.planning is None else self.planning.reference
        field = scenario_field(scenario)
        self.charted: ChartSlots | None = None
        if field is not None and self.avoidance is not None and scenario.chart is not None:
            self.charted = ChartSlots(self.avoidance, self.description, field,
                                      scenario.chart.reach_m)
        self.nmpc: NMPCController = build.build_controller(
            scenario, self.description, self.backend, followed, observer,
            self.avoidance if self.charted is None else self.charted,
            wall_clock_deadlines=wall_clock_deadlines)
        self._ids = [tg.id for tg in known]
        self._known = set(self._ids)
        # the continuous observer integrates on measurements between the steps too
        self._fine = observer if scenario.controller.observer.type == "continuous" else None
        self._last_command = np.zeros(2)
        self.steps = 0
        self.decision: Decision | None = None
        """The COLREGs planner's latest decision in use (planned mode)."""
        self._decide: Decide | None = None

    def plan_elsewhere(self, decide: Decide) -> None:
        """Take the planner's decisions from ``decide(t, measured, rows, planner)``
        (a planner in its own process, :mod:`vesselmpc.live.planner_process`): it gets
        each step's planner input (``rows``: ``[north, east, v_north, v_east,
        heading]`` per known target, ``planner``: the local planner, whose
        ``targets`` lists them) and returns a decision that arrived since the last
        step, or None (the last one stays in use)."""
        self._decide = decide

    @property
    def sample_time(self) -> float:
        """The NMPC's sample time, s: call :meth:`step` this often."""
        return self.description.horizon.sample_time

    @property
    def solver_output(self) -> str:
        """What the solvers printed while the controller was built and during
        :meth:`step` calls (never on stdout)."""
        return "".join(self._output)

    def advance(self, t: float, measured: FloatArray,
                tracks: Sequence[TargetTrack]) -> ControlStep:
        """One step without capturing the solvers' output: the planner (planned mode)
        sees ``tracks`` (by id: a known target not heard is parked far away, a track
        of a new id becomes a known target from now on), then the NMPC solves. The
        closed loop's step; see :meth:`step`."""
        if self.planning is not None:
            for tr in tracks:
                if tr.id not in self._known:
                    self._learn(self.planning.planner, tr)
            by_id = {tr.id: tr for tr in tracks}
            rows = np.array([_planner_row(by_id.get(tid), i)
                             for i, tid in enumerate(self._ids)]).reshape(len(self._ids), 5)
            if self._decide is None:
                changed = self.planning.plan(t, measured, rows)
                self.decision = self.planning.planner.decisions[-1]
            else:  # a planner elsewhere: its latest decision, never waiting for one
                decision = self._decide(t, measured, rows, self.planning.planner)
                changed = decision is not None and self.planning.apply(decision)
                self.decision = decision or self.decision
            if changed:
                # a new manoeuvre: the NMPC's iterate starts from it (its hard domain
                # rows are then linearised on the side the planner chose)
                self.nmpc.restart_from_reference()
        step = self.nmpc.step(t, measured, targets=tracks)
        if self.charted is not None:
            self.charted.observe(t, step.solution.X, not step.fallback)
        self._last_command = step.tau
        self.steps += 1
        return step

    def _learn(self, planner: ScenarioPlanner, track: TargetTrack) -> None:
        """The planner plans for a target first seen now, from this step on."""
        dom = track.domain
        if dom is None:
            raise ConfigError(f"targets.{track.id}.domain", "required for collision avoidance")
        planner.add_target(PlannerTarget(track.id, dom.radius, dom.semi_major,
                                         dom.semi_minor))
        self._ids.append(track.id)
        self._known.add(track.id)

    def measure(self, times: ArrayLike, states: ArrayLike,
                applied: ArrayLike | None = None) -> None:
        """Measurements between two steps for a continuous observer (else ignored).

        Args:
            times: ``(m,)`` increasing times after the last step or measurement, s.
            states: ``(m, 6)`` measured states at those times.
            applied: ``(m, 2)`` the force delivered up to each time (a force sensor),
                N and N·m; default: the last command.
        """
        if self._fine is None:
            return
        t = np.asarray(times, dtype=float).reshape(-1)
        forces = (np.tile(self._last_command, (t.size, 1)) if applied is None
                  else np.asarray(applied, dtype=float))
        self._fine.update_many(t, states, forces)

    def step(self, t: float, state: ArrayLike,
             tracks: Sequence[TargetTrack] = ()) -> StepResult:
        """One control step at ``t`` (s) from the measured own state ``state``
        ``[x, y, psi, u, v, r]`` (NED, m, rad, m/s, rad/s) and the target tracks
        reported at ``t``; the solvers' output is kept, never printed.

        Raises:
            vesselmpc.ConfigError: a bad track, or tracks given to a controller
                without collision avoidance.
            vesselmpc.VesselMPCError: a state or time that is not plausible (a
                ``ValueError`` too; it names what is wrong).
        """
        with capture_solver_output() as printed:
            control = self.advance(float(t), np.array(state, dtype=float), list(tracks))
        self._keep(printed.text)
        return self._result(control, printed.text)

    def _keep(self, text: str) -> None:
        if text:
            self._output.append(text)
            self._messages += count_messages(text)

    def counts(self) -> Counts:
        """The counts since the controller was built."""
        n = self.nmpc
        return Counts(steps=self.steps, failures=n.failures,
                      last_resort_steps=n.last_resort_steps, boxed_in_steps=n.boxed_in_steps,
                      rescues=n.rescues, rescue_timeouts=n.rescue_timeouts,
                      qp_failures=n.qp_failures, budget_overruns=n.budget_overruns,
                      solver_messages=self._messages)

    def _result(self, control: ControlStep, printed: str) -> StepResult:
        sol = control.solution
        status = status_of(control)
        message = sol.message
        if status is StepStatus.FALLBACK:
            message = f"solve failed ({sol.message}): the previous plan applied"
        elif status is StepStatus.LAST_RESORT:
            message = f"solve failed ({sol.message}): the safe action applied"
        elif status is StepStatus.BOXED_IN:
            message = "no plan keeps the hard constraints: the safe action applied"
        decision = route = None
        if self.planning is not None:
            decision = self.decision
            route = frozen_array(self.planning.planner.route.waypoints)
        h = self.description.horizon
        plan = Plan(t=frozen_array(control.t + np.arange(h.steps + 1) * h.sample_time),
                    states=frozen_array(sol.X[:, :6]), inputs=frozen_array(sol.U),
                    decision=decision, route=route)
        return StepResult(t=control.t, command=frozen_array(control.tau), status=status,
                          message=message, plan=plan,
                          disturbance=frozen_array(control.b_hat),
                          solve_time=sol.solve_time, step_time=control.step_time,
                          iterations=sol.iterations, qp_failures=control.qp_failures,
                          constraint_slack=sol.constraint_slack, solver_output=printed,
                          counts=self.counts())


def _planner_row(track: TargetTrack | None, i: int) -> list[float]:
    """A target's ``[north, east, v_north, v_east, heading]`` for the planner; one not
    heard (yet) is parked far away at rest (labelled safe)."""
    if track is None:
        return [_FAR * (i + 1), _FAR, 0.0, 0.0, 0.0]
    return [*track.position, *track.velocity, track.heading]
