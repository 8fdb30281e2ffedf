"""The COLREGs planner in its own process, so that the NMPC step never waits for it.

The child builds the same planner as the controller's (:func:`vesselmpc.sim.
planning_setup.build_planning` of the same scenario and known targets) and answers
each request ``(t, own_state, rows, new_targets, routes)`` with its decision and, with
``[intent]``, the targets it flagged and its plans along received routes (``routes``:
the targets' routes received since the last request, :mod:`vesselmpc.live.intent`). The planner
plans one sample ahead: once step ``k``'s command has left, the parent asks (if the
child is idle; requests never queue up) for the decision at ``t_{k+1}`` from the own
state the NMPC predicts then and the targets moved on at their velocities
(:meth:`PlannerProcess.ahead`), and step ``k + 1`` takes the decision that has
arrived by then, if any, else keeps the last
(:meth:`vesselmpc.sim.ship_controller.Controller.plan_elsewhere`). So a decision
steers from the step it was made for, as in ``vesselmpc run``, unless the planner
took longer than a sample. CasADi and
the planner's numpy would share one interpreter lock in threads; a process shares
nothing. The child ends when the parent closes the pipe or dies (end of file).
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import time
from collections.abc import Sequence
from multiprocessing.connection import Connection
from typing import Any

from vesselmpc.conventions import FloatArray
from vesselmpc.errors import VesselMPCError
from vesselmpc.guidance.base import Reference
from vesselmpc.planning.decision import Decision
from vesselmpc.planning.planner import ScenarioPlanner
from vesselmpc.planning.received_routes import Mismatch, ReceivedRoute, ReceivedRoutes
from vesselmpc.scenario.schema import Scenario
from vesselmpc.scenario.vessels import own_vessel
from vesselmpc.sim import build
from vesselmpc.sim.planning_setup import build_planning
from vesselmpc.sim.ship_controller import KnownTarget

NICE = 5
"""The planner's niceness above the step's: on a busy machine the step goes first."""


def _serve(conn: Connection, scenario: Scenario, known: Sequence[KnownTarget]) -> None:
    with contextlib.suppress(OSError, AttributeError):
        os.nice(NICE)
    reference: Reference = build.build_reference(scenario)
    setup = build_planning(scenario, own_vessel(scenario), reference, known)
    if setup is None:
        return
    received = None
    if scenario.intent is not None and scenario.intent.exchange:
        received = ReceivedRoutes(scenario.intent)
        setup.planner.received = received
    conn.send("ready")
    while True:
        try:
            request = conn.recv()
        except (EOFError, OSError):
            return
        if request is None:
            return
        t, own, rows, new, routes = request
        for target in new:
            setup.planner.add_target(target)
        if received is not None:
            for tid, route in routes:
                received.receive(tid, route)
        try:
            decision: Any = setup.planner.plan(t, own, rows)
        except Exception as exc:  # reported to the parent, which keeps the last plan
            decision = f"{type(exc).__name__}: {exc}"
        setup.planner.decisions.clear()  # the parent keeps what it uses
        conn.send((decision, {} if received is None else dict(received.mismatches),
                   {} if received is None else dict(received.used_steps)))


class PlannerProcess:
    """The planner's child process and the parent's side of it.

    Args:
        scenario: the controller's scenario.
        known: the targets the planner knows from the start.
        timeout: s to wait for the child to come up.
    """

    def __init__(self, scenario: Scenario, known: Sequence[KnownTarget],
                 timeout: float = 60.0) -> None:
        ctx = multiprocessing.get_context("spawn")
        self._conn, child = ctx.Pipe()
        self.process = ctx.Process(target=_serve, args=(child, scenario, list(known)),
                                   name="vesselmpc-planner", daemon=True)
        self.process.start()
        child.close()
        self._busy = False
        self._rows: FloatArray | None = None
        self._t_rows = 0.0
        self._planner: ScenarioPlanner | None = None
        self._sent_targets = len(known)
        self.requests = 0
        self.decisions = 0
        self.errors: list[str] = []
        self.wait_time = 0.0
        """Parent-side time spent handing requests over and taking decisions, s."""
        self._routes: dict[str, ReceivedRoute] = {}
        """The latest route of each target since the last request."""
        self.mismatches: dict[str, Mismatch] = {}
        """The targets the child flagged (``[intent]``), as of its last answer."""
        self.used_steps: dict[str, int] = {}
        """The child's plans along each target's received route."""
        if not self._conn.poll(timeout) or self._conn.recv() != "ready":
            self.close()
            raise VesselMPCError("live.planner: the planner process did not start (use "
                                 "live.planner = \"inline\" to plan within the step)")

    def decide(self, t: float, measured: FloatArray, rows: FloatArray,
               planner: ScenarioPlanner) -> Decision | None:
        """The decision that arrived since the last call (None: none); never blocks.
        Keeps this step's planner input for :meth:`ahead`."""
        start = time.perf_counter()
        latest: Decision | None = None
        while self._conn.poll():
            answer, mismatches, used = self._conn.recv()
            self._busy = False
            self.mismatches.update(mismatches)
            self.used_steps.update(used)
            if isinstance(answer, Decision):
                latest = answer
                self.decisions += 1
            else:
                self.errors.append(str(answer))
        self._rows = rows.copy()
        self._t_rows = t
        self._planner = planner
        self.wait_time += time.perf_counter() - start
        return latest

    def ahead(self, t_next: float, predicted: FloatArray) -> bool:
        """Ask for the decision of the next step at ``t_next`` (s) from the own state
        the NMPC predicts then and the targets of this step moved on at their
        velocities, if the child is idle (after the command has left: the step never
        waits). Returns whether it was asked."""
        if self._busy or self._rows is None or self._planner is None:
            return False
        start = time.perf_counter()
        rows = self._rows.copy()
        dt = t_next - self._t_rows
        rows[:, 0:2] += rows[:, 2:4] * dt
        new = self._planner.targets[self._sent_targets:]
        self._sent_targets = len(self._planner.targets)
        self._conn.send((t_next, predicted.copy(), rows, new, list(self._routes.items())))
        self._routes = {}
        self._busy = True
        self.requests += 1
        self.wait_time += time.perf_counter() - start
        return True

    def receive(self, target_id: str, route: ReceivedRoute) -> None:
        """A target's received route, for the child with the next request."""
        self._routes[target_id] = route

    def close(self) -> None:
        """Stop the child (asked, then terminated, then killed) and reap it."""
        with contextlib.suppress(OSError):
            self._conn.send(None)
        self._conn.close()
        self.process.join(2.0)
        if self.process.is_alive():
            self.process.terminate()
            self.process.join(2.0)
        if self.process.is_alive():
            self.process.kill()
            self.process.join()
