"""Scenario sections of the ships: user-defined vessels, the own ship and its plant,
their states, domains and actuators, and the reference the own ship tracks."""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import Field, model_validator

from vesselmpc.colav import domains
from vesselmpc.errors import ConfigError
from vesselmpc.models import parameters as vessel_parameters
from vesselmpc.models.actuators import ActuatorDynamics
from vesselmpc.scenario.fields import Latitude, LatLon, Longitude, Vector2
from vesselmpc.validation import Finite, NonNegative, Positive, Strict

_ACTUATOR = ActuatorDynamics()


class VesselConfig(Strict):
    """A user-defined vessel: give exactly one of ``diagonal`` or ``full``.

    The sections are the runtime parameter classes of :mod:`vesselmpc.models.parameters`
    (their defaults and bounds). An actuator lag belongs in ``[plant.actuator]`` or
    ``[own_ship.actuator]``: ``limits.time_constant_*`` must stay 0 here.
    """

    length: Positive
    beam: Positive
    diagonal: vessel_parameters.DiagonalParameters | None = None
    full: vessel_parameters.FullParameters | None = None
    limits: vessel_parameters.InputLimits
    wind: vessel_parameters.WindParameters | None = None
    source: str = "user-defined"

    @model_validator(mode="after")
    def _one_model(self) -> VesselConfig:
        if (self.diagonal is None) == (self.full is None):
            raise ValueError("give exactly one of [diagonal] or [full] parameters")
        if self.limits.time_constant_u or self.limits.time_constant_r:
            raise ValueError("an actuator lag is declared in [plant.actuator] or "
                             "[own_ship.actuator], not in the vessel's [limits]")
        return self

    def build(self, name: str) -> vessel_parameters.VesselSpec:
        """The runtime :class:`~vesselmpc.models.parameters.VesselSpec` named ``name``."""
        dynamics = self.diagonal if self.diagonal is not None else self.full
        if dynamics is None:  # the validator guarantees one of them
            raise ConfigError(f"vessels.{name}", "give [diagonal] or [full] parameters")
        geometry = vessel_parameters.Geometry(self.length, self.beam)
        return vessel_parameters.VesselSpec(name=name, geometry=geometry,
                                            dynamics=dynamics, limits=self.limits, wind=self.wind,
                                            source=self.source)


class ShipState(Strict):
    """A ship's state: position (m, NED; or ``lat_deg``/``lon_deg`` with ``[origin]``),
    heading (deg, clockwise from north), velocities."""

    north: Finite = 0.0
    east: Finite = 0.0
    lat_deg: Latitude | None = None
    lon_deg: Longitude | None = None
    heading_deg: Finite = 0.0
    surge: Finite = 0.0
    sway: Finite = 0.0
    yaw_rate_deg_s: Finite = 0.0

    def vector(self) -> list[float]:
        """``[x, y, psi, u, v, r]`` in SI and radians."""
        return [self.north, self.east, math.radians(self.heading_deg), self.surge, self.sway,
                math.radians(self.yaw_rate_deg_s)]


class ShipDomain(Strict):
    """A ship's domain: a circle (radius, m) or an ellipse (semi-axes, m, major along the heading).

    ``[collision] domain`` chooses which sizes are used. Table 7.1 of the source:
    circular domains of 40 m per ship plus a 20 m safety distance (R = 100 m between
    centres); Table 7.2: ellipses with a = 96 m, b = 13.5 m.
    """

    radius: Positive | None = None
    semi_major: Positive | None = None
    semi_minor: Positive | None = None

    _axes = model_validator(mode="after")(domains.checked_axes)

    def build(self, shape: domains.DomainShape | str, where: str) -> domains.Domain:
        """The :class:`~vesselmpc.colav.domains.Domain` of ``shape`` (errors name ``where``)."""
        return domains.Domain.from_sizes(shape, self.radius, self.semi_major, self.semi_minor,
                                         where)


class ActuatorConfig(Strict):
    """Actuator dynamics on ``[tau_u, tau_r]``: first-order lag (s; 0: none) and rate
    limits (N/s, N·m/s; none if omitted). Builds
    :class:`~vesselmpc.models.actuators.ActuatorDynamics` (its defaults)."""

    time_constant_u: NonNegative = _ACTUATOR.time_constant_u
    time_constant_r: NonNegative = _ACTUATOR.time_constant_r
    rate_u: Positive | None = None
    rate_r: Positive | None = None

    def build(self) -> ActuatorDynamics:
        """The runtime actuator model (no rate limit: ``inf``)."""
        return ActuatorDynamics(self.time_constant_u, self.time_constant_r,
                                math.inf if self.rate_u is None else self.rate_u,
                                math.inf if self.rate_r is None else self.rate_r)


class OwnShip(Strict):
    """The controlled ship: its prediction-model vessel, initial state and domain.

    ``vessel`` names a shipped vessel (``vesselmpc list``) or one defined under
    ``[vessels.NAME]`` in the scenario file. ``actuator`` declares the controller's
    model of its actuators: the observer is then fed the delivered force this model
    estimates from the commands, instead of the commands, and (with
    ``actuator_in_prediction``, the default) the NMPC predicts through its lag.
    """

    vessel: str = "abdelaal2018"
    initial: ShipState = ShipState()
    domain: ShipDomain = ShipDomain()
    actuator: ActuatorConfig | None = None
    actuator_in_prediction: bool = True


class Plant(Strict):
    """The simulated ship. ``vessel`` defaults to the own ship's (the source's setting)."""

    vessel: str | None = None
    dt: Annotated[float, Field(gt=0.0, le=1.0)] = 0.1
    actuator: ActuatorConfig = ActuatorConfig()


class VirtualVesselReference(Strict):
    """Section 6.2: a disturbance-free copy of the ship driven by ``tau_ref`` (N, N·m)."""

    type: Literal["virtual_vessel"]
    initial: ShipState = ShipState(surge=5.0)
    tau_u: Finite = 120e3
    tau_r: Finite = 0.0


class WaypointsReference(Strict):
    """Straight legs between ``waypoints`` ([north, east] m; or ``waypoints_deg``,
    [lat, lon] deg, with ``[origin]``) at ``speed`` (m/s, at most the own vessel's top
    speed: the steady surge speed at ``controller.limits.tau_u_max``). ``rtz``: the
    route from an RTZ file (IEC 61174) instead (:mod:`vesselmpc.scenario.rtz_route`:
    waypoints, planned speed, and ``xtd_m``, the legs' ``[port, starboard]``
    cross-track limits in m, filled in from the file; docs/intent.md)."""

    type: Literal["waypoints"]
    waypoints: Annotated[list[Vector2], Field(min_length=2)]
    waypoints_deg: Annotated[list[LatLon], Field(min_length=2)] | None = None
    speed: Positive
    start_time: NonNegative = 0.0
    rtz: str | None = None
    xtd_m: list[tuple[NonNegative | None, NonNegative | None]] | None = None
