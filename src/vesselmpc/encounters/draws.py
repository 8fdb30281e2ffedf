"""What the generator draws for one target of an encounter (SI units, deg in ``*_deg``)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from vesselmpc.colav.track import TargetTrack
from vesselmpc.encounters.settings import EncounterType


@dataclass(frozen=True)
class TargetDraw:
    """What was drawn for one target, and what follows from it (SI, deg in ``*_deg``)."""

    id: str
    encounter: EncounterType
    bearing_deg: float
    speed_ratio: float
    tcpa: float
    dcpa: float
    dcpa_fraction: float
    side: int
    north: float
    east: float
    course_deg: float
    speed: float
    initial_range: float
    initial_bearing_deg: float
    initial_aspect_deg: float
    manoeuvres: tuple[dict[str, float], ...] = ()

    def track(self) -> TargetTrack:
        """The drawn target as a constant-velocity track (start position, course, speed)."""
        return TargetTrack.from_course_speed(self.id, (self.north, self.east),
                                             math.radians(self.course_deg), self.speed)
