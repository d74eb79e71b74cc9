"""Piecewise-linear Euler–Bernoulli cantilever: the gripper's clamping-fixture beam.

The fixture is modelled as a chain of straight, prismatic segments clamped at the origin
and loaded at the free tip by a vertical point load ``P``. Segment ``i`` (1-based) has
length ``L_i``, inclination ``θ_i`` measured from the +x axis, and second moment of area
``I_i``; all segments share one Young's modulus ``E``. Node coordinates are

    x_0 = y_0 = 0,   x_i = x_{i-1} + L_i cos θ_i,   y_i = y_{i-1} + L_i sin θ_i,

and the tip is ``(X_L, Y_L) = (x_N, y_N)``.

Closed form (the paper's):

    δ = (P/E) Σ_i [L_i Δx_i0² − Δx_i0 cos θ_i L_i² + (cos² θ_i / 3) L_i³] / I_i,
    Δx_i0 = X_L − x_{i-1}.

Which integral this is, precisely: with the bending moment ``M = P (X_L − x)`` and the
unit-load moment ``m = X_L − x``, virtual work gives the vertical tip deflection

    δ = (P/E) Σ_i (1/I_i) ∫_0^{L_i} (X_L − x(s))² ds,   x(s) = x_{i-1} + s cos θ_i,

an integral in **arc length** ``s``. Expanding ``(Δx_i0 − s cos θ_i)²`` and integrating
over ``s ∈ [0, L_i]`` yields the bracket above term by term, so the closed form *is* the
arc-length integral, exactly (no approximation). Substituting ``ds = dx / cos θ_i`` turns it
into the x-form ``∫_{x_{i-1}}^{x_i} (X_L − x)² / cos θ_i dx``, which is identical for every
``cos θ_i ≠ 0`` provided the limits are kept in node order (for ``cos θ_i < 0`` the segment
runs towards −x, ``x_i < x_{i-1}`` and ``dx/cos θ_i`` is still a positive ``ds``); for a
vertical segment (``cos θ_i = 0``) the x-form is undefined but the arc-length form, and
hence the closed form, remain valid. :meth:`FixtureBeam.compliance_quadrature_m_per_n`
evaluates the x-form numerically (arc length for near-vertical segments) as an
independent check; the two agree to quadrature round-off.

Model assumptions: small deflections (geometry is the undeformed one), linear elastic
material, bending energy only (axial and shear strain energy are neglected, so a purely
vertical column has zero bending compliance), rigid joints between segments, and a load
that stays vertical.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bistable_gripper.exceptions import ConfigError, check_finite
from bistable_gripper.params import DEFAULT, GripperParams

__all__ = [
    "BeamSegment",
    "FixtureBeam",
    "default_fixture_beam",
    "rectangular_second_moment",
    "series_stiffness",
]

# Below this |cos θ| the x-form's interval [x_{i-1}, x_i] is so narrow that float rounding
# of the node coordinates dominates; the quadrature then integrates in arc length instead.
_VERTICAL_COS_TOL = 1e-6


@dataclass(frozen=True)
class BeamSegment:
    """One straight, prismatic segment of the fixture beam.

    Attributes:
        length_m: Segment length L_i [m], > 0.
        angle_rad: Inclination θ_i from the +x axis, counter-clockwise positive [rad].
        second_moment_m4: Second moment of area I_i about the bending axis [m^4], > 0.

    Raises:
        ConfigError: If a field is not finite or violates its bound; the message names
            the field and its value.
    """

    length_m: float
    angle_rad: float
    second_moment_m4: float

    def __post_init__(self) -> None:
        # object.__setattr__ because the dataclass is frozen; this also normalises to float.
        object.__setattr__(
            self, "length_m", check_finite("length_m", self.length_m, positive=True, unit="m")
        )
        object.__setattr__(self, "angle_rad", check_finite("angle_rad", self.angle_rad, unit="rad"))
        object.__setattr__(
            self,
            "second_moment_m4",
            check_finite("second_moment_m4", self.second_moment_m4, positive=True, unit="m^4"),
        )


@dataclass(frozen=True)
class FixtureBeam:
    """Cantilever made of straight segments, clamped at the origin, tip-loaded vertically.

    The paper's fixture has exactly three segments; any number >= 1 is accepted.

    Attributes:
        segments: The segments from the clamp (node 0) to the tip (node N).
        youngs_modulus_pa: Young's modulus E shared by all segments [Pa], > 0.

    Raises:
        ConfigError: If ``segments`` is empty or holds a non-:class:`BeamSegment`, or if
            ``youngs_modulus_pa`` is not a finite positive number.
    """

    segments: tuple[BeamSegment, ...]
    youngs_modulus_pa: float

    def __post_init__(self) -> None:
        segments = tuple(self.segments)
        if not segments:
            raise ConfigError("segments=() must hold at least one BeamSegment")
        for i, seg in enumerate(segments):
            if not isinstance(seg, BeamSegment):
                raise ConfigError(f"segments[{i}]={seg!r} is not a BeamSegment")
        object.__setattr__(self, "segments", segments)
        object.__setattr__(
            self,
            "youngs_modulus_pa",
            check_finite("youngs_modulus_pa", self.youngs_modulus_pa, positive=True, unit="Pa"),
        )

    def nodes(self) -> np.ndarray:
        """Node coordinates of the undeformed beam.

        Returns:
            Array of shape (N+1, 2) with rows (x_i, y_i) [m]; row 0 is the clamp (0, 0)
            and row N is the tip.
        """
        lengths = np.array([s.length_m for s in self.segments], dtype=float)
        angles = np.array([s.angle_rad for s in self.segments], dtype=float)
        out = np.zeros((len(self.segments) + 1, 2), dtype=float)
        out[1:, 0] = np.cumsum(lengths * np.cos(angles))
        out[1:, 1] = np.cumsum(lengths * np.sin(angles))
        return out

    @property
    def tip(self) -> tuple[float, float]:
        """Tip coordinates (X_L, Y_L) [m]."""
        x, y = self.nodes()[-1]
        return float(x), float(y)

    @property
    def compliance_m_per_n(self) -> float:
        """Bending compliance C_b = δ/P from the paper's closed form [m/N].

        C_b = (1/E) Σ_i [L_i Δx_i0² − Δx_i0 cos θ_i L_i² + (cos² θ_i / 3) L_i³] / I_i with
        Δx_i0 = X_L − x_{i-1}; equal to the arc-length virtual-work integral (see module
        docstring). Always >= 0.
        """
        nodes = self.nodes()
        x_tip = nodes[-1, 0]
        total = 0.0
        for seg, x_start in zip(self.segments, nodes[:-1, 0], strict=True):
            length = seg.length_m
            cos_t = math.cos(seg.angle_rad)
            dx0 = float(x_tip - x_start)
            bracket = length * dx0**2 - dx0 * cos_t * length**2 + (cos_t**2 / 3.0) * length**3
            total += bracket / seg.second_moment_m4
        return total / self.youngs_modulus_pa

    @property
    def stiffness_n_per_m(self) -> float:
        """Bending stiffness k_b = 1/C_b at the tip [N/m]; ``math.inf`` if C_b == 0."""
        compliance = self.compliance_m_per_n
        return math.inf if compliance == 0.0 else 1.0 / compliance

    def deflection_m(self, load_n: float) -> float:
        """Vertical tip deflection δ = C_b P under a vertical tip load (linear theory).

        Args:
            load_n: Tip load P [N]; its sign carries through to δ.

        Returns:
            Tip deflection along the load direction [m].

        Raises:
            ConfigError: If ``load_n`` is not a finite number.
        """
        load = check_finite("load_n", load_n, unit="N")
        return self.compliance_m_per_n * load

    def compliance_quadrature_m_per_n(self) -> float:
        """Compliance by numerical quadrature of the virtual-work integral [m/N].

        Independent reference for :attr:`compliance_m_per_n` (used in tests). Each segment
        contributes ``(1/(E I_i)) ∫_{x_{i-1}}^{x_i} (X_L − x)² / cos θ_i dx`` evaluated with
        :func:`scipy.integrate.quad` in the x-form. For ``cos θ_i < 0`` the limits run from
        the larger to the smaller x and are swapped together with the sign of
        ``cos θ_i``, so the integrand stays positive. For a (near-)vertical segment,
        ``|cos θ_i| < 1e-6``, the x-form degenerates and the arc-length form
        ``∫_0^{L_i} (X_L − x_{i-1} − s cos θ_i)² ds`` is integrated instead.

        Returns:
            C_b [m/N].
        """
        from scipy import integrate  # imported when used: the closed form serves the runs

        nodes = self.nodes()
        x_tip = float(nodes[-1, 0])
        total = 0.0
        for i, seg in enumerate(self.segments):
            cos_t = math.cos(seg.angle_rad)
            x_a = float(nodes[i, 0])
            if abs(cos_t) < _VERTICAL_COS_TOL:
                value, _ = integrate.quad(
                    lambda s, x0=x_a, c=cos_t: (x_tip - (x0 + s * c)) ** 2,
                    0.0,
                    seg.length_m,
                    epsabs=0.0,
                    epsrel=1e-13,
                )
            else:
                x_b = float(nodes[i + 1, 0])
                lo, hi = (x_a, x_b) if cos_t > 0 else (x_b, x_a)
                abs_cos = abs(cos_t)
                value, _ = integrate.quad(
                    lambda x, c=abs_cos: (x_tip - x) ** 2 / c,
                    lo,
                    hi,
                    epsabs=0.0,
                    epsrel=1e-13,
                )
            total += value / seg.second_moment_m4
        return total / self.youngs_modulus_pa


def series_stiffness(*stiffnesses: float) -> float:
    """Stiffness of springs in series, 1 / Σ (1/k_i) [N/m].

    With the fixture beam k_b and a grasped object k_o this gives
    k_eq = k_b k_o / (k_b + k_o).

    Args:
        *stiffnesses: Spring stiffnesses k_i [N/m], each > 0; ``math.inf`` marks a rigid
            element and contributes nothing to the compliance sum.

    Returns:
        Equivalent stiffness [N/m]; ``math.inf`` if every element is rigid.

    Raises:
        ConfigError: If no stiffness is given, or one is NaN, -inf or <= 0; the message
            names the offending ``stiffnesses[i]``.
    """
    if not stiffnesses:
        raise ConfigError("stiffnesses=() must hold at least one stiffness")
    compliance = 0.0
    for i, k in enumerate(stiffnesses):
        name = f"stiffnesses[{i}]"
        try:
            value = float(k)
        except (TypeError, ValueError):
            raise ConfigError(f"{name}={k!r} is not a number") from None
        if value == math.inf:
            continue
        compliance += 1.0 / check_finite(name, value, positive=True, unit="N/m")
    return math.inf if compliance == 0.0 else 1.0 / compliance


def rectangular_second_moment(width_m: float, thickness_m: float) -> float:
    """Second moment of area of a solid rectangle about its centroidal width axis.

    Args:
        width_m: Section width b, parallel to the bending axis [m], > 0.
        thickness_m: Section thickness h, in the bending plane [m], > 0.

    Returns:
        I = b h³ / 12 [m^4].

    Raises:
        ConfigError: If either dimension is not a finite positive number.
    """
    b = check_finite("width_m", width_m, positive=True, unit="m")
    h = check_finite("thickness_m", thickness_m, positive=True, unit="m")
    return b * h**3 / 12.0


def default_fixture_beam(thickness_m: float | None = None,
                         params: GripperParams = DEFAULT) -> FixtureBeam:
    """The clamping-fixture beam of a model (`GripperParams` ``BEAM_*``).

    Args:
        thickness_m: Override of the beam thickness [m] (calibration).
        params: The model's beam.
    """
    t = params.BEAM_THICKNESS if thickness_m is None else thickness_m
    inertia = rectangular_second_moment(params.BEAM_WIDTH, t)
    segs = tuple(
        BeamSegment(length, math.radians(angle), inertia)
        for length, angle in zip(params.BEAM_SEGMENT_LENGTHS, params.BEAM_SEGMENT_ANGLES_DEG,
                                 strict=True)
    )
    return FixtureBeam(segs, params.BEAM_YOUNGS_MODULUS)
