"""Elliptic disks: matrix (7.8), coefficients, discriminant, Proposition 7.1, exact test."""

import math
from typing import Literal

import casadi as ca
import numpy as np
import pytest

from vesselmpc.colav.ellipse import (
    Coefficients,
    EllipticDisk,
    characteristic_coefficients,
    characteristic_roots,
    cubic_discriminant,
    disk_quadric,
    ellipse_quadric,
    exact_separate,
    normalized_coefficients,
    prop71_separate,
    quadric_matrix,
    separation_constraints,
    separation_margins,
)
from vesselmpc.colav.geometry import brute_force_overlap, ellipse_clearance


def random_pairs(n: int, seed: int) -> tuple[EllipticDisk, EllipticDisk]:
    """Sizes 5..300 m (log-uniform), aspect ratios 1..10, any headings; centre distance
    0..1.3 (a1 + a2) for 90 % of the pairs (overlapping to just clear), up to 20 (a1 + a2)
    for the rest (far)."""
    rng = np.random.default_rng(seed)
    a1 = np.exp(rng.uniform(np.log(5.0), np.log(300.0), n))
    a2 = np.exp(rng.uniform(np.log(5.0), np.log(300.0), n))
    b1, b2 = a1 / rng.uniform(1.0, 10.0, n), a2 / rng.uniform(1.0, 10.0, n)
    scale = np.where(rng.uniform(size=n) < 0.9, rng.uniform(0.0, 1.3, n),
                     rng.uniform(1.3, 20.0, n))
    d, ang = scale * (a1 + a2), rng.uniform(0.0, 2 * np.pi, n)
    own = EllipticDisk(rng.uniform(-2e3, 2e3, n), rng.uniform(-2e3, 2e3, n),
                       rng.uniform(-np.pi, np.pi, n), a1, b1)
    tgt = EllipticDisk(own.north + d * np.cos(ang), own.east + d * np.sin(ang),
                       rng.uniform(-np.pi, np.pi, n), a2, b2)
    return own, tgt


def pick(disk: EllipticDisk, i: int) -> EllipticDisk:
    return EllipticDisk(*(float(np.asarray(v)[i]) for v in disk))


# -- matrix (7.8) in NED ---------------------------------------------------------------
@pytest.mark.parametrize("psi", [0.0, math.pi / 4, 1.0, -2.5, math.pi])
def test_matrix_contains_bow_and_starboard_points_in_ned(psi: float) -> None:
    a, b, n0, e0 = 96.0, 13.5, 250.0, -40.0
    M = quadric_matrix(ellipse_quadric(n0, e0, psi, a, b))
    fwd = np.array([math.cos(psi), math.sin(psi)])  # heading, clockwise from north
    stb = np.array([-math.sin(psi), math.cos(psi)])  # body y to starboard

    def value(p: np.ndarray) -> float:
        X = np.array([p[0], p[1], 1.0])
        return float(X @ M @ X)

    centre = np.array([n0, e0])
    assert value(centre) == pytest.approx(-1.0)
    assert value(centre + 0.99 * a * fwd) < 0.0 < value(centre + 1.01 * a * fwd)
    assert value(centre + 0.99 * b * stb) < 0.0 < value(centre + 1.01 * b * stb)
    assert value(centre - 0.99 * b * stb) < 0.0 < value(centre + 1.5 * b * fwd + 1.01 * b * stb)
    assert np.linalg.det(M) < 0.0  # (7.8): det < 0


def test_source_sign_of_b_would_mirror_the_ellipse() -> None:
    # the printed (7.8) has -B off the diagonal: at psi = 45 deg that is the disk at -45 deg
    q = ellipse_quadric(0.0, 0.0, math.pi / 4, 96.0, 13.5)
    mirrored = ellipse_quadric(0.0, 0.0, -math.pi / 4, 96.0, 13.5)
    assert q.m12 == pytest.approx(-mirrored.m12)
    bow = 90.0 * np.array([math.cos(math.pi / 4), math.sin(math.pi / 4), 0.0]) + [0, 0, 1]
    M, Mm = quadric_matrix(q), quadric_matrix(mirrored)
    assert bow @ M @ bow < 0.0 < bow @ Mm @ bow


# -- coefficients and discriminant ------------------------------------------------------
def test_coefficients_match_the_expanded_determinant() -> None:
    own, tgt = random_pairs(50, seed=1)
    lam = np.array([-2.0, -0.5, 0.7, 3.0])
    for i in range(50):
        qa = disk_quadric(pick(own, i), own.north[i], own.east[i], 96.0)
        qb = disk_quadric(pick(tgt, i), own.north[i], own.east[i], 96.0)
        A, B = quadric_matrix(qa), quadric_matrix(qb)
        fit = np.polyfit(lam, [np.linalg.det(x * A - B) for x in lam], 3)
        c = np.array(characteristic_coefficients(qa, qb))
        np.testing.assert_allclose(c, fit, rtol=1e-7, atol=1e-9 * np.max(np.abs(fit)))
        assert c[0] == pytest.approx(np.linalg.det(A)) and c[3] == pytest.approx(-np.linalg.det(B))
        assert c[0] < 0.0 < c[3]


def test_closed_form_coefficients_match_the_general_expansion() -> None:
    own, tgt = random_pairs(2000, seed=9)
    length = own.semi_major
    raw = characteristic_coefficients(disk_quadric(own, own.north, own.east, length),
                                      disk_quadric(tgt, own.north, own.east, length))
    alpha = (own.semi_major * own.semi_minor / length**2) ** (2 / 3)
    beta = (tgt.semi_major * tgt.semi_minor / length**2) ** (2 / 3)
    closed = normalized_coefficients(own, tgt)
    for k, (r, c) in enumerate(zip(reversed(raw), reversed(closed), strict=True)):
        np.testing.assert_allclose(r * alpha**k * beta ** (3 - k), c, rtol=1e-6)
    # the general expansion also works uncentred, in metres (same signs)
    metres = characteristic_coefficients(disk_quadric(own), disk_quadric(tgt))
    near = np.hypot(tgt.north - own.north, tgt.east - own.east) < 3 * (own.semi_major
                                                                        + tgt.semi_major)
    assert np.mean(np.sign(metres.c2[near]) == np.sign(closed.c2[near])) > 0.99


def test_discriminant_is_the_correct_cubic_discriminant() -> None:
    # roots r: Delta = C3^4 prod (ri - rj)^2 ; (7.11) misprints 18 C3 C2 C1 C0 as 18 C3 C2 C0 C0
    for roots, lead in [((1.0, 2.0, 3.0), 1.0), ((-4.0, -0.5, 2.0), -2.0), ((1.0, 1.0, 5.0), 3.0)]:
        c = Coefficients(*(lead * np.poly(roots)))
        r1, r2, r3 = roots
        expected = lead**4 * ((r1 - r2) * (r1 - r3) * (r2 - r3)) ** 2
        assert cubic_discriminant(c) == pytest.approx(expected, abs=1e-9)
    # complex pair: negative
    assert cubic_discriminant(Coefficients(1.0, 0.0, 1.0, 1.0)) < 0.0


def test_sign_conditions_are_invariant_to_positive_scaling() -> None:
    own, tgt = random_pairs(400, seed=2)
    qa = disk_quadric(own, own.north, own.east, own.semi_major)
    qb = disk_quadric(tgt, own.north, own.east, own.semi_major)
    c = characteristic_coefficients(qa, qb)
    delta = cubic_discriminant(c)
    for alpha, beta in [(1e-3, 7.0), (50.0, 0.02), (3.0, 3.0)]:
        sa = type(qa)(*(alpha * v for v in qa))
        sb = type(qb)(*(beta * v for v in qb))
        cs = characteristic_coefficients(sa, sb)
        # C_k scales with alpha^k beta^(3-k) > 0
        for k, (orig, scaled) in enumerate(zip(reversed(c), reversed(cs), strict=True)):
            np.testing.assert_allclose(scaled, alpha**k * beta ** (3 - k) * orig, rtol=1e-6)
        assert np.array_equal(np.sign(cs.c2), np.sign(c.c2))
        assert np.array_equal(np.sign(cubic_discriminant(cs)), np.sign(delta))
    # the scaled margins do not depend on the reference length
    g_a = separation_margins(own, tgt)
    g_b = separation_margins(own, tgt, length_ref=1.0)
    g_c = separation_margins(own, tgt, length_ref=1234.5)
    for x, y in [(g_a, g_b), (g_a, g_c)]:
        np.testing.assert_allclose(x.g1, y.g1, rtol=1e-8, atol=1e-10)
        np.testing.assert_allclose(x.g2, y.g2, rtol=1e-8, atol=1e-10)
    norm = normalized_coefficients(own, tgt)
    np.testing.assert_allclose(norm.c3, -1.0, rtol=1e-12)
    np.testing.assert_allclose(norm.c0, 1.0, rtol=1e-12)


# -- Proposition 7.1 and the exact test against brute force ------------------------------
def test_prop71_never_calls_an_overlapping_pair_separate_and_exact_test_agrees() -> None:
    own, tgt = random_pairs(6000, seed=3)
    brute = brute_force_overlap(own, tgt)
    prop = prop71_separate(own, tgt)
    exact = exact_separate(own, tgt)
    overlapping = brute.overlap
    assert 0.2 < overlapping.mean() < 0.6  # the sample covers both cases
    assert not np.any(prop & overlapping)
    assert not np.any(prop & ~exact)  # sufficient condition implies the exact one
    # exact test vs brute force: disagreement only within a band near touching
    disagree = exact == overlapping
    if np.any(disagree):
        clearance = ellipse_clearance(own, tgt)[disagree]
        size = np.maximum(own.semi_major, tgt.semi_major)[disagree]
        assert np.all(np.abs(clearance) < 1e-6 * size)
    conservative = float(np.mean(~prop[~overlapping]))
    print(f"\nProp. 7.1 flags {conservative:.1%} of {np.sum(~overlapping)} separate pairs; "
          f"exact/brute disagreements: {int(np.sum(disagree))}")
    assert 0.0 < conservative < 0.5
    # the exact test is Proposition 7.1 in either order
    assert np.array_equal(exact, prop | prop71_separate(tgt, own))
    assert np.array_equal(exact, exact_separate(tgt, own))


def test_exact_and_brute_force_agree_just_either_side_of_touching() -> None:
    own, tgt = random_pairs(300, seed=4)
    rel_n, rel_e = tgt.north - own.north, tgt.east - own.east
    direction = np.arctan2(rel_e, rel_n)
    lo, hi = np.zeros(300), np.full(300, 2.0 * (own.semi_major + tgt.semi_major))

    def at(d: np.ndarray) -> EllipticDisk:
        return tgt._replace(north=own.north + d * np.cos(direction),
                            east=own.east + d * np.sin(direction))

    for _ in range(80):  # bisection on the exact test: touching distance
        mid = 0.5 * (lo + hi)
        sep = exact_separate(own, at(mid))
        hi, lo = np.where(sep, mid, hi), np.where(sep, lo, mid)
    touch = 0.5 * (lo + hi)
    inside, outside = at(touch * (1 - 1e-6)), at(touch * (1 + 1e-6))
    assert np.all(brute_force_overlap(own, inside).overlap)
    assert not np.any(brute_force_overlap(own, outside).overlap)
    assert not np.any(prop71_separate(own, inside))
    np.testing.assert_allclose(ellipse_clearance(own, at(touch)), 0.0, atol=1e-6 * hi.max())


def test_roots_method_agrees_with_closed_form() -> None:
    own, tgt = random_pairs(3000, seed=5)
    by_roots = exact_separate(own, tgt, method="roots")
    closed = exact_separate(own, tgt)
    assert np.mean(by_roots == closed) > 0.999
    roots = characteristic_roots(normalized_coefficients(own, tgt))
    # one positive real root always (C3 < 0 < C0); separate pairs: two distinct negative
    real = np.abs(roots.imag) < 1e-9 * np.maximum(1.0, np.abs(roots))
    assert np.all(np.sum(real & (roots.real > 0), axis=-1) >= 1)
    assert np.all(np.sum(real[closed] & (roots.real[closed] < 0), axis=-1) == 2)
    with pytest.raises(ValueError, match="method"):
        exact_separate(own, tgt, method="nope")  # type: ignore[arg-type]


def test_table_7_2_canonical_touching_distances() -> None:
    # two 96 m x 13.5 m domains: bow to bow touch at 192 m, side by side at 27 m
    own = EllipticDisk(0.0, 0.0, 0.0, 96.0, 13.5)
    for bearing, psi_t, touch in [(0.0, math.pi, 192.0), (math.pi / 2, 0.0, 27.0),
                                  (0.0, math.pi / 2, 96.0 + 13.5)]:
        for d, expected in [(touch * 0.999, False), (touch * 1.001, True)]:
            tgt = EllipticDisk(d * math.cos(bearing), d * math.sin(bearing), psi_t, 96.0, 13.5)
            assert bool(exact_separate(own, tgt)) is expected
            assert bool(prop71_separate(own, tgt)) is expected
    # target abeam pointing at own side: exact from 109.5 m, Prop. 7.1 much later
    tgt = EllipticDisk(0.0, 200.0, -math.pi / 2, 96.0, 13.5)
    assert bool(exact_separate(own, tgt)) and not bool(prop71_separate(own, tgt))
    assert bool(prop71_separate(tgt, own))


# -- CasADi: one definition -------------------------------------------------------------
def test_casadi_and_numpy_agree() -> None:
    s = ca.SX.sym("s", 10)
    g = separation_constraints(*(s[i] for i in range(10)))
    f = ca.Function("g", [s], [ca.vertcat(g.g1, g.g2)])
    own, tgt = random_pairs(500, seed=6)
    args = np.stack([own.north, own.east, own.psi, own.semi_major, own.semi_minor,
                     tgt.north, tgt.east, tgt.psi, tgt.semi_major, tgt.semi_minor])
    ref = separation_margins(own, tgt)
    out = np.array(f.map(500)(args))
    np.testing.assert_allclose(out[0], ref.g1, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(out[1], ref.g2, rtol=1e-12, atol=1e-14)
    assert np.all(np.abs(out[0]) < 1.0) and np.all(np.abs(out[1]) <= 54.0)


def test_scaled_constraints_and_gradients_are_well_conditioned() -> None:
    # Table 7.2 domains, 200 m .. 4 km: values and gradients within 1e-3 .. 1e3 scale
    x, t = ca.SX.sym("x", 3), ca.SX.sym("t", 3)
    g = separation_margins(EllipticDisk(x[0], x[1], x[2], 96.0, 13.5),
                           EllipticDisk(t[0], t[1], t[2], 96.0, 13.5))
    G = ca.vertcat(g.g1, g.g2)
    f = ca.Function("f", [x, t], [G, ca.jacobian(G, x)])
    rng = np.random.default_rng(7)
    for d in [200.0, 500.0, 1000.0, 4000.0]:
        for _ in range(50):
            ang = rng.uniform(-np.pi, np.pi)
            own = [0.0, 0.0, rng.uniform(-np.pi, np.pi)]
            val, jac = f(own, [d * math.cos(ang), d * math.sin(ang), rng.uniform(-np.pi, np.pi)])
            val, jac = np.array(val).ravel(), np.array(jac)
            assert np.all(np.abs(val) <= 2.0)
            assert np.all(np.abs(jac) <= 1e2)
        if d >= 1000.0:
            assert np.all(val > 1e-4)  # far pairs: clearly feasible, not vanishing


def test_exact_test_on_a_fine_grid_equals_the_pairwise_answers() -> None:
    # one vectorised call over 15000 pairs gives each pair's own answer (the speed of
    # that call is measured by `vesselmpc bench --suite geometry`, not here)
    own, tgt = random_pairs(15000, seed=8)
    methods: tuple[Literal["descartes", "roots"], ...] = ("descartes", "roots")
    for method in methods:
        batch = exact_separate(own, tgt, method=method)
        assert batch.shape == (15000,) and batch.dtype == bool
        for i in range(0, 15000, 75):
            single = exact_separate(pick(own, i), pick(tgt, i), method=method)
            assert bool(single) == bool(batch[i]), (method, i)
    assert 0.05 < float(np.mean(exact_separate(own, tgt))) < 0.95  # both answers occur
