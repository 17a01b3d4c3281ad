"""The imperial <-> SI factors of the JSBSim boundary (guidance.units) against JSBSim.

Where JSBSim exposes a quantity in another unit, or one built from others (q = rho V^2 / 2, W =
m g0), the harness's conversion is compared with JSBSim's own numbers converted with NIST SP
811's published factors. Each factor against its published value alone: tests/unit/test_units.py.
"""

from __future__ import annotations

import jsbsim
import numpy as np
import pytest

from guidance import units
from guidance.atmosphere import us76

AIRCRAFT = __import__("pathlib").Path(__file__).resolve().parents[2] / "aircraft"

pytestmark = pytest.mark.jsbsim


@pytest.fixture(scope="module")
def fdm():
    jsbsim.FGJSBBase().debug_lvl = 0
    exe = jsbsim.FGFDMExec(str(AIRCRAFT))
    exe.set_debug_level(0)
    exe.set_aircraft_path(".")
    assert exe.load_model("ghame"), "load_model('ghame') returned False"
    exe["ic/lat-geod-deg"] = 0.0
    exe["ic/long-gc-deg"] = 0.0
    exe["ic/h-sl-ft"] = 20000.0 / units.FT_TO_M
    exe["ic/vt-fps"] = 1500.0 / units.FTPS_TO_MPS
    assert exe.run_ic()
    return exe


def test_lengths_and_speeds_agree_with_jsbsim(fdm):
    """The start was set through guidance.units; JSBSim reports it in metres and knots, which
    it converts with its own constants, and the knot is exactly 1852/3600 m/s (NIST SP 811)."""
    np.testing.assert_allclose(fdm["position/h-sl-meters"], 20000.0, rtol=1e-9, err_msg="h")
    np.testing.assert_allclose(
        fdm["velocities/vtrue-kts"] * (1852.0 / 3600.0), 1500.0, rtol=1e-9, err_msg="V [kn]"
    )
    np.testing.assert_allclose(
        fdm["velocities/vt-fps"], 1500.0 / 0.3048, rtol=1e-12, err_msg="V [ft/s]: 1 ft = 0.3048 m"
    )


def test_mass_and_weight_agree_with_jsbsim(fdm):
    # JSBSim's weight / mass is its slug -> lb constant 32.174049 (exact: 32.17404856).
    ratio = fdm["inertia/weight-lbs"] / fdm["inertia/mass-slugs"]
    np.testing.assert_allclose(
        ratio, units.SLUG_TO_KG / units.LBM_TO_KG, rtol=2e-8, err_msg="lb per slug (1.4e-8 off)"
    )


def test_atmosphere_state_agrees_with_the_harness_us76(fdm):
    """JSBSim's USSA1976 and guidance.atmosphere agree to ~1e-6 (the documented residual);
    this also exercises the pressure, temperature and density factors."""
    t_k, p_pa, rho, a = us76(20000.0)
    for name, got, want in (
        ("T", fdm["atmosphere/T-R"] * units.RANKINE_TO_K, t_k),
        ("P", fdm["atmosphere/P-psf"] * units.PSF_TO_PA, p_pa),
        ("rho", fdm["atmosphere/rho-slugs_ft3"] * units.SLUGFT3_TO_KGM3, rho),
        ("a", fdm["atmosphere/a-fps"] * units.FTPS_TO_MPS, a),
    ):
        np.testing.assert_allclose(got, want, rtol=1e-5, err_msg=f"{name}: JSBSim vs harness")


def test_pressure_force_and_moment_factors_against_published_values(fdm):
    """JSBSim's qbar [psf] and the forces and moments built from it, converted by
    guidance.units, against q = rho V^2 / 2 from JSBSim's own density and speed converted with
    NIST SP 811's published factors: 1 slug/ft^3 = 515.378818 kg/m^3, 1 ft = 0.3048 m."""
    rho_kgm3 = fdm["atmosphere/rho-slugs_ft3"] * 515.378818
    v_mps = fdm["velocities/vt-fps"] * 0.3048
    q_pa = 0.5 * rho_kgm3 * v_mps**2
    s_m2 = fdm["metrics/Sw-sqft"] * 0.3048**2
    c_m = fdm["metrics/cbarw-ft"] * 0.3048
    qbar_psf = fdm["aero/qbar-psf"]
    # 515.378818 is published to 9 digits, so 1e-8 is the comparison's own precision.
    np.testing.assert_allclose(qbar_psf * units.PSF_TO_PA, q_pa, rtol=1e-8, err_msg="q [Pa]")
    qs_lbf = qbar_psf * fdm["metrics/Sw-sqft"]
    np.testing.assert_allclose(qs_lbf * units.LBF_TO_N, q_pa * s_m2, rtol=1e-8, err_msg="qS [N]")
    qsc_lbsft = qs_lbf * fdm["metrics/cbarw-ft"]
    np.testing.assert_allclose(
        qsc_lbsft * units.LBSFT_TO_NM, q_pa * s_m2 * c_m, rtol=1e-8, err_msg="qSc [N m]"
    )
    np.testing.assert_allclose(s_m2, 557.42, rtol=1e-6, err_msg="GHAME S_ref [m^2]")


def test_weight_against_published_slug_and_standard_gravity(fdm):
    """JSBSim's weight [lbf] through guidance.units equals its mass [slug] times the published
    slug (14.593902937 kg, NIST SP 811) and standard gravity (9.80665 m/s^2, exact); JSBSim's
    slug -> lb constant 32.174049 is 1.4e-8 off the exact 32.17404856."""
    weight_n = fdm["inertia/weight-lbs"] * units.LBF_TO_N
    mass_kg = fdm["inertia/mass-slugs"] * 14.593902937
    np.testing.assert_allclose(weight_n, mass_kg * 9.80665, rtol=3e-8, err_msg="W = m g0 [N]")
