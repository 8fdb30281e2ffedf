"""Lat/lon beside the metres on a plan view of a scenario with an ``[origin]``.

The plan views draw NED metres; when the scenario places its origin on the earth,
:func:`add_latlon_axes` adds a longitude axis on top (along the origin's parallel)
and a latitude axis on the right (along its meridian), by the same tangent-plane
mapping (pymap3d) the scenario's lat/lon positions were converted with. Within the
few km of a plot the parallel and meridian through the origin label every point to
well below a tick's resolution.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pymap3d
from matplotlib.axes import Axes
from matplotlib.ticker import FormatStrFormatter

from vesselmpc.conventions import FloatArray


def _finite(values: Any) -> FloatArray:
    return np.nan_to_num(np.asarray(values, dtype=float), nan=0.0, posinf=1e7, neginf=-1e7)


def add_latlon_axes(ax: Axes, origin: Mapping[str, Any] | None) -> None:
    """Label ``ax`` (x east, y north, m) with longitude on top and latitude on the
    right, for a scenario ``origin`` (``{"lat_deg", "lon_deg"}``); nothing without one."""
    if not origin:
        return
    lat0, lon0 = float(origin["lat_deg"]), float(origin["lon_deg"])

    def east_to_lon(east: Any) -> FloatArray:
        e = _finite(east)
        _, lon, _ = pymap3d.ned2geodetic(np.zeros_like(e), e, np.zeros_like(e), lat0, lon0, 0.0)
        return np.asarray(lon, dtype=float)

    def lon_to_east(lon: Any) -> FloatArray:
        lo = _finite(lon)
        _, e, _ = pymap3d.geodetic2ned(np.full_like(lo, lat0), lo, np.zeros_like(lo), lat0,
                                       lon0, 0.0)
        return np.asarray(e, dtype=float)

    def north_to_lat(north: Any) -> FloatArray:
        n = _finite(north)
        lat, _, _ = pymap3d.ned2geodetic(n, np.zeros_like(n), np.zeros_like(n), lat0, lon0, 0.0)
        return np.asarray(lat, dtype=float)

    def lat_to_north(lat: Any) -> FloatArray:
        la = np.clip(_finite(lat), -90.0, 90.0)
        n, _, _ = pymap3d.geodetic2ned(la, np.full_like(la, lon0), np.zeros_like(la), lat0,
                                       lon0, 0.0)
        return np.asarray(n, dtype=float)

    top = ax.secondary_xaxis("top", functions=(east_to_lon, lon_to_east))
    top.set_xlabel("longitude [deg]", fontsize="small")
    right = ax.secondary_yaxis("right", functions=(north_to_lat, lat_to_north))
    right.set_ylabel("latitude [deg]", fontsize="small")
    for axis in (top.xaxis, right.yaxis):
        axis.set_major_formatter(FormatStrFormatter("%.3f"))
        axis.set_tick_params(labelsize="x-small")
