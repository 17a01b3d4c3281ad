"""The JSBSim GHAME aircraft (aircraft/ghame/ghame.xml) against the GHAME6 decks and the README.

Every test runs stock JSBSim in a sandbox: the working directory and JSBSim's output path are a
fresh ``tmp_path``, the aircraft comes from the repository's ``aircraft/`` directory (JSBSim root
directory, aircraft path "."), and JSBSim's console output is silenced. Expected values are
evaluated here, directly from the deck tables (bilinear, end values held), with the build-up and
constants of shared/vehicle/README.md.
"""

from __future__ import annotations

import importlib.util
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import jsbsim
import numpy as np
import pytest
from scipy.interpolate import RegularGridInterpolator

REPO_ROOT = Path(__file__).resolve().parents[2]
AIRCRAFT_DIR = REPO_ROOT / "aircraft"
XML_PATH = AIRCRAFT_DIR / "ghame" / "ghame.xml"
DECK_DIR = REPO_ROOT / "aircraft" / "decks"

pytestmark = pytest.mark.jsbsim

# exact conversions
FT = 0.3048  # m
LBF = 4.4482216152605  # N
LBM = 0.45359237  # kg
SLUG = LBF / FT  # kg
SLUG_FT2 = SLUG * FT**2  # kg m^2
SLUG_FT3 = SLUG / FT**3  # kg/m^3

# shared/vehicle/README.md
G0 = 9.80665
S_REF = 557.42
SPAN = 24.38
CHORD = 22.86
A_C = 27.87
M0 = 136077.0
M_FUEL = 81646.0
# Ixx, Iyy, Izz and the tensor element J13 (kg m^2): CADAC GHAME6's IBBB0 (propulsion.cpp)
I_FULL = np.array([1.573e6, 31.6e6, 32.54e6, 0.38e6])
I_EMPTY = np.array([1.18e6, 19.25e6, 20.2e6, 0.24e6])
MACH_BREAKPOINTS = [0.4, 0.6, 0.8, 0.9, 0.95, 1.05, 1.2, 1.5, 2, 3, 6, 12, 24]

# (alpha_deg, mach, elevator_deg): off the breakpoints in both variables
AERO_POINTS = [(4.5, 5.0, 0.0), (7.2, 4.5, -3.0), (13.0, 8.0, 5.0)]


def _load_builder():
    return importlib.import_module("aircraft.build_ghame")


build_ghame = _load_builder()


@pytest.fixture(scope="module")
def decks() -> dict:
    tables = build_ghame.parse_deck(DECK_DIR / "ghame6_aero_deck.asc")
    tables.update(build_ghame.parse_deck(DECK_DIR / "ghame6_prop_deck.asc"))
    return tables


def lookup(table, x1: float, x2: float) -> float:
    """CADAC/JSBSim lookup: bilinear, end values held outside the breakpoints."""
    r, c = np.asarray(table.x1), np.asarray(table.x2)
    point = [np.clip(x1, r[0], r[-1]), np.clip(x2, c[0], c[-1])]
    return float(RegularGridInterpolator((r, c), np.asarray(table.values))(point)[0])


def expected_coefficients(decks, alpha: float, mach: float, de: float) -> tuple[float, float]:
    """README build-up: C_L = cl0 + cla alpha + clde de, C_D = cd0 + cda alpha."""

    def t(name: str) -> float:
        return lookup(decks[f"{name}_vs_alpha_mach"], alpha, mach)

    return t("cl0") + t("cla") * alpha + t("clde") * de, t("cd0") + t("cda") * alpha


@pytest.fixture
def fdm(tmp_path, monkeypatch):
    """A sandboxed JSBSim instance with the GHAME aircraft loaded."""
    monkeypatch.chdir(tmp_path)
    jsbsim.FGJSBBase().debug_lvl = 0  # silence the banner before the executive exists
    exe = jsbsim.FGFDMExec(str(AIRCRAFT_DIR))
    exe.set_debug_level(0)
    exe.set_output_path(str(tmp_path))
    exe.set_aircraft_path(".")
    assert exe.load_model("ghame"), "load_model('ghame') returned False"
    yield exe


def init(fdm, alpha_deg=3.0, mach=5.0, h_m=20000.0, throttle=1.0, elevator_deg=0.0):
    """Initial condition; latitude/longitude before Mach (JSBSim recomputes vt from altitude)."""
    fdm["ic/lat-geod-deg"] = 0.0
    fdm["ic/long-gc-deg"] = 0.0
    fdm["ic/h-sl-ft"] = h_m / FT
    fdm["ic/mach"] = mach
    fdm["ic/alpha-deg"] = alpha_deg
    fdm["ic/beta-deg"] = 0.0
    fdm["ic/gamma-deg"] = 0.0
    for rate in ("p", "q", "r"):
        fdm[f"ic/{rate}-rad_sec"] = 0.0
    fdm["ghame/throttle-cmd"] = throttle
    fdm["fcs/elevator-cmd-deg"] = elevator_deg
    assert fdm.run_ic(), "run_ic failed"


def expected_thrust(decks, fdm) -> tuple[float, float]:
    """README thrust law at the current JSBSim state: (T [N], mdot [kg/s])."""
    phi = fdm["ghame/throttle-pos"]
    mach, alpha = fdm["velocities/mach"], fdm["aero/alpha-deg"]
    rho = fdm["atmosphere/rho-slugs_ft3"] * SLUG_FT3
    v = fdm["velocities/vt-fps"] * FT
    isp = lookup(decks["spi_vs_throttle_mach"], phi, mach)
    c_t = lookup(decks["ca_vs_alpha_mach"], alpha, mach) * (1.0 + fdm["ghame/deviation/dct"])
    thrust = isp * 0.029 * phi * G0 * rho * v * c_t * A_C
    mdot = thrust / (G0 * isp) if isp > 0 else 0.0
    return thrust, mdot


def inertia_kgm2(fdm) -> np.ndarray:
    """JSBSim's (Ixx, Iyy, Izz, J13) in kg m^2, J13 the tensor element (1, 3).

    The ``inertia/i..-slugs_ft2`` properties are the tensor elements (the same numbers as
    ``get_mass_balance().get_J()``, which returns a deprecated numpy.matrix).
    """
    ixx, iyy, izz, j13 = (fdm[f"inertia/{k}-slugs_ft2"] for k in ("ixx", "iyy", "izz", "ixz"))
    return np.array([ixx, iyy, izz, j13]) * SLUG_FT2


# --------------------------------------------------------------------------------------------
# files
# --------------------------------------------------------------------------------------------


def test_xml_is_well_formed():
    root = ET.parse(XML_PATH).getroot()
    assert root.tag == "fdm_config"
    sections = {child.tag for child in root}
    for name in ("metrics", "mass_balance", "propulsion", "flight_control", "aerodynamics"):
        assert name in sections, f"expected a <{name}> section, got {sorted(sections)}"


def test_regenerated_xml_matches_committed(tmp_path):
    path = build_ghame.build(tmp_path)
    assert path == tmp_path / "ghame" / "ghame.xml"
    assert path.read_text(encoding="utf-8") == XML_PATH.read_text(encoding="utf-8"), (
        "aircraft/ghame/ghame.xml is stale: run `python -m aircraft.build_ghame`"
    )


def test_deck_parser_reads_the_ghame6_tables(decks):
    aero = [name for name in decks if name not in ("ca_vs_alpha_mach", "spi_vs_throttle_mach")]
    assert len(aero) == 22, f"expected 22 aero tables, got {len(aero)}"
    for table in decks.values():
        assert list(table.x2) == MACH_BREAKPOINTS, f"{table.name}: Mach breakpoints {table.x2}"
        assert np.asarray(table.values).shape == (9, 13), f"{table.name}: shape"
    assert list(decks["cl0_vs_alpha_mach"].x1) == list(range(-3, 22, 3))
    assert list(decks["spi_vs_throttle_mach"].x1) == [0.25 * k for k in range(9)]
    spot = [
        (decks["cl0_vs_alpha_mach"].values[0][0], 0.04508),
        (decks["cd0_vs_alpha_mach"].values[8][12], -0.14894),
        (decks["ca_vs_alpha_mach"].values[4][10], 1.92605),
        (decks["spi_vs_throttle_mach"].values[8][12], 848.4),
    ]
    for got, expected in spot:
        assert got == expected, f"expected {expected}, got {got}"


def test_deck_parser_rejects_a_short_row():
    text = "2DIM  t\nNX1 2 NX2 3\n0 1 5 6 7\n1 2 5 6\n  3\n"
    with pytest.raises(build_ghame.DeckError, match="expected 5 numbers"):
        build_ghame.parse_deck_text(text, "bad.asc")


# --------------------------------------------------------------------------------------------
# loading, aerodynamics
# --------------------------------------------------------------------------------------------


def test_load_model_returns_true_with_stock_jsbsim(fdm):
    assert jsbsim.__version__.startswith("1.3"), f"expected JSBSim 1.3.x, got {jsbsim.__version__}"
    assert fdm.get_aircraft().get_aircraft_name() == "GHAME"
    np.testing.assert_allclose(fdm["metrics/Sw-sqft"] * FT**2, S_REF, rtol=1e-6)
    np.testing.assert_allclose(fdm["metrics/bw-ft"] * FT, SPAN, rtol=1e-6)
    np.testing.assert_allclose(fdm["metrics/cbarw-ft"] * FT, CHORD, rtol=1e-6)


@pytest.mark.parametrize(("alpha", "mach", "de"), AERO_POINTS)
def test_lift_and_drag_match_the_deck_build_up(fdm, decks, alpha, mach, de):
    init(fdm, alpha_deg=alpha, mach=mach, elevator_deg=de)
    for name, target, got in (
        ("alpha", alpha, fdm["aero/alpha-deg"]),
        ("mach", mach, fdm["velocities/mach"]),
        ("elevator", de, fdm["fcs/elevator-pos-deg"]),
    ):
        np.testing.assert_allclose(got, target, atol=1e-9, err_msg=f"IC {name}: expected vs got")
    c_l, c_d = expected_coefficients(decks, alpha, mach, de)
    np.testing.assert_allclose(fdm["ghame/aero/cl"], c_l, rtol=1e-9, err_msg="C_L expected vs got")
    np.testing.assert_allclose(fdm["ghame/aero/cd"], c_d, rtol=1e-9, err_msg="C_D expected vs got")

    # The forces JSBSim applies: stability-axis C_D, C_L into body axes (README).
    qs = fdm["aero/qbar-psf"] * fdm["metrics/Sw-sqft"]
    a = math.radians(alpha)
    body = [
        fdm["forces/fbx-aero-lbs"] / qs,
        fdm["forces/fby-aero-lbs"] / qs,
        fdm["forces/fbz-aero-lbs"] / qs,
    ]
    readme = [-c_d * math.cos(a) + c_l * math.sin(a), 0.0, -c_d * math.sin(a) - c_l * math.cos(a)]
    np.testing.assert_allclose(
        body, readme, rtol=1e-9, atol=1e-12, err_msg="C_x, C_y, C_z: expected vs got"
    )


def test_pitching_moment_matches_the_deck_build_up(fdm, decks):
    alpha, mach, de = AERO_POINTS[1]
    init(fdm, alpha_deg=alpha, mach=mach, elevator_deg=de)

    def t(name: str) -> float:
        return lookup(decks[f"{name}_vs_alpha_mach"], alpha, mach)

    q_hat = fdm["velocities/q-aero-rad_sec"] * CHORD / (2.0 * fdm["velocities/vt-fps"] * FT)
    c_m = t("cm0") + t("cma") * alpha + t("cmde") * de + t("cmq") * q_hat
    qsc = fdm["aero/qbar-psf"] * fdm["metrics/Sw-sqft"] * fdm["metrics/cbarw-ft"]
    np.testing.assert_allclose(fdm["ghame/aero/cm"], c_m, rtol=1e-9, err_msg="C_m expected vs got")
    np.testing.assert_allclose(
        fdm["moments/m-aero-lbsft"] / qsc, c_m, rtol=1e-9, err_msg="pitch moment expected vs got"
    )


def test_tables_hold_their_end_values_outside_the_range(fdm, decks):
    init(fdm, alpha_deg=25.0, mach=5.0)  # alpha beyond the last row (21 deg)
    table = decks["ca_vs_alpha_mach"]
    np.testing.assert_allclose(
        fdm["ghame/propulsion/ct"], lookup(table, 21.0, 5.0), rtol=1e-9, err_msg="C_T(25 deg)"
    )


@pytest.mark.parametrize(
    ("deviation", "output"),
    [
        ("ghame/deviation/dcl", "ghame/aero/cl"),
        ("ghame/deviation/dcl", "aero/force/lift-lbf"),
        ("ghame/deviation/dcd", "aero/force/drag-lbf"),
        ("ghame/deviation/dct", "ghame/propulsion/thrust-lbf"),
        ("ghame/deviation/dct", "ghame/propulsion/fuel-flow-pps"),
    ],
)
def test_deviation_scales_by_one_plus_d(fdm, deviation, output):
    init(fdm, alpha_deg=6.0, mach=6.0, elevator_deg=2.0)
    nominal = fdm[output]
    fdm[deviation] = 0.1
    init(fdm, alpha_deg=6.0, mach=6.0, elevator_deg=2.0)
    np.testing.assert_allclose(
        fdm[output] / nominal, 1.1, rtol=1e-12, err_msg=f"{output} ratio with {deviation} = 0.1"
    )


def test_density_override_property(fdm):
    init(fdm)
    rho = fdm["atmosphere/rho-slugs_ft3"]
    thrust = fdm["ghame/propulsion/thrust-lbf"]
    fdm["atmosphere/override/density"] = 1.05 * rho
    init(fdm)
    np.testing.assert_allclose(fdm["atmosphere/rho-slugs_ft3"], 1.05 * rho, rtol=1e-12)
    np.testing.assert_allclose(fdm["ghame/propulsion/thrust-lbf"], 1.05 * thrust, rtol=1e-9)
    np.testing.assert_allclose(fdm["velocities/mach"], 5.0, rtol=1e-9, err_msg="Mach unchanged")


# --------------------------------------------------------------------------------------------
# propulsion, mass
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("alpha", "mach"), [(3.0, 5.0), (8.0, 7.0)])
def test_thrust_and_fuel_flow_match_the_thrust_law(fdm, decks, alpha, mach):
    init(fdm, alpha_deg=alpha, mach=mach, throttle=1.0)
    assert fdm["ghame/throttle-pos"] == 1.0, "engine must start at the commanded throttle"
    thrust, mdot = expected_thrust(decks, fdm)
    got_thrust = fdm["ghame/propulsion/thrust-lbf"] * LBF
    np.testing.assert_allclose(got_thrust, thrust, rtol=1e-9, err_msg="thrust expected vs got")
    np.testing.assert_allclose(
        fdm["forces/fbx-external-lbs"] * LBF, thrust, rtol=1e-9, err_msg="applied thrust"
    )
    for axis in ("fby-external-lbs", "fbz-external-lbs", "m-external-lbsft"):
        key = f"moments/{axis}" if axis.startswith("m-") else f"forces/{axis}"
        assert fdm[key] == 0.0, f"{key}: expected 0, got {fdm[key]}"
    got_mdot = fdm["ghame/propulsion/fuel-flow-pps"] * LBM
    np.testing.assert_allclose(got_mdot, mdot, rtol=1e-9, err_msg="fuel flow T/(g0 Isp)")
    np.testing.assert_allclose(
        fdm["propulsion/tank[0]/external-flow-rate-pps"] * LBM, -mdot, rtol=1e-9
    )


def test_zero_throttle_gives_zero_thrust_and_fuel_flow(fdm):
    init(fdm, throttle=0.0)
    assert fdm["ghame/propulsion/isp-s"] == 0.0
    assert fdm["ghame/propulsion/thrust-lbf"] == 0.0
    assert fdm["ghame/propulsion/fuel-flow-pps"] == 0.0


def test_mass_and_inertia_at_full_fuel(fdm):
    init(fdm)
    np.testing.assert_allclose(fdm["inertia/mass-slugs"] * SLUG, M0, rtol=1e-5, err_msg="mass")
    np.testing.assert_allclose(
        fdm["propulsion/tank[0]/contents-lbs"] * LBM, M_FUEL, rtol=1e-5, err_msg="fuel"
    )
    np.testing.assert_allclose(
        inertia_kgm2(fdm), I_FULL, rtol=2e-4, err_msg="Ixx, Iyy, Izz, Ixz expected vs got"
    )
    products = [fdm["inertia/ixy-slugs_ft2"], fdm["inertia/iyz-slugs_ft2"]]
    assert products == [0.0, 0.0], f"expected Ixy = Iyz = 0, got {products}"


@pytest.mark.parametrize("fill", [0.5, 0.0])
def test_inertia_is_linear_in_fuel_expended(fdm, fill):
    init(fdm)
    full = fdm["propulsion/tank[0]/contents-lbs"]
    fdm["propulsion/tank[0]/contents-lbs"] = fill * full
    init(fdm)
    np.testing.assert_allclose(
        fdm["inertia/mass-slugs"] * SLUG, M0 - (1 - fill) * M_FUEL, rtol=1e-5, err_msg="mass"
    )
    np.testing.assert_allclose(
        inertia_kgm2(fdm),
        I_EMPTY + fill * (I_FULL - I_EMPTY),
        rtol=2e-4,
        err_msg=f"inertia at fill {fill}: expected vs got",
    )
    cg = [fdm[f"inertia/cg-{axis}-in"] for axis in "xyz"]
    np.testing.assert_allclose(cg, 0.0, atol=1e-9, err_msg="CG stays at the origin")


# --------------------------------------------------------------------------------------------
# flight control
# --------------------------------------------------------------------------------------------


def _actuator_step(t: float, wn: float = 50.0, zeta: float = 0.7) -> float:
    """Unit-step response of CADAC's second-order actuator (50 rad/s, 0.7) at t [s]."""
    wd = wn * math.sqrt(1 - zeta**2)
    return 1 - math.exp(-zeta * wn * t) * (math.cos(wd * t) + zeta * wn / wd * math.sin(wd * t))


def _step_history(fdm, props, expected_at, n=30):
    """Run n frames; return the properties' values and ``expected_at(t)`` after each."""
    got, expected = [], []
    for k in range(1, n + 1):
        assert fdm.run()
        got.append([fdm[p] for p in props])
        expected.append(expected_at(k * fdm.get_delta_t()))
    return got, expected


def test_engine_lag_and_surface_actuator_responses(fdm):
    init(fdm, throttle=1.0, elevator_deg=0.0)
    dt = fdm.get_delta_t()
    fdm["ghame/throttle-cmd"] = 1.3
    fdm["fcs/elevator-cmd-deg"] = 4.0
    got, expected = _step_history(
        fdm,
        ("ghame/throttle-pos", "fcs/elevator-pos-deg"),
        lambda t: (1.3 - 0.3 * math.exp(-t / 0.1), 4.0 * _actuator_step(t)),
    )
    np.testing.assert_allclose(got, expected, atol=1e-9, err_msg="(phi, de) expected vs got")

    fdm["fcs/elevator-cmd-deg"] = -35.0  # beyond the stop: rate then position limited
    rates = []
    for _ in range(60):
        before = fdm["fcs/elevator-pos-deg"]
        fdm.run()
        rates.append((fdm["fcs/elevator-pos-deg"] - before) / dt)
    np.testing.assert_allclose(min(rates), -400.0, rtol=1e-9, err_msg="rate limit")
    np.testing.assert_allclose(fdm["fcs/elevator-pos-deg"], -20.0, err_msg="position limit")

    # aileron and rudder: the same actuator as CADAC's (mact 2 on every surface)
    fdm["fcs/aileron-cmd-deg"] = 3.0
    fdm["fcs/rudder-cmd-deg"] = -2.0
    got, expected = _step_history(
        fdm,
        ("fcs/left-aileron-pos-deg", "fcs/rudder-pos-deg"),
        lambda t: (3.0 * _actuator_step(t), -2.0 * _actuator_step(t)),
    )
    np.testing.assert_allclose(got, expected, atol=1e-9, err_msg="(da, dr) expected vs got")
    fdm["fcs/aileron-cmd-deg"] = 25.0
    for _ in range(100):
        fdm.run()
    np.testing.assert_allclose(fdm["fcs/left-aileron-pos-deg"], 20.0, err_msg="aileron stop")


# --------------------------------------------------------------------------------------------
# a short flight
# --------------------------------------------------------------------------------------------


def test_short_run_is_finite_and_burns_fuel_at_the_thrust_law_rate(fdm, decks):
    init(fdm, alpha_deg=2.0, mach=5.0, h_m=20000.0, throttle=1.3, elevator_deg=0.0)
    dt = fdm.get_delta_t()
    steps = round(5.0 / dt)
    mass0 = fdm["inertia/mass-slugs"] * SLUG
    fuel0 = fdm["propulsion/tank[0]/contents-lbs"] * LBM
    burned_expected = 0.0
    watched = ("position/h-sl-ft", "velocities/vt-fps", "aero/alpha-deg", "attitude/theta-deg")
    for _ in range(steps):
        # JSBSim drains the tank by the fuel flow of the state it leaves (explicit Euler).
        burned_expected += expected_thrust(decks, fdm)[1] * dt
        assert fdm.run(), f"run() failed at t = {fdm.get_sim_time()}"
        values = [fdm[name] for name in watched]
        assert np.all(np.isfinite(values)), f"non-finite state at t = {fdm.get_sim_time()}"
    np.testing.assert_allclose(fdm.get_sim_time(), 5.0, rtol=1e-9)
    burned_fuel = fuel0 - fdm["propulsion/tank[0]/contents-lbs"] * LBM
    burned_mass = mass0 - fdm["inertia/mass-slugs"] * SLUG
    assert burned_fuel > 0.0
    np.testing.assert_allclose(burned_fuel, burned_expected, rtol=1e-2, err_msg="fuel burned")
    # inertia/mass-slugs lags the tank by one frame (mass balance runs before propulsion)
    np.testing.assert_allclose(burned_mass, burned_fuel, rtol=1e-2, err_msg="mass decrease")
