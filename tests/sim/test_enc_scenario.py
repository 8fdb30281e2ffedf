"""The shipped scenarios on the NOAA cell US4MD81M in closed loop (acados): a head-on,
an overtaking squeezed by a head-on, and a crossing from starboard against the 7 m
contour, each at draught 6 m with 1 m under-keel clearance. No collision, no domain
violation, no failed solve, and no grounding judged by a separate GDAL reading of the
cell (pyogrio and pymap3d directly, not vesselmpc's chart reader)."""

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
SCENARIOS = ("enc_chesapeake_headon", "enc_chesapeake_overtaking", "enc_chesapeake_crossing")
# a hazard at any draught: land, shoreline constructions and what stands in the water
ALWAYS = ("LNDARE", "SLCONS", "PILPNT", "OFSPLF", "MORFAC", "PONTON", "HULKES", "PYLONS",
          "FSHFAC", "BCNLAT", "BCNCAR", "BCNISD", "BCNSAW", "BCNSPP")
BY_DEPTH = (("DEPARE", "DRVAL1"), ("DRGARE", "DRVAL1"), ("OBSTRN", "VALSOU"),
            ("WRECKS", "VALSOU"), ("UWTROC", "VALSOU"))


@cache
def run(name: str) -> tuple[SimulationRecord, dict[str, Any]]:
    record = run_scenario(load_scenario(resolve_scenario(name)))
    return record, run_summary(record)


@cache
def _hazards_by_gdal(limit_m: float, lat0: float, lon0: float) -> shapely.Geometry:
    """What is charted shallower than ``limit_m`` or of unknown depth, and what stands
    in the water at any depth, as charted (points and lines as they are), in NED m
    around ``(lat0, lon0)``."""
    layers = {str(n) for n in pyogrio.list_layers(CELL)[:, 0]}
    parts = []
    for layer, depth in [(name, None) for name in ALWAYS] + list(BY_DEPTH):
        if layer not in layers:
            continue
        meta, _, wkb, values = pyogrio.raw.read(CELL, layer=layer)
        geoms = shapely.from_wkb(wkb)
        if depth is not None:
            d = np.asarray(values[list(meta["fields"]).index(depth)], dtype=float)
            geoms = geoms[~(d >= limit_m)]
        parts.extend(g for g in geoms if g is not None)

    def to_ned(lonlat: np.ndarray) -> np.ndarray:
        n, e, _ = pymap3d.geodetic2ned(lonlat[:, 1], lonlat[:, 0], 0.0, lat0, lon0, 0.0)
        return np.column_stack([n, e])

    return shapely.union_all(shapely.transform(np.array(parts, dtype=object), to_ned))


@pytest.mark.parametrize("name", SCENARIOS)
def test_no_collision_no_violation_no_failed_solve(name: str) -> None:
    record, s = run(name)
    chart = record.scenario["chart"]
    assert (chart["draught_m"], chart["under_keel_clearance_m"]) == (6.0, 1.0)
    assert chart["files"][0].startswith("US4MD81M")
    assert s["collision"] is False
    assert s.get("domain_violations", 0) == 0
    assert s["solver_failures"] == 0 and s["last_resort_steps"] == 0
    assert s["grounding"] is False and s["grounded_samples"] == 0


@pytest.mark.parametrize("name", SCENARIOS)
def test_the_hull_centre_keeps_half_the_beam_from_every_hazard_by_gdal(name: str) -> None:
    record, _ = run(name)
    origin = record.scenario["origin"]
    chart = record.scenario["chart"]
    hazards = _hazards_by_gdal(float(chart["draught_m"]) + float(chart["under_keel_clearance_m"]),
                               float(origin["lat_deg"]), float(origin["lon_deg"]))
    centres = shapely.points(record.fine_x[:, StateIndex.X], record.fine_x[:, StateIndex.Y])
    distance = shapely.distance(centres, hazards)
    assert float(distance.min()) > 0.5 * float(record.own["beam"])


def test_the_overtaking_passes_the_slow_ship_to_starboard_and_the_head_on_port_to_port(
        ) -> None:
    record, s = run("enc_chesapeake_overtaking")
    fx = np.asarray(record.fine_x)
    slow, head_on = (np.asarray(t) for t in record.targets_fine)
    heading = float(record.scenario["own_ship"]["initial"]["heading_deg"])
    across = np.array([-np.sin(np.radians(heading)), np.cos(np.radians(heading))])  # stbd
    ahead = np.array([np.cos(np.radians(heading)), np.sin(np.radians(heading))])
    # where own ship draws level with the slow ship, it is on the slow ship's starboard
    rel = fx[:, 0:2] - slow[:, 0:2]
    level = int(np.argmin(np.abs(rel @ ahead)))
    assert float(rel[level] @ across) > 100.0
    # the southbound ship passes on own ship's port side
    rel2 = head_on[:, 0:2] - fx[:, 0:2]
    abeam = int(np.argmin(np.abs(rel2 @ ahead)))
    assert float(rel2[abeam] @ across) < -100.0
    assert s["min_distance_m"] > 200.0


def test_the_crossing_gives_way_and_passes_astern() -> None:
    record, s = run("enc_chesapeake_crossing")
    fx = np.asarray(record.fine_x)
    target = np.asarray(record.targets_fine[0])
    decisions = record.planner["decisions"]
    assert decisions[0]["situations"]["T1"] == "crossing_give_way"
    assert decisions[0]["course_offset_deg"] >= 0.0  # to starboard, never to port
    # own ship crosses the target's track astern of it: when own ship reaches the
    # target's track line, the target is already past (to own ship's port side)
    course = np.radians(float(record.scenario["targets"][0]["course_deg"]))
    normal = np.array([-np.sin(course), np.cos(course)])
    side = (fx[:, 0:2] - target[0, 0:2]) @ normal
    crossed = int(np.flatnonzero(np.sign(side) != np.sign(side[0]))[0])
    east_of_own = (target[crossed, 0:2] - fx[crossed, 0:2]) @ np.array([0.0, 1.0])
    assert east_of_own < 0.0
    assert s["min_distance_m"] > 200.0
