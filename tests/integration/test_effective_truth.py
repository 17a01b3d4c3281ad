"""The effective deviations (harness.sim.effective_truth, docs/method/effective_truth.md).

On the point-mass plant they are the scenario's deviations exactly. On JSBSim with the GHAME3
polar and no mismatch they are the scenario's deviations, moved by exactly what the rotational
dynamics make the aircraft fly differently from the model (the alpha, the lagged throttle); on
GHAME6 they are the deck's lift read at the flown alpha, Mach and elevator over the polar's.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest

from aircraft.build_ghame import AERO_DECK
from guidance.dynamics import force_terms
from guidance.tables import parse_deck
from harness.config.scenario import scenario_from_dict
from harness.run.single import prepare
from harness.sim.closed_loop import run_method
from harness.sim.effective_truth import EFFECTIVE_COLUMNS, effective_deviations, sample_frames

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
PAPER = SCENARIOS / "paper_comparison.toml"
BETA = np.array([0.1, -0.05, -0.1, 0.1])  # [deviations] of paper_comparison and jsbsim_nominal


@pytest.fixture(scope="module")
def paper():
    return prepare(PAPER)


def _jsbsim_ghame3(scenario):
    data = copy.deepcopy(scenario.to_dict())
    data["plant"].update({"type": "jsbsim", "aero_deck": "ghame3"})
    return scenario_from_dict(data, PAPER)


def test_sample_frames_are_chunk_midpoints():
    assert sample_frames(100) == (5, 15, 25, 35, 45, 55, 65, 75, 85, 95)
    assert sample_frames(3) == (0, 1, 2)
    assert sample_frames(1) == (0,)


def test_the_models_own_forces_give_back_its_beta(ghame):
    beta = np.array([0.07, -0.12, 0.2, -0.3])
    u = np.array([math.radians(4.0), 0.9])
    h, v = np.array([20e3, 20.4e3, 21e3]), np.array([1500.0, 1510.0, 1525.0])
    rho, t, lift, drag = [], [], [], []
    for hj, vj in zip(h, v, strict=True):
        ft = force_terms(ghame, hj, vj, u[0], u[1], beta)
        rho.append(ft.q_pa / (0.5 * vj * vj))
        t.append(ft.thrust_n)
        lift.append(ft.lift_n)
        drag.append(ft.drag_n)
    got = effective_deviations(ghame, u, h, v, *map(np.array, (rho, t, lift, drag)))
    np.testing.assert_allclose(got, beta, rtol=0, atol=1e-12, err_msg="expected the model's beta")
    # throttle 0: the model's thrust is zero whatever d_CT is, so no d_CT reproduces a thrust
    u0 = np.array([u[0], 0.0])
    got0 = effective_deviations(ghame, u0, h, v, *map(np.array, (rho, [1.0] * 3, lift, drag)))
    assert math.isnan(got0[1]) and np.all(np.isfinite(got0[[0, 2, 3]])), got0


def test_point_mass_effective_deviations_are_the_scenarios(paper):
    scenario, model, ref = paper
    r = run_method("proposed", scenario, model, ref, np.random.default_rng(scenario.seed))
    assert r.status == "ok", r.reason
    hist = r.to_pandas()
    eff = hist[list(EFFECTIVE_COLUMNS)].to_numpy()
    assert eff.shape == (250, 4)
    assert np.array_equal(eff, np.tile(BETA, (250, 1))), "expected the scenario's deviations"
    entry = r.summary(scenario.bounds)
    assert entry["beta_truth"] == "effective"
    want = np.array(r.beta_hat[-1]) - BETA
    got = np.array([entry["beta_error"][k] for k in ("drho", "dct", "dcl", "dcd")])
    assert np.array_equal(got, want), f"expected final estimate - scenario, got {got}"


@pytest.fixture(scope="module")
def ghame3_run(paper):
    scenario, model, ref = paper
    s = _jsbsim_ghame3(scenario)
    r = run_method("proposed", s, model, ref, np.random.default_rng(s.seed))
    assert r.status == "ok", r.reason
    return s, r


def _cl3(model, alpha_deg, mach):
    c = model.coefficients(mach, alpha_deg, 1.0)
    return c[8] + c[6] * alpha_deg


@pytest.mark.jsbsim
def test_ghame3_without_mismatch_is_the_scenario_moved_by_the_alpha_flown(paper, ghame3_run):
    """The GHAME3 polar has no elevator lift and no rate terms, and the wind axes' lift is the
    stability axes' at any sideslip: the lift differs from the model's only by the alpha the
    autopilot flies (q-weighted over the step, where C_L* is linear in alpha at one Mach).
    Tolerance of that explanation: the Mach and alpha covariance within a step, cla_M R_M
    sigma_alpha / C_L* (R_M the Mach range of the step, sigma_alpha the alpha spread), plus 2e-5
    for the Mach of the two atmospheres. The density: JSBSim's USSA1976 against the harness's
    differs by <= 3.9e-6 relative at 11-25 km (docs/method/jsbsim-plant.md, *Atmosphere*)."""
    _, model, _ = paper
    _, r = ghame3_run
    h = r.to_pandas()
    np.testing.assert_allclose(
        h.drho_eff, BETA[0], rtol=0, atol=3.9e-6 * (1 + BETA[0]), err_msg="density factor"
    )
    mach = h.mach_flown.to_numpy()
    r_m = np.abs(np.gradient(mach)) * 2.0  # Mach range over a step, from its neighbours
    for k, row in h.iterrows():
        m, a_cmd, a_flown = row.mach_flown, row.alpha_deg, row.alpha_flown_deg
        cl_cmd = _cl3(model, a_cmd, m)
        want = (1 + BETA[2]) * _cl3(model, a_flown, m) / cl_cmd - 1
        cla_m = model.coefficients(m, a_flown, 1.0)[7]
        tol = (1 + BETA[2]) * abs(cla_m) * r_m[k] * row.alpha_flown_std_deg / abs(cl_cmd) + 2e-5
        assert abs(row.dcl_eff - want) <= tol, (
            f"step {k}: expected dcl_eff {want:.6f} +- {tol:.2e} (alpha flown "
            f"{a_flown:.4f} vs {a_cmd:.4f} deg), got {row.dcl_eff:.6f}"
        )
    # Drag: C_D* is quadratic in alpha at one Mach, so its q-weighted mean is C_D* at the mean
    # alpha plus ckk (cla sigma_alpha)^2. Thrust: ca(alpha, M) Isp(phi, M) phi at the flown
    # alpha and the lagged throttle (the engine's 0.1 s lag). What is left is second order in
    # the within-step spreads (alpha <= 0.3 deg, Mach <= 0.06, throttle lag), each <= 1e-2
    # relative: 1e-4 on the drag, 2e-4 on the thrust (ca and Isp both move).
    for k, row in h.iterrows():
        m, a_cmd, a_flown = row.mach_flown, row.alpha_deg, row.alpha_flown_deg
        c_f, c_c = model.coefficients(m, a_flown, 1.0), model.coefficients(m, a_cmd, 1.0)
        cd_f = c_f[0] + c_f[4] * (_cl3(model, a_flown, m) - c_f[2]) ** 2
        cd_f += c_f[4] * (c_f[6] * row.alpha_flown_std_deg) ** 2
        cd_c = c_c[0] + c_c[4] * (_cl3(model, a_cmd, m) - c_c[2]) ** 2
        want_d = (1 + BETA[3]) * cd_f / cd_c - 1
        assert abs(row.dcd_eff - want_d) <= 1e-4, f"step {k}: dcd {row.dcd_eff} vs {want_d}"
        t_f = model.coefficients(m, a_flown, row.throttle_flown)
        t_c = model.coefficients(m, a_cmd, row.throttle)
        ratio = (t_f[10] * t_f[13] * row.throttle_flown) / (t_c[10] * t_c[13] * row.throttle)
        want_t = (1 + BETA[1]) * ratio - 1
        assert abs(row.dct_eff - want_t) <= 2e-4, f"step {k}: dct {row.dct_eff} vs {want_t}"
    entry = r.summary(_jsbsim_ghame3(paper[0]).bounds)
    assert entry["beta_truth"] == "effective"
    got = np.array([entry["beta_error"][k] for k in ("drho", "dct", "dcl", "dcd")])
    np.testing.assert_allclose(got, np.array(r.beta_hat[-1]) - r.beta_eff[-1], rtol=0, atol=0)
    assert "beta_nees_mean" in entry and np.isfinite(entry["beta_nees_mean"])


@pytest.mark.jsbsim
def test_ghame6_effective_lift_is_the_decks_at_the_flown_alpha_mach_elevator():
    """1 + dcl_eff = (1 + dcl) C_L6(alpha, M, de) / C_L3*(alpha_cmd, M), read from the GHAME6
    deck at the step's q-weighted alpha, Mach and elevator. Tolerance: 2e-4 (Mach covariance,
    atmosphere) plus 0.02 per degree of the step's alpha spread (the deck's cla and clde vary
    with alpha by up to 1e-3/deg per degree within a 3-deg cell, and the elevator swings with
    alpha in a transient: their products' covariance over the step)."""
    s, model, ref = prepare(SCENARIOS / "jsbsim_nominal.toml")
    r = run_method("proposed", s, model, ref, np.random.default_rng(s.seed))
    assert r.status == "ok", r.reason
    deck = parse_deck(AERO_DECK.read_text())
    h = r.to_pandas()
    for k, row in h.iterrows():
        a, m, de = row.alpha_flown_deg, row.mach_flown, row.elevator_flown_deg
        cl6 = (
            deck["cl0_vs_alpha_mach"](a, m)
            + deck["cla_vs_alpha_mach"](a, m) * a
            + deck["clde_vs_alpha_mach"](a, m) * de
        )
        want = (1 + BETA[2]) * cl6 / _cl3(model, row.alpha_deg, m) - 1
        tol = 2e-4 + 0.02 * row.alpha_flown_std_deg
        assert abs(row.dcl_eff - want) <= tol, (
            f"step {k}: expected dcl_eff {want:.5f} +- {tol:.1e} from the deck, got "
            f"{row.dcl_eff:.5f}"
        )
    assert h.dcl_eff.median() < -0.4, "GHAME6 lifts ~40 % less than the polar at these alphas"
    entry = r.summary(s.bounds)
    assert entry["beta_truth"] == "effective" and entry["beta_error"] is not None
    np.testing.assert_allclose(
        entry["beta_error"]["dcl"], r.beta_hat[-1][2] - h.dcl_eff.iloc[-1], rtol=0, atol=1e-15
    )
