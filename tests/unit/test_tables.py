"""CADAC deck parsing and the linear / bilinear table lookups of guidance.tables."""

import math
from pathlib import Path

import numpy as np
import pytest

from guidance.errors import EnvelopeError, TableRangeError
from guidance.tables import Table1D, Table2D, parse_deck

DECKS = Path(__file__).resolve().parents[2] / "aircraft" / "decks"
MACH = (0.4, 0.6, 0.8, 0.9, 0.95, 1.05, 1.2, 1.5, 2.0, 3.0, 6.0, 12.0, 24.0)


@pytest.fixture(scope="module")
def aero():
    return parse_deck((DECKS / "ghame3_aero_deck.asc").read_text())


@pytest.fixture(scope="module")
def prop():
    return parse_deck((DECKS / "ghame3_prop_deck.asc").read_text())


# ---------------------------------------------------------------- parsing the real decks


def test_aero_deck_has_five_13_point_mach_tables(aero):
    assert set(aero) == {"cd0_vs_mach", "cl0_vs_mach", "ckk_vs_mach", "cla_vs_mach", "cla0_vs_mach"}
    for name, t in aero.items():
        assert isinstance(t, Table1D), f"{name}: expected Table1D, got {type(t).__name__}"
        np.testing.assert_array_equal(t.x, MACH, err_msg=f"{name}: Mach breakpoints")
        assert len(t.y) == 13


@pytest.mark.parametrize(
    "name,mach,value",
    [  # read off ghame3_aero_deck.asc by eye
        ("cd0_vs_mach", 0.4, 0.0340),
        ("cd0_vs_mach", 24.0, 0.0209),
        ("cl0_vs_mach", 1.2, 0.0038),
        ("ckk_vs_mach", 6.0, 1.2739),
        ("cla_vs_mach", 1.05, 0.0362),
        ("cla0_vs_mach", 1.05, -0.0313),
        ("cla0_vs_mach", 24.0, -0.0200),
    ],
)
def test_aero_deck_values(aero, name, mach, value):
    np.testing.assert_allclose(
        aero[name](mach), value, rtol=0, atol=1e-15, err_msg=f"{name}({mach}): expected deck value"
    )


def test_prop_deck_shapes_and_breakpoints(prop):
    assert set(prop) == {"ca_vs_alpha_mach", "spi_vs_throttle_mach"}
    ca, spi = prop["ca_vs_alpha_mach"], prop["spi_vs_throttle_mach"]
    for t in (ca, spi):
        assert isinstance(t, Table2D)
        assert (len(t.x1), len(t.x2)) == (9, 13)
        assert len(t.z) == 9 and all(len(row) == 13 for row in t.z)
        np.testing.assert_array_equal(t.x2, MACH, err_msg=f"{t.name}: Mach breakpoints")
    np.testing.assert_array_equal(ca.x1, np.arange(-3.0, 22.0, 3.0), err_msg="alpha_deg rows")
    np.testing.assert_array_equal(spi.x1, np.arange(0.0, 2.01, 0.25), err_msg="throttle rows")


@pytest.mark.parametrize(
    "name,x1,x2,value",
    [  # read off ghame3_prop_deck.asc by eye: (row variable, Mach) -> value
        ("ca_vs_alpha_mach", -3.0, 0.4, 1.09449),
        ("ca_vs_alpha_mach", 9.0, 3.0, 0.86194),
        ("ca_vs_alpha_mach", 21.0, 24.0, 7.47609),
        ("spi_vs_throttle_mach", 0.0, 12.0, 0.0),
        ("spi_vs_throttle_mach", 0.25, 0.4, 1693.15),
        ("spi_vs_throttle_mach", 1.0, 6.0, 2318.1499),
        ("spi_vs_throttle_mach", 2.0, 24.0, 848.4),
    ],
)
def test_prop_deck_values(prop, name, x1, x2, value):
    np.testing.assert_allclose(
        prop[name](x1, x2), value, rtol=1e-15, atol=0, err_msg=f"{name}({x1}, {x2}): deck value"
    )


def test_comments_and_header_spacing_are_handled():
    text = """TITLE test // a title
        1DIM  t1 // comment after name
        NX1 3
        0   1.0   // first
        1   3.0
        2.5 -2e-1
        2DIM t2
        NX1 2 NX2 3
        0  10  1 2 3
        1  20  4 5 6
           30
    """
    tabs = parse_deck(text)
    np.testing.assert_array_equal(tabs["t1"].x, (0.0, 1.0, 2.5))
    np.testing.assert_array_equal(tabs["t1"].y, (1.0, 3.0, -0.2))
    np.testing.assert_array_equal(tabs["t2"].x1, (0.0, 1.0))
    np.testing.assert_array_equal(tabs["t2"].x2, (10.0, 20.0, 30.0))
    np.testing.assert_array_equal(tabs["t2"].z, ((1, 2, 3), (4, 5, 6)))


# ---------------------------------------------------------------- 1-D interpolation


def test_1d_exact_at_breakpoints_and_linear_between(aero):
    for name, t in aero.items():
        for xb, yb in zip(t.x, t.y, strict=True):
            np.testing.assert_allclose(t(xb), yb, rtol=0, atol=1e-15, err_msg=f"{name}({xb})")
        for i in range(len(t.x) - 1):
            xm = 0.5 * (t.x[i] + t.x[i + 1])
            np.testing.assert_allclose(
                t(xm),
                0.5 * (t.y[i] + t.y[i + 1]),
                rtol=1e-13,
                atol=1e-16,
                err_msg=f"{name}: midpoint of segment {i} expected mean of ends",
            )
            # linear: a quarter of the way is (3 y_i + y_i+1) / 4, slope is the chord
            xq = t.x[i] + 0.25 * (t.x[i + 1] - t.x[i])
            y, slope = t.value_slope(xq)
            np.testing.assert_allclose(
                y,
                0.75 * t.y[i] + 0.25 * t.y[i + 1],
                rtol=1e-13,
                atol=1e-16,
                err_msg=f"{name}: quarter point",
            )
            chord = (t.y[i + 1] - t.y[i]) / (t.x[i + 1] - t.x[i])
            np.testing.assert_allclose(
                slope, chord, rtol=1e-13, atol=1e-16, err_msg=f"{name}: slope in segment {i}"
            )


def test_1d_slope_matches_central_difference_inside_segment(aero):
    t = aero["ckk_vs_mach"]
    for x in (0.5, 1.1, 4.2, 17.0):
        eps = 1e-6
        fd = (t(x + eps) - t(x - eps)) / (2 * eps)
        np.testing.assert_allclose(
            t.value_slope(x)[1], fd, rtol=1e-7, err_msg=f"ckk slope at Mach {x}: analytic vs FD"
        )


# ---------------------------------------------------------------- 2-D interpolation


def _plane_table(a=0.7, b=-1.3, c=2.9):
    x1 = (-3.0, 0.0, 1.5, 6.0, 21.0)
    x2 = (0.4, 0.9, 2.0, 7.5)
    z = tuple(tuple(a + b * p + c * q for q in x2) for p in x1)
    return Table2D("plane", x1, x2, z, variables=("alpha_deg", "Mach")), (a, b, c)


def test_bilinear_reproduces_a_plane_exactly():
    t, (a, b, c) = _plane_table()
    rng = np.random.default_rng(7)
    for p, q in zip(rng.uniform(-3, 21, 50), rng.uniform(0.4, 7.5, 50), strict=True):
        z, dz1, dz2 = t.value_gradient(p, q)
        np.testing.assert_allclose(
            z, a + b * p + c * q, rtol=1e-13, atol=1e-12, err_msg=f"plane at ({p}, {q})"
        )
        np.testing.assert_allclose(
            (dz1, dz2), (b, c), rtol=1e-12, err_msg=f"plane gradient at ({p}, {q})"
        )
        assert t(p, q) == z


def test_2d_exact_at_nodes_and_cell_centre_is_mean_of_corners(prop):
    t = prop["ca_vs_alpha_mach"]
    for i, p in enumerate(t.x1):
        for j, q in enumerate(t.x2):
            np.testing.assert_allclose(t(p, q), t.z[i][j], rtol=1e-15, err_msg=f"node {i},{j}")
    for i in range(len(t.x1) - 1):
        for j in range(len(t.x2) - 1):
            pc, qc = 0.5 * (t.x1[i] + t.x1[i + 1]), 0.5 * (t.x2[j] + t.x2[j + 1])
            mean = 0.25 * (t.z[i][j] + t.z[i + 1][j] + t.z[i][j + 1] + t.z[i + 1][j + 1])
            np.testing.assert_allclose(
                t(pc, qc), mean, rtol=1e-13, err_msg=f"cell {i},{j}: centre expected corner mean"
            )


@pytest.mark.parametrize(
    "name,p,q",
    [
        ("ca_vs_alpha_mach", 4.3, 5.1),
        ("ca_vs_alpha_mach", -1.2, 0.7),
        ("spi_vs_throttle_mach", 1.1, 5.1),
        ("spi_vs_throttle_mach", 0.6, 13.0),
    ],
)
def test_2d_gradient_matches_central_differences_inside_a_cell(prop, name, p, q):
    t = prop[name]
    z, dz1, dz2 = t.value_gradient(p, q)
    e1, e2 = 1e-6, 1e-6
    fd1 = (t(p + e1, q) - t(p - e1, q)) / (2 * e1)
    fd2 = (t(p, q + e2) - t(p, q - e2)) / (2 * e2)
    # bilinear is linear along each axis inside a cell: FD is exact up to round-off
    np.testing.assert_allclose(
        (dz1, dz2),
        (fd1, fd2),
        rtol=1e-6,
        atol=1e-9,
        err_msg=f"{name} gradient at ({p}, {q}): analytic vs FD",
    )


# ---------------------------------------------------------------- range checks


def test_out_of_range_raises_naming_table_and_variable(ghame):
    assert issubclass(TableRangeError, EnvelopeError) and issubclass(EnvelopeError, ValueError)
    with pytest.raises(TableRangeError, match=r"table cd0_vs_mach: Mach = 0\.39 outside"):
        ghame.cd0(0.39)
    with pytest.raises(TableRangeError, match=r"table cla_vs_mach: Mach = 24\.5 outside"):
        ghame.cla.value_slope(24.5)
    with pytest.raises(TableRangeError, match=r"table ca_vs_alpha_mach: alpha_deg = -3\.1"):
        ghame.ca(-3.1, 5.0)
    with pytest.raises(TableRangeError, match=r"table ca_vs_alpha_mach: alpha_deg = 21\.1"):
        ghame.ca.value_gradient(21.1, 5.0)
    with pytest.raises(TableRangeError, match=r"table ca_vs_alpha_mach: Mach = 25"):
        ghame.ca(3.0, 25.0)
    with pytest.raises(TableRangeError, match=r"table spi_vs_throttle_mach: throttle = -0\.01"):
        ghame.spi(-0.01, 5.0)
    with pytest.raises(TableRangeError, match=r"table spi_vs_throttle_mach: throttle = 2\.01"):
        ghame.spi(2.01, 5.0)
    with pytest.raises(TableRangeError, match=r"table spi_vs_throttle_mach: Mach = 0\.3"):
        ghame.spi(1.0, 0.3)


def test_nan_is_out_of_range(ghame):
    with pytest.raises(TableRangeError, match=r"cd0_vs_mach: Mach = nan"):
        ghame.cd0(math.nan)
    with pytest.raises(TableRangeError, match=r"ca_vs_alpha_mach: alpha_deg = nan"):
        ghame.ca(math.nan, 5.0)
    with pytest.raises(TableRangeError, match=r"ca_vs_alpha_mach: Mach = nan"):
        ghame.ca(3.0, math.nan)


def test_end_slack_accepts_round_off_at_the_ends(ghame):
    # alpha = -3 deg and 21 deg through radians and back, and ends nudged by 1e-12 relative
    for alpha_deg in (-3.0, 21.0):
        a = math.degrees(math.radians(alpha_deg))
        for p in (a, alpha_deg * (1 + 1e-12), alpha_deg * (1 - 1e-12)):
            np.testing.assert_allclose(
                ghame.ca(p, 5.0),
                ghame.ca(alpha_deg, 5.0),
                rtol=1e-10,
                err_msg=f"ca at alpha {p!r}: end value expected",
            )
    for mach in (0.4 * (1 - 1e-12), 24.0 * (1 + 1e-12)):
        end = 0.4 if mach < 1 else 24.0
        np.testing.assert_allclose(
            ghame.cd0(mach),
            ghame.cd0(end),
            rtol=1e-10,
            err_msg=f"cd0 at Mach {mach!r}: end value expected",
        )
        np.testing.assert_allclose(
            ghame.spi(2.0 * (1 + 1e-12), mach),
            ghame.spi(2.0, end),
            rtol=1e-10,
            err_msg="spi at the throttle/Mach corner",
        )
    # but a real excursion (1e-6 relative, far above round-off) is reported
    with pytest.raises(TableRangeError, match="cd0_vs_mach"):
        ghame.cd0(24.0 * (1 + 1e-6))


def test_constructor_validation():
    with pytest.raises(ValueError, match="increase strictly"):
        Table1D("bad", (0.0, 0.0), (1.0, 2.0))
    with pytest.raises(ValueError, match="need >= 2 breakpoints"):
        Table1D("bad", (0.0,), (1.0,))
    with pytest.raises(ValueError, match="values must be 2x2"):
        Table2D("bad", (0.0, 1.0), (0.0, 1.0), ((1.0, 2.0),))
