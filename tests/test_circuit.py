"""Closed liquid circuit: conservation, Hagen–Poiseuille, implicit stability."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bistable_gripper.exceptions import ConfigError, InvalidNameError
from bistable_gripper.params import DEFAULT
from bistable_gripper.physics.chamber import make_law
from bistable_gripper.physics.circuit import CircuitConfig, LiquidCircuit, hagen_poiseuille


def _circuit(variant: str, air: float = 0.0) -> LiquidCircuit:
    g, c = make_law("gripping"), make_law("contact")
    return LiquidCircuit([c, g, g], [DEFAULT.CONTACT_CAVITY_VOLUME, DEFAULT.GRIPPING_CAVITY_VOLUME,
                                     DEFAULT.GRIPPING_CAVITY_VOLUME],
                         [DEFAULT.TUBE_LENGTH_CONTACT, DEFAULT.TUBE_LENGTH_GRIPPING,
                          DEFAULT.TUBE_LENGTH_GRIPPING], [c.travel, 0.0, 0.0],
                         CircuitConfig(variant, air))


def test_hagen_poiseuille_closed_form() -> None:
    r = hagen_poiseuille(0.1, 2e-3, 1e-3)
    assert r == pytest.approx(128 * 1e-3 * 0.1 / (math.pi * (2e-3) ** 4), rel=1e-15)


@pytest.mark.parametrize("variant", ["tubes", "single-node"])
@pytest.mark.parametrize("air", [0.0, 0.03])
@pytest.mark.parametrize("speed", [1.0, 200.0])  # contact chamber emptied in 1 s or 5 ms
def test_volume_conserved(variant: str, air: float, speed: float) -> None:
    circ = _circuit(variant, air)
    rng = np.random.default_rng(0)
    travel = circ.laws[0].travel
    h = 1e-3
    for k in range(1500):
        s = min(1.0, k * h * speed)
        xs = [travel * (1 - s), 0.004 * s + 1e-4 * rng.standard_normal(),
              0.006 * s + 1e-4 * rng.standard_normal()]
        circ.advance(xs, h)
    assert circ.max_volume_error_rel <= 1e-9
    assert circ.volume_error_rel() <= 1e-9


def test_tubes_equalise_towards_single_node() -> None:
    a, b = _circuit("tubes"), _circuit("single-node")
    xs = [0.0, 0.003, 0.003]
    # The tubes' inertance and the stiff chambers ring at ~4 Hz, damped at ~4 /s: 6 s.
    for _ in range(6000):
        pa = a.advance(xs, 1e-3)
        pb = b.advance(xs, 1e-3)
    np.testing.assert_allclose(pa, pb, rtol=1e-6)
    # Fast move: the tubes lag, the single node does not.
    a2, b2 = _circuit("tubes"), _circuit("single-node")
    pa = a2.advance([0.0, 0.0, 0.0], 1e-3)
    pb = b2.advance([0.0, 0.0, 0.0], 1e-3)
    assert pa[0] > pb[0] > pa[1]


def test_implicit_flow_stable_with_huge_step() -> None:
    circ = _circuit("tubes")
    ps = circ.advance([0.0, 0.0, 0.0], 10.0)  # 10 s step: explicit flow would blow up
    assert all(math.isfinite(p) for p in ps)
    # Backward Euler leaves a residual of order tau/dt (tau = R C ~ 30 ms) and never overshoots.
    assert max(ps) - min(ps) < 1e-2 * max(abs(p) for p in ps)
    assert ps[0] >= ps[1]
    assert circ.volume_error_rel() <= 1e-9


def test_bad_circuit_config() -> None:
    with pytest.raises(InvalidNameError, match="tubes, single-node"):
        CircuitConfig("pipes")
    with pytest.raises(ConfigError, match="air_fraction"):
        CircuitConfig(air_fraction=float("nan"))
    with pytest.raises(ConfigError, match="air_fraction"):
        CircuitConfig(air_fraction=1.5)


def test_tube_inertance_closed_form() -> None:
    """rho L / A of the paper's 2 mm tube."""
    from bistable_gripper.physics.circuit import tube_inertance

    assert tube_inertance(0.08) == pytest.approx(1000.0 * 0.08 / (math.pi * 1e-6), rel=1e-15)
    circ = _circuit("tubes")
    assert circ.inertance[1] == pytest.approx(tube_inertance(DEFAULT.TUBE_LENGTH_GRIPPING))
    assert LiquidCircuit(circ.laws, [1e-5] * 3, [0.05] * 3, [0.0] * 3,
                         CircuitConfig(inertance=False)).inertance == [0.0] * 3


def test_two_chambers_ring_at_the_series_rlc_frequency() -> None:
    """Two chambers with fixed membranes slosh liquid through their tubes: a series RLC.

    With the membranes held, each chamber is a linear compliance C_i (wall plus liquid,
    no air), the two tubes add their inertances and resistances, so the pressure
    difference rings at omega_d = omega_0 sqrt(1 - zeta^2), omega_0 = 1 / sqrt(L C),
    1/C = 1/C_1 + 1/C_2, zeta = (R / 2) sqrt(C / L), and decays as exp(-zeta omega_0 t).
    Implicit Euler at h = 20 us resolves the 0.28 s period to well under 0.1 %.
    """
    g = make_law("gripping")
    lengths = (0.05, 0.15)
    circ = LiquidCircuit([g, g], [DEFAULT.GRIPPING_CAVITY_VOLUME] * 2, list(lengths),
                         [0.0, 0.0], CircuitConfig("tubes", 0.0))
    xs = [0.0005, 0.0]  # chamber 0's membrane moved 0.5 mm and held: it under-pressures
    h = 2e-5
    n = 60000
    dp = np.empty(n)
    for k in range(n):
        p = circ.advance(xs, h)
        dp[k] = p[0] - p[1]
    comp = [circ.local_compliance(i) for i in range(2)]
    c_series = 1.0 / (1.0 / comp[0] + 1.0 / comp[1])
    big_l = sum(circ.inertance)
    big_r = sum(circ.resistance)
    w0 = 1.0 / math.sqrt(big_l * c_series)
    zeta = 0.5 * big_r * math.sqrt(c_series / big_l)
    wd = w0 * math.sqrt(1.0 - zeta**2)
    # Period from the zero crossings (linear interpolation between samples).
    s = np.sign(dp)
    idx = np.flatnonzero(s[:-1] != s[1:])
    tz = (idx + dp[idx] / (dp[idx] - dp[idx + 1])) * h
    period = 2.0 * float(np.mean(np.diff(tz)))
    assert len(tz) >= 4
    assert period == pytest.approx(2.0 * math.pi / wd, rel=1e-3)
    # Decay of successive same-sign peaks: exp(-zeta omega_0 T).
    peaks = [float(np.max(np.abs(dp[idx[i]:idx[i + 1]]))) for i in range(len(idx) - 1)]
    ratio = peaks[2] / peaks[0]
    assert ratio == pytest.approx(math.exp(-zeta * w0 * period), rel=2e-2)
    assert circ.max_volume_error_rel <= 1e-12
