"""Intent exchange in the closed loop (``[intent]``; docs/intent.md).

Every ship that runs vesselmpc broadcasts its planned route as the IMO
route-information message (type 8, DAC 1, FI 27; :mod:`vesselmpc.ais.route_info`):
the own ship the COLREGs planner's trajectory (with its manoeuvre), a target with
``controller = "nmpc"`` its NMPC's predicted trajectory. A plan goes out every
``period`` s and at once when it leaves the last broadcast route by more than
``change_distance`` m within ``trust_horizon`` s from now (what a receiver uses).
The sentences travel as the targets' position reports do: over
the scenario's AIS link (``[target_link]``: the same latency, loss and receiver), or,
without one, straight to a receiver of their own. The own ship's planner predicts each
target from the route it received (:mod:`vesselmpc.planning.received_routes`).

A target with ``intent = "liar"`` broadcasts a route that turns ``liar_turn_deg`` to
starboard from where it is, at its speed, held until the lie runs out, and sails its own
plan; ``intent = "silent"`` broadcasts nothing. The targets' own NMPCs keep seeing the
own ship as measured (they have no planner to hand a route to): the own ship's
broadcasts are counted, not used by them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from vesselmpc.ais.decoder import AisDecoder
from vesselmpc.ais.link import DEFAULT_EPOCH, AisLink
from vesselmpc.ais.route_info import MAX_WAYPOINTS, RouteIntent, encode_route
from vesselmpc.conventions import FloatArray
from vesselmpc.geodesy import LocalFrame
from vesselmpc.planning.planner import ScenarioPlanner
from vesselmpc.planning.received_routes import IntentSettings, ReceivedRoute, ReceivedRoutes
from vesselmpc.scenario.schema import Scenario
from vesselmpc.sim.controlled_target import ControlledTarget
from vesselmpc.sim.planned_target import PlannedShip

FIRST_TARGET_MMSI = 257900001
"""The targets' MMSIs are numbered from this, in scenario order (as the AIS link's:
:func:`~vesselmpc.ais.link.link_ships`)."""
OWN_MMSI = FIRST_TARGET_MMSI - 1
"""The own ship's MMSI."""
Honesty = Literal["honest", "liar", "silent"]


def plan_waypoints(times: FloatArray, positions: FloatArray, start: float, end: float,
                   n: int) -> tuple[FloatArray, FloatArray]:
    """``n`` waypoints at equal time steps from ``start`` to ``end`` (s) on a planned
    trajectory (``times`` increasing, ``positions`` ``(T, 2)`` m); before its first time
    the trajectory is extended back along its first leg."""
    t = np.linspace(start, end, n)
    pos = np.column_stack([np.interp(t, times, positions[:, 0]),
                           np.interp(t, times, positions[:, 1])])
    before = t < times[0]
    if np.any(before):
        v = (positions[1] - positions[0]) / max(float(times[1] - times[0]), 1e-9)
        pos[before] = positions[0] + (t[before] - times[0])[:, None] * v[None, :]
    return t, pos


@dataclass
class _Ship:
    id: str
    mmsi: int
    honesty: Honesty
    sent: int = 0
    sentences: int = 0
    last_sent: float = -math.inf
    last: tuple[FloatArray, FloatArray] | None = None
    lie: tuple[FloatArray, FloatArray] | None = None
    linkage: int = 0


@dataclass
class IntentExchange:
    """The broadcasts of every vesselmpc ship and the own ship's reception.

    Args:
        settings: the ``[intent]`` section.
        frame: the scenario's local frame (positions are coded in lat/lon).
        targets: ``(id, mmsi, honesty)`` of the targets that run vesselmpc.
        routes: where the own ship's planner takes the received routes.
        link: the scenario's AIS link (None: a receiver of the exchange's own).
        epoch: UTC s of sim time 0 (the link's).
        target_routes: where the planners of the targets that run the whole controller
            (``targets.N.planner``) take the own ship's routes, by target id (straight
            from a receiver of their own).
    """

    settings: IntentSettings
    frame: LocalFrame
    targets: Sequence[tuple[str, int, Honesty]]
    routes: ReceivedRoutes
    link: AisLink | None = None
    epoch: float = DEFAULT_EPOCH
    target_routes: dict[str, ReceivedRoutes] = field(default_factory=dict)
    _ships: dict[str, _Ship] = field(init=False)
    _by_mmsi: dict[int, str] = field(init=False)
    _receiver: AisDecoder = field(init=False)
    _target_receiver: AisDecoder = field(init=False)

    def __post_init__(self) -> None:
        self._ships = {"own ship": _Ship("own ship", OWN_MMSI, "honest")}
        for tid, mmsi, honesty in self.targets:
            self._ships[tid] = _Ship(tid, mmsi, honesty)
        self._by_mmsi = {s.mmsi: s.id for s in self._ships.values()}
        self._receiver = AisDecoder()
        self._target_receiver = AisDecoder()
        if self.link is not None:
            self.epoch = self.link.config.epoch

    def broadcast(self, ship_id: str, t: float, times: FloatArray,
                  positions: FloatArray) -> bool:
        """Ship ``ship_id``'s plan at ``t`` (s): ``times`` (s) and ``positions``
        ``(T, 2)`` (m); it is sent when due (True when it was)."""
        ship = self._ships[ship_id]
        if ship.honesty == "silent" or len(times) < 2:
            return False
        times = np.asarray(times, dtype=float)
        positions = np.asarray(positions, dtype=float)
        if ship.honesty == "liar":
            times, positions = self._lie(ship, t, times, positions)
        if not self._due(ship, t, times, positions):
            return False
        start = math.floor((self.epoch + t) / 60.0) * 60.0
        minutes = math.floor((self.epoch + float(times[-1]) - start) / 60.0)
        if minutes < 1:
            return False
        n = min(self.settings.waypoints, MAX_WAYPOINTS)
        wp_t, wp = plan_waypoints(times, positions, start - self.epoch,
                                  start - self.epoch + 60.0 * minutes, n)
        geo = tuple(self.frame.to_geodetic(float(p[0]), float(p[1])) for p in wp)
        ship.linkage = ship.linkage % 1023 + 1
        intent = RouteIntent(mmsi=ship.mmsi, start_utc=start, duration_min=minutes,
                             waypoints=geo, linkage=ship.linkage)
        own = ship_id == "own ship"
        sentences = encode_route(intent, sentence_type="VDO" if own else "VDM")
        if own:
            for line in sentences:  # to the targets' receivers
                self._target_receiver.feed(line, self.epoch + t)
        if self.link is not None:
            self.link.transmit(t, sentences)
        else:
            for line in sentences:
                self._receiver.feed(line, self.epoch + t)
        ship.sent += 1
        ship.sentences += len(sentences)
        ship.last_sent = t
        ship.last = (wp_t, wp)
        return True

    def _due(self, ship: _Ship, t: float, times: FloatArray, positions: FloatArray) -> bool:
        """The period is up, or the plan left the last broadcast route."""
        if ship.last is None or t - ship.last_sent >= self.settings.period - 1e-9:
            return True
        last_t, last_p = ship.last
        # what a receiver uses: the common times within its trust horizon from now
        end = min(float(last_t[-1]), t + self.settings.trust_horizon)
        common = times[(times >= max(float(last_t[0]), t)) & (times <= end)]
        if common.size == 0:
            return True
        new = np.column_stack([np.interp(common, times, positions[:, 0]),
                               np.interp(common, times, positions[:, 1])])
        old = np.column_stack([np.interp(common, last_t, last_p[:, 0]),
                               np.interp(common, last_t, last_p[:, 1])])
        return bool(np.max(np.hypot(*(new - old).T)) > self.settings.change_distance)

    def _lie(self, ship: _Ship, t: float, times: FloatArray,
             positions: FloatArray) -> tuple[FloatArray, FloatArray]:
        """A liar's route: from where it is, ``liar_turn_deg`` to starboard of its
        course at its speed, for the trust horizon; a new one when it runs out."""
        s = self.settings
        if ship.lie is None or t > ship.lie[0][-1] - 2.0 * s.period:
            v = (positions[1] - positions[0]) / max(float(times[1] - times[0]), 1e-9)
            course = math.atan2(float(v[1]), float(v[0])) + math.radians(s.liar_turn_deg)
            speed = float(np.hypot(*v))
            span = max(float(times[-1] - times[0]), s.trust_horizon)
            tau = np.linspace(0.0, span, 16)
            lie_p = positions[0] + speed * tau[:, None] * np.array(
                [math.cos(course), math.sin(course)])[None, :]
            ship.lie = (times[0] + tau, lie_p)
        return ship.lie

    def receive(self, t: float) -> int:
        """Hand the own ship's planner the target routes arrived by ``t`` (s); the
        number handed."""
        decoder = self._receiver if self.link is None else self.link.feed.decoder
        count = 0
        for received_utc, intent in decoder.take_routes():
            sender = self._by_mmsi.get(intent.mmsi)
            if sender is None or sender == "own ship":
                continue
            self.routes.receive(sender, self._route(received_utc, intent))
            count += 1
        for received_utc, intent in self._target_receiver.take_routes():
            if intent.mmsi == OWN_MMSI:
                for routes in self.target_routes.values():
                    routes.receive("own ship", self._route(received_utc, intent))
        return count

    def _route(self, received_utc: float, intent: RouteIntent) -> ReceivedRoute:
        """A decoded route in the scenario's frame and sim time."""
        lat = np.array([p[0] for p in intent.waypoints])
        lon = np.array([p[1] for p in intent.waypoints])
        return ReceivedRoute(t=np.asarray(intent.waypoint_times()) - self.epoch,
                             position=self.frame.to_ned_array(lat, lon),
                             received=received_utc - self.epoch)

    def record(self) -> dict[str, Any]:
        """What went out (per ship: honesty, messages, sentences) and what the own
        ship's planner made of the targets' routes (per target)."""
        ships = {s.id: {"intent": s.honesty, "messages": s.sent, "sentences": s.sentences}
                 for s in self._ships.values()}
        return {"ships": ships,
                "targets": self.routes.record([tid for tid, _, _ in self.targets]),
                "own_ship_seen_by": {tid: routes.record(["own ship"])["own ship"]
                                     for tid, routes in self.target_routes.items()}}


def build_exchange(scenario: Scenario, targets: Sequence[object],
                   link: AisLink | None, planner: ScenarioPlanner | None
                   ) -> IntentExchange | None:
    """The exchange of a scenario with ``[intent] exchange = true`` (else None); it
    hands the received routes to ``planner`` (the own ship's)."""
    cfg = scenario.intent
    if cfg is None or not cfg.exchange or planner is None:
        return None
    routes = ReceivedRoutes(cfg)
    planner.received = routes
    ships: list[tuple[str, int, Honesty]] = []
    target_routes: dict[str, ReceivedRoutes] = {}
    for i, (tcfg, target) in enumerate(zip(scenario.targets, targets, strict=True)):
        if isinstance(target, ControlledTarget):
            ships.append((tcfg.id, FIRST_TARGET_MMSI + i, tcfg.intent or "honest"))
            if isinstance(target.controller, PlannedShip):
                target_routes[tcfg.id] = ReceivedRoutes(cfg)
                target.controller.planner.received = target_routes[tcfg.id]
    return IntentExchange(cfg, scenario.frame(), ships, routes, link,
                          target_routes=target_routes)


def broadcast_plans(exchange: IntentExchange, t: float, planner: ScenarioPlanner,
                    targets: Sequence[object]) -> None:
    """Every vesselmpc ship's plan of time ``t`` (s) to the exchange: the own ship's
    planner decision and every NMPC target's predicted trajectory."""
    if planner.decisions:
        traj = planner.decisions[-1].trajectory
        exchange.broadcast("own ship", t, traj.t, np.column_stack([traj.north, traj.east]))
    for target in targets:
        if not isinstance(target, ControlledTarget):
            continue
        if isinstance(target.controller, PlannedShip):  # its planner's trajectory
            decisions = target.controller.planner.decisions
            if decisions:
                traj = decisions[-1].trajectory
                exchange.broadcast(target.id, t, traj.t,
                                   np.column_stack([traj.north, traj.east]))
            continue
        plan = target.planned_track()
        if plan is not None:
            exchange.broadcast(target.id, t, *plan)
