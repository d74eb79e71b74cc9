"""Normal contact stiffness of a soft object from its material and geometry.

Two small-strain, linear-elastic laws, each with an independent numerical reference:

**Flat punch on a layer.** A rigid, flat-ended circular punch of radius ``a`` pressed by
``δ`` into an elastic layer of thickness ``h`` (Young's modulus ``E``, Poisson ratio ``ν``)
that rests on a rigid base. The punch face is *bonded* (no slip: the surface under it does
not move radially). The half-space value is Sneddon's (1965) / Boussinesq's

    k_∞ = P/δ = 2 E* a,   E* = E / (1 − ν²),

and a finite layer is stiffer by a factor ``f(a/h) ≥ 1``:

    k = 2 E* a · f(a/h).

The correction ``f`` used by `punch_stiffness` is interpolated (monotone cubic, PCHIP, in
``a/h``) in a table computed once with `punch_stiffness_fe` (``ν = 0.5``) and stored in
this module as a literal (`BONDED_CORRECTION`, `ROLLER_CORRECTION`); ``python
scripts/studies/contact_law_check.py --table`` regenerates both. Two bases:

* ``bottom="bonded"`` (layer glued to the base). The published closed form is the one
  quoted by Shull (2002), K. R. Shull, "Contact mechanics and the adhesion of soft
  solids", Mater. Sci. Eng. R 36, 1–45, for an incompressible layer (``ν = 0.5``) and
  full friction at the punch, an empirical fit to numerical results:

      f(a/h) = 1 + 1.33 (a/h) + 1.33 (a/h)³        (`shull_correction`).

  These coefficients are quoted from memory of the review and could not be checked
  against the paper here, so the FE is the authority. Measured against it (FE converged
  to ~0.1 %, scripts/studies/contact_law_check.py): the linear term is right (agreement within
  1 % for a/h <= 0.2, 2.3 % at 0.3), but the form is 4–8 % *low* for 0.4 <= a/h <= 1
  (−6.2 % at 0.5, −6.9 % at 1.0) and too high beyond (+14 % at a/h = 2; its cubic
  coefficient is 2.3 × the exact thin-layer squeeze-flow limit f → (3π/16)(a/h)³, which
  the FE reproduces). Hence `punch_stiffness` uses the FE table, and Shull's form is kept
  for comparison.
* ``bottom="roller"`` (layer on a frictionless base, e.g. a plane of symmetry): no
  published closed form is used. A roller base is much softer than a bonded one once the
  layer is thin (−23 % at a/h = 0.5, −41 % at a/h = 1.0), so it matters.

Range: the tables span ``0 <= a/h <= 3`` (``a/h = 0`` is the half-space, ``f = 1``);
beyond, `punch_correction` raises ConfigError rather than extrapolate. The coefficients
are for ``ν = 0.5``; a finite thickness with ``ν < 0.49`` is refused (a compressible layer
stiffens far less: at ``ν = 0.49`` the FE is already 5.5 % below the ``ν = 0.5`` value at
``a/h = 1``, at ``ν = 0.45`` 20 % below; use `punch_stiffness_fe` there).

`punch_stiffness_fe` is the reference: an axisymmetric finite-element solve of the same
problem written here in numpy/scipy.sparse. Mixed u–p (Herrmann) formulation with Q2/P1
elements (9-node biquadratic displacement, discontinuous linear pressure per element, an
inf-sup stable pair), so ``ν = 0.5`` is solved exactly without volumetric locking: the
equations are ``a(u, v) + (p, ∇·v) = 0``, ``(q, ∇·u) − (q, p)/λ = 0`` with
``a(u, v) = ∫ 2μ ε(u):ε(v) dV``, ``dV = 2π r dr dz`` and ``1/λ = 0`` at ``ν = 0.5``. The
layer is a cylinder of radius ``width_factor · max(a, h)`` with a free outer edge; the
axis carries ``u_r = 0``; the bottom is fixed (bonded) or ``u_z = 0`` only (roller); the
top is free except under the punch (``r ≤ a``), where ``u_r = 0`` and ``u_z = −δ``. The
force is the sum of the punch nodes' vertical reactions. The mesh is a tensor-product of
geometric gradings refined toward the punch edge ``r = a`` (where the stress is singular)
and toward the top surface. The solve is non-dimensional (lengths / ``a``, stresses /
``μ``), so the FE stiffness is ``μ a`` times a number of ``a/h`` and ``ν`` alone.

**Ring pinch.** A thin circular ring (a band of axial length ``L`` cut from a thin-walled
cylinder of mean radius ``R`` and wall ``t``, second moment ``I = L t³ / 12``, bending
energy only) squeezed by two diametrically opposite point loads ``P``. Castigliano with
the redundant moment at the load point gives the classical diameter change (e.g. Roark's
Formulas for Stress and Strain, thin circular ring, case "two equal and opposite radial
loads"; Timoshenko, Strength of Materials, Part I)

    ΔD = (π/4 − 2/π) P R³ / (E I) ≈ 0.1488 P R³ / (E I),

and each pad's stiffness is ``P / (ΔD / 2)``. `ring_pinch_stiffness_numeric` evaluates the
same virtual-work integral by quadrature, with the redundant found numerically.

Model assumptions (all): small strains and displacements, linear elasticity, quasi-static
loading, no adhesion; the punch is rigid and fully in contact over ``r ≤ a``; the ring
is inextensible (axial and shear energy neglected) and loaded by concentrated forces.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable

import numpy as np

from bistable_gripper.exceptions import ConfigError, InvalidNameError, check_finite
from bistable_gripper.params import DEFAULT, GripperParams

__all__ = [
    "BONDED_CORRECTION",
    "BOTTOMS",
    "HALF_SPACE_DEPTH_FACTOR",
    "MAX_RATIO",
    "ROLLER_CORRECTION",
    "layer_thickness_for_width",
    "pad_contact_stiffness",
    "pad_silicone_stiffness",
    "pinched_cylinder_stiffness",
    "punch_correction",
    "punch_stiffness",
    "punch_stiffness_fe",
    "ring_pinch_coefficient",
    "ring_pinch_stiffness",
    "ring_pinch_stiffness_numeric",
    "shull_correction",
    "solid_stiffness",
]

BOTTOMS = ("bonded", "roller")

# Shull (2002), nu = 0.5, full friction: f = 1 + 1.33 x + 1.33 x^3, x = a/h.
_SHULL_C1 = 1.33
_SHULL_C3 = 1.33

# The FE models thickness_m = inf as a layer this many punch radii deep (bonded bottom).
HALF_SPACE_DEPTH_FACTOR = 200.0

# Below this Poisson ratio the nu = 0.5 thickness corrections are not used.
_NU_MIN_LAYER = 0.49

# f(a/h) = P / (2 E* a δ), nu = 0.5, from punch_stiffness_fe (elements=24, width_factor=8).
# Regenerate with: python scripts/studies/contact_law_check.py --table
BONDED_CORRECTION: tuple[tuple[float, float], ...] = (
    (0.05, 1.05973), (0.1, 1.12615), (0.15, 1.19983), (0.2, 1.28120), (0.3, 1.46862),
    (0.4, 1.69149), (0.5, 1.95263), (0.6, 2.25483), (0.75, 2.79118), (0.9, 3.43562),
    (1.0, 3.93049), (1.25, 5.41905), (1.5, 7.30902), (2.0, 12.51023), (2.5, 19.97190),
    (3.0, 30.13596),
)
ROLLER_CORRECTION: tuple[tuple[float, float], ...] = (
    (0.05, 1.03850), (0.1, 1.07966), (0.15, 1.12364), (0.2, 1.17044), (0.3, 1.27252),
    (0.4, 1.38585), (0.5, 1.51031), (0.6, 1.64590), (0.75, 1.87041), (0.9, 2.12088),
    (1.0, 2.30300), (1.25, 2.82372), (1.5, 3.43718), (2.0, 4.99176), (2.5, 7.07059),
    (3.0, 9.78210),
)
_TABLES = {"bonded": BONDED_CORRECTION, "roller": ROLLER_CORRECTION}
#: Largest a/h the correction tables cover [-] (`punch_correction` refuses beyond).
MAX_RATIO = min(rows[-1][0] for rows in _TABLES.values())


def _check_poisson(poisson_ratio: float) -> float:
    nu = check_finite("poisson_ratio", poisson_ratio)
    if not -1.0 < nu <= 0.5:
        raise ConfigError(f"poisson_ratio={poisson_ratio!r} must be in (-1, 0.5]")
    return nu


def _check_thickness(thickness_m: float) -> float:
    if isinstance(thickness_m, (int, float)) and thickness_m == math.inf:
        return math.inf
    return check_finite("thickness_m", thickness_m, positive=True, unit="m")


def _check_bottom(bottom: str) -> str:
    if bottom not in BOTTOMS:
        raise InvalidNameError("bottom", bottom, BOTTOMS)
    return bottom


def shull_correction(ratio: float) -> float:
    """Shull's (2002) closed form f = 1 + 1.33 (a/h) + 1.33 (a/h)³ (bonded, ν = 0.5) [-].

    Kept for comparison: see the module docstring for its measured error against the FE.

    Args:
        ratio: a/h [-], >= 0.

    Raises:
        ConfigError: If ``ratio`` is negative or not finite.
    """
    x = check_finite("a/h", ratio, nonnegative=True)
    return 1.0 + _SHULL_C1 * x + _SHULL_C3 * x**3


def _pchip_edge(h0: float, h1: float, m0: float, m1: float) -> float:
    """The end slope of a monotone cubic (the three-point formula, shape-preserving)."""
    d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    if np.sign(d) != np.sign(m0):
        return 0.0
    if np.sign(m0) != np.sign(m1) and abs(d) > 3.0 * abs(m0):
        return 3.0 * m0
    return d


@functools.cache
def _table_interpolant(bottom: str) -> Callable[[float], float]:
    """The monotone piecewise-cubic (PCHIP, Fritsch-Butland) interpolant of a table.

    The algorithm of ``scipy.interpolate.PchipInterpolator`` (weighted harmonic means
    of the secants inside, the three-point end formula), written out here so that a trial
    (which reads the pad's stiffness from the table) does not import scipy
    (tests/test_indentation.py compares the two).
    """
    rows = _TABLES[bottom]
    xs = np.array([0.0] + [row[0] for row in rows])
    fs = np.array([1.0] + [row[1] for row in rows])
    hk = np.diff(xs)
    mk = np.diff(fs) / hk
    dk = np.zeros_like(fs)
    for i in range(1, len(xs) - 1):
        if np.sign(mk[i]) != np.sign(mk[i - 1]) or mk[i] == 0.0 or mk[i - 1] == 0.0:
            continue
        w1, w2 = 2.0 * hk[i] + hk[i - 1], hk[i] + 2.0 * hk[i - 1]
        dk[i] = (w1 + w2) / (w1 / mk[i - 1] + w2 / mk[i])
    dk[0] = _pchip_edge(hk[0], hk[1], mk[0], mk[1])
    dk[-1] = _pchip_edge(hk[-1], hk[-2], mk[-1], mk[-2])

    def value(x: float) -> float:
        if not xs[0] <= x <= xs[-1]:
            return math.nan
        k = min(int(np.searchsorted(xs, x, side="right")) - 1, len(xs) - 2)
        h, s = hk[k], x - xs[k]
        t = (dk[k] + dk[k + 1] - 2.0 * mk[k]) / h
        c0, c1 = t / h, (mk[k] - dk[k]) / h - t
        return float(((c0 * s + c1) * s + dk[k]) * s + fs[k])
    return value


def punch_correction(ratio: float, *, bottom: str = "bonded") -> float:
    """Finite-thickness factor f(a/h) of the punch stiffness, incompressible layer.

    Interpolated in the FE table of ``bottom`` (see the module docstring).

    Args:
        ratio: a/h, punch radius over layer thickness [-], in [0, 3] (0: half-space).
        bottom: "bonded" or "roller" base.

    Returns:
        f >= 1 [-], with f(0) = 1.

    Raises:
        ConfigError: If ``ratio`` is negative, not finite, or beyond the table.
        InvalidNameError: If ``bottom`` is not one of `BOTTOMS`.
    """
    x = check_finite("a/h", ratio, nonnegative=True)
    rows = _TABLES[_check_bottom(bottom)]
    if x > rows[-1][0]:
        raise ConfigError(f"a/h={x:g} is beyond the {bottom} table (a/h <= {rows[-1][0]:g}); "
                          "use punch_stiffness_fe")
    return _table_interpolant(bottom)(x)


def punch_stiffness(youngs_modulus_pa: float, radius_m: float, thickness_m: float,
                    poisson_ratio: float = 0.5, *, bottom: str = "bonded") -> float:
    """Small-strain normal stiffness of a rigid bonded flat punch on an elastic layer.

    ``k = 2 E a / (1 − ν²) · f(a/h)`` with ``f`` from `punch_correction` (the FE table of
    the chosen bottom, ν = 0.5, a/h <= 3); ``f = 1`` exactly for ``thickness_m=inf``.

    Args:
        youngs_modulus_pa: Young's modulus E of the layer [Pa], > 0.
        radius_m: Punch (contact disc) radius a [m], > 0.
        thickness_m: Layer thickness h [m], > 0, or ``math.inf`` for a half-space.
        poisson_ratio: ν of the layer [-], in (-1, 0.5]; >= 0.49 when h is finite.
        bottom: "bonded" (layer glued to a rigid base) or "roller" (frictionless base).

    Returns:
        P/δ [N/m].

    Raises:
        ConfigError: If an input is not finite (h may be inf) or out of range, including
            a/h > 3 and ν < 0.49 with a finite h.
        InvalidNameError: If ``bottom`` is not one of `BOTTOMS`.
    """
    e = check_finite("youngs_modulus_pa", youngs_modulus_pa, positive=True, unit="Pa")
    a = check_finite("radius_m", radius_m, positive=True, unit="m")
    h = _check_thickness(thickness_m)
    nu = _check_poisson(poisson_ratio)
    _check_bottom(bottom)
    k_inf = 2.0 * e * a / (1.0 - nu * nu)
    if h == math.inf:
        return k_inf
    if nu < _NU_MIN_LAYER:
        raise ConfigError(f"poisson_ratio={poisson_ratio!r}: the finite-thickness correction "
                          f"is for incompressible layers (>= {_NU_MIN_LAYER}); "
                          "use punch_stiffness_fe")
    return k_inf * punch_correction(a / h, bottom=bottom)


# --------------------------------------------------------------------------- finite elements


def _geometric(length: float, first: float, growth: float) -> np.ndarray:
    """Element sizes starting at ``first`` and growing by ``growth``, scaled to sum to length."""
    sizes = [first]
    while sum(sizes) < length:
        sizes.append(sizes[-1] * growth)
    out = np.array(sizes)
    return out * (length / out.sum())


def _edges(width: float, depth: float, elements: int) -> tuple[np.ndarray, np.ndarray]:
    """Element edges in r (graded both ways from r = 1) and z (graded down from z = depth)."""
    growth = 1.0 + 4.0 / elements
    inner = (growth - 1.0) / (growth**elements - 1.0)  # n elements exactly over [0, 1]
    sizes_in = inner * growth ** np.arange(elements)
    r_in = 1.0 - np.concatenate([[0.0], np.cumsum(sizes_in)])[::-1]
    r_in[0] = 0.0
    r_out = 1.0 + np.concatenate([[0.0], np.cumsum(_geometric(width - 1.0, inner, growth))])
    r = np.concatenate([r_in, r_out[1:]])
    dz = _geometric(depth, inner, growth)
    z = depth - np.concatenate([[0.0], np.cumsum(dz)])[::-1]
    z[0] = 0.0
    return r, z


# Gauss-Legendre points of the ring quadrature (the integrands are smooth).
_RING_GAUSS = 24

_GP = np.array([-math.sqrt(0.6), 0.0, math.sqrt(0.6)])
_GW = np.array([5.0, 8.0, 5.0]) / 9.0


def _quad1d(x: float) -> tuple[np.ndarray, np.ndarray]:
    n = np.array([0.5 * x * (x - 1.0), 1.0 - x * x, 0.5 * x * (x + 1.0)])
    d = np.array([x - 0.5, -2.0 * x, x + 0.5])
    return n, d


def _solve_punch(ratio_h: float, nu: float, bottom: str, width_factor: float,
                 elements: int) -> float:
    """Non-dimensional stiffness P/(μ a δ) for depth h/a = ratio_h."""
    import scipy.sparse as sp  # imported when used: a trial never solves the FE
    import scipy.sparse.linalg as spla

    depth = ratio_h
    width = width_factor * max(1.0, depth)
    r_e, z_e = _edges(width, depth, elements)
    ner, nez = r_e.size - 1, z_e.size - 1
    # node grid: element edges plus mid-points
    rn = np.empty(2 * ner + 1)
    rn[0::2] = r_e
    rn[1::2] = 0.5 * (r_e[:-1] + r_e[1:])
    zn = np.empty(2 * nez + 1)
    zn[0::2] = z_e
    zn[1::2] = 0.5 * (z_e[:-1] + z_e[1:])
    nr = rn.size
    n_nodes = nr * zn.size
    n_u = 2 * n_nodes
    ei_grid, ej_grid = np.meshgrid(np.arange(ner), np.arange(nez), indexing="ij")
    ei, ej = ei_grid.ravel(), ej_grid.ravel()
    ne = ei.size
    loc = np.array([(2 * ej + b) * nr + (2 * ei + a_) for b in range(3) for a_ in range(3)]).T
    dofs = np.empty((ne, 18), dtype=np.int64)
    dofs[:, 0::2] = 2 * loc
    dofs[:, 1::2] = 2 * loc + 1
    r0, dr = r_e[ei], np.diff(r_e)[ei]
    dz = np.diff(z_e)[ej]
    jac = 0.25 * dr * dz
    lam_inv = 0.0 if nu == 0.5 else (1.0 - 2.0 * nu) / (2.0 * nu)  # μ/λ, μ = 1
    a_el = np.zeros((ne, 18, 18))
    b_el = np.zeros((ne, 3, 18))
    c_el = np.zeros((ne, 3, 3))
    dmat = np.diag([2.0, 2.0, 2.0, 1.0])
    for xi, wx in zip(_GP, _GW, strict=True):
        nx, dx = _quad1d(xi)
        for eta, wy in zip(_GP, _GW, strict=True):
            ny, dy = _quad1d(eta)
            shape = np.outer(ny, nx).ravel()  # index b*3 + a
            d_xi = np.outer(ny, dx).ravel()
            d_eta = np.outer(dy, nx).ravel()
            rg = r0 + 0.5 * (xi + 1.0) * dr
            wgt = wx * wy * jac * 2.0 * math.pi * rg
            dndr = d_xi[None, :] * (2.0 / dr)[:, None]
            dndz = d_eta[None, :] * (2.0 / dz)[:, None]
            bm = np.zeros((ne, 4, 18))
            bm[:, 0, 0::2] = dndr
            bm[:, 1, 1::2] = dndz
            bm[:, 2, 0::2] = shape[None, :] / rg[:, None]
            bm[:, 3, 0::2] = dndz
            bm[:, 3, 1::2] = dndr
            a_el += wgt[:, None, None] * np.einsum("eki,kl,elj->eij", bm, dmat, bm)
            div = bm[:, 0] + bm[:, 1] + bm[:, 2]
            q = np.array([1.0, xi, eta])
            b_el += wgt[:, None, None] * q[None, :, None] * div[:, None, :]
            c_el += (wgt * lam_inv)[:, None, None] * np.outer(q, q)[None]
    pdofs = n_u + 3 * np.arange(ne)[:, None] + np.arange(3)[None, :]
    rows = [np.repeat(dofs, 18, axis=1).ravel(), np.repeat(pdofs, 18, axis=1).ravel(),
            np.repeat(dofs, 3, axis=1).ravel(), np.repeat(pdofs, 3, axis=1).ravel()]
    cols = [np.tile(dofs, 18).ravel(), np.tile(dofs, 3).ravel(),
            np.tile(pdofs, 18).ravel(), np.tile(pdofs, 3).ravel()]
    vals = [a_el.ravel(), b_el.ravel(), b_el.transpose(0, 2, 1).ravel(), -c_el.ravel()]
    n_tot = n_u + 3 * ne
    k = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(n_tot, n_tot))
    # boundary conditions
    ir_grid, iz_grid = np.meshgrid(np.arange(nr), np.arange(zn.size), indexing="xy")
    ir, iz = ir_grid.ravel(), iz_grid.ravel()
    node = iz * nr + ir
    fixed = np.zeros(n_tot, dtype=bool)
    value = np.zeros(n_tot)
    fixed[2 * node[ir == 0]] = True
    bot = node[iz == 0]
    fixed[2 * bot + 1] = True
    if bottom == "bonded":
        fixed[2 * bot] = True
    punch = node[(iz == zn.size - 1) & (rn[ir] <= 1.0 + 1e-12)]
    fixed[2 * punch] = True
    fixed[2 * punch + 1] = True
    value[2 * punch + 1] = -1.0
    free = ~fixed
    rhs = -(k[free][:, fixed] @ value[fixed])
    sol = value.copy()
    sol[free] = spla.spsolve(k[free][:, free].tocsc(), rhs)
    reaction = k[2 * punch + 1] @ sol
    return float(-reaction.sum())


def punch_stiffness_fe(youngs_modulus_pa: float, radius_m: float, thickness_m: float,
                       poisson_ratio: float = 0.5, *, bottom: str = "bonded",
                       width_factor: float = 8.0, elements: int = 16) -> float:
    """Reference punch stiffness from an axisymmetric mixed u–p finite-element solve.

    See the module docstring for the formulation and boundary conditions. ``thickness_m=inf``
    is modelled by a bonded layer `HALF_SPACE_DEPTH_FACTOR` punch radii deep; its own
    finite depth leaves it +0.6 % above 2 E* a (measured; 20 a would give ≈ +6 %).
    Measured refinement: elements=8 is 0.07–0.17 % above elements=32 for a/h <= 1 (the
    FE converges from above); a call takes ~0.05–0.3 s at 8, ~0.2–1.5 s at 16.

    Args:
        youngs_modulus_pa: Young's modulus E [Pa], > 0.
        radius_m: Punch radius a [m], > 0.
        thickness_m: Layer thickness h [m], > 0, or ``math.inf``.
        poisson_ratio: ν [-], in (0, 0.5]; 0.5 is solved exactly (no penalty).
        bottom: "bonded" or "roller" base.
        width_factor: Layer radius over max(a, h) [-], >= 2.
        elements: Q2 elements across the punch radius [-], >= 4; it also sets the geometric
            growth ratio 1 + 4/elements of the grading away from the punch edge.

    Returns:
        P/δ [N/m].

    Raises:
        ConfigError: If an input is not finite or out of range.
        InvalidNameError: If ``bottom`` is not one of `BOTTOMS`.
    """
    e = check_finite("youngs_modulus_pa", youngs_modulus_pa, positive=True, unit="Pa")
    a = check_finite("radius_m", radius_m, positive=True, unit="m")
    h = _check_thickness(thickness_m)
    nu = _check_poisson(poisson_ratio)
    if not nu > 0.0:
        raise ConfigError(f"poisson_ratio={poisson_ratio!r} must be > 0 for the FE "
                          "(its pressure is λ div u)")
    _check_bottom(bottom)
    wf = check_finite("width_factor", width_factor, positive=True)
    if wf < 2.0:
        raise ConfigError(f"width_factor={width_factor!r} must be >= 2")
    if int(elements) != elements or elements < 4:
        raise ConfigError(f"elements={elements!r} must be an integer >= 4")
    if h == math.inf:
        depth, bottom = HALF_SPACE_DEPTH_FACTOR, "bonded"
    else:
        depth = h / a
    mu = e / (2.0 * (1.0 + nu))
    return mu * a * _solve_punch(depth, nu, bottom, wf, int(elements))


def layer_thickness_for_width(width_m: float) -> float:
    """Layer thickness equivalent to an object squeezed across its width by two pads.

    Two equal pads pressing on opposite faces of an object of width ``w`` load it
    symmetrically about its mid-plane, so each half is a layer of thickness ``w/2`` on
    that plane. The plane of symmetry does not move normal to itself but is free to slide
    in it (zero shear traction): it is a *roller* (frictionless) support, not a bonded one,
    so use ``punch_stiffness(..., thickness_m=w/2, bottom="roller")``. The object's
    pinch stiffness per pad is that layer's stiffness; the two halves in series give half
    of it between the pads. The layer is laterally unbounded here (the FE uses a radius of
    ``width_factor · max(a, h)``); an object whose own lateral extent is comparable to the
    pad is softer than this (its sides bulge freely), so the value is an upper estimate.

    Args:
        width_m: The object's width across the pads [m], > 0.

    Returns:
        w/2 [m].

    Raises:
        ConfigError: If ``width_m`` is not finite or not positive.
    """
    return 0.5 * check_finite("width_m", width_m, positive=True, unit="m")


# --------------------------------------------------------------------------- ring pinch


def ring_pinch_coefficient() -> float:
    """The ring's diameter-change coefficient π/4 − 2/π ≈ 0.1488 [-] (ΔD = c P R³/(E I))."""
    return math.pi / 4.0 - 2.0 / math.pi


def _ring_inputs(youngs_modulus_pa: float, wall_m: float, radius_m: float,
                 length_m: float) -> tuple[float, float]:
    e = check_finite("youngs_modulus_pa", youngs_modulus_pa, positive=True, unit="Pa")
    t = check_finite("wall_m", wall_m, positive=True, unit="m")
    r = check_finite("radius_m", radius_m, positive=True, unit="m")
    length = check_finite("length_m", length_m, positive=True, unit="m")
    return e * length * t**3 / 12.0, r


def ring_pinch_stiffness(youngs_modulus_pa: float, wall_m: float, radius_m: float,
                         length_m: float) -> float:
    """Stiffness per pad of a thin ring squeezed across a diameter (closed form).

    ``k = P / (ΔD/2) = 2 E I / ((π/4 − 2/π) R³)``, ``I = L t³ / 12``.

    Args:
        youngs_modulus_pa: Young's modulus of the wall E [Pa], > 0.
        wall_m: Wall thickness t [m], > 0 (thin: t << R).
        radius_m: Mean radius R [m], > 0.
        length_m: Axial length of the band carrying the load L [m], > 0.

    Returns:
        P per pad displacement [N/m].

    Raises:
        ConfigError: If an input is not finite or not positive.
    """
    ei, r = _ring_inputs(youngs_modulus_pa, wall_m, radius_m, length_m)
    return 2.0 * ei / (ring_pinch_coefficient() * r**3)


def ring_pinch_stiffness_numeric(youngs_modulus_pa: float, wall_m: float, radius_m: float,
                                 length_m: float) -> float:
    """Independent check of `ring_pinch_stiffness`: Castigliano by quadrature.

    A quarter ring from the load point (φ = 0) to the side (φ = π/2) carries, by symmetry,
    the half load P/2 and an unknown moment M₀ at φ = 0 and no shear at φ = π/2, so
    ``M(φ) = M₀ − (P/2) R sin φ``. M₀ is found numerically (Brent root of ``∂U/∂M₀``, the
    load point's rotation, with ``U = 4 ∫ M² R dφ / (2 E I)`` by quadrature), and
    ``ΔD = ∂U/∂P`` by (Gauss-Legendre) quadrature at that M₀ (unit-load moment ``∂M/∂P``,
    exact since ``∂U/∂M₀ = 0``).

    Args:
        youngs_modulus_pa: Young's modulus E [Pa], > 0.
        wall_m: Wall thickness t [m], > 0.
        radius_m: Mean radius R [m], > 0.
        length_m: Band length L [m], > 0.

    Returns:
        P per pad displacement [N/m].

    Raises:
        ConfigError: If an input is not finite or not positive.
    """
    from scipy import integrate, optimize  # imported when used (a check, not a trial's)

    ei, r = _ring_inputs(youngs_modulus_pa, wall_m, radius_m, length_m)
    p = 1.0

    def moment(phi: np.ndarray, m0: float, load: float) -> np.ndarray:
        return m0 - 0.5 * load * r * np.sin(phi)

    def quarter(fn: Callable[[np.ndarray], np.ndarray]) -> float:  # ∫_0^{π/2} fn dφ
        return float(integrate.fixed_quad(fn, 0.0, 0.5 * math.pi, n=_RING_GAUSS)[0])

    def rotation(m0: float) -> float:  # ∂U/∂M₀ · E I / (4 R): the load point's rotation
        return quarter(lambda f: moment(f, m0, p))

    scale = p * r
    m0 = optimize.brentq(rotation, -scale, scale, xtol=1e-15 * scale, rtol=1e-15)
    # ∂M/∂P at fixed M₀ (the M₀-derivative term vanishes where ∂U/∂M₀ = 0)
    delta_d = 4.0 * quarter(lambda f: moment(f, m0, p) * moment(f, 0.0, 1.0)) * r / ei
    return p / (0.5 * delta_d)



# --------------------------------------------------------------------------- the pad contact


def pad_silicone_stiffness(params: GripperParams = DEFAULT) -> float:
    """Stiffness of a gripping pad's own silicone under a rigid flat face [N/m].

    The pad is the paper's z = 7.5 mm Dragon Skin 30 block on the chamber's cap (bonded
    to it; the cap is the membrane coordinate), pressed over its face of radius
    ``PAD_CONTACT_RADIUS``: `punch_stiffness` with a bonded bottom. This is what a
    rigid object meets. The pad is the model's (``params``).
    """
    return punch_stiffness(params.PAD_SILICONE_MODULUS, params.PAD_CONTACT_RADIUS,
                           params.GRIPPING_z, bottom="bonded")


def solid_stiffness(youngs_modulus_pa: float, thickness_m: float, *,
                    bottom: str = "bonded", params: GripperParams = DEFAULT) -> float:
    """A solid object's (or block's) indentation stiffness under a pad's face [N/m].

    `punch_stiffness` with the pad's contact disc (the model's ``PAD_CONTACT_RADIUS``).

    Args:
        youngs_modulus_pa: The object's modulus [Pa].
        thickness_m: The layer the pad compresses [m]: a block's thickness on the bench
            table (``bottom="bonded"``), or half an object's width when two pads squeeze
            it (``bottom="roller"``: its plane of symmetry, `layer_thickness_for_width`).
        bottom: ``bonded`` or ``roller``.
    """
    return punch_stiffness(youngs_modulus_pa, params.PAD_CONTACT_RADIUS, thickness_m,
                           bottom=bottom)


def pad_contact_stiffness(object_stiffness_n_per_m: float,
                          params: GripperParams = DEFAULT) -> float:
    """The contact stiffness of a pad on an object [N/m]: the object's own stiffness
    under the pad (`solid_stiffness`, `ring_pinch_stiffness`, ... or ``math.inf`` for a
    rigid one) in series with the pad's silicone (`pad_silicone_stiffness`).

    The one law every pad contact uses, bench blocks and grasped objects alike.
    """
    k = float(object_stiffness_n_per_m)
    pad = pad_silicone_stiffness(params)
    if k == math.inf:
        return pad
    k = check_finite("object_stiffness_n_per_m", k, positive=True, unit="N/m")
    return k * pad / (k + pad)


#: Flügge's series solution of the pinched-cylinder benchmark (a cylinder between rigid end
#: diaphragms, R/t = 100, L/R = 2, nu = 0.3, pinched at mid-length by two opposite point
#: loads): radial displacement under a load w = 1.8248e-5 for P = 1, E = 3e6, t = 3
#: (Belytschko et al. 1985, Comput. Methods Appl. Mech. Eng. 51, 221-258), i.e.
#: w E t / P = 164.23.
PINCHED_CYLINDER_COEFFICIENT = 1.8248e-5 * 3.0e6 * 3.0
_PINCHED_R_T, _PINCHED_L_R = 100.0, 2.0


def pinched_cylinder_stiffness(youngs_modulus_pa: float, wall_m: float, radius_m: float,
                               length_m: float) -> float:
    """Stiffness per pad of a thin cylindrical shell closed at both ends, pinched [N/m].

    ``k = E t / 164.23`` from the pinched-cylinder benchmark (see
    `PINCHED_CYLINDER_COEFFICIENT`): a shell whose ends stay round (a cup's bottom and its
    rolled rim) carries a pinch by stretching as well as bending, far stiffer than a ring
    (`ring_pinch_stiffness` of the whole length is a lower bound). The coefficient is the
    benchmark's geometry's, so the shell must be close to it: R/t within 100 ± 40 % and
    L/R within 2 ± 40 %.

    Raises:
        ConfigError: On a bad input or a shell too far from the benchmark's proportions.
    """
    e = check_finite("youngs_modulus_pa", youngs_modulus_pa, positive=True, unit="Pa")
    t = check_finite("wall_m", wall_m, positive=True, unit="m")
    r = check_finite("radius_m", radius_m, positive=True, unit="m")
    length = check_finite("length_m", length_m, positive=True, unit="m")
    for name, v, ref in (("R/t", r / t, _PINCHED_R_T), ("L/R", length / r, _PINCHED_L_R)):
        if not 0.6 * ref <= v <= 1.4 * ref:
            raise ConfigError(f"{name}={v:.4g} is too far from the pinched-cylinder "
                              f"benchmark's {ref:g} (within 40 %) for its coefficient")
    return e * t / PINCHED_CYLINDER_COEFFICIENT
