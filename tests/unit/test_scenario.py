"""Tests of harness.config.scenario: defaults, unit conversion, and one test per error kind."""

from __future__ import annotations

import dataclasses
import math
import pickle
import re
import tomllib

import numpy as np
import pytest

from harness.config.scenario import (
    METHODS,
    Bounds,
    GuidanceConfig,
    Scenario,
    load_scenario,
    scenario_from_dict,
)
from harness.errors import HarnessError, ScenarioError


def raises_at(path, location: str, message: str):
    """pytest.raises for a ScenarioError reading '<file>: <location>: <message>...'."""
    return pytest.raises(ScenarioError, match="^" + re.escape(f"{path}: {location}: {message}"))


# -- defaults and conversion -----------------------------------------------------------------


def test_empty_file_gives_all_defaults(tmp_scenario):
    path = tmp_scenario("", name="my_case.toml")
    s = load_scenario(path)
    assert s.name == "my_case", f"expected name from file stem 'my_case', got {s.name!r}"
    assert s.description == ""
    assert s.seed == 0
    # every method but nmpc (the optional CasADi extra, opt-in)
    assert s.methods == tuple(m for m in METHODS if m != "nmpc")
    assert s.reference.file == (path.parent / "paper_reference.csv").resolve()
    assert s.reference.file.is_absolute()
    assert s.path == path
    assert s.directory == path.parent.resolve()
    g = s.guidance
    assert (g.period_s, g.horizon, g.window_step_s) == (1.0, 7, 2.0)
    assert g.q_weights == (1.11, 1.96, 5000.0)
    assert g.r_weights == (1000.0, 90000.0)
    assert (g.max_iterations, g.tolerance, g.treatment) == (3, 1e-4, "qp")
    assert g.sigma == (1000.0,) * 4
    assert (g.active_set_sigma, g.active_set_max_passes, g.mpsp_nodes) == (1e8, 10, 25)
    assert s.plant.type == "point_mass"
    assert s.plant.rk4_step_s == 0.1
    assert s.sensors.enabled is True
    np.testing.assert_allclose(s.deviations.as_array(), np.zeros(4), atol=0)
    assert s.reference.generator.n_knots == 8
    np.testing.assert_allclose(s.reference.generator.m0_kg, 136077.0, rtol=0)


def test_defaults_equal_dataclass_defaults(tmp_scenario):
    s = load_scenario(tmp_scenario(""))
    assert s.guidance == GuidanceConfig(), "file defaults differ from dataclass defaults"
    assert s.bounds == Bounds(), "file defaults differ from dataclass defaults"


def test_unit_conversion_to_si(tmp_scenario):
    s = load_scenario(
        tmp_scenario(
            """
            [bounds]
            alpha_max_deg = 18.0
            q_max_kpa = 120
            alpha_rate_max_dps = 4.0
            [sensors]
            gamma_std_deg = 0.02
            q_std_kpa = 1.5
            [reference.generator]
            gamma0_deg = 1.0
            q_peak_kpa = 100.0
            [initial]
            dgamma_deg = -0.1
            """
        )
    )
    b = s.bounds
    np.testing.assert_allclose(b.alpha_max_rad, math.radians(18.0), rtol=1e-15)
    np.testing.assert_allclose(b.q_max_pa, 120e3, rtol=1e-15)
    np.testing.assert_allclose(b.alpha_rate_max_radps, math.radians(4.0), rtol=1e-15)
    np.testing.assert_allclose(b.alpha_min_rad, math.radians(-3.0), rtol=1e-15)
    np.testing.assert_allclose(b.dgamma_rad, math.radians(0.5), rtol=1e-15)
    np.testing.assert_allclose(s.sensors.gamma_std_rad, math.radians(0.02), rtol=1e-15)
    np.testing.assert_allclose(s.sensors.q_std_pa, 1500.0, rtol=1e-15)
    np.testing.assert_allclose(s.reference.generator.gamma0_rad, math.radians(1.0), rtol=1e-15)
    np.testing.assert_allclose(s.reference.generator.q_peak_pa, 100e3, rtol=1e-15)
    np.testing.assert_allclose(s.initial.dgamma_rad, math.radians(-0.1), rtol=1e-15)
    assert isinstance(b.q_max_pa, float), "int in the file must become a float"


def test_values_are_read(tmp_scenario):
    s = load_scenario(
        tmp_scenario(
            """
            name = "case A"
            seed = 42
            methods = ["proposed", "open_loop"]
            [deviations]
            drho = -0.2
            dct = 0.1
            dcl = -0.15
            dcd = 0.3
            [guidance]
            horizon = 9
            q_weights = [1, 2, 3.5]
            treatment = "paper"
            """
        )
    )
    assert (s.name, s.seed, s.methods) == ("case A", 42, ("proposed", "open_loop"))
    np.testing.assert_allclose(s.deviations.as_array(), [-0.2, 0.1, -0.15, 0.3], rtol=0)
    assert s.deviations.as_array().shape == (4,)
    assert s.guidance.horizon == 9
    assert s.guidance.q_weights == (1.0, 2.0, 3.5)
    assert s.guidance.treatment == "paper"


def test_dataclasses_are_frozen(tmp_scenario):
    s = load_scenario(tmp_scenario(""))
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.guidance.horizon = 3  # type: ignore[misc]


def test_to_dict_is_file_units_and_round_trips(tmp_scenario):
    path = tmp_scenario(
        """
        seed = 3
        [bounds]
        alpha_max_deg = 18.5
        dgamma_deg = 0.3
        q_max_kpa = 140.0
        [guidance]
        sigma = [1, 2, 3, 4]
        """
    )
    s = load_scenario(path)
    d = s.to_dict()
    assert d["bounds"]["alpha_max_deg"] == 18.5, f"expected 18.5, got {d['bounds']}"
    assert d["bounds"]["dgamma_deg"] == 0.3, f"expected 0.3, got {d['bounds']}"
    assert d["bounds"]["q_max_kpa"] == 140.0
    assert d["sensors"]["gamma_std_deg"] == 0.01
    assert d["guidance"]["sigma"] == [1.0, 2.0, 3.0, 4.0]
    assert d["reference"]["file"] == "paper_reference.csv"
    assert d["reference"]["generator"]["alpha_rate_limit_dps"] == 2.5
    assert d["methods"] == [m for m in METHODS if m != "nmpc"]
    assert scenario_from_dict(d, path) == s, "to_dict -> scenario_from_dict is not lossless"


def test_require_reference_false_allows_missing_reference(tmp_scenario):
    path = tmp_scenario('[reference]\nfile = "later.csv"\n', reference=None)
    s = load_scenario(path, require_reference=False)
    assert s.reference.file == (path.parent / "later.csv").resolve()


def test_reference_path_is_relative_to_scenario_file(tmp_scenario):
    path = tmp_scenario('[reference]\nfile = "refs/r.csv"\n', name="sub/dir/s.toml", reference=None)
    (path.parent / "refs").mkdir()
    (path.parent / "refs" / "r.csv").write_text("t_s\n0\n")
    assert load_scenario(path).reference.file == (path.parent / "refs" / "r.csv").resolve()


# -- errors ------------------------------------------------------------------------------------


def test_scenario_error_format():
    e = ScenarioError("scenarios/x.toml", "horizon", 'expected x, got "seven"', table="guidance")
    assert str(e) == 'scenarios/x.toml: [guidance] horizon: expected x, got "seven"'
    assert str(ScenarioError("x.toml", "seed", "m")) == "x.toml: seed: m"
    assert str(ScenarioError("x.toml", "guidance.horizon", "m")) == "x.toml: [guidance] horizon: m"
    assert str(ScenarioError("x.toml", None, "m")) == "x.toml: m"
    assert str(ScenarioError("x.toml", None, "m", table="foo")) == "x.toml: [foo]: m"
    assert isinstance(e, HarnessError)
    assert str(pickle.loads(pickle.dumps(e))) == str(e)


def test_unknown_key_suggests_close_match(tmp_scenario):
    path = tmp_scenario("[guidance]\nhorizn = 7\n")
    with raises_at(path, "[guidance] horizn", "unknown key; did you mean 'horizon'?"):
        load_scenario(path)


def test_unknown_top_level_key(tmp_scenario):
    path = tmp_scenario("sed = 1\n")
    with raises_at(path, "sed", "unknown key; did you mean 'seed'?"):
        load_scenario(path)


def test_unknown_key_without_close_match_lists_keys(tmp_scenario):
    path = tmp_scenario("[initial]\nzzz = 1\n")
    with raises_at(
        path, "[initial] zzz", "unknown key (known keys: dh_m, dv_mps, dgamma_deg, dm_kg)"
    ):
        load_scenario(path)


def test_unknown_table_suggests_close_match(tmp_scenario):
    path = tmp_scenario("[guidnce]\nhorizon = 7\n")
    with raises_at(path, "[guidnce]", "unknown table; did you mean '[guidance]'?"):
        load_scenario(path)


def test_unknown_nested_table(tmp_scenario):
    path = tmp_scenario("[reference.generater]\nh0_m = 1.0\n")
    with raises_at(
        path, "[reference.generater]", "unknown table; did you mean '[reference.generator]'?"
    ):
        load_scenario(path)


def test_wrong_type_string_for_integer(tmp_scenario):
    path = tmp_scenario('[guidance]\nhorizon = "seven"\n')
    with raises_at(path, "[guidance] horizon", 'expected an integer in [2, 100], got "seven"'):
        load_scenario(path)


def test_wrong_type_string_for_number(tmp_scenario):
    path = tmp_scenario('[bounds]\ndh_m = "abc"\n')
    with raises_at(path, "[bounds] dh_m", 'expected a number > 0, got "abc"'):
        load_scenario(path)


def test_bool_is_not_a_number(tmp_scenario):
    path = tmp_scenario("[deviations]\ndrho = true\n")
    with raises_at(path, "[deviations] drho", "expected a number in [-0.9, 1], got true"):
        load_scenario(path)


def test_float_is_not_an_integer(tmp_scenario):
    path = tmp_scenario("seed = 1.5\n")
    with raises_at(path, "seed", "expected an integer >= 0, got 1.5"):
        load_scenario(path)


def test_wrong_type_bool(tmp_scenario):
    path = tmp_scenario('[sensors]\nenabled = "yes"\n')
    with raises_at(path, "[sensors] enabled", 'expected true or false, got "yes"'):
        load_scenario(path)


def test_table_given_as_value(tmp_scenario):
    path = tmp_scenario("guidance = 3\n")
    with raises_at(path, "guidance", "expected a table, got 3"):
        load_scenario(path)


def test_out_of_range_closed_interval(tmp_scenario):
    path = tmp_scenario("[reference.generator]\nh0_m = 90000.0\n")
    with raises_at(
        path, "[reference.generator] h0_m", "expected a number in [0, 80000], got 90000.0"
    ):
        load_scenario(path)


def test_out_of_range_positive(tmp_scenario):
    path = tmp_scenario("[guidance]\nperiod_s = 0\n")
    with raises_at(path, "[guidance] period_s", "expected a number in (0, 60], got 0"):
        load_scenario(path)


def test_out_of_range_non_negative(tmp_scenario):
    path = tmp_scenario("[sensors]\nh_std_m = -1.0\n")
    with raises_at(path, "[sensors] h_std_m", "expected a number >= 0, got -1.0"):
        load_scenario(path)


def test_integer_out_of_range(tmp_scenario):
    path = tmp_scenario("[guidance]\nhorizon = 1\n")
    with raises_at(path, "[guidance] horizon", "expected an integer in [2, 100], got 1"):
        load_scenario(path)


def test_non_finite_number(tmp_scenario):
    path = tmp_scenario("[bounds]\ndv_mps = inf\n")
    with raises_at(path, "[bounds] dv_mps", "expected a finite number > 0, got inf"):
        load_scenario(path)


def test_weight_list_wrong_length_or_sign(tmp_scenario):
    path = tmp_scenario("[guidance]\nq_weights = [1.0, 2.0]\n")
    with raises_at(
        path, "[guidance] q_weights", "expected a list of 3 numbers > 0, got [1.0, 2.0]"
    ):
        load_scenario(path)
    path = tmp_scenario("[guidance]\nr_weights = [1.0, -2.0]\n")
    with raises_at(
        path, "[guidance] r_weights", "expected a list of 2 numbers > 0, got [1.0, -2.0]"
    ):
        load_scenario(path)


def test_bad_choice_suggests_close_match(tmp_scenario):
    path = tmp_scenario('[guidance]\ntreatment = "active-set"\n')
    with raises_at(
        path,
        "[guidance] treatment",
        'expected one of "paper", "active_set", "qp", got "active-set"; '
        "did you mean 'active_set'?",
    ):
        load_scenario(path)


def test_bad_method_name(tmp_scenario):
    path = tmp_scenario('methods = ["open_loop", "propsed"]\n')
    with raises_at(path, "methods", "unknown method \"propsed\"; did you mean 'proposed'?"):
        load_scenario(path)


def test_duplicate_method(tmp_scenario):
    path = tmp_scenario('methods = ["proposed", "mpsp", "proposed"]\n')
    with raises_at(path, "methods", 'duplicate method "proposed"'):
        load_scenario(path)


def test_empty_methods(tmp_scenario):
    path = tmp_scenario("methods = []\n")
    with raises_at(path, "methods", "expected a non-empty list of methods, got []"):
        load_scenario(path)


def test_missing_reference_file(tmp_scenario):
    path = tmp_scenario('[reference]\nfile = "nope.csv"\n')
    missing = (path.parent / "nope.csv").resolve()
    with raises_at(path, "[reference] file", f"file not found: {missing}"):
        load_scenario(path)


def test_missing_default_reference_file(tmp_scenario):
    path = tmp_scenario("", reference=None)
    with raises_at(path, "[reference] file", "file not found: "):
        load_scenario(path)


def test_toml_syntax_error(tmp_scenario):
    path = tmp_scenario("[guidance]\nhorizon = = 7\n")
    with pytest.raises(ScenarioError, match="^" + re.escape(f"{path}: invalid TOML: ")) as info:
        load_scenario(path)
    assert "line 2" in str(info.value), f"expected tomllib's line number, got {info.value}"


def test_missing_scenario_file(tmp_path):
    path = tmp_path / "absent.toml"
    with pytest.raises(ScenarioError, match="^" + re.escape(f"{path}: scenario file not found")):
        load_scenario(path)


def test_error_path_is_as_given(tmp_scenario, monkeypatch):
    path = tmp_scenario("seed = -1\n", name="scenarios/x.toml")
    monkeypatch.chdir(path.parent.parent)
    with pytest.raises(ScenarioError) as info:
        load_scenario("scenarios/x.toml")
    assert str(info.value) == "scenarios/x.toml: seed: expected an integer >= 0, got -1"


def test_rk4_step_must_divide_guidance_period(tmp_scenario):
    path = tmp_scenario("[plant]\nrk4_step_s = 0.3\n")
    with raises_at(
        path,
        "[plant] rk4_step_s",
        "must divide [guidance] period_s = 1 into an integer number of steps, got 0.3",
    ):
        load_scenario(path)


def test_rk4_step_divides_float_period(tmp_scenario):
    s = load_scenario(tmp_scenario("[guidance]\nperiod_s = 0.3\n[plant]\nrk4_step_s = 0.1\n"))
    assert s.plant.rk4_step_s == 0.1


@pytest.mark.parametrize(
    ("low", "high", "low_value", "high_value"),
    [
        ("alpha_min_deg", "alpha_max_deg", 21.0, 21.0),
        ("alpha_min_deg", "alpha_max_deg", 25.0, 21.0),
        ("throttle_min", "throttle_max", 1.5, 1.0),
    ],
)
def test_min_must_be_below_max(tmp_scenario, low, high, low_value, high_value):
    path = tmp_scenario(f"[bounds]\n{low} = {low_value}\n{high} = {high_value}\n")
    with raises_at(path, f"[bounds] {low}", f"must be < {high} = "):
        load_scenario(path)


def test_scenario_from_dict_validates(tmp_path):
    data = tomllib.loads("[guidance]\nhorizon = 0\n")
    with pytest.raises(ScenarioError, match=re.escape("[guidance] horizon")):
        scenario_from_dict(data, tmp_path / "virtual.toml", require_reference=False)


def test_scenario_requires_path_when_built_directly():
    with pytest.raises(TypeError):
        Scenario()  # type: ignore[call-arg]
