"""Brute-force geometry: signed distance, overlap test, clearances; ship domains."""

import math

import numpy as np
import pytest

from vesselmpc.colav.ellipse import EllipticDisk
from vesselmpc.colav.geometry import (
    boundary_points,
    brute_force_overlap,
    circle_clearance,
    ellipse_clearance,
    quadratic_form,
    signed_distance,
)


def test_signed_distance_matches_dense_boundary_sampling() -> None:
    rng = np.random.default_rng(0)
    theta = np.linspace(0.0, 2 * np.pi, 50_001)
    for _ in range(100):
        a = rng.uniform(1.0, 100.0)
        disk = EllipticDisk(rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-4, 4),
                            a, a / rng.uniform(1.0, 10.0))
        pn = disk.north + rng.normal(0.0, a, 10)
        pe = disk.east + rng.normal(0.0, a, 10)
        bn, be = boundary_points(disk, theta)
        ref = np.min(np.hypot(bn[None, :] - pn[:, None], be[None, :] - pe[:, None]), axis=1)
        ref = np.where(quadratic_form(disk, pn, pe) < 1.0, -ref, ref)
        np.testing.assert_allclose(signed_distance(disk, pn, pe), ref, atol=1e-4 * a)


def test_signed_distance_special_points() -> None:
    d = EllipticDisk(10.0, 20.0, math.pi / 2, 96.0, 13.5)  # heading east
    assert signed_distance(d, 10.0, 20.0) == pytest.approx(-13.5)  # centre
    # on the major axis inside the evolute: nearest point is off the axis
    x = 30.0
    x0 = 96.0**2 * x / (96.0**2 - 13.5**2)
    expected = -math.hypot(x - x0, 13.5 * math.sqrt(1 - (x0 / 96.0) ** 2))
    assert signed_distance(d, 10.0, 20.0 + x) == pytest.approx(expected, rel=1e-9)
    assert signed_distance(d, 10.0, 20.0 + 100.0) == pytest.approx(4.0)  # beyond the bow
    assert signed_distance(d, 10.0 - 20.0, 20.0) == pytest.approx(6.5)  # 20 m to starboard
    circle = EllipticDisk(0.0, 0.0, 0.3, 5.0, 5.0)
    np.testing.assert_allclose(signed_distance(circle, [0.0, 3.0, 8.0], [0.0, 4.0, 0.0]),
                               [-5.0, 0.0, 3.0], atol=1e-12)


def test_brute_force_overlap_on_circles_and_containment() -> None:
    a = EllipticDisk(0.0, 0.0, 0.0, 10.0, 10.0)
    far = EllipticDisk(np.array([15.0, 25.0]), 0.0, 1.0, 10.0, 10.0)
    check = brute_force_overlap(a, far)
    assert check.overlap.tolist() == [True, False]
    np.testing.assert_allclose(check.margin, [(5 / 10) ** 2 - 1, (15 / 10) ** 2 - 1], rtol=1e-9)
    small_inside = EllipticDisk(1.0, 1.0, 0.5, 2.0, 1.0)
    assert bool(brute_force_overlap(a, small_inside).overlap)
    assert bool(brute_force_overlap(small_inside, a).overlap)
    # crossing thin ellipses: centres outside each other, boundaries intersect
    cross_a = EllipticDisk(0.0, 0.0, 0.0, 100.0, 5.0)
    cross_b = EllipticDisk(60.0, 0.0, math.pi / 2, 100.0, 5.0)
    assert bool(brute_force_overlap(cross_a, cross_b).overlap)


def test_ellipse_clearance_on_known_cases() -> None:
    # circles: centre distance minus the radii, overlapping or not ...
    a = EllipticDisk(0.0, 0.0, 0.0, 10.0, 10.0)
    b = EllipticDisk(np.array([11.0, 18.0, 40.0]), 3.0, 0.0, 6.0, 6.0)
    d = np.hypot(b.north, 3.0)
    np.testing.assert_allclose(ellipse_clearance(a, b), d - 16.0, atol=1e-7)
    # ... while a boundary not yet past the other centre; beyond: the deepest point
    # of the smaller boundary, 6 - d from the centre of a, lies 10 - (6 - d) deep
    c = EllipticDisk(4.0, 3.0, 0.0, 6.0, 6.0)
    assert float(ellipse_clearance(a, c)) == pytest.approx(-(10.0 - (6.0 - 5.0)), abs=1e-7)
    # Table 7.2 domains: bow to bow at 200 m (touch at 192 m), side by side at 30 m (27 m)
    own = EllipticDisk(0.0, 0.0, 0.0, 96.0, 13.5)
    ahead = EllipticDisk(200.0, 0.0, math.pi, 96.0, 13.5)
    abeam = EllipticDisk(0.0, 30.0, 0.0, 96.0, 13.5)
    assert float(ellipse_clearance(own, ahead)) == pytest.approx(8.0, abs=1e-6)
    assert float(ellipse_clearance(own, abeam)) == pytest.approx(3.0, abs=1e-6)
    overlap = EllipticDisk(0.0, 20.0, 0.0, 96.0, 13.5)
    assert float(ellipse_clearance(own, overlap)) == pytest.approx(-7.0, abs=1e-6)


def test_clearance_sign_agrees_with_brute_force_over_a_large_batch() -> None:
    # (the speed of the batch is measured by `vesselmpc bench --suite geometry`)
    rng = np.random.default_rng(1)
    n = 15000
    own = EllipticDisk(0.0, 0.0, rng.uniform(-np.pi, np.pi, n), 96.0, 13.5)
    d, ang = rng.uniform(0.0, 400.0, n), rng.uniform(-np.pi, np.pi, n)
    tgt = EllipticDisk(d * np.cos(ang), d * np.sin(ang), rng.uniform(-np.pi, np.pi, n),
                       96.0, 13.5)
    clearance = ellipse_clearance(own, tgt)
    brute = brute_force_overlap(own._replace(psi=own.psi[:500]),
                                tgt._replace(north=tgt.north[:500], east=tgt.east[:500],
                                             psi=tgt.psi[:500]))
    assert np.array_equal(clearance[:500] < 0.0, brute.overlap)
    assert clearance.shape == (n,) and np.all(np.isfinite(clearance))
    for i in range(0, n, 1500):  # the batch gives each pair's own clearance
        single = ellipse_clearance(EllipticDisk(0.0, 0.0, float(own.psi[i]), 96.0, 13.5),
                                   EllipticDisk(float(tgt.north[i]), float(tgt.east[i]),
                                                float(tgt.psi[i]), 96.0, 13.5))
        assert float(single) == pytest.approx(float(clearance[i]), abs=1e-9)


def test_circle_clearance_broadcasts() -> None:
    own = np.zeros((3, 2))
    tgt = np.array([[100.0, 0.0], [0.0, 50.0], [30.0, 40.0]])
    np.testing.assert_allclose(circle_clearance(own, tgt, 100.0), [0.0, -50.0, -50.0])
