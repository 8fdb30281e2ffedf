"""Elliptic disks as 3x3 quadrics and their separation condition (7.6)-(7.13), app. B.

An elliptic ship domain centred at ``(north, east)`` with heading ``psi`` (NED, rad,
clockwise from north) and semi-axes ``a`` (along the heading) and ``b`` is the set
of points ``X = [n, e, 1]`` with ``X^T M X <= 0``, where (7.8) in NED reads::

        [ A    B    -(A n0 + B e0)                ]
    M = [ B    C    -(B n0 + C e0)                ]
        [ .    .    A n0^2 + 2 B n0 e0 + C e0^2 - 1 ]

    A = cos^2/a^2 + sin^2/b^2,  C = sin^2/a^2 + cos^2/b^2,  B = sin(2 psi)/2 (1/a^2 - 1/b^2)

(the 2x2 block is ``R diag(1/a^2, 1/b^2) R^T`` with ``R = rotation_2d(psi)``). The
source prints ``-B`` off the diagonal, which describes the mirror image (heading
``-psi``); it only goes unnoticed when ``sin(2 psi) = 0``.

Characteristic polynomial (7.9): ``det(lambda A - B) = C3 l^3 + C2 l^2 + C1 l + C0``
with (for 3x3 matrices, derived from ``det(A + t B)``)::

    C3 = det A,  C2 = -tr(adj(A) B),  C1 = tr(A adj(B)),  C0 = -det B.

Discriminant (Theorem B.2; (7.11) is misprinted): ``Delta = 18 C3 C2 C1 C0 - 4 C2^3 C0
+ C2^2 C1^2 - 4 C3 C1^3 - 27 C3^2 C0^2``. For two disks ``C3 < 0 < C0``, so there is
always one positive root. Theorem B.1: the disks are separate iff the other two roots
are real, negative and distinct. Proposition 7.1 (sufficient): ``C2 < 0`` and
``Delta > 0``. Exact (necessary and sufficient): ``Delta > 0`` gives three distinct
real roots, and by Descartes' rule (exact when all roots are real) the sign pattern
``(-, +, -, +)`` of ``(C3, C2, C1, C0)``, i.e. ``C2 > 0 and C1 < 0``, is the only one
with three positive roots; so separate iff ``Delta > 0 and (C2 < 0 or C1 > 0)``.

Scaling (the trap of SPEC 5): with lengths in metres the matrix entries span
``1/a^2 ~ 1e-4`` to ``n0^2/b^2 ~ 1e5`` and ``Delta`` is of degree 12 in them. Three
steps, none of which changes a sign:

1. translate to the own ship's centre (an affine change of coordinates multiplies
   ``P`` by a positive constant; the coefficients then have the closed form of
   :func:`normalized_coefficients`) and divide all lengths by a reference length
   ``L`` (default: the own semi-major axis), so that no entry carries powers of
   the metre;
2. scale the matrices by ``alpha = (a' b')^(2/3)`` and ``beta = (a_t' b_t')^(2/3)``
   (primes: non-dimensional semi-axes) so that ``C3 = -1`` and ``C0 = 1``:
   ``det(lambda alpha A - beta B)`` has the roots ``lambda beta / alpha`` of the
   original, signs unchanged;
3. divide by powers of ``n = C3^2 + C2^2 + C1^2 + C0^2 >= 2`` (a positive smooth
   function):  ``g1 = -C2 / sqrt(n)`` in ``(-1, 1)`` and ``g2 = Delta / n^2``, with
   ``|g2| <= 54``.

After step 2 the result no longer depends on ``L`` (a length scaling multiplies
``P`` by ``L^4``); step 1 only keeps the intermediate numbers well conditioned.
Measured for two 96 m x 13.5 m domains (Table 7.2), random headings and bearings:
in metres ``Delta`` goes from 3e-20 (150 m) to 7e-7 (4 km) and ``C2`` from 2e-5 to
4e-2; after steps 1-2 ``Delta`` reaches 5e18 at 4 km; the scaled ``g1`` stays in
``(-1, 1)``, ``g2`` in about ``[-7, 1.2]``, far targets (1..4 km) give ``g1`` in
[0.01, 1] and ``g2`` in [4e-4, 0.3]; gradients are at most about 4 per metre and
3e2 per radian at close quarters (150 m), below 0.1 per metre and 11 per radian
from 200 m on, and vanish far away. Proposition 7.1 reads ``g1 > 0 and g2 > 0``.

Proposition 7.1 is not symmetric in the two disks: it holds for ``(own, target)``
iff ``C2 < 0``, for ``(target, own)`` iff ``C1 > 0`` (the reversed polynomial), so
the exact test above is "Proposition 7.1 in either order". In one order it can be
very conservative, e.g. two Table 7.2 domains, target abeam with its bow pointing
at own side: separate from 109.5 m centre distance, Proposition 7.1 for
``(own, target)`` only from 689.5 m, for ``(target, own)`` from 109.5 m.
"""

from __future__ import annotations

from typing import Literal, NamedTuple

import numpy as np
from numpy.typing import NDArray

from vesselmpc.colav._expr import Expr, cos_sin
from vesselmpc.conventions import BoolArray, FloatArray


class EllipticDisk(NamedTuple):
    """An elliptic disk: centre (m, NED), heading (rad) and semi-axes (m).

    Fields may be floats, numpy arrays (broadcast together) or CasADi expressions.
    """

    north: Expr
    east: Expr
    psi: Expr
    semi_major: Expr
    semi_minor: Expr


class Quadric(NamedTuple):
    """Upper triangle of the symmetric 3x3 matrix of an elliptic disk (7.8)."""

    m11: Expr
    m12: Expr
    m13: Expr
    m22: Expr
    m23: Expr
    m33: Expr


class Coefficients(NamedTuple):
    """``C3, C2, C1, C0`` of ``det(lambda A - B)`` (7.10)."""

    c3: Expr
    c2: Expr
    c1: Expr
    c0: Expr


class SeparationMargins(NamedTuple):
    """Scaled constraint functions: Proposition 7.1 holds iff both are positive.

    ``g1 = -C2 / sqrt(n)`` and ``g2 = Delta / n^2`` (dimensionless, see the module
    docstring for the scaling).
    """

    g1: Expr
    g2: Expr


def _shape_matrix(psi: Expr, semi_major: Expr, semi_minor: Expr) -> tuple[Expr, Expr, Expr]:
    """``(A, B, C)``: ``Q = [[A, B], [B, C]] = R diag(1/a^2, 1/b^2) R^T``, ``R = R(psi)``."""
    c, s = cos_sin(psi)
    ia = 1.0 / semi_major**2
    ib = 1.0 / semi_minor**2
    return c * c * ia + s * s * ib, c * s * (ia - ib), s * s * ia + c * c * ib


def ellipse_quadric(north: Expr, east: Expr, psi: Expr, semi_major: Expr,
                    semi_minor: Expr) -> Quadric:
    """Matrix (7.8) in NED of the disk at ``(north, east)`` (m) with heading ``psi`` (rad)."""
    qa, qb, qc = _shape_matrix(psi, semi_major, semi_minor)
    m13 = -(qa * north + qb * east)
    m23 = -(qb * north + qc * east)
    m33 = qa * north * north + 2.0 * qb * north * east + qc * east * east - 1.0
    return Quadric(qa, qb, m13, qc, m23, m33)


def disk_quadric(disk: EllipticDisk, origin_north: Expr = 0.0, origin_east: Expr = 0.0,
                 length_ref: Expr = 1.0) -> Quadric:
    """Quadric of ``disk`` in coordinates ``(p - origin) / length_ref`` (dimensionless)."""
    return ellipse_quadric((disk.north - origin_north) / length_ref,
                           (disk.east - origin_east) / length_ref, disk.psi,
                           disk.semi_major / length_ref, disk.semi_minor / length_ref)


def quadric_matrix(q: Quadric) -> FloatArray:
    """The full symmetric matrix, shape ``(..., 3, 3)`` (numpy only)."""
    m = [np.asarray(v, dtype=float) for v in q]
    m11, m12, m13, m22, m23, m33 = np.broadcast_arrays(*m)
    rows = [np.stack([m11, m12, m13], -1), np.stack([m12, m22, m23], -1),
            np.stack([m13, m23, m33], -1)]
    return np.stack(rows, -2)


def _adjugate(q: Quadric) -> Quadric:
    m11, m12, m13, m22, m23, m33 = q
    return Quadric(m22 * m33 - m23 * m23, m13 * m23 - m12 * m33, m12 * m23 - m13 * m22,
                   m11 * m33 - m13 * m13, m12 * m13 - m11 * m23, m11 * m22 - m12 * m12)


def _det(q: Quadric, adj: Quadric) -> Expr:
    return q.m11 * adj.m11 + q.m12 * adj.m12 + q.m13 * adj.m13


def _trace_product(p: Quadric, q: Quadric) -> Expr:
    """``tr(P Q)`` of two symmetric matrices."""
    return (p.m11 * q.m11 + p.m22 * q.m22 + p.m33 * q.m33
            + 2.0 * (p.m12 * q.m12 + p.m13 * q.m13 + p.m23 * q.m23))


def characteristic_coefficients(qa: Quadric, qb: Quadric) -> Coefficients:
    """``C3..C0`` of ``det(lambda A - B)`` (7.9)-(7.10), derived from ``det(A + t B)``."""
    adj_a = _adjugate(qa)
    adj_b = _adjugate(qb)
    return Coefficients(_det(qa, adj_a), -_trace_product(adj_a, qb),
                        _trace_product(qa, adj_b), -_det(qb, adj_b))


def cubic_discriminant(c: Coefficients) -> Expr:
    """Discriminant of ``C3 l^3 + C2 l^2 + C1 l + C0`` (Theorem B.2)."""
    c3, c2, c1, c0 = c
    return (18.0 * c3 * c2 * c1 * c0 - 4.0 * c2**3 * c0 + c2**2 * c1**2
            - 4.0 * c3 * c1**3 - 27.0 * c3**2 * c0**2)


def normalized_coefficients(own: EllipticDisk, target: EllipticDisk,
                            length_ref: Expr | None = None) -> Coefficients:
    """Coefficients of the pair after steps 1-2 of the scaling (``C3 = -1``, ``C0 = 1``).

    Closed form in the own-centred frame: with ``c`` the target centre relative to own
    centre, ``Qa, Qb`` the 2x2 blocks, ``dA = det Qa``, ``dB = det Qb`` and
    ``m = tr(adj(Qa) Qb) = tr(Qa adj(Qb))``, factorising ``B = T^T diag(Qb, -1) T``::

        C3 = -dA,  C2 = m - dA (c^T Qb c - 1),  C1 = dB (c^T Qa c - 1) - m,  C0 = dB,

    free of the cancellations of the general 3x3 expansion far from the own ship.
    ``length_ref`` (m) defaults to the own semi-major axis.
    """
    length = own.semi_major if length_ref is None else length_ref
    cn = (target.north - own.north) / length
    ce = (target.east - own.east) / length
    a1, b1 = own.semi_major / length, own.semi_minor / length
    a2, b2 = target.semi_major / length, target.semi_minor / length
    qa11, qa12, qa22 = _shape_matrix(own.psi, a1, b1)
    qb11, qb12, qb22 = _shape_matrix(target.psi, a2, b2)
    det_a = 1.0 / (a1 * b1) ** 2
    det_b = 1.0 / (a2 * b2) ** 2
    mixed = qa11 * qb22 + qa22 * qb11 - 2.0 * qa12 * qb12
    s_a = qa11 * cn * cn + 2.0 * qa12 * cn * ce + qa22 * ce * ce
    s_b = qb11 * cn * cn + 2.0 * qb12 * cn * ce + qb22 * ce * ce
    # scale A by alpha = dA^(-1/3) = (a1 b1)^(2/3), B by beta = (a2 b2)^(2/3)
    alpha = (a1 * b1) ** (2.0 / 3.0)
    beta = (a2 * b2) ** (2.0 / 3.0)
    c2 = (mixed - det_a * (s_b - 1.0)) * alpha**2 * beta
    c1 = (det_b * (s_a - 1.0) - mixed) * alpha * beta**2
    return Coefficients(-det_a * alpha**3, c2, c1, det_b * beta**3)


def margins_from_coefficients(c: Coefficients) -> SeparationMargins:
    """Step 3 of the scaling: ``g1 = -C2 / sqrt(n)``, ``g2 = Delta / n^2``."""
    n = c.c3**2 + c.c2**2 + c.c1**2 + c.c0**2
    return SeparationMargins(-c.c2 / n**0.5, cubic_discriminant(c) / n**2)


def separation_margins(own: EllipticDisk, target: EllipticDisk,
                       length_ref: Expr | None = None) -> SeparationMargins:
    """Scaled Proposition 7.1 constraint functions ``(g1, g2)``: separate if both > 0.

    One definition for floats, numpy arrays and CasADi expressions; impose
    ``g1 >= eps`` and ``g2 >= eps`` in the NMPC.
    """
    return margins_from_coefficients(normalized_coefficients(own, target, length_ref))


def separation_constraints(own_north: Expr, own_east: Expr, own_psi: Expr, own_a: Expr,
                           own_b: Expr, target_north: Expr, target_east: Expr,
                           target_psi: Expr, target_a: Expr, target_b: Expr,
                           length_scale: Expr | None = None) -> SeparationMargins:
    """:func:`separation_margins` with flat arguments (m, rad): ``(g1, g2)``, feasible >= 0.

    ``length_scale`` (m) is the reference length of step 1 (default: ``own_a``).
    """
    return separation_margins(EllipticDisk(own_north, own_east, own_psi, own_a, own_b),
                              EllipticDisk(target_north, target_east, target_psi, target_a,
                                           target_b), length_scale)


def _numpy_disk(disk: EllipticDisk) -> EllipticDisk:
    return EllipticDisk(*(np.asarray(v, dtype=float) for v in disk))


def prop71_separate(own: EllipticDisk, target: EllipticDisk,
                    length_ref: float | None = None) -> BoolArray:
    """Proposition 7.1 (sufficient): ``C2 < 0 and Delta > 0``, elementwise (numpy)."""
    g = separation_margins(_numpy_disk(own), _numpy_disk(target), length_ref)
    return np.asarray((g.g1 > 0.0) & (g.g2 > 0.0))


def characteristic_roots(c: Coefficients) -> NDArray[np.complex128]:
    """Roots of the cubic, shape ``(..., 3)``: batched eigenvalues of companion matrices."""
    c3, c2, c1, c0 = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in c))
    comp = np.zeros((*c3.shape, 3, 3))
    comp[..., 0, 0] = -c2 / c3
    comp[..., 0, 1] = -c1 / c3
    comp[..., 0, 2] = -c0 / c3
    comp[..., 1, 0] = 1.0
    comp[..., 2, 1] = 1.0
    return np.asarray(np.linalg.eigvals(comp), dtype=np.complex128)


def exact_separate(own: EllipticDisk, target: EllipticDisk, length_ref: float | None = None,
                   method: Literal["descartes", "roots"] = "descartes",
                   tolerance: float = 1e-9) -> BoolArray:
    """Theorem B.1: separate iff two distinct real negative roots, elementwise (numpy).

    ``"descartes"``: ``Delta > 0 and (C2 < 0 or C1 > 0)`` (closed form, fastest).
    ``"roots"``: count the roots; real when ``|Im| <= tolerance * max(1, |root|)``,
    distinct when they differ by more than ``tolerance`` relative.
    Touching disks count as not separate; within rounding of touching either answer
    can come out.
    """
    c = normalized_coefficients(_numpy_disk(own), _numpy_disk(target), length_ref)
    if method == "descartes":
        delta = cubic_discriminant(c)
        return np.asarray((delta > 0.0) & ((c.c2 < 0.0) | (c.c1 > 0.0)))
    if method != "roots":
        raise ValueError(f"method must be 'descartes' or 'roots', got {method!r}")
    roots = characteristic_roots(c)
    scale = np.maximum(1.0, np.abs(roots))
    real = np.abs(roots.imag) <= tolerance * scale
    negative = real & (roots.real < 0.0)
    two = np.sum(negative, axis=-1) == 2
    lowest = np.sort(roots.real, axis=-1)  # with two negative roots: the first two
    gap = lowest[..., 1] - lowest[..., 0]
    distinct = gap > tolerance * np.maximum(1.0, np.abs(lowest[..., 0]))
    return np.asarray(two & distinct)
