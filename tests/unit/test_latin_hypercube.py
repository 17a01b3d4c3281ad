"""The campaign's Latin hypercube: scipy's numbers, without importing scipy.stats."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import qmc

from harness.config.dispersions import latin_hypercube
from tests.fixtures.imports import imported_by


@pytest.mark.parametrize("seed", [0, 1, 2023, 2**63 + 5])
@pytest.mark.parametrize(("n", "d"), [(1, 1), (2, 4), (40, 4), (301, 7), (2000, 15)])
def test_the_points_are_scipys_bit_for_bit(seed, n, d):
    expected = qmc.LatinHypercube(d, rng=np.random.default_rng(seed)).random(n)
    got = latin_hypercube(n, d, np.random.default_rng(seed))
    assert np.array_equal(got, expected)


def test_it_leaves_the_parent_generator_where_scipy_leaves_it():
    # the case seeds and any later draw of the same generator see the same stream
    a, b = np.random.default_rng(7), np.random.default_rng(7)
    qmc.LatinHypercube(3, rng=a).random(25)
    latin_hypercube(25, 3, b)
    assert a.random(5).tolist() == b.random(5).tolist()


def test_each_column_has_one_point_in_each_stratum():
    n = 997
    u = latin_hypercube(n, 5, np.random.default_rng(3))
    assert ((u >= 0) & (u < 1)).all()
    for column in u.T:
        assert sorted(np.floor(column * n).astype(int)) == list(range(n))


def test_drawing_a_uniform_campaign_imports_no_scipy():
    code = (
        "from harness.config.scenario import load_scenario\n"
        "from harness.run.campaign import build_cases\n"
        "build_cases(load_scenario('scenarios/paper_montecarlo.toml'))\n"
    )
    assert imported_by(code) == []
