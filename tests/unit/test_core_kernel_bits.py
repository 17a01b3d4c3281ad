"""The force kernels of the compiled core give the numbers of their frozen previous version, bit
for bit.

``tests/fixtures/core_kernels_v1.py`` is a verbatim copy of the kernels before their cost was
cut (table rows indexed in place of slices, borrowed arrays). Every returned value, status and
bad value must be the same float to the last bit (the closed loop carries a last-bit change to
the end of the flight), on random inputs and on the places where a search strategy could pick
another segment: every breakpoint, its neighbouring floats, the table ends with and beyond
their slack, the US76 layer boundaries, the range limits, NaN.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import tests.fixtures.core_kernels_v1 as v1
from guidance.core import atmosphere, dynamics, tables
from guidance.core.errors import OK


def _bits(values) -> np.ndarray:
    """The values' IEEE 754 bit patterns (so -0.0 differs from 0.0 and NaN equals NaN)."""
    return np.asarray(values, dtype=float).view(np.int64)


def _flat(result) -> list[float]:
    """A kernel's nested tuple result, flattened to floats."""
    out = []
    for item in result:
        if isinstance(item, tuple):
            out.extend(float(x) for x in item)
        else:
            out.append(float(item))
    return out


def _assert_same(want, got, what: str) -> None:
    np.testing.assert_array_equal(
        _bits(_flat(got)), _bits(_flat(want)), err_msg=f"{what}: want {want}, got {got}"
    )


def _edges(bp: np.ndarray, slack: float) -> np.ndarray:
    """Every breakpoint and its neighbouring floats, the ends with and beyond their slack."""
    pts = [bp, np.nextafter(bp, -np.inf), np.nextafter(bp, np.inf), 0.5 * (bp[1:] + bp[:-1])]
    lo, hi = bp[0], bp[-1]
    ends = [lo - 0.5 * slack, lo - slack, lo - 2.0 * slack, hi + 0.5 * slack, hi + slack]
    ends += [hi + 2.0 * slack, np.nan, -np.inf, np.inf]
    return np.concatenate(pts + [np.array(ends)])


def _table_points(tab: np.ndarray, row: int, n: int, rng, n_random: int) -> np.ndarray:
    bp = tab[row, :n].copy()
    slack = tables.END_SLACK * max(1.0, abs(bp[0]), abs(bp[-1]))
    span = bp[-1] - bp[0]
    rand = rng.uniform(bp[0] - 0.05 * span, bp[-1] + 0.05 * span, n_random)
    return np.concatenate([_edges(bp, slack), rand])


def _altitudes(rng, n_random: int) -> np.ndarray:
    """Random altitudes over the US76 range and every layer boundary in geometric altitude."""
    h_geop = np.array(atmosphere.HB)
    h_bounds = atmosphere.R0_M * h_geop / (atmosphere.R0_M - h_geop)
    limits = np.array([atmosphere.H_MIN_M, atmosphere.H_MAX_M])
    pts = np.concatenate([h_bounds, limits])
    pts = np.concatenate([pts, np.nextafter(pts, -np.inf), np.nextafter(pts, np.inf)])
    return np.concatenate([pts, [np.nan, -1e4, 1e5], rng.uniform(-500.0, 86_000.0, n_random)])


def test_us76_density_sound_and_gravity_are_the_old_numbers_to_the_bit():
    rng = np.random.default_rng(76)
    for h in _altitudes(rng, 3000):
        h = float(h)
        _assert_same(v1.us76(h), atmosphere.us76(h), f"us76({h!r})")
        _assert_same(v1.density_sound(h), atmosphere.density_sound(h), f"density_sound({h!r})")
        _assert_same(v1.gravity(h), atmosphere.gravity(h), f"gravity({h!r})")


def test_coefficients_are_the_old_numbers_to_the_bit_at_breakpoints_ends_and_inside(ghame):
    """Each variable over its edges with the others random inside, then all three random."""
    tab = ghame.arrays
    rng = np.random.default_rng(3)
    n_m, n_a, n_t = (int(v) for v in tab[0, :3])
    mach = _table_points(tab, 1, n_m, rng, 400)
    alpha = _table_points(tab, 7, n_a, rng, 400)
    throttle = _table_points(tab, 8 + n_a, n_t, rng, 400)
    inside = (tab[1, 0], tab[1, n_m - 1]), (tab[7, 0], tab[7, n_a - 1])
    inside += ((tab[8 + n_a, 0], tab[8 + n_a, n_t - 1]),)
    cases = []
    for k, values in enumerate((mach, alpha, throttle)):
        for x in values:
            c = [rng.uniform(*inside[0]), rng.uniform(*inside[1]), rng.uniform(*inside[2])]
            c[k] = x
            cases.append(c)
    cases += [[rng.choice(mach), rng.choice(alpha), rng.choice(throttle)] for _ in range(3000)]
    statuses = set()
    for m, a, t in cases:
        want = v1.coefficients(tab, float(m), float(a), float(t))
        _assert_same(want, tables.coefficients(tab, float(m), float(a), float(t)), f"{m, a, t}")
        statuses.add(want[0])
    assert len(statuses) == 4, f"the cases should reach OK and all three table statuses: {statuses}"


def _flight_conditions(tab, rng, n: int):
    """States, controls and deviations over and beyond the GHAME envelope, with table edges."""
    n_a = int(tab[0, 1])
    alpha_deg = np.concatenate([tab[7, :n_a], rng.uniform(-4.0, 22.0, n)])
    throttle = np.concatenate([tab[8 + n_a, : int(tab[0, 2])], rng.uniform(-0.1, 2.1, n)])
    for k in range(n):
        x = np.array(
            [
                rng.uniform(-600.0, 86_500.0) if k % 5 == 0 else rng.uniform(15e3, 40e3),
                rng.uniform(100.0, 8000.0) if k % 7 == 0 else rng.uniform(1200.0, 2600.0),
                math.radians(rng.uniform(-5.0, 5.0)),
                rng.uniform(90_000.0, 140_000.0),
            ]
        )
        u = np.array([math.radians(alpha_deg[k % alpha_deg.size]), throttle[k % throttle.size]])
        yield x, u, rng.uniform(-0.3, 0.3, 4)


@pytest.mark.parametrize("partials", [False, True], ids=["values", "partials"])
def test_force_terms_and_rate_are_the_old_numbers_to_the_bit(ghame, partials):
    tab = ghame.arrays
    rng = np.random.default_rng(7 + partials)
    statuses = set()
    for x, u, b in _flight_conditions(tab, rng, 2000):
        args = (float(x[0]), float(x[1]), float(u[0]), float(u[1])) + tuple(map(float, b))
        want = v1.force_terms(tab, *args, partials)
        _assert_same(want, dynamics.force_terms(tab, *args, partials), f"force_terms{args}")
        statuses.add(want[0])
        rate_args = (float(x[0]), float(x[1]), float(x[2]), float(x[3]), float(u[0]))
        rate_args += (float(u[1]),) + tuple(map(float, b))
        want = v1.rate(tab, *rate_args)
        _assert_same(want, dynamics.rate(tab, *rate_args), f"rate{rate_args}")
    assert OK in statuses and len(statuses) >= 3, f"OK and failures should be reached: {statuses}"


def test_derivative_and_measurement_jacobians_are_the_old_numbers_to_the_bit(ghame):
    tab = ghame.arrays
    rng = np.random.default_rng(11)
    n_ok = 0
    for x, u, b in _flight_conditions(tab, rng, 2000):
        want_out = [np.full(4, 7.0), np.full((4, 4), 7.0), np.full((4, 2), 7.0)]
        want_out.append(np.full((4, 4), 7.0))
        got_out = [a.copy() for a in want_out]
        want = v1.derivative_jacobians(tab, x, u, b, *want_out)
        got = dynamics.derivative_jacobians(tab, x, u, b, *got_out)
        _assert_same(want, got, f"derivative_jacobians status at {x}, {u}, {b}")
        for name, w, g in zip(("f", "f_x", "f_u", "f_beta"), want_out, got_out, strict=True):
            np.testing.assert_array_equal(_bits(g), _bits(w), err_msg=f"{name} at {x}, {u}, {b}")
        n_ok += want[0] == OK
        for jacobian in (False, True):
            y_want, h_want = np.full(7, 7.0), np.full((7, 8), 7.0)
            y_got, h_got = y_want.copy(), h_want.copy()
            want = v1.measurement_jacobian(tab, x, u, b, jacobian, y_want, h_want)
            got = dynamics.measurement_jacobian(tab, x, u, b, jacobian, y_got, h_got)
            _assert_same(want, got, f"measurement_jacobian status at {x}, {u}, {b}")
            np.testing.assert_array_equal(_bits(y_got), _bits(y_want), err_msg=f"y at {x}, {u}")
            np.testing.assert_array_equal(_bits(h_got), _bits(h_want), err_msg=f"H at {x}, {u}")
    assert 500 < n_ok < 2000, f"both flying and failing conditions should be drawn: {n_ok} OK"


def test_kernels_on_array_views_leave_the_arrays_and_their_owners_intact(ghame):
    """Borrowed arrays (no reference count) on views and temporaries: the caller's arrays are
    written where they should be, read where they should be, and stay alive afterwards."""
    big = np.zeros((3, ghame.arrays.shape[0], ghame.arrays.shape[1]))
    big[1] = ghame.arrays
    x = np.array([[25_000.0, 1800.0, 0.01, 120_000.0]] * 2)
    u, b = np.array([math.radians(4.0), 0.8]), np.array([0.05, -0.02, 0.03, 0.01])
    out = np.zeros((2, 4))
    f_x, f_u, f_b = np.zeros((4, 4)), np.zeros((4, 2)), np.zeros((4, 4))
    st, _ = dynamics.derivative_jacobians(big[1], x[1], u, b, out[1], f_x, f_u, f_b)
    want = v1.rate(ghame.arrays, *map(float, x[0]), *map(float, u), *map(float, b))
    assert st == OK and want[0] == OK
    np.testing.assert_array_equal(out[1], want[2], err_msg="f written through the view")
    np.testing.assert_array_equal(out[0], np.zeros(4), err_msg="the row beside it untouched")
    del big
    np.testing.assert_array_equal(out[1], want[2], err_msg="f still readable")
