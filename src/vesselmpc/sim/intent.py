"""Intent exchange in the closed loop (``[intent]``; docs/intent.md).

Every ship that runs vesselmpc broadcasts its planned route as the IMO
route-information message (type 8, DAC 1, FI 27; :mod:`vesselmpc.ais.route_info`):
the own ship the COLREGs planner's trajectory (with its manoeuvre), a target with
``controller = "nmpc"`` its NMPC's predicted trajectory (when and what:
:class:`RouteSender`; with ``addressed_to`` also the addressed form, type 6 FI 28, read
only by its addressee). The sentences travel as the targets' position reports do: over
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
from collections.abc import Hashable, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from vesselmpc.ais.decoder import AisDecoder
from vesselmpc.ais.link import DEFAULT_EPOCH, AisLink
from vesselmpc.ais.route_info import MAX_WAYPOINTS, RouteIntent, encode_route
from vesselmpc.conventions import FloatArray
from vesselmpc.geodesy import LocalFrame
from vesselmpc.planning.decision import Decision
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


def behaviour_of(decision: Decision) -> tuple[float, float, bool]:
    """What a planner decided, as a sender compares it: course offset (rad), speed
    factor, manoeuvring."""
    return (decision.course_offset, decision.speed_factor, decision.manoeuvring)


def decided_plan(decision: Decision) -> tuple[FloatArray, FloatArray, Hashable]:
    """A planner decision's trajectory as a sender takes it: times (s), north/east
    ``(T, 2)`` (m) and :func:`behaviour_of`."""
    traj = decision.trajectory
    return traj.t, np.column_stack([traj.north, traj.east]), behaviour_of(decision)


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
class RouteSender:
    """When one ship sends its plan and what (the messages; docs/intent.md).

    A plan goes out every ``period`` s, and at once (but not sooner than
    ``min_interval`` s after the last message) when its decision changed or its shape
    leaves the last route sent by more than ``change_distance`` m within
    ``change_horizon`` s from now; both compared as a receiver uses them, through the
    ship's position now (a rolling plan whose far end slides on each step is no
    change until the period is up). Each time: the
    broadcast form (``broadcast``) and one addressed message per MMSI of
    ``addressed_to`` but its own.

    Args:
        settings: the ``[intent]`` section.
        frame: the local frame (the message codes lat/lon).
        mmsi: the sender.
        epoch: UTC s of time 0.
        honesty: a liar sends :meth:`lie` instead of its plan, a silent ship nothing.
    """

    settings: IntentSettings
    frame: LocalFrame
    mmsi: int
    epoch: float = DEFAULT_EPOCH
    honesty: Honesty = "honest"
    sent: int = 0
    """Messages sent (each addressed message counts)."""
    last_sent: float = -math.inf
    last: tuple[FloatArray, FloatArray] | None = None
    lie: tuple[FloatArray, FloatArray] | None = None
    linkage: int = 0
    behaviour: Hashable = None
    """The decision of the last plan sent (:func:`behaviour_of`)."""

    def compose(self, t: float, times: FloatArray, positions: FloatArray,
                behaviour: Hashable = None) -> list[RouteIntent]:
        """The messages of the plan ``times`` (s), ``positions`` ``(T, 2)`` (m) at ``t``
        (s): none when nothing is due; ``behaviour``: the decision it carries
        (:func:`behaviour_of`; one other than the last sent's is sent at once, past the
        minimum interval)."""
        if self.honesty == "silent" or len(times) < 2:
            return []
        times = np.asarray(times, dtype=float)
        positions = np.asarray(positions, dtype=float)
        if self.honesty == "liar":
            times, positions = self._lie(t, times, positions)
        if not self._due(t, times, positions, behaviour != self.behaviour):
            return []
        start = math.floor((self.epoch + t) / 60.0) * 60.0
        minutes = math.floor((self.epoch + float(times[-1]) - start) / 60.0)
        if minutes < 1:
            return []
        n = min(self.settings.waypoints, MAX_WAYPOINTS)
        wp_t, wp = plan_waypoints(times, positions, start - self.epoch,
                                  start - self.epoch + 60.0 * minutes, n)
        geo = tuple(self.frame.to_geodetic(float(p[0]), float(p[1])) for p in wp)
        self.linkage = self.linkage % 1023 + 1
        destinations: list[int | None] = [None] if self.settings.broadcast else []
        destinations += [m for m in self.settings.addressed_to if m != self.mmsi]
        out = [RouteIntent(mmsi=self.mmsi, start_utc=start, duration_min=minutes,
                           waypoints=geo, linkage=self.linkage, destination=dest,
                           sequence=(self.sent + i) % 4)
               for i, dest in enumerate(destinations)]
        self.sent += len(out)
        self.last_sent = t
        self.last = (wp_t, wp)
        self.behaviour = behaviour
        return out

    def _due(self, t: float, times: FloatArray, positions: FloatArray,
             changed: bool) -> bool:
        """The period is up, or the plan changed (its decision, or its shape as a
        receiver uses it) and the minimum interval is up."""
        s = self.settings
        if self.last is None or t - self.last_sent >= s.period - 1e-9:
            return True
        if t - self.last_sent < s.min_interval - 1e-9:
            return False
        if changed:
            return True
        last_t, last_p = self.last
        # what a receiver uses: the common times within the change horizon from now,
        # the route moved through the ship's position now
        end = min(float(last_t[-1]), t + min(s.change_horizon, s.trust_horizon))
        common = times[(times >= max(float(last_t[0]), t)) & (times <= end)]
        if common.size == 0:
            return True
        grid = np.concatenate([[t], common])
        new = np.column_stack([np.interp(grid, times, positions[:, 0]),
                               np.interp(grid, times, positions[:, 1])])
        old = np.column_stack([np.interp(grid, last_t, last_p[:, 0]),
                               np.interp(grid, last_t, last_p[:, 1])])
        shift = (new - new[0]) - (old - old[0])
        return bool(np.max(np.hypot(*shift[1:].T)) > s.change_distance)

    def _lie(self, t: float, times: FloatArray,
             positions: FloatArray) -> tuple[FloatArray, FloatArray]:
        """A liar's route: from where it is, ``liar_turn_deg`` to starboard of its
        course at its speed, for the trust horizon; a new one when it runs out."""
        s = self.settings
        if self.lie is None or t > self.lie[0][-1] - 2.0 * s.period:
            v = (positions[1] - positions[0]) / max(float(times[1] - times[0]), 1e-9)
            course = math.atan2(float(v[1]), float(v[0])) + math.radians(s.liar_turn_deg)
            speed = float(np.hypot(*v))
            span = max(float(times[-1] - times[0]), s.trust_horizon)
            tau = np.linspace(0.0, span, 16)
            lie_p = positions[0] + speed * tau[:, None] * np.array(
                [math.cos(course), math.sin(course)])[None, :]
            self.lie = (times[0] + tau, lie_p)
        return self.lie


def received_route(intent: RouteIntent, received_utc: float, frame: LocalFrame,
                   epoch: float) -> ReceivedRoute:
    """A decoded route in the local ``frame`` and on the clock whose 0 is UTC ``epoch``
    (s): what a receiver's planner takes (:mod:`vesselmpc.planning.received_routes`)."""
    lat = np.array([p[0] for p in intent.waypoints])
    lon = np.array([p[1] for p in intent.waypoints])
    return ReceivedRoute(t=np.asarray(intent.waypoint_times()) - epoch,
                         position=frame.to_ned_array(lat, lon),
                         received=received_utc - epoch)


@dataclass
class IntentExchange:
    """The route messages of every vesselmpc ship and their reception.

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
    _ships: dict[str, RouteSender] = field(init=False)
    _sentences: dict[str, int] = field(init=False)
    _by_mmsi: dict[int, str] = field(init=False)
    _receiver: AisDecoder = field(init=False)
    _target_receiver: AisDecoder = field(init=False)
    not_addressed: int = field(init=False, default=0)
    """Addressed messages read by a receiver they were not addressed to (ignored)."""

    def __post_init__(self) -> None:
        if self.link is not None:
            self.epoch = self.link.config.epoch
        self._ships = {"own ship": RouteSender(self.settings, self.frame, OWN_MMSI,
                                               self.epoch)}
        for tid, mmsi, honesty in self.targets:
            self._ships[tid] = RouteSender(self.settings, self.frame, mmsi, self.epoch,
                                           honesty)
        self._sentences = dict.fromkeys(self._ships, 0)
        self._by_mmsi = {s.mmsi: sid for sid, s in self._ships.items()}
        self._receiver = AisDecoder()
        self._target_receiver = AisDecoder()

    def broadcast(self, ship_id: str, t: float, times: FloatArray,
                  positions: FloatArray, behaviour: Hashable = None) -> bool:
        """Ship ``ship_id``'s plan at ``t`` (s): ``times`` (s) and ``positions``
        ``(T, 2)`` (m) (``behaviour``: its decision, :meth:`RouteSender.compose`); it is
        sent when due (True when it was)."""
        intents = self._ships[ship_id].compose(t, times, positions, behaviour)
        own = ship_id == "own ship"
        for intent in intents:
            sentences = encode_route(intent, sentence_type="VDO" if own else "VDM")
            self._sentences[ship_id] += len(sentences)
            if own:
                self.from_own_ship(t, sentences)
            elif self.link is not None:
                self.link.transmit(t, sentences)
            else:
                for line in sentences:
                    self._receiver.feed(line, self.epoch + t)
        return bool(intents)

    def from_own_ship(self, t: float, sentences: Sequence[str]) -> None:
        """The own ship's route sentences (``!AIVDO``/``!AIVDM``) to the targets'
        receivers at ``t`` (s)."""
        for line in sentences:
            self._target_receiver.feed(line, self.epoch + t)

    def receive(self, t: float) -> int:
        """Hand the own ship's planner the target routes arrived by ``t`` (s), and the
        targets' planners the own ship's; the number handed to the own ship's."""
        decoder = self._receiver if self.link is None else self.link.feed.decoder
        count = 0
        for received_utc, intent in decoder.take_routes():
            sender = self._by_mmsi.get(intent.mmsi)
            if sender is None or sender == "own ship":
                continue
            if not intent.is_for(OWN_MMSI):
                self.not_addressed += 1
                continue
            self.routes.receive(sender, received_route(intent, received_utc, self.frame,
                                                       self.epoch))
            count += 1
        for received_utc, intent in self._target_receiver.take_routes():
            if intent.mmsi != OWN_MMSI:
                continue
            for tid, routes in self.target_routes.items():
                if intent.is_for(self._ships[tid].mmsi):
                    routes.receive("own ship", received_route(intent, received_utc,
                                                              self.frame, self.epoch))
        return count

    def record(self) -> dict[str, Any]:
        """What went out (per ship: honesty, messages, sentences) and what the own
        ship's planner made of the targets' routes (per target)."""
        ships = {sid: {"intent": s.honesty, "messages": s.sent,
                       "sentences": self._sentences[sid]} for sid, s in self._ships.items()}
        return {"ships": ships,
                "targets": self.routes.record([tid for tid, _, _ in self.targets]),
                "own_ship_seen_by": {tid: routes.record(["own ship"])["own ship"]
                                     for tid, routes in self.target_routes.items()},
                "not_addressed": self.not_addressed}


def build_exchange(scenario: Scenario, targets: Sequence[object],
                   link: AisLink | None, planner: ScenarioPlanner | None,
                   own_ship: bool = True) -> IntentExchange | None:
    """The exchange of a scenario with ``[intent] exchange = true`` (else None); it
    hands the received routes to ``planner`` (the own ship's). ``own_ship`` False: the
    own ship is elsewhere (``vesselmpc sil``: the targets' side only)."""
    cfg = scenario.intent
    if cfg is None or not cfg.exchange or (own_ship and planner is None):
        return None
    routes = ReceivedRoutes(cfg)
    if planner is not None:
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


def broadcast_plans(exchange: IntentExchange, t: float, planner: ScenarioPlanner | None,
                    targets: Sequence[object]) -> None:
    """Every vesselmpc ship's plan of time ``t`` (s) to the exchange: the own ship's
    planner decision (``planner`` None: the own ship sends elsewhere) and every NMPC
    target's predicted trajectory."""
    if planner is not None and planner.decisions:
        exchange.broadcast("own ship", t, *decided_plan(planner.decisions[-1]))
    for target in targets:
        if not isinstance(target, ControlledTarget):
            continue
        if isinstance(target.controller, PlannedShip):  # its planner's trajectory
            decisions = target.controller.planner.decisions
            if decisions:
                exchange.broadcast(target.id, t, *decided_plan(decisions[-1]))
            continue
        plan = target.planned_track()
        if plan is not None:
            exchange.broadcast(target.id, t, *plan)
