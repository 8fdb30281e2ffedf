"""Intent exchange in the live runtime (``[intent]``; docs/live.md, docs/intent.md).

In: the route-information messages that arrive with the AIS traffic (``!AIVDM`` type 8
DAC 1 FI 27, and type 6 FI 28 addressed to the own MMSI; one addressed to another
station, or from a ship not in the track table, is counted and ignored) become the
targets' received routes, checked and used by the planner's own code
(:class:`~vesselmpc.planning.received_routes.ReceivedRoutes`, as ``vesselmpc run``
does): in the planner process, the routes go with its requests and
its flags come back with its decisions. A target flagged (it left its route) raises
the alarm ``intent_mismatch`` while it is among the tracks, a ``TXT`` and a line in
``live.log``.

Out (``exchange = true``): the own ship's planned route, when due
(:class:`~vesselmpc.sim.intent.RouteSender`: the period, at once on a new decision or
a plan of another shape), as ``BBM`` (message 8) and ``ABM`` (message 6, one per
``addressed_to``) sentences for the own transponder (:mod:`vesselmpc.nmea.binary`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

from vesselmpc.ais.route_info import RouteIntent
from vesselmpc.colav.track import TargetTrack
from vesselmpc.geodesy import LocalFrame
from vesselmpc.live.planner_process import PlannerProcess
from vesselmpc.nmea import orders
from vesselmpc.nmea.binary import route_sentences
from vesselmpc.planning.decision import Decision
from vesselmpc.planning.received_routes import IntentSettings, ReceivedRoutes
from vesselmpc.scenario.schema import Scenario
from vesselmpc.sim.intent import RouteSender, decided_plan, received_route
from vesselmpc.sim.planning_setup import PlanningSetup


class LiveIntent:
    """The exchange of one live run.

    Args:
        settings: the ``[intent]`` section.
        frame: the local frame.
        own_mmsi: the own station's MMSI (what an addressed message must name).
        target_id: the target id of an MMSI (as the tracks are named).
        planner: the planner process (None: the planner runs inline and reads
            :attr:`routes` itself).
    """

    def __init__(self, settings: IntentSettings, frame: LocalFrame, own_mmsi: int,
                 target_id: Callable[[int], str], planner: PlannerProcess | None) -> None:
        self.settings = settings
        self.frame = frame
        self.own_mmsi = own_mmsi
        self._target_id = target_id
        self._planner = planner
        self.routes = ReceivedRoutes(settings)
        """The received routes (inline: the planner's; with a planner process its
        flags and counts as the child reports them)."""
        self.sender = RouteSender(settings, frame, own_mmsi, math.nan)
        self.counts = {"routes_received": 0, "not_addressed": 0, "not_tracked": 0,
                       "own_echo": 0, "messages_sent": 0, "sentences_sent": 0}
        self.announced: set[str] = set()
        """The flagged targets already reported (log, TXT)."""

    def take(self, routes: Sequence[tuple[float, RouteIntent]], start_utc: float,
             tracked: Callable[[int], bool]) -> None:
        """The route messages decoded since the last step (``(received UTC s, route)``)
        to the planner; ``start_utc`` is the live clock's 0; ``tracked``: whether an
        MMSI is in the AIS track table (a route from a ship not tracked could not be
        checked: it is counted and dropped, so the routes kept stay bounded)."""
        for received_utc, intent in routes:
            if intent.mmsi == self.own_mmsi:
                self.counts["own_echo"] += 1
                continue
            if not intent.is_for(self.own_mmsi):
                self.counts["not_addressed"] += 1
                continue
            if not tracked(intent.mmsi):
                self.counts["not_tracked"] += 1
                continue
            tid = self._target_id(intent.mmsi)
            route = received_route(intent, received_utc, self.frame, start_utc)
            self.routes.receive(tid, route)
            if self._planner is not None:
                self._planner.receive(tid, route)
            self.counts["routes_received"] += 1

    def step(self, t: float, tracks: Sequence[TargetTrack]) -> tuple[bool, list[str], list[str]]:
        """After a step at ``t`` (s): whether the mismatch alarm is active (a flagged
        target among ``tracks``), the ``TXT`` of newly flagged targets and their
        ``live.log`` lines."""
        if self._planner is not None:
            self.routes.mismatches.update(self._planner.mismatches)
            self.routes.used_steps.update(self._planner.used_steps)
        lines: list[str] = []
        events: list[str] = []
        for tid, mismatch in self.routes.mismatches.items():
            if tid in self.announced:
                continue
            self.announced.add(tid)
            text = (f"{tid} left its broadcast route at {mismatch.t:.0f} s: "
                    f"{mismatch.cross_track:.0f} m off, {mismatch.time_error:+.0f} s; "
                    "predicted from its motion")
            lines += orders.txt(text, ident=2)
            events.append(f"intent mismatch: {text}")
        active = any(tr.id in self.routes.mismatches for tr in tracks)
        return active, lines, events

    def sentences(self, t: float, decision: Decision | None, start_utc: float) -> list[str]:
        """The own plan's BBM/ABM sentences when due."""
        if decision is None:
            return []
        self.sender.epoch = start_utc
        out: list[str] = []
        for intent in self.sender.compose(t, *decided_plan(decision)):
            out += route_sentences(intent, self.counts["messages_sent"])
            self.counts["messages_sent"] += 1
        self.counts["sentences_sent"] += len(out)
        return out

    def summary(self, ids: Sequence[str]) -> dict[str, Any]:
        """``intent`` of the live summary: the counts, and per target (``ids`` and
        every target heard from) routes received, plans on route and
        ``intent_mismatch``, as ``vesselmpc run`` gives them."""
        known = list(dict.fromkeys([*ids, *self.routes.received, *self.routes.mismatches]))
        return {**self.counts, "targets": self.routes.record(known)}


def live_intent(scenario: Scenario, own_mmsi: int, planning: PlanningSetup | None,
                planner: PlannerProcess | None, target_id: Callable[[int], str]
                ) -> LiveIntent | None:
    """The exchange of a live run with ``[intent] exchange = true`` and the COLREGs
    planner (else None); an inline planner reads its routes."""
    cfg = scenario.intent
    if cfg is None or not cfg.exchange or planning is None:
        return None
    intent = LiveIntent(cfg, scenario.frame(), own_mmsi, target_id, planner)
    if planner is None:
        planning.planner.received = intent.routes
    return intent
