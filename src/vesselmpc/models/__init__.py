"""Vessel models: the shipped vessels, their specs and dynamics f(x, u, w) for numpy and
CasADi. The parameter sections of a spec are in :mod:`vesselmpc.models.parameters`."""

from vesselmpc.models.dynamics import N_DISTURBANCES, DisturbanceIndex
from vesselmpc.models.library import get_vessel, vessel_names
from vesselmpc.models.parameters import InputLimits, VesselSpec
from vesselmpc.models.vessel import VesselModel

__all__ = [
    "N_DISTURBANCES",
    "DisturbanceIndex",
    "InputLimits",
    "VesselModel",
    "VesselSpec",
    "get_vessel",
    "vessel_names",
]
