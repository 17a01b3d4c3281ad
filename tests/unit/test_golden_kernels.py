"""The force kernels of the compiled core: their golden bits, and their own Python source.

Two oracles, each bit for bit (the closed loop carries a last-bit change to the end of the
flight), on the fixed inputs of :mod:`tests.fixtures.golden` (random points and the places where
a search strategy could pick another segment: every breakpoint, its neighbouring floats, the
table ends with and beyond their slack, the US76 layer boundaries, the range limits, NaN):

- the same source run as plain Python (``NUMBA_DISABLE_JIT=1``, CPython floats and libm), which
  needs no stored number: it fails when the compiler changes the arithmetic (fast-math,
  reassociation, contraction into FMA) or a kernel's borrowed arrays misbehave;
- ``tests/fixtures/golden.json``, which fails when the arithmetic itself changes. A deliberate
  change regenerates it (``python -m tests.fixtures.golden --write``) with an entry in
  ``tests/fixtures/GOLDEN_CHANGELOG.md``.

The kernels' physics is checked against independent numbers elsewhere: US76 against its
published table (test_atmosphere.py), the Jacobians against central differences
(test_dynamics.py), the tables against the decks (test_tables.py).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from guidance.core import dynamics, tables
from guidance.core.errors import OK
from tests.fixtures import golden


@pytest.fixture(scope="module")
def compiled(ghame) -> dict[str, np.ndarray]:
    return golden.kernel_outputs(ghame.arrays)


def test_kernel_outputs_are_the_golden_bits(compiled):
    want = golden.load()["kernels"]
    assert set(compiled) == set(want), f"kernels {sorted(want)} expected, got {sorted(compiled)}"
    for name, values in compiled.items():
        got = golden.kernel_digest(values)
        assert got["n"] == want[name]["n"], f"{name}: {want[name]['n']} outputs, got {got['n']}"
        assert got == want[name], (
            f"{name}: the SHA-256 of its {got['n']} outputs' bits differs from golden.json; "
            f"first values {want[name]['first']} expected, got {got['first']} (regenerate "
            "only for a deliberate change, with a GOLDEN_CHANGELOG.md entry)"
        )


def test_compiled_kernels_are_their_python_source_to_the_bit(compiled):
    code = (
        "import json; from tests.fixtures import golden; "
        "out = golden.kernel_outputs(golden.load_model().arrays); "
        "print(json.dumps({k: golden.bits(v).tolist() for k, v in out.items()}))"
    )
    env = dict(os.environ, NUMBA_DISABLE_JIT="1", PYTHONPATH=str(golden.ROOT))
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=golden.ROOT
    )
    assert run.returncode == 0, f"the pure-Python kernels failed: {run.stderr[-2000:]}"
    python = json.loads(run.stdout)
    assert set(python) == set(compiled)
    for name, values in compiled.items():
        want = np.array(python[name], dtype=np.int64)
        got = golden.bits(values)
        bad = np.flatnonzero(got != want)
        assert bad.size == 0, (
            f"{name}: {bad.size} of {got.size} outputs differ from the pure-Python run, first at "
            f"{bad[0]}: {want[bad[0] : bad[0] + 1].view(float)} expected, got {values[bad[0]]}"
        )


def test_the_fixed_inputs_reach_every_status_and_both_sides_of_the_envelope(ghame):
    """The golden inputs exercise the failures as well as the flights (else bits prove little)."""
    tab = ghame.arrays
    statuses = {tables.coefficients(tab, *map(float, c))[0] for c in golden.coefficient_points(tab)}
    assert len(statuses) == 4, f"OK and all three table statuses expected: {statuses}"
    rates = set()
    n_ok = 0
    outs = [np.empty(4), np.empty((4, 4)), np.empty((4, 2)), np.empty((4, 4))]
    for x, u, b in golden.flight_conditions(tab, 7, 2000):
        rates.add(dynamics.rate(tab, *map(float, x), *map(float, u), *map(float, b))[0])
    for x, u, b in golden.flight_conditions(tab, 11, 2000):
        n_ok += dynamics.derivative_jacobians(tab, x, u, b, *outs)[0] == OK
    assert OK in rates and len(rates) >= 3, f"OK and failures should be reached: {rates}"
    assert 500 < n_ok < 2000, f"both flying and failing conditions should be drawn: {n_ok} OK"
    h = golden.altitudes()
    assert np.isnan(h).any() and np.nanmin(h) < -500.0 and np.nanmax(h) > 86_000.0, "US76 range"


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
    # the rate on the owner's own table, from scalars: no view anywhere
    want = dynamics.rate(ghame.arrays.copy(), *map(float, x[0]), *map(float, u), *map(float, b))
    assert st == OK and want[0] == OK
    np.testing.assert_array_equal(out[1], want[2], err_msg="f written through the view")
    np.testing.assert_array_equal(out[0], np.zeros(4), err_msg="the row beside it untouched")
    del big
    np.testing.assert_array_equal(out[1], want[2], err_msg="f still readable")
