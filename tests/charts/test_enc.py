"""S-57 cells through GDAL on the shipped NOAA cell US4MD81M (offline): the layers and
counts GDAL gives, the hazards at a draught, their placement in the NED frame, the
corridor and the bounds, and the bad cells (truncated, corrupt, a missing update)."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pymap3d
import pyogrio
import pytest
import shapely
from shapely.geometry import LineString, Point

from vesselmpc.charts import Chart, ChartConfig, build_chart
from vesselmpc.charts.enc import (
    MAX_POLYGONS,
    MAX_VERTICES,
    POINT_RADIUS_M,
    SIMPLIFY_M,
    cell_chart,
    select_hazards,
    to_ned,
)
from vesselmpc.charts.obstacle import ObstacleKind
from vesselmpc.charts.s57 import Cell, layer_counts, read_cell
from vesselmpc.errors import ConfigError
from vesselmpc.geodesy import LocalFrame
from vesselmpc.paths import chart_dir, resolve_chart

CELL_DIR = chart_dir() / "enc" / "US4MD81M"
BASE = CELL_DIR / "US4MD81M.000"
ORIGIN = LocalFrame(38.50, -76.42)
# a straight leg up the deep-water channel (m, NED at ORIGIN)
CHANNEL = [[-2775.0, 1745.0], [0.0, 0.0], [5550.0, -1743.0]]


@pytest.fixture(scope="module")
def cell() -> Cell:
    return read_cell(BASE)


@pytest.fixture(scope="module")
def whole(cell: Cell) -> Chart:
    """The whole cell's hazards at draught 6 m, UKC 1 m."""
    return cell_chart([cell], ORIGIN, 6.0, 1.0)


def test_the_shipped_cell_resolves_by_name() -> None:
    assert resolve_chart("US4MD81M") == BASE
    assert resolve_chart("US4MD81M.000") == BASE
    notice = (CELL_DIR / "NOTICE").read_text()
    assert notice.count("NOT FOR NAVIGATION") == 1
    # NOAA's ENC User Agreement, section 3 in NOAA's words, with its address
    assert "https://www.charts.noaa.gov/ENCs/ENC_Agreement.shtml" in notice
    assert "3. Limitations on Use" in notice and "NOT considered" in notice
    assert "https://nauticalcharts.noaa.gov/charts/noaa-enc.html" in notice


def test_layers_and_counts_are_gdals(cell: Cell) -> None:
    counts = dict(layer_counts(cell))
    listed = [str(n) for n in pyogrio.list_layers(str(BASE))[:, 0]]
    assert list(counts) == listed and len(listed) == 66
    for name in ("DEPARE", "LNDARE", "M_COVR"):
        assert counts[name] == pyogrio.read_info(str(BASE), layer=name,
                                                 force_feature_count=True)["features"]
    assert (counts["DEPARE"], counts["LNDARE"], counts["SLCONS"]) == (525, 183, 666)
    assert (counts["OBSTRN"], counts["UWTROC"], counts["FAIRWY"]) == (219, 18, 20)


def test_dataset_identification(cell: Cell) -> None:
    assert (cell.name, cell.edition, cell.update, cell.scale) == ("US4MD81M", 31, 3, 80000)
    assert [p.name for p in cell.updates] == ["US4MD81M.001", "US4MD81M.002", "US4MD81M.003"]
    lon0, lat0, lon1, lat1 = cell.bounds_deg
    assert -76.6 < lon0 < lon1 < -76.0 and 38.35 < lat0 < lat1 < 39.05


def test_hazards_at_a_draught_follow_drval1_and_valsou(cell: Cell) -> None:
    chosen = select_hazards(cell, 6.0, 1.0)
    assert chosen.limit_m == 7.0
    for f in chosen.features:
        assert f.depth_m is None or f.depth_m < 7.0
    left = [f for f in cell.features if f not in chosen.features]
    assert left and all(f.depth_m is not None and f.depth_m >= 7.0 for f in left)
    assert {f.object_class for f in left} <= {"DEPARE", "DRGARE", "OBSTRN", "WRECKS",
                                              "UWTROC"}
    assert chosen.counts["LNDARE"] == 183 and chosen.counts["SLCONS"] == 666
    # a deeper ship sees more of the bay
    assert len(select_hazards(cell, 12.0, 1.0).features) > len(chosen.features)


def test_structures_fixed_in_the_water_are_hazards_at_any_draught(cell: Cell,
                                                                   whole: Chart) -> None:
    # piles, platforms, mooring facilities, pylons, fishing facilities and beacons: at
    # draught 0.1 m (nothing charted deeper matters) every one is still a hazard
    fixed = ("PILPNT", "OFSPLF", "MORFAC", "PYLONS", "FSHFAC", "BCNLAT", "BCNSPP")
    counts = dict(layer_counts(cell))
    shallow = select_hazards(cell, 0.1, 0.0).counts
    for name in fixed:
        assert shallow[name] == counts[name] > 0
    # those charted in water 7 m deep or more lie inside the hazards, each a disc of
    # POINT_RADIUS_M (the bridge pylons, the dolphins, the beacons in the channel)
    deep = shapely.union_all([f.geometry for f in cell.features
                              if f.object_class == "DEPARE" and f.depth_m is not None
                              and f.depth_m >= 7.0 and f.geometry.geom_type == "Polygon"])
    hazards = shapely.union_all([o.polygon for o in whole.obstacles])
    in_deep = [f for f in cell.features if f.object_class in fixed
               and deep.intersects(f.geometry)]
    assert len(in_deep) >= 5
    for f in in_deep:
        assert hazards.contains(to_ned(f.geometry, ORIGIN).buffer(POINT_RADIUS_M - 1.0))
    piers = [o for o in whole.obstacles if o.kind is ObstacleKind.PIER]
    assert any("BCNSPP" in o.name or "MORFAC" in o.name for o in piers)
    # floating aids (buoys) are not hazards: they mark the channel
    assert not any(f.object_class.startswith("BOY") for f in cell.features)


def test_ned_placement_is_geodetic2ned_around_the_origin(cell: Cell) -> None:
    lon, lat = 38.9, -76.4
    n, e, _ = pymap3d.geodetic2ned(lat, lon, 0.0, ORIGIN.lat0_deg, ORIGIN.lon0_deg, 0.0)
    moved = to_ned(Point(lon, lat), ORIGIN)
    assert (moved.x, moved.y) == pytest.approx((n, e), abs=1e-6)


def test_the_hazards_cover_what_is_charted(cell: Cell, whole: Chart) -> None:
    chart = whole
    assert len(chart.obstacles) <= MAX_POLYGONS
    assert sum(shapely.get_num_coordinates(o.polygon) for o in chart.obstacles) \
        <= MAX_VERTICES
    assert all(o.polygon.is_valid for o in chart.obstacles)
    hazards = shapely.union_all([o.polygon for o in chart.obstacles])
    land = [f for f in cell.features if f.object_class == "LNDARE"
            and f.geometry.geom_type == "Polygon"]
    for f in land[::20]:
        charted = shapely.make_valid(to_ned(f.geometry, ORIGIN))
        # grown by the tolerance, then simplified by it: nothing charted is lost
        assert charted.difference(hazards).area <= 1e-3 * charted.area + 1.0
    # a wreck charted as a point is a disc of POINT_RADIUS_M
    wreck = next(f for f in select_hazards(cell, 6.0, 1.0).features
                 if f.object_class == "WRECKS" and f.geometry.geom_type == "Point")
    centre = to_ned(wreck.geometry, ORIGIN)
    assert hazards.contains(centre.buffer(POINT_RADIUS_M - 1.0))


def test_kinds_and_depths_make_them_hazards_at_the_draught(whole: Chart) -> None:
    chart = whole
    assert len(chart.hazards(6.0, 1.0)) == len(chart.obstacles)
    kinds = {o.kind for o in chart.obstacles}
    assert ObstacleKind.LAND in kinds and ObstacleKind.SHOAL in kinds
    assert all(o.depth_m is not None and 0.0 <= o.depth_m < 7.0
               for o in chart.obstacles if o.kind is ObstacleKind.SHOAL)
    assert chart.name == "US4MD81M" and chart.extent is not None


def test_the_corridor_clips_the_hazards(cell: Cell) -> None:
    config = ChartConfig(files=("US4MD81M",), draught_m=6.0, origin_lat_deg=38.5,
                         origin_lon_deg=-76.42, corridor_m=3000.0,
                         corridor_routes=(CHANNEL,))
    chart = build_chart(config, source="s.toml")
    corridor = LineString(CHANNEL).buffer(3000.0 + 2 * SIMPLIFY_M + 1.0)  # grown by it
    assert chart.obstacles and all(corridor.contains(o.polygon) for o in chart.obstacles)
    assert chart.extent is not None and corridor.contains(chart.extent)
    # the deep-water channel itself is clear at 7 m
    assert not any(o.polygon.intersects(LineString(CHANNEL)) for o in chart.obstacles)


def test_a_cell_and_a_geojson_chart_together() -> None:
    config = ChartConfig(files=("US4MD81M", "fjord_approach"), draught_m=6.0,
                         origin_lat_deg=38.5, origin_lon_deg=-76.42,
                         corridor_routes=(CHANNEL,))
    chart = build_chart(config, source="s.toml")
    names = {o.name for o in chart.obstacles}
    assert "Sorland" in names and any(n.startswith("US4MD81M ") for n in names)


def test_a_cell_needs_an_origin() -> None:
    with pytest.raises(ConfigError, match="S-57 cell is charted in lat/lon") as err:
        build_chart(ChartConfig(files=("US4MD81M",), draught_m=6.0), source="s.toml")
    assert err.value.field == "chart.origin_lat_deg"


def _copy(tmp_path: Path, *suffixes: str) -> Path:
    for suffix in suffixes:
        shutil.copy(CELL_DIR / f"US4MD81M{suffix}", tmp_path / f"US4MD81M{suffix}")
    return tmp_path / "US4MD81M.000"


def test_a_truncated_cell(tmp_path: Path) -> None:
    path = tmp_path / "US4MD81M.000"
    path.write_bytes(BASE.read_bytes()[:2_000_000])
    with pytest.raises(ConfigError, match="truncated S-57 cell: record") as err:
        read_cell(path)
    assert err.value.field == str(path)


def test_a_corrupt_cell(tmp_path: Path) -> None:
    data = bytearray(BASE.read_bytes())
    data[1_500_000:1_500_400] = b"\xff" * 400  # inside a record: its leader stays intact
    path = tmp_path / "US4MD81M.000"
    path.write_bytes(bytes(data))
    with pytest.raises(ConfigError, match=r"corrupt S-57 cell: record \d+ at byte \d+"):
        read_cell(path)
    # records intact, but a field tag in a record's directory unknown: GDAL refuses it
    data = bytearray(BASE.read_bytes())
    at = data.index(b"ATTF", 1_500_000)
    data[at:at + 4] = b"ATTX"
    path.write_bytes(bytes(data))
    with pytest.raises(ConfigError, match=r"GDAL cannot read the S-57 cell: .*ATTX"):
        read_cell(path)
    path.write_bytes(b"{\"type\": \"FeatureCollection\"}")
    with pytest.raises(ConfigError, match="not an S-57 cell"):
        read_cell(path)


def test_a_missing_update(tmp_path: Path) -> None:
    path = _copy(tmp_path, ".000", ".001", ".003")
    with pytest.raises(ConfigError, match=r"update US4MD81M\.002 is missing while "
                       r"US4MD81M\.003 is present.*stop after US4MD81M\.001"):
        read_cell(path)


def test_gdal_stops_at_a_gap_in_the_updates(tmp_path: Path) -> None:
    """What the check above guards against: GDAL applies .001, finds no .002, and
    leaves .003 out without an error."""
    path = _copy(tmp_path, ".000", ".001", ".003")
    _, _, _, values = pyogrio.raw.read(str(path), layer="DSID", read_geometry=False,
                                       columns=["DSID_UPDN"])
    assert str(values[0][0]) == "1"


def test_fewer_updates_are_fine(tmp_path: Path) -> None:
    cell = read_cell(_copy(tmp_path, ".000", ".001"))
    assert cell.update == 1 and [p.name for p in cell.updates] == ["US4MD81M.001"]


def test_an_update_file_is_not_a_base(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"give the base cell US4MD81M\.000"):
        read_cell(CELL_DIR / "US4MD81M.001")


def test_a_binary_file_is_not_geojson(tmp_path: Path) -> None:
    path = tmp_path / "chart.geojson"
    path.write_bytes(BASE.read_bytes()[:4096] + b"\x90\x90")
    config = ChartConfig(files=(str(path),), draught_m=6.0)
    with pytest.raises(ConfigError, match="not a GeoJSON file: not UTF-8 text"):
        build_chart(config, source="s.toml")


def test_bounds_hold_with_a_wide_corridor(cell: Cell) -> None:
    corridor = LineString(CHANNEL).buffer(20_000.0)
    chart = cell_chart([cell], ORIGIN, 6.0, 1.0, corridor=corridor)
    assert 0 < len(chart.obstacles) <= MAX_POLYGONS
    areas = np.array([o.polygon.area for o in chart.obstacles])
    assert np.all(areas > 0.0)


def test_several_cells_are_united(tmp_path: Path, cell: Cell) -> None:
    other = read_cell(_copy(tmp_path, ".000", ".001", ".002", ".003"))
    corridor = LineString(CHANNEL).buffer(3000.0)
    one = cell_chart([cell], ORIGIN, 6.0, 1.0, corridor=corridor)
    two = cell_chart([cell, other], ORIGIN, 6.0, 1.0, corridor=corridor)
    assert two.name == "US4MD81M + US4MD81M"
    assert len(two.obstacles) == len(one.obstacles)
    for a, b in zip(one.obstacles, two.obstacles, strict=True):
        # the same hazards twice: the same outline, up to the simplification
        assert shapely.hausdorff_distance(a.polygon, b.polygon) < 2 * SIMPLIFY_M
