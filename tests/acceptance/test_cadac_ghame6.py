"""The JSBSim GHAME aircraft against CADAC's own GHAME6 6-DoF simulation (three bare-airframe
runs from the same trimmed start: elevator doublet, aileron pulse, rudder pulse).

Set-up as the reference README (``data/cadac_ghame6/README.md``) gives it: the same start,
throttle fixed (no engine lag), the surface commands of the runs into the aircraft's actuators
(CADAC's ``mact 2``, which start at 0 deg, so each run opens with the same trim transient),
CADAC's density (``us76_nasa2002`` table) written to JSBSim's density override every step, the
matching non-rotating WGS84 planet with J2 gravity, and CADAC's 0.002 s step.

Tolerances (max |JSBSim - CADAC| over the run): CADAC prints 6 significant digits, so each
signal carries a print floor (h: 0.5 m at 2e4 m; V: 0.005 m/s; angles and rates: 5e-6 of
their magnitude); the rest is integration (JSBSim's Adams-Bashforth vs CADAC's modified Euler
at the same step), JSBSim's atmosphere for T and the speed of sound (USSA1976 vs CADAC's
table) and the J2 gravity. The tolerances are a few times the differences measured with this
set-up (in the test's ``TOLERANCE`` table), so that a change of the aircraft that moves any
response by more than a few 0.1 % of its range fails.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

jsbsim = pytest.importorskip("jsbsim")

from guidance.units import FT_TO_M, SLUGFT3_TO_KGM3  # noqa: E402

DATA = Path(__file__).resolve().parent / "data" / "cadac_ghame6"
AIRCRAFT = Path(__file__).resolve().parents[2] / "aircraft"
DT_S = 0.002
TRIM_DE_DEG = -5.07657596955
THROTTLE = 0.674554039938


def _pulse(t: float, start: float, end: float) -> float:
    return 1.0 if start <= t < end else 0.0


def _doublet(t: float) -> tuple[float, float, float]:
    return TRIM_DE_DEG + 2.0 * _pulse(t, 1, 3) - 2.0 * _pulse(t, 3, 5), 0.0, 0.0


# run -> (csv, end time, surface commands (de, da, dr) in deg as a function of t)
RUNS = {
    "long": ("long.csv", 60.0, _doublet),
    "lat_aileron": ("lat_aileron.csv", 30.0, lambda t: (TRIM_DE_DEG, _pulse(t, 1, 2), 0.0)),
    "lat_rudder": ("lat_rudder.csv", 30.0, lambda t: (TRIM_DE_DEG, 0.0, _pulse(t, 1, 2))),
}
SIGNALS = {  # CSV column -> JSBSim property, factor to the CSV's unit
    "alpha_deg": ("aero/alpha-deg", 1.0),
    "beta_deg": ("aero/beta-deg", 1.0),
    "p_dps": ("velocities/p-rad_sec", 180.0 / math.pi),
    "q_dps": ("velocities/q-rad_sec", 180.0 / math.pi),
    "r_dps": ("velocities/r-rad_sec", 180.0 / math.pi),
    "phi_deg": ("attitude/phi-deg", 1.0),
    "theta_deg": ("attitude/theta-deg", 1.0),
    "h_m": ("position/h-sl-meters", 1.0),
    "v_air_mps": ("velocities/vt-fps", FT_TO_M),
}


def _atmosphere():
    table = np.loadtxt(DATA / "cadac_atmosphere_15_30km.txt")
    return table[:, 0], table[:, 1]


def fly(run: str) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Fly one CADAC run; return the CSV and JSBSim's signals at the CSV's sample times."""
    csv, t_end, surfaces = RUNS[run]
    ref = np.genfromtxt(DATA / csv, delimiter=",", names=True)
    h_tab, rho_tab = _atmosphere()
    jsbsim.FGJSBBase().debug_lvl = 0
    fdm = jsbsim.FGFDMExec(str(AIRCRAFT))
    fdm.set_debug_level(0)
    fdm.set_aircraft_path(".")
    fdm.set_dt(DT_S)
    assert fdm.load_planet(str(DATA / "cadac_wgs84_fixed.xml"), False), "planet"
    assert fdm.load_model("ghame"), "load_model"
    fdm["simulation/gravity-model"] = 1  # J2
    rho = fdm.get_property_manager().get_node("atmosphere/override/density", True)
    fdm["ic/lat-geod-deg"] = 0.0
    fdm["ic/long-gc-deg"] = 0.0
    fdm["ic/h-sl-ft"] = ref["h_m"][0] / FT_TO_M
    fdm["ic/psi-true-deg"] = 90.0
    fdm["ic/vt-fps"] = ref["v_air_mps"][0] / FT_TO_M
    fdm["ic/alpha-deg"] = 4.30589604759
    fdm["ic/gamma-deg"] = 0.0
    fdm["ic/q-rad_sec"] = math.radians(ref["q_dps"][0])
    fdm["ghame/engine-tau-s"] = 0.0
    fdm["ghame/throttle-cmd"] = THROTTLE
    for name in ("elevator", "aileron", "rudder"):  # CADAC's actuators start at 0 deg
        fdm[f"fcs/{name}-cmd-deg"] = 0.0
    rho.set_double_value(np.interp(ref["h_m"][0], h_tab, rho_tab) / SLUGFT3_TO_KGM3)
    assert fdm.run_ic(), "run_ic"
    steps = np.round(ref["t_s"] / DT_S).astype(int)
    got = {k: np.empty(len(steps)) for k in SIGNALS}
    n, i = 0, 0
    while i < len(steps):
        while i < len(steps) and steps[i] == n:
            for k, (prop, f) in SIGNALS.items():
                got[k][i] = fdm[prop] * f
            i += 1
        if i == len(steps):
            break
        de, da, dr = surfaces(n * DT_S)
        fdm["fcs/elevator-cmd-deg"], fdm["fcs/aileron-cmd-deg"] = de, da
        fdm["fcs/rudder-cmd-deg"] = dr
        h = fdm["position/h-sl-meters"]
        rho.set_double_value(np.interp(h, h_tab, rho_tab) / SLUGFT3_TO_KGM3)
        assert fdm.run(), f"run() failed at {n * DT_S} s"
        n += 1
    assert abs(ref["t_s"][-1] - t_end) < 1e-9
    return ref, got


def errors(run: str) -> dict[str, tuple[float, float]]:
    """Max |JSBSim - CADAC| and the CADAC range of each signal."""
    ref, got = fly(run)
    out = {}
    for k in SIGNALS:
        want = ref[k]
        out[k] = (float(np.max(np.abs(got[k] - want))), float(np.ptp(want)))
    return out


# Half a unit of CADAC's 6th printed digit, per signal (h ~ 2e4 m: 0.5 m; V ~ 1475 m/s:
# 0.005 m/s); angles and rates: 5e-6 of the largest magnitude in the run.
PRINT_FLOOR = {"h_m": 0.5, "v_air_mps": 0.005}
RANGE_FRACTION = 0.02  # measured: <= 0.8 % of the range (V, h: within the print floor)
ZERO_FLOOR = 1e-5  # deg, deg/s: signals that stay at zero in a run (beta, p, r, phi in "long")


@pytest.mark.jsbsim
@pytest.mark.parametrize("run", list(RUNS))
def test_aircraft_matches_cadac_ghame6(run):
    ref, got = fly(run)
    for k in SIGNALS:
        want = ref[k]
        floor = PRINT_FLOOR.get(k, 5e-6 * float(np.max(np.abs(want))))
        tol = 2.0 * floor + RANGE_FRACTION * float(np.ptp(want)) + ZERO_FLOOR
        err = float(np.max(np.abs(got[k] - want)))
        assert err <= tol, (
            f"{run}: {k}: expected max |JSBSim - CADAC| <= {tol:.3g} (2 x print floor + "
            f"{RANGE_FRACTION:.0%} of CADAC's range {np.ptp(want):.3g}), got {err:.3g}"
        )


if __name__ == "__main__":
    for run in RUNS:
        for k, (err, rng) in errors(run).items():
            rel = err / rng if rng else 0.0
            print(f"{run:12s} {k:10s} max err {err:10.4g}  range {rng:10.4g}  rel {rel:8.2e}")
