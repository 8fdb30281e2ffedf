"""The live clock: the ship's time since the run started, on the GNSS time.

``t = 0`` is the UTC time of the first position fix (GGA or RMC time of day), or of a
resumed run's start (``live_state.json``). Each fix with a UTC time re-anchors the
clock to it; between fixes it runs ``time_factor`` times the wall clock
(``time.monotonic()``; 1 on a ship, more in software in the loop, where the
simulator's GNSS time runs that much faster). It never runs back. A fix without a
UTC time (AIVDO) starts it on the wall clock alone. The time of day is unwrapped
across midnight (a jump back by more than 12 h adds a day).
"""

from __future__ import annotations

DAY = 86400.0


class LiveClock:
    """See the module docstring.

    Args:
        time_factor: ship seconds per wall second between fixes.
        start_utc: UTC (s, unwrapped time of day) of ``t = 0`` (a resumed run), else
            taken from the first fix.
    """

    def __init__(self, time_factor: float = 1.0, start_utc: float | None = None) -> None:
        self.time_factor = time_factor
        self.start_utc = start_utc
        self._anchor: tuple[float, float] | None = None
        self._last_utc: float | None = None
        self._days = 0.0
        self._latest = -float("inf")

    @property
    def started(self) -> bool:
        return self._anchor is not None

    def fix(self, utc_of_day: float | None, wall: float) -> float:
        """A position fix arrived at ``wall`` with its UTC time of day (s, or None);
        returns its time on the live clock, s."""
        if utc_of_day is None:
            if self._anchor is None:
                self._anchor = (0.0, wall)
            return self.now(wall)
        if self._last_utc is not None and utc_of_day + self._days < self._last_utc - DAY / 2:
            self._days += DAY
        utc = utc_of_day + self._days
        self._last_utc = utc
        if self.start_utc is None:
            self.start_utc = utc
        t = utc - self.start_utc
        self._anchor = (t, wall)
        return t

    def now(self, wall: float) -> float:
        """The live time at ``wall`` (``time.monotonic()``), s; never less than a time
        returned before. Call only once :attr:`started`."""
        if self._anchor is None:
            raise RuntimeError("the live clock has not started (no position fix yet)")
        t0, w0 = self._anchor
        self._latest = max(self._latest, t0 + self.time_factor * (wall - w0))
        return self._latest

    def wall_at(self, t: float) -> float:
        """The ``time.monotonic()`` at which the clock reads ``t`` (s)."""
        if self._anchor is None:
            raise RuntimeError("the live clock has not started (no position fix yet)")
        t0, w0 = self._anchor
        return w0 + (t - t0) / self.time_factor

    def utc(self, t: float) -> float:
        """UTC time of day (s) of live time ``t`` (the wall clock's own start time of
        day without a GNSS time)."""
        return ((self.start_utc or 0.0) + t) % DAY
