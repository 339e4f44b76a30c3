"""Tests of geardyn.elements.bearing: Hertz constants, load distribution, stiffness, frequencies.

Tiers (style.md): element properties (symmetry, definiteness, finite-difference tangent,
homogeneity, rotation equivariance), and literature benchmarks (CWRU defect frequencies, exact
Hertz solution, Stribeck's load factor, ISO 76 static capacity, Friswell's estimate).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk

from geardyn.elements import bearing as eb


@pytest.fixture(scope="module")
def b6205() -> eb.BallBearingGeometry:
    """6205 (CWRU geometry) with zero clearance."""
    return eb.catalogue_bearing("6205", clearance_class="zero")


@pytest.fixture(scope="module")
def b6205_cn() -> eb.BallBearingGeometry:
    """6205 with the CN (normal) clearance midpoint, 12.5 um."""
    return eb.catalogue_bearing("6205")


def _unit(phi: float) -> np.ndarray:
    return np.array([math.cos(phi), math.sin(phi)])


# ------------------------------------------------------------------ kinematic frequencies


def test_6205_defect_frequencies_match_cwru(b6205):
    # CWRU bearing data centre, SKF 6205-2RS JEM: multiples of the shaft speed.
    assert abs(eb.ball_pass_frequency_outer_hz(b6205, 1.0) - 3.5848) < 1e-4
    assert abs(eb.ball_pass_frequency_inner_hz(b6205, 1.0) - 5.4152) < 1e-4
    assert abs(eb.cage_frequency_hz(b6205, 1.0) - 0.39828) < 1e-4
    assert abs(2 * eb.ball_spin_frequency_hz(b6205, 1.0) - 4.7135) < 1e-4  # "rolling element"
    shaft = np.array([10.0, 29.95])
    np.testing.assert_allclose(
        eb.ball_pass_frequency_outer_hz(b6205, shaft), 3.584776 * shaft, rtol=1e-6
    )
    # the brief's rounded geometry (d = 7.94 mm, D = 39.04 mm) gives the same BPFO
    rounded = dataclasses.replace(b6205, ball_diameter_m=7.94e-3, pitch_diameter_m=39.04e-3)
    assert abs(eb.ball_pass_frequency_outer_hz(rounded, 1.0) - 3.5848) < 1e-4


def test_er16k_defect_frequencies_match_published():
    g = eb.catalogue_bearing("ER-16K")
    assert abs(eb.ball_pass_frequency_outer_hz(g, 1.0) - 3.572) < 1e-3
    assert abs(eb.ball_pass_frequency_inner_hz(g, 1.0) - 5.428) < 1e-3
    assert abs(eb.cage_frequency_hz(g, 1.0) - 0.3969) < 1e-4
    assert abs(eb.ball_spin_frequency_hz(g, 1.0) - 2.32) < 5e-3


def test_bpfo_is_z_times_cage_frequency(b6205):
    assert eb.ball_pass_frequency_outer_hz(b6205, 25.0) == pytest.approx(
        b6205.n_balls * eb.cage_frequency_hz(b6205, 25.0), rel=1e-14
    )


# ------------------------------------------------------------------ Hertz contact


def _exact_point_contact_constant(rx: float, ry: float, e_prime: float) -> float:
    """K (N/m^1.5) of the exact Hertz point contact (Johnson 1985, Contact Mechanics, §4.2).

    B/A = (k^2 E(m) - K(m)) / (K(m) - E(m)), m = 1 - 1/k^2, k = a/b;
    a^3 = 3 P (K - E) / (2 pi E* m A), delta = 3 P K / (2 pi a E*), A = 1/(2 R_large), E* = E'/2.
    """
    big, small = max(rx, ry), min(rx, ry)
    ratio = big / small

    def mismatch(k: float) -> float:
        m = 1.0 - 1.0 / k**2
        return (k**2 * ellipe(m) - ellipk(m)) / (ellipk(m) - ellipe(m)) - ratio

    k = brentq(mismatch, 1.0 + 1e-6, 1e3, xtol=1e-14)
    m = 1.0 - 1.0 / k**2
    e_star = 0.5 * e_prime
    load = 1.0
    a = (3 * load * (ellipk(m) - ellipe(m)) / (2 * math.pi * e_star * m / (2 * big))) ** (1 / 3)
    delta = 3 * load * ellipk(m) / (2 * math.pi * a * e_star)
    return load / delta**1.5


@pytest.mark.parametrize("conformity", [0.515, 0.52, 0.53, 0.55, 0.6])
def test_hamrock_brewe_constants_against_exact_hertz(b6205, conformity):
    # The Hamrock-Brewe (1983) fits: within 3 % of the exact solution for these grooves.
    g = dataclasses.replace(
        b6205, inner_groove_curvature=conformity, outer_groove_curvature=conformity
    )
    for contact in eb.race_contacts(g):
        exact = _exact_point_contact_constant(
            contact.rx_m, contact.ry_m, contact.effective_modulus_pa
        )
        assert contact.stiffness_constant == pytest.approx(exact, rel=0.03)


def test_load_deflection_constant_is_series_of_race_contacts(b6205):
    inner, outer = eb.race_contacts(b6205)
    kn = eb.load_deflection_constant(b6205)
    load = 250.0
    approach = (load / inner.stiffness_constant) ** (2 / 3) + (load / outer.stiffness_constant) ** (
        2 / 3
    )
    assert load / approach**1.5 == pytest.approx(kn, rel=1e-12)
    # exact series constant for the 6205 within 2 % (Hamrock-Brewe vs elliptic integrals)
    ki, ko = (
        _exact_point_contact_constant(c.rx_m, c.ry_m, c.effective_modulus_pa)
        for c in (inner, outer)
    )
    assert kn == pytest.approx((ki ** (-2 / 3) + ko ** (-2 / 3)) ** -1.5, rel=0.02)
    assert 8e9 < kn < 11e9  # N/m^1.5, the order of magnitude of a 6205 ball


def test_iso76_static_capacity_of_6205_is_4200_mpa(b6205):
    # ISO 76: C0 is the load giving 4200 MPa at the most loaded contact, Q_max = 5 C0 / (Z cos a).
    # SKF 6205: C0 = 7.8 kN. The inner-race pressure computed here at that ball load must be close.
    inner, outer = eb.race_contacts(b6205)
    q_max = 5 * 7800.0 / b6205.n_balls
    assert inner.max_pressure_pa(q_max) == pytest.approx(4.2e9, rel=0.02)
    assert outer.max_pressure_pa(q_max) < inner.max_pressure_pa(q_max)


# ------------------------------------------------------------------ force and tangent stiffness


@pytest.mark.parametrize("clearance", [0.0, 12.5e-6, -5e-6])
@pytest.mark.parametrize("alpha_deg", [0.0, 15.0])
def test_tangent_stiffness_matches_finite_differences(b6205, clearance, alpha_deg):
    g = dataclasses.replace(
        b6205, radial_clearance_m=clearance, contact_angle_rad=math.radians(alpha_deg)
    )
    rng = np.random.default_rng(7)
    for _ in range(10):
        u = rng.uniform(-1, 1, 2) * 2e-5
        theta = rng.uniform(0, 2 * np.pi)
        _, k, _ = eb.bearing_force(g, u, theta)
        h = 1e-10
        fd = np.empty((2, 2))
        for j in range(2):
            du = np.zeros(2)
            du[j] = h
            fd[:, j] = (
                eb.bearing_force(g, u + du, theta)[0] - eb.bearing_force(g, u - du, theta)[0]
            ) / (2 * h)
        scale = np.abs(k).max()
        if scale == 0.0:
            assert np.abs(fd).max() == 0.0
            continue
        np.testing.assert_allclose(fd, k, atol=1e-5 * scale)
        np.testing.assert_allclose(k, k.T, rtol=0, atol=1e-12 * scale)
        assert np.linalg.eigvalsh(k).min() >= -1e-9 * scale


def test_zero_clearance_force_is_homogeneous_of_degree_1p5(b6205):
    # Euler: F(lambda u) = lambda^1.5 F(u)  =>  K u = 1.5 F; along the displacement K_r = 1.5 F / delta.
    rng = np.random.default_rng(3)
    for _ in range(5):
        u = rng.uniform(-1, 1, 2) * 1e-5
        theta = rng.uniform(0, 2 * np.pi)
        f, k, _ = eb.bearing_force(b6205, u, theta)
        np.testing.assert_allclose(k @ u, 1.5 * f, rtol=1e-12, atol=1e-12 * np.abs(f).max())


def test_bearing_force_vectorised_over_cage_angles(b6205_cn):
    u = np.array([1.2e-5, -0.4e-5])
    theta = np.linspace(0, 2 * np.pi, 13)
    f, k, n = eb.bearing_force(b6205_cn, u, theta)
    assert f.shape == (13, 2) and k.shape == (13, 2, 2) and n.shape == (13,)
    for i, th in enumerate(theta):
        fi, ki, ni = eb.bearing_force(b6205_cn, u, th)
        assert isinstance(ni, int)
        np.testing.assert_allclose(f[i], fi, rtol=1e-14)
        np.testing.assert_allclose(k[i], ki, rtol=1e-14)
        assert n[i] == ni


def test_stribeck_load_factor(b6205):
    # Zero clearance, a ball under the load: Z Q_max / F = Z / sum(cos^2.5 psi) over the loaded
    # balls; Stribeck's integral value is 4.37 (Harris & Kotzalas; NSK: Q_max = 4.37 F_r / Z).
    load = 500.0
    u = eb.displacement_for_load(b6205, [load, 0.0], 0.0)
    psi, q = eb.ball_loads(b6205, u, 0.0)
    loaded = np.cos(psi) > 1e-12
    discrete = b6205.n_balls / np.sum(np.cos(psi[loaded]) ** 2.5)
    assert b6205.n_balls * q.max() / load == pytest.approx(discrete, rel=1e-9)
    assert discrete == pytest.approx(4.37, rel=0.01)


# ------------------------------------------------------------------ displacement for a load


@pytest.mark.parametrize("clearance", [-10e-6, 0.0, 12.5e-6, 41e-6])
def test_displacement_for_load_round_trip(b6205, clearance):
    g = dataclasses.replace(b6205, radial_clearance_m=clearance)
    rng = np.random.default_rng(11)
    for _ in range(20):
        load = 10 ** rng.uniform(-1, 3.7) * _unit(rng.uniform(-np.pi, np.pi))
        theta = rng.uniform(0, 2 * np.pi)
        u = eb.displacement_for_load(g, load, theta)
        f, _, _ = eb.bearing_force(g, u, theta)
        _, q = eb.ball_loads(g, u, theta)
        assert np.linalg.norm(f - load) <= 1e-10 * (np.linalg.norm(load) + q.sum())
    theta = np.linspace(0, 1, 5)
    u = eb.displacement_for_load(g, [300.0, -100.0], theta)
    assert u.shape == (5, 2)
    np.testing.assert_allclose(
        eb.bearing_force(g, u, theta)[0], np.tile([300.0, -100.0], (5, 1)), rtol=1e-9
    )


def test_zero_load_gives_zero_displacement(b6205, b6205_cn):
    for g in (b6205, b6205_cn, dataclasses.replace(b6205, radial_clearance_m=-8e-6)):
        np.testing.assert_array_equal(eb.displacement_for_load(g, [0.0, 0.0], 0.3), [0.0, 0.0])


def test_clearance_is_taken_up_before_load(b6205):
    # with clearance c_r the ring moves c_r/2 freely: a tiny load along a ball gives ~ c_r/2
    g = dataclasses.replace(b6205, radial_clearance_m=20e-6)
    u = eb.displacement_for_load(g, [1e-3, 0.0], 0.0)
    assert u[0] == pytest.approx(10e-6, rel=1e-3)
    assert abs(u[1]) < 1e-12


# ------------------------------------------------------------------ stiffness over a ball passage


def test_stiffness_proportional_to_cube_root_of_load(b6205):
    # Zero clearance: F is homogeneous of degree 1.5 in u at every cage angle, so u ~ F^(2/3) and
    # K ~ F^(1/3) exactly at each sampled angle, and hence for the averages too; only the Newton
    # tolerance (1e-11) limits the ratio.
    low = eb.bearing_stiffness(b6205, [100.0, 0.0])
    high = eb.bearing_stiffness(b6205, [700.0, 0.0])
    ratio = 7 ** (1 / 3)
    assert high.k_bs_n_per_m / low.k_bs_n_per_m == pytest.approx(ratio, rel=1e-9)
    assert high.k_perp_n_per_m / low.k_perp_n_per_m == pytest.approx(ratio, rel=1e-9)
    assert high.k_a_n_per_m / low.k_a_n_per_m == pytest.approx(ratio, rel=1e-6)


def test_stiffness_positive_and_finite_for_every_load(b6205, b6205_cn):
    c3 = eb.catalogue_bearing("6205", clearance_class="C3")
    for g in (b6205, b6205_cn, c3):
        for load in (0.0, 1e-9, 0.5, 5.0, 10.0, 20.0, 50.0, 200.0, 700.0, 5000.0):
            s = eb.bearing_stiffness(g, [0.0, -load])
            values = [s.k_bs_n_per_m, s.k_perp_n_per_m, s.k_min_n_per_m]
            assert all(math.isfinite(v) and v > 0 for v in values), (g.name, load, values)
            assert np.linalg.eigvalsh(s.k_matrix_n_per_m).min() > 0
            assert s.loaded_balls_min >= 1
            assert s.load_floor_applied == (load < 10.0)
            assert s.static_load_n == pytest.approx(load)
            assert s.evaluated_at_load_n == pytest.approx(max(load, 10.0))


def test_zero_load_rule(b6205_cn):
    at_zero = eb.bearing_stiffness(b6205_cn, [0.0, 0.0])
    at_floor = eb.bearing_stiffness(b6205_cn, [10.0, 0.0])
    assert at_zero.load_floor_applied and not at_floor.load_floor_applied
    assert at_zero.evaluated_at_load_n == 10.0 and at_zero.static_load_n == 0.0
    assert at_zero.load_direction_rad == 0.0  # +y for a zero load
    assert at_zero.k_bs_n_per_m == pytest.approx(at_floor.k_bs_n_per_m, rel=1e-12)
    # a small load keeps its direction; the floor is applied along it
    small = eb.bearing_stiffness(b6205_cn, 3.0 * _unit(0.5))
    assert small.load_direction_rad == pytest.approx(0.5)
    assert small.k_bs_n_per_m == pytest.approx(
        eb.bearing_stiffness(b6205_cn, 10.0 * _unit(0.5)).k_bs_n_per_m, rel=1e-12
    )
    custom = eb.bearing_stiffness(b6205_cn, [0.0, 0.0], min_load_n=1.0)
    assert custom.evaluated_at_load_n == 1.0 and custom.k_bs_n_per_m < at_zero.k_bs_n_per_m
    with pytest.raises(ValueError, match="min_load_n"):
        eb.bearing_stiffness(b6205_cn, [0.0, 0.0], min_load_n=0.0)


def test_preloaded_bearing_is_stiff_at_zero_load(b6205):
    # Interference c_r < 0: every ball carries Q0 = K_n (|c_r|/2)^1.5; K = 1.5 K_n sqrt(|c_r|/2) Z/2 I.
    g = dataclasses.replace(b6205, radial_clearance_m=-6e-6)
    s = eb.bearing_stiffness(g, [0.0, 0.0])
    expected = 1.5 * eb.load_deflection_constant(g) * math.sqrt(3e-6) * g.n_balls / 2
    assert not s.load_floor_applied and s.evaluated_at_load_n == 0.0
    np.testing.assert_allclose(
        s.k_matrix_n_per_m, expected * np.eye(2), rtol=1e-12, atol=1e-6 * expected
    )
    assert s.loaded_balls == g.n_balls


def test_clearance_reduces_loaded_balls(b6205):
    previous = None
    for clearance in (0.0, 5e-6, 12.5e-6, 20.5e-6, 32e-6):
        s = eb.bearing_stiffness(
            dataclasses.replace(b6205, radial_clearance_m=clearance), [200.0, 0.0]
        )
        if previous is not None:
            assert s.loaded_balls_max <= previous.loaded_balls_max
            assert s.k_bs_n_per_m < previous.k_bs_n_per_m
            assert s.k_perp_n_per_m < previous.k_perp_n_per_m
        previous = s
    zero = eb.bearing_stiffness(b6205, [200.0, 0.0])
    cn = eb.bearing_stiffness(eb.catalogue_bearing("6205"), [200.0, 0.0])
    assert (zero.loaded_balls_min, zero.loaded_balls_max) == (4, 5)
    assert cn.loaded_balls_max < zero.loaded_balls_min


def test_coupling_for_a_load_at_45_degrees(b6205, b6205_cn):
    for g in (b6205, b6205_cn):
        along_y = eb.bearing_stiffness(g, [300.0, 0.0])
        along_z = eb.bearing_stiffness(g, [0.0, 300.0])
        diagonal = eb.bearing_stiffness(g, 300.0 * _unit(math.pi / 4))
        kbs, kperp = along_y.k_bs_n_per_m, along_y.k_perp_n_per_m
        assert abs(along_y.k_matrix_n_per_m[0, 1]) < 1e-9 * kbs
        assert abs(along_z.k_matrix_n_per_m[0, 1]) < 1e-9 * kbs
        assert along_y.k_matrix_n_per_m[0, 0] == pytest.approx(kbs, rel=1e-12)
        k45 = diagonal.k_matrix_n_per_m
        assert k45[0, 1] == pytest.approx(0.5 * (kbs - kperp), rel=1e-6)
        assert k45[0, 1] > 0.05 * kbs
        assert k45[0, 0] == pytest.approx(0.5 * (kbs + kperp), rel=1e-6)
        assert k45[0, 1] == k45[1, 0]


def test_rotating_the_load_rotates_the_stiffness(b6205_cn):
    # A load at phi sees the ball pattern shifted by phi: K(phi) = R K(0) R^T and
    # beta_b(phi) = beta_b(0) - Z phi; limited by the 64-point sampling of the passage.
    ref = eb.bearing_stiffness(b6205_cn, [200.0, 0.0])
    for phi in (0.3, -2.0):
        s = eb.bearing_stiffness(b6205_cn, 200.0 * _unit(phi))
        rot = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
        np.testing.assert_allclose(
            s.k_matrix_n_per_m, rot @ ref.k_matrix_n_per_m @ rot.T, atol=1e-3 * ref.k_bs_n_per_m
        )
        assert s.k_a_n_per_m == pytest.approx(ref.k_a_n_per_m, rel=2e-2)
        shift = np.angle(np.exp(1j * (s.beta_b_rad - ref.beta_b_rad + b6205_cn.n_balls * phi)))
        assert abs(shift) < 1e-2


def test_fluctuation_has_ball_pass_period_and_first_harmonic(b6205_cn):
    load = np.array([150.0, 60.0])
    theta, k, n = eb.stiffness_over_ball_pass(b6205_cn, load, n_points=32)
    assert theta.shape == (32,) and k.shape == (32, 2, 2) and n.shape == (32,)
    period = 2 * np.pi / b6205_cn.n_balls
    u_next = eb.displacement_for_load(b6205_cn, load, theta + period)
    np.testing.assert_allclose(
        eb.bearing_force(b6205_cn, u_next, theta + period)[1], k, rtol=1e-8, atol=1e-3
    )
    s = eb.bearing_stiffness(b6205_cn, load, n_points=32)
    e = _unit(s.load_direction_rad)
    k_along = np.einsum("i,nij,j->n", e, k, e)
    spectrum = np.fft.rfft(k_along) / len(k_along)
    assert s.k_bs_n_per_m == pytest.approx(spectrum[0].real, rel=1e-12)
    assert s.k_a_n_per_m == pytest.approx(2 * abs(spectrum[1]), rel=1e-9)
    # k(t) with theta = 2 pi f_cage t and f_b = BPFO is k_bs + k_a sin(Z theta + beta_b)
    f_r = 20.0
    t = theta / (2 * np.pi * eb.cage_frequency_hz(b6205_cn, f_r))
    k_t = eb.time_varying_stiffness(
        s, t, ball_pass_frequency_hz=eb.ball_pass_frequency_outer_hz(b6205_cn, f_r)
    )
    first = s.k_bs_n_per_m + s.k_a_n_per_m * np.sin(b6205_cn.n_balls * theta + s.beta_b_rad)
    np.testing.assert_allclose(k_t, first, rtol=1e-12)
    assert np.abs(k_t - k_along).max() <= (s.k_max_n_per_m - s.k_min_n_per_m)


def test_fluctuation_amplitude_positive_and_falls_with_ball_count(b6205):
    # Zero clearance: more balls smooth the stiffness; k_a / k_bs falls roughly as Z^-4 here,
    # while k_bs grows as Z^(2/3) (Friswell's estimate).
    ratios, k_bs = [], {}
    for z in range(5, 16):
        s = eb.bearing_stiffness(dataclasses.replace(b6205, n_balls=z), [200.0, 0.0])
        assert s.k_a_n_per_m > 0
        ratios.append(s.k_a_n_per_m / s.k_bs_n_per_m)
        k_bs[z] = s.k_bs_n_per_m
    assert all(b < a for a, b in zip(ratios, ratios[1:], strict=False))
    assert ratios[0] / ratios[-1] > 3**3
    assert k_bs[14] / k_bs[7] == pytest.approx(2 ** (2 / 3), rel=0.02)
    for g, load in ((eb.catalogue_bearing("6205"), 50.0), (eb.catalogue_bearing("6205"), 700.0)):
        assert eb.bearing_stiffness(g, [load, 0.0]).k_a_n_per_m > 0


def test_friswell_quick_estimate(b6205):
    # Friswell et al. (2010): k ~ 13e6 Z^(2/3) d^(1/3) F^(1/3) cos^(5/3) alpha (SI), a rough fit;
    # agreement within 25 % is expected (here about 4 %).
    for load in (50.0, 200.0, 700.0):
        s = eb.bearing_stiffness(b6205, [load, 0.0])
        estimate = (
            13e6 * b6205.n_balls ** (2 / 3) * b6205.ball_diameter_m ** (1 / 3) * load ** (1 / 3)
        )
        assert 0.8 < s.k_bs_n_per_m / estimate < 1.25


# ------------------------------------------------------------------ validation


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"n_balls": 0}, "n_balls"),
        ({"n_balls": -3}, "n_balls"),
        ({"n_balls": 2}, "n_balls"),
        ({"n_balls": 9.0}, "n_balls"),
        ({"n_balls": True}, "n_balls"),
        ({"n_balls": 16}, "ball_diameter_m"),  # 16 x 7.94 mm balls do not fit on a 39 mm circle
        ({"ball_diameter_m": 14e-3}, "ball_diameter_m"),
        ({"ball_diameter_m": 40e-3}, "ball_diameter_m"),  # d > D
        ({"ball_diameter_m": -1e-3}, "ball_diameter_m"),
        ({"pitch_diameter_m": 0.0}, "pitch_diameter_m"),
        ({"pitch_diameter_m": float("nan")}, "pitch_diameter_m"),
        ({"inner_groove_curvature": 0.5}, "inner_groove_curvature"),
        ({"outer_groove_curvature": 0.45}, "outer_groove_curvature"),
        ({"outer_groove_curvature": 1.0}, "outer_groove_curvature"),
        ({"contact_angle_rad": -0.1}, "contact_angle_rad"),
        ({"contact_angle_rad": math.pi / 2}, "contact_angle_rad"),
        ({"radial_clearance_m": float("inf")}, "radial_clearance_m"),
        ({"radial_clearance_m": -150e-6}, "radial_clearance_m"),  # preload above 4200 MPa
        ({"youngs_modulus_pa": 0.0}, "youngs_modulus_pa"),
        ({"poisson": 0.5}, "poisson"),
        ({"name": 6205}, "name"),
    ],
)
def test_bad_geometry_raises_a_clear_value_error(b6205, changes, field):
    with pytest.raises(ValueError, match=field) as info:
        dataclasses.replace(b6205, **changes)
    value = next(iter(changes.values()))
    assert repr(value) in str(info.value) or field in ("ball_diameter_m",)
    assert "allowed" in str(info.value)


def test_moderate_preload_is_accepted(b6205):
    assert dataclasses.replace(b6205, radial_clearance_m=-20e-6).radial_clearance_m == -20e-6


def test_bad_arguments(b6205):
    with pytest.raises(ValueError, match="displacement_yz"):
        eb.bearing_force(b6205, [1e-6, 0.0, 0.0], 0.0)
    with pytest.raises(ValueError, match="load_yz"):
        eb.displacement_for_load(b6205, [float("nan"), 0.0])
    with pytest.raises(ValueError, match="n_points"):
        eb.stiffness_over_ball_pass(b6205, [100.0, 0.0], n_points=2)


# ------------------------------------------------------------------ catalogue


def test_catalogue_names_and_lookup():
    names = eb.catalogue_names()
    assert "6205" in names and "ER-16K" in names
    g = eb.catalogue_bearing("6205")
    assert (g.n_balls, g.name) == (9, "6205")
    assert g.ball_diameter_m == pytest.approx(7.94e-3, abs=1e-7)
    assert g.pitch_diameter_m == pytest.approx(39.04e-3, abs=1e-6)
    assert eb.catalogue_bearing("er-16k").name == "ER-16K"
    for name in names:
        eb.catalogue_bearing(name)  # every entry is a valid geometry


def test_catalogue_clearance_classes():
    assert eb.catalogue_clearance_range_m("6205") == pytest.approx((5e-6, 20e-6))
    assert eb.catalogue_bearing("6205").radial_clearance_m == pytest.approx(12.5e-6)
    assert eb.catalogue_bearing("6205", clearance_class="C0").radial_clearance_m == pytest.approx(
        12.5e-6
    )
    assert eb.catalogue_bearing("6205", clearance_class="C3").radial_clearance_m == pytest.approx(
        20.5e-6
    )
    assert eb.catalogue_bearing("6205", clearance_class="zero").radial_clearance_m == 0.0
    assert eb.catalogue_bearing("6205", radial_clearance_m=3e-6).radial_clearance_m == 3e-6
    with pytest.raises(ValueError, match="C7"):
        eb.catalogue_bearing("6205", clearance_class="C7")


def test_unknown_catalogue_name_lists_known_names():
    with pytest.raises(KeyError) as info:
        eb.catalogue_bearing("6305")
    message = str(info.value)
    assert "'6305'" in message and "6205" in message and "ER-16K" in message
    assert isinstance(info.value, ValueError)


def test_newton_that_does_not_converge_raises_convergence_error(b6205_cn, monkeypatch):
    """A bearing solve that runs out of iterations is a ConvergenceError (the CLI's exit 3), not a
    bare RuntimeError that would end in a traceback; with the normal iteration count it converges."""
    from geardyn.elements.bearing import load_distribution as ld
    from geardyn.errors import ConvergenceError

    load = [500.0, 120.0]
    u = eb.displacement_for_load(b6205_cn, load)
    np.testing.assert_allclose(eb.bearing_force(b6205_cn, u, 0.0)[0], load, rtol=1e-9)
    monkeypatch.setattr(ld, "_NEWTON_MAX_ITER", 1)
    monkeypatch.setattr(ld, "_BATCH_MAX_ITER", 1)
    with pytest.raises(ConvergenceError, match="did not converge"):
        eb.displacement_for_load(b6205_cn, load)
