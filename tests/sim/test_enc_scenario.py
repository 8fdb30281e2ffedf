"""The shipped head-on on the NOAA cell US4MD81M in closed loop (acados): no collision,
no domain violation, no failed solve, and no grounding judged by a separate GDAL
reading of the cell (pyogrio and pymap3d directly, not vesselmpc's chart reader)."""

from functools import cache
from typing import Any

import numpy as np
import pymap3d
import pyogrio
import pytest
import shapely

from vesselmpc.conventions import StateIndex
from vesselmpc.evaluation.summary import run_summary
from vesselmpc.paths import chart_dir, resolve_scenario
from vesselmpc.scenario.loader import load_scenario
from vesselmpc.sim.recording import SimulationRecord
from vesselmpc.sim.runner import run_scenario

pytestmark = [pytest.mark.slow, pytest.mark.acados, pytest.mark.xdist_group("enc_scenario")]

CELL = str(chart_dir() / "enc" / "US4MD81M" / "US4MD81M.000")


@cache
def run() -> tuple[SimulationRecord, dict[str, Any]]:
    record = run_scenario(load_scenario(resolve_scenario("enc_chesapeake_headon")))
    return record, run_summary(record)


def _hazards_by_gdal(draught_m: float, lat0: float, lon0: float) -> shapely.Geometry:
    """Land, shoreline constructions, and depth areas, dredged areas, obstructions,
    wrecks and rocks shallower than the draught or of unknown depth, as charted (points
    and lines as they are), in NED m around ``(lat0, lon0)``."""
    parts = []
    for layer, depth in (("LNDARE", None), ("SLCONS", None), ("DEPARE", "DRVAL1"),
                         ("DRGARE", "DRVAL1"), ("OBSTRN", "VALSOU"), ("WRECKS", "VALSOU"),
                         ("UWTROC", "VALSOU")):
        meta, _, wkb, values = pyogrio.raw.read(CELL, layer=layer)
        geoms = shapely.from_wkb(wkb)
        if depth is not None:
            d = np.asarray(values[list(meta["fields"]).index(depth)], dtype=float)
            geoms = geoms[~(d >= draught_m)]
        parts.extend(g for g in geoms if g is not None)

    def to_ned(lonlat: np.ndarray) -> np.ndarray:
        n, e, _ = pymap3d.geodetic2ned(lonlat[:, 1], lonlat[:, 0], 0.0, lat0, lon0, 0.0)
        return np.column_stack([n, e])

    return shapely.union_all(shapely.transform(np.array(parts, dtype=object), to_ned))


def test_no_collision_no_violation_no_failed_solve() -> None:
    _, s = run()
    assert s["collision"] is False
    assert s.get("domain_violations", 0) == 0
    assert s["solver_failures"] == 0 and s["last_resort_steps"] == 0
    assert s["grounding"] is False and s["grounded_samples"] == 0


def test_the_hull_centre_keeps_half_the_beam_from_every_hazard_by_gdal() -> None:
    record, _ = run()
    origin = record.scenario["origin"]
    hazards = _hazards_by_gdal(float(record.scenario["chart"]["draught_m"]),
                               float(origin["lat_deg"]), float(origin["lon_deg"]))
    centres = shapely.points(record.fine_x[:, StateIndex.X], record.fine_x[:, StateIndex.Y])
    distance = shapely.distance(centres, hazards)
    assert float(distance.min()) > 0.5 * float(record.own["beam"])
