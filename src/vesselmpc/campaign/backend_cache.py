"""Per-process reuse of solver backends across campaign runs.

The generated acados solver is cached on disk by
:mod:`vesselmpc.control.backends.cache`; loading it still costs a compile check and
a library load per run. Here each worker process (and thread) keeps the backends it
built, keyed by the backend name, :meth:`OcpDescription.digest` and the options,
and hands them out again after :meth:`reset` (a reset backend starts cold, exactly as
a new one does: the same scenario gives bit-identical results).

A backend is *leased* to one controller at a time: within one run, two requests with
the same key (an NMPC-driven target sailing the own ship's vessel, and its rescue
solver) get two distinct backends, because a solver object holds its controller's
warm start. :func:`run_session` returns every lease of the run to the pool at its end.

The hook is a wrapper backend registered with
:func:`vesselmpc.control.backends.register_backend` under ``cached:<name>``, so
:func:`vesselmpc.sim.runner.run_scenario` uses it unchanged.
"""

from __future__ import annotations

import json
import threading
from collections import OrderedDict
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from vesselmpc.control.backends import (
    SolverBackend,
    accepts_qp_tolerance,
    available_backends,
    make_backend,
    register_backend,
    rescue_options,
)
from vesselmpc.control.ocp import OcpDescription

PREFIX = "cached:"
MAX_ENTRIES = 8
"""Idle backends kept per process (least recently used ones are dropped)."""

Key = tuple[str, str, str, int]
_IDLE: OrderedDict[int, tuple[Key, SolverBackend]] = OrderedDict()  # by id(backend)
_LEASED: dict[int, tuple[Key, SolverBackend]] = {}
_LOCK = threading.Lock()
_STATS = {"built": 0, "reused": 0}


def _factory(base: str) -> Any:
    def make(description: OcpDescription, **options: Any) -> SolverBackend:
        key: Key = (base, description.digest(),
                    json.dumps(options, sort_keys=True, default=str), threading.get_ident())
        backend = None
        with _LOCK:
            for ident, (k, candidate) in _IDLE.items():
                if k == key:
                    backend = candidate
                    del _IDLE[ident]
                    break
        if backend is None:
            backend = make_backend(base, description, **options)
            _STATS["built"] += 1
        else:
            backend.reset()
            _STATS["reused"] += 1
        with _LOCK:
            _LEASED[id(backend)] = (key, backend)
        return backend

    make.rescue_options = rescue_options(base)  # type: ignore[attr-defined]
    make.accepts_qp_tolerance = accepts_qp_tolerance(base)  # type: ignore[attr-defined]
    return make


def cached_backend_name(base: str) -> str:
    """Register (once per process) and return the caching wrapper of backend ``base``."""
    name = PREFIX + base
    if name not in available_backends():
        register_backend(name, _factory(base))
    return name


def release_all() -> None:
    """Return every leased backend of this thread to the idle pool (end of a run)."""
    me = threading.get_ident()
    with _LOCK:
        for ident in [i for i, (key, _) in _LEASED.items() if key[3] == me]:
            _IDLE[ident] = _LEASED.pop(ident)
        while len(_IDLE) > MAX_ENTRIES:
            _IDLE.popitem(last=False)


@contextmanager
def run_session() -> Iterator[None]:
    """The backends made inside are leased for the block and reusable after it."""
    try:
        yield
    finally:
        release_all()


def cache_stats() -> dict[str, int]:
    """How many backends this process built and reused, and how many it holds."""
    return {**_STATS, "entries": len(_IDLE) + len(_LEASED), "leased": len(_LEASED)}


def clear_cache() -> None:
    with _LOCK:
        _IDLE.clear()
        _LEASED.clear()
