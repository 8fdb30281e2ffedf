"""What a picture of S-57 cells shows under a track, in the NED frame: depth areas with
their depths, land, the safety contour at a draught, the dangers and the structures.

The hazards the controller sees (:func:`~vesselmpc.charts.enc.cell_chart`) are united
and simplified; a navigator reads the chart itself. :func:`cell_picture` gives the
charted features within a window, converted as the hazards are
(:func:`~vesselmpc.charts.enc.to_ned`), for the plotting layer to draw in the
navigator's conventions (docs/charts.md, "Pictures of a cell"):

- ``DEPARE`` / ``DRGARE`` areas with ``DRVAL1`` (shaded by depth);
- ``LNDARE`` areas;
- the safety contour: the edge of the depth areas shallower than the limit
  ``draught + under-keel clearance`` (so, as in an ECDIS, the first charted contour at
  or deeper than the limit);
- dangers: ``OBSTRN``, ``WRECKS``, ``UWTROC`` shallower than the limit or of unknown
  depth, each marked isolated when it lies in water at least as deep as the limit
  (an ECDIS's isolated danger);
- the structures fixed in the water (:data:`~vesselmpc.charts.s57.FIXED_CLASSES`) and
  the shoreline constructions.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from vesselmpc.charts.enc import polygon_parts, to_ned
from vesselmpc.charts.s57 import (
    DEPTH_AREA_CLASSES,
    FIXED_CLASSES,
    LAND_CLASSES,
    SOUNDING_CLASSES,
    STRUCTURE_CLASSES,
    Cell,
)
from vesselmpc.geodesy import LocalFrame

_MARGIN_DEG = 0.01
"""The window is widened by this (deg) before clipping in lon/lat."""


@dataclass(frozen=True)
class Danger:
    """A charted obstruction, wreck or rock shallower than the limit (NED m).

    Attributes:
        object_class: ``OBSTRN``, ``WRECKS`` or ``UWTROC``.
        geometry: point, line or area.
        depth_m: ``VALSOU`` (m), ``None`` when not given.
        isolated: it lies in water at least as deep as the limit.
    """

    object_class: str
    geometry: BaseGeometry
    depth_m: float | None
    isolated: bool


@dataclass(frozen=True)
class CellPicture:
    """The charted features of cells within a window, NED m (shapely ``x`` north).

    Attributes:
        limit_m: draught plus under-keel clearance, m.
        depth_areas: ``(area, DRVAL1 m)``, NaN when not given; shallowest first.
        land: the land areas.
        safety_contour: the edge of the depth areas shallower than ``limit_m`` (lines).
        dangers: the obstructions, wrecks and rocks shallower than ``limit_m``.
        structures: ``(object class, geometry)`` of the shoreline constructions and
            the structures fixed in the water.
    """

    limit_m: float
    depth_areas: tuple[tuple[Polygon, float], ...]
    land: tuple[Polygon, ...]
    safety_contour: BaseGeometry
    dangers: tuple[Danger, ...]
    structures: tuple[tuple[str, BaseGeometry], ...]


def cell_picture(cells: Sequence[Cell], origin: LocalFrame, draught_m: float,
                 under_keel_clearance_m: float,
                 window: tuple[float, float, float, float]) -> CellPicture:
    """The features of ``cells`` within ``window`` = ``(north min, east min, north max,
    east max)`` (m, NED at ``origin``), at the limit ``draught_m +
    under_keel_clearance_m``."""
    limit = draught_m + under_keel_clearance_m
    n0, e0, n1, e1 = window
    corners = [origin.to_geodetic(n, e) for n in (n0, n1) for e in (e0, e1)]
    lats, lons = [c[0] for c in corners], [c[1] for c in corners]
    box = (min(lons) - _MARGIN_DEG, min(lats) - _MARGIN_DEG,
           max(lons) + _MARGIN_DEG, max(lats) + _MARGIN_DEG)
    areas: list[tuple[Polygon, float]] = []
    land: list[Polygon] = []
    dangers: list[tuple[str, BaseGeometry, float | None]] = []
    structures: list[tuple[str, BaseGeometry]] = []
    for cell in cells:
        for f in cell.features:
            clipped = shapely.clip_by_rect(f.geometry, *box)
            if clipped.is_empty:
                continue
            if f.object_class in DEPTH_AREA_CLASSES + LAND_CLASSES:
                depth = np.nan if f.depth_m is None else f.depth_m
                for part in polygon_parts(shapely.make_valid(to_ned(clipped, origin))):
                    if f.object_class in LAND_CLASSES:
                        land.append(part)
                    else:
                        areas.append((part, float(depth)))
            elif f.object_class in SOUNDING_CLASSES:
                if f.depth_m is None or f.depth_m < limit:
                    dangers.append((f.object_class, to_ned(clipped, origin), f.depth_m))
            elif f.object_class in STRUCTURE_CLASSES + FIXED_CLASSES:
                structures.append((f.object_class, to_ned(clipped, origin)))
    areas.sort(key=lambda a: -np.inf if np.isnan(a[1]) else a[1])
    shallow = [a for a, d in areas if not d >= limit]
    deep = shapely.union_all([a for a, d in areas if d >= limit]) if areas else None
    contour = (shapely.union_all(shallow).boundary if shallow
               else shapely.GeometryCollection())
    if deep is not None and not deep.is_empty:
        contour = contour.intersection(deep.buffer(1.0))  # not where shallow meets land
    return CellPicture(limit, tuple(areas), tuple(land), contour,
                       tuple(Danger(c, g, d, bool(deep is not None
                                                  and deep.covers(g.centroid)))
                             for c, g, d in dangers),
                       tuple(structures))

