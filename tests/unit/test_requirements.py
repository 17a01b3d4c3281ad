"""Requirements engine (harness/results/requirements.py): parsing, RTAMT, the default set.

Robustness values are checked against numbers computed here by hand from the synthetic
histories, RTAMT against the numpy default evaluator, and the default set against
``harness.results.contract.robustness`` on real point-mass runs.
"""

from __future__ import annotations

import numpy as np
import pytest

from harness.errors import ResultsError, ScenarioError
from harness.results import requirements as R

BOUNDS = {
    "dh_m": 500.0,
    "dv_mps": 50.0,
    "dgamma_deg": 0.5,
    "q_max_kpa": 150.0,
    "alpha_min_deg": -5.0,
    "alpha_max_deg": 15.0,
    "throttle_min": 0.0,
    "throttle_max": 1.0,
    "alpha_rate_max_dps": 2.0,
}
PM = R.plant_signals("point_mass")
SRC = "scenarios/x.toml"


def _history(period: float = 1.0, n: int = 300, seed: int = 0) -> dict[str, np.ndarray]:
    """A synthetic signal history: n guidance steps and the final instant (n + 1 samples)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n + 1) * period
    h_ref = 30000.0 - 20.0 * t
    h = h_ref + 80.0 * np.exp(-(((t - 110.0) / 15.0) ** 2)) + rng.normal(0.0, 2.0, t.size)
    alpha = 5.0 + 2.0 * np.sin(t / 40.0)
    alpha[10] = 13.0  # a path excursion before the window of the windowed requirement
    alpha_prev = np.concatenate(([5.0], alpha[:-1]))
    return {
        "t_s": t,
        "h_m": h,
        "h_ref_m": h_ref,
        "v_mps": 2000.0 + rng.normal(0.0, 1.0, t.size),
        "v_ref_mps": np.full(t.size, 2000.0),
        "gamma_deg": rng.normal(0.0, 0.01, t.size),
        "gamma_ref_deg": np.zeros(t.size),
        "alpha_deg": alpha,
        "alpha_cmd_deg": alpha.copy(),
        "alpha_prev_deg": alpha_prev,
        "throttle": np.full(t.size, 0.5),
        "throttle_cmd": np.full(t.size, 0.5),
        "q_kpa": np.full(t.size, 100.0),
        "q_step_max_kpa": 100.0 + 10.0 * np.sin(t / 30.0),
        "step_flown": np.r_[np.ones(n), 0.0],
        **{f"{d}_est": np.zeros(t.size) for d in R.BETA_NAMES},
        **{f"{d}_std": np.full(t.size, 0.01) for d in R.BETA_NAMES},
    }


def _signals(hist: dict, beta_limit: float = 0.5) -> dict[str, np.ndarray]:
    return R.requirement_signals(hist, beta_limit=beta_limit, bounds=BOUNDS)


def _one(table_entry: dict, signals=PM) -> R.Requirement:
    (req,) = R.parse_requirements({"r": table_entry}, source=SRC, signals=signals)
    return req


# --------------------------------------------------------------------------------------------
# Bad requirements: one line naming the file, [requirements.<id>] and the key
# --------------------------------------------------------------------------------------------


def test_syntax_error_names_file_requirement_key_and_column():
    with pytest.raises(
        ScenarioError,
        match=r"^scenarios/x\.toml: \[requirements\.r\] formula: not STL at column 23: "
        r"missing '\)' at '<EOF>'$",
    ):
        _one({"formula": "always[0:10] (h_m <= 3"})


def test_unknown_signal_says_did_you_mean():
    with pytest.raises(
        ScenarioError,
        match=r"\[requirements\.r\] formula: unknown signal 'h_rf_m' at column 9; "
        r"did you mean 'h_ref_m'\?",
    ):
        _one({"formula": "abs(h_m-h_rf_m) <= 50"})


def test_jsbsim_signal_on_the_point_mass_says_so():
    with pytest.raises(
        ScenarioError,
        match=r"\[requirements\.r\] formula: signal 'elevator_deg' is produced by the jsbsim "
        r"plant only",
    ):
        _one({"formula": "always (abs(elevator_deg) <= 19)"})
    # on the JSBSim plant it parses
    assert _one({"formula": "always (abs(elevator_deg) <= 19)"}, R.plant_signals("jsbsim"))


@pytest.mark.parametrize("scale", [0, -1.5, float("nan"), "fifty", True])
def test_scale_not_a_positive_number(scale):
    with pytest.raises(
        ScenarioError, match=r"^scenarios/x\.toml: \[requirements\.r\] scale: expected a number > 0"
    ):
        _one({"formula": "h_m >= 0", "scale": scale})


def test_unknown_severity():
    with pytest.raises(
        ScenarioError,
        match=r"\[requirements\.r\] severity: expected one of fail, warn, got 'error'",
    ):
        _one({"formula": "h_m >= 0", "severity": "error"})


def test_unknown_key_says_did_you_mean():
    with pytest.raises(
        ScenarioError, match=r"\[requirements\.r\] scael: unknown key \(did you mean 'scale'\?\)"
    ):
        _one({"formula": "h_m >= 0", "scael": 2})


def test_missing_formula_and_bad_final():
    with pytest.raises(ScenarioError, match=r"\[requirements\.r\] formula: missing"):
        _one({"scale": 2})
    with pytest.raises(ScenarioError, match=r"\[requirements\.r\] final: expected true or false"):
        _one({"formula": "h_m >= 0", "final": "yes"})


def test_a_good_table_parses_in_order_with_defaults():
    reqs = R.parse_requirements(
        {
            "b": {"formula": "always (q_kpa <= 150)", "scale": 150},
            "a": {"formula": "abs(dh_m) <= 50", "final": True, "severity": "warn", "doc": "x"},
        },
        source=SRC,
        signals=PM,
    )
    assert [r.id for r in reqs] == ["b", "a"]
    assert reqs[0] == R.Requirement("b", "always (q_kpa <= 150)", 150.0, "fail", "", False, True)
    assert (reqs[1].final, reqs[1].severity, reqs[1].scale) == (True, "warn", 1.0)


# --------------------------------------------------------------------------------------------
# Robustness by hand
# --------------------------------------------------------------------------------------------


def test_recovery_requirement_by_hand():
    hist = _history()
    sig = _signals(hist)
    req = _one({"formula": "always[100:230] (abs(h_m - h_ref_m) <= 50)", "scale": 50})
    (res,) = R.evaluate([req], sig, t_s=hist["t_s"])
    t, e = hist["t_s"], np.abs(hist["h_m"] - hist["h_ref_m"])
    window = (t >= 100) & (t <= 230)
    k = np.flatnonzero(window)[np.argmax(e[window])]
    expected = (50.0 - e[k]) / 50.0
    np.testing.assert_allclose(res.robustness, expected, rtol=0, atol=1e-12)
    assert expected < 0 and not res.satisfied, f"the 80 m bump breaks it: {expected}"
    assert res.worst_t_s == t[k], f"worst_t_s: expected {t[k]}, got {res.worst_t_s}"


def test_recovery_within_20_s_after_t100_by_hand():
    """'Back within 50 m within 20 s after t = 100 s, and stays': half-second samples."""
    hist = _history(period=0.5, n=600)
    sig = _signals(hist)
    formula = "eventually[100:120] (always (abs(dh_m) <= 50))"
    (res,) = R.evaluate([_one({"formula": formula, "scale": 50})], sig, t_s=hist["t_s"])
    t, e = hist["t_s"], np.abs(hist["h_m"] - hist["h_ref_m"])
    margin = 50.0 - e
    stays = np.array([margin[i:].min() for i in range(t.size)])  # always from each sample on
    starts = (t >= 100) & (t <= 120)
    expected = stays[starts].max() / 50.0
    np.testing.assert_allclose(res.robustness, expected, rtol=0, atol=1e-12)
    # the bump (80 m at t = 110, width 15 s) is not back within 50 m until about t = 120
    assert (expected >= 0) == res.satisfied


def test_windowed_path_requirement_ignores_the_excursion_before_the_window():
    hist = _history()
    sig = _signals(hist)
    req = _one({"formula": "always[30:300] (alpha_deg <= 12)", "scale": 12})
    (res,) = R.evaluate([req], sig, t_s=hist["t_s"])
    t, a = hist["t_s"], hist["alpha_deg"]
    k = 30 + int(np.argmax(a[30:]))
    np.testing.assert_allclose(res.robustness, (12.0 - a[k]) / 12.0, rtol=0, atol=1e-12)
    assert res.satisfied and res.worst_t_s == t[k]
    (whole,) = R.evaluate([_one({"formula": "always (alpha_deg <= 12)"})], sig, t_s=t)
    assert whole.robustness == pytest.approx(-1.0) and whole.worst_t_s == 10.0


def test_terminal_requirement_is_evaluated_at_the_last_sample():
    hist = _history()
    sig = _signals(hist)
    (res,) = R.evaluate(
        [_one({"formula": "abs(dv_mps) <= 5", "final": True, "scale": 5})], sig, t_s=hist["t_s"]
    )
    dv = hist["v_mps"][-1] - hist["v_ref_mps"][-1]
    np.testing.assert_allclose(res.robustness, (5.0 - abs(dv)) / 5.0, rtol=0, atol=1e-12)
    assert res.worst_t_s == hist["t_s"][-1]


def test_health_requirement_clip_fraction():
    """dcl at the clip for 30 of 300 steps (10 %): the default health check reads -1, warn."""
    hist = _history()
    hist["dcl_est"][50:80] = -0.5
    hist["dcl_est"][-1] = -0.5  # the final instant holds the last step's value: no step
    sig = _signals(hist)
    assert sig["dcl_at_clip"].sum() == 31 and sig["dcl_clip_fraction"][-1] == 30 / 300
    reqs = R.default_requirements(BOUNDS, plant="point_mass")
    res = {r.id: r for r in R.evaluate(reqs, sig, t_s=hist["t_s"])}
    clip = res["ekf_dcl_clip"]
    np.testing.assert_allclose(clip.robustness, (0.05 - 0.1) / 0.05, rtol=0, atol=1e-12)
    assert (clip.severity, clip.satisfied) == ("warn", False)
    assert res["ekf_dct_clip"].robustness == 1.0 and res["ekf_dct_clip"].satisfied
    # a warn-severity violation never sets the run's robustness
    assert R.aggregate(list(res.values()))[1] != "ekf_dcl_clip"
    # switched off, it is not judged
    off = R.default_requirements(BOUNDS, plant="point_mass", disabled=["ekf_dcl_clip"])
    assert "ekf_dcl_clip" not in {r.id for r in R.evaluate(off, sig, t_s=hist["t_s"])}


def test_derived_signals_by_hand():
    hist = _history()
    hist["alpha_cmd_deg"][40] = 15.0 + 1e-4  # above alpha_max by more than 1e-6 rad
    hist["alpha_cmd_deg"][41] = 15.0 + 1e-5  # by less: not a violation
    hist["throttle_cmd"][[7, 8]] = 1.1
    sig = _signals(hist)
    np.testing.assert_array_equal(sig["dh_m"], hist["h_m"] - hist["h_ref_m"])
    np.testing.assert_array_equal(np.flatnonzero(sig["alpha_cmd_out"]), [40])
    assert sig["throttle_cmd_violations"][-1] == 2
    rate = (hist["alpha_cmd_deg"] - hist["alpha_prev_deg"]) / 1.0
    np.testing.assert_allclose(sig["alpha_cmd_rate_degps"][:-1], rate[:-1], rtol=0, atol=1e-12)
    # 13 deg at t = 10 s from about 5.2: a rate of about 8 deg/s > 2 deg/s, and back at 11 s
    assert set(np.flatnonzero(sig["alpha_cmd_rate_out"])) >= {10, 11}


def test_nees_band_against_scipy():
    chi2 = pytest.importorskip("scipy.stats").chi2
    for k, rtol in ((1, 1e-9), (10, 1e-9), (25, 1e-9), (26, 3e-3), (250, 3e-3)):
        lo, hi = R.nees_band(k)
        want = [chi2.ppf(0.025, 4 * k) / k, chi2.ppf(0.975, 4 * k) / k]
        np.testing.assert_allclose([lo, hi], want, rtol=rtol, err_msg=f"K = {k}")
    # the one-step band the runner writes beside beta_nees_mean
    from harness.sim.closed_loop import NEES_BAND_95

    np.testing.assert_allclose(R.nees_band(1), NEES_BAND_95, rtol=1e-4)
    lo, hi = R.nees_band(np.array([1.0, 30.0]))
    assert lo.shape == (2,) and lo[0] == pytest.approx(chi2.ppf(0.025, 4))


def test_non_uniform_samples_are_refused():
    hist = _history()
    t = hist["t_s"].copy()
    t[5] += 0.3
    with pytest.raises(ResultsError, match="uniform"):
        R.evaluate([_one({"formula": "h_m >= 0"})], _signals(hist), t_s=t)


def test_a_requirement_on_signals_the_law_does_not_log_is_left_out():
    hist = {k: v for k, v in _history().items() if not k.endswith(("_est", "_std"))}
    reqs = R.default_requirements(BOUNDS, plant="point_mass")
    ids = [r.id for r in R.evaluate(reqs, _signals(hist), t_s=hist["t_s"])]
    assert ids == list(
        ("dh_m", "dv_mps", "dgamma_deg", "q_max_kpa")
        + ("commanded.alpha", "commanded.throttle", "commanded.alpha_rate")
    )


# --------------------------------------------------------------------------------------------
# The default set
# --------------------------------------------------------------------------------------------


def test_default_set_is_table1_templated_on_the_bounds():
    reqs = R.default_requirements(BOUNDS, plant="point_mass")
    by_id = {r.id: r for r in reqs}
    assert [r.id for r in reqs if r.severity == "fail"] == [
        "dh_m",
        "dv_mps",
        "dgamma_deg",
        "q_max_kpa",
        "commanded.alpha",
        "commanded.throttle",
        "commanded.alpha_rate",
    ]
    assert by_id["dh_m"].formula == "abs(dh_m) <= 500.0" and by_id["dh_m"].final
    assert by_id["q_max_kpa"].scale == 150.0 and not by_id["q_max_kpa"].final
    assert not by_id["ekf_nees"].enabled and "elevator_stop" not in by_id
    js = {r.id: r for r in R.default_requirements({**BOUNDS, "dh_m": 0.1}, plant="jsbsim")}
    assert js["elevator_stop"].severity == "warn" and "ekf_nees" not in js
    assert js["dh_m"].formula == "abs(dh_m) <= 0.1" and js["dh_m"].scale == 0.1


def _assert_same(fast, slow, what):
    assert [r.id for r in fast] == [r.id for r in slow], what
    for f, s in zip(fast, slow, strict=True):
        np.testing.assert_allclose(
            f.robustness, s.robustness, rtol=0, atol=1e-12, err_msg=f"{what}: {f.id}"
        )
        assert (f.satisfied, f.worst_t_s, f.severity) == (s.satisfied, s.worst_t_s, s.severity), (
            f"{what}: {f.id}: numpy {f} vs RTAMT {s}"
        )


def test_rtamt_and_the_numpy_default_set_agree_on_synthetic_histories():
    hist = _history()
    hist["alpha_cmd_deg"][40] = 16.0
    hist["throttle_cmd"][[7, 8]] = 1.1
    hist["dcl_est"][50:80] = -0.5
    hist["q_step_max_kpa"][120] = 170.0
    hist["beta_nees"] = np.random.default_rng(1).chisquare(4, hist["t_s"].size)
    sig = _signals(hist)
    reqs = R.default_requirements(BOUNDS, plant="point_mass", disabled=())
    reqs = tuple(R.Requirement(**{**r.__dict__, "enabled": True}) for r in reqs)  # NEES too
    fast = R.evaluate_default(reqs, sig, t_s=hist["t_s"], bounds=BOUNDS)
    slow = R.evaluate(reqs, sig, t_s=hist["t_s"])
    _assert_same(fast, slow, "synthetic")
    by_id = {r.id: r for r in fast}
    assert by_id["commanded.throttle"].robustness == -2.0
    assert by_id["q_max_kpa"].worst_t_s == 120.0
    assert by_id["commanded.alpha"].robustness == -1.0
    # alpha rate: into and out of the 13 deg at t = 10 s, into the 16 deg at t = 40 s
    assert by_id["commanded.alpha_rate"].robustness == -3.0
    assert R.aggregate(fast) == R.aggregate(slow) == (-3.0, "commanded.alpha_rate")


def test_a_requirement_for_another_plant_is_left_out():
    hist = _history()
    sig = _signals(hist)
    req = _one({"formula": "always (h_m >= 0)", "plant": "jsbsim"})
    assert R.evaluate([req], sig, t_s=hist["t_s"], plant="point_mass") == []
    (r,) = R.evaluate([req], sig, t_s=hist["t_s"], plant="jsbsim")
    np.testing.assert_allclose(r.robustness, hist["h_m"].min(), rtol=0, atol=1e-9)
    assert R.evaluate_default([req], sig, t_s=hist["t_s"], bounds=BOUNDS, plant="point_mass") == []


def test_a_changed_default_goes_to_rtamt():
    hist = _history()
    sig = _signals(hist)
    reqs = R.default_requirements(BOUNDS, plant="point_mass")
    changed = [R.Requirement("dh_m", "abs(dh_m) <= 100", 100.0, final=True)]
    (r,) = R.evaluate_default(changed, sig, t_s=hist["t_s"], bounds=BOUNDS)
    dh = hist["h_m"][-1] - hist["h_ref_m"][-1]
    np.testing.assert_allclose(r.robustness, (100 - abs(dh)) / 100, rtol=0, atol=1e-12)
    assert reqs[0].formula != changed[0].formula


def test_constants_match_their_owners():
    from guidance.ghame_constants import SURFACE_LIMIT_DEG
    from harness.results.contract import FAILED_ROBUSTNESS, ROBUSTNESS_FLOOR
    from harness.sim.closed_loop import VIOLATION_TOL

    assert R.VIOLATION_TOL_RAD == VIOLATION_TOL
    assert R.SURFACE_LIMIT_DEG == SURFACE_LIMIT_DEG
    assert (R.ROBUSTNESS_FLOOR, R.FAILED_ROBUSTNESS) == (ROBUSTNESS_FLOOR, FAILED_ROBUSTNESS)
    jsbsim_plant = pytest.importorskip("harness.sim.plants.jsbsim_plant")
    assert R.STOP_TOL_DEG == jsbsim_plant._STOP_TOL_DEG


# --------------------------------------------------------------------------------------------
# Identity with harness.results.contract.robustness on real point-mass runs
# --------------------------------------------------------------------------------------------


@pytest.fixture(scope="module", params=["paper_comparison", "paper_dense_air"])
def flown(request):
    """A shipped scenario flown by proposed, open_loop, tmpsp_classic and mpsp (point mass)."""
    from harness.config.scenario import bounds_dict
    from harness.run.single import prepare
    from harness.sim.closed_loop import run_method
    from tests.fixtures.scenarios import REPO_ROOT

    scenario, model, ref = prepare(REPO_ROOT / "scenarios" / f"{request.param}.toml")
    runs = [
        run_method(m, scenario, model, ref, np.random.default_rng(7))
        for m in ("proposed", "open_loop", "tmpsp_classic", "mpsp")
    ]
    return scenario, bounds_dict(scenario.bounds), runs


def test_default_set_is_identical_to_summary_robustness_on_real_runs(flown):
    from harness.results.contract import judge, robustness

    scenario, bounds, runs = flown
    reqs = R.default_requirements(bounds, plant="point_mass")
    seen = set()
    for res in runs:
        row = res.summary(scenario.bounds)
        hist = res.signal_history()
        assert hist["t_s"].size == len(res.t_s) + 1
        sig = R.requirement_signals(hist, beta_limit=scenario.ekf.beta_limit, bounds=bounds)
        fast = R.evaluate_default(reqs, sig, t_s=hist["t_s"], bounds=bounds)
        slow = R.evaluate(reqs, sig, t_s=hist["t_s"])
        _assert_same(fast, slow, res.method)
        want_r, want_b = robustness(row, bounds)
        for results, how in ((fast, "numpy"), (slow, "RTAMT")):
            got_r, got_b = R.aggregate(results, status=res.status)
            np.testing.assert_allclose(
                got_r, want_r, rtol=0, atol=1e-12, err_msg=f"{res.method} {how}"
            )
            assert got_b == want_b, f"{res.method} {how}: binding {got_b}, summary {want_b}"
            fail_ok = all(r.satisfied for r in results if r.severity == "fail")
            assert fail_ok == judge(row, bounds), f"{res.method} {how}: verdict"
        assert R.aggregate(fast, status=res.status) == (want_r, want_b), "numpy: bit for bit"
        seen.add(want_b)
        # the counts themselves, against the runner's
        final = {r.id: r for r in fast}
        for kind in ("alpha", "throttle", "alpha_rate"):
            n = res.violations["commanded"][kind]
            assert final[f"commanded.{kind}"].robustness == (1.0 if n == 0 else -n)
    assert len(seen) >= 2, f"the runs should bind on different terms, got {seen}"
    assert {r.status for r in runs} == {"ok"}


def test_every_signal_of_a_real_run_is_documented(flown):
    scenario, bounds, runs = flown
    proposed = runs[0]
    sig = R.requirement_signals(
        proposed.signal_history(), beta_limit=scenario.ekf.beta_limit, bounds=bounds
    )
    assert set(sig) <= set(R.SIGNALS), f"undocumented: {sorted(set(sig) - set(R.SIGNALS))}"
    missing = R.plant_signals("point_mass") - set(sig)
    assert missing == set(), f"documented for the point mass but not produced: {missing}"


def test_the_guide_lists_every_signal_and_its_examples_parse():
    import re
    import tomllib

    from tests.fixtures.scenarios import REPO_ROOT

    text = (REPO_ROOT / "docs" / "guide" / "requirements.md").read_text(encoding="utf-8")
    missing = [n for n in R.SIGNALS if f"`{n}`" not in text]
    assert missing == [], f"signals not in docs/guide/requirements.md: {missing}"
    blocks = [b for b in re.findall(r"```toml\n(.*?)```", text, re.S) if "[requirements." in b]
    assert len(blocks) >= 6
    n = 0
    for block in blocks:
        table = tomllib.loads(block)["requirements"]
        n += len(R.parse_requirements(table, source="guide", signals=PM))
    assert n >= 8


def test_a_failed_run_has_no_final_sample_and_aggregates_as_failed():
    """Open loop into the ground (90 % of the lift and density gone): the run fails mid-step."""
    from harness.config.scenario import bounds_dict, scenario_from_dict
    from harness.results.contract import robustness
    from harness.run.single import prepare
    from harness.sim.closed_loop import run_method
    from tests.fixtures.scenarios import REPO_ROOT

    _, model, ref = prepare(REPO_ROOT / "scenarios" / "paper_comparison.toml")
    s = scenario_from_dict(
        {
            "reference": {"file": "paper_reference.csv"},
            "sensors": {"enabled": False},
            "deviations": {"drho": -0.9, "dcl": -0.9},
        },
        REPO_ROOT / "scenarios" / "test_failures.toml",
    )
    res = run_method("open_loop", s, model, ref, np.random.default_rng(0))
    assert res.status == "failed", res.reason
    hist = res.signal_history()
    n = len(res.t_s)
    assert hist["t_s"].size == n and len(res.to_pandas()) == n
    assert np.isnan(hist["q_step_max_kpa"][-1]), "the failed step's q is unknown"
    b = bounds_dict(s.bounds)
    sig = R.requirement_signals(hist, beta_limit=0.5, bounds=b)
    results = R.evaluate_default(R.default_requirements(b, plant="point_mass"), sig,
                                 t_s=hist["t_s"], bounds=b)  # fmt: skip
    row = res.summary(s.bounds)
    assert R.aggregate(results, status=res.status) == robustness(row, b) == (-1000.0, "failed")


def test_one_ulp_over_a_bound_is_a_violation_both_ways():
    hist = _history()
    hist["h_ref_m"][-1] = 0.0
    hist["h_m"][-1] = np.nextafter(500.0, np.inf)
    sig = _signals(hist)
    (req,) = (r for r in R.default_requirements(BOUNDS, plant="point_mass") if r.id == "dh_m")
    (fast,) = R.evaluate_default([req], sig, t_s=hist["t_s"], bounds=BOUNDS)
    (slow,) = R.evaluate([req], sig, t_s=hist["t_s"])
    assert not fast.satisfied and not slow.satisfied
    assert fast.robustness <= 0.0 and slow.robustness <= 0.0
