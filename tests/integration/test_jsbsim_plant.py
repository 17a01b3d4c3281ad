"""The JSBSim plant (harness/sim/plants/jsbsim_plant.py): set-up, trim, sensors, the autopilot's
step response and each item of the mismatch catalogue (the sensor mismatch, flown by both
plants: tests/integration/test_sensor_mismatch.py).

Tolerances come from what is being checked: exact wiring (unit conversions, property algebra)
to 1e-6..1e-9; quantities where JSBSim's USSA1976 or its one-frame lags enter to 1e-4..1e-3.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from guidance.atmosphere import G0_MPS2, us76_density_sound
from guidance.dynamics import measurement
from guidance.units import (
    FT_TO_M,
    FTPS_TO_MPS,
    LBF_TO_N,
    LBSFT_TO_NM,
    SLUGFT2_TO_KGM2,
    SLUGFT3_TO_KGM3,
)
from harness.config.scenario import scenario_from_dict
from harness.errors import PlantError
from harness.run.single import prepare
from harness.sim.plants import make_plant
from harness.sim.plants.jsbsim_plant import EMPTY_MASS_KG

REPO = Path(__file__).resolve().parents[2]
SCENARIO_DIR = REPO / "scenarios"

pytestmark = pytest.mark.jsbsim
TABLE2 = {"drho": 0.1, "dct": -0.05, "dcl": -0.1, "dcd": 0.1}
CONSISTENT = {"aero_deck": "ghame3", "earth": "spherical_fixed", "engine_tau_s": 0.0}


@pytest.fixture(scope="module")
def loaded():
    _, model, ref = prepare(SCENARIO_DIR / "paper_comparison.toml")
    return model, ref


def scenario(plant=None, mismatch=None, deviations=None, sensors=None):
    data = {
        "reference": {"file": "paper_reference.csv"},
        "plant": {"type": "jsbsim", **(plant or {})},
        "mismatch": mismatch or {},
        "deviations": deviations or {},
        "sensors": sensors or {"enabled": False},
    }
    return scenario_from_dict(data, SCENARIO_DIR / "test_jsbsim.toml")


def build(loaded, t_s=0.0, seed=0, **kw):
    model, ref = loaded
    s = scenario(**kw)
    x0, u0 = ref.state_at(t_s), ref.control_at(t_s + 0.5)
    return make_plant(s, model, ref, x0, u0, s.bounds, np.random.default_rng(seed))


# --------------------------------------------------------------------------------------------
# set-up, trim, sensors
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("plant_cfg", [{}, CONSISTENT])
def test_initial_state_is_the_point_mass_start_in_trim(loaded, plant_cfg):
    model, ref = loaded
    p = build(loaded, plant=plant_cfg, deviations=TABLE2)
    x0 = ref.state_at(0.0)
    np.testing.assert_allclose(p.state[:3], x0[:3], rtol=1e-9, atol=1e-9, err_msg="h, V, gamma")
    np.testing.assert_allclose(p.state[3], x0[3], rtol=1e-6, err_msg="mass")
    np.testing.assert_allclose(p._alpha.get_double_value(), p.u[0], atol=1e-9, err_msg="alpha")
    m = p.fdm["moments/m-total-lbsft"]
    assert abs(p.fdm["ghame/aero/cm"]) < 1e-9, f"expected C_m = 0 in trim, got {m} lbf ft"
    assert abs(p.de_trim_deg) < 20.0


def test_measurement_matches_the_point_mass_model_in_the_consistency_configuration(loaded):
    """GHAME3 polar, same deviations: a_x, a_z and q from JSBSim's forces (through every unit
    conversion and sign convention) equal the guidance model's measurement (13)."""
    model, ref = loaded
    p = build(loaded, plant=CONSISTENT, deviations=TABLE2)
    beta = np.array(list(TABLE2.values()))
    want = measurement(model, ref.state_at(0.0), p.u, beta)
    got = p.true_measurement()
    # JSBSim's speed of sound (Mach in the tables) differs from the harness US76 by ~2e-6.
    np.testing.assert_allclose(
        got, want, rtol=1e-5, atol=1e-12, err_msg="[h, V, gamma, m, a_x, a_z, q]"
    )


def test_spherical_earth_is_the_point_mass_gravity(loaded):
    p = build(loaded, plant=CONSISTENT)
    h = p.state[0]
    g = p.fdm["accelerations/gravity-ft_sec2"] * FTPS_TO_MPS
    np.testing.assert_allclose(g, G0_MPS2 * (6371000.0 / (6371000.0 + h)) ** 2, rtol=1e-9)
    assert p.fdm["simulation/gravity-model"] == 0


def test_the_density_flown_is_us76_times_one_plus_drho(loaded):
    """JSBSim's USSA1976 density times the aircraft's factor 1 + drho: the harness's USSA1976
    times 1.1 within the two implementations' 3.9e-6 (11-25 km, docs/method/jsbsim-plant.md,
    *Atmosphere*); the dynamic pressure the aerodynamics use is 0.5 rho V^2 with that density."""
    p = build(loaded, deviations={"drho": 0.1})
    h = p.state[0]
    factor = p.fdm["ghame/atmosphere/density-factor"]
    rho = p.fdm["atmosphere/rho-slugs_ft3"] * SLUGFT3_TO_KGM3 * factor
    np.testing.assert_allclose(factor, 1.1, rtol=1e-15, err_msg="density factor")
    np.testing.assert_allclose(rho, us76_density_sound(h)[0] * 1.1, rtol=4e-6, err_msg="rho")
    v = p.fdm["velocities/vt-fps"] * FTPS_TO_MPS
    np.testing.assert_allclose(p.dynamic_pressure_pa(), 0.5 * rho * v * v, rtol=1e-12)


def test_bad_aircraft_layout_and_mass_are_plant_errors(loaded, tmp_path):
    bad = tmp_path / "ghame.xml"
    bad.write_text("<fdm_config/>")
    with pytest.raises(PlantError, match=r"\[plant\] aircraft: expected"):
        build(loaded, plant={"aircraft": str(bad)})
    model, ref = loaded
    s = scenario()
    x0 = ref.state_at(0.0)
    x0[3] = EMPTY_MASS_KG - 1.0
    with pytest.raises(PlantError, match=r"initial mass"):
        make_plant(s, model, ref, x0, ref.control_at(0.5), s.bounds)


# --------------------------------------------------------------------------------------------
# autopilot
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("t_s", [10.0, 200.0])
def test_alpha_step_response(loaded, t_s):
    """1 deg alpha step at two reference conditions (Mach 5.7 / 120 kPa and Mach 7.4 /
    125 kPa), default gains (w = 4 rad/s, zeta = 0.8, integral pole at -w).

    Limits: the linear design gives a 10-90 % rise of ~0.45 s and ~10 % overshoot (the PI
    zero); the elevator saturates at 20 deg on a 1 deg step (cmde is 1/7 of cma), which the
    limits allow for: rise <= 0.8 s, overshoot <= 25 %, steady-state error over the last second
    <= 0.01 deg (1 % of the step), elevator within its stop."""
    p = build(loaded, t_s=t_s, plant={"alpha_command_rate_dps": 0.0})  # a true step
    alpha0 = p.u[0]
    p.command(p.u + np.array([math.radians(1.0), 0.0]), 1.0)
    dt = p.dt_s
    alpha = []
    for _ in range(round(5.0 / dt)):
        p.advance(dt)
        alpha.append(math.degrees(p._alpha.get_double_value() - alpha0))
    a = np.array(alpha)
    t = dt * np.arange(1, len(a) + 1)
    rise = t[np.argmax(a >= 0.9)] - t[np.argmax(a >= 0.1)]
    overshoot = (a.max() - 1.0) * 100.0
    sse = abs(1.0 - a[-round(1.0 / dt) :].mean())
    assert 0.0 < rise <= 0.8, f"expected 10-90 % rise <= 0.8 s, got {rise:.2f} s"
    assert overshoot <= 25.0, f"expected overshoot <= 25 %, got {overshoot:.1f} %"
    assert sse <= 0.01, f"expected steady-state error <= 0.01 deg, got {sse:.4f} deg"
    assert p.extra_summary()["elevator_max_deg"] <= 20.0 + 1e-9


def test_wings_stay_level_and_beta_small_in_turbulence(loaded):
    p = build(loaded, mismatch={"turbulence_severity": 7, "wind_north_mps": 5.0})
    phi, beta = [], []
    for _ in range(20):
        p.command(p.u, 1.0)
        p.advance(1.0)
        phi.append(p.fdm["attitude/phi-deg"])
        beta.append(p.fdm["aero/beta-deg"])
    # severity 7 (the worst exceedance curve, 3.3 m/s 1-sigma gusts at 20 km, with roll-rate
    # turbulence): the roll loop (w = 3 rad/s) holds the wings within a few degrees
    assert max(map(abs, phi)) < 5.0, f"expected |phi| < 5 deg, got {max(map(abs, phi)):.3f}"
    assert max(map(abs, beta)) < 0.5, f"expected |beta| < 0.5 deg, got {max(map(abs, beta)):.3f}"


# --------------------------------------------------------------------------------------------
# mismatch catalogue
# --------------------------------------------------------------------------------------------


def test_isp_scale_scales_thrust_not_fuel_flow(loaded):
    a, b = build(loaded), build(loaded, mismatch={"isp_scale": 0.9})
    ratio_t = b.fdm["ghame/propulsion/thrust-lbf"] / a.fdm["ghame/propulsion/thrust-lbf"]
    ratio_f = b.fdm["ghame/propulsion/fuel-flow-pps"] / a.fdm["ghame/propulsion/fuel-flow-pps"]
    np.testing.assert_allclose([ratio_t, ratio_f], [0.9, 1.0], rtol=1e-9)


def test_thrust_misalignment_tilts_the_thrust_nose_up(loaded):
    p = build(loaded, mismatch={"thrust_misalignment_deg": 2.0})
    fx, fz = p.fdm["forces/fbx-external-lbs"], p.fdm["forces/fbz-external-lbs"]
    np.testing.assert_allclose(fz / fx, -math.tan(math.radians(2.0)), rtol=1e-9)
    thrust = p.fdm["ghame/propulsion/thrust-lbf"]
    np.testing.assert_allclose(math.hypot(fx, fz), thrust, rtol=1e-9)


def test_cg_offset_transfers_the_moments(loaded):
    """CG dx ahead and dz below the reference point: M_cg = M_ref + dx F_z - dz F_x."""
    dx, dz = 0.5, 0.2
    p = build(loaded, mismatch={"cg_offset_x_m": dx, "cg_offset_z_m": dz})
    f = p.fdm
    qsc = f["ghame/aero/qbar-psf"] * f["metrics/Sw-sqft"] * f["metrics/cbarw-ft"] * LBSFT_TO_NM
    m_ref = qsc * f["ghame/aero/cm"]
    fx, fz = f["forces/fbx-aero-lbs"] * LBF_TO_N, f["forces/fbz-aero-lbs"] * LBF_TO_N
    m_aero = f["moments/m-aero-lbsft"] * LBSFT_TO_NM
    np.testing.assert_allclose(m_aero, m_ref + dx * fz - dz * fx, rtol=1e-6, err_msg="aero")
    t = f["forces/fbx-external-lbs"] * LBF_TO_N
    m_ext = f["moments/m-external-lbsft"] * LBSFT_TO_NM
    np.testing.assert_allclose(m_ext, -dz * t, rtol=1e-6, err_msg="thrust moment")
    # and the trim zeroes the total pitching moment about the CG
    assert abs(f["moments/m-total-lbsft"]) < 1e-6 * abs(m_ref / LBSFT_TO_NM), (
        f"expected zero pitching moment in trim, got {f['moments/m-total-lbsft']:.3g} lbf ft"
    )


def test_inertia_scale_scales_the_principal_moments_not_the_mass(loaded):
    a, b = build(loaded), build(loaded, mismatch={"inertia_scale": 1.2})
    for axis in ("ixx", "iyy", "izz"):
        ia = a.fdm[f"inertia/{axis}-slugs_ft2"] * SLUGFT2_TO_KGM2
        ib = b.fdm[f"inertia/{axis}-slugs_ft2"] * SLUGFT2_TO_KGM2
        np.testing.assert_allclose(ib / ia, 1.2, rtol=1e-8, err_msg=axis)
    np.testing.assert_allclose(b.state[3], a.state[3], rtol=1e-12, err_msg="mass")
    np.testing.assert_allclose(b.fdm["inertia/cg-x-in"], 0.0, atol=1e-9, err_msg="CG")
    # still 1.2 after fuel burn (re-set each guidance step)
    for p in (a, b):
        for _ in range(5):
            p.command(p.u, 1.0)
            p.advance(1.0)
    ratio = b.fdm["inertia/iyy-slugs_ft2"] / a.fdm["inertia/iyy-slugs_ft2"]
    np.testing.assert_allclose(ratio, 1.2, rtol=1e-3, err_msg="Iyy ratio after 5 s")


def test_elevator_effectiveness_scales_the_trim_deflection(loaded):
    a, b = build(loaded), build(loaded, mismatch={"elevator_effectiveness": 0.8})
    np.testing.assert_allclose(b.de_trim_deg, a.de_trim_deg / 0.8, rtol=1e-9)


def test_wind_separates_airspeed_and_ground_speed(loaded):
    model, ref = loaded
    p = build(loaded, mismatch={"wind_east_mps": -30.0})  # heading east: a 30 m/s headwind
    p.command(p.u, 1.0)
    p.advance(0.01)
    v_air = p.fdm["velocities/vt-fps"] * FTPS_TO_MPS
    # 0.2 m/s: one frame of acceleration plus the small alpha/gamma shift of the wind
    np.testing.assert_allclose(v_air, ref.state_at(0.0)[1], atol=0.2, err_msg="start airspeed")
    np.testing.assert_allclose(p.state[1], v_air - 30.0, atol=0.05, err_msg="V = V_air + wind")


def test_turbulence_is_seeded_by_the_run_generator(loaded):
    def gusts(seed):
        p = build(loaded, seed=seed, mismatch={"turbulence_severity": 6})
        p.command(p.u, 1.0)
        p.advance(2.0)
        return [p.fdm[f"atmosphere/turb-{a}-fps"] for a in ("north", "east", "down")]

    first, again, other = gusts(1), gusts(1), gusts(2)
    assert np.any(np.abs(first) > 0.0), "expected turbulence velocities, got zeros"
    assert first == again, f"same seed, expected the same gusts, got {first} vs {again}"
    assert first != other, "different seeds gave the same gusts"


def test_density_bias_varies_with_altitude_and_deviations_drift(loaded):
    """The aircraft's density factor is 1 + drho + gradient dh + amplitude sin(2 pi dh / L)
    at its altitude (re-initialised 0, 1 and 3 km above the start), and the lift it flies after
    10 s carries dcl + drift t at the frame's time (the GHAME6 C_L times 1 + dcl(t))."""
    p = build(
        loaded,
        deviations={"drho": 0.05, "dcl": -0.1},
        mismatch={
            "density_gradient_per_km": 0.02,
            "density_wave_amplitude": 0.03,
            "density_wavelength_km": 4.0,
            "dcl_drift_per_100s": -0.02,
        },
    )
    h0 = p.state[0]
    for dh in (1000.0, 3000.0, 0.0):
        p.fdm["ic/h-sl-ft"] = (h0 + dh) / FT_TO_M
        assert p.fdm.run_ic()
        drho = 0.05 + 0.02 * dh / 1000.0 + 0.03 * math.sin(2 * math.pi * dh / 4000.0)
        np.testing.assert_allclose(
            p.fdm["ghame/atmosphere/density-factor"], 1 + drho, rtol=1e-12, err_msg=f"dh {dh}"
        )
    for _ in range(10):
        p.command(p.u, 1.0)
        p.advance(1.0)
    t = p.fdm["simulation/sim-time-sec"]
    np.testing.assert_allclose(t, 10.0, rtol=1e-12, err_msg="sim time")
    np.testing.assert_allclose(
        p.fdm["ghame/aero/cl"] / p.fdm["ghame/aero/cl-ghame6"],
        1.0 - 0.1 - 0.02 * t / 100.0,
        rtol=1e-12,
        err_msg="1 + dcl(t)",
    )
