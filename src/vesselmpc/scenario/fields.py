"""Field types shared by the scenario sections: vectors and geodetic coordinates (deg)."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from vesselmpc.validation import Finite

Vector3 = Annotated[list[Finite], Field(min_length=3, max_length=3)]
"""Three finite numbers, per DOF: [surge, sway, yaw] or earth-frame [north, east, yaw]."""
Vector2 = Annotated[list[Finite], Field(min_length=2, max_length=2)]
"""Two finite numbers: a position [north, east] (m)."""

Latitude = Annotated[float, Field(ge=-90.0, le=90.0)]
"""A latitude, deg (WGS-84)."""
Longitude = Annotated[float, Field(ge=-180.0, le=180.0)]
"""A longitude, deg (WGS-84)."""
LatLon = Annotated[list[Annotated[float, Field(ge=-180.0, le=180.0)]],
                   Field(min_length=2, max_length=2)]
"""A position [lat, lon], deg (WGS-84)."""

TurnRateDegS = Annotated[float, Field(gt=0.0, le=10.0)]
"""A rate of turn of a course, deg/s."""
