"""``vesselmpc live``: the own ship's controller on the live clock, on NMEA 0183.

Each step ``k`` runs at ``t_k = k * sample_time`` on the live clock
(:mod:`vesselmpc.live.clock`) from the latest readings, dead-reckoned to ``t_k``
(:mod:`vesselmpc.nmea.own_ship`), and the AIS tracks then (nearest first, at most
``live.max_targets`` within ``live.target_range``); its command leaves first, then
the orders, the route and the alarms (:mod:`vesselmpc.live.bridge`). The COLREGs
planner runs in its own process (:mod:`vesselmpc.live.planner_process`): the step
uses its latest decision and never waits. With ``[intent]`` the targets' route
messages go to the planner and the own route out (:mod:`vesselmpc.live.intent`).

Timing: a step waits for the position fix of its own time (GNSS time ``t_k``), at
most until ``t_k`` plus half the deadline on the live clock, then dead-reckons the
last one; its latency is from the arrival of the fix it used to its command leaving
the last socket. A step's deadline is ``live.deadline`` after the arrival of its
fix (``t_k + live.deadline`` on the live clock without it), except for the first
step of a run, the solver's cold start with its warm-up iterations (as
``controller.step_budget_ms`` leaves it out; its figures are reported apart, as
``first_step_ms`` in ``vesselmpc run``):
a watchdog sends the last valid plan's input one sample on (``$PVMC,CMD`` code
``F``) when the step has not answered by then; every step whose command leaves
after its deadline is a deadline miss, counted and logged, and so is every step
skipped because the loop fell a whole sample behind.

Faults: no position fix for ``live.fix_timeout`` s raises the sensor-lost alarm
(the state is dead-reckoned); after ``live.dead_reckoning`` s the fail-safe
(``controller.safe_action``: hold the heading at reduced speed, or stop) is applied
with its alarm, until fixes return; the NMPC then restarts from the reference.
AIS targets not heard for ``live.target_stale`` s are dropped. A state the
controller refuses (implausible) gets the fail-safe for that step, counted.

The run directory gets ``nmea.log`` (every sentence in and out), ``steps.jsonl``
(one line per step: what ``vesselmpc sil`` records), ``live.log`` (events),
``live_state.json`` (the clock's start, for ``--resume``) and ``summary.json``.
"""

from __future__ import annotations

import gc
import json
import math
import sys
import threading
import time
from collections import deque
from dataclasses import replace
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from vesselmpc.colav.track import TargetTrack
from vesselmpc.control.result import ControlStep
from vesselmpc.conventions import FloatArray
from vesselmpc.errors import VesselMPCError
from vesselmpc.guidance import WaypointReference
from vesselmpc.live.bridge import Bridge
from vesselmpc.live.clock import DAY, LiveClock
from vesselmpc.live.intent import live_intent
from vesselmpc.live.planner_process import PlannerProcess
from vesselmpc.live.sockets import LineInputs, LineOutputs, SentenceLog
from vesselmpc.live.steps import percentiles_ms, step_row
from vesselmpc.models.vessel import VesselModel
from vesselmpc.nmea import orders
from vesselmpc.nmea.reader import MAX_LINE, NmeaReader
from vesselmpc.planning.decision import Decision
from vesselmpc.planning.route import Route
from vesselmpc.scenario.live import LiveConfig
from vesselmpc.scenario.schema import Scenario
from vesselmpc.sim import build
from vesselmpc.sim.ship_controller import Controller, declared_targets
from vesselmpc.sim.step_result import status_of

LATENCY_SAMPLES = 100_000
"""Latencies kept for the percentiles (the latest; the maximum is of all)."""
_FIXES = ("GGA", "RMC", "VDO")
SWITCH_INTERVAL = 1e-3
"""s: how long a Python thread may hold the interpreter while another waits (the
input thread against the step; Python's default is 5 ms)."""
FIX_TOLERANCE = 1e-3
"""s: a fix stamped this close before a step's time is the step's fix."""


class LiveRuntime:
    """One live run; :meth:`run` until ``stop`` is set (or ``duration`` s pass).

    Args:
        scenario: the controller's configuration (its ``[live]``, else the defaults).
        run_dir: where the logs go (created).
        time_factor: live seconds per wall second between fixes (1 on a ship).
        backend: solver backend (default ``controller.backend``).
        resume: take the clock's start from ``run_dir/live_state.json``.
    """

    def __init__(self, scenario: Scenario, run_dir: Path, time_factor: float = 1.0,
                 backend: str | None = None, resume: bool = False) -> None:
        self.cfg = scenario.live or LiveConfig()
        self.scenario = scenario
        self.run_dir = run_dir
        run_dir.mkdir(parents=True, exist_ok=True)
        start = None
        state_file = run_dir / "live_state.json"
        if resume and state_file.exists():
            start = float(json.loads(state_file.read_text())["start_utc"])
        self.clock = LiveClock(time_factor, start)
        self.reader = NmeaReader(scenario.frame(), self.cfg.tracker())
        self._lock = threading.Lock()
        self._fixed = threading.Event()
        self._new_fix = False
        self._day: float | None = None
        """Midnight UTC (POSIX s) of the run's start date (:meth:`_ais_epoch`)."""
        self._fix_done: tuple[float, float] = (-math.inf, 0.0)
        """Live time and arrival (``time.monotonic()``) of the last fix read whole."""
        self.outputs = LineOutputs(self.cfg.outputs)
        self.forward = LineOutputs(self.cfg.forward)
        self.log = SentenceLog(run_dir / "nmea.log")
        self._events: TextIO = (run_dir / "live.log").open("a", encoding="utf-8")
        self._steps: TextIO = (run_dir / "steps.jsonl").open("a", encoding="utf-8")
        self.inputs = LineInputs(self.cfg.inputs, self._line, self.cfg.max_line_rate,
                                 self._batch_done)
        self.ctl = Controller(scenario, backend, wall_clock_deadlines=True,
                              capture_output=False)  # the command captures fd 1
        self.planner: PlannerProcess | None = None
        if self.ctl.planning is not None and self.cfg.planner == "process":
            self.planner = PlannerProcess(scenario, declared_targets(scenario))
            self.ctl.plan_elsewhere(self.planner.decide)
        desc = self.ctl.description
        self._law = scenario.controller.safe_action.law(VesselModel(desc.vessel))
        self._bounds = (np.array(desc.limits.lower), np.array(desc.limits.upper))
        self.bridge = Bridge(scenario.frame(), self._route(), self.cfg.route_interval,
                             self.cfg.alarm_interval)
        self._declared = {self.cfg.first_mmsi + i: (tg.id, build.target_domain(scenario, i))
                          for i, tg in enumerate(scenario.targets)}
        self._own_domain = build.own_domain(scenario)
        self.intent = live_intent(scenario, self.cfg.own_station(), self.ctl.planning,
                                  self.planner, lambda m: self._declared.get(m, (str(m),))[0])
        if self.intent is None:
            self.bridge.alarms.pop("intent_mismatch")
        self.latencies: deque[float] = deque(maxlen=LATENCY_SAMPLES)
        self.step_times: deque[float] = deque(maxlen=LATENCY_SAMPLES)
        self.max_latency = 0.0
        self.first_step: dict[str, float | None] = {}
        """The first step's latency and step time, ms (the cold start)."""
        self.counts = {"steps": 0, "deadline_misses": 0, "skipped_steps": 0,
                       "late_fallbacks": 0, "fail_safe_steps": 0, "dead_reckoning_steps": 0,
                       "refused_states": 0, "before_start": 0}
        self._last_plan: FloatArray | None = None
        self._fail_safe = False
        self._next_status = -math.inf
        self._last_latency = 0.0
        self._targets = 0
        self._miss_until = -math.inf
        self.labels: dict[str, list[tuple[float, str]]] = {}
        """The planner's label per target as its decisions changed them."""
        self.decision_changes: list[dict[str, Any]] = []
        self._seen_decision: Decision | None = None

    def _route(self) -> Route | None:
        if self.ctl.planning is not None:
            return self.ctl.planning.planner.route
        ref = self.ctl.reference
        return Route(ref.waypoints) if isinstance(ref, WaypointReference) else None

    def event(self, text: str) -> None:
        """One line in ``live.log``."""
        self._events.write(f"{time.time():.3f} {text}\n")
        self._events.flush()

    # --- the input thread -------------------------------------------------------
    def _line(self, line: bytes, wall: float) -> None:
        with self._lock:
            started = self.clock.started
            t = self.clock.now(wall) if started else 0.0
            if not started and line.lstrip()[:1] == b"!":
                self.counts["before_start"] += 1  # no time base for AIS yet
                self.reader.counts.lines += 1
            else:
                ais = started and line.lstrip()[:1] in (b"!", b"\\")
                kind = self.reader.feed(line, t, self._ais_epoch() + t if ais else 0.0, wall)
                if kind in _FIXES:
                    own = self.reader.own
                    t_fix = self.clock.fix(None if kind == "VDO" else own.utc, wall)
                    if own.position is not None:
                        own.position = (own.position[0], own.position[1], t_fix)
                    if not started:
                        self._started()
                    self._new_fix = True
        self.log.write("<", [line], wall)
        if self.cfg.forward and len(line) <= MAX_LINE and line.isascii():
            self.forward.send([line.decode("ascii").rstrip()])

    def _ais_epoch(self) -> float:
        """UTC (POSIX s) of live time 0, the AIS side's clock (route messages code a
        date): the date of the first RMC read (the host's date without one) and the
        clock's start time of day."""
        if self._day is None:
            own = self.reader.own.date
            self._day = own if own is not None else math.floor(time.time() / DAY) * DAY
        return self._day + (self.clock.start_utc or 0.0)

    def _batch_done(self) -> None:
        """The sentences read together are in: a new fix wakes the step loop."""
        if self._new_fix:
            self._new_fix = False
            with self._lock:
                position = self.reader.own.position
                self._fix_done = (position[2] if position is not None else -math.inf,
                                  self.reader.own.fix_wall or 0.0)
            self._fixed.set()

    def _started(self) -> None:
        (self.run_dir / "live_state.json").write_text(json.dumps(
            {"start_utc": self.clock.start_utc}))
        self.event(f"clock started at UTC {self.clock.start_utc}")

    # --- the step loop ----------------------------------------------------------
    def run(self, stop: threading.Event, duration: float | None = None) -> dict[str, Any]:
        """Step until ``stop`` is set or the live clock passes ``duration`` s."""
        # the input thread hands the interpreter back to the step within 1 ms
        previous = sys.getswitchinterval()
        sys.setswitchinterval(SWITCH_INTERVAL)
        self.inputs.start()
        self.event("listening on " + ", ".join(self.cfg.inputs))
        ts = self.ctl.sample_time
        k: int | None = None
        try:
            while not stop.is_set():
                with self._lock:
                    started = self.clock.started
                    now = self.clock.now(time.monotonic()) if started else None
                if now is None:
                    stop.wait(0.02)
                    continue
                if duration is not None and now >= duration:
                    break
                if k is None:  # the step on the grid now (a fresh start: step 0)
                    k = math.floor(now / ts + 1e-9)
                    if now - k * ts > self.cfg.deadline / 2:
                        k += 1
                wait = self._wait(k * ts)
                if wait > 0.0:
                    self._status(now)
                    self._fixed.wait(min(wait, 0.02))
                    self._fixed.clear()
                    continue
                if now > (k + 1) * ts:  # fell a whole sample behind: skip to now
                    skipped = math.floor(now / ts) - k
                    self.counts["skipped_steps"] += skipped
                    self.counts["deadline_misses"] += skipped
                    self.event(f"steps {k}..{k + skipped - 1} skipped: the loop fell behind")
                    k += skipped
                self._step(k, k * ts)
                k += 1
        finally:
            sys.setswitchinterval(previous)
            summary = self.close()
        return summary

    def _wait(self, t: float) -> float:
        """Wall s to wait before the step at ``t``: until the fix of ``t`` has come
        (GNSS time ``t``; the step's latency and deadline count from its arrival), at
        most until the clock reads ``t`` plus half the deadline (then the step
        dead-reckons the last fix, its deadline counted from ``t``)."""
        if self._fix_done[0] >= t - FIX_TOLERANCE:
            return 0.0
        return max(0.0, self.clock.wall_at(t + self.cfg.deadline / 2) - time.monotonic())

    def _snapshot(self, t: float) -> tuple[FloatArray | None, float, float, list[TargetTrack]]:
        with self._lock:
            own = self.reader.own
            state = own.state(t)
            age = own.fix_age(t)
            fix_wall = own.fix_wall or time.monotonic()
            tracks = self._tracks(t, state) if state is not None else []
            routes = self.reader.ais.decoder.take_routes()  # never piling up
            if self.intent is not None:
                tracker = self.reader.ais.tracker
                self.intent.take(routes, self._ais_epoch(),
                                 lambda mmsi: tracker.track(mmsi) is not None)
        return state, math.inf if age is None else age, fix_wall, tracks

    def _tracks(self, t: float, state: FloatArray) -> list[TargetTrack]:
        if self.ctl.avoidance is None:
            return []
        now = self._ais_epoch() + t
        near = []
        for track in self.reader.ais.tracker.tracks(now):
            dist = float(np.hypot(*(track.position - state[:2])))
            if dist <= self.cfg.target_range:
                near.append((dist, track))
        near.sort(key=lambda pair: pair[0])
        out = []
        for _, track in near[:self.cfg.max_targets]:
            tid, domain = self._declared.get(int(track.id), (track.id, self._own_domain))
            out.append(replace(track, id=tid, domain=domain))
        return out

    def _step(self, k: int, t: float) -> None:
        gc.disable()  # no collection between the fix and the command: it runs after
        try:
            self._timed_step(k, t)
        finally:
            gc.enable()

    def _timed_step(self, k: int, t: float) -> None:
        begun = time.monotonic()
        fix_t, fix_wall = self._fix_done
        deadline = self.clock.wall_at(t + self.cfg.deadline)
        if fix_t >= t - FIX_TOLERANCE:
            deadline = fix_wall + self.cfg.deadline / self.clock.time_factor
        warm_up = self.counts["steps"] == 0  # the cold start, before the loop runs
        if warm_up:
            deadline = math.inf
        fired = threading.Event()
        watchdog = threading.Timer(max(0.0, min(deadline - time.monotonic(), 1e6)),
                                   self._late, args=(k, t, fired))
        watchdog.daemon = True
        if not warm_up:
            watchdog.start()
        state, age, fix_wall, tracks = self._snapshot(t)
        snapped = time.monotonic()
        control: ControlStep | None = None
        status = "fail_safe"
        lost = age > self.cfg.fix_timeout
        if state is None:
            tau = np.zeros(2)
        elif age > self.cfg.dead_reckoning:
            tau = self._fail_safe_input(state, k, "no position fix for "
                                        f"{age:.1f} s")
        else:
            if self._fail_safe:
                self._fail_safe = False
                self._law.end()
                self.ctl.nmpc.restart_from_reference()
                self.event(f"step {k}: fixes are back, the controller resumes")
            try:
                control = self.ctl.advance(t, state, tracks)
            except VesselMPCError as exc:
                tau = self._fail_safe_input(state, k, f"state refused: {exc}")
                self.counts["refused_states"] += 1
            else:
                tau = control.tau
                status = status_of(control).value
                self._last_plan = control.solution.U.copy()
                if lost:
                    self.counts["dead_reckoning_steps"] += 1
        watchdog.cancel()
        stepped = time.monotonic()
        decision = self.ctl.decision
        alarms = self.bridge.alarms
        alarms["sensor_lost"] = lost
        alarms["fail_safe"] = self._fail_safe
        alarms["engaged"] = decision is not None and decision.manoeuvring
        cmd = orders.Command(t, k, float(tau[0]), float(tau[1]), status)
        lines = self.bridge.step_sentences(
            cmd, None if control is None else control.solution.X, decision, state)
        sent = self.outputs.send(lines)
        gc.enable()
        if decision is not None and decision is not self._seen_decision:
            self._take(decision)
        intent_lines: list[str] = []
        if self.intent is not None:  # a flagged target's alarm; the own plan out
            alarms["intent_mismatch"], intent_lines, events = self.intent.step(t, tracks)
            for text in events:
                self.event(f"step {k}: {text}")
            intent_lines += self.intent.sentences(t, decision, self._ais_epoch())
        late = sent > deadline
        if late:
            self.counts["deadline_misses"] += 1
            self._miss_until = t + self.cfg.alarm_interval
            self.event(f"step {k}: deadline missed by {(sent - deadline) * 1e3:.1f} ms")
        alarms["deadline"] = t < self._miss_until
        alarm_lines = (intent_lines + self.bridge.later_sentences(t, decision)
                       + self.bridge.alarm_sentences(t, self.clock.utc(t)))
        if alarm_lines:
            self.outputs.send(alarm_lines)
        if self.planner is not None and control is not None:  # the next step's decision
            self.planner.ahead(t + self.ctl.sample_time, control.solution.X[1, :6])
        self.log.write(">", lines + alarm_lines, sent)
        self.counts["steps"] += 1
        self._targets = len(tracks)
        latency = sent - fix_wall
        self._last_latency = latency
        if warm_up:
            self.first_step = {"latency_ms": latency * 1e3, "step_ms": None if control is None
                               else control.step_time * 1e3}
        elif state is not None and age <= self.cfg.fix_timeout:
            self.latencies.append(latency)
            self.max_latency = max(self.max_latency, latency)
        if control is not None and not warm_up:
            self.step_times.append(control.step_time)
        self._record(k, t, state, tau, status, control, latency, late or fired.is_set(),
                     {"wake": begun - fix_wall, "snapshot": snapped - begun,
                      "controller": stepped - snapped, "send": sent - stepped})
        self._status(t)

    def _take(self, decision: Decision) -> None:
        """Keep a new decision's labels and, when the behaviour changed, the decision."""
        previous = self._seen_decision
        self._seen_decision = decision
        for tid, label in decision.situations.items():
            history = self.labels.setdefault(tid, [])
            if not history or history[-1][1] != label:
                history.append((decision.t, label))
        key = (decision.course_offset, decision.speed_factor, decision.reason.split(" (")[0])
        if previous is None or key != (previous.course_offset, previous.speed_factor,
                                       previous.reason.split(" (")[0]):
            self.decision_changes.append(decision.record())

    def _fail_safe_input(self, state: FloatArray, k: int, why: str) -> FloatArray:
        if not self._fail_safe:
            self.event(f"step {k}: fail-safe ({why})")
        self._fail_safe = True
        self.counts["fail_safe_steps"] += 1
        return self._law.input(state, *self._bounds)

    def _late(self, k: int, t: float, fired: threading.Event) -> None:
        """The watchdog: the last valid plan's input one sample on."""
        fired.set()
        plan = self._last_plan
        tau = plan[min(1, len(plan) - 1)] if plan is not None else np.zeros(2)
        line = orders.command(orders.Command(t, k, float(tau[0]), float(tau[1]), "fallback"))
        sent = self.outputs.send([line])
        self.log.write(">", [line], sent)
        self.counts["late_fallbacks"] += 1

    def _record(self, k: int, t: float, state: FloatArray | None, tau: FloatArray,
                status: str, control: ControlStep | None, latency: float, late: bool,
                phases: dict[str, float]) -> None:
        """One line of ``steps.jsonl`` (:func:`~vesselmpc.live.steps.step_row`)."""
        row = step_row(k, t, state, tau, status, control, latency, late, phases,
                       self.ctl.reference.states(np.array([t]))[0])
        self._steps.write(json.dumps(row, allow_nan=True) + "\n")

    def _status(self, t: float) -> None:
        if t < self._next_status:
            return
        self._next_status = t + self.cfg.status_interval
        mode = ("S" if self._fail_safe else "D" if self.bridge.alarms["sensor_lost"]
                else "C")
        c = self.reader.counts
        line = orders.status(t, self.counts["steps"], mode, self.counts["deadline_misses"],
                             self._last_latency * 1e3, self._targets, c.lines,
                             c.malformed + c.bad_checksum + c.over_long,
                             self.inputs.counts.dropped,
                             0 if self.intent is None else len(self.intent.routes.mismatches))
        self.log.write(">", [line], self.outputs.send([line]))

    def summary(self) -> dict[str, Any]:
        """Counts, latencies and the inputs' and planner's accounts."""
        with self._lock:
            reader = self.reader
            stats = reader.ais.tracker.stats
            out: dict[str, Any] = {
                **self.counts,
                "latency_ms": {**percentiles_ms(self.latencies), "max": self.max_latency * 1e3
                               if self.latencies else None},
                "step_ms": percentiles_ms(self.step_times),
                "first_step": dict(self.first_step),
                "inputs": {**reader.counts.as_dict(), "dropped": self.inputs.counts.dropped,
                           "connections": self.inputs.counts.connections,
                           "refused": self.inputs.counts.refused},
                "own_ship": vars(reader.own.counts).copy(),
                "ais": reader.ais.counts.as_dict(),
                "tracker": {"tracks": len(reader.ais.tracker), "evicted": stats.evicted,
                            "dropped_stale": stats.dropped_stale,
                            "rejected": stats.rejected},
                "outputs_lost": self.outputs.lost,
                "controller": vars(self.ctl.counts()).copy(),
            }
        if self.intent is not None:
            out["intent"] = self.intent.summary([tg.id for tg in self.scenario.targets])
        if self.planner is not None:
            out["planner"] = {"requests": self.planner.requests,
                              "decisions": self.planner.decisions,
                              "errors": len(self.planner.errors)}
        return out

    def close(self) -> dict[str, Any]:
        """Stop the planner and the inputs, write the summary, flush the logs."""
        if self.planner is not None:
            self.planner.close()
        self.inputs.close()
        summary = self.summary()
        (self.run_dir / "summary.json").write_text(json.dumps(summary, indent=1))
        (self.run_dir / "planner.json").write_text(json.dumps(
            {"labels": self.labels, "decisions": self.decision_changes}, indent=1))
        self.event("stopped")
        self.outputs.close()
        self.forward.close()
        self.log.close()
        self._steps.close()
        self._events.close()
        return summary
