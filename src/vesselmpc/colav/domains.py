"""Ship domains of chapter 7.1.1/7.2: one value type for circles and ellipses.

A :class:`Domain` is one ship's own domain, centred on the ship (the source's choice):
a circle of radius ``R_o`` (7.2)-(7.5) or an ellipse with semi-axes ``a`` along the
heading and ``b`` across it (7.6)-(7.13). A :class:`DomainPair` is own ship's domain,
a target's domain and the safety distance ``D_s`` between them, with the one
combined test every part of the package uses (planner, metrics, scoring):

- circles: keep the centre distance at least ``R = R_own + R_target + D_s`` (7.3)
  (Table 7.1: 40 + 40 + 20 = 100 m);
- ellipses: own ellipse ``(a, b)`` along own heading and the target's enlarged by
  ``D_s``, ``(a_t + D_s, b_t + D_s)`` along its heading, must be separate (the exact
  test of Theorem B.1, :func:`vesselmpc.colav.ellipse.exact_separate`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum
from typing import Any, Protocol, TypeVar

import numpy as np
from numpy.typing import ArrayLike

from vesselmpc.colav.ellipse import EllipticDisk, exact_separate
from vesselmpc.colav.geometry import ellipse_clearance
from vesselmpc.conventions import BoolArray, FloatArray
from vesselmpc.errors import ConfigError


class DomainShape(StrEnum):
    """Ship-domain geometry used by the collision constraints."""

    CIRCLE = "circle"
    ELLIPSE = "ellipse"


def _positive(field: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value) or value <= 0.0:
        raise ConfigError(field, f"must be a positive finite number of metres, got {value!r}")
    return float(value)


class EllipseSizes(Protocol):
    """A settings section that gives an ellipse's semi-axes (m; None: not given)."""

    @property
    def semi_major(self) -> float | None: ...

    @property
    def semi_minor(self) -> float | None: ...


SizesT = TypeVar("SizesT", bound=EllipseSizes)


def checked_axes(sizes: SizesT) -> SizesT:
    """``sizes`` if it gives both semi-axes or neither, the minor one not exceeding the
    major one (which lies along the heading); else ValueError. The validator of the
    settings sections that give a domain's sizes."""
    if (sizes.semi_major is None) != (sizes.semi_minor is None):
        raise ValueError("give both semi_major and semi_minor (or neither)")
    if sizes.semi_major is not None and sizes.semi_minor is not None \
            and sizes.semi_minor > sizes.semi_major:
        raise ValueError("semi_minor must not exceed semi_major")
    return sizes


@dataclass(frozen=True)
class Domain:
    """One ship's domain, centred on the ship (m).

    Build with :meth:`circle`, :meth:`ellipse` or :meth:`from_sizes`. A circle has
    ``radius`` only, an ellipse ``semi_major`` (along the heading) and ``semi_minor``
    (across it, at most ``semi_major``) only; anything else is a :class:`ConfigError`.
    """

    shape: DomainShape
    radius: float | None = None
    semi_major: float | None = None
    semi_minor: float | None = None

    def __post_init__(self) -> None:
        try:
            shape = DomainShape(self.shape)
        except ValueError:
            raise ConfigError("domain.shape", f"must be one of "
                              f"{[s.value for s in DomainShape]}, got {self.shape!r}") from None
        object.__setattr__(self, "shape", shape)
        if shape is DomainShape.CIRCLE:
            object.__setattr__(self, "radius", _positive("domain.radius", self.radius))
            if self.semi_major is not None or self.semi_minor is not None:
                raise ConfigError("domain.semi_major", "a circular domain has a radius only")
            return
        a = _positive("domain.semi_major", self.semi_major)
        b = _positive("domain.semi_minor", self.semi_minor)
        if b > a:
            raise ConfigError("domain.semi_minor", f"must not exceed semi_major ({a} m), "
                              f"got {b} m")
        if self.radius is not None:
            raise ConfigError("domain.radius", "an elliptical domain has semi-axes only")
        object.__setattr__(self, "semi_major", a)
        object.__setattr__(self, "semi_minor", b)

    @classmethod
    def circle(cls, radius: float) -> Domain:
        """A circular domain of ``radius`` R_o (m)."""
        return cls(DomainShape.CIRCLE, radius=radius)

    @classmethod
    def ellipse(cls, semi_major: float, semi_minor: float) -> Domain:
        """An elliptical domain, ``semi_major`` along the heading (m)."""
        return cls(DomainShape.ELLIPSE, semi_major=semi_major, semi_minor=semi_minor)

    @classmethod
    def from_sizes(cls, shape: DomainShape | str, radius: float | None = None,
                   semi_major: float | None = None, semi_minor: float | None = None,
                   where: str = "domain") -> Domain:
        """The domain of ``shape`` from the sizes a scenario gives (the others unused).

        A missing or bad size raises :class:`ConfigError` naming ``where.<field>``.
        """
        try:
            if DomainShape(shape) is DomainShape.CIRCLE:
                if radius is None:
                    raise ConfigError("domain.radius", "required for circular domains")
                return cls.circle(radius)
            if semi_major is None or semi_minor is None:
                raise ConfigError("domain.semi_major",
                                  "semi_major and semi_minor are required for elliptical "
                                  "domains")
            return cls.ellipse(semi_major, semi_minor)
        except ConfigError as exc:
            raise ConfigError(exc.field.replace("domain", where, 1), exc.problem) from None
        except ValueError:
            raise ConfigError(f"{where}.shape", f"must be one of "
                              f"{[s.value for s in DomainShape]}, got {shape!r}") from None

    @classmethod
    def from_dict(cls, data: dict[str, Any], where: str = "domain") -> Domain:
        """Inverse of :meth:`as_dict` (records)."""
        return cls.from_sizes(data.get("shape", ""), data.get("radius"),
                              data.get("semi_major"), data.get("semi_minor"), where)

    def as_dict(self) -> dict[str, Any]:
        """``{"shape", "radius", "semi_major", "semi_minor"}`` (JSON-ready)."""
        return {"shape": self.shape.value, "radius": self.radius,
                "semi_major": self.semi_major, "semi_minor": self.semi_minor}

    @property
    def axes(self) -> tuple[float, float]:
        """``(along, across)`` the heading, m: ``(R, R)`` for a circle."""
        if self.radius is not None:
            return self.radius, self.radius
        return float(self.semi_major or 0.0), float(self.semi_minor or 0.0)

    @property
    def half_width(self) -> float:
        """Extent across the heading, m (R or b)."""
        return self.axes[1]

    def enlarged(self, distance: float) -> Domain:
        """The domain grown by ``distance`` (m) on every axis."""
        if self.shape is DomainShape.CIRCLE:
            return Domain.circle(float(self.radius or 0.0) + distance)
        a, b = self.axes
        return Domain.ellipse(a + distance, b + distance)

    def disk(self, north: ArrayLike, east: ArrayLike, psi: ArrayLike) -> EllipticDisk:
        """The domain of a ship at ``(north, east)`` (m) with heading ``psi`` (rad)."""
        a, b = self.axes
        return EllipticDisk(north, east, psi, a, b)


def _poses(name: str, value: ArrayLike) -> FloatArray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != 3:
        raise ConfigError(name, f"expected poses [north, east, heading] (..., 3), "
                          f"got shape {arr.shape}")
    return arr


@dataclass(frozen=True)
class DomainPair:
    """Own ship's domain, a target's and the safety distance D_s (m): the combined test.

    Both domains must have the same shape (the OCP's collision constraints are built
    for one).
    """

    own: Domain
    target: Domain
    safety_distance: float = 0.0

    def __post_init__(self) -> None:
        if self.own.shape is not self.target.shape:
            raise ConfigError("domain.shape", f"own ship's domain is a {self.own.shape.value}, "
                              f"the target's a {self.target.shape.value}: use one shape")
        d = self.safety_distance
        if isinstance(d, bool) or not isinstance(d, (int, float)) or not math.isfinite(d) \
                or d < 0.0:
            raise ConfigError("collision.safety_distance",
                              f"must be a finite number >= 0 m, got {d!r}")
        object.__setattr__(self, "safety_distance", float(d))

    @property
    def shape(self) -> DomainShape:
        return self.own.shape

    @property
    def target_with_safety(self) -> Domain:
        """The target's domain grown by D_s (what own domain must stay clear of)."""
        return self.target.enlarged(self.safety_distance)

    @property
    def radius(self) -> float:
        """Circles: the centre distance ``R = R_own + R_target + D_s`` (7.3) to keep, m."""
        if self.shape is not DomainShape.CIRCLE:
            raise ConfigError("domain.shape", "a separation radius exists for circles only")
        return float(self.own.radius or 0.0) + float(self.target.radius or 0.0) \
            + self.safety_distance

    @property
    def contact_distance(self) -> float:
        """Centre distance at which the domains touch passing abeam, m
        (``R`` for circles, ``b_own + b_target + D_s`` for ellipses)."""
        return self.own.half_width + self.target.half_width + self.safety_distance

    @property
    def reach(self) -> float:
        """No overlap is possible beyond this centre distance, m."""
        return self.own.axes[0] + self.target.axes[0] + self.safety_distance

    def separate(self, own_poses: ArrayLike, target_poses: ArrayLike) -> BoolArray:
        """Where the domains are apart, elementwise over ``(..., 3)`` poses
        ``[north, east, heading]`` (m, rad). Circles touching count as apart
        (``distance >= R``), ellipses touching as not."""
        own = _poses("own poses", own_poses)
        tgt = _poses("target poses", target_poses)
        dist = np.hypot(tgt[..., 0] - own[..., 0], tgt[..., 1] - own[..., 1])
        if self.shape is DomainShape.CIRCLE:
            return np.asarray(dist >= self.radius)
        out = np.ones(np.broadcast_shapes(own.shape[:-1], tgt.shape[:-1]), dtype=bool)
        near = dist < self.reach
        if np.any(near):
            own_b = np.broadcast_to(own, (*out.shape, 3))[near]
            tgt_b = np.broadcast_to(tgt, (*out.shape, 3))[near]
            out[near] = exact_separate(self.own.disk(own_b[:, 0], own_b[:, 1], own_b[:, 2]),
                                       self.target_with_safety.disk(tgt_b[:, 0], tgt_b[:, 1],
                                                                    tgt_b[:, 2]))
        return out

    def violated(self, own_poses: ArrayLike, target_poses: ArrayLike) -> BoolArray:
        """Where the domains overlap (see :meth:`separate`)."""
        return np.asarray(~self.separate(own_poses, target_poses))

    def clearance(self, own_poses: ArrayLike, target_poses: ArrayLike) -> FloatArray:
        """Clearance (m), elementwise: circles ``distance - R``; ellipses the distance
        between the disks, negative inside (:func:`~vesselmpc.colav.geometry.ellipse_clearance`)."""
        own = _poses("own poses", own_poses)
        tgt = _poses("target poses", target_poses)
        if self.shape is DomainShape.CIRCLE:
            dist = np.hypot(tgt[..., 0] - own[..., 0], tgt[..., 1] - own[..., 1])
            return np.asarray(dist - self.radius)
        return ellipse_clearance(self.own.disk(own[..., 0], own[..., 1], own[..., 2]),
                                 self.target_with_safety.disk(tgt[..., 0], tgt[..., 1],
                                                              tgt[..., 2]))
