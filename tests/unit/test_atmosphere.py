"""Tests for guidance.atmosphere: USSA1976 against its published tables, and gravity."""

import math
import re

import numpy as np
import pytest

from guidance.atmosphere import (
    EARTH_RADIUS_M,
    G0_MPS2,
    AtmosphereRangeError,
    gravity,
    us76,
    us76_density_sound,
)

# The standard's geopotential radius, restated here so the tests do not borrow it from the module.
R0_USSA_M = 6_356_766.0
# Layer-base geopotential altitudes of USSA1976 (its Table 4), excluding H = 0.
LAYER_BASES_H_M = (11_000.0, 20_000.0, 32_000.0, 47_000.0, 51_000.0, 71_000.0)
# Temperature gradient [K/m] below and above each of those bases.
LAPSE_BELOW_ABOVE = (
    (-0.0065, 0.0),
    (0.0, 0.001),
    (0.001, 0.0028),
    (0.0028, 0.0),
    (0.0, -0.0028),
    (-0.0028, -0.002),
)


def geometric_from_geopotential(h_geop_m: float) -> float:
    """Invert H = r0 h / (r0 + h)."""
    return R0_USSA_M * h_geop_m / (R0_USSA_M - h_geop_m)


LAYER_BASES_Z_M = tuple(geometric_from_geopotential(hb) for hb in LAYER_BASES_H_M)

# --- Published values --------------------------------------------------------------------------
# U.S. Standard Atmosphere, 1976 (NOAA-S/T 76-1562): Table I (T [K], P [mb, given here x100 in
# Pa], rho [kg/m^3]) and Table II (speed of sound C_s [m/s]), six significant figures.
# Rows: (geometric altitude Z [m], T, P, rho, C_s).
TABLE_ROWS_GEOMETRIC = [
    (0.0, 288.150, 1.01325e5, 1.22500e0, 340.294),
    (1_000.0, 281.651, 8.98763e4, 1.11166e0, 336.435),
    (2_000.0, 275.154, 7.95014e4, 1.00655e0, 332.532),
    (11_000.0, 216.774, 2.26999e4, 3.64801e-1, 295.154),
    (15_000.0, 216.650, 1.21118e4, 1.94755e-1, 295.069),
    (20_000.0, 216.650, 5.52929e3, 8.89097e-2, 295.069),
    (25_000.0, 221.552, 2.54921e3, 4.00837e-2, 298.389),
]
# Same tables, rows listed at round geopotential altitude H; each is evaluated at the exact
# geometric altitude Z = r0 H / (r0 - H).  Rows: (H [m], T, P, rho, C_s).
TABLE_ROWS_GEOPOTENTIAL = [
    (11_000.0, 216.650, 2.26320e4, 3.63918e-1, 295.069),
    (20_000.0, 216.650, 5.47487e3, 8.80345e-2, 295.069),
    (32_000.0, 228.650, 8.68014e2, 1.32249e-2, 303.131),
    (41_000.0, 253.850, 2.42394e2, 3.32646e-3, 319.399),
    (47_000.0, 270.650, 1.10906e2, 1.42752e-3, 329.799),
    (50_000.0, 270.650, 7.59443e1, 9.77519e-4, 329.799),
    (51_000.0, 270.650, 6.69384e1, 8.61600e-4, 329.799),
    (61_000.0, 242.650, 1.76605e1, 2.53548e-4, 312.274),
    (71_000.0, 214.650, 3.95639e0, 6.42105e-5, 293.704),
    (75_000.0, 206.650, 2.06790e0, 3.48604e-5, 288.179),
    (80_000.0, 196.650, 8.86272e-1, 1.57004e-5, 281.120),
]
# Table I at 5 km geometric steps: T to three decimals, rho to five significant figures.
# Stops at 80 km: above it the tabulated kinetic T departs from the molecular-scale T returned.
TABLE_ROWS_5KM = [
    (5_000.0, 255.676, 7.3643e-1),
    (10_000.0, 223.252, 4.1351e-1),
    (30_000.0, 226.509, 1.8410e-2),
    (35_000.0, 236.513, 8.4634e-3),
    (40_000.0, 250.350, 3.9957e-3),
    (45_000.0, 264.164, 1.9663e-3),
    (50_000.0, 270.650, 1.0269e-3),
    (55_000.0, 260.771, 5.6810e-4),
    (60_000.0, 247.021, 3.0968e-4),
    (65_000.0, 233.292, 1.6321e-4),
    (70_000.0, 219.585, 8.2829e-5),
    (75_000.0, 208.399, 3.9921e-5),
    (80_000.0, 198.639, 1.8458e-5),
]

# Tolerances from the printing: T and C_s carry three decimals, so one unit in the last place
# (the tables are not uniformly rounded at that digit).  Six-figure P and rho: half a unit is
# <= 5e-6 relative, and the tables themselves depart from an exact evaluation of the defining
# equations by up to ~9e-6 relative in the upper layers, hence 2e-5.  Five-figure rho: one unit
# in the fifth figure, <= 1e-4 relative.
ATOL_T_K = 1e-3
ATOL_A_MPS = 1e-3
RTOL_6SF = 2e-5
RTOL_5SF = 1e-4


def _check_row(z_m: float, t_k: float, p_pa: float, rho: float, a_mps: float, label: str) -> None:
    got = us76(z_m)
    for name, g, e, tol in (
        ("T [K]", got[0], t_k, {"atol": ATOL_T_K, "rtol": 0.0}),
        ("P [Pa]", got[1], p_pa, {"atol": 0.0, "rtol": RTOL_6SF}),
        ("rho [kg/m3]", got[2], rho, {"atol": 0.0, "rtol": RTOL_6SF}),
        ("C_s [m/s]", got[3], a_mps, {"atol": ATOL_A_MPS, "rtol": 0.0}),
    ):
        np.testing.assert_allclose(
            g, e, **tol, err_msg=f"{name} at {label}: expected {e!r} (USSA1976), got {g!r}"
        )


@pytest.mark.parametrize("row", TABLE_ROWS_GEOMETRIC, ids=lambda r: f"Z={r[0]:.0f}")
def test_published_table_geometric_rows(row):
    z_m, t_k, p_pa, rho, a_mps = row
    _check_row(z_m, t_k, p_pa, rho, a_mps, f"Z={z_m:.0f} m")


@pytest.mark.parametrize("row", TABLE_ROWS_GEOPOTENTIAL, ids=lambda r: f"H={r[0]:.0f}")
def test_published_table_geopotential_rows(row):
    h_geop_m, t_k, p_pa, rho, a_mps = row
    z_m = geometric_from_geopotential(h_geop_m)
    _check_row(z_m, t_k, p_pa, rho, a_mps, f"H={h_geop_m:.0f} m (Z={z_m:.3f} m)")


@pytest.mark.parametrize("row", TABLE_ROWS_5KM, ids=lambda r: f"Z={r[0]:.0f}")
def test_published_table_5km_rows(row):
    z_m, t_k, rho = row
    t_got, _, rho_got, _ = us76(z_m)
    np.testing.assert_allclose(
        t_got,
        t_k,
        rtol=0.0,
        atol=ATOL_T_K,
        err_msg=f"T at Z={z_m:.0f} m: expected {t_k!r} (USSA1976), got {t_got!r}",
    )
    np.testing.assert_allclose(
        rho_got,
        rho,
        rtol=RTOL_5SF,
        atol=0.0,
        err_msg=f"rho at Z={z_m:.0f} m: expected {rho!r} (USSA1976), got {rho_got!r}",
    )


def test_sea_level_values():
    t, p, rho, a = us76(0.0)
    assert t == 288.15, f"T0: expected 288.15 K exactly, got {t!r}"
    assert p == 101_325.0, f"P0: expected 101325 Pa exactly, got {p!r}"
    # 1.225 is the standard's rounding of P0 M0 / (R* T0) = 1.2249992 kg/m^3.
    np.testing.assert_allclose(
        rho, 1.225, rtol=1e-6, err_msg=f"rho0: expected 1.225 kg/m3, got {rho!r}"
    )
    # 340.29 m/s as commonly quoted (half a unit of its last digit); 340.294 in Table II.
    np.testing.assert_allclose(
        a, 340.29, rtol=0.0, atol=5e-3, err_msg=f"a0: expected 340.29 m/s, got {a!r}"
    )
    np.testing.assert_allclose(
        a, 340.294, rtol=0.0, atol=5e-4, err_msg=f"a0: expected 340.294 m/s, got {a!r}"
    )


@pytest.mark.parametrize(
    ("z_b", "lapses"),
    list(zip(LAYER_BASES_Z_M, LAPSE_BELOW_ABOVE, strict=True)),
    ids=[f"H={hb:.0f}" for hb in LAYER_BASES_H_M],
)
def test_continuity_across_layer_boundaries(z_b, lapses):
    eps = 1e-6  # m; values move by ~1e-10 relative over 2*eps
    below, above = us76(z_b - eps), us76(z_b + eps)
    for name, lo, hi in zip(("T", "P", "rho", "a"), below, above, strict=True):
        np.testing.assert_allclose(
            hi,
            lo,
            rtol=1e-8,
            err_msg=f"{name} jumps at Z={z_b:.3f} m: expected {lo!r} (below), got {hi!r} (above)",
        )
    fast_lo, fast_hi = us76_density_sound(z_b - eps), us76_density_sound(z_b + eps)
    for name, i in (("rho", 0), ("a", 2)):
        np.testing.assert_allclose(
            fast_hi[i],
            fast_lo[i],
            rtol=1e-8,
            err_msg=(
                f"{name} (fast path) jumps at Z={z_b:.3f} m: "
                f"expected {fast_lo[i]!r} (below), got {fast_hi[i]!r} (above)"
            ),
        )
    # The layer on each side is the right one: sign(da/dh) = sign(L).
    for side, res, lapse in (("below", fast_lo, lapses[0]), ("above", fast_hi, lapses[1])):
        assert np.sign(res[3]) == np.sign(lapse), (
            f"da_dh {side} Z={z_b:.3f} m: expected sign of L={lapse}, got {res[3]!r}"
        )


def _fd_altitudes() -> list[float]:
    grid = np.linspace(-450.0, 85_950.0, 347)
    far = [z for z in grid if min(abs(z - zb) for zb in LAYER_BASES_Z_M) > 50.0]
    return [float(z) for z in far]


@pytest.mark.parametrize("z_m", _fd_altitudes())
def test_derivatives_match_central_differences(z_m):
    step = 1.0  # m; truncation ~ (step/scale height)^2 ~ 1e-8, round-off ~ 1e-12
    rho, drho, a, da = us76_density_sound(z_m)
    _, _, rho_p, a_p = us76(z_m + step)
    _, _, rho_m, a_m = us76(z_m - step)
    drho_fd = (rho_p - rho_m) / (2.0 * step)
    da_fd = (a_p - a_m) / (2.0 * step)
    np.testing.assert_allclose(
        drho,
        drho_fd,
        rtol=1e-6,
        atol=0.0,
        err_msg=f"drho_dh at Z={z_m:.1f} m: expected {drho_fd!r} (FD), got {drho!r}",
    )
    np.testing.assert_allclose(
        da,
        da_fd,
        rtol=1e-6,
        atol=1e-11,
        err_msg=f"da_dh at Z={z_m:.1f} m: expected {da_fd!r} (FD), got {da!r}",
    )
    assert drho < 0.0, f"drho_dh at Z={z_m:.1f} m: expected negative, got {drho!r}"


@pytest.mark.parametrize("z_m", [-500.0, 0.0, 7_777.7, 11_019.0, 33_333.0, 60_000.0, 86_000.0])
def test_fast_path_agrees_with_us76(z_m):
    _, _, rho_ref, a_ref = us76(z_m)
    rho, _, a, _ = us76_density_sound(z_m)
    np.testing.assert_allclose(
        rho,
        rho_ref,
        rtol=1e-13,
        err_msg=f"rho at Z={z_m} m: expected {rho_ref!r} (us76), got {rho!r}",
    )
    np.testing.assert_allclose(
        a, a_ref, rtol=1e-13, err_msg=f"a at Z={z_m} m: expected {a_ref!r} (us76), got {a!r}"
    )


def test_fast_path_agrees_on_dense_grid():
    for z_m in np.linspace(-500.0, 86_000.0, 2001):
        _, _, rho_ref, a_ref = us76(float(z_m))
        rho, _, a, _ = us76_density_sound(float(z_m))
        np.testing.assert_allclose(
            [rho, a],
            [rho_ref, a_ref],
            rtol=1e-13,
            err_msg=f"(rho, a) at Z={z_m} m: expected {(rho_ref, a_ref)!r}, got {(rho, a)!r}",
        )


def test_range_edges_are_accepted():
    for z_m in (-500.0, 86_000.0):
        assert all(math.isfinite(v) for v in us76(z_m)), f"us76({z_m}) not finite"
        assert all(math.isfinite(v) for v in us76_density_sound(z_m)), f"fast({z_m}) not finite"


@pytest.mark.parametrize("func", [us76, us76_density_sound], ids=["us76", "us76_density_sound"])
@pytest.mark.parametrize(
    "z_m", [-500.5, -1_000.0, 86_000.5, 100_000.0, math.inf, -math.inf, math.nan]
)
def test_out_of_range_raises(func, z_m):
    with pytest.raises(AtmosphereRangeError, match=re.escape(repr(z_m))):
        func(z_m)


def test_range_error_is_value_error():
    assert issubclass(AtmosphereRangeError, ValueError)
    with pytest.raises(ValueError, match=r"86001\.0 m"):
        us76(86_001.0)


def test_gravity_constants_and_sea_level():
    assert EARTH_RADIUS_M == 6_371_000.0
    assert G0_MPS2 == 9.80665
    g, dg = gravity(0.0)
    assert g == G0_MPS2, f"g(0): expected {G0_MPS2!r}, got {g!r}"
    np.testing.assert_allclose(
        dg,
        -2.0 * G0_MPS2 / EARTH_RADIUS_M,
        rtol=1e-15,
        err_msg=f"dg_dh(0): expected {-2.0 * G0_MPS2 / EARTH_RADIUS_M!r}, got {dg!r}",
    )


@pytest.mark.parametrize("h_m", [1.0e5, 1.0e6, 2.0e6, 5.0e6, EARTH_RADIUS_M])
def test_gravity_inverse_square(h_m):
    g, _ = gravity(h_m)
    expected = G0_MPS2 * (6_371.0e3 / (6_371.0e3 + h_m)) ** 2
    np.testing.assert_allclose(
        g, expected, rtol=1e-14, err_msg=f"g({h_m:g} m): expected {expected!r}, got {g!r}"
    )
    # Ratio between two altitudes depends only on the radii.
    g1, _ = gravity(1.0e6)
    ratio_expected = ((EARTH_RADIUS_M + 1.0e6) / (EARTH_RADIUS_M + h_m)) ** 2
    np.testing.assert_allclose(
        g / g1,
        ratio_expected,
        rtol=1e-14,
        err_msg=f"g({h_m:g})/g(1e6): expected {ratio_expected!r}, got {g / g1!r}",
    )


def test_gravity_one_earth_radius_up_is_quarter():
    g, _ = gravity(EARTH_RADIUS_M)
    np.testing.assert_allclose(
        g, G0_MPS2 / 4.0, rtol=1e-15, err_msg=f"g(R): expected {G0_MPS2 / 4!r}, got {g!r}"
    )


@pytest.mark.parametrize("h_m", [-500.0, 0.0, 3.0e4, 8.6e4, 1.0e6, 3.0e7])
def test_gravity_derivative_matches_central_difference(h_m):
    step = 10.0
    _, dg = gravity(h_m)
    dg_fd = (gravity(h_m + step)[0] - gravity(h_m - step)[0]) / (2.0 * step)
    np.testing.assert_allclose(
        dg, dg_fd, rtol=1e-7, err_msg=f"dg_dh({h_m:g} m): expected {dg_fd!r} (FD), got {dg!r}"
    )
