"""Axisymmetric neo-Hookean solid of a chamber, volume loading and arc-length continuation.

The paper's chambers were analysed in ABAQUS with 2D axisymmetric hybrid elements
(CAX4H), incompressible neo-Hookean silicone, volume-controlled hydraulic inflation and the
Riks solver (paper §II-B). This module is the same analysis in numpy/scipy:

* **Geometry.** A chamber's wall is a band of constant thickness about a mid-surface
  polyline in the (r, z) half-plane, from the clamped base to the axis;
  `bistable_gripper.physics.profiles` builds it from the model's dimensions (construction in README
  "Derived chamber law"). `band_mesh` meshes the band with 4-node quadrilaterals, ``n_thick``
  through the wall (the paper: at least four), mitred at the corners so that the corner is
  the exact sharp solid corner.
* **Material.** Q1/P0 mean dilatation (the displacement-only form of the hybrid element with
  a constant pressure per element, Simo-Taylor-Pister): W = C10 (I1 J^(-2/3) - 3) pointwise
  plus K/2 V_e (v_e/V_e - 1)^2 per element with K = `bulk_ratio` * 2 C10 (nearly
  incompressible, D1 -> 0; the default 2000 gives Poisson 0.49975).
* **Load.** The cavity volume is the load parameter: the residual is grad E - p grad V_c, with
  V_c the exact volume of revolution under the cavity-side boundary (linear edges), so p is
  its Lagrange multiplier, a follower pressure.
* **Continuation.** Keller's pseudo-arc-length (the Riks/Crisfield family): the unknowns are
  the nodal positions and p, the extra equation fixes the step along the secant of the path
  in a scaled (displacement, pressure) metric, and the bordered tangent stays regular
  through pressure and volume limit points alike. Steps adapt to Newton's iteration count.

`trace_path` returns the whole equilibrium path (pressure, cavity volume, stored energy,
apex displacement per point); `snap_jumps` finds the isochoric snap-through jumps on it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from bistable_gripper.exceptions import (
    ConfigError,
    DivergenceError,
    check_finite,
)
from bistable_gripper.params import DEFAULT

__all__ = [
    "AXISYM_CODE_VERSION",
    "AxisymMesh",
    "EquilibriumPath",
    "Profile",
    "SnapJumpV",
    "band_mesh",
    "blocked_compliance",
    "first_peak",
    "first_valley",
    "isochoric_jumps",
    "snap_jumps",
    "trace_path",
]

# Bump when a change to this module changes any number it produces (keys the table cache).
AXISYM_CODE_VERSION = "axisym-1"

_GAUSS = 1.0 / math.sqrt(3.0)


@dataclass(frozen=True)
class Profile:
    """A wall about a mid-surface polyline in the (r, z) half-plane.

    The polyline runs from the supported end to the axis (its last point has r = 0 and a
    horizontal last segment); the cavity lies on its left (the left normal of the running
    direction points into the fluid).

    Attributes:
        name: Label.
        points: Mid-surface corner points (r, z) [m].
        thickness: Wall thickness [m] (of every segment unless ``segment_thickness``).
        support: ``clamped`` (first section fixed, bonded to a rigid fixture) or ``symmetry``
            (first section slides on z = const, the equator of a sphere).
        meta: Derived dimensions for reports (``depth_m``, ``slant_m``, ``cap_radius_m``,
            ...); not part of the profile's identity.
        segment_thickness: Thickness of each segment [m] (one per pair of points), for a
            wall thinner in one part (a membrane under a thicker side wall); None for
            ``thickness`` everywhere.
    """

    name: str
    points: tuple[tuple[float, float], ...]
    thickness: float
    support: str = "clamped"
    meta: dict[str, float] = field(default_factory=dict, compare=False)
    segment_thickness: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        check_finite("thickness", self.thickness, positive=True, unit="m")
        if len(self.points) < 2:
            raise ConfigError("a profile needs at least two points")
        if self.segment_thickness is not None:
            if len(self.segment_thickness) != len(self.points) - 1:
                raise ConfigError(f"segment_thickness has {len(self.segment_thickness)} values "
                                  f"for {len(self.points) - 1} segments")
            for v in self.segment_thickness:
                check_finite("segment_thickness", v, positive=True, unit="m")
            if all(v == self.thickness for v in self.segment_thickness):
                # One thickness after all: the same profile (and cache key) as without.
                object.__setattr__(self, "segment_thickness", None)
        if self.support not in ("clamped", "symmetry"):
            raise ConfigError(f"support={self.support!r}; valid choices: clamped, symmetry")
        r_end, z_end = self.points[-1]
        r_prev, z_prev = self.points[-2]
        if abs(r_end) > 1e-12 or abs(z_end - z_prev) > 1e-9 * max(1.0, abs(r_prev)):
            raise ConfigError("a profile must end on the axis with a horizontal segment")


class AxisymMesh(NamedTuple):
    """A band mesh of 4-node axisymmetric quadrilaterals."""

    nodes: np.ndarray  # (N, 2) reference (r, z) [m].
    elements: np.ndarray  # (E, 4) node ids, counter-clockwise.
    cavity_nodes: np.ndarray  # Cavity-side boundary nodes, from the support to the axis.
    fixed_dofs: np.ndarray  # Dof ids (2 node + component) held at their reference value.
    apex_nodes: np.ndarray  # Nodes on the axis (their mean axial displacement: the apex).
    n_along: int
    n_thick: int


def band_mesh(profile: Profile, n_thick: int = 4, h: float | None = None) -> AxisymMesh:
    """Meshes a profile's wall.

    Each straight piece of the band between two mitred corners is a trapezoid divided
    evenly along the wall and through it, so the corners are the exact sharp solid corners.

    Args:
        profile: The wall.
        n_thick: Elements through the thickness.
        h: Target element length along the wall [m] (default: thickness / n_thick, square
            elements).
    """
    if n_thick < 1:
        raise ConfigError(f"n_thick={n_thick} must be >= 1")
    P = np.asarray(profile.points, dtype=float)
    seg = np.diff(P, axis=0)
    ts = np.asarray(profile.segment_thickness if profile.segment_thickness is not None
                    else [profile.thickness] * len(seg), dtype=float)
    h = float(ts.min()) / n_thick if h is None else check_finite("h", h, positive=True, unit="m")
    tang = seg / np.linalg.norm(seg, axis=1)[:, None]
    nleft = np.stack([-tang[:, 1], tang[:, 0]], axis=1)
    # Mitre: a corner's node at through-thickness fraction f lies on both pieces' offset
    # lines, f t_k off each mid-line: n_k . o = f t_k for the two pieces k. With one
    # thickness this is the bisector of the normals with length t / (1 + n1 . n2), so the
    # corners are the exact sharp solid corners either way.
    miter = np.empty_like(P)  # the offset at f = 1 [m]
    miter[0] = nleft[0] * ts[0]
    miter[-1] = nleft[-1] * ts[-1]
    for k in range(1, len(P) - 1):
        a_mat = np.stack([nleft[k - 1], nleft[k]])
        if abs(np.linalg.det(a_mat)) < 1e-9:
            if abs(ts[k - 1] - ts[k]) > 1e-12:
                raise ConfigError("a change of thickness needs a corner between the segments")
            miter[k] = nleft[k] * ts[k]
        else:
            miter[k] = np.linalg.solve(a_mat, ts[k - 1:k + 1])
    xi = np.linspace(-0.5, 0.5, n_thick + 1)  # outer (-) to cavity side (+)
    rows = [P[0][None, :] + xi[:, None] * miter[0][None, :]]
    for k in range(len(seg)):
        a = P[k][None, :] + xi[:, None] * miter[k][None, :]
        b = P[k + 1][None, :] + xi[:, None] * miter[k + 1][None, :]
        n = max(1, math.ceil(float(np.linalg.norm(seg[k])) / h - 1e-9))
        for i in range(1, n + 1):
            rows.append(a + (b - a) * (i / n))
    mid = np.asarray(rows)  # (along, thick, 2)
    nodes = mid.reshape(-1, 2).copy()
    na = len(mid) - 1
    nt1 = n_thick + 1
    ia, it = np.meshgrid(np.arange(na), np.arange(n_thick), indexing="ij")
    base = (ia * nt1 + it).ravel()
    elements = np.stack([base, base + nt1, base + nt1 + 1, base + 1], axis=1)
    cavity = np.arange(na + 1) * nt1 + n_thick
    first = np.arange(nt1)
    last = na * nt1 + np.arange(nt1)
    if np.max(np.abs(nodes[last, 0])) > 1e-12 * max(1.0, float(np.max(np.abs(nodes)))):
        raise ConfigError("the profile's last section must lie on the axis")
    nodes[last, 0] = 0.0
    fixed = [2 * last]  # u_r = 0 on the axis
    if profile.support == "clamped":
        fixed += [2 * first, 2 * first + 1]
    else:
        fixed += [2 * first + 1]
    return AxisymMesh(nodes, elements, cavity, np.unique(np.concatenate(fixed)), last, na,
                      n_thick)


class _Model:
    """Energy, cavity volume and their derivatives on one mesh (vectorised over elements)."""

    def __init__(self, mesh: AxisymMesh, c10: float, bulk_ratio: float) -> None:
        self.mesh = mesh
        self.c10 = c10
        self.kappa = bulk_ratio * 2.0 * c10
        X = mesh.nodes
        el = mesh.elements
        g = np.array([[-_GAUSS, -_GAUSS], [_GAUSS, -_GAUSS], [_GAUSS, _GAUSS],
                      [-_GAUSS, _GAUSS]])
        xa = np.array([-1.0, 1.0, 1.0, -1.0])
        ya = np.array([-1.0, -1.0, 1.0, 1.0])
        N = 0.25 * (1 + g[:, 0:1] * xa) * (1 + g[:, 1:2] * ya)  # (Q, 4)
        dNx = 0.25 * xa * (1 + g[:, 1:2] * ya)
        dNy = 0.25 * ya * (1 + g[:, 0:1] * xa)
        Xe = X[el]  # (E, 4, 2)
        Jm = np.empty((len(el), 4, 2, 2))
        Jm[..., 0, 0] = np.einsum("qa,ea->eq", dNx, Xe[..., 0])
        Jm[..., 0, 1] = np.einsum("qa,ea->eq", dNy, Xe[..., 0])
        Jm[..., 1, 0] = np.einsum("qa,ea->eq", dNx, Xe[..., 1])
        Jm[..., 1, 1] = np.einsum("qa,ea->eq", dNy, Xe[..., 1])
        det = Jm[..., 0, 0] * Jm[..., 1, 1] - Jm[..., 0, 1] * Jm[..., 1, 0]
        if np.any(det <= 0.0):
            raise ConfigError(f"{int(np.sum(det <= 0))} inverted reference element(s)")
        inv = np.empty_like(Jm)
        inv[..., 0, 0] = Jm[..., 1, 1] / det
        inv[..., 1, 1] = Jm[..., 0, 0] / det
        inv[..., 0, 1] = -Jm[..., 0, 1] / det
        inv[..., 1, 0] = -Jm[..., 1, 0] / det
        # dN/dX_j = dN/dxi_k * dxi_k/dX_j
        dNX = (dNx[None, :, :, None] * inv[:, :, None, 0, :]
               + dNy[None, :, :, None] * inv[:, :, None, 1, :])  # (E, Q, 4, 2)
        R = np.einsum("qa,ea->eq", N, Xe[..., 0])
        self.w = 2.0 * math.pi * R * det  # (E, Q), Gauss weights are 1
        self.vol0 = self.w.sum(axis=1)
        # B maps the 8 element dofs (node a, component i -> 2a+i) to f = (F11,F12,F21,F22,F33).
        E = len(el)
        B = np.zeros((E, 4, 5, 8))
        for a in range(4):
            B[:, :, 0, 2 * a] = dNX[:, :, a, 0]
            B[:, :, 1, 2 * a] = dNX[:, :, a, 1]
            B[:, :, 2, 2 * a + 1] = dNX[:, :, a, 0]
            B[:, :, 3, 2 * a + 1] = dNX[:, :, a, 1]
            B[:, :, 4, 2 * a] = N[None, :, a] / R
        self.B = B
        dofs = np.stack([2 * el, 2 * el + 1], axis=2).reshape(E, 8)
        self.edofs = dofs
        self.rows = np.repeat(dofs, 8, axis=1).ravel()
        self.cols = np.tile(dofs, (1, 8)).ravel()
        n = 2 * len(X)
        self.n = n
        free = np.ones(n, dtype=bool)
        free[mesh.fixed_dofs] = False
        self.free = free
        # Cavity boundary segments (rho_k, zeta_k, rho_k+1, zeta_k+1).
        cn = mesh.cavity_nodes
        sd = np.stack([2 * cn[:-1], 2 * cn[:-1] + 1, 2 * cn[1:], 2 * cn[1:] + 1], axis=1)
        self.sdofs = sd
        self.srows = np.repeat(sd, 4, axis=1).ravel()
        self.scols = np.tile(sd, (1, 4)).ravel()

    def energy(self, x: np.ndarray, hessian: bool = True
               ) -> tuple[float, np.ndarray, np.ndarray | None]:
        """Stored energy [J], gradient [N] and the element Hessian data [N/m]."""
        xe = x[self.edofs]  # (E, 8)
        f = np.einsum("eqkd,ed->eqk", self.B, xe)
        F11, F12, F21, F22, F33 = (f[..., k] for k in range(5))
        a2 = F11 * F22 - F12 * F21
        J = F33 * a2
        if np.any(J <= 0.0) or not np.all(np.isfinite(J)):
            raise FloatingPointError("inverted element")
        I1 = np.sum(f * f, axis=-1)
        Jm23 = J ** (-2.0 / 3.0)
        c = self.c10
        W = c * (I1 * Jm23 - 3.0)
        dJ = np.stack([F33 * F22, -F33 * F21, -F33 * F12, F33 * F11, a2], axis=-1)
        dW = c * (2.0 * Jm23[..., None] * f - (2.0 / 3.0) * (I1 * Jm23 / J)[..., None] * dJ)
        v = np.sum(self.w * J, axis=1)
        dv = np.einsum("eq,eqk,eqkd->ed", self.w, dJ, self.B)
        kap = self.kappa
        th = v - self.vol0
        E_tot = float(np.sum(self.w * W) + 0.5 * kap * np.sum(th * th / self.vol0))
        ge = np.einsum("eq,eqk,eqkd->ed", self.w, dW, self.B) + (kap * th / self.vol0)[:, None] * dv
        grad = np.zeros(self.n)
        np.add.at(grad, self.edofs, ge)
        if not hessian:
            return E_tot, grad, None
        Jm53 = Jm23 / J
        Jm83 = Jm53 / J
        d2J = np.zeros((*f.shape[:2], 5, 5))
        d2J[..., 0, 3] = d2J[..., 3, 0] = F33
        d2J[..., 1, 2] = d2J[..., 2, 1] = -F33
        d2J[..., 0, 4] = d2J[..., 4, 0] = F22
        d2J[..., 3, 4] = d2J[..., 4, 3] = F11
        d2J[..., 1, 4] = d2J[..., 4, 1] = -F21
        d2J[..., 2, 4] = d2J[..., 4, 2] = -F12
        eye = np.eye(5)
        fdj = f[..., :, None] * dJ[..., None, :]
        D = c * (2.0 * Jm23[..., None, None] * eye
                 - (4.0 / 3.0) * Jm53[..., None, None] * (fdj + np.swapaxes(fdj, -1, -2))
                 + (10.0 / 9.0) * (I1 * Jm83)[..., None, None] * dJ[..., :, None] * dJ[..., None, :]
                 - (2.0 / 3.0) * (I1 * Jm53)[..., None, None] * d2J)
        # Volumetric: kappa/V0 (dv dv^T + (v - V0) d2v), d2v = sum_q w B^T d2J B.
        D = D * self.w[..., None, None] + (kap * th / self.vol0)[:, None, None, None] * (
            self.w[..., None, None] * d2J)
        Ke = np.einsum("eqkd,eqkl,eqlm->edm", self.B, D, self.B)
        Ke += (kap / self.vol0)[:, None, None] * dv[:, :, None] * dv[:, None, :]
        return E_tot, grad, Ke.ravel()

    def cavity(self, x: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """Cavity volume [m^3] (up to a constant), gradient [m^2] and segment Hessian data."""
        q = x[self.sdofs]
        r0, z0, r1, z1 = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
        dz = z1 - z0
        S = r0 * r0 + r0 * r1 + r1 * r1
        k = math.pi / 3.0
        V = float(k * np.sum(dz * S))
        a0 = 2 * r0 + r1
        a1 = r0 + 2 * r1
        gs = k * np.stack([dz * a0, -S, dz * a1, S], axis=1)
        g = np.zeros(self.n)
        np.add.at(g, self.sdofs, gs)
        H = np.zeros((len(q), 4, 4))
        H[:, 0, 0] = 2 * dz
        H[:, 2, 2] = 2 * dz
        H[:, 0, 2] = H[:, 2, 0] = dz
        H[:, 0, 1] = H[:, 1, 0] = -a0
        H[:, 0, 3] = H[:, 3, 0] = a0
        H[:, 2, 1] = H[:, 1, 2] = -a1
        H[:, 2, 3] = H[:, 3, 2] = a1
        return V, g, (k * H).ravel()


class EquilibriumPath(NamedTuple):
    """The traced equilibrium path of one chamber (SI units), one entry per converged point."""

    pressure_pa: np.ndarray  # p, the Lagrange multiplier of the cavity volume [Pa].
    volume_m3: np.ndarray  # Cavity volume change from the undeformed state [m^3].
    energy_j: np.ndarray  # Stored elastic energy [J].
    apex_m: np.ndarray  # Axial displacement of the cap on the axis [m].
    dpressure_dapex: np.ndarray  # dp/d(apex) along the path [Pa/m] (exact tangent).
    dvolume_dapex: np.ndarray  # dV/d(apex) along the path [m^2] (exact tangent).
    positions: np.ndarray  # (points, N, 2) nodal positions [m].
    mesh: AxisymMesh
    newton_iterations: int  # Total over the path.
    steps_rejected: int

    @property
    def onset_pressure_pa(self) -> float | None:
        """The first pressure maximum (the snap-through onset p_s) [Pa], or None."""
        i = first_peak(self.pressure_pa)
        return None if i is None else _refine_peak(self.apex_m, self.pressure_pa, i)

    @property
    def onset_index(self) -> int | None:
        """Path point at the first pressure maximum, or None."""
        return first_peak(self.pressure_pa)


def first_peak(p: np.ndarray) -> int | None:
    """Index of the first pressure maximum on a path (the snap-through onset), or None."""
    for i in range(1, len(p) - 1):
        if p[i] >= p[i - 1] and p[i] > p[i + 1]:
            return i
    return None


def first_valley(p: np.ndarray, peak: int) -> int:
    """Index of the first pressure minimum after ``peak`` (the path's end if none)."""
    return next((i for i in range(peak + 1, len(p) - 1) if p[i - 1] >= p[i] < p[i + 1]),
                len(p) - 1)


def _refine_peak(s: np.ndarray, p: np.ndarray, i: int) -> float:
    """Pressure maximum of the parabola through three path points around index i."""
    a, b, c = s[i - 1], s[i], s[i + 1]
    pa, pb, pc = p[i - 1], p[i], p[i + 1]
    den = (a - b) * (a - c) * (b - c)
    A = (c * (pb - pa) + b * (pa - pc) + a * (pc - pb)) / den
    B = (c * c * (pa - pb) + b * b * (pc - pa) + a * a * (pb - pc)) / den
    C = pb - A * b * b - B * b
    if A >= 0.0:
        return float(pb)
    return float(C - B * B / (4 * A))


def trace_path(profile: Profile, c10_pa: float, *, n_thick: int = 4, h: float | None = None,
               bulk_ratio: float = 1000.0, stop_factor: float | None = None,
               max_apex: float | None = None, max_volume: float | None = None,
               step: float = 0.05, max_step: float = 0.25, max_points: int = 600,
               tol: float = 1e-8) -> EquilibriumPath:
    """Traces a profile's volume-loaded equilibrium path by pseudo-arc-length continuation.

    The path starts undeformed and ends when, after its first pressure maximum p_s and the
    following minimum, the pressure reaches ``stop_factor`` p_s (paper eq. 3), or when the
    apex displacement passes ``max_apex`` or the volume ``max_volume``.

    Args:
        profile: The wall.
        c10_pa: Neo-Hookean C10 [Pa].
        n_thick: Elements through the wall.
        h: Element length along the wall [m] (default square elements).
        bulk_ratio: K / (2 C10) of the mean-dilatation term [-].
        stop_factor: Stop at this multiple of the onset pressure after the valley [-];
            None: the default model's ``PV_STOP_FACTOR``.
        max_apex: Stop when the apex has moved this far [m] (default 3 x the wall's depth
            for chambers, 0.5 x the radius for spheres).
        max_volume: Stop when the cavity volume change exceeds this [m^3].
        step: First arc-length step in the scaled metric [-].
        max_step: Largest step [-].
        max_points: Largest number of path points.
        tol: Newton tolerance on the scaled residual and update [-].

    Raises:
        DivergenceError: If the continuation cannot proceed (step below 1e-6).
    """
    import scipy.sparse as sp  # imported when used: a trial never traces a path
    import scipy.sparse.linalg as spla

    if stop_factor is None:
        stop_factor = DEFAULT.PV_STOP_FACTOR
    c10 = check_finite("c10_pa", c10_pa, positive=True, unit="Pa")
    mesh = band_mesh(profile, n_thick, h)
    model = _Model(mesh, c10, bulk_ratio)
    t = profile.thickness
    pts = np.asarray(profile.points)
    span = float(np.ptp(pts[:, 0]) + np.ptp(pts[:, 1]))
    if max_apex is None:
        max_apex = 3.0 * float(profile.meta.get("depth_m", 0.25 * span))
    free = model.free
    nf = int(free.sum())
    x0 = mesh.nodes.ravel().copy()
    lu_scale = 1.0 / t  # displacement metric: wall thicknesses
    p_scale = 0.05 * c10  # pressure metric
    wu = 1.0 / math.sqrt(nf)

    def scaled(du_free: np.ndarray, dp: float) -> np.ndarray:
        return np.concatenate([du_free * (lu_scale * wu), [dp / p_scale]])

    V0 = model.cavity(x0)[0]
    fscale = c10 * t * t
    nrow = model.n
    # Dirichlet dofs keep their reference value: their rows and columns are dropped.
    emask = free[model.rows] & free[model.cols]
    smask = free[model.srows] & free[model.scols]
    fidx = np.flatnonzero(free)
    rmap = -np.ones(nrow, dtype=np.int64)
    rmap[fidx] = np.arange(nf)
    er, ec = rmap[model.rows[emask]], rmap[model.cols[emask]]
    sr, sc = rmap[model.srows[smask]], rmap[model.scols[smask]]
    border = np.arange(nf)

    def system(x: np.ndarray, p: float, that: np.ndarray | None
               ) -> tuple[np.ndarray, sp.csc_matrix | None, float, float, np.ndarray]:
        """Residual (free dofs), bordered tangent (if a scaled tangent is given), E, V, grad V."""
        e_tot, grad, Ke = model.energy(x, hessian=that is not None)
        Vc, gV, HV = model.cavity(x)
        res = (grad - p * gV)[free]
        if that is None:
            return res, None, e_tot, Vc, gV
        assert Ke is not None
        # The arc equation N = <M (z - z_prev), t_hat> - ds has dN/du = M t_hat_u.
        rows = np.concatenate([er, sr, border, np.full(nf, nf), [nf]])
        cols = np.concatenate([ec, sc, np.full(nf, nf), border, [nf]])
        data = np.concatenate([Ke[emask], -p * HV[smask], -gV[free],
                               that[:nf] * (lu_scale * wu), [that[nf] / p_scale]])
        A = sp.csc_matrix((data, (rows, cols)), shape=(nf + 1, nf + 1))
        return res, A, e_tot, Vc, gV

    # First tangent: dx/dp at the undeformed state, K dx = grad V dp.
    e0, _grad0, Ke0 = model.energy(x0)
    assert Ke0 is not None
    _, gV0, _ = model.cavity(x0)
    Kfree = sp.csc_matrix((Ke0[emask], (er, ec)), shape=(nf, nf))
    dx = np.asarray(spla.splu(Kfree).solve(gV0[free]))
    that = scaled(dx, 1.0)
    that /= np.linalg.norm(that)
    apex_free = rmap[2 * mesh.apex_nodes + 1]

    def rates(u: np.ndarray, dp: float, gv: np.ndarray) -> tuple[float, float]:
        """(dp/d apex, dV/d apex) along a path tangent (u, dp) in the free dofs."""
        da = float(np.mean(u[apex_free]))
        return dp / da, float(gv[free] @ u) / da

    dps = [rates(dx, 1.0, gV0)]

    xs = [x0.copy()]
    ps = [0.0]
    vs = [0.0]
    es = [e0]
    x = x0.copy()
    p = 0.0
    ds = step
    newton_total = 0
    rejected = 0
    apex_dofs = 2 * mesh.apex_nodes + 1
    peak_seen: float | None = None
    valley_seen = False
    while len(ps) < max_points:
        # Predictor along the unit scaled tangent (the secant of the last step).
        xt = x.copy()
        xt[free] += ds * that[:nf] / (lu_scale * wu)
        pt = p + ds * that[nf] * p_scale
        ok = False
        it = 0
        en = Vc = 0.0
        while it < 15:
            it += 1
            try:
                res, A, en, Vc, _ = system(xt, pt, that)
            except FloatingPointError:
                break
            assert A is not None
            arc = float(scaled((xt - x)[free], pt - p) @ that) - ds
            rhs = -np.concatenate([res, [arc]])
            try:
                d = np.asarray(spla.splu(A, permc_spec="COLAMD").solve(rhs))
            except RuntimeError:
                break
            if not np.all(np.isfinite(d)):
                break
            xt[free] += d[:nf]
            pt += d[nf]
            # The update norm decides; the residual only has to sit at its round-off
            # floor (the volumetric penalty's cancellation, about 1e-7 C10 t^2).
            dn = float(np.linalg.norm(scaled(d[:nf], d[nf])))
            if dn < tol and np.max(np.abs(res)) < 1e-5 * fscale:
                ok = True
                break
        newton_total += it
        if ok:
            try:
                _, _, en, Vc, _ = system(xt, pt, None)
            except FloatingPointError:
                ok = False
        if not ok:
            rejected += 1
            ds *= 0.5
            if ds < 1e-6:
                raise DivergenceError(f"arc-length continuation of the {profile.name} "
                                      f"profile stalled at p = {p:.4g} Pa")
            continue
        # The exact tangent at the converged point (one more solve of the bordered system):
        # the next predictor, and the path's slopes for the tables.
        _, A, _, _, gVc = system(xt, pt, that)
        assert A is not None
        e_last = np.zeros(nf + 1)
        e_last[nf] = 1.0
        tan = np.asarray(spla.splu(A, permc_spec="COLAMD").solve(e_last))
        sc_t = scaled(tan[:nf], tan[nf])
        that = sc_t / np.linalg.norm(sc_t)
        dps.append(rates(tan[:nf], float(tan[nf]), gVc))
        x, p = xt, pt
        xs.append(x.copy())
        ps.append(p)
        vs.append(Vc - V0)
        es.append(en)
        ds = min(max_step, ds * (1.5 if it <= 4 else (1.0 if it <= 7 else 0.6)))
        apex = float(np.mean(x[apex_dofs] - x0[apex_dofs]))
        if peak_seen is None:
            ip = first_peak(np.asarray(ps))
            if ip is not None:
                peak_seen = float(ps[ip])
        elif not valley_seen and ps[-1] > ps[-2]:
            valley_seen = True
        if peak_seen is not None and valley_seen and p >= stop_factor * peak_seen:
            break
        if abs(apex) > max_apex or (max_volume is not None and vs[-1] > max_volume):
            break
    pos = np.asarray(xs).reshape(len(xs), -1, 2)
    apex_arr = np.mean(pos[:, mesh.apex_nodes, 1] - mesh.nodes[mesh.apex_nodes, 1], axis=1)
    slopes = np.asarray(dps)
    return EquilibriumPath(np.asarray(ps), np.asarray(vs), np.asarray(es) - es[0], apex_arr,
                           slopes[:, 0], slopes[:, 1], pos, mesh, newton_total, rejected)


class SnapJumpV(NamedTuple):
    """One isochoric snap-through on a traced path (interpolated between path points)."""

    volume_m3: float  # The volume maximum where the jump starts [m^3].
    pressure_from_pa: float
    pressure_to_pa: float
    index_from: int  # Path point at (just before) the volume maximum.
    index_to: int  # First later path point back at that volume.
    energy_released_j: float  # Enclosed area: E(from) - E(to) at the same volume [J].


def snap_jumps(path: EquilibriumPath) -> list[SnapJumpV]:
    """Isochoric jumps of the volume-controlled path: from each volume maximum to the first
    later point on the path at the same volume (the enclosed-area criterion)."""
    return isochoric_jumps(path.volume_m3, path.pressure_pa, path.energy_j)[0]


def isochoric_jumps(v: np.ndarray, p: np.ndarray, e: np.ndarray
                    ) -> tuple[list[SnapJumpV], int | None]:
    """`snap_jumps` on arrays (volume [m^3], pressure [Pa], stored energy [J] per point).

    Returns:
        The jumps, and the index of a last volume maximum that the path never regains
        (where the volume-controlled path ends), or None.
    """
    out: list[SnapJumpV] = []
    i = 1
    vmax_run = v[0]
    while i < len(v) - 1:
        if v[i] > vmax_run and v[i] >= v[i - 1] and v[i] > v[i + 1]:
            va = v[i]
            j = i + 1
            while j < len(v) and v[j] <= va:
                j += 1
            if j >= len(v):
                return out, i
            w = (va - v[j - 1]) / (v[j] - v[j - 1])
            pb = p[j - 1] + w * (p[j] - p[j - 1])
            eb = e[j - 1] + w * (e[j] - e[j - 1])
            out.append(SnapJumpV(float(va), float(p[i]), float(pb), i, j, float(e[i] - eb)))
            vmax_run = va
            i = j
            continue
        vmax_run = max(vmax_run, v[i])
        i += 1
    return out, None


def blocked_compliance(profile: Profile, c10_pa: float, *, n_thick: int = 4,
                       h: float | None = None, bulk_ratio: float = 1000.0) -> float:
    """Cavity compliance with the cap held on the axis, at the undeformed state [m^3/Pa].

    The wall-compliance of the reduced law: the volume the cavity still takes per pascal
    when the membrane coordinate (the apex) cannot move, as when the pad is blocked by an
    object. Linear solve K du = grad V with the apex dofs fixed; C = grad V . du.
    """
    import scipy.sparse as sp  # imported when used: a trial never traces a path
    import scipy.sparse.linalg as spla

    c10 = check_finite("c10_pa", c10_pa, positive=True, unit="Pa")
    mesh = band_mesh(profile, n_thick, h)
    model = _Model(mesh, c10, bulk_ratio)
    free = model.free.copy()
    free[2 * mesh.apex_nodes + 1] = False
    x0 = mesh.nodes.ravel()
    _, _, Ke = model.energy(x0)
    assert Ke is not None
    _, gV, _ = model.cavity(x0)
    mask = free[model.rows] & free[model.cols]
    rmap = -np.ones(model.n, dtype=np.int64)
    nf = int(free.sum())
    rmap[np.flatnonzero(free)] = np.arange(nf)
    K = sp.csc_matrix((Ke[mask], (rmap[model.rows[mask]], rmap[model.cols[mask]])),
                      shape=(nf, nf))
    du = np.asarray(spla.splu(K).solve(gV[free]))
    return float(gV[free] @ du)
