"""DCPA/TCPA and the passing side, against hand-computed cases (NED)."""

import math

import numpy as np
import pytest

from vesselmpc.colav.cpa import closest_approach, lateral_offset_at_cpa, passing_side


def test_hand_computed_cases() -> None:
    # head-on, 100 m offset to the east: r = (1000, 100), w = (-10, 0)
    c = closest_approach([0, 0], [5, 0], [1000, 100], [-5, 0])
    assert float(c.tcpa) == pytest.approx(100.0)  # -(r.w)/|w|^2 = 10000/100
    assert float(c.dcpa) == pytest.approx(100.0)
    assert float(c.range) == pytest.approx(math.hypot(1000, 100))
    assert float(c.range_rate) == pytest.approx(-10000 / math.hypot(1000, 100))
    # crossing on a collision course: both reach (1000, 0) at t = 200 s
    c = closest_approach([0, 0], [5, 0], [1000, 1000], [0, -5])
    assert float(c.tcpa) == pytest.approx(200.0)
    assert float(c.dcpa) == pytest.approx(0.0, abs=1e-9)
    # diverging: the CPA was 50 s ago, at zero distance
    c = closest_approach([0, 0], [1, 0], [-100, 0], [-1, 0])
    assert float(c.tcpa) == pytest.approx(-50.0)
    assert float(c.dcpa) == pytest.approx(0.0, abs=1e-9)
    assert float(c.range_rate) > 0.0
    # same velocity: range constant, TCPA 0, DCPA the current range
    c = closest_approach([0, 0], [3, 4], [30, 40], [3, 4])
    assert float(c.tcpa) == 0.0
    assert float(c.dcpa) == pytest.approx(50.0)
    # 3-4-5 relative geometry: r = (0, 50), w = (-4, -3): tcpa = 150/25 = 6 s,
    # CPA offset = r + 6 w = (-24, 32), |.| = 40
    c = closest_approach([0, 0], [0, 0], [0, 50], [-4, -3])
    assert float(c.tcpa) == pytest.approx(6.0)
    assert float(c.dcpa) == pytest.approx(40.0)


def test_vectorised_over_leading_dimensions() -> None:
    own_p = np.zeros((2, 3, 2))
    own_v = np.array([5.0, 0.0])
    tgt_p = np.broadcast_to([1000.0, 100.0], (2, 3, 2))
    tgt_v = np.array([-5.0, 0.0])
    c = closest_approach(own_p, own_v, tgt_p, tgt_v)
    assert c.dcpa.shape == (2, 3) and c.tcpa.shape == (2, 3)
    np.testing.assert_allclose(c.tcpa, 100.0)
    np.testing.assert_allclose(c.dcpa, 100.0)


def test_passing_side_head_on() -> None:
    # own heading north; target ahead, coming south, slightly to the WEST: passes to port
    assert passing_side([0, 0], [5, 0], 0.0, [2000, -30], [-5, 0]) == "port"
    assert passing_side([0, 0], [5, 0], 0.0, [2000, 30], [-5, 0]) == "starboard"
    # the same picture rotated: own heading east, target ahead slightly NORTH (port)
    assert passing_side([0, 0], [0, 5], math.pi / 2, [30, 2000], [0, -5]) == "port"
    # collision course: no side
    assert passing_side([0, 0], [5, 0], 0.0, [1000, 1000], [0, -5]) == "none"
    # overtaking on own starboard side of a slower target ahead (target passes to port)
    assert passing_side([0, 0], [5, 0], 0.0, [500, -20], [2, 0]) == "port"
    off = lateral_offset_at_cpa([0, 0], [5, 0], 0.0, [2000, -30], [-5, 0])
    assert float(off) == pytest.approx(-30.0)


def test_one_pair_gives_the_vectorised_result_bit_for_bit() -> None:
    """One (2,) pair takes a float path (the per-step call); it must not differ from
    the array form in a single bit, or the closed loops would depend on the call."""
    rng = np.random.default_rng(7)
    for k in range(2000):
        own_p, own_v = rng.normal(0, 1000, 2), rng.normal(0, 5, 2)
        tgt_p, tgt_v = rng.normal(0, 1000, 2), rng.normal(0, 5, 2)
        if k % 5 == 0:
            tgt_v = own_v.copy()  # no relative motion: TCPA 0
        if k % 7 == 0:
            tgt_p = own_p.copy()  # same position: range 0
        one = closest_approach(own_p, own_v, tgt_p, tgt_v)
        rows = closest_approach(own_p[None], own_v[None], tgt_p[None], tgt_v[None])
        for single, vector in zip(one, rows, strict=True):
            assert np.shape(single) == ()
            assert float(single) == float(vector[0])
