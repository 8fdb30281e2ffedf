"""Solver backends behind one interface, chosen by name.

>>> from vesselmpc.control.backends import available_backends, make_backend
>>> sorted(available_backends())
['acados', 'ipopt']

Every backend implements :class:`SolverBackend` (the shipped ones through
:class:`~vesselmpc.control.backends.base.BackendBase`); ``make_backend(name,
description)`` builds one, and an unknown name raises an error that lists the choices.
The names here are the only list of backends: schema, command line and benchmarks
read them from :func:`builtin_backends`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Annotated, Any, Protocol

import numpy as np
from numpy.typing import NDArray
from pydantic import AfterValidator

from vesselmpc.control.ocp import OcpDescription
from vesselmpc.control.result import SolveResult
from vesselmpc.errors import ConfigError


class SolverBackend(Protocol):
    """A solver for one :class:`OcpDescription`."""

    name: str
    description: OcpDescription

    def solve(self, x0: NDArray[np.float64], stage_params: NDArray[np.float64]) -> SolveResult:
        """Solve from measured state ``x0`` with parameters ``(N+1, n_p)`` per stage.

        Warm-starts from the previous solution shifted by one interval.
        """
        ...

    def solve_again(self, x0: NDArray[np.float64],
                    stage_params: NDArray[np.float64]) -> SolveResult:
        """Another iteration on the same problem, from the last solution (no shift)."""
        ...

    def warm_start(self, x0: NDArray[np.float64], X: NDArray[np.float64],
                   U: NDArray[np.float64]) -> None:
        """Make the plan ``X`` (N+1, 6), ``U`` (N, 2; SI) the start of ``solve_again``."""
        ...

    def reset(self) -> None:
        """Forget the previous solution (next solve starts cold)."""
        ...


BackendFactory = Callable[..., SolverBackend]
_REGISTRY: dict[str, BackendFactory] = {}
_RESCUE: dict[str, dict[str, Any] | None] = {}

DEFAULT_BACKEND = "acados"
"""The backend a scenario uses unless it names another."""

REFERENCE_BACKEND = "ipopt"
"""The backend that converges every solve: the correctness and speed baseline."""

# name -> (module, class) of the shipped backends, imported on first use
_BUILTIN = {"acados": ("vesselmpc.control.backends.acados_backend", "AcadosBackend"),
            "ipopt": ("vesselmpc.control.backends.ipopt_backend", "IpoptBackend")}


def register_backend(name: str, factory: BackendFactory,
                     rescue_options: dict[str, Any] | None = None) -> None:
    """Make ``factory(description, **options)`` available as backend ``name``.

    ``rescue_options``: the options that make ``factory`` the controller's converging
    rescue solver (None: the backend needs no rescue); read from the factory's
    ``rescue_options`` attribute when not given.
    """
    _REGISTRY[name] = factory
    _RESCUE[name] = rescue_options if rescue_options is not None else getattr(
        factory, "rescue_options", None)


def accepts_qp_tolerance(name: str) -> bool:
    """Whether backend ``name`` solves QPs and takes ``qp_tol`` (its factory's
    ``accepts_qp_tolerance``); IPOPT converges the NLP, where the setting means nothing."""
    _load_builtin()
    return bool(getattr(_REGISTRY.get(name), "accepts_qp_tolerance", False))


def main_options(name: str, qp_tolerance: float | None) -> dict[str, Any]:
    """Options of backend ``name`` as the controller's real-time solver: the QP
    tolerance, for a backend that takes it."""
    if qp_tolerance is None or not accepts_qp_tolerance(name):
        return {}
    return {"qp_tol": qp_tolerance}


def available_backends() -> list[str]:
    """Every registered name (shipped backends and wrappers such as ``cached:acados``)."""
    _load_builtin()
    return sorted(_REGISTRY)


def builtin_backends() -> list[str]:
    """The names a user may choose in a scenario, a campaign or on the command line."""
    return sorted(_BUILTIN)


def rescue_options(name: str) -> dict[str, Any] | None:
    """Options for the rescue solver of backend ``name``, or None if it needs none."""
    _load_builtin()
    if name not in _REGISTRY:
        raise ConfigError("backend", f"unknown backend {name!r}; choose one of "
                          f"{sorted(_REGISTRY)}")
    return _RESCUE.get(name)


def make_backend(name: str, description: OcpDescription, **options: Any) -> SolverBackend:
    """Build backend ``name`` for ``description``; unknown names list the choices."""
    _load_builtin()
    try:
        factory = _REGISTRY[name]
    except KeyError:
        raise ConfigError("backend", f"unknown backend {name!r}; choose one of "
                          f"{sorted(_REGISTRY)}") from None
    return factory(description, **options)


def _load_builtin() -> None:
    import importlib

    for name, (module, cls) in _BUILTIN.items():
        if name not in _REGISTRY:
            register_backend(name, getattr(importlib.import_module(module), cls))


def _known_backend(name: str) -> str:
    if name not in _BUILTIN:
        raise ValueError(f"unknown backend {name!r}; choose one of {builtin_backends()}")
    return name


BackendName = Annotated[str, AfterValidator(_known_backend)]
"""A schema field holding the name of a shipped backend (checked against the registry)."""
