"""S-57 electronic navigational chart cells, read through GDAL's S-57 driver (pyogrio).

A cell is its base file ``NAME.000`` with the update files ``NAME.001``, ``NAME.002``,
... beside it, which GDAL applies in sequence when it opens the base (its default
``UPDATES=APPLY``). :func:`read_cell` reads the layers' names, the
dataset identification (``DSID``: edition ``DSID_EDTN``, update ``DSID_UPDN``,
compilation scale ``DSPM_CSCL``, depth unit ``DSPM_DUNI``), the coverage (``M_COVR``
with ``CATCOV = 1``) and the features of the object classes that can be hazards, in
WGS-84 lon/lat as GDAL gives them. Before GDAL sees a file, its ISO 8211 record
structure is walked, so a truncated or corrupt cell is an error rather than a chart
with features silently missing; an update missing from the sequence is an error too
(GDAL would stop before it and ignore the later ones without a word). Cells are cached
by path, size and modification time: a run reads each once.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import shapely
import shapely.errors
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from vesselmpc.errors import ConfigError

LAND_CLASSES = ("LNDARE",)
STRUCTURE_CLASSES = ("SLCONS",)
FIXED_CLASSES = ("PILPNT", "OFSPLF", "MORFAC", "PONTON", "HULKES", "PYLONS", "FSHFAC",
                 "BCNLAT", "BCNCAR", "BCNISD", "BCNSAW", "BCNSPP")
"""Structures fixed in the water, hazards at any draught: piles, offshore platforms,
mooring facilities (dolphins, posts, mooring buoys), pontoons, hulks, bridge pylons,
fishing facilities (stakes, traps) and beacons (docs/charts.md, "S-57 cells")."""
DEPTH_AREA_CLASSES = ("DEPARE", "DRGARE")  # depth: DRVAL1
SOUNDING_CLASSES = ("OBSTRN", "WRECKS", "UWTROC")  # depth: VALSOU
HAZARD_CLASSES = (LAND_CLASSES + STRUCTURE_CLASSES + FIXED_CLASSES + DEPTH_AREA_CLASSES
                  + SOUNDING_CLASSES)
METRES = 1
"""``DSPM_DUNI`` of depths in metres (S-57 Appendix A, attribute DUNI)."""
COVERAGE_AVAILABLE = 1
"""``CATCOV`` of an ``M_COVR`` area the cell covers (2: no coverage available)."""
_UPDATE = re.compile(r"\.(\d{3})$")


@dataclass(frozen=True)
class CellFeature:
    """One feature of a hazard object class, as charted.

    Attributes:
        object_class: the S-57 object class acronym, e.g. ``"DEPARE"``.
        geometry: point, line or area in WGS-84 (x lon, y lat, deg).
        depth_m: ``DRVAL1`` of a depth or dredged area, ``VALSOU`` of an obstruction,
            wreck or rock (m, positive down, negative when drying); ``None`` when the
            attribute is not given, and for land, shoreline constructions and the
            structures of :data:`FIXED_CLASSES`.
    """

    object_class: str
    geometry: BaseGeometry
    depth_m: float | None


@dataclass(frozen=True)
class Cell:
    """An S-57 cell as GDAL reads it, updates applied.

    Attributes:
        path: the base cell ``.000``.
        name: the data set name (``DSID_DSNM`` without its extension).
        edition: ``DSID_EDTN``; update: ``DSID_UPDN`` (the last update applied).
        issue_date: ``DSID_ISDT`` (``YYYYMMDD``) of the last file read.
        scale: compilation scale, ``DSPM_CSCL`` (1 : scale).
        layers: the names of the layers GDAL lists (:func:`layer_counts` counts them).
        coverage: the ``M_COVR`` areas with ``CATCOV = 1``, lon/lat deg.
        features: the features of :data:`HAZARD_CLASSES`.
        updates: the update files GDAL applied, in order.
    """

    path: Path
    name: str
    edition: int
    update: int
    issue_date: str
    scale: int
    layers: tuple[str, ...]
    coverage: Polygon | MultiPolygon
    features: tuple[CellFeature, ...]
    updates: tuple[Path, ...]

    @property
    def bounds_deg(self) -> tuple[float, float, float, float]:
        """``(lon min, lat min, lon max, lat max)`` of the coverage, deg."""
        lon0, lat0, lon1, lat1 = self.coverage.bounds
        return float(lon0), float(lat0), float(lon1), float(lat1)


def is_cell(path: str | Path) -> bool:
    """Whether ``path`` names an S-57 file by its extension (``.000``, ``.001``, ...)."""
    return _UPDATE.search(str(path)) is not None


def update_files(base: Path) -> tuple[Path, ...]:
    """The update files of the base cell ``base`` in sequence.

    Raises:
        ConfigError: an update missing from the sequence while a later one exists
            (GDAL stops at the gap and ignores the rest).
    """
    stem = base.name[:-4]
    numbers = {}
    for candidate in base.parent.iterdir():
        match = _UPDATE.search(candidate.name)
        if (match and candidate.name[:-4].upper() == stem.upper() and candidate.is_file()
                and int(match.group(1)) > 0):
            numbers[int(match.group(1))] = candidate
    found = []
    for number in range(1, max(numbers, default=0) + 1):
        if number not in numbers:
            later = ", ".join(numbers[n].name for n in sorted(numbers) if n > number)
            raise ConfigError(str(base), f"update {stem}.{number:03d} is missing while "
                              f"{stem}.{max(numbers):03d} is present: updates apply in "
                              f"sequence, and GDAL would stop after "
                              f"{stem}.{number - 1:03d}, silently leaving out {later}")
        found.append(numbers[number])
    return tuple(found)


def check_iso8211(path: Path) -> None:
    """Walk the ISO 8211 records of ``path`` (each leader gives its record's length).

    Raises:
        ConfigError: not an ISO 8211 file, a record leader that is not one, or a file
            that ends inside a record (truncated) or has bytes after the last one.
    """
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ConfigError(str(path), f"cannot read the cell: {exc.strerror}") from None
    size = len(data)
    if size < 24 or not data[:5].isdigit() or data[6:7] != b"L":
        raise ConfigError(str(path), "not an S-57 cell: the file does not start with an "
                          "ISO 8211 data descriptive record")
    position, record = 0, 0
    while position < size:
        leader = data[position:position + 24]
        if len(leader) < 24 or not leader[:5].isdigit() or int(leader[:5]) < 24:
            raise ConfigError(str(path), f"corrupt S-57 cell: record {record} at byte "
                              f"{position} has no valid ISO 8211 leader")
        length = int(leader[:5])
        if position + length > size:
            raise ConfigError(str(path), f"truncated S-57 cell: record {record} at byte "
                              f"{position} is {length} bytes long but the file ends "
                              f"after {size - position}")
        if data[position + length - 1:position + length] != b"\x1e":
            raise ConfigError(str(path), f"corrupt S-57 cell: record {record} at byte "
                              f"{position} does not end with a field terminator")
        position += length
        record += 1


def read_cell(path: str | Path) -> Cell:
    """The cell whose base file is ``path`` (``.000``), its updates applied by GDAL.

    Raises:
        ConfigError: an update file given instead of the base, a missing update, a
            truncated or corrupt file, a cell GDAL cannot open, depths not in metres,
            or GDAL applying fewer updates than the folder holds.
    """
    base = Path(path)
    match = _UPDATE.search(base.name)
    if match is None or int(match.group(1)) != 0:
        raise ConfigError(str(base), f"give the base cell {base.name[:-4]}.000: its update "
                          "files beside it are applied to it")
    if not base.is_file():
        raise ConfigError(str(base), "no such cell file")
    updates = update_files(base)
    stamp = tuple((str(p), p.stat().st_size, p.stat().st_mtime_ns) for p in (base, *updates))
    return _read(str(base.resolve()), stamp)


@functools.lru_cache(maxsize=8)
def _read(path: str, stamp: tuple[tuple[str, int, int], ...]) -> Cell:
    import pyogrio
    from pyogrio.errors import DataLayerError, DataSourceError

    base = Path(path)
    for file, _, _ in stamp:
        check_iso8211(Path(file))
    try:
        names = [str(n) for n in pyogrio.list_layers(path)[:, 0]]
        dsid = _table(path, "DSID", ["DSID_DSNM", "DSID_EDTN", "DSID_UPDN", "DSID_ISDT",
                                     "DSPM_CSCL", "DSPM_DUNI"], geometry=False)
        coverage = _table(path, "M_COVR", ["CATCOV"])
        features = [f for cls in HAZARD_CLASSES if cls in names
                    for f in _features(path, cls)]
    except (DataSourceError, DataLayerError, shapely.errors.GEOSException) as exc:
        raise ConfigError(path, f"GDAL cannot read the S-57 cell: {exc}") from None
    if not dsid[0].size:
        raise ConfigError(path, "corrupt S-57 cell: no data set identification (DSID)")
    unit = dsid[1]["DSPM_DUNI"][0]
    if unit is not None and int(unit) != METRES:
        raise ConfigError(path, f"depths are in unit DSPM_DUNI = {unit}; only metres "
                          f"({METRES}) are read")
    update = int(dsid[1]["DSID_UPDN"][0] or 0)
    if update < len(stamp) - 1:
        raise ConfigError(path, f"GDAL applied updates up to {update} but "
                          f"{Path(stamp[-1][0]).name} is present")
    catcov = coverage[1]["CATCOV"]
    areas = [g for g, c in zip(coverage[0], catcov, strict=True)
             if g is not None and c is not None and int(c) == COVERAGE_AVAILABLE
             and g.geom_type in ("Polygon", "MultiPolygon")]
    if not areas:
        raise ConfigError(path, "the cell has no coverage area (M_COVR with CATCOV = 1)")
    united = shapely.union_all(shapely.make_valid(np.array(areas, dtype=object)))
    cover = united if isinstance(united, Polygon | MultiPolygon) else MultiPolygon(
        [g for g in getattr(united, "geoms", []) if isinstance(g, Polygon)])
    name = str(dsid[1]["DSID_DSNM"][0] or base.name)
    return Cell(base, name.rsplit(".", 1)[0], int(dsid[1]["DSID_EDTN"][0] or 0), update,
                str(dsid[1]["DSID_ISDT"][0] or ""), int(dsid[1]["DSPM_CSCL"][0] or 0),
                tuple(names), cover, tuple(features), tuple(Path(p) for p, _, _ in stamp[1:]))


def clear_cache() -> None:
    """Forget the cells read so far (the next :func:`read_cell` reads through GDAL)."""
    _read.cache_clear()


def layer_counts(cell: Cell) -> tuple[tuple[str, int], ...]:
    """Every layer of ``cell`` with its feature count, as GDAL counts them (each layer
    is read apart: about 40 ms a layer for a 3.6 MB cell)."""
    import pyogrio
    from pyogrio.errors import DataLayerError, DataSourceError

    path = str(cell.path)
    try:
        return tuple((name, int(pyogrio.read_info(path, layer=name, force_feature_count=True)
                                ["features"])) for name in cell.layers)
    except (DataSourceError, DataLayerError) as exc:
        raise ConfigError(path, f"GDAL cannot read the S-57 cell: {exc}") from None


def _table(path: str, layer: str, columns: list[str], *, geometry: bool = True
           ) -> tuple[np.ndarray, dict[str, list[Any]]]:
    """Geometries (shapely, lon/lat) and the ``columns`` of ``layer`` (None if absent)."""
    from pyogrio.raw import read

    meta, fids, wkb, values = read(path, layer=layer, read_geometry=geometry,
                                   return_fids=True)
    fields = [str(f) for f in meta["fields"]]
    count = len(fids)
    table: dict[str, list[Any]] = {}
    for column in columns:
        if column in fields:
            table[column] = [_value(v) for v in values[fields.index(column)]]
        else:
            table[column] = [None] * count
    geoms = (shapely.from_wkb(wkb) if geometry and wkb is not None
             else np.array([None] * count, dtype=object))
    return np.asarray(geoms, dtype=object), table


def _value(value: object) -> Any:
    """A GDAL attribute value with its nulls (None, NaN, empty string) as ``None``."""
    if value is None or (isinstance(value, float) and not np.isfinite(value)):
        return None
    if isinstance(value, bytes):
        value = value.decode("latin-1")
    if isinstance(value, str) and not value.strip():
        return None
    if isinstance(value, np.generic):
        return value.item()
    return value


def _features(path: str, object_class: str) -> list[CellFeature]:
    attribute = "DRVAL1" if object_class in DEPTH_AREA_CLASSES else "VALSOU"
    geoms, table = _table(path, object_class, [attribute])
    out = []
    for geometry, depth in zip(geoms, table[attribute], strict=True):
        if geometry is None or geometry.is_empty:
            continue
        value = (None if object_class not in DEPTH_AREA_CLASSES + SOUNDING_CLASSES
                 or depth is None else float(depth))
        out.append(CellFeature(object_class, geometry, value))
    return out
