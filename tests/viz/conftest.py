"""Fixtures of the viz tests: hand-made records (see :mod:`viz_records`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from viz_records import crossing_ellipse_record, head_on_record, tracking_record

from vesselmpc.sim.recording import SimulationRecord


@pytest.fixture
def head_on() -> SimulationRecord:
    return head_on_record()


@pytest.fixture
def crossing_ellipse() -> SimulationRecord:
    return crossing_ellipse_record()


@pytest.fixture
def tracking() -> SimulationRecord:
    return tracking_record()


@pytest.fixture
def saved(monkeypatch: pytest.MonkeyPatch) -> list[Any]:
    """The figures the plotting functions save (captured instead of written)."""
    from vesselmpc.viz import style  # matplotlib only for the tests that ask for it

    figures: list[Any] = []

    def keep(fig: Any, path: Path) -> Path:
        figures.append(fig)
        return path

    monkeypatch.setattr(style, "save", keep)
    return figures
