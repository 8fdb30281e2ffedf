"""The COLREGs situation labels of a run, as the user sees them.

A run carries ONE label history per target, ``record.situation_history``: the labels
that drove the decisions (the planner's in planned mode, the NMPC's own tracker in
the source's tracking mode, see :mod:`vesselmpc.sim.runner`). The plots, the run
summary, the report and the COLREGs scoring all read it from here:

- :func:`labelled`: the ``(start, end, label)`` intervals of a target's non-safe labels;
- :func:`run_label`: a target's label, the first non-safe one (None: never labelled).

The record's ``situation`` array holds the same labels per control step
(:func:`vesselmpc.sim.recording.label_codes`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from vesselmpc.colav.colregs import Situation

History = Sequence[tuple[float, str]]


def labelled(record: Any, target_id: str) -> list[tuple[float, float, str]]:
    """``(start, end, label)`` intervals (s) of the non-safe labels of a target."""
    hist = sorted(record.situation_history.get(target_id, []))
    out = []
    end_t = float(record.fine_t[-1])
    for j, (t, label) in enumerate(hist):
        if label == Situation.SAFE.value:
            continue
        t_end = float(hist[j + 1][0]) if j + 1 < len(hist) else end_t
        out.append((float(t), t_end, str(label)))
    return out


def run_label(history: History) -> str | None:
    """A target's label: the first non-safe label of its history (None: never one)."""
    return next((str(label) for _, label in sorted(history)
                 if label != Situation.SAFE.value), None)
