"""The collision-avoidance planner sees the same situation through the AIS link (at 0 s
latency) as from the simulated targets directly (the shipped multi_target scenario)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from vesselmpc.ais.link import AisLink, LinkConfig, link_ships, planner_targets
from vesselmpc.geodesy import LocalFrame
from vesselmpc.paths import resolve_scenario
from vesselmpc.scenario.loader import load_scenario
from vesselmpc.sim import build


def _planner_pair() -> tuple[Any, ...]:
    """The scenario, its OCP description, targets and two identical planners."""
    scenario = load_scenario(resolve_scenario("multi_target"))
    description = build.build_description(scenario)
    targets = build.build_targets(scenario, "ipopt")
    direct = build.build_collision_avoidance(scenario, description)
    via_ais = build.build_collision_avoidance(scenario, description)
    return scenario, description, targets, direct, via_ais


def test_zero_latency_link_gives_the_planner_the_same_picture() -> None:
    scenario, description, targets, direct, via_ais = _planner_pair()
    assert direct is not None and via_ais is not None
    link = AisLink(LocalFrame(58.76, 10.49), link_ships(targets), LinkConfig())
    own = scenario.own_ship.initial
    psi, speed = math.radians(own.heading_deg), own.surge
    n_steps = description.horizon.steps
    stage_times = np.arange(n_steps + 1) * description.horizon.sample_time
    n_p = via_ais.layout.size
    worst = 0.0
    differ = 0
    for t in np.arange(0.0, scenario.scenario.duration, 5.0):
        x = np.array([speed * math.cos(psi) * t, speed * math.sin(psi) * t, psi, speed,
                      0.0, 0.0])
        truth = [tgt.track(float(t)) for tgt in targets]
        heard = planner_targets(link.tracks(float(t)), targets)
        worst = max([worst] + [float(np.hypot(*(h.position - s.position)))
                               for h, s in zip(heard, truth, strict=True)])
        a = direct.update(float(t), x, truth)
        b = via_ais.update(float(t), x, heard)
        if (a.situations, a.side, a.track_side, a.astern) != (
                b.situations, b.side, b.track_side, b.astern):
            differ += 1
            continue
        pa, pb = np.zeros((n_steps + 1, n_p)), np.zeros((n_steps + 1, n_p))
        direct.fill(float(t), x, float(t) + stage_times, pa)
        via_ais.fill(float(t), x, float(t) + stage_times, pb)
        # predicted target positions: 1 m now, growing over the horizon with the
        # velocity error: at first the coding's SOG (0.05 kn) and COG (0.05 deg)
        # rounding, 0.032 m/s at 11 kn; once the tracker has two minutes of straight
        # positions, its fitted velocity: 0.004 m/s (0.8 m at 200 s)
        diff = np.max(np.abs(pa - pb), axis=1)
        assert np.all(diff <= 1.0 + (0.032 if t < 120.0 else 0.004) * stage_times)
    assert worst < 1.0
    # the same COLREGs labels in the same order; a label may change one step (5 s)
    # later or earlier where TCPA crosses its 600 s threshold at a sample: the
    # scenario puts T2's and T3's CPAs 599.997 s and 599.996 s after the samples at
    # 500 s and 900 s, so a few mm/s of track error flip them
    ha, hb = direct.history(), via_ais.history()
    assert {k: [lab for _, lab in v] for k, v in ha.items()} == {
        k: [lab for _, lab in v] for k, v in hb.items()}
    for tid in ha:
        for (ta, _), (tb, _) in zip(ha[tid], hb[tid], strict=True):
            assert abs(ta - tb) <= 5.0
    # ... so the steps that differ are at most one per label change
    assert differ <= sum(len(v) for v in ha.values())
