"""The fidelity ladder's step table (harness/studies/ladder.py): every key of the truth-plant
catalogue in exactly one group, the groups the issue names, and the step scenarios of the shipped
JSBSim scenarios (what each step sets, adds, and which steps change nothing)."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest

from harness.config.scenario import (
    SENSOR_MISMATCH_PREFIX,
    MismatchConfig,
    PlantConfig,
    SensorConfig,
    load_scenario,
    scenario_from_dict,
)
from harness.config.schema import schema_of
from harness.studies.engine import Evaluation
from harness.studies.ladder import (
    FLOOR,
    STEPS,
    catalogue_keys,
    group_of,
    ladder_steps,
    remove_one_values,
    step_values,
)

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def _schema_keys() -> list[str]:
    """The catalogue from the schema itself (file-unit names), not from the ladder."""
    default = scenario_from_dict({}, "x.toml", require_reference=False).to_dict()
    keys = [f"deviations.{k}" for k in ("drho", "dct", "dcl", "dcd")]
    for table, cls in (
        ("plant", PlantConfig),
        ("mismatch", MismatchConfig),
        ("sensors", SensorConfig),
    ):
        names = list(default[table])
        assert len(names) == len(schema_of(cls)), f"[{table}]: to_dict and schema disagree"
        keys += [f"{table}.{k}" for k in names]
    return keys


def test_every_catalogue_key_is_in_exactly_one_group():
    counts = Counter(k for s in STEPS for k in s.keys)
    twice = [k for k, n in counts.items() if n > 1]
    assert not twice, f"expected each key in one group, got these in several: {twice}"
    schema = _schema_keys()
    missing = sorted(set(schema) - set(counts))
    extra = sorted(set(counts) - set(schema))
    assert not missing, f"catalogue keys in no group (add them to STEPS): {missing}"
    assert not extra, f"STEPS names keys the schema does not have: {extra}"
    default = scenario_from_dict({}, "x.toml", require_reference=False).to_dict()
    assert sorted(catalogue_keys(default)) == sorted(schema)


def test_groups_are_the_issues():
    assert [s.name for s in STEPS] == [
        "deviations",
        "jsbsim",
        "aero_deck",
        "earth",
        "atmosphere",
        "sensors",
        "vehicle",
    ]
    assert [s.step for s in STEPS] == list(range(7))
    # Every sensor mismatch item (the sensor models' prefix) is step 5's, and only those.
    sensor = {
        f"mismatch.{k}" for k in schema_of(MismatchConfig) if k.startswith(SENSOR_MISMATCH_PREFIX)
    }
    assert set(group_of("mismatch.sensor_lag_s").keys) == sensor
    assert group_of("plant.aero_deck").name == "aero_deck"
    assert group_of("plant.earth").name == "earth"
    assert group_of("mismatch.turbulence_severity").name == "atmosphere"
    assert group_of("mismatch.drho_drift_per_100s").name == "atmosphere"
    for d in ("dct", "dcl", "dcd"):
        assert group_of(f"mismatch.{d}_drift_per_100s").name == "vehicle"
    assert group_of("mismatch.isp_scale").name == "vehicle"
    assert group_of("plant.type").name == "jsbsim"
    with pytest.raises(KeyError):
        group_of("guidance.horizon")


def test_mismatch_ladder_steps():
    s = load_scenario(SCENARIOS / "jsbsim_mismatch.toml")
    steps = ladder_steps(s)
    assert [st["no_change"] for st in steps] == [False] * 7, "jsbsim_mismatch sets every group"
    assert steps[0]["values"]["plant.type"] == "point_mass"
    assert steps[0]["added"] == [f"deviations.{d}" for d in ("drho", "dct", "dcl", "dcd")]
    assert steps[1]["added"] == ["plant.type"]
    assert steps[1]["values"]["plant.aero_deck"] == "ghame3"
    assert steps[1]["values"]["plant.earth"] == "spherical_fixed"
    assert steps[2]["added"] == ["plant.aero_deck"]
    assert steps[3]["added"] == ["plant.earth"]
    # The file sets 6 atmosphere items (wind down and drho drift stay 0), 8 sensor items
    # (mass bias stays 0), 8 vehicle items (dct drift stays 0).
    assert len(steps[4]["added"]) == 6 and "mismatch.wind_east_mps" in steps[4]["added"]
    assert len(steps[5]["added"]) == 8 and "mismatch.sensor_bias_m_kg" not in steps[5]["added"]
    assert len(steps[6]["added"]) == 8 and "mismatch.dct_drift_per_100s" not in steps[6]["added"]
    assert steps[-1]["values"] == {}, "the last step must be the scenario as written"
    # Each step's keys at floor are exactly the keys the later steps add.
    for k, st in enumerate(steps):
        later = {key for s2 in steps[k + 1 :] for key in s2["added"]}
        assert set(st["values"]) == later, f"step {k}: {sorted(st['values'])} vs {sorted(later)}"


def test_nominal_ladder_marks_unset_groups_no_change():
    s = load_scenario(SCENARIOS / "jsbsim_nominal.toml")
    steps = ladder_steps(s)
    assert [st["no_change"] for st in steps] == [False, False, False, False, True, True, True]
    assert steps[3]["values"] == {} and steps[4]["values"] == {}
    assert remove_one_values(s, "atmosphere") == {}
    assert remove_one_values(s, "aero_deck") == {"plant.aero_deck": "ghame3"}


def test_point_mass_scenario_never_changes_plant_keys(tmp_scenario):
    path = tmp_scenario(
        """
        [deviations]
        drho = 0.1
        [mismatch]
        sensor_bias_h_m = 5.0
        """
    )
    s = load_scenario(path)
    steps = ladder_steps(s)
    assert [st["no_change"] for st in steps] == [False, True, True, True, True, False, True]
    for st in steps:
        assert not any(k.startswith("plant.") for k in st["values"]), st["values"]
    assert step_values(s, 0) == {"mismatch.sensor_bias_h_m": 0.0}


def test_floors_are_the_lowest_rung():
    assert FLOOR == {
        "plant.type": "point_mass",
        "plant.aero_deck": "ghame3",
        "plant.earth": "spherical_fixed",
    }


def test_evaluation_with_string_values_has_a_stable_key():
    a = Evaluation.of({"plant.type": "point_mass", "deviations.drho": 0.1}, 3, "proposed")
    b = Evaluation.of({"deviations.drho": 0.1, "plant.type": "point_mass"}, 3, "proposed")
    assert a == b and a.key == b.key
    assert a.key == "proposed|3|deviations.drho=0.1,plant.type='point_mass'"
    assert Evaluation.of({"x": 1}, 0, "m").key == "m|0|x=1.0", "a float key must not change"
