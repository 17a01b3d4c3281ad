"""Shared acceptance check: a run summary meets Table 1 (the paper's requirements)."""

import numpy as np
import pytest


def check_table1(r: dict, b, label: str) -> None:
    """Assert that the run summary ``r`` meets the bounds ``b``, with expected-vs-got messages."""
    assert r["status"] == "ok", f"{label}: expected the run to finish, got {r['reason']}"
    t = r["terminal"]
    assert abs(t["dh_m"]) <= b.dh_m, f"{label}: expected |dh| <= {b.dh_m} m, got {t['dh_m']:.2f}"
    assert abs(t["dv_mps"]) <= b.dv_mps, (
        f"{label}: expected |dv| <= {b.dv_mps} m/s, got {t['dv_mps']:.2f}"
    )
    gmax = np.degrees(b.dgamma_rad)
    assert abs(t["dgamma_deg"]) <= gmax, (
        f"{label}: expected |dgamma| <= {gmax} deg, got {t['dgamma_deg']:.3f}"
    )
    qmax = b.q_max_pa / 1000.0
    assert r["q_max_kpa"] <= qmax, (
        f"{label}: expected q_max <= {qmax} kPa, got {r['q_max_kpa']:.1f}"
    )
    assert r["violations"]["commanded"] == {"alpha": 0, "throttle": 0, "alpha_rate": 0}, (
        f"{label}: expected no commanded violation, got {r['violations']['commanded']}"
    )
    assert r["within_bounds"], f"{label}: expected within_bounds, got False"


@pytest.fixture
def meets_table1():
    """The Table 1 acceptance check, as a fixture so that every acceptance test shares it."""
    return check_table1
