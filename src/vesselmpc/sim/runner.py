"""The closed loop: plant simulator, controller and observer driven step by step."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from vesselmpc.ais.link import AisLink, HeardTarget, seen_targets
from vesselmpc.ais.replay import RecordedTarget
from vesselmpc.conventions import FloatArray, StateIndex
from vesselmpc.planning.planner import ScenarioPlanner
from vesselmpc.planning.slots import SITUATION_CODES, SITUATION_LABELS
from vesselmpc.scenario.schema import Scenario
from vesselmpc.scenario.vessels import own_vessel
from vesselmpc.sim import build
from vesselmpc.sim.intent import broadcast_plans, build_exchange
from vesselmpc.sim.recording import SimulationRecord, TargetInfo, label_codes
from vesselmpc.sim.ship_controller import Controller
from vesselmpc.sim.world import Plant

Progress = Callable[[int, int], None]


class Traffic(Protocol):
    """Targets that reach the controller through an AIS receiver (a recording)."""

    @property
    def targets(self) -> Sequence[RecordedTarget]: ...

    def heard(self, t: float) -> list[HeardTarget]: ...

    def summary(self) -> dict[str, int]: ...


@dataclass
class StepLog:
    """The per-step and fine-grid lists of a run, as :func:`assemble_record` takes them."""

    t: list[float] = field(default_factory=list)
    x: list[FloatArray] = field(default_factory=list)
    x_ref: list[FloatArray] = field(default_factory=list)
    tau: list[FloatArray] = field(default_factory=list)
    b_hat: list[FloatArray] = field(default_factory=list)
    solve_time: list[float] = field(default_factory=list)
    step_time: list[float] = field(default_factory=list)
    status: list[int] = field(default_factory=list)
    iterations: list[int] = field(default_factory=list)
    fallback: list[bool] = field(default_factory=list)
    rescued: list[bool] = field(default_factory=list)
    last_resort: list[bool] = field(default_factory=list)
    boxed_in: list[bool] = field(default_factory=list)
    qp_failures: list[int] = field(default_factory=list)
    rescue_timeout: list[bool] = field(default_factory=list)
    envelope_violation: list[float] = field(default_factory=list)
    bound_violation: list[float] = field(default_factory=list)
    constraint_slack: list[float] = field(default_factory=list)
    predicted_x: list[FloatArray] = field(default_factory=list)
    predicted_u: list[FloatArray] = field(default_factory=list)
    situation: list[list[int]] = field(default_factory=list)
    side_active: list[list[bool]] = field(default_factory=list)
    track_age: list[list[float]] = field(default_factory=list)
    track_reports: list[list[int]] = field(default_factory=list)
    fine_t: list[FloatArray] = field(default_factory=list)
    fine_x: list[FloatArray] = field(default_factory=list)
    fine_tau: list[FloatArray] = field(default_factory=list)
    fine_w: list[FloatArray] = field(default_factory=list)


def run_scenario(scenario: Scenario, backend: str | None = None,
                 progress: Progress | None = None,
                 traffic: Traffic | None = None,
                 wall_clock_deadlines: bool = False) -> SimulationRecord:
    """Simulate ``scenario`` in closed loop; returns everything recorded.

    Args:
        scenario: a validated scenario.
        backend: solver backend name (default: the scenario's ``controller.backend``).
        progress: called as ``progress(step, total)`` after every step.
        traffic: recorded targets seen through a receiver (``vesselmpc replay``),
            instead of the scenario's targets.
        wall_clock_deadlines: let ``controller.step_budget_ms`` cut a step's work on the
            wall clock, as the live runtime does (benchmarks); off by default, so that a
            simulation repeats to the bit whatever the machine's load (docs/determinism.md).
    """
    backend_name = backend or scenario.controller.backend
    world = Plant(scenario, backend_name, None if traffic is None else traffic.targets,
                  capture_output=False)  # the caller captures (vesselmpc run)
    sim = world.simulator
    targets = world.targets
    # the controller side: observer, NMPC, the COLREGs planner (planned mode), the chart
    ctl = Controller(scenario, backend_name, targets, wall_clock_deadlines=wall_clock_deadlines,
                     capture_output=False)  # the caller captures (vesselmpc run)
    description, reference, avoidance = ctl.description, ctl.reference, ctl.avoidance
    planning, charted = ctl.planning, ctl.charted
    link: Traffic | AisLink | None = traffic
    if traffic is None and avoidance is not None:
        link = build.build_link(scenario, targets)
    inflation = None if scenario.target_link is None else scenario.target_link.inflation()
    # [intent]: the vesselmpc ships broadcast their plans, the planner uses the targets'
    exchange = None if traffic is not None else build_exchange(
        scenario, targets, link if isinstance(link, AisLink) else None,
        None if planning is None else planning.planner)
    obs_cfg = scenario.controller.observer
    feed_every = max(1, round(obs_cfg.measurement_interval / sim.dt))
    # What the controller and observer get: the measured state (the plant's own, or the
    # navigation filter's under sensor noise) and the commanded input; the delivered
    # force only when a force sensor is declared.
    sensors = scenario.sensors
    navigation = None
    if sensors.noisy:
        declared = scenario.own_ship.actuator
        navigation = sensors.navigation(
            sim.t, sim.state, own_vessel(scenario).diagonal(),
            None if declared is None else build.actuator_dynamics(declared))
    last_command = np.zeros(2)
    reporter = sensors.targets.reporter() if sensors.targets.active else None

    ts = description.horizon.sample_time
    # measured against the scenario's envelope even when the OCP does not impose it
    # (the source's setting), so the summary shows what the ship did
    envelope = scenario.controller.envelope
    tau_r_bounds = (description.limits.tau_r_min, description.limits.tau_r_max)
    n_steps = max(1, int(np.floor(scenario.scenario.duration / ts + 1e-9)))
    log = StepLog()
    for k in range(n_steps):
        t = sim.t
        x = sim.state.copy()
        measured = x if navigation is None else navigation.estimate(t, last_command)
        ages = [0.0] * len(targets)
        reports = [0] * len(targets)
        if link is not None:  # the targets as the AIS receiver has them
            heard = link.heard(t)
            by_id = {h.track.id: h for h in heard}
            ages = [by_id[tg.id].age if tg.id in by_id else np.nan for tg in targets]
            reports = [by_id[tg.id].reports if tg.id in by_id else 0 for tg in targets]
            seen = seen_targets(heard, targets, inflation)
        else:
            seen = world.tracks()
        if reporter is not None:  # what ARPA/AIS report, with their errors
            seen = [reporter.report(t, track) for track in seen]
        if exchange is not None:  # the routes arrived by now, to the planner
            exchange.receive(t)
        step = ctl.advance(t, measured, seen)  # the planner sees what the NMPC sees
        segment = world.advance(step.tau, ts)
        if exchange is not None and planning is not None:  # the plans of time t go out
            broadcast_plans(exchange, t, planning.planner, targets)
        idx = np.arange(feed_every, len(segment.t), feed_every)
        if idx.size == 0 or idx[-1] != len(segment.t) - 1:
            idx = np.append(idx, len(segment.t) - 1)
        last_command = step.tau
        if navigation is not None:  # the model-aided filter predicts with the NDO's b_hat
            navigation.filter.bias = step.b_hat
        feed_x = segment.x[idx] if navigation is None else navigation.follow(
            segment.t, segment.x, idx, step.tau)
        # a force sensor's reading averaged over each feed interval
        applied = (np.array([segment.tau[a:b].mean(axis=0) for a, b in
                             zip(np.concatenate([[0], idx[:-1]]), idx, strict=True)])
                   if sensors.force else None)
        ctl.measure(segment.t[idx], feed_x, applied)
        log.t.append(t)
        log.x.append(x)
        log.x_ref.append(reference.states(np.array([t]))[0])
        log.tau.append(step.tau)
        log.b_hat.append(step.b_hat)
        log.solve_time.append(step.solution.solve_time)
        log.step_time.append(step.step_time)
        log.status.append(step.solution.status)
        log.iterations.append(step.solution.iterations)
        log.fallback.append(step.fallback)
        previous = log.tau[-2] if len(log.tau) > 1 else None
        log.envelope_violation.append(envelope.violation(
            x, step.tau, previous, float(log.x_ref[-1][StateIndex.U]), tau_r_bounds, ts))
        log.rescued.append(step.rescued)
        log.last_resort.append(step.last_resort)
        log.boxed_in.append(step.boxed_in)
        log.qp_failures.append(step.qp_failures)
        log.rescue_timeout.append(step.rescue_timeout)
        log.bound_violation.append(step.bound_violation)
        log.constraint_slack.append(step.solution.constraint_slack)
        log.predicted_x.append(step.solution.X[:, :6])  # without a lagged model's forces
        log.predicted_u.append(step.solution.U)
        log.track_age.append(ages)
        log.track_reports.append(reports)
        if avoidance is not None:  # per scenario target; one not heard (yet) is "safe"
            state = avoidance.state
            order = {tr.id: i for i, tr in enumerate(seen)}
            log.situation.append([SITUATION_CODES[state.situations[order[tg.id]]]
                                  if tg.id in order else 0 for tg in targets])
            log.side_active.append([state.side_active[order[tg.id]] if tg.id in order
                                    else False for tg in targets])
        else:
            log.situation.append([0] * len(targets))
            log.side_active.append([False] * len(targets))
        last = k == n_steps - 1
        end = None if last else -1
        log.fine_t.append(segment.t[:end])
        log.fine_x.append(segment.x[:end])
        log.fine_tau.append(segment.tau[:end])
        log.fine_w.append(segment.w[:end])
        if progress is not None:
            progress(k + 1, n_steps)

    # ONE label per target, the one that drove the decisions: the planner's in planned
    # mode (the NMPC's own classifier, which sets its side constraints, is kept apart)
    history = (planning.planner.history() if planning is not None
               else {} if avoidance is None else avoidance.history())
    return assemble_record(
        scenario, backend_name, log, world, history, planned=planning is not None,
        ais=None if link is None else link.summary(),
        planner={} if planning is None else _planner_log(planning.planner),
        chart={} if charted is None else {"obstacle_escape_steps": charted.escape_steps,
                                          "obstacle_escape_stages": charted.escape_stages},
        intent=None if exchange is None else exchange.record())


def assemble_record(scenario: Scenario, backend_name: str, log: StepLog, world: Plant,
                    history: dict[str, list[tuple[float, str]]], planned: bool,
                    ais: dict[str, int] | None, planner: dict[str, Any],
                    chart: dict[str, Any],
                    intent: dict[str, Any] | None = None) -> SimulationRecord:
    """The record of a run from its step log and world (``vesselmpc run`` and
    ``vesselmpc sil``): ``history`` the label per target (the planner's in planned
    mode, which then gives the ``situation`` codes; else the NMPC's codes of the log);
    ``intent`` the intent exchange's record (None without ``[intent]``)."""
    sim = world.simulator
    targets = world.targets
    description = build.build_description(scenario)
    ts = description.horizon.sample_time
    n_steps = len(log.t)
    fine_t = np.concatenate(log.fine_t)
    own_domain = build.own_domain(scenario)
    targets_fine = (np.stack([tgt.kinematics(fine_t) for tgt in targets]) if targets
                    else np.zeros((0, fine_t.size, 5)))
    t_arr = np.array(log.t)
    limits = description.limits
    nmpc_codes = np.array(log.situation, dtype=np.int64).reshape(n_steps, len(targets))
    codes = (label_codes(history, [tg.id for tg in targets], t_arr) if planned
             else nmpc_codes)
    return SimulationRecord(
        name=scenario.scenario.name, backend=backend_name,
        scenario=scenario.model_dump(mode="json"),
        t=t_arr, x=np.array(log.x), x_ref=np.array(log.x_ref), tau=np.array(log.tau),
        b_hat=np.array(log.b_hat), b_true=sim.environment.bias(t_arr).T,
        solve_time=np.array(log.solve_time), step_time=np.array(log.step_time),
        status=np.array(log.status, dtype=np.int64),
        iterations=np.array(log.iterations, dtype=np.int64),
        fallback=np.array(log.fallback, dtype=bool),
        rescued=np.array(log.rescued, dtype=bool),
        last_resort=np.array(log.last_resort, dtype=bool),
        boxed_in=np.array(log.boxed_in, dtype=bool),
        qp_failures=np.array(log.qp_failures, dtype=np.int64),
        rescue_timeout=np.array(log.rescue_timeout, dtype=bool),
        envelope_violation=np.array(log.envelope_violation),
        bound_violation=np.array(log.bound_violation),
        constraint_slack=np.array(log.constraint_slack),
        predicted_x=np.array(log.predicted_x), predicted_u=np.array(log.predicted_u),
        situation=codes, nmpc_situation=nmpc_codes,
        side_active=np.array(log.side_active, dtype=bool).reshape(n_steps, len(targets)),
        track_age=np.array(log.track_age, dtype=float).reshape(n_steps, len(targets)),
        track_reports=np.array(log.track_reports, dtype=np.int64).reshape(n_steps,
                                                                          len(targets)),
        fine_t=fine_t, fine_x=np.concatenate(log.fine_x), fine_tau=np.concatenate(log.fine_tau),
        fine_w=np.concatenate(log.fine_w), targets_fine=targets_fine, sample_time=ts,
        limits={"tau_u_min": limits.tau_u_min, "tau_u_max": limits.tau_u_max,
                "tau_r_min": limits.tau_r_min, "tau_r_max": limits.tau_r_max},
        own={"vessel": scenario.own_ship.vessel, "plant": world.spec.name,
             "length": world.spec.geometry.length, "beam": world.spec.geometry.beam,
             "domain": None if own_domain is None else own_domain.as_dict()},
        targets=[TargetInfo(id=tg.id, length=tg.length, beam=tg.beam,
                            domain=tg.domain)
                 for tg in targets],
        domain=None if description.collision is None else description.collision.domain.value,
        situation_labels=list(SITUATION_LABELS),
        situation_history=history,
        safety_distance=0.0 if scenario.collision is None else scenario.collision.safety_distance,
        ais=ais, intent=intent, planner=planner, chart=chart,
    )




def _planner_log(planner: ScenarioPlanner) -> dict[str, Any]:
    """The planner's decisions (only where the behaviour or reason changed), its labels
    and its compute time per step (s: wall and CPU) with the step times (s)."""
    changes = []
    last: tuple[float, float, str] | None = None
    for d in planner.decisions:
        key = (d.course_offset, d.speed_factor, d.reason.split(" (")[0])
        if key != last:
            changes.append(d.record())
            last = key
    return {"decisions": changes, "labels": planner.history(),
            "t": [d.t for d in planner.decisions],
            "compute_time": [d.compute_time for d in planner.decisions],
            "cpu_time": [d.cpu_time for d in planner.decisions],
            "course": [d.course for d in planner.decisions],
            "route": planner.route.waypoints.tolist(), "route_speed": planner.route_speed}
