"""The imperial <-> SI factors of the JSBSim boundary (harness.units).

Each factor is checked against its published value (NIST SP 811, exact where the definition is
exact) and, where JSBSim exposes the same quantity in both systems, against JSBSim itself.
"""

from __future__ import annotations

import jsbsim
import numpy as np
import pytest

from guidance.atmosphere import us76
from harness import units

AIRCRAFT = __import__("pathlib").Path(__file__).resolve().parents[2] / "aircraft"


@pytest.mark.parametrize(
    ("factor", "published", "rtol"),
    [
        ("FT_TO_M", 0.3048, 0.0),
        ("IN_TO_M", 0.0254, 1e-15),
        ("FT2_TO_M2", 0.09290304, 1e-15),
        ("FTPS_TO_MPS", 0.3048, 0.0),
        ("LBM_TO_KG", 0.45359237, 0.0),
        ("LBF_TO_N", 4.4482216152605, 1e-14),
        ("SLUG_TO_KG", 14.593902937206, 1e-12),
        ("SLUGFT2_TO_KGM2", 1.3558179483314, 1e-12),
        ("SLUGFT3_TO_KGM3", 515.3788183932, 1e-12),
        ("PSF_TO_PA", 47.88025898034, 1e-12),
        ("LBSFT_TO_NM", 1.3558179483314, 1e-12),
        ("RANKINE_TO_K", 5.0 / 9.0, 0.0),
        ("DEG_TO_RAD", 0.017453292519943295, 1e-16),
    ],
)
def test_factor_matches_the_published_value(factor, published, rtol):
    got = getattr(units, factor)
    np.testing.assert_allclose(got, published, rtol=rtol, err_msg=f"{factor}: expected vs got")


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
    np.testing.assert_allclose(fdm["position/h-sl-meters"], 20000.0, rtol=1e-9, err_msg="h")
    np.testing.assert_allclose(
        fdm["velocities/vt-fps"] * units.FTPS_TO_MPS, 1500.0, rtol=1e-9, err_msg="V"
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


def test_forces_and_moments_use_the_same_factors(fdm):
    """qbar S in lbf from JSBSim's own properties equals q [Pa] S [m^2] in newtons."""
    qs_lbf = fdm["aero/qbar-psf"] * fdm["metrics/Sw-sqft"]
    q_pa = fdm["aero/qbar-psf"] * units.PSF_TO_PA
    s_m2 = fdm["metrics/Sw-sqft"] * units.FT2_TO_M2
    np.testing.assert_allclose(qs_lbf * units.LBF_TO_N, q_pa * s_m2, rtol=1e-12)
    qsc_lbsft = qs_lbf * fdm["metrics/cbarw-ft"]
    np.testing.assert_allclose(
        qsc_lbsft * units.LBSFT_TO_NM,
        q_pa * s_m2 * fdm["metrics/cbarw-ft"] * units.FT_TO_M,
        rtol=1e-12,
    )
    np.testing.assert_allclose(fdm["metrics/Sw-sqft"] * units.FT2_TO_M2, 557.42, rtol=1e-6)
