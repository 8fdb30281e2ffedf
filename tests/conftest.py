"""Shared test configuration.

Every test runs in its own temporary directory. Markers (declared in pyproject.toml):
``slow`` for the long closed-loop scenario runs (``make test`` deselects them with
``-m "not slow"``; ``make test-all`` runs them after it) and ``acados`` for tests that
build an acados solver; those are skipped, with the reason, where the acados stack
(library, template renderer, C compiler) is not usable.
"""

from __future__ import annotations

import shutil
import signal
from functools import cache
from pathlib import Path

import pytest


def pytest_configure(config: pytest.Config) -> None:
    """Ctrl-C raises ``KeyboardInterrupt`` in the test processes as in an interactive
    Python, however the suite was started: a shell starts a background job with SIGINT
    ignored, Python keeps it ignored, and the interrupt tests would then depend on how
    ``make test`` was launched (the processes they start inherit the setting too)."""
    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(autouse=True)
def _isolated_cwd(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)


@cache
def acados_unavailable() -> str | None:
    """Why acados solvers cannot be built here, or None when they can."""
    from vesselmpc.control.acados_env import acados_template
    from vesselmpc.errors import SolverUnavailableError

    try:
        acados_template()
    except SolverUnavailableError as exc:
        return str(exc)
    missing = [tool for tool in ("make",) if shutil.which(tool) is None]
    if shutil.which("cc") is None and shutil.which("gcc") is None:
        missing.append("a C compiler (cc/gcc)")
    if missing:
        return "the generated solvers are compiled here; missing " + ", ".join(missing)
    return None


def pytest_runtest_setup(item: pytest.Item) -> None:
    if item.get_closest_marker("acados") is not None:
        reason = acados_unavailable()
        if reason is not None:
            pytest.skip(f"needs the acados stack, unavailable: {reason}")
