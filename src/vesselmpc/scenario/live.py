"""Scenario section ``[live]``: ``vesselmpc live`` on a ship's network (docs/live.md).

Endpoints are URLs: ``udp://HOST:PORT`` (an input binds it: ``0.0.0.0`` receives
broadcasts too; an output sends to it, a broadcast address such as
``255.255.255.255`` with ``SO_BROADCAST``), ``tcp://HOST:PORT`` (connect to a server,
reconnecting when it goes) and ``tcp-server://HOST:PORT`` (listen; every client
connected gets the output, every client's lines are read). Times are on the live
clock (the ship's, s); the timing rules are in :mod:`vesselmpc.live.runtime`.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, field_validator, model_validator

from vesselmpc.ais.link import FIRST_MMSI
from vesselmpc.ais.tracker import TrackerConfig
from vesselmpc.validation import Positive, Strict

_TRACKER = TrackerConfig()
SCHEMES = ("udp", "tcp", "tcp-server")
"""The endpoint schemes."""


def parse_endpoint(text: str) -> tuple[str, str, int]:
    """``(scheme, host, port)`` of an endpoint URL (the module docstring); raises
    ``ValueError`` naming the expected form."""
    scheme, sep, rest = text.partition("://")
    host, _, port = rest.rpartition(":")
    if not sep or scheme not in SCHEMES or not host or not port.isdigit() \
            or not 0 < int(port) < 65536:
        raise ValueError(f"expected udp://HOST:PORT, tcp://HOST:PORT or "
                         f"tcp-server://HOST:PORT, got {text!r}")
    return scheme, host, int(port)


class LiveConfig(Strict):
    """``vesselmpc live``: where the sentences come from and go, and the timing and
    fault rules.

    ``inputs``/``outputs``: endpoint URLs (the module docstring); ``forward``:
    endpoints that get a copy of every line read (a chart plotter such as OpenCPN
    then shows the own ship and the AIS targets beside the controller's output).
    ``deadline``: a step's command must leave within this time (s) of its fix's
    arrival; past it the last valid plan's input one sample on goes out and the miss
    is counted.
    ``fix_timeout``: no position fix for this long (s) raises the sensor-lost alarm
    and the state is dead-reckoned; ``dead_reckoning``: for at most this long (s),
    then the fail-safe (``controller.safe_action``) with its alarm, until fixes
    return. ``target_stale``: an AIS target not heard for this long (s) is dropped.
    ``max_tracks``: AIS tracks kept (a new ship beyond evicts the longest unheard);
    ``max_targets``: the nearest tracks within ``target_range`` (m) handed to the
    controller each step. ``max_line_rate``: lines read per second and input (more
    are dropped, counted); ``status_interval``, ``route_interval``,
    ``alarm_interval``: how often (s) the status line, the route (RTE/WPL) and the
    alarms' states (ALR, also sent on every change) go out. ``planner``: the COLREGs
    planner in its own ``process`` (off the step's path: the step uses its latest
    decision) or ``inline`` (each step waits for it, as ``vesselmpc run``).
    ``first_mmsi``: the MMSI of ``[[targets]]`` 0 (then +1 each, the AIS link's
    numbering): a target of another MMSI gets the own ship's domain. ``own_mmsi``:
    the own transponder's MMSI, never a target.
    """

    inputs: list[str] = ["udp://0.0.0.0:10110"]
    outputs: list[str] = ["udp://127.0.0.1:10111"]
    forward: list[str] = []
    deadline: Positive = 1.0
    fix_timeout: Positive = 3.0
    dead_reckoning: Positive = 30.0
    target_stale: Positive = _TRACKER.stale_after
    max_tracks: Annotated[int, Field(ge=1, le=100_000)] = 1000
    max_targets: Annotated[int, Field(ge=1, le=1000)] = 30
    target_range: Positive = 20_000.0
    max_line_rate: Annotated[int, Field(ge=1)] = 5000
    status_interval: Positive = 1.0
    route_interval: Positive = 30.0
    alarm_interval: Positive = 10.0
    planner: Literal["process", "inline"] = "process"
    first_mmsi: Annotated[int, Field(ge=0, le=999_999_999)] = FIRST_MMSI
    own_mmsi: Annotated[int, Field(ge=0, le=999_999_999)] | None = None

    @field_validator("inputs", "outputs", "forward")
    @classmethod
    def _endpoints(cls, value: list[str]) -> list[str]:
        for text in value:
            parse_endpoint(text)
        return value

    @model_validator(mode="after")
    def _times(self) -> LiveConfig:
        if self.dead_reckoning < self.fix_timeout:
            raise ValueError(f"dead_reckoning ({self.dead_reckoning} s) must not be "
                             f"shorter than fix_timeout ({self.fix_timeout} s)")
        if not self.inputs:
            raise ValueError("inputs: give at least one endpoint")
        return self

    def own_station(self) -> int:
        """The own MMSI an addressed route message must name (``[intent]``):
        ``own_mmsi``, else ``first_mmsi - 1`` (the simulated link's own ship)."""
        return self.own_mmsi if self.own_mmsi is not None else self.first_mmsi - 1

    def tracker(self) -> TrackerConfig:
        """The AIS tracker's settings."""
        return TrackerConfig(stale_after=self.target_stale, own_mmsi=self.own_mmsi,
                             max_tracks=self.max_tracks)
