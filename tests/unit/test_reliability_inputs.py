"""The inputs of a reliability study: the lognormal dispersion and the truncation to a key's range.

Checked against scipy.stats (another library) and closed forms, not against the code itself.
"""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from harness.config.dispersions import parse_dispersion
from harness.config.scenario import load_scenario
from harness.studies import rare_events
from harness.studies.reliability import input_marginals

ROOT = Path(__file__).resolve().parents[2]
U = np.array([1e-6, 0.01, 0.1, 0.25, 0.5, 0.75, 0.9, 0.99, 1 - 1e-6])


@pytest.mark.parametrize(("mean", "std"), [(1.0, 0.1), (0.05, 0.02), (3.0, 6.0)])
def test_lognormal_keeps_the_mean_and_std_of_the_variable(mean, std):
    d = parse_dispersion("sensors.h_std_m", {"dist": "lognormal", "mean": mean, "std": std})
    ot_dist = rare_events.distribution(d)
    np.testing.assert_allclose(ot_dist.getMean()[0], mean, rtol=1e-12, err_msg="OpenTURNS mean")
    np.testing.assert_allclose(
        ot_dist.getStandardDeviation()[0], std, rtol=1e-12, err_msg="OpenTURNS std"
    )
    # scipy's lognorm of the same log parameters: the moments, and the same quantiles
    mu, s = d.log_parameters()
    sp = stats.lognorm(s, scale=math.exp(mu))
    np.testing.assert_allclose([sp.mean(), sp.std()], [mean, std], rtol=1e-12)
    np.testing.assert_allclose(d.ppf(U), sp.ppf(U), rtol=1e-12, err_msg="campaign ppf vs scipy")
    ot_q = np.array([ot_dist.computeQuantile(float(p))[0] for p in U])
    np.testing.assert_allclose(ot_q, sp.ppf(U), rtol=1e-9, err_msg="OpenTURNS vs scipy quantiles")
    lo, hi = d.ends()
    np.testing.assert_allclose([lo, hi], sp.ppf([stats.norm.cdf(-3), stats.norm.cdf(3)]))


@pytest.mark.parametrize(
    "table",
    [
        {"dist": "normal", "mean": 0.1, "std": 0.2},
        {"dist": "truncnorm", "mean": 0.1, "std": 0.2, "low": -0.2, "high": 0.3},
        {"dist": "uniform", "low": -0.1, "high": 0.3},
    ],
)
def test_the_other_distributions_map_to_the_same_law_in_both_libraries(table):
    d = parse_dispersion("deviations.drho", table)
    ot_q = np.array([rare_events.distribution(d).computeQuantile(float(p))[0] for p in U])
    np.testing.assert_allclose(ot_q, d.ppf(U), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize(("mean", "std"), [(0.0, 1.0), (-1.0, 0.5)])
def test_lognormal_needs_a_positive_mean(mean, std):
    with pytest.raises(ValueError, match="lognormal's mean must be > 0"):
        parse_dispersion("sensors.h_std_m", {"dist": "lognormal", "mean": mean, "std": std})


def _scenario(tmp_path: Path, dispersions: str) -> Path:
    ref = ROOT / "scenarios" / "paper_reference.csv"
    path = tmp_path / "s.toml"
    path.write_text(
        f'name = "s"\n[reference]\nfile = "{ref}"\n[campaign.dispersions]\n'
        + textwrap.dedent(dispersions)
    )
    return path


def test_a_normal_is_truncated_to_the_keys_range_and_the_mass_cut_is_exact(tmp_path):
    # sensors.h_std_m accepts >= 0: a normal of mean 1, std 1 loses Phi(-1) below 0.
    # deviations.drho accepts [-0.9, 1]: a normal of mean 0.5, std 0.25 loses 1 - Phi(2) above
    # and Phi(-5.6) below.
    path = _scenario(
        tmp_path,
        """
        sensors.h_std_m = { dist = "normal", mean = 1.0, std = 1.0 }
        deviations.drho = { dist = "normal", mean = 0.5, std = 0.25 }
        deviations.dcd = { dist = "lognormal", mean = 0.2, std = 0.05 }
        """,
    )
    marginals, inputs = input_marginals(load_scenario(path))
    h, rho, cd = inputs
    np.testing.assert_allclose(h["truncated_mass"], stats.norm.cdf(-1.0), rtol=1e-10)
    assert h["truncated_to"] == [0.0, None], h["truncated_to"]
    np.testing.assert_allclose(
        rho["truncated_mass"], stats.norm.sf(2.0) + stats.norm.cdf(-5.6), rtol=1e-10
    )
    assert rho["truncated_to"] == [-0.9, 1.0], rho["truncated_to"]
    # the truncated law is the conditional normal: scipy's truncnorm on [0, inf)
    want = stats.truncnorm(-1.0, np.inf, loc=1.0, scale=1.0)
    got = np.array([marginals[0].computeQuantile(float(p))[0] for p in U[1:-1]])
    np.testing.assert_allclose(got, want.ppf(U[1:-1]), rtol=1e-8)
    # a lognormal of mean 0.2, std 0.05 above 1 (the key's top): mass from scipy
    mu = math.log(0.2) - 0.5 * math.log1p(0.0625)
    sp = stats.lognorm(math.sqrt(math.log1p(0.0625)), scale=math.exp(mu))
    np.testing.assert_allclose(cd["truncated_mass"], sp.sf(1.0), rtol=1e-6)
    assert cd["truncated_to"] == [None, 1.0]
    # every draw of the truncated laws lies inside the keys' ranges
    for m, (lo, hi) in zip(marginals, ((0.0, math.inf), (-0.9, 1.0), (-0.9, 1.0)), strict=True):
        x = np.asarray(m.getSample(2000)).ravel()
        assert x.min() >= lo and x.max() <= hi, (x.min(), x.max())


def test_a_narrow_normal_is_not_truncated(tmp_path):
    path = _scenario(tmp_path, 'deviations.drho = { dist = "normal", mean = 0.0, std = 0.08 }\n')
    _, (rho,) = input_marginals(load_scenario(path))
    # P(|Z| > 0.9 / 0.08 = 11.25): 2e-29, below double precision next to 1: no truncation
    # is needed at the top of the CDF, but the low side is computed exactly
    assert rho["truncated_mass"] < 1e-20, rho


def _row(**robustness: float) -> dict:
    reqs = {k: {"robustness": v, "severity": "fail"} for k, v in robustness.items()}
    least = min(robustness, key=robustness.get)
    return {
        "status": "ok",
        "robustness": robustness[least],
        "binding": least,
        "requirements": reqs,
    }


def test_the_limit_state_is_the_least_robustness_over_the_asked_requirements():
    from harness.studies.reliability import LimitState

    row = _row(dh_m=0.9, q_max_kpa=-0.05, ekf_drho_clip=-0.5)
    assert LimitState()(row)[:2] == (-0.5, "ekf_drho_clip"), "default: the row's robustness"
    assert LimitState(("dh_m",))(row)[:2] == (0.9, "dh_m")
    value, binding, reason = LimitState(("dh_m", "q_max_kpa"))(row)
    assert (value, binding) == (-0.05, "q_max_kpa") and "q_max_kpa" in reason
    failed = {"status": "failed", "reason": "PlantError: diverged", "requirements": {}}
    assert LimitState(("dh_m",))(failed) == (-1000.0, "failed", "PlantError: diverged")
    missing = LimitState(("dv_mps",))(row)
    assert missing[0] == -1000.0 and "dv_mps" in missing[2], missing


def test_requirement_ids_default_to_the_fail_severity_set(tmp_path):
    from harness.studies.engine import StudyError
    from harness.studies.reliability import requirement_ids

    scen = load_scenario(
        _scenario(tmp_path, 'deviations.drho = { dist = "normal", mean = 0, std = 0.1 }\n')
    )
    ids, restricted = requirement_ids(scen, None)
    assert not restricted and ids[:4] == ["dh_m", "dv_mps", "dgamma_deg", "q_max_kpa"], ids
    assert "ekf_drho_clip" not in ids, "warn-severity requirements are not in the default set"
    assert requirement_ids(scen, ["ekf_drho_clip"]) == (["ekf_drho_clip"], True)
    with pytest.raises(StudyError, match="did you mean 'q_max_kpa'"):
        requirement_ids(scen, ["q_max_kp"])


def test_falsify_manifest_keys_give_back_their_values():
    from harness.studies.engine import Evaluation
    from harness.studies.reliability import _values_of_key

    values = {"deviations.drho": 0.1 + 1e-17, "deviations.dcd": -0.0731234567891234}
    key = Evaluation.of(values, 12345, "proposed").key
    assert _values_of_key(key) == ("proposed", values), key
